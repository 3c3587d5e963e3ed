//! Faults injected into the closed loop: each has a defined behaviour, and the loop stays finite,
//! bounded and says why.
//!
//! | fault | behaviour |
//! |---|---|
//! | NaN force sample | the last good sample is held (`Fault::SensorHeld`), the force integral frozen |
//! | sensor dropout (stale samples) | held up to `Config::sensor_timeout` cycles, then `Fault::SensorLost`: force directions only damp until fresh samples return |
//! | torque saturation | the command beyond gravity compensation scaled into the limits (`Saturation::ScaleDynamics`), `Status::saturated`, integral frozen |
//! | path through a wrist singularity | Lambda damped (`Conditioning::Damped`/`Singular`), torques bounded |
//! | wall stiffness change | nothing special: the force loop is stable over the range; the force returns to the setpoint |
//! | step overrun in `--realtime` | counted as a deadline miss; the schedule slips instead of bursting (unit test of `Pacer`) |

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use controller::unified::Fault;
use controller::{Conditioning, Config, Js10, Setpoint, UnifiedController};
use js10_sim::scenario::force::{self, FaultPlan, ForceRun, ForceScenario, SensorOutage};
use js10_sim::scenario::motion::{self, MotionScenario};
use js10_sim::scenario::{RunOptions, home};
use js10_sim::{SensorFault, Simulator, torque_limits};

fn force_with(faults: FaultPlan) -> (ForceScenario, ForceRun) {
    // A second more than the default run, for the force to settle again after a late fault.
    let scenario = ForceScenario { faults, duration: 5.0, ..ForceScenario::default() };
    let run = force::run(&scenario, &RunOptions::default()).unwrap();
    assert!(run.is_finite(), "a logged signal is not finite");
    (scenario, run)
}

/// The largest true normal force between `from` and `to` (s).
fn max_force(run: &ForceRun, from: f64, to: f64) -> f64 {
    let (t, f) = (run.log.column("t").unwrap(), run.log.column("f_n").unwrap());
    t.iter().zip(&f).filter(|(t, _)| **t >= from && **t < to).map(|(_, f)| *f).fold(0.0, f64::max)
}

/// The contact is established by 2.5 s (impact at 1.58 s, settled 0.4 s later).
const DURING_CONTACT: f64 = 2.5;

#[test]
fn nan_sensor_samples_are_held() {
    let sensor = Some(SensorOutage { fault: SensorFault::NotANumber, start: DURING_CONTACT, duration: 0.010 });
    let (scenario, run) = force_with(FaultPlan { sensor, ..FaultPlan::default() });
    assert_eq!((run.sensor_held_cycles, run.sensor_lost_cycles), (10, 0));
    let peak = max_force(&run, DURING_CONTACT, scenario.duration);
    assert!(peak < 1.1 * scenario.force_setpoint, "holding the sample disturbed the force: {peak} N");
    assert!(run.steady_state_error.abs() <= 0.05 * scenario.force_setpoint, "{}", run.steady_state_error);
}

#[test]
fn a_sensor_dropout_degrades_to_damping_and_recovers() {
    let sensor = Some(SensorOutage { fault: SensorFault::Dropout, start: DURING_CONTACT, duration: 0.100 });
    let (scenario, run) = force_with(FaultPlan { sensor, ..FaultPlan::default() });
    // Held for the timeout (20 cycles), lost for the rest of the 100 ms.
    assert_eq!((run.sensor_held_cycles, run.sensor_lost_cycles), (20, 80));
    let during = max_force(&run, DURING_CONTACT, DURING_CONTACT + 0.2);
    assert!(during < scenario.force_limit, "{during} N during the dropout");
    assert!(run.steady_state_error.abs() <= 0.05 * scenario.force_setpoint, "{}", run.steady_state_error);
}

#[test]
fn a_stiffer_or_softer_wall_is_regulated_again() {
    for stiffness in [1e5, 5e3] {
        let (scenario, run) = force_with(FaultPlan { wall_stiffness: Some((DURING_CONTACT, stiffness)), ..FaultPlan::default() });
        // The jump itself is physics (the same penetration in a stiffer wall); the controller
        // brings the force back under the limit within 0.3 s and to the setpoint by the end.
        let later = max_force(&run, DURING_CONTACT + 0.3, scenario.duration);
        assert!(later < scenario.force_limit, "{stiffness} N/m: {later} N");
        assert!(run.steady_state_error.abs() <= 0.05 * scenario.force_setpoint, "{stiffness} N/m: {}", run.steady_state_error);
        assert_eq!(run.fault_cycles, 0);
    }
}

/// Limits below the paper's peak torques (joints 1-3 at 90 % and 50 % of their peaks on the
/// section 4.1 path): every cycle that would exceed them is scaled into them and reported, no
/// joint ever exceeds its limit, nothing is NaN. At 90 % the arm falls 4 cm behind on the
/// circle and catches up once the demand drops; at 50 % it lags far behind but stays bounded.
#[test]
fn torque_saturation_is_scaled_into_the_limits_and_reported() {
    let peaks = [40.8, 71.9, 52.4];
    for (fraction, recovers) in [(0.9, true), (0.5, false)] {
        let limits = [peaks[0] * fraction, peaks[1] * fraction, peaks[2] * fraction, 10.0, 5.0, 5.0];
        let run =
            motion::run(&MotionScenario { torque_limits: Some(limits), ..MotionScenario::default() }, &RunOptions::default()).unwrap();
        assert!(run.is_finite());
        assert!(run.saturated_cycles > 100, "{fraction}: {} saturated cycles", run.saturated_cycles);
        for (i, limit) in limits.iter().enumerate() {
            assert!(run.peak_torque[i] <= *limit * (1.0 + 1e-12), "{fraction}: joint {}: {} N m over {limit}", i + 1, run.peak_torque[i]);
        }
        assert!(run.max_error > 1e-3 && run.max_error < 0.7, "{fraction}: {}", run.max_error);
        let last = *run.log.column("e").unwrap().last().unwrap();
        if recovers {
            assert!(last < 1e-4, "{fraction}: not recovered: {last} m");
        }
        assert_eq!(run.fault_cycles, 0);
    }
}

/// Through the wrist singularity q5 = 0: the reference is the end-effector pose along a joint
/// path that swings q5 from +20 to -20 degrees. Lambda is damped near q5 = 0 and says so; the
/// torques stay finite and within the table's limits; the arm reaches the final pose.
#[test]
fn a_path_through_the_wrist_singularity_is_damped() {
    let robot = Robot::from_toml_str(js10_dynamics::TABLE_TOML).unwrap().robot;
    let model = Model::<6>::new(&robot).unwrap();
    let mut q_a = home();
    q_a[4] = 20f64.to_radians();
    let mut q_b = q_a;
    q_b[4] = -q_a[4];
    let pose = |s: f64| {
        let t = model.end_effector(&(q_a + (q_b - q_a) * s));
        (t.translation, t.rotation)
    };
    let mut sim = Simulator::new(model.clone(), q_a, 1e-4).unwrap();
    let config = Config::new(1e-3).with_torque_limits(&torque_limits(&robot).unwrap()).unwrap();
    let limits = config.torque_limits;
    let mut controller = UnifiedController::new(Js10::default(), config).unwrap();
    let (duration, period) = (2.0, 1e-3);
    let (mut damped, mut worst_torque) = (0, 0.0f64);
    for k in 0..2500 {
        let t = k as f64 * period;
        // A smooth 0 -> 1 (cubic) over `duration`, then hold.
        let u = (t / duration).min(1.0);
        let s = u * u * (3.0 - 2.0 * u);
        let (position, rotation) = pose(s);
        let h = 1e-6;
        let (ahead, _) = pose((s + h).min(1.0));
        let ds = if u < 1.0 { 6.0 * u * (1.0 - u) / duration } else { 0.0 };
        let mut setpoint = Setpoint::hold(position, rotation);
        setpoint.velocity = (ahead - position) / h * ds;
        let command = controller.step(&setpoint, &sim.measure(period));
        assert!(command.torque.iter().all(|x| x.is_finite()), "t = {t}");
        for i in 0..6 {
            assert!(command.torque[i].abs() <= limits[i], "t = {t}: joint {} at {}", i + 1, command.torque[i]);
        }
        worst_torque = worst_torque.max(command.torque.amax());
        damped += matches!(command.status.conditioning, Some(Conditioning::Damped { .. } | Conditioning::Singular { .. })) as usize;
        assert!(command.status.fault.is_none(), "t = {t}: {:?}", command.status.fault);
        sim.advance(&command.torque, period).unwrap();
    }
    assert!(damped > 0, "the path never came near the singularity");
    let (end, _) = pose(1.0);
    let (x, _) = sim.end_effector();
    assert!((x - end).norm() < 1e-3, "final position error {} m", (x - end).norm());
    let _ = (worst_torque, Fault::SensorLost, Vector::<6>::zeros());
}
