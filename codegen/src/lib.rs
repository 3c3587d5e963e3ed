//! Robot tables, the numeric reference dynamics, and (feature `symbolic`) the Symbolica-based
//! generator of explicit dynamics code.
//!
//! - [`model`]: the serial-chain model read from a TOML table, validated with messages that name
//!   the joint or link, the field and the line.
//! - [`numeric`]: recursive reference algorithms (RNEA, CRBA, kinematics, B and C, forward
//!   dynamics), allocation-free and generic over the number of joints.
//! - [`ir`]: the hash-consed expression graph generated code is built from.
//! - [`symexec`]: the recursive algorithms executed symbolically on that graph (fused dynamics,
//!   kinematics).
//! - with feature `mesh` (default): [`mesh`], a link's mass properties from a closed triangle
//!   mesh (STL, OBJ), which a table may give instead of numbers.

//! - with feature `symbolic`: [`derive`] (Symbolica), [`constants`] (combined inertia constants),
//!   [`emit`] (quote / syn / prettyplease), [`generate`] and the build-script [`Builder`].

// No unwrap/expect on paths user input reaches: failures are typed errors (tests may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
// The builder's example is a build script: its `fn main` is the point.
#![allow(clippy::needless_doctest_main)]

pub mod ir;
#[cfg(feature = "mesh")]
pub mod mesh;
pub mod model;
pub mod numeric;
pub mod symexec;

#[cfg(feature = "symbolic")]
pub mod builder;
#[cfg(feature = "symbolic")]
pub mod constants;
#[cfg(feature = "symbolic")]
pub mod derive;
#[cfg(feature = "symbolic")]
pub mod emit;
#[cfg(feature = "symbolic")]
pub mod generate;

#[cfg(feature = "symbolic")]
pub use builder::Builder;
