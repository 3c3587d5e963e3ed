//! Generated dynamics of the Kawasaki JS-10 (Ahn & Nguyen 2012), from `js10.toml`.
//!
//! Everything here is written by `codegen` at build time (see `build.rs`): the inertia matrix
//! A(q), the Coriolis matrix B(q) (DOF x PAIRS, pairs in the order of eq. 16), the centrifugal
//! matrix C(q), the gravity torques g(q) in the Armstrong-Khatib-Burdick form with combined inertia
//! constants, and the fused per-cycle `dynamics` (A, b and g together, by a customized recursive
//! formulation). Matrices are fixed-size arrays, row-major: `a[i][j]` is row i, column j.
//! No allocation, no panics; only `libm` for sin and cos. The long functions (`dynamics`,
//! `forward_dynamics`, `all`, the derivatives, ...) are built twice, for the target and for
//! AVX-512, and run the AVX-512 build where the CPU has it ([`runs_avx512`]; [`portable`] holds
//! the target's build, with the same values bit for bit). The AVX-512 build of the two
//! derivatives computes them by lanes, eight directions per vector instruction, about twice as
//! fast; their values agree with the portable build's within rounding. The only `unsafe` code is
//! that dispatch.
//!
//! ```
//! use js10_dynamics::{Constants, DOF, dynamics};
//! let q = [0.1, -0.4, 0.7, 0.2, -0.5, 0.3];
//! let qd = [0.3, -0.2, 0.5, -0.1, 0.4, -0.6];
//! let d = dynamics(&Constants::TABLE, &q, &qd);
//! assert!(d.mass_matrix[0][0] > 0.0 && d.gravity.len() == DOF);
//! ```
#![no_std]
#![deny(unsafe_code)]

include!(concat!(env!("OUT_DIR"), "/js10.rs"));

/// The table this code was generated from (`js10.toml`), for the numeric reference and the
/// torque limits: the same numbers, without a path to find at run time.
pub const TABLE_TOML: &str = include_str!("../js10.toml");
