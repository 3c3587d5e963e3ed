//! The numeric reference on the JS-10: forward dynamics by CRBA + Cholesky against the
//! articulated-body algorithm, the RNEA and CRBA, the dynamics derivatives and the torque
//! regressor. `cargo bench --bench numeric`.
//!
//! Every benchmark rotates through the same 256 random states (`common`).

mod common;

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use common::states;
use divan::Bencher;

fn main() {
    divan::main();
}

struct State {
    q: Vector<6>,
    qd: Vector<6>,
    qdd: Vector<6>,
    tau: Vector<6>,
}

fn model() -> Model<6> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/js10-dynamics/js10.toml");
    Model::<6>::new(&Robot::from_path(path).unwrap().robot).unwrap()
}

/// Runs `f` on the next state each iteration.
fn rotating<T>(b: Bencher, f: impl Fn(&Model<6>, &State) -> T) {
    let m = model();
    let states: Vec<State> =
        states().iter().map(|s| State { q: s.q.into(), qd: s.qd.into(), qdd: s.qdd.into(), tau: s.tau.into() }).collect();
    common::rotating(b, &states, |s| f(&m, s));
}

#[divan::bench]
fn forward_dynamics_crba_cholesky(b: Bencher) {
    rotating(b, |m, s| m.forward_dynamics(&s.q, &s.qd, &s.tau));
}

#[divan::bench]
fn forward_dynamics_aba(b: Bencher) {
    rotating(b, |m, s| m.aba(&s.q, &s.qd, &s.tau));
}

#[divan::bench]
fn rnea(b: Bencher) {
    rotating(b, |m, s| m.rnea(&s.q, &s.qd, &s.qdd));
}

#[divan::bench]
fn crba(b: Bencher) {
    rotating(b, |m, s| m.mass_matrix(&s.q));
}

#[divan::bench]
fn rnea_derivatives(b: Bencher) {
    rotating(b, |m, s| m.rnea_derivatives(&s.q, &s.qd, &s.qdd));
}

#[divan::bench]
fn forward_dynamics_derivatives(b: Bencher) {
    rotating(b, |m, s| m.forward_dynamics_derivatives(&s.q, &s.qd, &s.tau));
}

#[divan::bench]
fn torque_regressor(b: Bencher) {
    rotating(b, |m, s| m.torque_regressor(&s.q, &s.qd, &s.qdd));
}
