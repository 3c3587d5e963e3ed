//! The barrier method (Boyd & Vandenberghe, ch. 11): minimize `t f(x) + phi(x)` by Newton's
//! method for growing `t`, on the affine set `x = origin + Z w` of the equality constraints.
//!
//! The objective's Hessian may have a low-rank part `U^T G U` with a huge weight (the data's
//! information matrix, times t). The Newton matrix `K = B + t U^T G U` then has eigenvalues of
//! the size of `t G` on the range of `U^T` and of the barrier's `B` on the null space of U, so
//! neither a Cholesky factorization of K nor the Woodbury identity (which cancels two nearly
//! equal terms there) is accurate. The system is solved in an orthonormal basis `[Q1 Q2]` of
//! those two spaces instead: the null-space block holds only B, and its Schur complement
//! `K11 - K12 K22^-1 K21` is `t Q1^T U^T G U Q1` plus a positive definite part of B's size,
//! so each factorization is of a matrix whose scale is uniform.

use super::barrier::Barrier;
use nalgebra::{DMatrix, DVector};

/// A convex objective with exact differences (no cancellation at large values).
pub(crate) trait Objective {
    /// `f(x + dx) - f(x)`.
    fn change(&self, x: &DVector<f64>, dx: &DVector<f64>) -> f64;
    fn gradient(&self, x: &DVector<f64>) -> DVector<f64>;
    /// The Hessian except its low-rank part.
    fn dense_hessian(&self) -> &DMatrix<f64>;
    /// What the gap tolerance is relative to at x (at least 1).
    fn gap_scale(&self, x: &DVector<f64>) -> f64;
    /// `(U, G)`: the Hessian's low-rank part is `U^T G U`.
    fn low_rank(&self) -> Option<(&DMatrix<f64>, &DMatrix<f64>)>;
}

/// `x = origin + basis w`; `basis = None` is the identity.
#[derive(Clone, Debug)]
pub(crate) struct Affine {
    pub basis: Option<DMatrix<f64>>,
}

impl Affine {
    fn to_x(&self, dw: DVector<f64>) -> DVector<f64> {
        match &self.basis {
            Some(z) => z * dw,
            None => dw,
        }
    }
    fn reduce_vector(&self, g: DVector<f64>) -> DVector<f64> {
        match &self.basis {
            Some(z) => z.tr_mul(&g),
            None => g,
        }
    }
    fn reduce_matrix(&self, h: DMatrix<f64>) -> DMatrix<f64> {
        match &self.basis {
            Some(z) => z.tr_mul(&(h * z)),
            None => h,
        }
    }
    fn reduce_rows(&self, u: &DMatrix<f64>) -> DMatrix<f64> {
        match &self.basis {
            Some(z) => u * z,
            None => u.clone(),
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Settings {
    /// Stop when `degree / t` (the duality gap bound) is below this times the objective's
    /// `gap_scale`.
    pub gap_tolerance: f64,
    pub max_iterations: usize,
    /// Growth of t per outer step.
    pub growth: f64,
    /// A centring ends when half the squared Newton decrement is below this.
    pub newton_tolerance: f64,
}

#[derive(Clone, Debug)]
pub(crate) struct Outcome {
    pub x: DVector<f64>,
    pub iterations: usize,
    pub converged: bool,
    /// `(degree + proximal(x)) / t` at the end: the bound on `f(x) - min f`.
    pub gap: f64,
}

/// Follows the central path from the strictly feasible `x` with `t = t0`. `done(x)` may end the
/// path early (phase I stops as soon as it is feasible).
pub(crate) fn follow(
    objective: &dyn Objective,
    barrier: &Barrier,
    affine: &Affine,
    mut x: DVector<f64>,
    t0: f64,
    settings: &Settings,
    done: &dyn Fn(&DVector<f64>) -> bool,
) -> Outcome {
    let degree = barrier.degree().max(1.0);
    let Some(split) = Split::new(objective, affine) else {
        return Outcome { x, iterations: 0, converged: false, gap: f64::INFINITY };
    };
    let mut t = t0;
    let mut iterations = 0;
    loop {
        let centring = centre(objective, barrier, affine, &split, &mut x, t, settings, &mut iterations, done);
        // x is central for the objective plus proximal / t: its gap bound is degree / t, and the
        // proximal term adds about proximal(x) / t.
        let gap = (degree + barrier.proximal_value(&x)) / t;
        let finished = |converged| Outcome { x: x.clone(), iterations, converged, gap };
        match centring {
            _ if done(&x) => return finished(true),
            Centring::Centred if gap <= settings.gap_tolerance * objective.gap_scale(&x) => return finished(true),
            Centring::Centred => t *= settings.growth,
            Centring::Stuck => return finished(false),
        }
    }
}

enum Centring {
    Centred,
    /// No usable Newton step, or out of iterations.
    Stuck,
}

/// Below this half squared Newton decrement a step that cannot be taken is rounding, not a
/// problem: the distance to the central point it means costs about `decrement / t`.
const STALL_DECREMENT: f64 = 1e-3;

/// Newton's method on `t f + phi` from `x`.
#[allow(clippy::too_many_arguments)]
fn centre(
    objective: &dyn Objective,
    barrier: &Barrier,
    affine: &Affine,
    split: &Split,
    x: &mut DVector<f64>,
    t: f64,
    settings: &Settings,
    iterations: &mut usize,
    done: &dyn Fn(&DVector<f64>) -> bool,
) -> Centring {
    while *iterations < settings.max_iterations {
        let Some((dx, slope)) = newton_step(objective, barrier, affine, split, x, t) else { return Centring::Stuck };
        let decrement = -slope / 2.0;
        if decrement <= settings.newton_tolerance {
            return Centring::Centred;
        }
        *iterations += 1;
        let Some(alpha) = line_search(objective, barrier, x, &dx, t, slope) else {
            return if decrement <= STALL_DECREMENT { Centring::Centred } else { Centring::Stuck };
        };
        let moved = (&dx * alpha).amax() > 4.0 * f64::EPSILON * x.amax();
        *x += &dx * alpha;
        if done(x) {
            return Centring::Centred;
        }
        if !moved {
            // The step is below the rounding of x: the decrement left is noise in the gradient.
            return if decrement <= STALL_DECREMENT { Centring::Centred } else { Centring::Stuck };
        }
    }
    Centring::Stuck
}

/// The Newton direction in x and the directional derivative `g . dx` (negative).
fn newton_step(
    objective: &dyn Objective,
    barrier: &Barrier,
    affine: &Affine,
    split: &Split,
    x: &DVector<f64>,
    t: f64,
) -> Option<(DVector<f64>, f64)> {
    let (barrier_gradient, barrier_hessian) = barrier.derivatives(x)?;
    let gradient = affine.reduce_vector(objective.gradient(x) * t + barrier_gradient);
    let dense = affine.reduce_matrix(objective.dense_hessian() * t + barrier_hessian);
    let dw = split.solve(&dense, t, &gradient)?;
    let slope = -gradient.dot(&dw);
    Some((affine.to_x(-dw), slope))
}

/// The eigenvectors `[Q1 Q2]` of the data Hessian `H = U^T G U` (in the reduced variables):
/// Q1 for its non-zero eigenvalues `h1`, Q2 for the null space of U, whose eigenvalues are
/// rounding (at most `rows(U)` are non-zero). Fixed for the whole path.
struct Split {
    q: DMatrix<f64>,
    range: usize,
    h1: DMatrix<f64>,
}

/// Eigenvalues of H below this times the largest are rounding of a structural zero.
const SPLIT_TOLERANCE: f64 = 64.0 * f64::EPSILON;

impl Split {
    fn new(objective: &dyn Objective, affine: &Affine) -> Option<Split> {
        let n = objective.dense_hessian().ncols();
        let n = affine.basis.as_ref().map_or(n, |z| z.ncols());
        let Some((u, g)) = objective.low_rank() else {
            return Some(Split { q: DMatrix::identity(n, n), range: 0, h1: DMatrix::zeros(0, 0) });
        };
        let u = affine.reduce_rows(u);
        let h = u.tr_mul(&(g * &u));
        let h = (&h + h.transpose()) * 0.5;
        let eigen = nalgebra::SymmetricEigen::try_new(h, f64::EPSILON, 1000 * n.max(1))?;
        let largest = eigen.eigenvalues.amax();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
        let significant = order.iter().filter(|&&k| eigen.eigenvalues[k] > SPLIT_TOLERANCE * largest).count();
        let range = significant.min(u.nrows());
        let q = DMatrix::from_fn(n, n, |i, c| eigen.eigenvectors[(i, order[c])]);
        let h1 = DMatrix::from_diagonal(&DVector::from_fn(range, |c, _| eigen.eigenvalues[order[c]]));
        Some(Split { q, range, h1 })
    }

    /// `(B + t U^T G U)^-1 g` by block elimination of the null-space block.
    fn solve(&self, b: &DMatrix<f64>, t: f64, g: &DVector<f64>) -> Option<DVector<f64>> {
        let (n, r1) = (self.q.ncols(), self.range);
        let rotated = self.q.tr_mul(&(b * &self.q));
        let gq = self.q.tr_mul(g);
        let k11 = rotated.view((0, 0), (r1, r1)) + &self.h1 * t;
        let k12 = rotated.view((0, r1), (r1, n - r1));
        let k22 = rotated.view((r1, r1), (n - r1, n - r1)).into_owned();
        let (g1, g2) = (gq.rows(0, r1), gq.rows(r1, n - r1));
        let (x, z, schur) = if n > r1 {
            let k22 = cholesky_with_jitter(k22)?;
            let x = k22.solve(&k12.transpose());
            let z = k22.solve(&g2.into_owned());
            let schur = &k11 - k12 * &x;
            (x, z, schur)
        } else {
            (DMatrix::zeros(0, r1), DVector::zeros(0), k11)
        };
        let d1 = if r1 > 0 { cholesky_with_jitter(schur)?.solve(&(g1 - k12 * &z)) } else { DVector::zeros(0) };
        let d2 = z - x * &d1;
        let mut d = DVector::zeros(n);
        d.rows_mut(0, r1).copy_from(&d1);
        d.rows_mut(r1, n - r1).copy_from(&d2);
        let y = &self.q * d;
        y.iter().all(|v| v.is_finite()).then_some(y)
    }
}

/// Cholesky of a symmetric positive definite matrix; on failure (rounding near the boundary)
/// once more with a relative 1e-12 added to the diagonal.
fn cholesky_with_jitter(m: DMatrix<f64>) -> Option<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    if let Some(c) = m.clone().cholesky() {
        return Some(c);
    }
    let bump = 1e-12 * m.diagonal().amax().max(f64::MIN_POSITIVE);
    let n = m.nrows();
    (m + DMatrix::identity(n, n) * bump).cholesky()
}

/// Backtracking (Armijo, 1/4) with feasibility: the step length, `None` if no step helps.
fn line_search(objective: &dyn Objective, barrier: &Barrier, x: &DVector<f64>, dx: &DVector<f64>, t: f64, slope: f64) -> Option<f64> {
    let phi = barrier.value(x)?;
    let mut alpha = 1.0;
    while alpha > 1e-14 {
        let step = dx * alpha;
        if let Some(next) = barrier.value(&(x + &step)) {
            let change = t * objective.change(x, &step) + (next - phi);
            if change <= 0.25 * alpha * slope {
                return Some(alpha);
            }
        }
        alpha *= 0.5;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Quadratic {
        dense: DMatrix<f64>,
        u: DMatrix<f64>,
        g: DMatrix<f64>,
    }

    impl Objective for Quadratic {
        fn change(&self, _: &DVector<f64>, _: &DVector<f64>) -> f64 {
            0.0
        }
        fn gradient(&self, x: &DVector<f64>) -> DVector<f64> {
            x.clone()
        }
        fn dense_hessian(&self) -> &DMatrix<f64> {
            &self.dense
        }
        fn gap_scale(&self, _: &DVector<f64>) -> f64 {
            1.0
        }
        fn low_rank(&self) -> Option<(&DMatrix<f64>, &DMatrix<f64>)> {
            Some((&self.u, &self.g))
        }
    }

    #[test]
    fn split_solve_equals_the_direct_solve() {
        let n = 7;
        let value = |i: usize, j: usize| (((i * 7 + j * 3) as f64).powi(2) * 0.37).sin();
        let a = DMatrix::from_fn(n, n, value);
        let b = &a * a.transpose() + DMatrix::identity(n, n);
        let u = DMatrix::from_fn(3, n, |i, j| value(i + 11, j));
        let g = DMatrix::from_fn(3, 3, |i, j| if i == j { 2.0 } else { 0.5 });
        let objective = Quadratic { dense: DMatrix::zeros(n, n), u: u.clone(), g: g.clone() };
        let basis = DMatrix::from_fn(n, 5, |i, j| value(i + 3, j + 5));
        for affine in [Affine { basis: None }, Affine { basis: Some(basis.clone()) }] {
            let split = Split::new(&objective, &affine).unwrap();
            let bw = affine.reduce_matrix(b.clone());
            let uw = affine.reduce_rows(&u);
            let rhs = DVector::from_fn(bw.nrows(), |i, _| value(i, 1));
            let t = 1e3;
            let direct = (&bw + uw.transpose() * &g * &uw * t).cholesky().unwrap().solve(&rhs);
            let solved = split.solve(&bw, t, &rhs).unwrap();
            assert!((&solved - &direct).amax() < 1e-9 * direct.amax(), "{solved} vs {direct}");
        }
    }
}
