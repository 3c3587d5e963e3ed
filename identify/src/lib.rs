//! Dynamic parameter identification of serial manipulators, the data side.
//!
//! The robot follows an exciting trajectory, its joint angles and torques are logged, velocities
//! and accelerations are estimated by zero-phase filtering and differentiation, and least squares
//! on `tau = Y(q, qd, qdd) beta` gives the parameters. This crate provides:
//!
//! - [`log`]: the joint log (CSV: `t`, `q1..qn`, `tau1..taun`, optional `qd*`, `qdd*`), read with
//!   errors that name the line, the column and the fix, and written in the same format.
//! - [`filter`]: a zero-phase Butterworth low-pass (order 2 or 4), central differences, and
//!   [`filter::prepare`], which turns a log into trimmed, filtered [`filter::Samples`] with
//!   velocities and accelerations.
//! - [`excitation`]: periodic Fourier-series trajectories (Swevers et al. 1997) and an optimizer
//!   that minimizes the condition number of the stacked regressor within joint limits.
//! - [`JointSeries`]: one quantity (q, qd, qdd or tau) for every joint at every sample.

// No unwrap/expect on paths user input reaches: failures are typed errors (tests may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod excitation;
pub mod filter;
pub mod log;
mod rng;
mod series;

pub use series::JointSeries;
