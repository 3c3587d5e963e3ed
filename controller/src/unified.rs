//! The unified motion and force controller (paper eqs. 4-7, 12-14; Khatib 1987):
//!
//! ```text
//! F        = F_motion + F_force
//! F_motion = Lambda^ Omega F*_motion + mu^ + p^
//! F_force  = Lambda^ Omega-bar F*_force + Omega-bar F_sensor
//! Gamma    = J^T F
//! ```
//!
//! with, per task axis (in the [`Selection`]'s task frame),
//!
//! ```text
//! F*_motion = [xdd_d] + Kp (x_d - x) + Kv (xd_d - xd)                 eq. 18 (eq. 12 with xdd_d)
//! F*_force  = Kp_f (F_d - F_s) + Ki_f int (F_d - F_s) dt - Kv_f xd     eq. 13 plus damping
//! ```
//!
//! `F*` are accelerations (m/s^2, rad/s^2): Lambda^ turns them into forces, so a gain means the
//! same on every axis and every robot. The hats are the controller's model: any
//! [`RobotDynamics`], e.g. the generated code with other constants or [`Scaled`](crate::Scaled)
//! for a model mismatch. Forces are the wrench the end effector exerts on the environment
//! (`F_contact` of eq. 4), at the end-effector point, base axes: a desired force pushes into a
//! surface.
//!
//! The orientation error is the rotation vector of `R_d R^T` ([`rotation_error`]).
//!
//! [`UnifiedController::step`] uses only fixed-size values on the stack. It never returns a
//! non-finite torque: a non-finite measurement or setpoint, or a model that fails, gives the
//! last good gravity compensation (and [`Fault`] says why); singular configurations are damped
//! (see [`TaskDynamics`](crate::TaskDynamics)) and reported in [`Status::conditioning`].

use crate::friction::Friction;
use crate::model::{CycleState, RobotDynamics};
use crate::operational_space::{self, Conditioning, CycleTerms, Regularization};
use crate::rotation::rotation_error;
use crate::selection::Selection;
use nalgebra::{Matrix3, SVector, Vector3, Vector6};
use std::fmt;

/// Motion gains, per task axis (linear x, y, z in 1/s^2 and 1/s; angular likewise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionGains {
    pub kp: Vector6<f64>,
    pub kv: Vector6<f64>,
    /// Add the desired acceleration (eq. 12) or not (eq. 18, the paper's section 4.1).
    pub acceleration_feedforward: bool,
}

impl MotionGains {
    /// The paper's section 4.1 gains: `Kp = 5.0e4`, `Kv = 1.0e3` on every axis, eq. 18 (no
    /// acceleration feedforward).
    pub const PAPER: MotionGains = MotionGains::uniform(5.0e4, 1.0e3, false);

    pub const fn uniform(kp: f64, kv: f64, acceleration_feedforward: bool) -> Self {
        MotionGains { kp: Vector6::new(kp, kp, kp, kp, kp, kp), kv: Vector6::new(kv, kv, kv, kv, kv, kv), acceleration_feedforward }
    }
}

/// Force gains, per task axis. Units: `kp` (m/s^2)/N, `ki` (m/s^2)/(N s), `kv` 1/s; on the
/// rotational axes N becomes N m and m/s^2 rad/s^2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceGains {
    pub kp: Vector6<f64>,
    pub ki: Vector6<f64>,
    /// Velocity damping in the force-controlled directions: dissipates the impact.
    pub kv: Vector6<f64>,
    /// Anti-windup: the integral of the force error is held within `+-integral_limit` (N s).
    pub integral_limit: Vector6<f64>,
}

impl ForceGains {
    pub const fn uniform(kp: f64, ki: f64, kv: f64, integral_limit: f64) -> Self {
        ForceGains {
            kp: Vector6::new(kp, kp, kp, kp, kp, kp),
            ki: Vector6::new(ki, ki, ki, ki, ki, ki),
            kv: Vector6::new(kv, kv, kv, kv, kv, kv),
            integral_limit: Vector6::new(integral_limit, integral_limit, integral_limit, integral_limit, integral_limit, integral_limit),
        }
    }
}

impl Default for ForceGains {
    /// No force control: a selection with force axes then only damps them.
    fn default() -> Self {
        ForceGains::uniform(0.0, 0.0, 0.0, 0.0)
    }
}

/// What is added in the force-controlled directions besides `Lambda^ Omega-bar F*_force`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ForceFeedforward {
    /// `Omega-bar F_sensor`: the measured contact force (the paper's eq. 7). It cancels the
    /// contact force in the closed loop, leaving the force error dynamics to `F*_force`.
    #[default]
    Sensor,
    /// `Omega-bar F_d`: the desired force (Khatib 1987).
    Desired,
    /// Nothing: the PI law alone.
    None,
}

/// How a torque command beyond the limits is made feasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Saturation {
    /// Scale the command's part beyond gravity compensation uniformly until every joint fits:
    /// the commanded acceleration keeps its direction (the arm slows down along its path).
    #[default]
    ScaleDynamics,
    /// Clamp each joint on its own, as a drive does: simplest, but it turns the commanded
    /// acceleration, which can push the end effector far off its path under heavy saturation.
    ClampPerJoint,
}

/// Everything the controller is configured with. Build it with [`Config::new`] and adjust the
/// public fields; [`UnifiedController::new`] validates it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config<const N: usize> {
    pub motion: MotionGains,
    pub force: ForceGains,
    pub force_feedforward: ForceFeedforward,
    /// Joint torque limits (N m, or N for a prismatic joint); `f64::INFINITY` for none. The
    /// command is clamped to them and [`Status::saturated`] says which joints were.
    pub torque_limits: SVector<f64, N>,
    /// When Lambda is damped near a singularity.
    pub regularization: Regularization,
    /// Joint damping (N m s/rad) applied in the null space of the task, for redundant robots
    /// (N > 6): without it the self-motion is undamped. Ignored for N <= 6.
    pub null_space_damping: f64,
    /// How a command beyond the torque limits is brought within them.
    pub saturation: Saturation,
    /// The control period (s): the force integral's time step.
    pub period: f64,
    /// Cycles without a fresh finite force sample before the sensor counts as lost (see
    /// [`Fault::SensorLost`]); until then the last good sample is held.
    pub sensor_timeout: u32,
    /// The robot's joint friction ([`Config::with_friction`]); none by default.
    pub friction: Friction<N>,
    /// Add the friction estimate at the measured velocity to the command (before saturation):
    /// on by default, acting only when `friction` is not zero ([`crate::friction`]).
    pub friction_compensation: bool,
    /// Run [`UnifiedController::step`]'s AVX-512 build where the CPU has AVX-512 F, VL, DQ and
    /// BW (on by default; x86-64, detected when the controller is made): the same torques bit
    /// for bit, and a portable build about as fast as one for the CPU. Off: the build for the
    /// compilation target only.
    pub cpu_dispatch: bool,
}

impl<const N: usize> Config<N> {
    /// Pure motion control with the paper's gains at `1 / period` Hz, no force gains, no torque
    /// limits, default regularization.
    pub fn new(period: f64) -> Self {
        Config {
            motion: MotionGains::PAPER,
            force: ForceGains::default(),
            force_feedforward: ForceFeedforward::default(),
            torque_limits: SVector::repeat(f64::INFINITY),
            regularization: Regularization::DEFAULT,
            null_space_damping: 0.0,
            saturation: Saturation::ScaleDynamics,
            period,
            // 20 ms at 1 kHz: longer than a dropped packet, shorter than a contact transient.
            sensor_timeout: 20,
            friction: Friction::default(),
            friction_compensation: true,
            cpu_dispatch: true,
        }
    }

    /// Joint torque limits (N m, or N for a prismatic joint), e.g. a table's `limits.torque`:
    /// `f64::INFINITY` where a joint has none. A NaN, zero or negative limit is an error naming
    /// the joint.
    ///
    /// ```
    /// use controller::Config;
    /// let config = Config::<2>::new(1e-3).with_torque_limits(&[40.0, f64::INFINITY]).unwrap();
    /// assert_eq!(config.torque_limits[1], f64::INFINITY);
    /// let error = Config::<2>::new(1e-3).with_torque_limits(&[40.0, -5.0]).unwrap_err();
    /// assert_eq!(error.field, "torque_limits[1]");
    /// assert!(error.to_string().contains("joint 2"), "{error}");
    /// ```
    pub fn with_torque_limits(mut self, limits: &[f64; N]) -> Result<Self, ConfigError> {
        let limits = SVector::from(*limits);
        check_torque_limits(&limits)?;
        self.torque_limits = limits;
        Ok(self)
    }

    /// Every field checked: gains finite and non-negative, limits positive, period positive.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let gains: [(&str, &Vector6<f64>); 6] = [
            ("motion.kp", &self.motion.kp),
            ("motion.kv", &self.motion.kv),
            ("force.kp", &self.force.kp),
            ("force.ki", &self.force.ki),
            ("force.kv", &self.force.kv),
            ("force.integral_limit", &self.force.integral_limit),
        ];
        for (name, values) in gains {
            if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v >= 0.0)) {
                return Err(ConfigError { field: format!("{name}[{i}]"), problem: format!("is {v}; gains are finite and >= 0") });
            }
        }
        check_torque_limits(&self.torque_limits)?;
        self.friction.validate()?;
        if !(self.null_space_damping.is_finite() && self.null_space_damping >= 0.0) {
            return Err(ConfigError {
                field: "null_space_damping".into(),
                problem: format!("is {}; it is finite and >= 0", self.null_space_damping),
            });
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(ConfigError {
                field: "period".into(),
                problem: format!("is {} s; the control period is finite and > 0 (0.001 for 1 kHz)", self.period),
            });
        }
        Ok(())
    }
}

/// Every limit positive (`f64::INFINITY`: none); the first that is not names its joint.
fn check_torque_limits<const N: usize>(limits: &SVector<f64, N>) -> Result<(), ConfigError> {
    match limits.iter().enumerate().find(|(_, v)| v.is_nan() || **v <= 0.0) {
        Some((i, v)) => Err(ConfigError {
            field: format!("torque_limits[{i}]"),
            problem: format!("is {v} for joint {}; a limit is > 0 (f64::INFINITY for none)", i + 1),
        }),
        None => Ok(()),
    }
}

/// A configuration field that is out of range.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigError {
    pub field: String,
    pub problem: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "controller configuration: {} {}", self.field, self.problem)
    }
}

impl std::error::Error for ConfigError {}

/// The reference at one cycle: the motion (base frame) and the desired contact wrench.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub acceleration: Vector3<f64>,
    pub orientation: Matrix3<f64>,
    pub angular_velocity: Vector3<f64>,
    pub angular_acceleration: Vector3<f64>,
    /// The wrench (N; N m) the end effector should exert, base axes. Only its force-controlled
    /// components act.
    pub wrench: Vector6<f64>,
}

impl Setpoint {
    /// At rest at `position` with `orientation`, no force.
    pub fn hold(position: Vector3<f64>, orientation: Matrix3<f64>) -> Self {
        Setpoint {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            orientation,
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
            wrench: Vector6::zeros(),
        }
    }

    fn is_finite(&self) -> bool {
        [self.position, self.velocity, self.acceleration, self.angular_velocity, self.angular_acceleration]
            .iter()
            .fold(finite(self.orientation.as_slice()) & finite(self.wrench.as_slice()), |ok, v| ok & finite(v.as_slice()))
    }
}

/// What the controller measures at one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const N: usize> {
    pub q: SVector<f64, N>,
    pub qd: SVector<f64, N>,
    /// The wrist sensor's contact wrench (exerted by the end effector, at its point, base axes);
    /// zero without a sensor.
    pub wrench: Vector6<f64>,
    /// How many control periods old `wrench` is: 0 for a sample taken this cycle; a driver that
    /// missed samples repeats the last one with its age.
    pub wrench_age: u32,
}

impl<const N: usize> Measurement<N> {
    /// A measurement with a fresh sensor sample.
    pub fn new(q: SVector<f64, N>, qd: SVector<f64, N>, wrench: Vector6<f64>) -> Self {
        Measurement { q, qd, wrench, wrench_age: 0 }
    }
}

/// Why a cycle's command is the fallback (gravity compensation) or ignored an input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// q or qd holds NaN or an infinity: the last good gravity compensation is held.
    NonFiniteJointState,
    /// The setpoint holds NaN or an infinity: gravity compensation at the measured q.
    NonFiniteSetpoint,
    /// The force sensor's sample is not fresh (non-finite, or older than this cycle), for at most
    /// [`Config::sensor_timeout`] cycles: the last good sample is used and the force integral
    /// held. The command is otherwise normal.
    SensorHeld,
    /// No fresh finite sample for more than [`Config::sensor_timeout`] cycles: the
    /// force-controlled directions degrade to pure damping (`F*_force = -Kv_f xd`, no integral, no
    /// feedforward) until fresh samples return; motion directions are unaffected.
    SensorLost,
    /// The controller's model gave non-finite values or Lambda could not be formed: the last
    /// good gravity compensation is held (zero before the first good cycle).
    Model(operational_space::Error),
    /// The computed torque was not finite (overflow): gravity compensation instead.
    NonFiniteTorque,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::NonFiniteJointState => f.write_str("the joint state is not finite; holding the last gravity compensation"),
            Fault::NonFiniteSetpoint => f.write_str("the setpoint is not finite; gravity compensation only"),
            Fault::SensorHeld => f.write_str("no fresh force sample; holding the last good one"),
            Fault::SensorLost => f.write_str("the force sensor is lost; force directions only damp"),
            Fault::Model(e) => write!(f, "the controller's model failed ({e}); holding the last gravity compensation"),
            Fault::NonFiniteTorque => f.write_str("the command overflowed; gravity compensation only"),
        }
    }
}

/// How a cycle went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Status<const N: usize> {
    /// The task's conditioning (None when the model failed before Lambda was formed).
    pub conditioning: Option<Conditioning>,
    /// Which joints were clamped to their torque limit.
    pub saturated: [bool; N],
    pub fault: Option<Fault>,
}

impl<const N: usize> Status<N> {
    /// The full law was applied, unclamped, at a regular configuration.
    pub fn is_nominal(&self) -> bool {
        self.fault.is_none() && !self.is_saturated() && self.conditioning.is_some_and(|c| c.is_regular())
    }

    pub fn is_saturated(&self) -> bool {
        self.saturated.iter().any(|&s| s)
    }
}

/// One cycle's output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command<const N: usize> {
    /// The joint torques to apply (after clamping): always finite.
    pub torque: SVector<f64, N>,
    /// The operational-space force F (base axes) before clamping; zero in a fallback.
    pub task_force: Vector6<f64>,
    /// `(x_d - x; rotation error)`, base axes; zero when it could not be computed.
    pub motion_error: Vector6<f64>,
    pub status: Status<N>,
}

/// The unified motion and force controller for an `N`-joint robot and the full 6-D task.
#[derive(Clone, Debug)]
pub struct UnifiedController<R, const N: usize> {
    model: R,
    config: Config<N>,
    selection: Selection,
    /// The force error's integral, task-frame axes.
    integral: Vector6<f64>,
    /// The last finite gravity compensation, for a blind cycle.
    fallback: SVector<f64, N>,
    saturated_last: bool,
    /// The last fresh finite force sample, and cycles since it.
    last_wrench: Vector6<f64>,
    sensor_missed: u32,
    /// `step` runs its AVX-512 build: the configuration asks for it and the CPU has it.
    avx512: bool,
}

impl<R: RobotDynamics<N>, const N: usize> UnifiedController<R, N> {
    /// A controller in pure motion control, or the configuration's first invalid field.
    pub fn new(model: R, config: Config<N>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(UnifiedController {
            model,
            config,
            selection: Selection::MOTION,
            integral: Vector6::zeros(),
            fallback: SVector::zeros(),
            saturated_last: false,
            last_wrench: Vector6::zeros(),
            sensor_missed: 0,
            avx512: config.cpu_dispatch && crate::cpu::has_avx512(),
        })
    }

    pub fn config(&self) -> &Config<N> {
        &self.config
    }

    pub fn model(&self) -> &R {
        &self.model
    }

    pub fn selection(&self) -> &Selection {
        &self.selection
    }

    /// Switches which directions are force-controlled (e.g. at an impact). The force integral
    /// restarts from zero.
    pub fn set_selection(&mut self, selection: Selection) {
        self.selection = selection;
        self.integral = Vector6::zeros();
    }

    /// The force error's integral (N s), task-frame axes.
    pub fn force_integral(&self) -> &Vector6<f64> {
        &self.integral
    }

    /// Whether [`step`](Self::step) runs its AVX-512 build ([`Config::cpu_dispatch`] and a CPU
    /// with AVX-512 F, VL, DQ and BW).
    pub fn runs_avx512(&self) -> bool {
        self.avx512
    }

    /// One control cycle: the joint torques for `setpoint` at `measurement`.
    #[allow(unsafe_code)]
    pub fn step(&mut self, setpoint: &Setpoint, measurement: &Measurement<N>) -> Command<N> {
        #[cfg(target_arch = "x86_64")]
        if self.avx512 {
            // SAFETY: `avx512` is true only where `cpu::has_avx512` found every feature that
            // `step_avx512` is compiled for.
            return unsafe { self.step_avx512(setpoint, measurement) };
        }
        self.cycle(setpoint, measurement)
    }

    /// [`Self::cycle`] built with AVX-512: the model's generated code (inlined into it) and the
    /// task-space algebra get 32 vector registers instead of 16.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw")]
    fn step_avx512(&mut self, setpoint: &Setpoint, measurement: &Measurement<N>) -> Command<N> {
        self.cycle(setpoint, measurement)
    }

    /// The cycle itself, inlined into both builds of [`Self::step`].
    #[inline(always)]
    fn cycle(&mut self, setpoint: &Setpoint, measurement: &Measurement<N>) -> Command<N> {
        let (q, qd) = (&measurement.q, &measurement.qd);
        if !(finite(q.as_slice()) & finite(qd.as_slice())) {
            return self.fallback_command(None, Fault::NonFiniteJointState);
        }
        let state = self.model.cycle(q, qd);
        let task = match CycleTerms::new(&state, &self.config.regularization) {
            Ok(task) => task,
            Err(e) => return self.fallback_command(None, Fault::Model(e)),
        };
        let conditioning = task.conditioning();
        if !(finite(state.position.as_slice()) & finite(state.rotation.as_slice())) {
            return self.fallback_command(None, Fault::Model(operational_space::Error::Overflow));
        }
        // Gravity was checked finite with the other inputs of the task-space dynamics.
        self.fallback = state.gravity;
        if !setpoint.is_finite() {
            return self.fallback_command(Some(conditioning), Fault::NonFiniteSetpoint);
        }
        let (sensor, fault) = self.supervise_sensor(measurement);
        let lost = fault == Some(Fault::SensorLost);

        let velocity = state.jacobian * qd;
        let motion_error = motion_error(setpoint, &state);
        let star = self.acceleration_command(setpoint, &motion_error, &velocity, &sensor, fault.is_none(), lost);

        let s = &self.selection;
        let force_feedforward = match self.config.force_feedforward {
            _ if lost => Vector6::zeros(),
            ForceFeedforward::Sensor => project_force_axes(s, &sensor),
            ForceFeedforward::Desired => project_force_axes(s, &setpoint.wrench),
            ForceFeedforward::None => Vector6::zeros(),
        };
        let task_force = Vector6::from(task.lambda_times(&star.data.0[0])) + Vector6::from(task.bias) + force_feedforward;
        let mut torque = state.jacobian.transpose() * task_force;
        if N > 6 && self.config.null_space_damping > 0.0 {
            // (I - J^T Jbar^T) (-k qd): damps the self-motion without disturbing the task.
            let damping = -self.config.null_space_damping * qd;
            torque += damping - state.jacobian.transpose() * (task.jbar_t() * damping);
        }
        if self.config.friction_compensation && !self.config.friction.is_zero() {
            torque += self.config.friction.estimate(qd);
        }
        if !finite(torque.as_slice()) {
            return self.fallback_command(Some(conditioning), Fault::NonFiniteTorque);
        }
        let saturated = match self.config.saturation {
            Saturation::ScaleDynamics => scale_into_limits(&mut torque, &state.gravity, &self.config.torque_limits),
            Saturation::ClampPerJoint => clamp(&mut torque, &self.config.torque_limits),
        };
        self.saturated_last = saturated.iter().any(|&s| s);
        Command { torque, task_force, motion_error, status: Status { conditioning: Some(conditioning), saturated, fault } }
    }

    /// The force sample to use this cycle and why it is not the measured one: a fresh finite
    /// sample is used as is; otherwise the last good one is held for up to `sensor_timeout`
    /// cycles, after which the sensor is lost.
    fn supervise_sensor(&mut self, measurement: &Measurement<N>) -> (Vector6<f64>, Option<Fault>) {
        let finite = finite(measurement.wrench.as_slice());
        if finite && measurement.wrench_age == 0 {
            self.last_wrench = measurement.wrench;
            self.sensor_missed = 0;
            return (measurement.wrench, None);
        }
        self.sensor_missed = if finite { measurement.wrench_age } else { self.sensor_missed.saturating_add(1) };
        if finite {
            // A stale but finite sample is the newest there is.
            self.last_wrench = measurement.wrench;
        }
        let fault = if self.sensor_missed > self.config.sensor_timeout { Fault::SensorLost } else { Fault::SensorHeld };
        (self.last_wrench, Some(fault))
    }

    /// `Omega F*_motion + Omega-bar F*_force` (base axes), and the force integral's update. With
    /// the sensor `lost`, force directions only damp.
    fn acceleration_command(
        &mut self,
        setpoint: &Setpoint,
        error: &Vector6<f64>,
        velocity: &Vector6<f64>,
        sensor: &Vector6<f64>,
        integrate: bool,
        lost: bool,
    ) -> Vector6<f64> {
        let (s, motion, force) = (&self.selection, &self.config.motion, &self.config.force);
        let desired_velocity = stack(&setpoint.velocity, &setpoint.angular_velocity);
        let (e, ed, v) = (s.to_task(error), s.to_task(&(desired_velocity - velocity)), s.to_task(velocity));
        let feedforward = if motion.acceleration_feedforward {
            s.to_task(&stack(&setpoint.acceleration, &setpoint.angular_acceleration))
        } else {
            Vector6::zeros()
        };
        let force_error = s.to_task(&(setpoint.wrench - sensor));
        // Conditional integration: not while the last command was clamped, nor on a bad reading.
        let integrate = integrate && !self.saturated_last;
        let mut star = Vector6::zeros();
        for i in 0..6 {
            if s.motion()[i] {
                star[i] = feedforward[i] + motion.kp[i] * e[i] + motion.kv[i] * ed[i];
            } else if lost {
                star[i] = -force.kv[i] * v[i];
            } else {
                if integrate {
                    let limit = force.integral_limit[i];
                    self.integral[i] = (self.integral[i] + force_error[i] * self.config.period).clamp(-limit, limit);
                }
                star[i] = force.kp[i] * force_error[i] + force.ki[i] * self.integral[i] - force.kv[i] * v[i];
            }
        }
        s.to_base(&star)
    }

    fn fallback_command(&mut self, conditioning: Option<Conditioning>, fault: Fault) -> Command<N> {
        let mut torque = self.fallback;
        let saturated = clamp(&mut torque, &self.config.torque_limits);
        Command {
            torque,
            task_force: Vector6::zeros(),
            motion_error: Vector6::zeros(),
            status: Status { conditioning, saturated, fault: Some(fault) },
        }
    }
}

/// `(x_d - x; rotation error of R_d R^T)`.
fn motion_error<const N: usize>(setpoint: &Setpoint, state: &CycleState<N>) -> Vector6<f64> {
    stack(&(setpoint.position - state.position), &rotation_error(&setpoint.orientation, &state.rotation))
}

/// `Omega-bar x`.
fn project_force_axes(selection: &Selection, x: &Vector6<f64>) -> Vector6<f64> {
    let mut t = selection.to_task(x);
    for (ti, &motion) in t.iter_mut().zip(selection.motion()) {
        if motion {
            *ti = 0.0;
        }
    }
    selection.to_base(&t)
}

/// Whether every value is finite. Without short-circuiting the check vectorizes.
#[inline]
fn finite(values: &[f64]) -> bool {
    values.iter().fold(true, |ok, x| ok & x.is_finite())
}

fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Brings `torque` within `limits` by scaling its part beyond gravity compensation,
/// `torque = g + alpha (torque - g)` with the largest `alpha` in [0, 1] that fits every joint:
/// the commanded acceleration keeps its direction and only shrinks, so the arm slows down along
/// its path instead of being pushed off it. Joints that cannot even hold gravity are clamped.
/// Says which joints were at their limit.
fn scale_into_limits<const N: usize>(torque: &mut SVector<f64, N>, gravity: &SVector<f64, N>, limits: &SVector<f64, N>) -> [bool; N] {
    if (0..N).all(|i| torque[i].abs() <= limits[i]) {
        return [false; N];
    }
    let mut alpha: f64 = 1.0;
    for i in 0..N {
        let (g, d) = (gravity[i], torque[i] - gravity[i]);
        if g.abs() < limits[i] && d != 0.0 {
            // |g + alpha d| <= limit: alpha <= (limit - g sign(d)) / |d|.
            let room = (limits[i] - g * d.signum()) / d.abs();
            alpha = alpha.min(room.max(0.0));
        }
    }
    for i in 0..N {
        torque[i] = gravity[i] + alpha * (torque[i] - gravity[i]);
    }
    let mut saturated = clamp(torque, limits);
    for i in 0..N {
        // The joints that set alpha are at their limit (to rounding).
        saturated[i] |= torque[i].abs() >= limits[i] * (1.0 - 1e-12);
    }
    saturated
}

/// Clamps each joint to `+-limit` and says which were.
fn clamp<const N: usize>(torque: &mut SVector<f64, N>, limits: &SVector<f64, N>) -> [bool; N] {
    let mut saturated = [false; N];
    for i in 0..N {
        if torque[i].abs() > limits[i] {
            torque[i] = torque[i].clamp(-limits[i], limits[i]);
            saturated[i] = true;
        }
    }
    saturated
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Js10;
    use crate::{Scaled, TaskDynamics, TaskRows};
    use nalgebra::SMatrix;

    /// The documented non-singular home of the scenarios.
    const HOME_DEG: [f64; 6] = [0.0, -100.0, -150.0, 0.0, 70.0, 0.0];

    fn home() -> SVector<f64, 6> {
        SVector::from(HOME_DEG.map(f64::to_radians))
    }

    fn measurement(q: SVector<f64, 6>, qd: SVector<f64, 6>) -> Measurement<6> {
        Measurement::new(q, qd, Vector6::zeros())
    }

    fn controller() -> UnifiedController<Js10, 6> {
        UnifiedController::new(Js10::default(), Config::new(1e-3)).unwrap()
    }

    fn qd() -> SVector<f64, 6> {
        SVector::from([0.3, -0.2, 0.5, -0.1, 0.4, -0.6])
    }

    /// Omega = I: the torque is exactly `J^T (Lambda F*_motion + mu + p)`.
    #[test]
    fn omega_identity_is_pure_motion_control() {
        let mut c = controller();
        let m = measurement(home(), qd());
        let state = Js10::default().cycle(&m.q, &m.qd);
        let mut setpoint = Setpoint::hold(state.position + Vector3::new(0.01, -0.02, 0.005), state.rotation);
        setpoint.velocity = Vector3::new(0.1, 0.0, -0.1);
        setpoint.wrench = Vector6::new(100.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut m = m;
        m.wrench = Vector6::new(5.0, 1.0, -2.0, 0.1, 0.0, 0.0);
        let command = c.step(&setpoint, &m);
        let task = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &Regularization::DEFAULT).unwrap();
        let v = state.jacobian * m.qd;
        let e = Vector6::new(0.01, -0.02, 0.005, 0.0, 0.0, 0.0);
        let ed = Vector6::new(0.1, 0.0, -0.1, 0.0, 0.0, 0.0) - v;
        let star = 5e4 * e + 1e3 * ed;
        let expected: SVector<f64, 6> = state.jacobian.transpose() * (task.lambda * star + task.mu + task.p);
        assert!((command.torque - expected).norm() <= 1e-9 * expected.norm(), "{} vs {}", command.torque, expected);
        assert!(command.status.is_nominal());
    }

    /// Omega = 0: the torque is `J^T (Lambda F*_force + mu + p + F_sensor)`, no motion terms.
    #[test]
    fn omega_zero_is_pure_force_control() {
        let mut config = Config::new(1e-3);
        config.force = ForceGains::uniform(0.02, 0.5, 30.0, 100.0);
        let mut c = UnifiedController::new(Js10::default(), config).unwrap();
        c.set_selection(Selection::FORCE);
        let mut m = measurement(home(), qd());
        m.wrench = Vector6::new(3.0, -1.0, 2.0, 0.1, 0.2, -0.3);
        let state = Js10::default().cycle(&m.q, &m.qd);
        // A setpoint far away: it must not matter.
        let mut setpoint = Setpoint::hold(Vector3::new(9.0, 9.0, 9.0), Matrix3::identity());
        setpoint.wrench = Vector6::new(5.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        let command = c.step(&setpoint, &m);
        let task = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &Regularization::DEFAULT).unwrap();
        let error = setpoint.wrench - m.wrench;
        let star = 0.02 * error + 0.5 * (error * 1e-3) - 30.0 * (state.jacobian * m.qd);
        let expected: SVector<f64, 6> = state.jacobian.transpose() * (task.lambda * star + task.mu + task.p + m.wrench);
        assert!((command.torque - expected).norm() <= 1e-9 * expected.norm(), "{} vs {}", command.torque, expected);
        assert!((c.force_integral() - error * 1e-3).norm() < 1e-15);
    }

    /// In a rotated task frame, the force axis acts only along its normal and motion elsewhere.
    #[test]
    fn mixed_selection_splits_along_the_task_frame() {
        let mut config = Config::new(1e-3);
        config.force = ForceGains::uniform(0.02, 0.0, 0.0, 0.0);
        config.force_feedforward = ForceFeedforward::None;
        let normal = Vector3::new(-0.8, 0.6, 0.0);
        let mut c = UnifiedController::new(Js10::default(), config).unwrap();
        c.set_selection(Selection::force_along(&normal).unwrap());
        let m = measurement(home(), SVector::zeros());
        let state = Js10::default().cycle(&m.q, &m.qd);
        // A position error along the normal only: no motion force; a force error: along it.
        let mut setpoint = Setpoint::hold(state.position + 0.01 * normal, state.rotation);
        setpoint.wrench = Vector6::new(-8.0, 6.0, 0.0, 0.0, 0.0, 0.0);
        let command = c.step(&setpoint, &m);
        let task = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &Regularization::DEFAULT).unwrap();
        let star = 0.02 * Vector6::new(-8.0, 6.0, 0.0, 0.0, 0.0, 0.0);
        let expected: Vector6<f64> = task.lambda * star + task.mu + task.p;
        assert!((command.task_force - expected).norm() <= 1e-9 * expected.norm());
    }

    #[test]
    fn integral_is_clamped_and_frozen_while_saturated() {
        let mut config = Config::new(1e-3);
        config.force = ForceGains::uniform(0.0, 1.0, 0.0, 0.004);
        let mut c = UnifiedController::new(Js10::default(), config).unwrap();
        c.set_selection(Selection::FORCE);
        let m = measurement(home(), SVector::zeros());
        let mut setpoint = Setpoint::hold(Vector3::zeros(), Matrix3::identity());
        setpoint.wrench = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..10 {
            c.step(&setpoint, &m);
        }
        assert!((c.force_integral()[0] - 0.004).abs() < 1e-15, "{}", c.force_integral());

        // Saturated: the integral holds.
        config.torque_limits = SVector::repeat(1e-6);
        let mut c = UnifiedController::new(Js10::default(), config).unwrap();
        c.set_selection(Selection::FORCE);
        let first = c.step(&setpoint, &m);
        assert!(first.status.is_saturated() && first.torque.iter().all(|t| t.abs() <= 1e-6));
        let held = *c.force_integral();
        c.step(&setpoint, &m);
        assert_eq!(*c.force_integral(), held);
        c.set_selection(Selection::FORCE);
        assert_eq!(*c.force_integral(), Vector6::zeros());
    }

    #[test]
    fn non_finite_inputs_give_finite_fallbacks() {
        let mut c = controller();
        let good = measurement(home(), SVector::zeros());
        let state = Js10::default().cycle(&good.q, &good.qd);
        let setpoint = Setpoint::hold(state.position, state.rotation);
        c.step(&setpoint, &good);

        let mut bad = good;
        bad.q[2] = f64::NAN;
        let command = c.step(&setpoint, &bad);
        assert_eq!(command.status.fault, Some(Fault::NonFiniteJointState));
        assert!((command.torque - state.gravity).norm() < 1e-12);

        let mut bad_setpoint = setpoint;
        bad_setpoint.position.x = f64::INFINITY;
        let command = c.step(&bad_setpoint, &good);
        assert_eq!(command.status.fault, Some(Fault::NonFiniteSetpoint));
        assert!((command.torque - state.gravity).norm() < 1e-12);

        let mut noisy = good;
        noisy.wrench[0] = f64::NAN;
        let command = c.step(&setpoint, &noisy);
        assert_eq!(command.status.fault, Some(Fault::SensorHeld));
        assert!(command.torque.iter().all(|t| t.is_finite()));

        // A model that returns NaN.
        struct Broken;
        impl RobotDynamics<6> for Broken {
            fn cycle(&self, q: &SVector<f64, 6>, qd: &SVector<f64, 6>) -> CycleState<6> {
                let mut state = Js10::default().cycle(q, qd);
                state.mass_matrix[(2, 3)] = f64::NAN;
                state
            }
        }
        let mut c = UnifiedController::new(Broken, Config::new(1e-3)).unwrap();
        let command = c.step(&setpoint, &good);
        assert!(matches!(command.status.fault, Some(Fault::Model(_))), "{:?}", command.status);
        assert_eq!(command.torque, SVector::<f64, 6>::zeros());
    }

    /// A NaN or stale sample holds the last good one (same torque as with it), up to the
    /// timeout; then the force directions only damp; a fresh sample restores the law.
    #[test]
    fn sensor_faults_hold_then_degrade_then_recover() {
        let mut config = Config::new(1e-3);
        config.force = ForceGains::uniform(0.1, 1.0, 150.0, 5.0);
        config.sensor_timeout = 3;
        let mut c = UnifiedController::new(Js10::default(), config).unwrap();
        c.set_selection(Selection::force_along(&Vector3::new(-1.0, 0.0, 0.0)).unwrap());
        let mut m = measurement(home(), qd());
        let state = Js10::default().cycle(&m.q, &m.qd);
        let mut setpoint = Setpoint::hold(state.position, state.rotation);
        setpoint.wrench = Vector6::new(5.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        m.wrench = Vector6::new(4.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let fresh = c.step(&setpoint, &m);
        assert_eq!(fresh.status.fault, None);
        let integral = *c.force_integral();

        // A NaN sample: the 4 N reading is held, the integral does not move.
        let mut nan = m;
        nan.wrench[0] = f64::NAN;
        let held = c.step(&setpoint, &nan);
        assert_eq!(held.status.fault, Some(Fault::SensorHeld));
        assert_eq!(*c.force_integral(), integral);
        // Same state, same held reading: the same torque as the fresh cycle, but the integral
        // term of that cycle (one step's worth) is the only difference.
        assert!((held.torque - fresh.torque).norm() < 1e-3 * fresh.torque.norm(), "{} vs {}", held.torque, fresh.torque);

        // A stale sample older than the timeout: lost; force axis only damps.
        let mut stale = m;
        stale.wrench_age = 4;
        let lost = c.step(&setpoint, &stale);
        assert_eq!(lost.status.fault, Some(Fault::SensorLost));
        let task = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &Regularization::DEFAULT).unwrap();
        let v = state.jacobian * m.qd;
        let selection = *c.selection();
        let mut star_task = selection.to_task(&(-150.0 * v));
        let motion_star = selection.to_task(&(5e4 * Vector6::zeros() + 1e3 * (Vector6::zeros() - v)));
        for i in 0..6 {
            if selection.motion()[i] {
                star_task[i] = motion_star[i];
            }
        }
        let expected: SVector<f64, 6> = state.jacobian.transpose() * (task.lambda * selection.to_base(&star_task) + task.mu + task.p);
        assert!((lost.torque - expected).norm() <= 1e-9 * expected.norm(), "{} vs {}", lost.torque, expected);

        // NaN samples count up to the timeout too.
        let mut c2 = UnifiedController::new(Js10::default(), config).unwrap();
        let faults: Vec<_> = (0..5).map(|_| c2.step(&setpoint, &nan).status.fault).collect();
        assert_eq!(
            faults,
            [Some(Fault::SensorHeld), Some(Fault::SensorHeld), Some(Fault::SensorHeld), Some(Fault::SensorLost), Some(Fault::SensorLost)]
        );
        // A fresh sample ends it.
        assert_eq!(c2.step(&setpoint, &m).status.fault, None);
    }

    #[test]
    fn singular_configuration_gives_finite_bounded_torque() {
        let mut c = controller();
        let m = measurement(SVector::zeros(), SVector::zeros());
        let state = Js10::default().cycle(&m.q, &m.qd);
        let setpoint = Setpoint::hold(state.position + Vector3::new(0.0, 0.01, 0.0), state.rotation);
        let command = c.step(&setpoint, &m);
        assert!(command.torque.iter().all(|t| t.is_finite()) && command.torque.norm() < 1e4, "{}", command.torque);
        assert!(!command.status.conditioning.unwrap().is_regular());
    }

    #[test]
    fn torque_limits_are_set_and_clamp() {
        let limits = [40.0, 60.0, 30.0, 8.0, 4.0, f64::INFINITY];
        let config = Config::<6>::new(1e-3).with_torque_limits(&limits).unwrap();
        assert_eq!(config.torque_limits, SVector::from(limits));
        let mut c = UnifiedController::new(Js10::default(), config).unwrap();
        let m = measurement(home(), SVector::zeros());
        let state = Js10::default().cycle(&m.q, &m.qd);
        let far = Setpoint::hold(state.position + Vector3::new(0.3, 0.0, 0.0), state.rotation);
        let command = c.step(&far, &m);
        assert!(command.status.is_saturated());
        for i in 0..6 {
            assert!(command.torque[i].abs() <= config.torque_limits[i]);
        }
    }

    #[test]
    fn bad_torque_limits_name_the_joint() {
        for bad in [f64::NAN, -1.0, 0.0] {
            let mut limits = [50.0; 6];
            limits[3] = bad;
            let e = Config::<6>::new(1e-3).with_torque_limits(&limits).unwrap_err();
            assert_eq!(e.field, "torque_limits[3]", "{bad}");
            assert!(e.to_string().contains("joint 4") && e.to_string().contains("INFINITY"), "{e}");
        }
    }

    /// Scaling keeps the direction of the part beyond gravity; joints that cannot hold gravity
    /// are clamped.
    #[test]
    fn scaling_into_limits_keeps_the_direction() {
        let g = SVector::<f64, 3>::new(1.0, -2.0, 0.0);
        let limits = SVector::<f64, 3>::new(5.0, 5.0, 5.0);
        let mut t = SVector::<f64, 3>::new(11.0, -2.0, -10.0);
        let saturated = scale_into_limits(&mut t, &g, &limits);
        // d = (10, 0, -10): joint 1 allows alpha = (5 - 1) / 10, joint 3 alpha = 5 / 10.
        assert!((t - SVector::<f64, 3>::new(5.0, -2.0, -4.0)).norm() < 1e-12, "{t}");
        assert_eq!(saturated, [true, false, false]);
        let mut within = SVector::<f64, 3>::new(4.0, -4.0, 1.0);
        assert_eq!(scale_into_limits(&mut within, &g, &limits), [false; 3]);
        assert_eq!(within, SVector::<f64, 3>::new(4.0, -4.0, 1.0));
        // Gravity alone beyond joint 2's limit: clamped there, the rest still scaled.
        let heavy = SVector::<f64, 3>::new(0.0, -7.0, 0.0);
        let mut t = SVector::<f64, 3>::new(0.0, -9.0, 8.0);
        let saturated = scale_into_limits(&mut t, &heavy, &limits);
        assert!(t.iter().zip(limits.iter()).all(|(x, l)| x.abs() <= *l) && saturated[1] && saturated[2], "{t}");
    }

    #[test]
    fn invalid_configuration_names_the_field() {
        let mut config = Config::<6>::new(1e-3);
        config.motion.kv[4] = -1.0;
        assert_eq!(UnifiedController::new(Js10::default(), config).unwrap_err().field, "motion.kv[4]");
        let mut config = Config::<6>::new(0.0);
        assert_eq!(config.validate().unwrap_err().field, "period");
        config.period = 1e-3;
        config.torque_limits[1] = 0.0;
        let e = config.validate().unwrap_err();
        assert_eq!(e.field, "torque_limits[1]");
        assert!(e.to_string().contains("INFINITY"), "{e}");
    }

    /// A model scaled by (1 + e) scales Lambda, mu and p, so the torque at rest scales too.
    #[test]
    fn scaled_model_scales_the_command() {
        let m = measurement(home(), qd());
        let state = Js10::default().cycle(&m.q, &m.qd);
        let setpoint = Setpoint::hold(state.position, state.rotation);
        let mut exact = controller();
        let mut scaled = UnifiedController::new(Scaled::new(Js10::default(), 0.8).unwrap(), Config::new(1e-3)).unwrap();
        let (a, b) = (exact.step(&setpoint, &m), scaled.step(&setpoint, &m));
        assert!((b.torque - 0.8 * a.torque).norm() <= 1e-9 * a.torque.norm());
    }

    /// A redundant (7-joint) arm at one state: a symmetric positive definite A and a full-rank
    /// 6 x 7 J, which is all the null-space projection depends on.
    struct Redundant;

    impl RobotDynamics<7> for Redundant {
        fn cycle(&self, _: &SVector<f64, 7>, _: &SVector<f64, 7>) -> CycleState<7> {
            let l = SMatrix::<f64, 7, 7>::from_fn(|i, j| ((7 * i + j) as f64).sin());
            CycleState {
                mass_matrix: l * l.transpose() + SMatrix::identity(),
                bias: SVector::from_fn(|i, _| 0.1 * i as f64),
                gravity: SVector::from_fn(|i, _| (i as f64).cos()),
                position: Vector3::new(0.5, 0.1, 0.4),
                rotation: Matrix3::identity(),
                // The identity's rows plus a small coupling: rank 6.
                jacobian: SMatrix::from_fn(|i, j| 0.1 * ((7 * i + j) as f64).cos() + if i == j { 1.0 } else { 0.0 }),
                jdot_qdot: Vector6::zeros(),
            }
        }
    }

    /// The redundant case: null-space damping adds no task force.
    #[test]
    fn null_space_damping_leaves_the_task_force() {
        let q = SVector::<f64, 7>::from([0.3, 0.5, -0.2, -1.2, 0.4, 0.8, 0.1]);
        let qd = SVector::<f64, 7>::from([0.2, -0.1, 0.3, 0.1, -0.2, 0.4, 0.3]);
        let state = Redundant.cycle(&q, &qd);
        let setpoint = Setpoint::hold(state.position, state.rotation);
        let m = Measurement::new(q, qd, Vector6::zeros());
        let mut config = Config::<7>::new(1e-3);
        let mut plain = UnifiedController::new(Redundant, config).unwrap();
        config.null_space_damping = 5.0;
        let mut damped = UnifiedController::new(Redundant, config).unwrap();
        let (a, b) = (plain.step(&setpoint, &m), damped.step(&setpoint, &m));
        assert!((a.torque - b.torque).norm() > 0.1);
        let task = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &Regularization::DEFAULT).unwrap();
        let jbar_t: SMatrix<f64, 6, 7> = task.jbar_t();
        assert!((jbar_t * (b.torque - a.torque)).norm() < 1e-9, "{}", jbar_t * (b.torque - a.torque));
    }

    /// `step`'s AVX-512 build (where this CPU has it) gives the portable build's commands bit for
    /// bit, cycle after cycle, in motion and in force control, with saturation and faults.
    #[test]
    fn dispatched_step_gives_the_portable_commands_bit_for_bit() {
        let mut config = Config::new(1e-3).with_torque_limits(&[120.0, 150.0, 90.0, 40.0, 40.0, 30.0]).unwrap();
        config.force = ForceGains::uniform(0.02, 0.5, 30.0, 100.0);
        let portable_config = Config { cpu_dispatch: false, ..config };
        let (mut dispatched, mut portable) =
            (UnifiedController::new(Js10::default(), config).unwrap(), UnifiedController::new(Js10::default(), portable_config).unwrap());
        assert_eq!(dispatched.runs_avx512(), crate::cpu::has_avx512());
        assert!(!portable.runs_avx512());
        let mut x = 0.3f64;
        let mut next = move || {
            // A logistic map: deterministic, irregular, in (0, 1).
            x = 3.99 * x * (1.0 - x);
            x
        };
        let home = home();
        let hold = Js10::default().cycle(&home, &SVector::zeros());
        for cycle in 0..2000 {
            if cycle == 700 {
                let force_z = Selection::force_along(&Vector3::new(0.0, 0.0, 1.0)).unwrap();
                dispatched.set_selection(force_z);
                portable.set_selection(force_z);
            }
            let q = home + SVector::from_fn(|_, _| 0.6 * (next() - 0.5));
            let qd = SVector::from_fn(|_, _| 2.0 * (next() - 0.5));
            let wrench = Vector6::from_fn(|_, _| 20.0 * (next() - 0.5));
            let mut m = Measurement::new(q, qd, wrench);
            if cycle % 97 == 0 {
                m.wrench[2] = f64::NAN;
            }
            let mut setpoint = Setpoint::hold(hold.position + Vector3::new(0.05 * next(), -0.05 * next(), 0.02), hold.rotation);
            setpoint.wrench[2] = -10.0 * next();
            let (a, b) = (dispatched.step(&setpoint, &m), portable.step(&setpoint, &m));
            // Debug prints each f64 as the shortest text that reads back to it.
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "cycle {cycle}");
        }
    }
}
