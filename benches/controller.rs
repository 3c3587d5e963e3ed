//! The unified controller's `step()` (generated `all()`, Lambda, mu, p and the control law) and
//! the closed-loop scenarios' speed. `cargo bench --bench controller`.
//!
//! Every benchmark of `step()` rotates through 256 random states (`common`). Target: `step()`
//! at most 1 us (1 MHz). For the scenarios, divan reports control cycles per
//! second: divided by 1000 (the 1 kHz control rate) it is the real-time factor.

mod common;

use common::{rotating, states};
use controller::{Config, ForceGains, Js10, Measurement, RobotDynamics, Selection, Setpoint, UnifiedController};
use divan::Bencher;
use divan::counter::ItemsCount;
use js10_sim::scenario::RunOptions;
use js10_sim::scenario::force::{self, ForceScenario};
use js10_sim::scenario::motion::{self, MotionScenario};
use nalgebra::{Rotation3, Unit, Vector3, Vector6};

fn main() {
    divan::main();
}

/// Per state: a setpoint off the current pose by 2 mm and 2 mrad (about an axis that changes from
/// state to state), as when tracking, moving, and a measured wrench.
fn inputs() -> Vec<(Setpoint, Measurement<6>)> {
    let robot = Js10::default();
    states()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (q, qd) = (s.q.into(), s.qd.into());
            let state = robot.cycle(&q, &qd);
            let k = i as f64;
            let axis = Unit::new_normalize(Vector3::new(k.sin(), (1.3 * k).cos(), 0.5));
            let orientation = Rotation3::from_axis_angle(&axis, 2e-3).into_inner() * state.rotation;
            let mut setpoint = Setpoint::hold(state.position + Vector3::new(0.002, -0.001, 0.0), orientation);
            setpoint.velocity = Vector3::new(0.1, 0.2, 0.0);
            (setpoint, Measurement::new(q, qd, Vector6::new(1.0, -0.5, 4.0, 0.0, 0.0, 0.0)))
        })
        .collect()
}

/// Pure motion control (Omega = I), the paper's gains.
#[divan::bench]
fn step_motion(b: Bencher) {
    let mut controller = UnifiedController::new(Js10::default(), Config::new(1e-3)).unwrap();
    rotating(b, &inputs(), |(setpoint, measurement)| controller.step(setpoint, measurement));
}

/// Force control along a tilted normal, motion in the other five directions.
#[divan::bench]
fn step_motion_and_force(b: Bencher) {
    let mut config = Config::new(1e-3);
    config.force = ForceGains::uniform(0.1, 1.0, 150.0, 5.0);
    let mut controller = UnifiedController::new(Js10::default(), config).unwrap();
    controller.set_selection(Selection::force_along(&Vector3::new(-0.97, 0.26, 0.0)).unwrap());
    let mut inputs = inputs();
    for (setpoint, _) in &mut inputs {
        setpoint.wrench = Vector6::new(4.8, -1.3, 0.0, 0.0, 0.0, 0.0);
    }
    rotating(b, &inputs, |(setpoint, measurement)| controller.step(setpoint, measurement));
}

/// Whole scenarios (plant, sensor, controller, logging): throughput in control cycles per second.
#[divan::bench_group(sample_count = 5, sample_size = 1)]
mod scenarios {
    use super::*;

    #[divan::bench]
    fn motion(b: Bencher) {
        let cycles = ((3.0 + motion::HOLD_AFTER) * 1e3) as usize;
        b.counter(ItemsCount::new(cycles)).bench(|| motion::run(&MotionScenario::default(), &RunOptions::default()).unwrap());
    }

    #[divan::bench]
    fn force(b: Bencher) {
        let scenario = ForceScenario::default();
        let cycles = (scenario.duration * 1e3) as usize;
        b.counter(ItemsCount::new(cycles)).bench(|| force::run(&scenario, &RunOptions::default()).unwrap());
    }
}
