//! The run-time CPU dispatch of the generated modules (`Builder::cpu_dispatch`, on for the JS-10
//! and the fleet): every public function gives, bit for bit, the values of its `portable` build,
//! on every robot and at many random states, and the modules detect AVX-512 as `std` does. The
//! derivatives, which the AVX-512 build computes by lanes (forward mode, eight directions per
//! instruction) where that is shorter, agree with the portable build's within 1e-13 of their
//! matrix's largest entry. On a CPU with AVX-512 this compares the two builds; on one without,
//! the dispatchers must choose the portable build (checked by `detection_agrees_with_std`).

mod common;

use codegen::generate::catalogue::FUNCTIONS;
use js10::fleet::ROBOTS;
use js10::with_generated_robot;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const STATES: usize = 2_000;

/// `Debug` prints each f64 as the shortest text that reads back to it: equal texts are equal
/// bits (a NaN aside, which the generated code does not produce for finite inputs).
fn same_bits<T: std::fmt::Debug>(robot: &str, function: &str, dispatched: T, portable: T) {
    let (d, p) = (format!("{dispatched:?}"), format!("{portable:?}"));
    assert!(d == p, "{robot}: {function}: the dispatched build differs from the portable one:\n{d}\n{p}");
}

/// The derivative matrices of the two builds agree within `1e-13` of each matrix's largest
/// entry (forward mode in lanes against the portable build's own order of operations).
fn close(robot: &str, function: &str, dispatched: &[&[f64]], portable: &[&[f64]]) {
    for (d, p) in dispatched.iter().zip(portable) {
        let scale = p.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
        let worst = d.iter().zip(*p).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-13 * scale, "{robot}: {function}: the builds differ by {worst:e} (largest entry {scale:e})");
    }
}

/// Calls each listed function through the dispatcher and through `portable`, and returns the
/// names checked.
macro_rules! compare {
    ($robot:expr, $m:ident, $($f:ident($($arg:expr),*)),* $(,)?) => {{
        $( same_bits($robot, stringify!($f), $m::$f($($arg),*), $m::portable::$f($($arg),*)); )*
        [$(stringify!($f)),*]
    }};
}

#[test]
fn dispatched_functions_give_the_portable_values() {
    for &name in ROBOTS {
        let mut rng = SmallRng::seed_from_u64(0x6176_7835);
        let mut listed: Vec<&str> = Vec::new();
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let k = m::Constants::TABLE;
            for _ in 0..STATES {
                let mut vector = |scale: f64| -> [f64; N] { std::array::from_fn(|_| rng.gen_range(-scale..scale)) };
                let (q, qd, qdd, tau) = (vector(std::f64::consts::PI), vector(2.0), vector(5.0), vector(20.0));
                let (k, q, qd, qdd, tau) = (&k, &q, &qd, &qdd, &tau);
                let checked = compare!(name, m,
                    mass_matrix(k, q), coriolis_matrix(k, q), centrifugal_matrix(k, q), gravity(k, q),
                    bias(k, q, qd), nonlinear_effects(k, q, qd), dynamics(k, q, qd),
                    forward_dynamics(k, q, qd, tau), mass_matrix_inverse(k, q),
                    regressor(q, qd, qdd), pose(q), jacobian(q), jdot_qdot(q, qd), kinematics(q, qd), all(k, q, qd),
                );
                let (d, p) = (m::rnea_derivatives(k, q, qd, qdd), m::portable::rnea_derivatives(k, q, qd, qdd));
                close(name, "rnea_derivatives", &[d.dtau_dq.as_flattened(), d.dtau_dqd.as_flattened()], &[p.dtau_dq.as_flattened(), p.dtau_dqd.as_flattened()]);
                let (d, p) = (m::forward_dynamics_derivatives(k, q, qd, tau), m::portable::forward_dynamics_derivatives(k, q, qd, tau));
                close(name, "forward_dynamics_derivatives",
                    &[d.dqdd_dq.as_flattened(), d.dqdd_dqd.as_flattened(), d.dqdd_dtau.as_flattened()],
                    &[p.dqdd_dq.as_flattened(), p.dqdd_dqd.as_flattened(), p.dqdd_dtau.as_flattened()]);
                listed = checked.iter().copied().chain(["rnea_derivatives", "forward_dynamics_derivatives"]).collect();
            }
        }, _ => panic!("{name}: no generated module"));
        let mut catalogue: Vec<&str> = FUNCTIONS.iter().map(|f| f.name).collect();
        listed.sort();
        catalogue.sort();
        assert_eq!(listed, catalogue, "{name}: every generated function is compared");
    }
}

#[test]
fn detection_agrees_with_std() {
    #[cfg(target_arch = "x86_64")]
    let expected = std::is_x86_feature_detected!("avx512f")
        && std::is_x86_feature_detected!("avx512vl")
        && std::is_x86_feature_detected!("avx512dq")
        && std::is_x86_feature_detected!("avx512bw");
    #[cfg(not(target_arch = "x86_64"))]
    let expected = false;
    eprintln!("this CPU runs the AVX-512 builds: {expected}");
    for &name in ROBOTS {
        // Twice: the first call detects, the second reads the cache.
        with_generated_robot!(name, m => {
            assert_eq!((m::runs_avx512(), m::runs_avx512()), (expected, expected), "{name}");
        }, _ => panic!("{name}: no generated module"));
    }
}
