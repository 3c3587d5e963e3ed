//! The full per-cycle computation of an operational-space controller for the JS-10 (A, b, g,
//! pose, J, Jdot qd, then Lambda, mu and p of the 6-D task): generated code against the numeric
//! reference feeding the same operational-space code, in one run.
//! `cargo bench --bench operational_space`.

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use controller::{CycleState, Js10, Regularization, RobotDynamics, TaskDynamics, TaskRows};
use divan::{Bencher, black_box};
use js10_sim::Numeric;

fn main() {
    divan::main();
}

/// A well-conditioned state (condition number of J A^-1 J^T about 1e2).
const Q: [f64; 6] = [0.1, -0.4, 0.7, 0.2, -0.5, 0.3];
const QD: [f64; 6] = [0.3, -0.2, 0.5, -0.1, 0.4, -0.6];

// Divan picks one call per sample for outputs this large; fixed sizes average over many calls.
const SAMPLES: u32 = 500;
const SAMPLE_SIZE: u32 = 50;

fn numeric() -> Numeric<6> {
    let path = format!("{}/js10-dynamics/js10.toml", env!("CARGO_MANIFEST_DIR"));
    Numeric { model: Model::new(&Robot::from_path(path).unwrap().robot).unwrap() }
}

fn cycle(robot: &impl RobotDynamics<6>, q: &Vector<6>, qd: &Vector<6>) -> TaskDynamics<6, 6> {
    let state = robot.cycle(q, qd);
    let task = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &Regularization::DEFAULT).unwrap();
    assert!(task.conditioning.is_regular());
    task
}

/// `all()` and the operational-space dynamics.
#[divan::bench(sample_count = SAMPLES, sample_size = SAMPLE_SIZE)]
fn generated(b: Bencher) {
    let (robot, q, qd) = (Js10::default(), Vector::from(Q), Vector::from(QD));
    b.bench(|| cycle(&robot, black_box(&q), black_box(&qd)));
}

/// CRBA, RNEA (b and g), recursive kinematics and the same operational-space code.
#[divan::bench(sample_count = SAMPLES, sample_size = SAMPLE_SIZE)]
fn numeric_reference(b: Bencher) {
    let (robot, q, qd) = (numeric(), Vector::from(Q), Vector::from(QD));
    b.bench(|| cycle(&robot, black_box(&q), black_box(&qd)));
}

/// The parts of the generated path: the robot model alone and the operational-space code alone.
#[divan::bench_group]
mod parts {
    use super::*;

    #[divan::bench(sample_count = SAMPLES, sample_size = SAMPLE_SIZE)]
    fn generated_all(b: Bencher) {
        let (robot, q, qd) = (Js10::default(), Vector::from(Q), Vector::from(QD));
        b.bench(|| robot.cycle(black_box(&q), black_box(&qd)));
    }

    #[divan::bench(sample_count = SAMPLES, sample_size = SAMPLE_SIZE)]
    fn task_dynamics(b: Bencher) {
        let state: CycleState<6> = Js10::default().cycle(&Vector::from(Q), &Vector::from(QD));
        b.bench(|| TaskDynamics::from_cycle(black_box(&state), &TaskRows::FULL, &Regularization::DEFAULT));
    }
}
