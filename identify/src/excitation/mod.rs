//! Periodic excitation trajectories for identification (Swevers, Ganseman, Tukel, De Schutter
//! & Van Brussel 1997): finite Fourier series per joint, and an optimizer that chooses their
//! coefficients for a well-conditioned least-squares problem within the joint limits.
//!
//! - [`FourierTrajectory`]: q_i(t) = q0_i + sum_l [a_il / (w_f l) sin(w_f l t) - b_il / (w_f l)
//!   cos(w_f l t)], with analytic qd and qdd; periodic with T = 2 pi / w_f, so it can repeat.
//! - [`JointLimits`]: per joint position range, velocity and acceleration bounds, each optional.
//! - [`optimize`]: minimizes the condition number of the regressor stacked over one period.

mod fourier;
mod limits;
mod nelder_mead;
mod optimize;

pub use fourier::{FourierTrajectory, JointState};
pub use limits::JointLimits;
pub use optimize::{Excitation, OptimizeOptions, RegressorRows, condition_number, optimize};

use crate::log::WriteError;
use std::fmt;

/// Why a trajectory could not be built, optimized or written. Joints are numbered from 1.
#[derive(Debug)]
#[non_exhaustive]
pub enum ExcitationError {
    /// A period that is not finite and positive.
    Period { period: f64 },
    /// No joints (an empty q0, or `dof` 0).
    NoJoints,
    /// No harmonics.
    NoHarmonics,
    /// Coefficient arrays of the wrong size (`what` names them, e.g. "a of joint 2").
    Shape { what: String, expected: usize, found: usize },
    /// A coefficient that is NaN or infinite.
    NonFinite { what: String },
    /// Not one [`JointLimits`] per joint.
    LimitCount { expected: usize, found: usize },
    /// A limit that is not a finite positive bound (or an empty position range).
    Limit { joint: usize, which: &'static str, problem: String },
    /// A joint with no limit at all: nothing bounds its amplitude.
    Unbounded { joint: usize },
    /// An [`OptimizeOptions`] field (or `write_csv` argument) out of range.
    Option { name: &'static str, value: String, requirement: String },
    /// The regressor at time `t` is not `dof` rows of the same length as at the first sample.
    RegressorShape { t: f64, rows: usize, columns: Option<usize>, expected_rows: usize, expected_columns: usize },
    /// The regressor at time `t` has a NaN or infinite entry (row and column from 1).
    RegressorNotFinite { t: f64, row: usize, column: usize },
    /// The stacked regressor has fewer rows than columns.
    TooFewRows { rows: usize, parameters: usize, dof: usize },
    /// The stacked regressor is rank deficient for every trajectory tried.
    RankDeficient { parameters: usize },
    /// Writing the trajectory failed.
    Write(WriteError),
}

impl fmt::Display for ExcitationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ExcitationError::*;
        match self {
            Period { period } => write!(f, "period {period} s is not a positive finite number; give the trajectory's period in seconds"),
            NoJoints => write!(f, "a trajectory needs at least one joint"),
            NoHarmonics => write!(f, "a Fourier trajectory needs at least one harmonic"),
            Shape { what, expected, found } => {
                write!(f, "{what} has {found} values, expected {expected}; give one per joint (q0) or harmonic (a, b)")
            }
            NonFinite { what } => write!(f, "{what} is not a finite number"),
            LimitCount { expected, found } => write!(f, "{found} joint limits for {expected} joints; give one JointLimits per joint"),
            Limit { joint, which, problem } => write!(f, "joint {joint}, {which} limit: {problem}"),
            Unbounded { joint } => write!(
                f,
                "joint {joint} has no position, velocity or acceleration limit, so nothing bounds its amplitude; give at least one"
            ),
            Option { name, value, requirement } => write!(f, "{name} = {value}: {requirement}"),
            RegressorShape { t, rows, columns: Some(columns), expected_rows, expected_columns } => write!(
                f,
                "the regressor at t = {t} s is {rows} x {columns}, expected {expected_rows} x {expected_columns} \
                 (one row per joint, the same parameters at every sample)"
            ),
            RegressorShape { t, rows, columns: None, expected_rows, .. } => write!(
                f,
                "the regressor at t = {t} s has {rows} rows of different lengths (or none); return {expected_rows} rows, one per \
                 joint, each with one entry per parameter"
            ),
            RegressorNotFinite { t, row, column } => {
                write!(f, "the regressor at t = {t} s has a NaN or infinite entry at row {row}, column {column}")
            }
            TooFewRows { rows, parameters, dof } => write!(
                f,
                "the stacked regressor has {rows} rows for {parameters} parameters; use at least {} samples \
                 ({dof} rows each; several times more condition the estimate better)",
                parameters.div_ceil(*dof)
            ),
            RankDeficient { parameters } => write!(
                f,
                "the stacked regressor has rank below {parameters} for every trajectory tried: some parameters cannot be told \
                 apart by any motion (give the regressor of the base parameters) or the limits allow no motion"
            ),
            Write(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ExcitationError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ExcitationError::Write(e) => Some(e),
            _ => None,
        }
    }
}

impl From<WriteError> for ExcitationError {
    fn from(e: WriteError) -> Self {
        ExcitationError::Write(e)
    }
}

#[cfg(test)]
mod tests;
