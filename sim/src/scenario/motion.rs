//! Section 4.1: from the home to (0.4, 0.3, 0.4) m in 1 s, then the circle centred at
//! (0.4, 0.1, 0.4) m, radius 0.2 m, in the x-y plane in 2 s; LSPB profiles; orientation held;
//! `Kp = 5.0e4`, `Kv = 1.0e3` without acceleration feedforward (eq. 18).

use super::{RunOptions, ScenarioError, Supervisor, Timing, js10_config, js10_plant, run_loop};
use crate::Log;
use crate::plant::Simulator;
use controller::rotation::rotation_error;
use controller::trajectory::Trajectory;
use controller::{Command, Conditioning, Config, Js10, Measurement, MotionGains, RobotDynamics, Scaled, Setpoint, UnifiedController};
use nalgebra::Matrix3;

/// How long the arm is held at the end of the path after the trajectory (s), to show it settles.
pub const HOLD_AFTER: f64 = 0.25;

/// The motion scenario's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionScenario {
    /// The controller's model is the generated JS-10 scaled by `1 + mismatch` (0: exact).
    pub mismatch: f64,
    pub gains: MotionGains,
    /// Replaces the table's torque limits (N m), e.g. to provoke saturation.
    pub torque_limits: Option<[f64; 6]>,
}

impl Default for MotionScenario {
    /// The paper's: exact model, eq. 18 gains.
    fn default() -> Self {
        MotionScenario { mismatch: 0.0, gains: MotionGains::PAPER, torque_limits: None }
    }
}

/// The outcome of one run.
#[derive(Clone, Debug)]
pub struct MotionRun {
    pub scenario: MotionScenario,
    /// The largest and the RMS distance between the reference and the plant's end effector over
    /// the trajectory (m).
    pub max_error: f64,
    pub rms_error: f64,
    /// The largest orientation error (rad).
    pub max_orientation_error: f64,
    /// The largest joint torque magnitude per joint (N m).
    pub peak_torque: [f64; 6],
    /// Cycles on which a torque was clamped, and on which the controller reported a fault.
    pub saturated_cycles: usize,
    pub fault_cycles: usize,
    pub log: Log,
    pub timing: Timing,
}

impl MotionRun {
    /// Every logged value finite.
    pub fn is_finite(&self) -> bool {
        self.log.iter_rows().all(|row| row.iter().all(|v| v.is_finite()))
    }
}

/// Runs the scenario.
pub fn run(scenario: &MotionScenario, options: &RunOptions) -> Result<MotionRun, ScenarioError> {
    run_with(scenario, Js10::default(), options)
}

/// Runs the scenario with another controller model of the JS-10 (e.g. a pruned one, see the
/// CLI's `simulate motion --prune`), scaled by `1 + mismatch` as [`run`]'s.
pub fn run_with<R: RobotDynamics<6>>(scenario: &MotionScenario, model: R, options: &RunOptions) -> Result<MotionRun, ScenarioError> {
    let model = Scaled::new(model, 1.0 + scenario.mismatch)
        .ok_or_else(|| ScenarioError::Parameter(format!("mismatch {}: 1 + e must be > 0", scenario.mismatch)))?;
    run_on(scenario, options, js10_plant(options)?, model, js10_config(options)?)
}

/// Runs the scenario on another plant (a JS-10 whose parameters differ from the table's) with
/// another controller model and configuration (its friction compensation, say); the scenario's
/// gains and torque limits replace the configuration's.
pub fn run_on<R: RobotDynamics<6>>(
    scenario: &MotionScenario,
    options: &RunOptions,
    mut sim: Simulator<6>,
    model: R,
    mut config: Config<6>,
) -> Result<MotionRun, ScenarioError> {
    config.motion = scenario.gains;
    if let Some(limits) = scenario.torque_limits {
        config = config.with_torque_limits(&limits)?;
    }
    let mut controller = UnifiedController::new(model, config)?;

    let (start, orientation) = sim.end_effector();
    let trajectory = Trajectory::paper_section_4_1(start).map_err(|e| ScenarioError::Parameter(e.to_string()))?;
    let mut supervisor = Tracker::new(trajectory, orientation);
    let duration = supervisor.trajectory.duration() + HOLD_AFTER;
    let timing = run_loop(&mut sim, &mut controller, duration, options, &mut supervisor)?;

    let n = supervisor.errors.len().max(1) as f64;
    Ok(MotionRun {
        scenario: *scenario,
        max_error: supervisor.errors.iter().fold(0.0, |m, &e| f64::max(m, e)),
        rms_error: (supervisor.errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        max_orientation_error: supervisor.max_orientation_error,
        peak_torque: supervisor.peak_torque,
        saturated_cycles: supervisor.saturated,
        fault_cycles: supervisor.faults,
        log: supervisor.log,
        timing,
    })
}

/// Plays the trajectory and logs it.
struct Tracker {
    trajectory: Trajectory,
    orientation: Matrix3<f64>,
    errors: Vec<f64>,
    max_orientation_error: f64,
    peak_torque: [f64; 6],
    saturated: usize,
    faults: usize,
    log: Log,
}

/// The motion log's columns. `q1..q6` (rad), the plant's joint positions, are what the results
/// page replays the arm from.
pub const COLUMNS: [&str; 27] = [
    "t",
    "x_d",
    "y_d",
    "z_d",
    "x",
    "y",
    "z",
    "e_x",
    "e_y",
    "e_z",
    "e",
    "e_rot",
    "tau1",
    "tau2",
    "tau3",
    "tau4",
    "tau5",
    "tau6",
    "saturated",
    "condition",
    "fault",
    "q1",
    "q2",
    "q3",
    "q4",
    "q5",
    "q6",
];

impl Tracker {
    fn new(trajectory: Trajectory, orientation: Matrix3<f64>) -> Self {
        let rows = ((trajectory.duration() + HOLD_AFTER) * 1e3) as usize;
        let mut log = Log::new(COLUMNS);
        log.reserve(rows);
        Tracker {
            trajectory,
            orientation,
            errors: Vec::with_capacity(rows),
            max_orientation_error: 0.0,
            peak_torque: [0.0; 6],
            saturated: 0,
            faults: 0,
            log,
        }
    }
}

impl<R: RobotDynamics<6>> Supervisor<R> for Tracker {
    fn setpoint(&mut self, time: f64, _: &Measurement<6>, _: &mut UnifiedController<R, 6>) -> Setpoint {
        let (position, velocity, acceleration) = self.trajectory.sample(time);
        Setpoint { velocity, acceleration, ..Setpoint::hold(position, self.orientation) }
    }

    fn record(&mut self, time: f64, setpoint: &Setpoint, _: &Measurement<6>, command: &Command<6>, sim: &Simulator<6>) {
        // The error of the plant's true end effector, not of the controller's model.
        let (x, rotation) = sim.end_effector();
        let e = setpoint.position - x;
        let e_rot = rotation_error(&setpoint.orientation, &rotation).norm();
        self.errors.push(e.norm());
        self.max_orientation_error = self.max_orientation_error.max(e_rot);
        for (peak, t) in self.peak_torque.iter_mut().zip(command.torque.iter()) {
            *peak = peak.max(t.abs());
        }
        self.saturated += command.status.is_saturated() as usize;
        self.faults += command.status.fault.is_some() as usize;
        let condition = match command.status.conditioning {
            Some(Conditioning::Regular { condition } | Conditioning::Damped { condition, .. }) => condition,
            _ => f64::INFINITY,
        };
        let (tau, q) = (command.torque, sim.q());
        let p = setpoint.position;
        self.log.push(&[
            time,
            p.x,
            p.y,
            p.z,
            x.x,
            x.y,
            x.z,
            e.x,
            e.y,
            e.z,
            e.norm(),
            e_rot,
            tau[0],
            tau[1],
            tau[2],
            tau[3],
            tau[4],
            tau[5],
            command.status.is_saturated() as u8 as f64,
            condition,
            command.status.fault.is_some() as u8 as f64,
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            q[5],
        ]);
    }
}
