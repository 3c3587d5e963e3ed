//! Shared helpers: a seeded Gaussian source and synthetic identification problems.
#![allow(dead_code)]

use js10_identify::{Accumulator, NormalEquations};
use nalgebra::{DMatrix, DVector};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

pub struct Gaussian {
    rng: SmallRng,
    spare: Option<f64>,
}

impl Gaussian {
    pub fn new(seed: u64) -> Self {
        Gaussian { rng: SmallRng::seed_from_u64(seed), spare: None }
    }

    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.rng.gen_range(lo..hi)
    }

    /// Box-Muller.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1: f64 = 1.0 - self.rng.r#gen::<f64>();
        let u2: f64 = self.rng.r#gen::<f64>();
        let radius = (-2.0 * u1.ln()).sqrt();
        let angle = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(radius * angle.sin());
        radius * angle.cos()
    }
}

/// `samples` random dof x r regressors (column k scaled by `column_scale[k]`) with torques
/// `Y beta + noise_j * N(0, 1)`. The regressors come from `regressor_seed`, the noise from
/// `noise_seed`, so repeated draws can share the regressor.
pub struct Synthetic<'a> {
    pub dof: usize,
    pub beta: &'a DVector<f64>,
    pub samples: usize,
    pub column_scale: Vec<f64>,
    pub noise: Vec<f64>,
    pub regressor_seed: u64,
    pub noise_seed: u64,
}

impl Synthetic<'_> {
    pub fn equations(&self) -> NormalEquations {
        let r = self.beta.len();
        let mut regressors = Gaussian::new(self.regressor_seed);
        let mut noise = Gaussian::new(self.noise_seed);
        let mut acc = Accumulator::unnamed(self.dof, r).unwrap();
        for _ in 0..self.samples {
            let y = DMatrix::from_fn(self.dof, r, |_, k| regressors.uniform(-1.0, 1.0) * self.column_scale[k]);
            let tau = &y * self.beta + DVector::from_fn(self.dof, |j, _| self.noise[j] * noise.normal());
            acc.add(&y, &tau).unwrap();
        }
        acc.finish()
    }
}

/// Column scales spanning four decades (what units do to a real regressor).
pub fn spread_scales(r: usize) -> Vec<f64> {
    (0..r).map(|k| 10f64.powi((k % 5) as i32 - 2)).collect()
}

/// A random solid box: mass 1-5 kg, centre of mass within 0.2 m of the origin, sides 0.05-0.5 m,
/// rotated at random.
pub fn random_link(g: &mut Gaussian) -> js10_identify::LinkInertia {
    use nalgebra::{Matrix3, Rotation3, Vector3};
    let m = g.uniform(1.0, 5.0);
    let [a, b, c] = [g.uniform(0.05, 0.5), g.uniform(0.05, 0.5), g.uniform(0.05, 0.5)];
    let principal = Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b)) * (m / 12.0);
    let axis = Vector3::new(g.normal(), g.normal(), g.normal());
    let rotation = Rotation3::new(axis * 0.5).into_inner();
    let com = Vector3::new(g.uniform(-0.2, 0.2), g.uniform(-0.2, 0.2), g.uniform(-0.2, 0.2));
    js10_identify::LinkInertia::from_com(m, com, rotation * principal * rotation.transpose())
}

/// Standard parameters (layout `per_joint`) of `dof` random boxes, armature 0.01-0.1,
/// viscous 0.1-1, Coulomb 0.1-1.
pub fn random_theta(dof: usize, g: &mut Gaussian) -> DVector<f64> {
    let mut theta = DVector::zeros(13 * dof);
    for i in 0..dof {
        let link = random_link(g).to_standard();
        theta.rows_mut(13 * i, 10).copy_from_slice(&link);
        theta[13 * i + 10] = g.uniform(0.01, 0.1);
        theta[13 * i + 11] = g.uniform(0.1, 1.0);
        theta[13 * i + 12] = g.uniform(0.1, 1.0);
    }
    theta
}
