//! The logarithmic barrier of the constraints: `-log det J(x)` for each linear matrix inequality
//! `J(x) > 0` (4 x 4 pseudo-inertias) and `-log s(x)` for each linear scalar inequality.

use nalgebra::{DMatrix, DVector, Matrix4};

/// `J(x) = constant + sum_k x[variables[k]] * matrices[k]`, required positive definite.
#[derive(Clone, Debug)]
pub(crate) struct MatrixInequality {
    pub constant: Matrix4<f64>,
    pub variables: Vec<usize>,
    pub matrices: Vec<Matrix4<f64>>,
    /// The link it belongs to (for messages).
    pub link: usize,
}

impl MatrixInequality {
    pub fn value(&self, x: &DVector<f64>) -> Matrix4<f64> {
        self.variables.iter().zip(&self.matrices).fold(self.constant, |j, (&k, a)| j + a * x[k])
    }
}

/// `constant + sum terms.1 * x[terms.0] > 0`.
#[derive(Clone, Debug)]
pub(crate) struct ScalarInequality {
    pub constant: f64,
    pub terms: Vec<(usize, f64)>,
    /// What it bounds (for messages), e.g. "fv2 >= 0".
    pub label: String,
}

impl ScalarInequality {
    pub fn slack(&self, x: &DVector<f64>) -> f64 {
        self.terms.iter().fold(self.constant, |s, &(k, a)| s + a * x[k])
    }
}

/// `sum_k weights_k (x_k - center_k)^2`, added to the barrier (so not multiplied by t): it
/// holds the directions that the objective does not see while t is small, where the barrier
/// alone would push them outward without bound. Its weight relative to the objective vanishes
/// as t grows, so it does not change the limit.
#[derive(Clone, Debug)]
pub(crate) struct Proximal {
    pub center: DVector<f64>,
    pub weights: DVector<f64>,
}

impl Proximal {
    pub fn value(&self, x: &DVector<f64>) -> f64 {
        let d = x - &self.center;
        d.dot(&d.component_mul(&self.weights))
    }
}

#[derive(Clone, Debug, Default)]
pub(crate) struct Barrier {
    pub matrices: Vec<MatrixInequality>,
    pub scalars: Vec<ScalarInequality>,
    pub proximal: Option<Proximal>,
}

impl Barrier {
    /// The barrier parameter count: the duality gap on the central path is `degree / t`.
    pub fn degree(&self) -> f64 {
        (4 * self.matrices.len() + self.scalars.len()) as f64
    }

    /// The barrier's value; `None` outside the strict interior.
    pub fn value(&self, x: &DVector<f64>) -> Option<f64> {
        let mut value = 0.0;
        for m in &self.matrices {
            let cholesky = m.value(x).cholesky()?;
            value -= 2.0 * cholesky.l_dirty().diagonal().iter().map(|d| d.ln()).sum::<f64>();
        }
        for s in &self.scalars {
            let slack = s.slack(x);
            if slack.is_nan() || slack <= 0.0 {
                return None;
            }
            value -= slack.ln();
        }
        value += self.proximal.as_ref().map_or(0.0, |p| p.value(x));
        value.is_finite().then_some(value)
    }

    /// Gradient and Hessian at a strictly feasible `x` (`None` outside).
    pub fn derivatives(&self, x: &DVector<f64>) -> Option<(DVector<f64>, DMatrix<f64>)> {
        let n = x.len();
        let (mut gradient, mut hessian) = (DVector::zeros(n), DMatrix::zeros(n, n));
        for m in &self.matrices {
            let inverse = m.value(x).cholesky()?.inverse();
            // -d log det J = -tr(J^-1 A_k); d2 = tr(J^-1 A_k J^-1 A_l).
            let products: Vec<Matrix4<f64>> = m.matrices.iter().map(|a| inverse * a).collect();
            for (p, (&k, pk)) in m.variables.iter().zip(&products).enumerate() {
                gradient[k] -= pk.trace();
                for (&l, pl) in m.variables.iter().zip(&products).skip(p) {
                    let h = trace_of_product(pk, pl);
                    hessian[(k, l)] += h;
                    if k != l {
                        hessian[(l, k)] += h;
                    }
                }
            }
        }
        for s in &self.scalars {
            let slack = s.slack(x);
            if slack.is_nan() || slack <= 0.0 {
                return None;
            }
            for &(k, a) in &s.terms {
                gradient[k] -= a / slack;
                for &(l, b) in &s.terms {
                    hessian[(k, l)] += a * b / (slack * slack);
                }
            }
        }
        if let Some(p) = &self.proximal {
            gradient += (x - &p.center).component_mul(&p.weights) * 2.0;
            for k in 0..n {
                hessian[(k, k)] += 2.0 * p.weights[k];
            }
        }
        Some((gradient, hessian))
    }

    /// The proximal term's value at x (0 without one).
    pub fn proximal_value(&self, x: &DVector<f64>) -> f64 {
        self.proximal.as_ref().map_or(0.0, |p| p.value(x))
    }
}

/// `tr(A B)` without forming the product.
fn trace_of_product(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (0..4).map(|i| (0..4).map(|j| a[(i, j)] * b[(j, i)]).sum::<f64>()).sum()
}
