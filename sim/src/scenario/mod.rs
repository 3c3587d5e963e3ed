//! The paper's experiments (section 4) as runnable closed-loop scenarios on the JS-10: the
//! generated dynamics in the controller, the numeric reference as the plant.
//!
//! - [`motion`]: section 4.1, the line and circle with `Kp = 5e4`, `Kv = 1e3` (eq. 18).
//! - [`robustness`]: Table 4, the same run with the controller's model scaled by `1 + e`.
//! - [`force`]: section 4.2, an approach to a wall the controller does not know, impact
//!   detection by the wrist sensor, then force control along the wall's normal.
//! - [`identification`]: the loop from a robot's logged motion back to its model: excitation,
//!   identification with noise, validation, and section 4.1 with the identified model.
//!
//! Every scenario returns its numbers and a [`Log`] of every signal (written as CSV by the CLI,
//! which also plots it). With [`RunOptions::realtime`] the loop is paced to the wall clock at the
//! control rate, and [`Timing`] reports the controller's step times and missed deadlines.

pub mod force;
pub mod identification;
pub mod motion;
pub mod robustness;

mod log;
mod timing;

pub use log::{Log, LogError};
pub use timing::Timing;

use crate::plant::{SimError, Simulator};
use crate::table_limits::{table_friction, torque_limits};
use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use controller::unified::ConfigError;
use controller::{Command, Config, Measurement, RobotDynamics, Setpoint, UnifiedController};
use std::fmt;
use std::time::{Duration, Instant};

/// The documented non-singular home of every scenario, degrees: the tool (flange z axis) points
/// straight down at (0.551, 0, 0.309) m; the 6 x 6 Jacobian's condition number is 5 there and
/// stays below 13 along the whole section 4.1 path (q5 between 70 and 99 degrees, far from the
/// wrist singularity q5 = 0 of the zero pose).
pub const HOME_DEG: [f64; 6] = [0.0, -100.0, -150.0, 0.0, 70.0, 0.0];

/// The home in radians.
pub fn home() -> Vector<6> {
    Vector::<6>::from(HOME_DEG.map(f64::to_radians))
}

/// How a scenario runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// The control period (s): 1 kHz by default.
    pub control_period: f64,
    /// The plant's integration step (s): 0.1 ms by default, ten RK4 steps per control period.
    pub physics_step: f64,
    /// Pace the loop to the wall clock at the control rate.
    pub realtime: bool,
    /// What computes the plant's forward dynamics.
    pub plant: PlantDynamics,
}

/// The plant's forward dynamics: the numeric reference by default, so that the controller's model
/// (generated code) and the plant stay independent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PlantDynamics {
    #[default]
    Numeric,
    /// The generated `forward_dynamics` of the JS-10 (about ten times faster).
    Generated,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { control_period: 1e-3, physics_step: 1e-4, realtime: false, plant: PlantDynamics::Numeric }
    }
}

/// The generated JS-10 forward dynamics with the table's constants.
fn js10_forward_dynamics(q: &[f64; 6], qd: &[f64; 6], tau: &[f64; 6]) -> [f64; 6] {
    js10_dynamics::forward_dynamics(&js10_dynamics::Constants::TABLE, q, qd, tau)
}

/// Why a scenario could not run.
#[derive(Debug)]
pub enum ScenarioError {
    Table(String),
    Config(ConfigError),
    Simulation(SimError),
    /// A scenario's own parameter (trajectory, wall, sensor) is invalid.
    Parameter(String),
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioError::Table(e) => write!(f, "the JS-10 table: {e}"),
            ScenarioError::Config(e) => write!(f, "{e}"),
            ScenarioError::Simulation(e) => write!(f, "simulation: {e}"),
            ScenarioError::Parameter(e) => write!(f, "scenario parameter: {e}"),
        }
    }
}

impl std::error::Error for ScenarioError {}

impl From<SimError> for ScenarioError {
    fn from(e: SimError) -> Self {
        ScenarioError::Simulation(e)
    }
}

impl From<ConfigError> for ScenarioError {
    fn from(e: ConfigError) -> Self {
        ScenarioError::Config(e)
    }
}

/// The JS-10 table the generated code was built from.
pub fn js10_table() -> Result<Robot, ScenarioError> {
    Robot::from_toml_str(js10_dynamics::TABLE_TOML).map(|l| l.robot).map_err(|e| ScenarioError::Table(e.to_string()))
}

/// The plant: the JS-10 table's dynamics (numeric reference or generated, `options.plant`), at
/// rest at the home.
pub fn js10_plant(options: &RunOptions) -> Result<Simulator<6>, ScenarioError> {
    let model = Model::new(&js10_table()?).map_err(|e| ScenarioError::Table(format!("{e:?}")))?;
    let sim = Simulator::new(model, home(), options.physics_step)?;
    Ok(match options.plant {
        PlantDynamics::Numeric => sim,
        PlantDynamics::Generated => sim.with_forward_dynamics(js10_forward_dynamics),
    })
}

/// The controller's configuration every scenario starts from: the control period and the JS-10
/// table's torque limits and friction (the plant's: compensated when the table has any; the
/// JS-10's has none).
fn js10_config(options: &RunOptions) -> Result<Config<6>, ScenarioError> {
    let table = js10_table()?;
    let (viscous, coulomb) = table_friction(&table)?;
    Ok(Config::new(options.control_period).with_torque_limits(&torque_limits(&table)?)?.with_friction(viscous, coulomb)?)
}

/// What a scenario's loop asks of it every control cycle.
pub(crate) trait Supervisor<R> {
    /// Changes the plant or its sensor before the cycle at `time` measures (fault injection).
    fn disturb(&mut self, _time: f64, _sim: &mut Simulator<6>) {}
    /// The setpoint for the cycle at `time`; may switch the controller's selection.
    fn setpoint(&mut self, time: f64, measurement: &Measurement<6>, controller: &mut UnifiedController<R, 6>) -> Setpoint;
    /// Records the cycle.
    fn record(&mut self, time: f64, setpoint: &Setpoint, measurement: &Measurement<6>, command: &Command<6>, sim: &Simulator<6>);
}

/// Runs the closed loop for `duration` s: measure, supervise, control, hold the torque for one
/// period. Returns the step timing.
pub(crate) fn run_loop<R: RobotDynamics<6>>(
    sim: &mut Simulator<6>,
    controller: &mut UnifiedController<R, 6>,
    duration: f64,
    options: &RunOptions,
    supervisor: &mut impl Supervisor<R>,
) -> Result<Timing, ScenarioError> {
    let period = options.control_period;
    if !(period.is_finite() && period > 0.0) {
        return Err(ScenarioError::Parameter(format!("control period {period} s: it must be finite and > 0")));
    }
    let cycles = (duration / period).round() as usize;
    let mut timing = Timing::with_capacity(cycles);
    let start = Instant::now();
    let mut pacer = Pacer::new(Duration::from_secs_f64(period));
    for k in 0..cycles {
        let time = k as f64 * period;
        supervisor.disturb(time, sim);
        let measurement = sim.measure(period);
        let setpoint = supervisor.setpoint(time, &measurement, controller);
        let before = Instant::now();
        let command = controller.step(&setpoint, &measurement);
        timing.record_step(before.elapsed());
        supervisor.record(time, &setpoint, &measurement, &command, sim);
        sim.advance(&command.torque, period)?;
        if options.realtime {
            timing.record_deadline(pacer.wait());
        }
    }
    timing.finish(start.elapsed(), cycles as f64 * period);
    Ok(timing)
}

/// Paces a loop to a fixed period on the wall clock.
///
/// It waits by spinning, as a control loop on a dedicated core does: measured here, a sleep to
/// within 200 us of the deadline let the scheduler wake the loop too late on about 0.3 % of the
/// cycles and doubled the next step's time (cold caches); spinning missed none.
///
/// An overrun (the cycle's work ended after its deadline) is counted and the schedule slips: the
/// next deadline is one period after now, so the loop does not run late cycles back to back to
/// catch up (which would hand the plant a burst of commands computed on stale timing).
pub(crate) struct Pacer {
    period: Duration,
    deadline: Instant,
}

impl Pacer {
    pub(crate) fn new(period: Duration) -> Self {
        Pacer { period, deadline: Instant::now() + period }
    }

    /// Waits for the current deadline and sets the next; returns whether it had been missed.
    pub(crate) fn wait(&mut self) -> bool {
        let (missed, until) = self.advance(Instant::now());
        while Instant::now() < until {
            std::hint::spin_loop();
        }
        missed
    }

    /// The schedule's logic at time `now`: whether the deadline was missed, and until when to
    /// wait (now, after a miss: the schedule slips to one period from now).
    fn advance(&mut self, now: Instant) -> (bool, Instant) {
        if now > self.deadline {
            self.deadline = now + self.period;
            return (true, now);
        }
        let until = self.deadline;
        self.deadline += self.period;
        (false, until)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plant on the generated forward dynamics follows the numeric one: the section 4.1 run's
    /// errors agree to far below their size.
    #[test]
    fn the_generated_plant_runs_the_motion_scenario_as_the_numeric_one() {
        let scenario = motion::MotionScenario::default();
        let numeric = motion::run(&scenario, &RunOptions::default()).unwrap();
        let generated = motion::run(&scenario, &RunOptions { plant: PlantDynamics::Generated, ..RunOptions::default() }).unwrap();
        assert!((numeric.max_error - generated.max_error).abs() < 1e-9, "{} vs {}", numeric.max_error, generated.max_error);
        assert!((numeric.rms_error - generated.rms_error).abs() < 1e-9);
    }

    /// One overrun is one miss; the schedule then slips instead of bursting to catch up.
    #[test]
    fn an_overrun_counts_once_and_the_schedule_slips() {
        let period = Duration::from_millis(1);
        let start = Instant::now();
        let mut pacer = Pacer { period, deadline: start + period };
        // On time: wait for the deadline.
        assert_eq!(pacer.advance(start + period / 2), (false, start + period));
        // A step that ends 2.5 periods late: one miss, no wait, the next deadline a period on.
        let late = start + period * 4 + period / 2;
        assert_eq!(pacer.advance(late), (true, late));
        // The following cycles are on time again and each waits its full period: no burst.
        assert_eq!(pacer.advance(late + period / 10), (false, late + period));
        assert_eq!(pacer.advance(late + period + period / 10), (false, late + period * 2));
    }

    /// With the real clock, waiting reaches the deadline.
    #[test]
    fn waiting_reaches_the_deadline() {
        let mut pacer = Pacer::new(Duration::from_millis(2));
        let start = Instant::now();
        pacer.wait();
        assert!(start.elapsed() >= Duration::from_millis(1));
    }
}
