//! The barrier method (Boyd & Vandenberghe, ch. 11): minimize `t f(x) + phi(x)` by Newton's
//! method for growing `t`, on the affine set `x = origin + Z w` of the equality constraints.
//!
//! The objective's Hessian may have a low-rank part `U^T G U` with a huge weight (the data's
//! information matrix, times t): the Newton system `B + t U^T G U` is then solved by the
//! Woodbury identity, which only factors `B` (barrier and regularization, moderate) and
//! `G^-1 / t + U B^-1 U^T` (r x r), never the ill-conditioned sum.

use super::barrier::Barrier;
use nalgebra::{DMatrix, DVector};

/// A convex objective with exact differences (no cancellation at large values).
pub(crate) trait Objective {
    /// `f(x + dx) - f(x)`.
    fn change(&self, x: &DVector<f64>, dx: &DVector<f64>) -> f64;
    fn gradient(&self, x: &DVector<f64>) -> DVector<f64>;
    /// The Hessian except its low-rank part.
    fn dense_hessian(&self) -> &DMatrix<f64>;
    /// `(U, G^-1)`: the Hessian's low-rank part is `U^T G U`.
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
    /// Stop when `degree / t` (the duality gap bound) is below this.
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
    /// `degree / t` at the end: the bound on `f(x) - min f`.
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
    let mut t = t0;
    let mut iterations = 0;
    loop {
        let centring = centre(objective, barrier, affine, &mut x, t, settings, &mut iterations, done);
        let gap = degree / t;
        let finished = |converged| Outcome { x: x.clone(), iterations, converged, gap };
        match centring {
            _ if done(&x) => return finished(true),
            Centring::Centred if gap <= settings.gap_tolerance => return finished(true),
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

/// Below this half squared Newton decrement a failed line search is rounding, not a problem.
const STALL_DECREMENT: f64 = 1e-6;

/// Newton's method on `t f + phi` from `x`.
#[allow(clippy::too_many_arguments)]
fn centre(
    objective: &dyn Objective,
    barrier: &Barrier,
    affine: &Affine,
    x: &mut DVector<f64>,
    t: f64,
    settings: &Settings,
    iterations: &mut usize,
    done: &dyn Fn(&DVector<f64>) -> bool,
) -> Centring {
    while *iterations < settings.max_iterations {
        let Some((dx, slope)) = newton_step(objective, barrier, affine, x, t) else { return Centring::Stuck };
        let decrement = -slope / 2.0;
        if decrement <= settings.newton_tolerance {
            return Centring::Centred;
        }
        *iterations += 1;
        let Some(alpha) = line_search(objective, barrier, x, &dx, t, slope) else {
            return if decrement <= STALL_DECREMENT { Centring::Centred } else { Centring::Stuck };
        };
        *x += dx * alpha;
        if done(x) {
            return Centring::Centred;
        }
    }
    Centring::Stuck
}

/// The Newton direction in x and the directional derivative `g . dx` (negative).
fn newton_step(objective: &dyn Objective, barrier: &Barrier, affine: &Affine, x: &DVector<f64>, t: f64) -> Option<(DVector<f64>, f64)> {
    let (barrier_gradient, barrier_hessian) = barrier.derivatives(x)?;
    let gradient = affine.reduce_vector(objective.gradient(x) * t + barrier_gradient);
    let dense = affine.reduce_matrix(objective.dense_hessian() * t + barrier_hessian);
    let low_rank = objective.low_rank().map(|(u, g_inverse)| (affine.reduce_rows(u), g_inverse / t));
    let dw = solve(dense, &gradient, low_rank.as_ref().map(|(u, m)| (u, m)))?;
    let slope = -gradient.dot(&dw);
    Some((affine.to_x(-dw), slope))
}

/// `(B + U^T M0^-1 U)^-1 g` by the Woodbury identity, where `M0 = G^-1 / t`.
fn solve(b: DMatrix<f64>, g: &DVector<f64>, low_rank: Option<(&DMatrix<f64>, &DMatrix<f64>)>) -> Option<DVector<f64>> {
    let cholesky = cholesky_with_jitter(b)?;
    let mut y = cholesky.solve(g);
    if let Some((u, m0)) = low_rank {
        let w = cholesky.solve(&u.transpose());
        let m = cholesky_with_jitter(m0 + u * &w)?;
        y -= w * m.solve(&(u * &y));
    }
    y.iter().all(|v| v.is_finite()).then_some(y)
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
