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
pub fn states() -> Vec<State> {
    let mut rng = SmallRng::seed_from_u64(7);
    let half_limits = [50.0, 75.0, 50.0, 5.0, 2.5, 2.5];
    (0..STATES)
        .map(|_| State {
            q: std::array::from_fn(|i| if i == 2 || i == 4 { away_from_singularity(&mut rng) } else { rng.gen_range(-PI..PI) }),
            qd: std::array::from_fn(|_| rng.gen_range(-2.0..2.0)),
            qdd: std::array::from_fn(|_| rng.gen_range(-5.0..5.0)),
            tau: std::array::from_fn(|i| rng.gen_range(-half_limits[i]..half_limits[i])),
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
