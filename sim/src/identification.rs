//! Identification of a generated robot, end to end: an exciting trajectory within the table's
//! limits, and from a joint log to identified base parameters and a table whose dynamics are
//! the identified ones. The statistics are the `js10_identify` crate's; this module connects them
//! to a generated module's regressor ([`BaseRegressor`]) and to the table format.
//!
//! The standard parameters `theta` are in the layout [`Layout::links_then_friction`]: the
//! generated code's eleven per link (`m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz, ia`), then
//! `fv, fc` per joint; `beta = P theta` with the rows of P the module's `BASE_TERMS`.

use codegen::model::{Friction, JointKind, Robot};
use codegen::parameters::{self, PER_LINK};
use js10_identify::excitation::{Excitation, JointLimits, OptimizeOptions, optimize};
use js10_identify::filter::prepare;
use js10_identify::log::JointLog;
use js10_identify::{Accumulator, ConsistentFit, ConsistentProblem, Equality, Estimate, Layout, LinkInertia, Options, estimate};
use nalgebra::{DMatrix, DVector, Matrix3};
use std::fmt;

/// A generated module's `regressor(q, qd, qdd)`: `tau = Y beta`, Y row-major.
pub type RegressorFn<const N: usize, const B: usize> = fn(&[f64; N], &[f64; N], &[f64; N]) -> [[f64; B]; N];

/// A generated module's base-parameter regressor and what its columns are: build one with
/// [`base_regressor!`](crate::base_regressor).
#[derive(Clone, Copy)]
pub struct BaseRegressor<const N: usize, const B: usize> {
    /// `regressor(q, qd, qdd)`: `tau = Y beta`.
    pub regressor: RegressorFn<N, B>,
    pub names: &'static [&'static str; B],
    pub formulas: &'static [&'static str; B],
    /// `beta_k = sum c theta_p` over `terms[k]`.
    pub terms: &'static [&'static [(usize, f64)]; B],
}

/// The [`BaseRegressor`] of a generated module (`js10_dynamics`, `js10::fleet::lbr7`, ...).
///
/// ```
/// let model = js10_sim::base_regressor!(js10_dynamics);
/// assert_eq!(model.names.len(), js10_dynamics::BASE);
/// ```
#[macro_export]
macro_rules! base_regressor {
    ($m:path) => {{
        use $m as m;
        $crate::identification::BaseRegressor::<{ m::DOF }, { m::BASE }> {
            regressor: m::regressor,
            names: &m::BASE_NAMES,
            formulas: &m::BASE_FORMULAS,
            terms: &m::BASE_TERMS,
        }
    }};
}

/// Why identification or excitation failed: each message names the row, column, parameter or
/// limit, and the fix.
#[derive(Debug)]
pub enum IdentifyError {
    /// The table and the generated module disagree on the joint count.
    Dof {
        table: usize,
        module: usize,
    },
    Log(js10_identify::log::LogError),
    Filter(js10_identify::filter::FilterError),
    /// Estimation (non-finite samples, rank deficiency naming the parameters, ...).
    Estimate(js10_identify::Error),
    /// No physically realizable robot has the least-squares base parameters.
    NotRealizable(String),
    /// The consistent fit failed.
    Consistent(js10_identify::Error),
    Excitation(js10_identify::excitation::ExcitationError),
    /// An option out of its range.
    Option(String),
}

impl fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdentifyError::Dof { table, module } => {
                write!(f, "the table has {table} joints but the generated robot {module}; give the robot's own table")
            }
            IdentifyError::Log(e) => write!(f, "{e}"),
            IdentifyError::Filter(e) => write!(f, "{e}"),
            IdentifyError::Estimate(e) => write!(f, "{e}"),
            IdentifyError::NotRealizable(why) => write!(
                f,
                "no physically realizable robot has the least-squares base parameters ({why}); run with --consistent for the \
                 closest fit that is realizable"
            ),
            IdentifyError::Consistent(e) => write!(f, "the physically consistent fit failed: {e}"),
            IdentifyError::Excitation(e) => write!(f, "{e}"),
            IdentifyError::Option(what) => write!(f, "{what}"),
        }
    }
}

impl std::error::Error for IdentifyError {}

/// How to identify.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentifyOptions {
    /// Fit the physically consistent standard parameters (positive semidefinite pseudo-inertias,
    /// non-negative armature and friction) instead of the least-squares base parameters.
    pub consistent: bool,
    /// Zero-phase low-pass cutoff for q (and the velocities and accelerations estimated from it).
    pub cutoff_hz: f64,
}

impl Default for IdentifyOptions {
    /// Least squares, 20 Hz.
    fn default() -> Self {
        IdentifyOptions { consistent: false, cutoff_hz: 20.0 }
    }
}

/// What [`BaseRegressor::identify`] found.
#[derive(Clone, Debug)]
pub struct Identification {
    /// The weighted least-squares estimate of the base parameters (standard deviations,
    /// condition number, residuals).
    pub estimate: Estimate,
    /// The base parameters of the identified table: `estimate.beta` itself, or (consistent) the
    /// realizable fit's.
    pub beta: DVector<f64>,
    /// The identified standard parameters (layout [`Layout::links_then_friction`]).
    pub theta: DVector<f64>,
    /// The fit that produced `theta` (realizable with `beta`, or consistent).
    pub fit: ConsistentFit,
    /// The table's robot with the identified inertial parameters, armatures and friction.
    pub robot: Robot,
    /// Samples used (after the filter's trimmed ends).
    pub samples: usize,
}

impl<const N: usize, const B: usize> BaseRegressor<N, B> {
    /// `Y(q, qd, qdd)` from slices (a missing entry is NaN).
    pub fn rows(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> [[f64; B]; N] {
        let arr = |x: &[f64]| -> [f64; N] { std::array::from_fn(|i| x.get(i).copied().unwrap_or(f64::NAN)) };
        (self.regressor)(&arr(q), &arr(qd), &arr(qdd))
    }

    /// `Y(q, qd, qdd)` as a matrix.
    pub fn matrix(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
        let y = self.rows(q, qd, qdd);
        DMatrix::from_fn(N, B, |i, k| y[i][k])
    }

    /// P: `beta = P theta`, B x 13 N.
    pub fn projection(&self) -> DMatrix<f64> {
        let mut p = DMatrix::zeros(B, (PER_LINK + 2) * N);
        for (k, terms) in self.terms.iter().enumerate() {
            for &(j, c) in terms.iter() {
                p[(k, j)] = c;
            }
        }
        p
    }

    /// An excitation trajectory of period `period` with `harmonics` harmonics within the
    /// robot's limits (the table's position and velocity limits; `velocity` and `acceleration`
    /// where it gives none, rad/s and rad/s^2, m/s and m/s^2 for prismatic joints), minimizing
    /// the condition number of the stacked regressor.
    pub fn excite(
        &self,
        robot: &Robot,
        period: f64,
        harmonics: usize,
        velocity: f64,
        acceleration: f64,
        options: &OptimizeOptions,
    ) -> Result<Excitation, IdentifyError> {
        self.check_dof(robot)?;
        for (name, v) in [("velocity", velocity), ("acceleration", acceleration)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(IdentifyError::Option(format!("the default {name} limit is {v}; give a finite positive value")));
            }
        }
        let limits: Vec<JointLimits> = robot
            .joints
            .iter()
            .map(|j| {
                let l = JointLimits::new().velocity(j.limits.velocity.unwrap_or(velocity)).acceleration(acceleration);
                match j.limits.position {
                    Some([lo, hi]) => l.position(lo, hi),
                    None if j.kind == JointKind::Prismatic => l.position(-0.5, 0.5),
                    None => l,
                }
            })
            .collect();
        optimize(N, period, harmonics, &limits, |q, qd, qdd| self.rows(q, qd, qdd), options).map_err(IdentifyError::Excitation)
    }

    /// Identifies the robot of `table` from `log`: filters and differentiates it, estimates the
    /// base parameters by weighted least squares, and finds standard parameters that reproduce
    /// them exactly and are closest to the table's (or, with `consistent`, the consistent fit).
    /// Parameters that are zero in the table (but the armatures) stay zero: they are the
    /// generated code's structure, so the identified values drop into it through
    /// `Constants::from_parameters` or `from_base` without regeneration.
    pub fn identify(&self, table: &Robot, log: &JointLog, options: &IdentifyOptions) -> Result<Identification, IdentifyError> {
        self.check_dof(table)?;
        let samples = prepare(log, options.cutoff_hz).map_err(IdentifyError::Filter)?;
        let mut acc = Accumulator::new(N, self.names.iter().map(|s| s.to_string())).map_err(IdentifyError::Estimate)?;
        for k in 0..samples.len() {
            let (q, qd, qdd, tau) = (samples.q().at(k), samples.qd().at(k), samples.qdd().at(k), samples.tau().at(k));
            if let (Some(q), Some(qd), Some(qdd), Some(tau)) = (q, qd, qdd, tau) {
                acc.add(&self.matrix(q, qd, qdd), &DVector::from_column_slice(tau)).map_err(IdentifyError::Estimate)?;
            }
        }
        let estimate = estimate(&acc.finish(), &Options::default()).map_err(IdentifyError::Estimate)?;
        let (projection, layout, reference) = (self.projection(), Layout::links_then_friction(N), theta_of(table));
        let structure = structure_zeros(table);
        let problem = ConsistentProblem::new(&estimate, &projection, &layout, &reference).with_equalities(structure);
        let fit = if options.consistent {
            problem.solve().map_err(IdentifyError::Consistent)?
        } else {
            let exact = (0..B).map(|k| Equality::new(self.terms[k].to_vec(), estimate.beta[k]));
            problem.with_equalities(exact).solve().map_err(|e| IdentifyError::NotRealizable(e.to_string()))?
        };
        let robot = robot_with(table, &fit.theta)?;
        Ok(Identification { beta: fit.beta.clone(), theta: fit.theta.clone(), estimate, fit, robot, samples: samples.len() })
    }

    fn check_dof(&self, robot: &Robot) -> Result<(), IdentifyError> {
        if robot.dof() == N { Ok(()) } else { Err(IdentifyError::Dof { table: robot.dof(), module: N }) }
    }
}

/// A robot's standard parameters and friction in the layout [`Layout::links_then_friction`].
///
/// ```
/// let robot = codegen::model::Robot::from_toml_str(js10_dynamics::TABLE_TOML).unwrap().robot;
/// let theta = js10_sim::identification::theta_of(&robot);
/// assert_eq!(theta.len(), 13 * 6);
/// assert_eq!(theta[0], robot.links[0].mass);
/// ```
pub fn theta_of(robot: &Robot) -> DVector<f64> {
    DVector::from_vec(parameters::values_with_friction(robot))
}

/// The parameters the generated code treats as structure: zero in the table, and not an armature.
fn structure_zeros(robot: &Robot) -> Vec<Equality> {
    let values = parameters::values(robot);
    (0..values.len())
        .filter(|&k| values[k] == 0.0 && parameters::split(k).1 != parameters::LinkParameter::Armature)
        .map(|k| Equality::fixed(k, 0.0))
        .collect()
}

/// The table's robot with the inertial parameters, armatures and friction of `theta`.
pub fn robot_with(table: &Robot, theta: &DVector<f64>) -> Result<Robot, IdentifyError> {
    let mut robot = table.clone();
    for (i, (link, joint)) in robot.links.iter_mut().zip(robot.joints.iter_mut()).enumerate() {
        let inertial: [f64; 10] = std::array::from_fn(|p| theta[PER_LINK * i + p]);
        let body = LinkInertia::from_standard(&inertial);
        let unrealizable = |what: &str| IdentifyError::NotRealizable(format!("link {}: {what}", i + 1));
        link.mass = body.mass;
        link.com = body.com().ok_or_else(|| unrealizable("its identified mass is zero, so it has no centre of mass"))?;
        link.inertia = body.inertia_about_com().unwrap_or_else(Matrix3::zeros);
        if !(link.mass > 0.0 && link.com.iter().all(|c| c.is_finite())) {
            return Err(unrealizable(&format!("identified mass {}", link.mass)));
        }
        // The armature is G^2 Jm: keep the table's gear ratio, so Jm is on the motor side.
        let g = joint.gear_ratio.unwrap_or(1.0);
        let armature = theta[PER_LINK * i + PER_LINK - 1];
        joint.rotor_inertia = (armature != 0.0 || joint.rotor_inertia.is_some()).then_some(armature / (g * g));
        let base = PER_LINK * table.dof() + 2 * i;
        joint.friction = Friction { viscous: theta[base], coulomb: theta[base + 1] };
    }
    Ok(robot)
}
