//! The full per-cycle computation of an operational-space controller for the JS-10 (A, b, g,
//! pose, J, Jdot qd, then Lambda, mu and p of the 6-D task): generated code against the numeric
//! reference feeding the same operational-space code, over 256 rotating random states
//! (`common`). `cargo bench --bench operational_space`.

mod common;

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use common::{rotating, states};
use controller::{CycleState, Js10, Regularization, RobotDynamics, TaskDynamics, TaskRows};
use divan::Bencher;
use js10_sim::Numeric;

fn main() {
    divan::main();
}

fn numeric() -> Numeric<6> {
    let path = format!("{}/js10-dynamics/js10.toml", env!("CARGO_MANIFEST_DIR"));
    Numeric { model: Model::new(&Robot::from_path(path).unwrap().robot).unwrap() }
}

fn vectors() -> Vec<(Vector<6>, Vector<6>)> {
    states().iter().map(|s| (s.q.into(), s.qd.into())).collect()
}

fn cycle(robot: &impl RobotDynamics<6>, q: &Vector<6>, qd: &Vector<6>) -> Option<TaskDynamics<6, 6>> {
    let state = robot.cycle(q, qd);
    TaskDynamics::from_cycle(&state, &TaskRows::FULL, &Regularization::DEFAULT).ok()
}

/// `all()` and the operational-space dynamics.
#[divan::bench]
fn generated(b: Bencher) {
    let robot = Js10::default();
    rotating(b, &vectors(), |(q, qd)| cycle(&robot, q, qd));
}

/// CRBA, RNEA (b and g), recursive kinematics and the same operational-space code.
#[divan::bench]
fn numeric_reference(b: Bencher) {
    let robot = numeric();
    rotating(b, &vectors(), |(q, qd)| cycle(&robot, q, qd));
}

/// The parts of the generated path: the robot model alone and the operational-space code alone.
#[divan::bench_group]
mod parts {
    use super::*;

    #[divan::bench]
    fn generated_all(b: Bencher) {
        let robot = Js10::default();
        rotating(b, &vectors(), |(q, qd)| robot.cycle(q, qd));
    }

    #[divan::bench]
    fn task_dynamics(b: Bencher) {
        let robot = Js10::default();
        let cycles: Vec<CycleState<6>> = vectors().iter().map(|(q, qd)| robot.cycle(q, qd)).collect();
        rotating(b, &cycles, |state| TaskDynamics::from_cycle(state, &TaskRows::FULL, &Regularization::DEFAULT));
    }
}
