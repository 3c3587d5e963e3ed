//! Section 4.2: motion control along a straight line toward a wall the controller does not know;
//! the wrist sensor detects the impact; the wall's normal (estimated from the measured force)
//! switches to force control, which regulates the contact force to a setpoint below 10 N while
//! the other directions hold the impact position and the orientation.

use super::{RunOptions, ScenarioError, Supervisor, Timing, js10_config, js10_plant, run_loop};
use crate::Log;
use crate::contact::Wall;
use crate::plant::Simulator;
use crate::sensor::{Impact, ImpactDetector, SensorFault, WristSensor};
use controller::trajectory::LinearMove;
use controller::unified::Fault;
use controller::{Command, ForceGains, Js10, Measurement, RobotDynamics, Selection, Setpoint, UnifiedController};
use nalgebra::{Matrix3, Vector3, Vector6};

/// The force scenario's parameters. The wall, the sensor's noise and the approach are the
/// simulator's; the controller only gets the gains, the threshold and the setpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceScenario {
    /// The wall: a point on it relative to the home position (m), its outward normal, stiffness
    /// (N/m) and damping (N s/m).
    pub wall_offset: Vector3<f64>,
    pub wall_normal: Vector3<f64>,
    pub wall_stiffness: f64,
    pub wall_damping: f64,
    /// The approach: a straight line from the home along `approach` (m; it ends behind the wall)
    /// in `approach_time` s, LSPB with blends of a fifth of the time.
    pub approach: Vector3<f64>,
    pub approach_time: f64,
    /// The whole run (s).
    pub duration: f64,
    /// The contact force to regulate (N) and the limit it must stay under after the impact
    /// transient (N).
    pub force_setpoint: f64,
    pub force_limit: f64,
    /// Impact detection threshold on the measured force (N).
    pub impact_threshold: f64,
    /// Sensor noise (N; N m standard deviations), low-pass cutoff (Hz), seed.
    pub sensor_noise: (f64, f64),
    pub sensor_cutoff: Option<f64>,
    pub seed: u64,
    pub force_gains: ForceGains,
    /// Faults injected into the loop (none by default).
    pub faults: FaultPlan,
}

/// Faults to inject into the force scenario, each at a time after the start (s).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FaultPlan {
    /// The sensor fails from `start` for `duration` s.
    pub sensor: Option<SensorOutage>,
    /// The wall's stiffness becomes `stiffness` (N/m) at `time` (s): another material.
    pub wall_stiffness: Option<(f64, f64)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorOutage {
    pub fault: SensorFault,
    pub start: f64,
    pub duration: f64,
}

impl Default for ForceScenario {
    /// A wall 8 cm in front of the home, turned 15 degrees about the vertical, as stiff as 20
    /// N/mm; approached at 6.25 cm/s (cruise); 5 N setpoint under a 10 N limit; 0.05 N sensor
    /// noise filtered at 100 Hz; detection at 2 N.
    ///
    /// Gains: with the contact force cancelled by the sensor feedforward, the normal direction
    /// obeys `d'' = kp (F_d - k_w d) + ki int(..) - kv d'`: on a 2e4 N/m wall, `kp = 0.1` gives
    /// 45 rad/s and `kv = 150` a damping ratio of 1.7, so the impact is absorbed without a
    /// rebound; `ki = 1.0` removes the steady-state error in a few tenths of a second.
    fn default() -> Self {
        let angle = 15f64.to_radians();
        ForceScenario {
            wall_offset: Vector3::new(0.08, 0.0, 0.0),
            wall_normal: Vector3::new(-angle.cos(), angle.sin(), 0.0),
            wall_stiffness: 2.0e4,
            wall_damping: 20.0,
            approach: Vector3::new(0.15, 0.0, 0.0),
            approach_time: 3.0,
            duration: 4.0,
            force_setpoint: 5.0,
            force_limit: 10.0,
            impact_threshold: 2.0,
            sensor_noise: (0.05, 0.005),
            sensor_cutoff: Some(100.0),
            seed: 1,
            force_gains: ForceGains {
                kp: Vector6::repeat(0.1),
                ki: Vector6::repeat(1.0),
                kv: Vector6::repeat(150.0),
                integral_limit: Vector6::repeat(5.0),
            },
            faults: FaultPlan::default(),
        }
    }
}

/// The outcome.
#[derive(Clone, Debug)]
pub struct ForceRun {
    pub scenario: ForceScenario,
    /// What the detector saw (None: the arm never touched the wall).
    pub impact: Option<Impact>,
    /// The angle between the estimated and the true wall normal (rad).
    pub normal_error: f64,
    /// The largest true contact force (N).
    pub peak_force: f64,
    /// When the impact transient ends (s): the first time after the peak that the force is back
    /// under the setpoint (the rebound of the impact is over), or the peak itself if it is within
    /// 5 % of the setpoint. None if it never is.
    pub transient_end: Option<f64>,
    /// The largest true contact force after the transient (N): it must stay under the limit.
    pub max_force_after_transient: f64,
    /// From the impact until the force stays within 5 % of the setpoint (s).
    pub settle_time: Option<f64>,
    /// The mean true force over the last 0.5 s minus the setpoint (N).
    pub steady_state_error: f64,
    /// The mean and the largest penetration into the wall after the impact (m).
    pub steady_state_penetration: f64,
    pub max_penetration: f64,
    /// The largest drift along the wall from the impact position (m).
    pub tangential_drift: f64,
    pub saturated_cycles: usize,
    pub fault_cycles: usize,
    /// Cycles on which the controller held the last good sensor sample, and on which it had
    /// lost the sensor (force directions only damping).
    pub sensor_held_cycles: usize,
    pub sensor_lost_cycles: usize,
    /// The wall the arm touched (its geometry; the stiffness is the final one if a fault plan
    /// changed it).
    pub wall: Wall,
    pub log: Log,
    pub timing: Timing,
}

impl ForceRun {
    /// Every logged signal finite, but for the raw sensor reading `f_meas`, which records an
    /// injected NaN sample as it came.
    pub fn is_finite(&self) -> bool {
        let raw = self.log.columns().iter().position(|c| c == "f_meas");
        self.log.iter_rows().all(|row| row.iter().enumerate().all(|(i, v)| Some(i) == raw || v.is_finite()))
    }
}

/// The force log's columns. `f_n` is the true force along the wall's normal, `f_meas` the
/// sensor's reading along the estimated normal (0 before the impact), `phase` 0 approach, 1 force
/// control. `q1..q6` (rad) are the plant's joint positions and `f_x, f_y, f_z` (N, base axes) the
/// wall's force on the end effector: what the results page replays.
pub const COLUMNS: [&str; 29] = [
    "t",
    "phase",
    "x",
    "y",
    "z",
    "x_d",
    "y_d",
    "z_d",
    "f_n",
    "f_meas",
    "f_d",
    "penetration",
    "drift",
    "tau1",
    "tau2",
    "tau3",
    "tau4",
    "tau5",
    "tau6",
    "saturated",
    "q1",
    "q2",
    "q3",
    "q4",
    "q5",
    "q6",
    "f_x",
    "f_y",
    "f_z",
];

pub fn run(scenario: &ForceScenario, options: &RunOptions) -> Result<ForceRun, ScenarioError> {
    let parameter = |e: &dyn std::fmt::Display| ScenarioError::Parameter(e.to_string());
    let sim = js10_plant(options)?;
    let (home, orientation) = sim.end_effector();
    let wall = Wall::new(home + scenario.wall_offset, scenario.wall_normal, scenario.wall_stiffness, scenario.wall_damping)
        .map_err(|e| parameter(&e))?;
    let (force_noise, moment_noise) = scenario.sensor_noise;
    let sensor = WristSensor::new(force_noise, moment_noise, scenario.sensor_cutoff, scenario.seed)
        .ok_or_else(|| ScenarioError::Parameter("sensor noise and cutoff must be finite, >= 0 (cutoff > 0)".into()))?;
    let detector = ImpactDetector::new(scenario.impact_threshold)
        .ok_or_else(|| ScenarioError::Parameter(format!("impact threshold {} N: it must be finite and > 0", scenario.impact_threshold)))?;
    if !(scenario.force_setpoint > 0.0 && scenario.force_setpoint < scenario.force_limit) {
        return Err(ScenarioError::Parameter(format!(
            "force setpoint {} N: it must be > 0 and below the limit {} N",
            scenario.force_setpoint, scenario.force_limit
        )));
    }
    let approach =
        LinearMove::new(home, home + scenario.approach, scenario.approach_time, 0.2 * scenario.approach_time).map_err(|e| parameter(&e))?;
    let mut sim = sim.with_wall(wall).with_sensor(sensor);

    let mut config = js10_config(options)?;
    config.force = scenario.force_gains;
    let mut controller = UnifiedController::new(Js10::default(), config)?;

    // The changed wall is built (and checked) once, here; the supervisor swaps it in on time.
    let changed_wall = match scenario.faults.wall_stiffness {
        Some((at, k)) => Some((at, Wall::new(*wall.point(), wall.normal().into_inner(), k, wall.damping()).map_err(|e| parameter(&e))?)),
        None => None,
    };
    let mut supervisor = Contact::new(scenario, approach, orientation, detector, wall, changed_wall);
    let timing = run_loop(&mut sim, &mut controller, scenario.duration, options, &mut supervisor)?;
    Ok(supervisor.finish(scenario, timing))
}

/// Approach, detect, switch, regulate; and the log.
struct Contact {
    approach: LinearMove,
    orientation: Matrix3<f64>,
    detector: ImpactDetector,
    wall: Wall,
    force_setpoint: f64,
    /// After the impact: the position held along the wall and the estimated normal.
    contact: Option<(Vector3<f64>, Vector3<f64>)>,
    sensor_outage: Option<SensorOutage>,
    /// The wall that replaces `wall` at the given time (s), once.
    changed_wall: Option<(f64, Wall)>,
    saturated: usize,
    faults: usize,
    held: usize,
    lost: usize,
    log: Log,
}

impl Contact {
    fn new(
        scenario: &ForceScenario,
        approach: LinearMove,
        orientation: Matrix3<f64>,
        detector: ImpactDetector,
        wall: Wall,
        changed_wall: Option<(f64, Wall)>,
    ) -> Self {
        let mut log = Log::new(COLUMNS);
        log.reserve((scenario.duration * 1e3) as usize);
        Contact {
            approach,
            orientation,
            detector,
            wall,
            force_setpoint: scenario.force_setpoint,
            contact: None,
            sensor_outage: scenario.faults.sensor,
            changed_wall,
            saturated: 0,
            faults: 0,
            held: 0,
            lost: 0,
            log,
        }
    }

    fn finish(self, scenario: &ForceScenario, timing: Timing) -> ForceRun {
        let column = |name| self.log.column(name).unwrap_or_default();
        let (t, f, penetration, drift, phase) = (column("t"), column("f_n"), column("penetration"), column("drift"), column("phase"));
        let impact = self.detector.impact().copied();
        let normal_error = impact.map_or(f64::NAN, |i| i.normal.angle(&self.wall.normal().into_inner()));
        let (peak_index, peak_force) = f.iter().copied().enumerate().fold((0, 0.0), |best, (i, x)| if x > best.1 { (i, x) } else { best });
        // A peak within the settling band is no transient at all.
        let transient = if peak_force <= 1.05 * scenario.force_setpoint {
            Some(peak_index)
        } else {
            (peak_index..f.len()).find(|&i| f[i] < scenario.force_setpoint)
        };
        let max_after = transient.map_or(f64::INFINITY, |i| f[i..].iter().copied().fold(0.0, f64::max));
        let band = 0.05 * scenario.force_setpoint;
        let settle = impact.and_then(|hit| {
            let last_out = (0..f.len()).rev().find(|&i| (f[i] - scenario.force_setpoint).abs() > band)?;
            (last_out + 1 < f.len()).then(|| t[last_out + 1] - hit.time)
        });
        let tail: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= scenario.duration - 0.5).collect();
        let mean = |v: &[f64]| tail.iter().map(|&i| v[i]).sum::<f64>() / tail.len().max(1) as f64;
        let in_contact: Vec<usize> = (0..t.len()).filter(|&i| phase[i] > 0.5).collect();
        ForceRun {
            scenario: *scenario,
            impact,
            normal_error,
            peak_force,
            transient_end: transient.map(|i| t[i]),
            max_force_after_transient: max_after,
            settle_time: settle,
            steady_state_error: mean(&f) - scenario.force_setpoint,
            steady_state_penetration: mean(&penetration),
            max_penetration: penetration.iter().copied().fold(0.0, f64::max),
            tangential_drift: in_contact.iter().map(|&i| drift[i]).fold(0.0, f64::max),
            saturated_cycles: self.saturated,
            fault_cycles: self.faults,
            sensor_held_cycles: self.held,
            sensor_lost_cycles: self.lost,
            wall: self.wall,
            log: self.log,
            timing,
        }
    }
}

impl<R: RobotDynamics<6>> Supervisor<R> for Contact {
    fn disturb(&mut self, time: f64, sim: &mut Simulator<6>) {
        if let Some(outage) = self.sensor_outage {
            let active = time >= outage.start && time < outage.start + outage.duration;
            sim.inject_sensor_fault(active.then_some(outage.fault));
        }
        if let Some((at, wall)) = self.changed_wall
            && time >= at
        {
            // The supervisor's copy is what the log measures against.
            self.wall = wall;
            sim.set_wall(Some(wall));
            self.changed_wall = None;
        }
    }

    fn setpoint(&mut self, time: f64, measurement: &Measurement<6>, controller: &mut UnifiedController<R, 6>) -> Setpoint {
        if self.contact.is_none()
            && let Some(impact) = self.detector.update(time, &measurement.wrench)
        {
            // Hold where the controller's own kinematics say the end effector is now.
            let here = controller.model().cycle(&measurement.q, &measurement.qd).position;
            if let Some(selection) = Selection::force_along(&impact.normal) {
                controller.set_selection(selection);
                self.contact = Some((here, impact.normal));
            }
        }
        match self.contact {
            None => {
                let (position, velocity, acceleration) = self.approach.sample(time);
                Setpoint { velocity, acceleration, ..Setpoint::hold(position, self.orientation) }
            }
            Some((here, normal)) => {
                // Push into the wall: the end effector exerts the force against the normal.
                let f = -self.force_setpoint * normal;
                Setpoint { wrench: Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0), ..Setpoint::hold(here, self.orientation) }
            }
        }
    }

    fn record(&mut self, time: f64, setpoint: &Setpoint, measurement: &Measurement<6>, command: &Command<6>, sim: &Simulator<6>) {
        let (x, _) = sim.end_effector();
        let contact = sim.contact();
        let true_normal = self.wall.normal().into_inner();
        let f_n = contact.force.dot(&true_normal);
        let (phase, f_meas, f_d, drift) = match self.contact {
            None => (0.0, 0.0, 0.0, 0.0),
            Some((here, normal)) => {
                let offset = x - here;
                let along = offset - offset.dot(&true_normal) * true_normal;
                (1.0, -measurement.wrench.fixed_rows::<3>(0).dot(&normal), self.force_setpoint, along.norm())
            }
        };
        self.saturated += command.status.is_saturated() as usize;
        self.faults += command.status.fault.is_some() as usize;
        self.held += (command.status.fault == Some(Fault::SensorHeld)) as usize;
        self.lost += (command.status.fault == Some(Fault::SensorLost)) as usize;
        let (p, tau, q, f) = (setpoint.position, command.torque, sim.q(), contact.force);
        self.log.push(&[
            time,
            phase,
            x.x,
            x.y,
            x.z,
            p.x,
            p.y,
            p.z,
            f_n,
            f_meas,
            f_d,
            contact.penetration,
            drift,
            tau[0],
            tau[1],
            tau[2],
            tau[3],
            tau[4],
            tau[5],
            command.status.is_saturated() as u8 as f64,
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            q[5],
            f.x,
            f.y,
            f.z,
        ]);
    }
}
