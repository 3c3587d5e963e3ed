//! Joint friction compensation: the controller adds its estimate of the friction torque at the
//! measured joint velocity to the command, so that the arm moves as if it had none.
//!
//! The model is the table's (`friction = { viscous, coulomb }`, `docs/conventions.md`):
//! `fv qd + fc sign(qd)` per joint, N m s/rad and N m (N s/m and N for a prismatic joint). The
//! controller links no table reader, so the numbers come in as arrays: [`Config::with_friction`]
//! (the simulator's scenarios pass the table's). Compensation is on whenever the configuration
//! has friction; [`Config::compensate_friction`] turns it off.
//!
//! The sign is smoothed, `fc tanh(qd / v)` with `v` = [`FRICTION_SMOOTHING_VELOCITY`]: the
//! measured velocity of a joint at rest is noise around zero, and the exact sign would turn that
//! noise into a command that jumps by `2 fc` from one cycle to the next (chatter). The simulator's
//! plant smooths its friction with the same velocity by default, so in simulation the estimate
//! cancels the plant's friction exactly at the measured state.

use crate::unified::{Config, ConfigError};
use nalgebra::SVector;

/// The velocity (rad/s; m/s for a prismatic joint) below which the Coulomb term's sign is
/// smoothed, `fc tanh(qd / v)`: 1e-2 rad/s (0.57 deg/s). At `|qd| = 3 v` the term is 99.5 % of
/// `fc`. The simulator's plant uses it too; see `js10_sim::plant` for why it is not smaller.
pub const FRICTION_SMOOTHING_VELOCITY: f64 = 1e-2;

/// Each joint's friction coefficients, as the controller's estimate of the robot's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction<const N: usize> {
    /// Viscous coefficients `fv` (N m s/rad; N s/m).
    pub viscous: SVector<f64, N>,
    /// Coulomb friction `fc` (N m; N).
    pub coulomb: SVector<f64, N>,
    /// The sign's smoothing velocity (rad/s; m/s): [`FRICTION_SMOOTHING_VELOCITY`] by default.
    pub smoothing_velocity: f64,
}

/// No friction: nothing to compensate.
impl<const N: usize> Default for Friction<N> {
    fn default() -> Self {
        Friction { viscous: SVector::zeros(), coulomb: SVector::zeros(), smoothing_velocity: FRICTION_SMOOTHING_VELOCITY }
    }
}

impl<const N: usize> Friction<N> {
    /// True when every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.viscous.iter().chain(self.coulomb.iter()).all(|&c| c == 0.0)
    }

    /// The friction torque expected at joint velocities `qd`: `fv qd + fc tanh(qd / v)`.
    ///
    /// ```
    /// use controller::friction::{FRICTION_SMOOTHING_VELOCITY, Friction};
    /// use controller::nalgebra::SVector;
    /// let f = Friction { viscous: SVector::from([0.5, 0.0]), coulomb: SVector::from([2.0, 1.0]), ..Default::default() };
    /// let tau = f.estimate(&SVector::from([1.0, 0.0]));
    /// assert!((tau[0] - 2.5).abs() < 1e-12 && tau[1] == 0.0);
    /// // Within the smoothing velocity the Coulomb term fades to 0 at rest.
    /// let slow = f.estimate(&SVector::from([0.0, FRICTION_SMOOTHING_VELOCITY]));
    /// assert!((slow[1] - 1.0f64.tanh()).abs() < 1e-12);
    /// ```
    pub fn estimate(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let v = self.smoothing_velocity;
        SVector::from_fn(|i, _| self.viscous[i] * qd[i] + self.coulomb[i] * (qd[i] / v).tanh())
    }

    /// Every coefficient finite and >= 0, the smoothing velocity finite and > 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (name, values) in [("friction.viscous", &self.viscous), ("friction.coulomb", &self.coulomb)] {
            if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v >= 0.0)) {
                return Err(ConfigError {
                    field: format!("{name}[{i}]"),
                    problem: format!("is {v} for joint {}; friction coefficients are finite and >= 0", i + 1),
                });
            }
        }
        if !(self.smoothing_velocity.is_finite() && self.smoothing_velocity > 0.0) {
            return Err(ConfigError {
                field: "friction.smoothing_velocity".into(),
                problem: format!("is {}; it is finite and > 0 (rad/s)", self.smoothing_velocity),
            });
        }
        Ok(())
    }
}

impl<const N: usize> Config<N> {
    /// The robot's joint friction (e.g. a table's `friction`: N m s/rad and N m, or N s/m and N
    /// for a prismatic joint), which the controller compensates unless
    /// [`Config::compensate_friction`] turns it off. A NaN, infinite or negative coefficient is
    /// an error naming the joint.
    ///
    /// ```
    /// use controller::Config;
    /// let config = Config::<2>::new(1e-3).with_friction([0.8, 0.0], [1.5, 0.3]).unwrap();
    /// assert!(config.friction_compensation && !config.friction.is_zero());
    /// let off = config.compensate_friction(false);
    /// assert!(!off.friction_compensation);
    /// let error = Config::<2>::new(1e-3).with_friction([0.8, 0.0], [1.5, -0.3]).unwrap_err();
    /// assert_eq!(error.field, "friction.coulomb[1]");
    /// ```
    pub fn with_friction(mut self, viscous: [f64; N], coulomb: [f64; N]) -> Result<Self, ConfigError> {
        let friction = Friction { viscous: SVector::from(viscous), coulomb: SVector::from(coulomb), ..self.friction };
        friction.validate()?;
        self.friction = friction;
        Ok(self)
    }

    /// Whether the command includes the friction estimate (on by default; it only acts when the
    /// configuration has friction).
    pub fn compensate_friction(mut self, on: bool) -> Self {
        self.friction_compensation = on;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Js10;
    use crate::{Measurement, RobotDynamics, Setpoint, UnifiedController};
    use nalgebra::{Vector3, Vector6};

    fn command(config: Config<6>, qd: SVector<f64, 6>) -> SVector<f64, 6> {
        let q = SVector::from([0.0f64, -100.0, -150.0, 0.0, 70.0, 0.0].map(f64::to_radians));
        let state = Js10::default().cycle(&q, &qd);
        let setpoint = Setpoint::hold(state.position + Vector3::new(0.01, 0.0, -0.01), state.rotation);
        let mut c = UnifiedController::new(Js10::default(), config).unwrap();
        c.step(&setpoint, &Measurement::new(q, qd, Vector6::zeros())).torque
    }

    /// With friction the command is the frictionless one plus the estimate at the measured
    /// velocity; switched off, or without friction, it is the frictionless one bit for bit.
    #[test]
    fn compensation_adds_the_estimate_to_the_command() {
        let qd = SVector::from([0.3, -0.2, 0.005, 0.0, 0.4, -0.6]);
        let (fv, fc) = ([0.8, 0.5, 0.4, 0.1, 0.1, 0.05], [1.5, 2.0, 1.0, 0.3, 0.2, 0.1]);
        let base = Config::<6>::new(1e-3);
        let plain = command(base, qd);
        let with = base.with_friction(fv, fc).unwrap();
        let compensated = command(with, qd);
        let expected = with.friction.estimate(&qd);
        assert!((compensated - plain - expected).norm() <= 1e-12 * plain.norm(), "{compensated} vs {plain} + {expected}");
        // A slow joint (|qd| < v) gets part of its Coulomb friction; a joint at rest only none.
        assert!(expected[2] > 0.4 * 0.005 && expected[2] < 0.4 * 0.005 + 1.0 && expected[3] == 0.0);
        assert_eq!(command(with.compensate_friction(false), qd), plain);
        assert_eq!(command(base.with_friction([0.0; 6], [0.0; 6]).unwrap(), qd), plain);
    }

    #[test]
    fn bad_friction_names_the_joint() {
        let e = Config::<6>::new(1e-3).with_friction([0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0], [0.0; 6]).unwrap_err();
        assert_eq!(e.field, "friction.viscous[2]");
        assert!(e.to_string().contains("joint 3"), "{e}");
        let mut config = Config::<6>::new(1e-3);
        config.friction.smoothing_velocity = 0.0;
        let e = UnifiedController::new(Js10::default(), config).unwrap_err();
        assert_eq!(e.field, "friction.smoothing_velocity");
    }
}
