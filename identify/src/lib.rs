//! Dynamic parameter identification of serial manipulators, from logged motion.
//!
//! Joint torques are linear in the inertial parameters: `tau = Y_b(q, qd, qdd) beta` with the
//! base parameters `beta = P theta` (P and the rows of `Y_b` come from the code generator). The
//! robot follows an exciting trajectory, its joint angles and torques are logged, velocities and
//! accelerations are estimated by zero-phase filtering and differentiation, and this crate
//! estimates `beta` and, from it, standard parameters `theta` of a robot that can exist:
//!
//! - [`log`]: the joint log (CSV: `t`, `q1..qn`, `tau1..taun`, optional `qd*`, `qdd*`), read with
//!   errors that name the line, the column and the fix, and written in the same format.
//! - [`filter`]: a zero-phase Butterworth low-pass (order 2 or 4), central differences, and
//!   [`filter::prepare`], which turns a log into trimmed, filtered [`filter::Samples`] with
//!   velocities and accelerations.
//! - [`excitation`]: periodic Fourier-series trajectories (Swevers et al. 1997) and an optimizer
//!   that minimizes the condition number of the stacked regressor within joint limits.
//! - [`normal_equations`]: [`Accumulator`] takes samples (a dof x r block of `Y_b` and the dof
//!   torques) one at a time and keeps only per-joint normal equations ([`NormalEquations`]), so
//!   long logs never form the stacked regressor.
//! - [`least_squares`]: ordinary and Gautier's two-step (or iterated) weighted least squares,
//!   with covariance, standard deviations, condition numbers and residuals ([`Estimate`]);
//!   typed errors name non-finite samples and the parameters the data do not excite.
//! - [`consistent`]: the physically consistent fit ([`ConsistentProblem`]): positive
//!   semidefinite pseudo-inertias, non-negative armature and friction, bounds, exact equalities.
//! - [`inertia`]: conversions between (mass, centre of mass, inertia about it) and the standard
//!   parameters, the pseudo-inertia, and [`is_physically_consistent`].
//! - [`layout`]: where each standard parameter sits in `theta` ([`Layout`]).
//! - [`JointSeries`]: one quantity (q, qd, qdd or tau) for every joint at every sample.
//!
//! ```
//! use js10_identify::{Accumulator, Options, estimate};
//! use nalgebra::{DMatrix, DVector};
//! let beta = DVector::from_vec(vec![1.0, -2.0, 0.5]);
//! let mut acc = Accumulator::new(2, ["a", "b", "c"]).unwrap();
//! for s in 0..100 {
//!     let y = DMatrix::from_fn(2, 3, |j, k| (((s * 6 + j * 3 + k) as f64).powi(2) * 0.618).sin());
//!     acc.add(&y, &(&y * &beta)).unwrap();
//! }
//! let fit = estimate(&acc.finish(), &Options::default()).unwrap();
//! assert!((fit.beta - beta).amax() < 1e-10);
//! ```

// No unwrap/expect on paths user input reaches: failures are typed errors (tests may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod consistent;
pub mod error;
pub mod excitation;
pub mod filter;
pub mod inertia;
pub mod layout;
pub mod least_squares;
pub mod log;
pub mod normal_equations;
mod normal_solve;
mod rng;
mod series;

pub use consistent::{Bounds, ConsistentFit, ConsistentOptions, ConsistentProblem, Equality};
pub use error::{Entry, Error, RankDeficiency};
pub use inertia::{Inconsistency, LinkInertia, Violation, check_theta, is_physically_consistent};
pub use layout::{Kind, Layout, LinkSlots};
pub use least_squares::{Estimate, Options, Weighting, estimate};
/// Re-exported: the matrix types of the API.
pub use nalgebra;
pub use normal_equations::{Accumulator, JointSums, NormalEquations};
pub use series::JointSeries;
