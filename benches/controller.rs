//! The unified controller's `step()` (generated `all()`, Lambda, mu, p and the control law) and
//! the closed-loop scenarios' speed. `cargo bench --bench controller`.
//!
//! Targets: `step()` at most 1 us (1 MHz). For the scenarios, divan reports control cycles per
//! second: divided by 1000 (the 1 kHz control rate) it is the real-time factor.

use controller::{Config, ForceGains, Js10, Measurement, RobotDynamics, Selection, Setpoint, UnifiedController};
use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use js10_sim::scenario::force::{self, ForceScenario};
use js10_sim::scenario::motion::{self, MotionScenario};
use js10_sim::scenario::{self, RunOptions};
use nalgebra::{Vector3, Vector6};

fn main() {
    divan::main();
}

const SAMPLES: u32 = 500;
const SAMPLE_SIZE: u32 = 50;

/// A state on the section 4.1 path, moving, 2 mm off its reference.
fn inputs() -> (Setpoint, Measurement<6>) {
    let q = scenario::home();
    let qd = [0.3, -0.2, 0.5, -0.1, 0.4, -0.6].into();
    let state = Js10::default().cycle(&q, &qd);
    let mut setpoint = Setpoint::hold(state.position + Vector3::new(0.002, -0.001, 0.0), state.rotation);
    setpoint.velocity = Vector3::new(0.1, 0.2, 0.0);
    (setpoint, Measurement::new(q, qd, Vector6::new(1.0, -0.5, 4.0, 0.0, 0.0, 0.0)))
}

/// Pure motion control (Omega = I), the paper's gains.
#[divan::bench(sample_count = SAMPLES, sample_size = SAMPLE_SIZE)]
fn step_motion(b: Bencher) {
    let mut controller = UnifiedController::new(Js10::default(), Config::new(1e-3)).unwrap();
    let (setpoint, measurement) = inputs();
    b.bench_local(|| controller.step(black_box(&setpoint), black_box(&measurement)));
}

/// Force control along a tilted normal, motion in the other five directions.
#[divan::bench(sample_count = SAMPLES, sample_size = SAMPLE_SIZE)]
fn step_motion_and_force(b: Bencher) {
    let mut config = Config::new(1e-3);
    config.force = ForceGains::uniform(0.1, 1.0, 150.0, 5.0);
    let mut controller = UnifiedController::new(Js10::default(), config).unwrap();
    controller.set_selection(Selection::force_along(&Vector3::new(-0.97, 0.26, 0.0)).unwrap());
    let (mut setpoint, measurement) = inputs();
    setpoint.wrench = Vector6::new(4.8, -1.3, 0.0, 0.0, 0.0, 0.0);
    b.bench_local(|| controller.step(black_box(&setpoint), black_box(&measurement)));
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
