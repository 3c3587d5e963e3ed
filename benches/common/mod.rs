//! The states every benchmark rotates through: 256 random JS-10 states, chosen once (seeded), so
//! that no single configuration's branch pattern or cache state is what is measured.

#![allow(dead_code)] // each benchmark uses the part it needs

use divan::{Bencher, black_box};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

pub const STATES: usize = 256;

/// One joint state, as plain arrays (what the generated functions take).
pub struct State {
    pub q: [f64; 6],
    pub qd: [f64; 6],
    pub qdd: [f64; 6],
    pub tau: [f64; 6],
}

/// Whether a JS-10 configuration is away from all three of its singularities, each by a margin:
/// the wrist (`sin q5 = 0`), the elbow stretched (`cos q3 = 0`: the forearm along the upper arm)
/// and the shoulder (the wrist centre on the base axis: its distance from that axis,
/// `a1 + a2 cos q2 + d4 sin(q2 + q3)`, is zero). Within these margins the 1-norm condition number
/// of `J A^-1 J^T` stays below 2e4, so that the operational-space step runs its regular path as
/// a controller does away from singularities; without the shoulder's margin about 3 % of the
/// states are damped, and the elbow's is what keeps the other 8 % out.
fn away_from_singularities(q: &[f64; 6]) -> bool {
    let (a1, a2, d4) = (0.1, 0.649, 0.6);
    let wrist_centre_radius = (a1 + a2 * q[1].cos() + d4 * (q[1] + q[2]).sin()).abs();
    q[4].sin().abs() > 0.2 && q[2].cos().abs() > 0.2 && wrist_centre_radius > 0.1
}

/// q uniform in [-pi, pi] away from the singularities (above), qd in [-2, 2] rad/s, qdd in
/// [-5, 5] rad/s^2, tau within half the JS-10's torque limits.
pub fn states() -> Vec<State> {
    let mut rng = SmallRng::seed_from_u64(7);
    let half_limits = [50.0, 75.0, 50.0, 5.0, 2.5, 2.5];
    (0..STATES)
        .map(|_| {
            let q = loop {
                let q = std::array::from_fn(|_| rng.gen_range(-PI..PI));
                if away_from_singularities(&q) {
                    break q;
                }
            };
            State {
                q,
                qd: std::array::from_fn(|_| rng.gen_range(-2.0..2.0)),
                qdd: std::array::from_fn(|_| rng.gen_range(-5.0..5.0)),
                tau: std::array::from_fn(|i| rng.gen_range(-half_limits[i]..half_limits[i])),
            }
        })
        .collect()
}

/// Runs `f` on the next of `items` each iteration.
pub fn rotating<S, T>(b: Bencher, items: &[S], mut f: impl FnMut(&S) -> T) {
    let mut k = 0;
    b.bench_local(|| {
        k = (k + 1) % items.len();
        f(black_box(&items[k]))
    });
}
