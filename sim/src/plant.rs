//! A closed-loop simulator: the plant is the numeric reference's forward dynamics (independent of
//! the generated code the controller runs on), integrated by classical fourth-order Runge-Kutta
//! at a fixed physics step, in contact with a [`Wall`] the controller does not know, observed by
//! a [`WristSensor`].
//!
//! Joint friction (the table's `friction`, kept by the [`Model`]) opposes the motion with a
//! smoothed sign, `fv qd + fc tanh(qd / v_s)` ([`FRICTION_SMOOTHING_VELOCITY`]): see
//! [`Simulator::with_friction_smoothing`] for why and how to choose `v_s`. It applies to both
//! the numeric and the generated forward dynamics, on the torque side:
//! `qdd = A^-1 (tau - friction - b - g)`. A robot without friction integrates exactly as before.
//!
//! The controller runs at its own rate: [`Simulator::advance`] holds one torque (zero-order
//! hold) over a control period, integrated in physics steps. The contact force is evaluated in
//! every Runge-Kutta stage, so the stiff wall is integrated at the physics step, not the control
//! period.

use crate::contact::{Contact, Wall};
use crate::sensor::{SensorFault, WristSensor};
use codegen::numeric::{Model, Vector};
use controller::Measurement;
use nalgebra::{Matrix3, Vector3, Vector6};
use std::fmt;

/// Why the simulation cannot go on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimError {
    /// The applied torque holds NaN or an infinity.
    NonFiniteTorque,
    /// The plant's mass matrix is not positive definite, or the state blew up.
    Diverged { time: f64 },
    /// A step or duration that is not finite and positive.
    Step(f64),
    /// A friction smoothing velocity that is not finite and positive.
    FrictionSmoothing(f64),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::NonFiniteTorque => f.write_str("the applied joint torque is not finite"),
            SimError::Diverged { time } => {
                write!(f, "the simulation diverged at t = {time:.6} s (non-finite state or singular mass matrix)")
            }
            SimError::Step(dt) => write!(f, "time step {dt} s: it must be finite and > 0"),
            SimError::FrictionSmoothing(v) => {
                write!(f, "friction smoothing velocity {v}: it must be finite and > 0 (rad/s; {FRICTION_SMOOTHING_VELOCITY} by default)")
            }
        }
    }
}

impl std::error::Error for SimError {}

/// The default velocity (rad/s; m/s for a prismatic joint) that smooths the sign of the plant's
/// Coulomb friction, `fc tanh(qd / v_s)`: the controller's estimate uses the same
/// ([`controller::FRICTION_SMOOTHING_VELOCITY`]), 1e-2 rad/s. See
/// [`Simulator::with_friction_smoothing`].
pub const FRICTION_SMOOTHING_VELOCITY: f64 = controller::FRICTION_SMOOTHING_VELOCITY;

/// Forward dynamics `qdd(q, qd, tau)` from generated code (e.g. `js10_dynamics::forward_dynamics`
/// with the table's constants), for a plant that runs on it instead of the numeric reference.
pub type ForwardDynamics<const N: usize> = fn(&[f64; N], &[f64; N], &[f64; N]) -> [f64; N];

/// The plant, its environment and its sensor.
#[derive(Clone, Debug)]
pub struct Simulator<const N: usize> {
    model: Model<N>,
    /// `None`: the numeric reference's forward dynamics (CRBA + Cholesky).
    forward_dynamics: Option<ForwardDynamics<N>>,
    q: Vector<N>,
    qd: Vector<N>,
    time: f64,
    physics_step: f64,
    wall: Option<Wall>,
    sensor: WristSensor,
    contact: Contact,
    /// Whether any joint of the model has friction (if not, the derivative skips it).
    has_friction: bool,
    /// `v_s` of the smoothed Coulomb friction `fc tanh(qd / v_s)`.
    friction_smoothing: f64,
}

/// The plant's derivative at one state: `(qd, qdd)` and the contact there.
type Derivative<const N: usize> = (Vector<N>, Vector<N>, Contact);

impl<const N: usize> Simulator<N> {
    /// The plant `model` at rest at `q0`, integrated with `physics_step` (s), in free space with
    /// an ideal sensor.
    pub fn new(model: Model<N>, q0: Vector<N>, physics_step: f64) -> Result<Self, SimError> {
        if !(physics_step.is_finite() && physics_step > 0.0) {
            return Err(SimError::Step(physics_step));
        }
        if !q0.iter().all(|x| x.is_finite()) {
            return Err(SimError::Diverged { time: 0.0 });
        }
        let has_friction = model.joint_friction().iter().any(|f| !f.is_zero());
        Ok(Simulator {
            model,
            forward_dynamics: None,
            q: q0,
            qd: Vector::zeros(),
            time: 0.0,
            physics_step,
            wall: None,
            sensor: WristSensor::ideal(),
            contact: Contact::default(),
            has_friction,
            friction_smoothing: FRICTION_SMOOTHING_VELOCITY,
        })
    }

    pub fn with_wall(mut self, wall: Wall) -> Self {
        self.wall = Some(wall);
        self.contact = self.contact_at(&self.q.clone(), &self.qd.clone());
        self
    }

    /// The plant's joint accelerations from `f` (generated code) instead of the numeric
    /// reference; the contact's kinematics stay the model's. A non-finite result (A not positive
    /// definite) stops the run as a divergence.
    pub fn with_forward_dynamics(mut self, f: ForwardDynamics<N>) -> Self {
        self.forward_dynamics = Some(f);
        self
    }

    /// The velocity `v_s` (rad/s; m/s for a prismatic joint) that smooths the sign of the
    /// joints' Coulomb friction: `fc tanh(qd / v_s)` instead of `fc sign(qd)`
    /// ([`FRICTION_SMOOTHING_VELOCITY`], 1e-2 rad/s, by default).
    ///
    /// Why smooth: with the exact sign the right-hand side of the ODE jumps by `2 fc` wherever a
    /// joint's velocity crosses zero, and RK4's error analysis (and its fourth order) assumes a
    /// smooth one; worse, a joint that should stick (torque below `fc`) flips the sign every
    /// stage and chatters around zero velocity. The tanh is smooth, but stiff near rest: its
    /// slope `fc / v_s` acts like a viscous coefficient, and RK4 stays stable only while the
    /// physics step `h < 2.7 v_s m / fc`, with `m` the joint's smallest effective inertia
    /// (kg m^2; kg). 1e-2 rad/s keeps the default 0.1 ms step stable up to `fc / m = 270`
    /// (e.g. 24 N m on the JS-10's wrist, `A[5][5]` = 0.09 kg m^2). The price is creep: below
    /// breakaway a joint under a torque `tau < fc` slides at `v_s atanh(tau / fc)` instead of
    /// sticking (5.5 mrad/s at half of `fc`); a smaller `v_s` with a smaller step sticks harder.
    pub fn with_friction_smoothing(mut self, v_s: f64) -> Result<Self, SimError> {
        if !(v_s.is_finite() && v_s > 0.0) {
            return Err(SimError::FrictionSmoothing(v_s));
        }
        self.friction_smoothing = v_s;
        Ok(self)
    }

    /// The plant's friction torques at `qd`: `fv qd + fc tanh(qd / v_s)` per joint (the exact
    /// sign's torques are [`Model::friction`]).
    pub fn friction_torques(&self, qd: &Vector<N>) -> Vector<N> {
        let v_s = self.friction_smoothing;
        let f = self.model.joint_friction();
        Vector::<N>::from_fn(|i, _| f[i].viscous * qd[i] + f[i].coulomb * (qd[i] / v_s).tanh())
    }

    pub fn with_sensor(mut self, sensor: WristSensor) -> Self {
        self.sensor = sensor;
        self
    }

    /// Applies `torque` for `duration` s (zero-order hold), in physics steps of at most the
    /// configured one.
    pub fn advance(&mut self, torque: &Vector<N>, duration: f64) -> Result<(), SimError> {
        if !torque.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFiniteTorque);
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SimError::Step(duration));
        }
        let steps = (duration / self.physics_step).ceil().max(1.0) as usize;
        let h = duration / steps as f64;
        let start = self.time;
        for k in 0..steps {
            self.rk4(torque, h)?;
            self.time = start + (k + 1) as f64 * h;
        }
        self.contact = self.contact_at(&self.q.clone(), &self.qd.clone());
        Ok(())
    }

    fn rk4(&mut self, torque: &Vector<N>, h: f64) -> Result<(), SimError> {
        let (q, qd) = (self.q, self.qd);
        let (k1q, k1v, _) = self.derivative(&q, &qd, torque)?;
        let (k2q, k2v, _) = self.derivative(&(q + k1q * (h / 2.0)), &(qd + k1v * (h / 2.0)), torque)?;
        let (k3q, k3v, _) = self.derivative(&(q + k2q * (h / 2.0)), &(qd + k2v * (h / 2.0)), torque)?;
        let (k4q, k4v, _) = self.derivative(&(q + k3q * h), &(qd + k3v * h), torque)?;
        self.q = q + (k1q + 2.0 * k2q + 2.0 * k3q + k4q) * (h / 6.0);
        self.qd = qd + (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * (h / 6.0);
        if !self.q.iter().chain(self.qd.iter()).all(|x| x.is_finite()) {
            return Err(SimError::Diverged { time: self.time });
        }
        Ok(())
    }

    /// `A qdd + b + g = tau - friction + J_v^T f_contact`: the contact force acts at the
    /// end-effector point.
    fn derivative(&self, q: &Vector<N>, qd: &Vector<N>, torque: &Vector<N>) -> Result<Derivative<N>, SimError> {
        let contact = self.contact_at(q, qd);
        let mut tau = *torque;
        if self.has_friction {
            tau -= self.friction_torques(qd);
        }
        if contact.is_touching() {
            let j = self.model.jacobian(q);
            tau += j.fixed_rows::<3>(0).transpose() * contact.force;
        }
        let qdd = match self.forward_dynamics {
            Some(f) => Vector::from(f(&(*q).into(), &(*qd).into(), &tau.into())),
            None => self.model.forward_dynamics(q, qd, &tau).map_err(|_| SimError::Diverged { time: self.time })?,
        };
        Ok((*qd, qdd, contact))
    }

    fn contact_at(&self, q: &Vector<N>, qd: &Vector<N>) -> Contact {
        let Some(wall) = &self.wall else { return Contact::default() };
        let position = self.model.end_effector(q).translation;
        // Cheap rejection: far on the free side, no Jacobian needed.
        if wall.distance(&position) > 0.0 {
            return Contact::default();
        }
        let velocity = (self.model.jacobian(q) * qd).fixed_rows::<3>(0).into_owned();
        wall.contact(&position, &velocity)
    }

    /// What the controller measures now: the joint state and the sensor's reading of the contact
    /// wrench, `dt` s after its previous reading.
    pub fn measure(&mut self, dt: f64) -> Measurement<N> {
        let wrench = self.contact_wrench();
        let (wrench, wrench_age) = self.sensor.sample(&wrench, dt);
        Measurement { q: self.q, qd: self.qd, wrench, wrench_age }
    }

    /// Starts or ends a sensor fault (fault injection).
    pub fn inject_sensor_fault(&mut self, fault: Option<SensorFault>) {
        self.sensor.inject(fault);
    }

    /// Replaces the environment (e.g. the wall turns stiffer): takes effect from the next step.
    pub fn set_wall(&mut self, wall: Option<Wall>) {
        self.wall = wall;
        self.contact = self.contact_at(&self.q.clone(), &self.qd.clone());
    }

    /// The true wrench the end effector exerts on the wall (N; N m), base axes.
    pub fn contact_wrench(&self) -> Vector6<f64> {
        let f = -self.contact.force;
        Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
    }

    pub fn contact(&self) -> &Contact {
        &self.contact
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn q(&self) -> &Vector<N> {
        &self.q
    }

    pub fn qd(&self) -> &Vector<N> {
        &self.qd
    }

    pub fn model(&self) -> &Model<N> {
        &self.model
    }

    pub fn wall(&self) -> Option<&Wall> {
        self.wall.as_ref()
    }

    /// The true end-effector position (m) and orientation, from the plant's kinematics.
    pub fn end_effector(&self) -> (Vector3<f64>, Matrix3<f64>) {
        let t = self.model.end_effector(&self.q);
        (t.translation, t.rotation)
    }

    /// The total mechanical energy (J), for checking the integrator.
    pub fn energy(&self) -> f64 {
        self.model.kinetic_energy(&self.q, &self.qd) + self.model.potential_energy(&self.q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use codegen::model::Robot;

    fn js10() -> Model<6> {
        Model::new(&Robot::from_toml_str(js10_dynamics::TABLE_TOML).unwrap().robot).unwrap()
    }

    fn home() -> Vector<6> {
        Vector::<6>::from([0.0f64, -100.0, -150.0, 0.0, 70.0, 0.0].map(f64::to_radians))
    }

    /// Without torque and contact the arm swings freely: RK4 conserves energy.
    #[test]
    fn free_swing_conserves_energy() {
        let mut sim = Simulator::new(js10(), home(), 1e-4).unwrap();
        let e0 = sim.energy();
        for _ in 0..500 {
            sim.advance(&Vector::zeros(), 1e-3).unwrap();
        }
        assert!((sim.time() - 0.5).abs() < 1e-12);
        assert!(sim.qd().norm() > 0.1, "it fell: {}", sim.qd());
        assert!((sim.energy() - e0).abs() < 1e-6 * e0.abs().max(1.0), "{} vs {e0}", sim.energy());
    }

    /// Gravity compensation holds the arm still.
    #[test]
    fn gravity_torque_holds_the_arm() {
        let mut sim = Simulator::new(js10(), home(), 1e-4).unwrap();
        let g = sim.model().gravity_torques(&home());
        for _ in 0..100 {
            sim.advance(&g, 1e-3).unwrap();
        }
        assert!((sim.q() - home()).norm() < 1e-9 && sim.qd().norm() < 1e-9);
    }

    /// An arm held against a wall by a constant joint torque settles where the wall's spring
    /// balances it: J_v^T f = -(tau - g).
    #[test]
    fn wall_pushes_back_at_the_end_effector() {
        let model = js10();
        let (p, _) = {
            let t = model.end_effector(&home());
            (t.translation, t.rotation)
        };
        // The wall 1 mm below the end effector, normal up; push down with 5 N through J^T.
        let wall = Wall::new(p - Vector3::new(0.0, 0.0, 0.001), Vector3::z(), 2e4, 200.0).unwrap();
        let push = model.jacobian(&home()).fixed_rows::<3>(0).transpose() * Vector3::new(0.0, 0.0, -25.0);
        let mut sim = Simulator::new(model, home(), 1e-4).unwrap().with_wall(wall);
        for _ in 0..2000 {
            // Gravity compensation, the push, and joint damping to settle.
            let tau = sim.model().gravity_torques(sim.q()) + push - 2.0 * sim.qd();
            sim.advance(&tau, 1e-3).unwrap();
        }
        let contact = *sim.contact();
        assert!(contact.is_touching(), "{contact:?}");
        // Balanced in the z direction: 25 N, penetration 25 / 2e4 beyond the 1 mm gap. The arm
        // may also slide along the frictionless wall, so compare the normal force.
        assert!((contact.force.z - 25.0).abs() < 0.5, "{contact:?}");
        let reading = sim.measure(1e-3).wrench;
        assert!((reading.z + contact.force.z).abs() < 1e-12, "the sensor reads the force exerted on the wall");
    }

    /// A one-joint arm about the vertical axis (gravity along it: no gravity torque), inertia
    /// 0.5 kg m^2 about the axis, with the given friction.
    fn spinner(viscous: f64, coulomb: f64) -> Model<1> {
        let table = format!(
            "name = \"spinner\"\nconvention = \"standard\"\nangle_unit = \"rad\"\n\
             [[joints]]\nkind = \"revolute\"\nalpha = 0.0\na = 0.0\nfriction = {{ viscous = {viscous:?}, coulomb = {coulomb:?} }}\n\
             [[links]]\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = {{ xx = 0.5, yy = 0.5, zz = 0.5 }}\n"
        );
        Model::new(&Robot::from_toml_str(&table).unwrap().robot).unwrap()
    }

    /// The spinner's forward dynamics as "generated code": qdd = tau / 0.5.
    fn spinner_forward_dynamics(_: &[f64; 1], _: &[f64; 1], tau: &[f64; 1]) -> [f64; 1] {
        [tau[0] / 0.5]
    }

    /// Viscous friction alone: a coasting joint slows as `qd0 exp(-fv t / I)`, through the
    /// numeric and the generated forward dynamics alike.
    #[test]
    fn viscous_friction_decays_a_coasting_joint() {
        let (fv, inertia, qd0) = (0.8, 0.5, 2.0);
        for generated in [false, true] {
            let mut sim = Simulator::new(spinner(fv, 0.0), Vector::zeros(), 1e-4).unwrap();
            if generated {
                sim = sim.with_forward_dynamics(spinner_forward_dynamics);
            }
            sim.qd = Vector::<1>::new(qd0);
            for _ in 0..1000 {
                sim.advance(&Vector::zeros(), 1e-3).unwrap();
            }
            let expected = qd0 * (-fv * 1.0 / inertia).exp();
            assert!((sim.qd()[0] - expected).abs() < 1e-9 * expected, "generated {generated}: {} vs {expected}", sim.qd()[0]);
            let travelled = qd0 * inertia / fv * (1.0 - (-fv / inertia).exp());
            assert!((sim.q()[0] - travelled).abs() < 1e-9, "generated {generated}: {} vs {travelled}", sim.q()[0]);
        }
    }

    /// Coulomb friction alone: a torque below `fc` leaves the joint creeping at the smoothed
    /// sign's `v_s atanh(tau / fc)` (nearly still: without friction it would turn 1 rad in the
    /// second); a torque above it accelerates by `(tau - fc) / I`.
    #[test]
    fn coulomb_friction_holds_a_joint_below_breakaway() {
        let (fc, inertia) = (2.0, 0.5);
        for generated in [false, true] {
            let mut sim = Simulator::new(spinner(0.0, fc), Vector::zeros(), 1e-4).unwrap();
            if generated {
                sim = sim.with_forward_dynamics(spinner_forward_dynamics);
            }
            let tau = Vector::<1>::new(0.5 * fc);
            for _ in 0..1000 {
                sim.advance(&tau, 1e-3).unwrap();
            }
            let creep = FRICTION_SMOOTHING_VELOCITY * 0.5f64.atanh();
            assert!((sim.qd()[0] - creep).abs() < 1e-6, "generated {generated}: {} vs {creep}", sim.qd()[0]);
            assert!(sim.q()[0] > 0.0 && sim.q()[0] < creep, "generated {generated}: {}", sim.q()[0]);
        }
        // Above breakaway, once moving faster than a few v_s: (tau - fc) / I.
        let mut sim = Simulator::new(spinner(0.0, fc), Vector::zeros(), 1e-4).unwrap();
        sim.qd = Vector::<1>::new(1.0);
        let (start, tau) = (sim.qd()[0], Vector::<1>::new(3.0));
        for _ in 0..100 {
            sim.advance(&tau, 1e-3).unwrap();
        }
        let expected = start + (3.0 - fc) / inertia * 0.1;
        assert!((sim.qd()[0] - expected).abs() < 1e-9, "{} vs {expected}", sim.qd()[0]);
        // A smaller smoothing velocity creeps proportionally slower (with a step it allows).
        let mut sim = Simulator::new(spinner(0.0, fc), Vector::zeros(), 1e-5).unwrap().with_friction_smoothing(1e-3).unwrap();
        for _ in 0..200 {
            sim.advance(&Vector::<1>::new(0.5 * fc), 1e-3).unwrap();
        }
        assert!((sim.qd()[0] - 1e-3 * 0.5f64.atanh()).abs() < 1e-7, "{}", sim.qd()[0]);
        assert_eq!(
            Simulator::new(spinner(0.0, fc), Vector::zeros(), 1e-4).unwrap().with_friction_smoothing(0.0).unwrap_err(),
            SimError::FrictionSmoothing(0.0)
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert_eq!(Simulator::new(js10(), home(), 0.0).unwrap_err(), SimError::Step(0.0));
        let mut sim = Simulator::new(js10(), home(), 1e-4).unwrap();
        let mut tau = Vector::<6>::zeros();
        tau[0] = f64::NAN;
        assert_eq!(sim.advance(&tau, 1e-3), Err(SimError::NonFiniteTorque));
        assert_eq!(sim.advance(&Vector::zeros(), -1.0), Err(SimError::Step(-1.0)));
        assert!(sim.advance(&Vector::repeat(1e200), 1e-3).is_err());
    }
}
