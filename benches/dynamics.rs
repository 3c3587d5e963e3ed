//! Generated dynamics against the numeric reference (CRBA + RNEA), for the JS-10 and the
//! PUMA 560, in one run; and the derivation time per robot. `cargo bench --bench dynamics`.

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use divan::{Bencher, black_box};
use js10::fleet::puma560_akb as puma;

fn main() {
    divan::main();
}

fn table(path: &str) -> Robot {
    Robot::from_path(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap().robot
}

const Q: [f64; 6] = [0.1, -0.4, 0.7, 0.2, -0.5, 0.3];
const QD: [f64; 6] = [0.3, -0.2, 0.5, -0.1, 0.4, -0.6];

macro_rules! generated_benches {
    ($group:ident, $m:path) => {
        #[divan::bench_group]
        mod $group {
            use super::*;
            use $m as m;
            #[divan::bench]
            fn mass_matrix(b: Bencher) {
                b.bench(|| m::mass_matrix(&m::Constants::TABLE, black_box(&Q)));
            }
            #[divan::bench]
            fn coriolis_matrix(b: Bencher) {
                b.bench(|| m::coriolis_matrix(&m::Constants::TABLE, black_box(&Q)));
            }
            #[divan::bench]
            fn centrifugal_matrix(b: Bencher) {
                b.bench(|| m::centrifugal_matrix(&m::Constants::TABLE, black_box(&Q)));
            }
            #[divan::bench]
            fn gravity(b: Bencher) {
                b.bench(|| m::gravity(&m::Constants::TABLE, black_box(&Q)));
            }
            #[divan::bench]
            fn bias(b: Bencher) {
                b.bench(|| m::bias(&m::Constants::TABLE, black_box(&Q), black_box(&QD)));
            }
            #[divan::bench]
            fn dynamics(b: Bencher) {
                b.bench(|| m::dynamics(&m::Constants::TABLE, black_box(&Q), black_box(&QD)));
            }
        }
    };
}

generated_benches!(js10_generated, js10_dynamics);
generated_benches!(puma560_generated, puma);

macro_rules! numeric_benches {
    ($group:ident, $path:expr) => {
        #[divan::bench_group]
        mod $group {
            use super::*;
            fn model() -> Model<6> {
                Model::<6>::new(&table($path)).unwrap()
            }
            #[divan::bench]
            fn crba(b: Bencher) {
                let (m, q) = (model(), Vector::<6>::from(Q));
                b.bench(|| m.mass_matrix(black_box(&q)));
            }
            #[divan::bench]
            fn rnea_bias(b: Bencher) {
                let (m, q, qd) = (model(), Vector::<6>::from(Q), Vector::<6>::from(QD));
                b.bench(|| m.bias(black_box(&q), black_box(&qd)));
            }
            #[divan::bench]
            fn rnea_gravity(b: Bencher) {
                let (m, q) = (model(), Vector::<6>::from(Q));
                b.bench(|| m.gravity_torques(black_box(&q)));
            }
            /// A, b and g: what the generated `dynamics` returns.
            #[divan::bench]
            fn crba_rnea(b: Bencher) {
                let (m, q, qd) = (model(), Vector::<6>::from(Q), Vector::<6>::from(QD));
                b.bench(|| (m.mass_matrix(black_box(&q)), m.bias(black_box(&q), black_box(&qd)), m.gravity_torques(black_box(&q))));
            }
        }
    };
}

numeric_benches!(js10_numeric, "js10-dynamics/js10.toml");
numeric_benches!(puma560_numeric, "robots/puma560-akb.toml");

/// Derivation and emission time per robot (what a build script spends).
#[divan::bench(args = ["js10-dynamics/js10.toml", "robots/puma560-akb.toml", "robots/lbr7.toml", "robots/scara.toml", "robots/planar-2r.toml"], sample_count = 3, sample_size = 1)]
fn generate(b: Bencher, path: &str) {
    let robot = table(path);
    b.bench(|| codegen::generate::generate(&robot, path).unwrap());
}
