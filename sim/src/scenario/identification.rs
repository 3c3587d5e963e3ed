//! The identification loop, end to end: a "true" JS-10 whose link parameters differ from the
//! table's by up to +-30 % (fixed seed) and which has joint friction follows an optimized
//! excitation trajectory under joint-space control (computed torque on the table's model); its
//! measured joint angles and torques, with noise, are identified; then
//! - validation: on a different trajectory, the torques the identified model predicts against
//!   the true robot's, beside the table model's;
//! - section 4.1: the paper's motion with the identified model in the controller, against the
//!   same run with the true (exact) model and with the table's, the true robot as the plant.

use super::motion::{self, MotionRun, MotionScenario};
use super::{RunOptions, ScenarioError, home, js10_table};
use crate::identification::{BaseRegressor, Identification, IdentifyOptions, theta_of};
use crate::plant::Simulator;
use crate::table_limits::torque_limits;
use crate::{Log, base_regressor};
use codegen::model::{Friction, Robot};
use codegen::numeric::{Model, Vector};
use controller::{Config, Js10};
use js10_identify::JointSeries;
use js10_identify::excitation::{FourierTrajectory, OptimizeOptions};
use js10_identify::log::JointLog;
use nalgebra::DVector;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::time::Instant;

/// The scenario's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentificationScenario {
    /// Seed of the true robot's parameters, the noise and the validation trajectory.
    pub seed: u64,
    /// The true robot's link parameters differ from the table's by up to this fraction.
    pub parameter_error: f64,
    /// Torque noise: this fraction of each joint's RMS torque (standard deviation).
    pub torque_noise: f64,
    /// Joint-angle noise, rad (standard deviation).
    pub angle_noise: f64,
    /// The excitation's period (s) and harmonics; the log covers `periods` periods at 1 kHz.
    pub period: f64,
    pub harmonics: usize,
    pub periods: usize,
    /// The zero-phase filter's cutoff (Hz).
    pub cutoff_hz: f64,
}

impl Default for IdentificationScenario {
    /// +-30 % parameters, 1 % torque noise, 1e-5 rad angle noise, a 10 s excitation of 5
    /// harmonics logged twice, 20 Hz.
    fn default() -> Self {
        IdentificationScenario {
            seed: 12,
            parameter_error: 0.3,
            torque_noise: 0.01,
            angle_noise: 1e-5,
            period: 10.0,
            harmonics: 5,
            periods: 2,
            cutoff_hz: 20.0,
        }
    }
}

/// Per joint, the RMS of the true torque and the RMS prediction errors of both models (N m).
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    pub rms_torque: [f64; 6],
    pub identified_rms_error: [f64; 6],
    pub table_rms_error: [f64; 6],
    /// Over every joint: RMS error / RMS torque, of the identified (consistent) model, of the
    /// least-squares base parameters themselves, and of the table's.
    pub identified_relative_error: f64,
    pub least_squares_relative_error: f64,
    pub table_relative_error: f64,
    /// `t`, the true torques `tau1..6`, the identified model's `id1..6` and the table's `tab1..6`.
    pub log: Log,
}

/// The outcome.
#[derive(Clone, Debug)]
pub struct IdentificationRun {
    pub scenario: IdentificationScenario,
    pub true_robot: Robot,
    /// The excitation's condition number (the regressor stacked over one period).
    pub condition_number: f64,
    pub identification: Identification,
    /// Seconds the identification (filter, least squares, realizable table) took.
    pub identification_seconds: f64,
    /// The identification log (measured q and torques, noise included).
    pub log: JointLog,
    pub validation: Validation,
    /// Per base parameter: name, true value, identified, table.
    pub parameters: Vec<(String, f64, f64, f64)>,
    /// Section 4.1 on the true robot with the true, the identified and the table model.
    pub exact: MotionRun,
    pub identified_motion: MotionRun,
    pub table_motion: MotionRun,
}

/// Runs the scenario.
pub fn run(scenario: &IdentificationScenario, options: &RunOptions) -> Result<IdentificationRun, ScenarioError> {
    let table = js10_table()?;
    let model = base_regressor!(js10_dynamics);
    let mut rng = SmallRng::seed_from_u64(scenario.seed);
    let true_robot = perturbed(&table, scenario.parameter_error, &mut rng);
    let search = OptimizeOptions { restarts: 1, evaluations: 1500, ..OptimizeOptions::default() };
    let excitation = model
        .excite(&table, scenario.period, scenario.harmonics, 1.0, 5.0, &search)
        .map_err(|e| ScenarioError::Parameter(e.to_string()))?;
    let log = excite_true_robot(&true_robot, &table, &excitation.trajectory, scenario, options, &mut rng)?;
    let start = Instant::now();
    // With noise the least-squares base parameters of a thin wrist link need not belong to any
    // realizable robot: the consistent fit gives the table the controller runs on.
    let identify = IdentifyOptions { consistent: true, cutoff_hz: scenario.cutoff_hz };
    let identification = model.identify(&table, &log, &identify).map_err(|e| ScenarioError::Parameter(e.to_string()))?;
    let identification_seconds = start.elapsed().as_secs_f64();
    let projection = model.projection();
    let (p_true, p_table) = (&projection * theta_of(&true_robot), &projection * theta_of(&table));
    let validation = validate(&model, &true_robot, &p_table, &identification, &mut rng)?;
    let parameters = (0..p_true.len()).map(|k| (model.names[k].to_string(), p_true[k], identification.beta[k], p_table[k])).collect();
    let motion = |robot: &Robot| section_4_1(&true_robot, robot, options);
    let (exact, identified_motion, table_motion) = (motion(&true_robot)?, motion(&identification.robot)?, motion(&table)?);
    Ok(IdentificationRun {
        scenario: *scenario,
        true_robot,
        condition_number: excitation.condition_number,
        identification,
        identification_seconds,
        log,
        validation,
        parameters,
        exact,
        identified_motion,
        table_motion,
    })
}

/// The table with every non-zero link parameter (mass, centre of mass, principal inertia)
/// scaled by a factor in `1 +- error`, and friction and a rotor inertia on every joint. Zeros stay zeros (they are
/// the generated code's structure); the inertia about the centre of mass is scaled as a whole,
/// so it stays physically consistent.
fn perturbed(table: &Robot, error: f64, rng: &mut SmallRng) -> Robot {
    let mut robot = table.clone();
    let factor = |rng: &mut SmallRng| 1.0 + rng.gen_range(-error..=error);
    for (link, joint) in robot.links.iter_mut().zip(robot.joints.iter_mut()) {
        link.mass *= factor(rng);
        link.com = link.com.map(|c| c * factor(rng));
        link.inertia *= factor(rng);
        // Friction a few percent of the joint's torque limit, and a rotor (the table has none),
        // both scaled with the joint: the wrist's are small.
        let scale = joint.limits.torque.unwrap_or(10.0);
        joint.friction = Friction { viscous: scale * rng.gen_range(0.002..0.01), coulomb: scale * rng.gen_range(0.005..0.02) };
        (joint.rotor_inertia, joint.gear_ratio) = (Some(scale * rng.gen_range(2e-4..1e-3)), Some(1.0));
    }
    robot
}

/// The true robot follows the excitation under computed-torque control on the table's model;
/// returns the log of measured angles (noise `angle_noise`) and motor torques (noise
/// `torque_noise` x each joint's RMS torque).
fn excite_true_robot(
    true_robot: &Robot,
    table: &Robot,
    trajectory: &FourierTrajectory,
    scenario: &IdentificationScenario,
    options: &RunOptions,
    rng: &mut SmallRng,
) -> Result<JointLog, ScenarioError> {
    let plant = numeric_model(true_robot)?;
    let start = trajectory.state(0.0);
    let mut sim = Simulator::new(plant, Vector::<6>::from_column_slice(&start.q), options.physics_step)?;
    let k = js10_dynamics::Constants::from_parameters(&js10_parameters(table));
    let limits: [f64; 6] = torque_limits(table)?;
    let (kp, kd) = (400.0, 40.0);
    let period = options.control_period;
    let rows = (scenario.periods as f64 * scenario.period / period).round() as usize;
    let (mut t, mut q, mut tau) = (Vec::with_capacity(rows), Vec::with_capacity(rows * 6), Vec::with_capacity(rows * 6));
    for step in 0..rows {
        let time = step as f64 * period;
        let desired = trajectory.state(time);
        let (qm, qdm) = (*sim.q(), *sim.qd());
        let d = js10_dynamics::dynamics(&k, &qm.into(), &qdm.into());
        let reference: [f64; 6] = std::array::from_fn(|j| desired.qdd[j] + kp * (desired.q[j] - qm[j]) + kd * (desired.qd[j] - qdm[j]));
        let command: [f64; 6] = std::array::from_fn(|i| {
            let inertial: f64 = (0..6).map(|j| d.mass_matrix[i][j] * reference[j]).sum();
            (inertial + d.bias[i] + d.gravity[i]).clamp(-limits[i], limits[i])
        });
        t.push(time);
        q.extend(qm.iter().map(|v| v + scenario.angle_noise * gaussian(rng)));
        tau.extend(command);
        sim.advance(&Vector::<6>::from(command), period)?;
    }
    add_torque_noise(&mut tau, scenario.torque_noise, rng);
    let series =
        |v: Vec<f64>| JointSeries::from_flat(6, v).ok_or_else(|| ScenarioError::Parameter("a log column of the wrong length".into()));
    JointLog::new(t, series(q)?, series(tau)?, None, None).map_err(|e| ScenarioError::Parameter(e.to_string()))
}

/// Adds noise of `fraction` times each joint's RMS torque (row-major `tau`, 6 per sample).
fn add_torque_noise(tau: &mut [f64], fraction: f64, rng: &mut SmallRng) {
    let rows = (tau.len() / 6).max(1) as f64;
    let rms: [f64; 6] = std::array::from_fn(|i| (tau.iter().skip(i).step_by(6).map(|v| v * v).sum::<f64>() / rows).sqrt());
    for (k, v) in tau.iter_mut().enumerate() {
        *v += fraction * rms[k % 6] * gaussian(rng);
    }
}

/// A standard normal sample (Box-Muller).
fn gaussian(rng: &mut SmallRng) -> f64 {
    let (u, v): (f64, f64) = (rng.gen_range(f64::EPSILON..1.0), rng.gen_range(0.0..1.0));
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// The torques of a validation trajectory (a different Fourier series, 10 s at 100 Hz): the
/// true robot's (RNEA + friction) against `Y beta` with the identified and the table's `beta`.
fn validate<const B: usize>(
    model: &BaseRegressor<6, B>,
    true_robot: &Robot,
    beta_table: &DVector<f64>,
    identification: &Identification,
    rng: &mut SmallRng,
) -> Result<Validation, ScenarioError> {
    let truth = numeric_model(true_robot)?;
    let trajectory = validation_trajectory(rng)?;
    let mut columns = vec!["t".to_string()];
    for prefix in ["tau", "id", "tab"] {
        columns.extend((1..=6).map(|i| format!("{prefix}{i}")));
    }
    let mut log = Log::new(columns.iter().map(String::as_str));
    let (mut square, mut id_square, mut tab_square, mut ls_square) = ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6]);
    let samples = 1000;
    for k in 0..samples {
        let time = k as f64 * 0.01;
        let s = trajectory.state(time);
        let v = |x: &[f64]| Vector::<6>::from_column_slice(x);
        let tau = truth.joint_torques(&v(&s.q), &v(&s.qd), &v(&s.qdd));
        let y = model.matrix(&s.q, &s.qd, &s.qdd);
        let (id, tab, ls) = (&y * &identification.beta, &y * beta_table, &y * &identification.estimate.beta);
        let mut row = vec![time];
        row.extend(tau.iter().chain(id.iter()).chain(tab.iter()));
        log.push(&row);
        for i in 0..6 {
            square[i] += tau[i] * tau[i];
            id_square[i] += (id[i] - tau[i]).powi(2);
            tab_square[i] += (tab[i] - tau[i]).powi(2);
            ls_square[i] += (ls[i] - tau[i]).powi(2);
        }
    }
    let rms = |x: [f64; 6]| x.map(|v| (v / samples as f64).sqrt());
    let relative = |e: [f64; 6]| (e.iter().sum::<f64>() / square.iter().sum::<f64>()).sqrt();
    Ok(Validation {
        rms_torque: rms(square),
        identified_rms_error: rms(id_square),
        table_rms_error: rms(tab_square),
        identified_relative_error: relative(id_square),
        least_squares_relative_error: relative(ls_square),
        table_relative_error: relative(tab_square),
        log,
    })
}

/// A 10 s Fourier series with random coefficients (3 harmonics), unlike the excitation.
fn validation_trajectory(rng: &mut SmallRng) -> Result<FourierTrajectory, ScenarioError> {
    let coefficients =
        |rng: &mut SmallRng| -> Vec<Vec<f64>> { (0..6).map(|_| (0..3).map(|_| rng.gen_range(-0.4..0.4)).collect()).collect() };
    let (a, b) = (coefficients(rng), coefficients(rng));
    let q0 = home().iter().map(|v| v + rng.gen_range(-0.2..0.2)).collect();
    FourierTrajectory::new(10.0, q0, a, b).map_err(|e| ScenarioError::Parameter(e.to_string()))
}

/// Section 4.1 on the true robot, the controller's model (and friction compensation) from `model`.
fn section_4_1(true_robot: &Robot, model: &Robot, options: &RunOptions) -> Result<MotionRun, ScenarioError> {
    let plant = numeric_model(true_robot)?;
    let sim = Simulator::new(plant, home(), options.physics_step)?;
    let controller_model = Js10 { constants: js10_dynamics::Constants::from_parameters(&js10_parameters(model)) };
    let friction = |f: fn(&Friction) -> f64| -> [f64; 6] { std::array::from_fn(|i| f(&model.joints[i].friction)) };
    let config = Config::new(options.control_period)
        .with_torque_limits(&torque_limits(model)?)?
        .with_friction(friction(|f| f.viscous), friction(|f| f.coulomb))?;
    motion::run_on(&MotionScenario::default(), options, sim, controller_model, config)
}

/// The numeric reference of a 6-joint robot (the true robot: plant and validation oracle).
fn numeric_model(robot: &Robot) -> Result<Model<6>, ScenarioError> {
    Model::<6>::new(robot).map_err(|e| ScenarioError::Table(format!("{e:?}")))
}

/// A robot's parameters in the generated JS-10 module's form.
pub fn js10_parameters(robot: &Robot) -> js10_dynamics::Parameters {
    let mut p = js10_dynamics::Parameters::TABLE;
    for ((l, link), joint) in p.links.iter_mut().zip(&robot.links).zip(&robot.joints) {
        let t = &link.inertia;
        (l.mass, l.com) = (link.mass, [link.com.x, link.com.y, link.com.z]);
        l.inertia = [t[(0, 0)], t[(1, 1)], t[(2, 2)], t[(0, 1)], t[(0, 2)], t[(1, 2)]];
        (l.rotor_inertia, l.gear_ratio) = (joint.rotor_inertia.unwrap_or(0.0), joint.gear_ratio.unwrap_or(1.0));
        (l.viscous_friction, l.coulomb_friction) = (joint.friction.viscous, joint.friction.coulomb);
    }
    p
}
