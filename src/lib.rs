//! The root package of the toolkit: the generated code of the test fleet (`robots/*.toml`,
//! written by `build.rs`) and, in `main.rs`, the `js10` command-line interface.

/// One module per table in `robots/`, with the same items as `js10_dynamics`.
pub mod fleet {
    include!(concat!(env!("OUT_DIR"), "/fleet.rs"));
}

pub mod pruned;
