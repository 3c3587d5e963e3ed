//! Generated dynamics against the numeric reference (CRBA + RNEA), for the JS-10 and the
//! PUMA 560, over 256 rotating random states (`common`); and the generation time per robot.
//! `cargo bench --bench dynamics`.

mod common;

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use common::{rotating, states};
use divan::Bencher;
use js10::fleet::puma560_akb as puma;

fn main() {
    divan::main();
}

fn table(path: &str) -> Robot {
    Robot::from_path(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap().robot
}

macro_rules! generated_benches {
    ($group:ident, $m:path) => {
        generated_benches!($group, $m, m::Constants);
    };
    ($group:ident, $m:path, $constants:ty) => {
        #[divan::bench_group]
        mod $group {
            use super::*;
            use $m as m;
            const K: $constants = <$constants>::TABLE;
            #[divan::bench]
            fn mass_matrix(b: Bencher) {
                rotating(b, &states(), |s| m::mass_matrix(&K, &s.q));
            }
            #[divan::bench]
            fn coriolis_matrix(b: Bencher) {
                rotating(b, &states(), |s| m::coriolis_matrix(&K, &s.q));
            }
            #[divan::bench]
            fn centrifugal_matrix(b: Bencher) {
                rotating(b, &states(), |s| m::centrifugal_matrix(&K, &s.q));
            }
            #[divan::bench]
            fn gravity(b: Bencher) {
                rotating(b, &states(), |s| m::gravity(&K, &s.q));
            }
            #[divan::bench]
            fn bias(b: Bencher) {
                rotating(b, &states(), |s| m::bias(&K, &s.q, &s.qd));
            }
            /// b + g, as two calls.
            #[divan::bench]
            fn bias_and_gravity(b: Bencher) {
                rotating(b, &states(), |s| (m::bias(&K, &s.q, &s.qd), m::gravity(&K, &s.q)));
            }
            /// b + g in one call.
            #[divan::bench]
            fn nonlinear_effects(b: Bencher) {
                rotating(b, &states(), |s| m::nonlinear_effects(&K, &s.q, &s.qd));
            }
            #[divan::bench]
            fn dynamics(b: Bencher) {
                rotating(b, &states(), |s| m::dynamics(&K, &s.q, &s.qd));
            }
            /// qdd = A^-1 (tau - b - g): A, b and g, then LDL^T and its two triangular solves.
            #[divan::bench]
            fn forward_dynamics(b: Bencher) {
                rotating(b, &states(), |s| m::forward_dynamics(&K, &s.q, &s.qd, &s.tau));
            }
            #[divan::bench]
            fn mass_matrix_inverse(b: Bencher) {
                rotating(b, &states(), |s| m::mass_matrix_inverse(&K, &s.q));
            }
            #[divan::bench]
            fn kinematics(b: Bencher) {
                rotating(b, &states(), |s| m::kinematics(&s.q, &s.qd));
            }
            #[divan::bench]
            fn rnea_derivatives(b: Bencher) {
                rotating(b, &states(), |s| m::rnea_derivatives(&K, &s.q, &s.qd, &s.qdd));
            }
            #[divan::bench]
            fn forward_dynamics_derivatives(b: Bencher) {
                rotating(b, &states(), |s| m::forward_dynamics_derivatives(&K, &s.q, &s.qd, &s.tau));
            }
            /// The base-parameter regressor Y(q, qd, qdd), friction columns included.
            #[divan::bench]
            fn regressor(b: Bencher) {
                rotating(b, &states(), |s| m::regressor(&s.q, &s.qd, &s.qdd));
            }
            /// A, b, g, the pose, J and Jdot qd: what the controller needs per cycle.
            #[divan::bench]
            fn all(b: Bencher) {
                rotating(b, &states(), |s| m::all(&K, &s.q, &s.qd));
            }
        }
    };
}

generated_benches!(js10_generated, js10_dynamics);
generated_benches!(puma560_generated, puma);

// The JS-10's functions in their portable build (`js10_dynamics::portable`, never AVX-512), to
// set beside `js10_generated`: what the run-time CPU dispatch gains on this machine (nothing
// where the CPU lacks AVX-512 or the build already targets it).
generated_benches!(js10_portable, js10_dynamics::portable, js10_dynamics::Constants);

macro_rules! numeric_benches {
    ($group:ident, $path:expr) => {
        #[divan::bench_group]
        mod $group {
            use super::*;
            fn model() -> Model<6> {
                Model::<6>::new(&table($path)).unwrap()
            }
            fn vectors() -> Vec<(Vector<6>, Vector<6>)> {
                states().iter().map(|s| (s.q.into(), s.qd.into())).collect()
            }
            #[divan::bench]
            fn crba(b: Bencher) {
                let m = model();
                rotating(b, &vectors(), |(q, _)| m.mass_matrix(q));
            }
            #[divan::bench]
            fn rnea_bias(b: Bencher) {
                let m = model();
                rotating(b, &vectors(), |(q, qd)| m.bias(q, qd));
            }
            #[divan::bench]
            fn rnea_gravity(b: Bencher) {
                let m = model();
                rotating(b, &vectors(), |(q, _)| m.gravity_torques(q));
            }
            /// A, b and g: what the generated `dynamics` returns.
            #[divan::bench]
            fn crba_rnea(b: Bencher) {
                let m = model();
                rotating(b, &vectors(), |(q, qd)| (m.mass_matrix(q), m.bias(q, qd), m.gravity_torques(q)));
            }
            fn with_torques() -> Vec<(Vector<6>, Vector<6>, Vector<6>)> {
                states().iter().map(|s| (s.q.into(), s.qd.into(), s.tau.into())).collect()
            }
            /// CRBA, RNEA and a Cholesky solve: what the generated `forward_dynamics` returns.
            #[divan::bench]
            fn forward_dynamics(b: Bencher) {
                let m = model();
                rotating(b, &with_torques(), |(q, qd, tau)| m.forward_dynamics(q, qd, tau));
            }
            /// The articulated-body algorithm: the same qdd in O(N).
            #[divan::bench]
            fn forward_dynamics_aba(b: Bencher) {
                let m = model();
                rotating(b, &with_torques(), |(q, qd, tau)| m.aba(q, qd, tau));
            }
        }
    };
}

/// What the generated functions' trigonometric preamble costs: the JS-10's A, g and b take the
/// sine and cosine of q2 to q6, in one call of the module's own `sincos` (five `libm::sincos` and
/// five of std's `f64::sin_cos` for comparison).
#[divan::bench_group]
mod trigonometry {
    use super::*;
    mod module {
        include!("../codegen/src/emit/sincos.rs");
        pub fn five(x: [f64; 5]) -> ([f64; 5], [f64; 5]) {
            sincos(x)
        }
    }
    #[divan::bench]
    fn module_sincos_of_five(b: Bencher) {
        rotating(b, &states(), |s| module::five(std::array::from_fn(|i| s.q[i + 1])));
    }
    #[divan::bench]
    fn five_libm_sincos(b: Bencher) {
        rotating(b, &states(), |s| std::array::from_fn::<_, 5, _>(|i| libm::sincos(s.q[i + 1])));
    }
    #[divan::bench]
    fn five_std_sin_cos(b: Bencher) {
        rotating(b, &states(), |s| std::array::from_fn::<_, 5, _>(|i| s.q[i + 1].sin_cos()));
    }
}

numeric_benches!(js10_numeric, "js10-dynamics/js10.toml");
numeric_benches!(puma560_numeric, "robots/puma560-akb.toml");

/// Derivation and emission time per robot (what a build script spends).
#[divan::bench(args = ["js10-dynamics/js10.toml", "robots/puma560-akb.toml", "robots/lbr7.toml", "robots/scara.toml", "robots/planar-2r.toml"], sample_count = 3, sample_size = 1)]
fn generate(b: Bencher, path: &str) {
    let robot = table(path);
    b.bench(|| codegen::generate::generate(&robot, path).unwrap());
}
