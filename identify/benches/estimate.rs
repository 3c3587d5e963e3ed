//! Identification of 100 000 samples of a 6-joint robot with 50 base parameters (600 000 rows):
//! accumulation and weighted least squares, and the same followed by the consistent fit
//! (78 standard parameters). The regressor rows come from a pool of 1024 precomputed samples,
//! so that their evaluation is not measured. `cargo bench -p js10-identify`.

#[path = "../tests/common/mod.rs"]
mod common;

use common::{Gaussian, random_theta};
use divan::{Bencher, black_box};
use js10_identify::{Accumulator, ConsistentProblem, Estimate, Layout, Options, estimate};
use nalgebra::{DMatrix, DVector};

const SAMPLES: usize = 100_000;
const DOF: usize = 6;
const BASE: usize = 50;

fn main() {
    divan::main();
}

struct Data {
    pool: Vec<(DMatrix<f64>, DVector<f64>)>,
    projection: DMatrix<f64>,
    reference: DVector<f64>,
    layout: Layout,
}

fn data() -> Data {
    let mut g = Gaussian::new(1);
    let layout = Layout::per_joint(DOF);
    let theta = random_theta(DOF, &mut g);
    let projection = DMatrix::from_fn(BASE, layout.len(), |_, _| g.normal());
    let beta = &projection * &theta;
    let pool = (0..1024)
        .map(|_| {
            let y = DMatrix::from_fn(DOF, BASE, |_, _| g.uniform(-1.0, 1.0));
            let tau = &y * &beta + DVector::from_fn(DOF, |j, _| 0.01 * (j + 1) as f64 * g.normal());
            (y, tau)
        })
        .collect();
    // The table is off by 20 % (a consistent robot, scaled).
    Data { pool, projection, reference: theta * 1.2, layout }
}

fn least_squares(data: &Data) -> Estimate {
    let mut acc = Accumulator::unnamed(DOF, BASE).unwrap();
    for (y, tau) in data.pool.iter().cycle().take(SAMPLES) {
        acc.add(y, tau).unwrap();
    }
    estimate(&acc.finish(), &Options::default()).unwrap()
}

#[divan::bench(sample_count = 5)]
fn least_squares_100k(bencher: Bencher) {
    let data = data();
    bencher.bench(|| black_box(least_squares(&data)));
}

#[divan::bench(sample_count = 5)]
fn consistent_100k(bencher: Bencher) {
    let data = data();
    bencher.bench(|| {
        let wls = least_squares(&data);
        let fit = ConsistentProblem::new(&wls, &data.projection, &data.layout, &data.reference).solve().unwrap();
        assert!(fit.converged);
        black_box(fit)
    });
}

#[divan::bench(sample_count = 5)]
fn consistent_fit_only(bencher: Bencher) {
    let data = data();
    let wls = least_squares(&data);
    bencher.bench(|| black_box(ConsistentProblem::new(&wls, &data.projection, &data.layout, &data.reference).solve().unwrap()));
}
