#![no_std]
//! Generated dynamics of the Kawasaki JS-10. The generator arrives with the codegen issue;
//! for now the crate holds the table `js10.toml`.

