//! Physically consistent estimation: the standard parameters `theta` of a robot that can exist,
//! closest to the data.
//!
//! The problem: minimize the weighted residual `||W^1/2 (Y_b P theta - tau)||^2` over theta such
//! that every link's pseudo-inertia is positive semidefinite (hence `m >= 0` and the triangle
//! inequalities; the fit's are strictly positive definite, so the mass matrix is positive
//! definite at every q), the armature and the
//! friction coefficients are non-negative, optional bounds hold (masses within +-50 % of the
//! table, ...), and linear equalities `C theta = d` hold exactly (structural zeros of the
//! generated code). A small regularization toward the reference theta picks the solution in the
//! directions the data cannot see.
//!
//! With the normal equations, the residual is `cost_LS + (P theta - beta_LS)^T F (P theta -
//! beta_LS)` (F: the information matrix of the weighted estimate), so the problem is a convex
//! quadratic with linear matrix inequalities: a small semidefinite program.
//!
//! # Method: a barrier (interior-point) method, not log-Cholesky + Levenberg-Marquardt
//!
//! Both need no system BLAS and only tiny dense systems. The barrier method was chosen because
//! the problem is convex and it keeps it so:
//! - It finds the global optimum and bounds the distance to it: on the central path the cost
//!   is within about `(degree + proximal) / t` of the optimum, reported as
//!   [`ConsistentFit::gap`]. A log-Cholesky
//!   parametrization makes the cost non-convex in the new variables.
//! - Equalities are exact: the iteration moves on `theta = theta_0 + Z w` (Z spans the null
//!   space of C), single-parameter equalities (`theta_k = value`) are restored bit-exactly.
//!   Log-Cholesky cannot fix, say, `ixy = 0` by a variable and needs a penalty.
//! - Bounds and non-negativity are linear inequalities of the same barrier; a parameter at its
//!   bound (zero friction, a thin link) is approached to within the gap, while a log or square
//!   parametrization stalls there.
//!
//! The cost: a strictly feasible start. The reference (table) theta is used when it is strictly
//! inside (after projection onto the equalities); otherwise a phase I problem (minimize s with
//! `J_i + s E_i > 0`, slacks `+ s`) finds one, and reports which constraint is infeasible.
//! Each Newton step solves `B + t P^T F P` by block elimination in the range and null space
//! of the data term (see `path`), so the data's weight growing with t does not ruin its
//! accuracy; a proximal term toward the reference that does not grow with t keeps the
//! directions the data do not see near the reference while t is small.

mod barrier;
mod equality;
mod objective;
mod path;

pub use equality::Equality;

use crate::error::Error;
use crate::inertia::{LinkInertia, min_eigenvalue};
use crate::layout::{Kind, Layout};
use crate::least_squares::Estimate;
use barrier::{Barrier, MatrixInequality, Proximal, ScalarInequality};
use equality::{SolutionSet, solution_set};
use nalgebra::{DMatrix, DVector, Matrix4};
use objective::{DataObjective, PhaseOneObjective};
use path::{Affine, Settings, follow};

/// Lower and upper bounds on standard parameters (infinite: none).
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    pub lower: DVector<f64>,
    pub upper: DVector<f64>,
}

impl Bounds {
    /// No bounds on `len` parameters.
    pub fn none(len: usize) -> Self {
        Bounds { lower: DVector::from_element(len, f64::NEG_INFINITY), upper: DVector::from_element(len, f64::INFINITY) }
    }

    /// Sets `lower <= theta[index] <= upper` (ignored for an index out of range; `solve` checks
    /// the lengths, not the indices).
    pub fn with(mut self, index: usize, lower: f64, upper: f64) -> Self {
        if index < self.lower.len() {
            self.lower[index] = lower;
            self.upper[index] = upper;
        }
        self
    }

    /// Every link mass within `(1 -+ fraction)` of the reference mass.
    ///
    /// ```
    /// use js10_identify::{Bounds, Layout};
    /// use nalgebra::DVector;
    /// let layout = Layout::per_joint(1);
    /// let mut reference = DVector::zeros(13);
    /// reference[0] = 2.0;
    /// let bounds = Bounds::masses_within(&layout, &reference, 0.5);
    /// assert_eq!((bounds.lower[0], bounds.upper[0]), (1.0, 3.0));
    /// ```
    pub fn masses_within(layout: &Layout, reference: &DVector<f64>, fraction: f64) -> Self {
        layout.links().iter().fold(Self::none(layout.len()), |bounds, slots| {
            let k = slots.inertial[0];
            let m = reference.get(k).copied().unwrap_or(f64::NAN).abs();
            bounds.with(k, m * (1.0 - fraction), m * (1.0 + fraction))
        })
    }
}

/// Options of the consistent fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsistentOptions {
    /// Weight of `sum_k ((theta_k - reference_k) / scale_k)^2` in the cost (which is in units of
    /// the weighted residual, about one per row). Must be > 0: it fixes the parameters the data
    /// do not see. The default 1e-6 makes a deviation of one scale (|reference|, or 1 % of the
    /// largest reference of that kind where it is 0) cost a millionth of one row's residual.
    pub regularization: f64,
    /// Stop when the cost is proven within this of the optimum, relative to the cost above the
    /// least squares cost (plus regularization) where that exceeds 1, absolute below (the units
    /// of the weighted residual: 1 is about one standard deviation of one parameter
    /// combination). Rounding limits it to about 1e-12 relative.
    pub gap_tolerance: f64,
    /// Newton steps over both phases.
    pub max_iterations: usize,
}

impl Default for ConsistentOptions {
    fn default() -> Self {
        ConsistentOptions { regularization: 1e-6, gap_tolerance: 1e-8, max_iterations: 500 }
    }
}

/// The consistent estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistentFit {
    /// Standard parameters (the layout's order).
    pub theta: DVector<f64>,
    /// `P theta`: the base parameters of `theta`.
    pub beta: DVector<f64>,
    /// The weighted residual at `theta` (the same units as [`Estimate::weighted_cost`]).
    pub cost: f64,
    /// The weighted residual of the unconstrained estimate: `cost >= least_squares_cost`.
    pub least_squares_cost: f64,
    /// The regularization term at `theta`.
    pub regularization_cost: f64,
    /// Bound on `cost + regularization_cost` above the constrained optimum (same units).
    pub gap: f64,
    /// Newton steps of the fit, and of phase I (0 when the reference was strictly feasible).
    pub iterations: usize,
    pub feasibility_iterations: usize,
    pub converged: bool,
    /// The smallest eigenvalue of each link's pseudo-inertia (>= 0 for a consistent link).
    pub min_pseudo_inertia_eigenvalues: Vec<f64>,
}

/// A consistent fit to set up and solve: the weighted estimate, the map `P` (r x np) from
/// standard to base parameters, the layout of `theta` and the reference (table) parameters.
///
/// ```
/// use js10_identify::{Accumulator, ConsistentProblem, Layout, Options, estimate, check_theta};
/// use nalgebra::{DMatrix, DVector};
/// // One link, all 13 standard parameters seen directly (P = identity), data from a body whose
/// // mass the noise made negative: the least squares estimate is not physical.
/// let layout = Layout::per_joint(1);
/// let mut truth = DVector::zeros(13);
/// truth[0] = -0.01; // "mass"
/// for k in 4..7 { truth[k] = 0.1; }
/// let mut acc = Accumulator::new(1, layout.names()).unwrap();
/// for s in 0..200 {
///     let row = DMatrix::from_fn(1, 13, |_, k| (((s * 13 + k) as f64).powi(2) * 0.618).sin());
///     acc.add(&row, &(&row * &truth + DVector::from_element(1, 1e-3 * (s as f64).cos()))).unwrap();
/// }
/// let wls = estimate(&acc.finish(), &Options::default()).unwrap();
/// let mut reference = DVector::zeros(13);
/// reference[0] = 1.0;
/// for k in 4..7 { reference[k] = 0.1; }
/// let fit = ConsistentProblem::new(&wls, &DMatrix::identity(13, 13), &layout, &reference).solve().unwrap();
/// assert!(fit.converged && check_theta(&fit.theta, &layout, 1e-9).is_ok());
/// assert!(fit.cost >= fit.least_squares_cost);
/// ```
#[derive(Clone, Debug)]
pub struct ConsistentProblem<'a> {
    estimate: &'a Estimate,
    projection: &'a DMatrix<f64>,
    layout: &'a Layout,
    reference: &'a DVector<f64>,
    bounds: Option<Bounds>,
    equalities: Vec<Equality>,
    options: ConsistentOptions,
}

/// Phase I ends once the constraints hold with this margin (in units of their scales).
const PHASE_ONE_MARGIN: f64 = 1e-2;
/// Phase I's pull toward the reference, which keeps it bounded.
const PHASE_ONE_REGULARIZATION: f64 = 1e-4;
/// A pseudo-inertia fixed by the equalities may be this far (relative) from semidefinite.
const FIXED_TOLERANCE: f64 = 1e-9;

impl<'a> ConsistentProblem<'a> {
    pub fn new(estimate: &'a Estimate, projection: &'a DMatrix<f64>, layout: &'a Layout, reference: &'a DVector<f64>) -> Self {
        ConsistentProblem {
            estimate,
            projection,
            layout,
            reference,
            bounds: None,
            equalities: Vec::new(),
            options: ConsistentOptions::default(),
        }
    }

    pub fn with_bounds(mut self, bounds: Bounds) -> Self {
        self.bounds = Some(bounds);
        self
    }

    /// Adds equalities that must hold exactly.
    pub fn with_equalities(mut self, equalities: impl IntoIterator<Item = Equality>) -> Self {
        self.equalities.extend(equalities);
        self
    }

    pub fn with_options(mut self, options: ConsistentOptions) -> Self {
        self.options = options;
        self
    }

    /// Solves the fit. Errors: dimensions or values that do not fit together, contradictory
    /// equalities, or constraints no physical robot meets (naming the constraint).
    pub fn solve(&self) -> Result<ConsistentFit, Error> {
        self.check()?;
        let scales = parameter_scales(self.layout, self.reference);
        let set = solution_set(&self.equalities, self.reference)?;
        let bounds = self.bounds.clone().unwrap_or_else(|| Bounds::none(self.layout.len()));
        let mut barrier = self.barrier(&set, &bounds)?;
        let settings = Settings {
            gap_tolerance: self.options.gap_tolerance,
            max_iterations: self.options.max_iterations,
            growth: 10.0,
            newton_tolerance: 1e-6,
        };
        let (start, feasibility_iterations) = match barrier.value(&set.origin) {
            Some(_) => (set.origin.clone(), 0),
            None => phase_one(&barrier, &set, &scales, &settings)?,
        };
        let objective = DataObjective::new(self.estimate, self.projection, self.reference, &scales, self.options.regularization);
        let affine = Affine { basis: set.basis.clone() };
        barrier.proximal = Some(Proximal { center: self.reference.clone(), weights: scales.map(|s| 1.0 / (s * s)) });
        let t0 = barrier.degree() / objective.value(&start).max(1.0);
        let remaining = Settings { max_iterations: settings.max_iterations.saturating_sub(feasibility_iterations), ..settings };
        let outcome = follow(&objective, &barrier, &affine, start, t0, &remaining, &|_| false);
        let mut theta = outcome.x;
        for &(k, value) in &set.exact {
            theta[k] = value;
        }
        Ok(self.report(&objective, theta, outcome.iterations, feasibility_iterations, outcome.converged, outcome.gap))
    }

    fn check(&self) -> Result<(), Error> {
        let (r, np) = (self.estimate.beta.len(), self.layout.len());
        let dimension = |what: &str, expected, found| Error::Dimension { what: what.to_string(), expected, found };
        let e = self.estimate;
        if e.information.shape() != (r, r) || e.covariance.shape() != (r, r) {
            return Err(dimension(
                "rows and columns of the estimate's information and covariance (one per base parameter)",
                r,
                e.information.nrows(),
            ));
        }
        if self.projection.nrows() != r {
            return Err(dimension("rows of P (one per base parameter of the estimate)", r, self.projection.nrows()));
        }
        if self.projection.ncols() != np {
            return Err(dimension("columns of P (one per standard parameter of the layout)", np, self.projection.ncols()));
        }
        if self.reference.len() != np {
            return Err(dimension("entries of the reference theta (the layout's length)", np, self.reference.len()));
        }
        if let Some(k) = self.reference.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidInput(format!("reference theta[{k}] ('{}') is not finite", self.layout.names()[k])));
        }
        if self.projection.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidInput("P has a non-finite entry".into()));
        }
        if let Some(b) = &self.bounds {
            if b.lower.len() != np || b.upper.len() != np {
                return Err(dimension("entries of the bounds (the layout's length)", np, b.lower.len().min(b.upper.len())));
            }
            if let Some(k) = (0..np).find(|&k| b.lower[k].is_nan() || b.upper[k].is_nan() || b.lower[k] > b.upper[k]) {
                let name = &self.layout.names()[k];
                return Err(Error::InvalidInput(format!("bounds of '{name}': [{}, {}] is empty or NaN", b.lower[k], b.upper[k])));
            }
        }
        let o = &self.options;
        let positive = |v: f64| v > 0.0 && v.is_finite();
        if !positive(o.regularization) || !positive(o.gap_tolerance) || o.max_iterations == 0 {
            return Err(Error::InvalidInput(format!(
                "options: regularization ({}) and gap_tolerance ({}) must be > 0 and max_iterations >= 1; the defaults are 1e-6, 1e-8, 500",
                o.regularization, o.gap_tolerance
            )));
        }
        Ok(())
    }

    /// The constraints as barrier terms in theta; those the equalities fix are checked and left out.
    fn barrier(&self, set: &SolutionSet, bounds: &Bounds) -> Result<Barrier, Error> {
        let names = self.layout.names();
        let mut barrier = Barrier::default();
        for (link, slots) in self.layout.links().iter().enumerate() {
            if slots.inertial.iter().all(|&k| set.fixed[k]) {
                let j = LinkInertia::from_theta(&set.origin, slots).pseudo_inertia();
                let lowest = min_eigenvalue(&j).unwrap_or(f64::NAN);
                if lowest.is_nan() || lowest < -FIXED_TOLERANCE * j.amax() {
                    return Err(Error::Infeasible(format!(
                        "link {}: the equalities fix every inertial parameter, to a pseudo-inertia with eigenvalue {lowest:.3e}",
                        link + 1
                    )));
                }
                continue;
            }
            let matrices = pseudo_inertia_basis().to_vec();
            barrier.matrices.push(MatrixInequality { constant: Matrix4::zeros(), variables: slots.inertial.to_vec(), matrices, link });
        }
        let non_negative: Vec<usize> = self.layout.links().iter().flat_map(|s| s.non_negative().collect::<Vec<_>>()).collect();
        for (k, name) in names.iter().enumerate() {
            let lower = if non_negative.contains(&k) { bounds.lower[k].max(0.0) } else { bounds.lower[k] };
            for (bound, sign, relation) in [(lower, 1.0, ">="), (bounds.upper[k], -1.0, "<=")] {
                if bound.is_infinite() {
                    continue;
                }
                let label = format!("{name} {relation} {bound:.6e}");
                if set.fixed[k] {
                    if sign * (set.origin[k] - bound) < -FIXED_TOLERANCE * (1.0 + bound.abs()) {
                        return Err(Error::Infeasible(format!("{label}, but the equalities fix it at {:.6e}", set.origin[k])));
                    }
                    continue;
                }
                barrier.scalars.push(ScalarInequality { constant: -sign * bound, terms: vec![(k, sign)], label });
            }
        }
        Ok(barrier)
    }

    fn report(
        &self,
        objective: &DataObjective,
        theta: DVector<f64>,
        iterations: usize,
        feasibility: usize,
        converged: bool,
        gap: f64,
    ) -> ConsistentFit {
        let beta = self.projection * &theta;
        let (excess, regularization_cost) = objective.parts(&theta);
        let min_pseudo_inertia_eigenvalues = self
            .layout
            .links()
            .iter()
            .map(|s| min_eigenvalue(&LinkInertia::from_theta(&theta, s).pseudo_inertia()).unwrap_or(f64::NAN))
            .collect();
        ConsistentFit {
            theta,
            beta,
            cost: self.estimate.weighted_cost + excess,
            least_squares_cost: self.estimate.weighted_cost,
            regularization_cost,
            gap,
            iterations,
            feasibility_iterations: feasibility,
            converged,
            min_pseudo_inertia_eigenvalues,
        }
    }
}

/// `d J / d theta_k` for m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz (J is linear in them).
fn pseudo_inertia_basis() -> [Matrix4<f64>; 10] {
    std::array::from_fn(|k| {
        let mut p = [0.0; 10];
        p[k] = 1.0;
        LinkInertia::from_standard(&p).pseudo_inertia()
    })
}

/// Typical magnitude of each parameter: |reference|, at least 1 % of the largest |reference| of
/// the same kind (1 where all are zero).
fn parameter_scales(layout: &Layout, reference: &DVector<f64>) -> DVector<f64> {
    let kinds = layout.kinds();
    let largest = |kind: Kind| (0..kinds.len()).filter(|&k| kinds[k].0 == kind).map(|k| reference[k].abs()).fold(0.0, f64::max);
    DVector::from_fn(layout.len(), |k, _| {
        let scale = reference[k].abs().max(0.01 * largest(kinds[k].0));
        if scale > 0.0 { scale } else { 1.0 }
    })
}

/// A strictly feasible start: minimize s subject to `J_i + s E_i > 0` and `slack + s scale > 0`.
fn phase_one(barrier: &Barrier, set: &SolutionSet, scales: &DVector<f64>, settings: &Settings) -> Result<(DVector<f64>, usize), Error> {
    let np = set.origin.len();
    let (lifted, s0) = lift(barrier, &set.origin, scales);
    let mut x = set.origin.clone().resize_vertically(np + 1, 0.0);
    x[np] = s0;
    let basis = set.basis.as_ref().map(|z| {
        let mut lifted_basis = DMatrix::zeros(np + 1, z.ncols() + 1);
        lifted_basis.view_mut((0, 0), (np, z.ncols())).copy_from(z);
        lifted_basis[(np, z.ncols())] = 1.0;
        lifted_basis
    });
    let objective = PhaseOneObjective::new(&set.origin, scales, PHASE_ONE_REGULARIZATION);
    let phase = Settings { gap_tolerance: 1e-8, ..*settings };
    let t0 = 1.0;
    let outcome = follow(&objective, &lifted, &Affine { basis }, x, t0, &phase, &|x| x[np] < -PHASE_ONE_MARGIN);
    let theta = outcome.x.rows(0, np).into_owned();
    if outcome.x[np] < 0.0 && barrier.value(&theta).is_some() {
        return Ok((theta, outcome.iterations));
    }
    Err(Error::Infeasible(tightest(barrier, &theta, scales)))
}

/// The phase I constraints (s at index np, `s + 1 > 0` keeps it bounded) and a start value of s
/// that makes them hold.
fn lift(barrier: &Barrier, theta: &DVector<f64>, scales: &DVector<f64>) -> (Barrier, f64) {
    let np = theta.len();
    let mut lifted = barrier.clone();
    let mut s0: f64 = 0.0;
    for m in &mut lifted.matrices {
        let scale = block_scale(m, scales);
        m.variables.push(np);
        m.matrices.push(Matrix4::identity() * scale);
        let lowest = min_eigenvalue(&m.value(&theta.clone().resize_vertically(np + 1, 0.0))).unwrap_or(f64::INFINITY);
        s0 = s0.max(-lowest / scale);
    }
    for s in &mut lifted.scalars {
        let scale = s.terms.first().map_or(1.0, |&(k, _)| scales[k]);
        s0 = s0.max(-s.slack(&theta.clone().resize_vertically(np + 1, 0.0)) / scale);
        s.terms.push((np, scale));
    }
    lifted.scalars.push(ScalarInequality { constant: 1.0, terms: vec![(np, 1.0)], label: "phase I bound".into() });
    (lifted, s0.min(1e12) + 1.0)
}

/// A pseudo-inertia's scale: the mean of the scales of its mass and inertia entries.
fn block_scale(m: &MatrixInequality, scales: &DVector<f64>) -> f64 {
    let v = &m.variables;
    (scales[v[0]] + scales[v[4]] + scales[v[5]] + scales[v[6]]) / 4.0
}

/// Names the constraint farthest from holding at theta (relative to its scale).
fn tightest(barrier: &Barrier, theta: &DVector<f64>, scales: &DVector<f64>) -> String {
    let mut worst = (f64::INFINITY, String::from("no constraint is violated, yet no strictly feasible point was found"));
    for m in &barrier.matrices {
        let lowest = min_eigenvalue(&m.value(theta)).unwrap_or(f64::NEG_INFINITY) / block_scale(m, scales);
        if lowest < worst.0 {
            worst = (
                lowest,
                format!("link {}: its pseudo-inertia cannot be made positive definite under the bounds and equalities", m.link + 1),
            );
        }
    }
    for s in &barrier.scalars {
        let slack = s.slack(theta) / s.terms.first().map_or(1.0, |&(k, _)| scales[k]);
        if slack < worst.0 {
            worst = (slack, format!("{} cannot hold together with the other constraints", s.label));
        }
    }
    worst.1 + "; relax the bounds or equalities"
}
