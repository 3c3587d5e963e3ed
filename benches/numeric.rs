//! The numeric reference on the JS-10: forward dynamics by CRBA + Cholesky against the
//! articulated-body algorithm, the RNEA and CRBA, the dynamics derivatives and the torque
//! regressor. `cargo bench --bench numeric`.
//!
//! Every benchmark rotates through the same 256 random states (chosen once, seeded), so no
//! single configuration's branch pattern or cache state is measured.

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use divan::{Bencher, black_box};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

fn main() {
    divan::main();
}

const STATES: usize = 256;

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

/// A joint angle in [-pi, pi] at least 0.2 away from sin q = 0: the elbow (q3) and the wrist
/// (q5) stay out of their singularities.
fn away_from_singularity(rng: &mut SmallRng) -> f64 {
    loop {
        let q = rng.gen_range(-PI..PI);
        if q.sin().abs() > 0.2 {
            return q;
        }
    }
}

/// q uniform in [-pi, pi] (q3, q5 as above), qd in [-2, 2] rad/s, qdd in [-5, 5] rad/s^2, tau
/// within half the JS-10's torque limits.
fn states() -> Vec<State> {
    let mut rng = SmallRng::seed_from_u64(7);
    let half_limits = [50.0, 75.0, 50.0, 5.0, 2.5, 2.5];
    (0..STATES)
        .map(|_| {
            let q = Vector::<6>::from_fn(|i, _| if i == 2 || i == 4 { away_from_singularity(&mut rng) } else { rng.gen_range(-PI..PI) });
            let qd = Vector::<6>::from_fn(|_, _| rng.gen_range(-2.0..2.0));
            let qdd = Vector::<6>::from_fn(|_, _| rng.gen_range(-5.0..5.0));
            let tau = Vector::<6>::from_fn(|i, _| rng.gen_range(-half_limits[i]..half_limits[i]));
            State { q, qd, qdd, tau }
        })
        .collect()
}

/// Runs `f` on the next state each iteration.
fn rotating<T>(b: Bencher, f: impl Fn(&Model<6>, &State) -> T) {
    let (m, states) = (model(), states());
    let mut k = 0;
    b.bench_local(|| {
        k = (k + 1) % STATES;
        f(&m, black_box(&states[k]))
    });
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
