//! Robot tables, the numeric reference dynamics, and (feature `symbolic`) the generator of
//! explicit dynamics code. The pipeline, stage by stage:
//!
//! - [`model`]: the serial-chain model read from a TOML table or a URDF, validated with messages
//!   that name the joint or link, the field and the line; with feature `mesh` (default), link
//!   mass properties from closed triangle meshes.
//! - [`parameters`]: the standard inertial parameters, the vocabulary every stage shares.
//! - [`numeric`]: the reference algorithms (RNEA, CRBA, kinematics, B and C, forward dynamics),
//!   allocation-free and generic over the number of joints: the oracle of the generated code.
//! - [`graph`]: the hash-consed expression graph generated code is built from, and the
//!   recursive algorithms executed symbolically on it.
//! - with feature `symbolic` (default): [`symbolic`] (the Symbolica derivation of A, B, C and g
//!   and the combined inertia constants), [`generate`] (the catalogue of a module and its two
//!   backends), [`emit`] (Rust via quote / syn / prettyplease) and the build-script [`Builder`].

// No unwrap/expect on paths user input reaches: failures are typed errors (tests may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
// The builder's example is a build script: its `fn main` is the point.
#![allow(clippy::needless_doctest_main)]

pub mod graph;
pub mod model;
pub mod numeric;
pub mod parameters;

#[cfg(feature = "symbolic")]
pub mod builder;
#[cfg(feature = "symbolic")]
pub mod emit;
#[cfg(feature = "symbolic")]
pub mod error;
#[cfg(feature = "symbolic")]
pub mod generate;
#[cfg(feature = "symbolic")]
pub mod symbolic;

#[cfg(test)]
mod fleet;

#[cfg(feature = "symbolic")]
pub use builder::Builder;
