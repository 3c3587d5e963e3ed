//! The operational-space (task-space) dynamics of Khatib 1987, paper eqs. 9-11:
//!
//! ```text
//! Lambda = (J A^-1 J^T)^-1
//! Jbar^T = Lambda J A^-1
//! mu     = Jbar^T b - Lambda Jdot qd
//! p      = Jbar^T g
//! ```
//!
//! for an M-row task Jacobian J (the full 6-D task or a selection of its rows, see
//! [`TaskRows`]). Fixed-size, on the stack, no heap allocation. A is factored once,
//! `A = L D L^T` (a Cholesky factorization without square roots); with `Y = L^-1 J^T`,
//! `J A^-1 J^T = Y^T D^-1 Y` (symmetric positive semidefinite by construction) and
//! `J A^-1 x = Y^T D^-1 L^-1 x`. A is never inverted explicitly.
//!
//! # Singularities
//! At a kinematic singularity `J A^-1 J^T` loses rank and Lambda does not exist. Its conditioning
//! is measured by the 1-norm condition number `kappa = |S|_1 |S^-1|_1` of `S = J A^-1 J^T` (exact
//! from the inverse the computation forms anyway; for symmetric S it bounds the 2-norm condition
//! number: `cond_2 <= kappa <= M cond_2`). Up to [`Regularization::condition_threshold`] the
//! result is exact ([`Conditioning::Regular`]). Beyond it, Lambda is replaced by the damped
//! `(S + d I)^-1` with `d = (1 - (threshold / kappa)^2) |S|_1 / threshold`: zero at the threshold
//! (so the torques stay continuous as the arm enters the damped region) and growing to
//! `|S|_1 / threshold` at the singularity, where it bounds the damped matrix's condition number
//! by `threshold + 1` and its norm by `threshold / |S|_1`. This is the adaptive damped least
//! squares of Chiaverini (1997) with the smallest eigenvalue of S estimated by `|S|_1 / kappa`.
//! The state is reported as a [`Conditioning`] value, never logged.
//!
//! For the 6-D task, S mixes linear (m) and angular (rad) rows; kappa is measured in SI units,
//! which for a metre-sized arm weighs the two about equally.

use crate::linalg::{self, Ldlt};
use crate::model::CycleState;
use crate::task::TaskRows;
use nalgebra::{ArrayStorage, SMatrix, SVector};
use std::fmt;

/// When the task-space inertia is damped instead of inverted exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regularization {
    condition_threshold: f64,
}

impl Regularization {
    /// Damping starts when the 1-norm condition number of `J A^-1 J^T` exceeds 1e5. For the
    /// JS-10's 6-D task the condition number is at least ~200 and grows as 8-23 / q5^2 near the
    /// wrist singularity (at the zero pose and at the benchmark pose), so damping starts 0.5-0.9
    /// degrees from `q5 = 0`, where the exact Lambda is already 100-600 times its size at a
    /// regular pose; from there on the damping holds it at about that size (at most
    /// `threshold / |S|_1`) down to the singularity. About 90 % of uniformly random JS-10
    /// configurations stay exact. The exact inverse loses about log10(condition) digits: 5 at
    /// the threshold.
    pub const DEFAULT: Self = Regularization { condition_threshold: 1e5 };

    /// A threshold in `[1, 1e12]`: below 1 no matrix is regular, above 1e12 the exact inverse is
    /// dominated by rounding before damping starts.
    pub fn new(condition_threshold: f64) -> Option<Self> {
        (1.0..=1e12).contains(&condition_threshold).then_some(Regularization { condition_threshold })
    }

    pub fn condition_threshold(&self) -> f64 {
        self.condition_threshold
    }
}

impl Default for Regularization {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// How well the task is conditioned at this state, and what the computation did about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Conditioning {
    /// `J A^-1 J^T` is well conditioned: Lambda, mu and p are exact.
    Regular {
        /// 1-norm condition number of `J A^-1 J^T`.
        condition: f64,
    },
    /// Ill-conditioned, still invertible: Lambda is the damped `(J A^-1 J^T + damping I)^-1`.
    Damped { condition: f64, damping: f64 },
    /// Numerically singular (its L D L^T factorization failed or its inverse overflowed): Lambda
    /// is damped with the largest damping. A task Jacobian that is exactly zero gives
    /// `damping = 0` and Lambda, mu, p all zero (the task cannot be actuated).
    Singular { damping: f64 },
}

impl Conditioning {
    pub fn is_regular(&self) -> bool {
        matches!(self, Conditioning::Regular { .. })
    }
}

impl fmt::Display for Conditioning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Conditioning::Regular { condition } => write!(f, "regular (condition number {condition:.3e})"),
            Conditioning::Damped { condition, damping } => {
                write!(f, "ill-conditioned: J A^-1 J^T has condition number {condition:.3e}; Lambda damped by {damping:.3e}")
            }
            Conditioning::Singular { damping } => write!(f, "singular: J A^-1 J^T is not invertible; Lambda damped by {damping:.3e}"),
        }
    }
}

/// An input of the computation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    MassMatrix,
    Bias,
    Gravity,
    Jacobian,
    JdotQdot,
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Input::MassMatrix => "the mass matrix A",
            Input::Bias => "the bias torques b",
            Input::Gravity => "the gravity torques g",
            Input::Jacobian => "the Jacobian J",
            Input::JdotQdot => "Jdot qd",
        })
    }
}

/// Why no task-space dynamics could be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    /// An input holds NaN or an infinity.
    NonFinite(Input),
    /// A is not (numerically) positive definite: its L D L^T factorization fails or a pivot is
    /// below `N * EPSILON` times A's largest diagonal element.
    MassMatrixNotPositiveDefinite,
    /// A result overflowed (finite inputs near `f64::MAX`).
    Overflow,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite(input) => write!(f, "{input} is not finite"),
            Error::MassMatrixNotPositiveDefinite => f.write_str("the mass matrix A is not positive definite"),
            Error::Overflow => f.write_str("the task-space dynamics overflowed"),
        }
    }
}

impl std::error::Error for Error {}

/// The task-space dynamics of an M-row task of an N-joint robot (paper eqs. 9-11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskDynamics<const M: usize, const N: usize> {
    /// Lambda: the task-space inertia (possibly damped, see `conditioning`).
    pub lambda: SMatrix<f64, M, M>,
    /// mu: the task-space Coriolis and centrifugal forces.
    pub mu: SVector<f64, M>,
    /// p: the task-space gravity forces.
    pub p: SVector<f64, M>,
    pub conditioning: Conditioning,
    /// A's factor and `Y = L^-1 J^T`, kept for [`TaskDynamics::jbar_t`].
    factor: Ldlt<N>,
    y: [[f64; M]; N],
}

impl<const M: usize, const N: usize> TaskDynamics<M, N> {
    /// The task-space dynamics of the `rows` of the end-effector task at one cycle's state.
    #[inline]
    pub fn from_cycle(state: &CycleState<N>, rows: &TaskRows<M>, regularization: &Regularization) -> Result<Self, Error> {
        // J's column-major storage is J^T row-major: the selected rows of J are Y's columns.
        let rows = rows.rows();
        let jt = &state.jacobian.data.0;
        let y = core::array::from_fn(|i| core::array::from_fn(|r| jt[i][rows[r]]));
        let jdot_qdot = core::array::from_fn(|r| state.jdot_qdot[rows[r]]);
        Self::from_parts(&state.mass_matrix, &state.bias, &state.gravity, y, &jdot_qdot, regularization)
    }

    /// The task-space dynamics from A (symmetric; only its lower triangle is read), b, g, the
    /// M x N task Jacobian and its `Jdot qd`. Finite inputs give finite outputs or an error.
    pub fn compute(
        a: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
        g: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
        jdot_qdot: &SVector<f64, M>,
        regularization: &Regularization,
    ) -> Result<Self, Error> {
        Self::from_parts(a, b, g, j.data.0, &jdot_qdot.data.0[0], regularization)
    }

    /// The computation, from `jt = J^T` as N rows of M.
    #[inline]
    fn from_parts(
        a: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
        g: &SVector<f64, N>,
        jt: [[f64; M]; N],
        jdot_qdot: &[f64; M],
        regularization: &Regularization,
    ) -> Result<Self, Error> {
        check_inputs(a, b, g, &jt, jdot_qdot)?;
        let core = Core::new(a, jt, regularization)?;
        // mu = Lambda (Y^T D^-1 L^-1 b - Jdot qd), p = Lambda Y^T D^-1 L^-1 g.
        let mut drift = core.projected(b);
        for (d, jdq) in drift.iter_mut().zip(jdot_qdot) {
            *d -= jdq;
        }
        let mu = linalg::symmetric_times(&core.lambda, &drift);
        let p = linalg::symmetric_times(&core.lambda, &core.projected(g));
        if !(all_finite(core.lambda.as_flattened()) & all_finite(&mu) & all_finite(&p)) {
            return Err(Error::Overflow);
        }
        Ok(TaskDynamics {
            // Lambda is exactly symmetric: its row-major array is its column-major storage.
            lambda: SMatrix::from_array_storage(ArrayStorage(core.lambda)),
            mu: SVector::from(mu),
            p: SVector::from(p),
            conditioning: core.conditioning,
            factor: core.factor,
            y: core.y,
        })
    }

    /// `Jbar^T = Lambda J A^-1`, the transposed dynamically consistent generalized inverse of J
    /// (with the same Lambda, damped or not): maps joint torques to task forces, and
    /// `I - J^T Jbar^T` projects torques into the task's null space. Computed on demand from the
    /// stored factors (`J A^-1 = (L^-T D^-1 Y)^T`), since a torque-level controller rarely needs it.
    pub fn jbar_t(&self) -> SMatrix<f64, M, N> {
        let lambda = core::array::from_fn(|r| core::array::from_fn(|k| self.lambda[(r, k)]));
        jbar_t(&self.factor, &self.y, &lambda)
    }
}

/// `Jbar^T = Lambda (L^-T D^-1 Y)^T` from A's factor, `Y = L^-1 J^T` and Lambda (symmetric).
fn jbar_t<const M: usize, const N: usize>(factor: &Ldlt<N>, y: &[[f64; M]; N], lambda: &[[f64; M]; M]) -> SMatrix<f64, M, N> {
    let mut a_inv_jt = *y;
    factor.solve_diagonal_upper(&mut a_inv_jt);
    SMatrix::from_fn(|r, c| (0..M).map(|k| lambda[r][k] * a_inv_jt[c][k]).sum())
}

/// `Err(NonFinite(input))` for the first input that holds NaN or an infinity.
#[inline]
fn check_inputs<const M: usize, const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    g: &SVector<f64, N>,
    jt: &[[f64; M]; N],
    jdot_qdot: &[f64; M],
) -> Result<(), Error> {
    finite(a.as_slice(), Input::MassMatrix)?;
    finite(b.as_slice(), Input::Bias)?;
    finite(g.as_slice(), Input::Gravity)?;
    finite(jt.as_flattened(), Input::Jacobian)?;
    finite(jdot_qdot, Input::JdotQdot)
}

/// What every use of the task-space dynamics needs: A's factor, `Y = L^-1 J^T`, Lambda and the
/// conditioning. mu and p follow from [`Core::projected`].
struct Core<const M: usize, const N: usize> {
    factor: Ldlt<N>,
    y: [[f64; M]; N],
    /// Row-major and exactly symmetric.
    lambda: [[f64; M]; M],
    conditioning: Conditioning,
}

impl<const M: usize, const N: usize> Core<M, N> {
    /// From finite A and `jt = J^T` (N rows of M).
    #[inline(always)]
    fn new(a: &SMatrix<f64, N, N>, jt: [[f64; M]; N], regularization: &Regularization) -> Result<Self, Error> {
        // Column-major storage: `a.data.0[c][r]` is A(r, c); the lower triangle is read.
        let columns = &a.data.0;
        let factor = Ldlt::new(|r, c| columns[c][r]).ok_or(Error::MassMatrixNotPositiveDefinite)?;
        // Pivots this small mean A is singular to working precision; everything below would be
        // rounding noise.
        let largest = (0..N).map(|i| columns[i][i]).fold(0.0, f64::max);
        if factor.smallest_pivot() <= N as f64 * f64::EPSILON * largest {
            return Err(Error::MassMatrixNotPositiveDefinite);
        }
        // With A = L D L^T and Y = L^-1 J^T: J A^-1 J^T = Y^T D^-1 Y.
        let mut y = jt;
        factor.solve_lower(&mut y);
        let (lambda, conditioning) = task_inertia(&factor.gram(&y), regularization).ok_or(Error::Overflow)?;
        Ok(Core { factor, y, lambda, conditioning })
    }

    /// `J A^-1 x = Y^T D^-1 L^-1 x`: Lambda times it is `Jbar^T x`.
    #[inline]
    fn projected(&self, x: &SVector<f64, N>) -> [f64; M] {
        let mut z = x.data.0[0];
        self.factor.solve_lower_vector(&mut z);
        self.factor.transpose_times(&self.y, &z)
    }
}

/// What one cycle of the full-task controller needs (crate-internal, for
/// [`UnifiedController::step`](crate::UnifiedController::step)): Lambda and `mu + p` as one
/// vector, which saves a solve and two products over [`TaskDynamics`]' separate mu and p.
pub(crate) struct CycleTerms<const N: usize> {
    core: Core<6, N>,
    /// `mu + p`.
    pub bias: [f64; 6],
}

impl<const N: usize> CycleTerms<N> {
    /// The full 6-D task's Lambda and `mu + p` at `state`: the same checks and errors as
    /// [`TaskDynamics::from_cycle`] with [`TaskRows::FULL`].
    #[inline(always)]
    pub fn new(state: &CycleState<N>, regularization: &Regularization) -> Result<Self, Error> {
        let jt = state.jacobian.data.0;
        let jdot_qdot = &state.jdot_qdot.data.0[0];
        check_inputs(&state.mass_matrix, &state.bias, &state.gravity, &jt, jdot_qdot)?;
        let core = Core::new(&state.mass_matrix, jt, regularization)?;
        // mu + p = Lambda (J A^-1 (b + g) - Jdot qd).
        let mut drift = core.projected(&(state.bias + state.gravity));
        for (d, jdq) in drift.iter_mut().zip(jdot_qdot) {
            *d -= jdq;
        }
        let bias = linalg::symmetric_times(&core.lambda, &drift);
        if !(all_finite(core.lambda.as_flattened()) & all_finite(&bias)) {
            return Err(Error::Overflow);
        }
        Ok(CycleTerms { core, bias })
    }

    pub fn conditioning(&self) -> Conditioning {
        self.core.conditioning
    }

    /// `Lambda x`.
    #[inline]
    pub fn lambda_times(&self, x: &[f64; 6]) -> [f64; 6] {
        linalg::symmetric_times(&self.core.lambda, x)
    }

    /// `Jbar^T`, as [`TaskDynamics::jbar_t`].
    pub fn jbar_t(&self) -> SMatrix<f64, 6, N> {
        jbar_t(&self.core.factor, &self.core.y, &self.core.lambda)
    }
}

/// Lambda from `S = J A^-1 J^T` (symmetric positive semidefinite), exact or damped; `None` if S
/// overflowed, or if the damped matrix cannot be factored either, which finite S never causes.
#[inline]
fn task_inertia<const M: usize>(s: &[[f64; M]; M], regularization: &Regularization) -> Option<([[f64; M]; M], Conditioning)> {
    if !all_finite(s.as_flattened()) {
        return None;
    }
    let norm = linalg::one_norm_symmetric(s);
    if norm == 0.0 {
        return Some(([[0.0; M]; M], Conditioning::Singular { damping: 0.0 }));
    }
    let threshold = regularization.condition_threshold;
    let exact = Ldlt::new(|r, c| s[r][c]).map(|f| f.inverse());
    // An inverse that overflowed counts as infinitely ill-conditioned.
    let condition = match &exact {
        Some(inverse) if all_finite(inverse.as_flattened()) => norm * linalg::one_norm_symmetric(inverse),
        _ => f64::INFINITY,
    };
    if let Some(inverse) = exact
        && condition <= threshold
    {
        return Some((inverse, Conditioning::Regular { condition }));
    }
    damped_task_inertia(s, norm, condition, threshold)
}

/// The damped `(S + d I)^-1` beyond the threshold (see the module's documentation).
#[cold]
#[inline(never)]
fn damped_task_inertia<const M: usize>(
    s: &[[f64; M]; M],
    norm: f64,
    condition: f64,
    threshold: f64,
) -> Option<([[f64; M]; M], Conditioning)> {
    let ratio = threshold / condition;
    let damping = (1.0 - ratio * ratio) * norm / threshold;
    let damped = Ldlt::new(|r, c| if r == c { s[r][c] + damping } else { s[r][c] })?.inverse();
    let conditioning = if condition.is_finite() { Conditioning::Damped { condition, damping } } else { Conditioning::Singular { damping } };
    Some((damped, conditioning))
}

/// Whether every value is finite. Without short-circuiting the check vectorizes: a quarter of
/// the time of `iter().all(..)` for a 6 x 6 matrix.
#[inline]
fn all_finite<'a>(values: impl IntoIterator<Item = &'a f64>) -> bool {
    values.into_iter().fold(true, |ok, x| ok & x.is_finite())
}

/// `Err(NonFinite(input))` if any of `values` is NaN or infinite.
#[inline]
fn finite(values: &[f64], input: Input) -> Result<(), Error> {
    if all_finite(values) { Ok(()) } else { Err(Error::NonFinite(input)) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, SymmetricEigen, Vector2, Vector3};

    const REG: Regularization = Regularization::DEFAULT;

    /// A, b, g, J and Jdot qd.
    type System = (Matrix3<f64>, Vector3<f64>, Vector3<f64>, Matrix3<f64>, Vector3<f64>);

    /// A well-conditioned 3-joint system with a square, invertible J: Lambda = J^-T A J^-1.
    fn system() -> System {
        let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let j = Matrix3::new(1.0, 0.2, 0.0, 0.1, 1.5, 0.3, -0.2, 0.0, 0.8);
        (a, Vector3::new(0.3, -0.1, 0.7), Vector3::new(1.0, 2.0, -0.5), j, Vector3::new(0.05, 0.2, -0.1))
    }

    #[test]
    fn square_jacobian_gives_the_inverse_transpose_formulas() {
        let (a, b, g, j, jdq) = system();
        let t = TaskDynamics::compute(&a, &b, &g, &j, &jdq, &REG).unwrap();
        let j_inv = j.try_inverse().unwrap();
        let lambda = j_inv.transpose() * a * j_inv;
        assert!((t.lambda - lambda).norm() <= 1e-12 * lambda.norm());
        assert!((t.jbar_t() - j_inv.transpose()).norm() <= 1e-12 * j_inv.norm());
        let mu = j_inv.transpose() * b - lambda * jdq;
        assert!((t.mu - mu).norm() <= 1e-12 * mu.norm());
        assert!((t.p - j_inv.transpose() * g).norm() <= 1e-12 * g.norm());
        assert!(t.conditioning.is_regular());
    }

    #[test]
    fn non_finite_input_is_reported_per_input() {
        let (a, b, g, j, jdq) = system();
        let mut bad = a;
        bad[(1, 0)] = f64::NAN;
        assert_eq!(TaskDynamics::compute(&bad, &b, &g, &j, &jdq, &REG), Err(Error::NonFinite(Input::MassMatrix)));
        let inf = Vector3::new(0.0, f64::INFINITY, 0.0);
        assert_eq!(TaskDynamics::compute(&a, &inf, &g, &j, &jdq, &REG), Err(Error::NonFinite(Input::Bias)));
        assert_eq!(TaskDynamics::compute(&a, &b, &inf, &j, &jdq, &REG), Err(Error::NonFinite(Input::Gravity)));
        let mut bad = j;
        bad[(2, 2)] = f64::NEG_INFINITY;
        assert_eq!(TaskDynamics::compute(&a, &b, &g, &bad, &jdq, &REG), Err(Error::NonFinite(Input::Jacobian)));
        assert_eq!(TaskDynamics::compute(&a, &b, &g, &j, &inf, &REG), Err(Error::NonFinite(Input::JdotQdot)));
    }

    #[test]
    fn indefinite_or_singular_mass_matrix_is_an_error() {
        let (_, b, g, j, jdq) = system();
        let indefinite = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(TaskDynamics::compute(&indefinite, &b, &g, &j, &jdq, &REG), Err(Error::MassMatrixNotPositiveDefinite));
        let singular = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(TaskDynamics::compute(&singular, &b, &g, &j, &jdq, &REG), Err(Error::MassMatrixNotPositiveDefinite));
        assert_eq!(TaskDynamics::compute(&Matrix3::zeros(), &b, &g, &j, &jdq, &REG), Err(Error::MassMatrixNotPositiveDefinite));
    }

    /// J = diag(1, e): S = diag(1, e^2), condition 1/e^2, across the threshold and beyond.
    fn diagonal(e: f64) -> TaskDynamics<2, 2> {
        let j = Matrix2::new(1.0, 0.0, 0.0, e);
        TaskDynamics::compute(&Matrix2::identity(), &Vector2::zeros(), &Vector2::new(1.0, 1.0), &j, &Vector2::zeros(), &REG).unwrap()
    }

    #[test]
    fn damping_starts_at_the_threshold_and_bounds_lambda() {
        let threshold = REG.condition_threshold();
        let at = threshold.sqrt().recip();
        assert!(diagonal(at * 1.001).conditioning.is_regular());
        // Continuous across the threshold: the damping starts from zero.
        let (inside, outside) = (diagonal(at * 1.000001), diagonal(at * 0.999999));
        assert!(matches!(outside.conditioning, Conditioning::Damped { damping, .. } if damping < 1e-5 / threshold));
        assert!((inside.lambda - outside.lambda).norm() <= 1e-4 * inside.lambda.norm());
        // Damped down to and at the singularity, with Lambda bounded by threshold / |S|_1.
        for e in [at * 0.5, at * 1e-3, 1e-30, 0.0] {
            let t = diagonal(e);
            assert!(!t.conditioning.is_regular(), "{e}: {:?}", t.conditioning);
            let largest = SymmetricEigen::new(t.lambda).eigenvalues.max();
            assert!(largest.is_finite() && largest <= threshold * 1.0001, "{e}: {largest}");
            assert!(t.mu.iter().chain(t.p.iter()).all(|x| x.is_finite()));
        }
        assert!(matches!(diagonal(0.0).conditioning, Conditioning::Singular { .. }));
        // The well-conditioned direction is barely affected.
        assert!((diagonal(0.0).lambda[(0, 0)] - 1.0).abs() <= 2.0 / threshold);
    }

    #[test]
    fn zero_jacobian_gives_zero_task_dynamics() {
        let (a, b, g, _, jdq) = system();
        let t = TaskDynamics::compute(&a, &b, &g, &Matrix3::zeros(), &jdq, &REG).unwrap();
        assert_eq!(t.conditioning, Conditioning::Singular { damping: 0.0 });
        assert_eq!((t.lambda, t.mu, t.p), (Matrix3::zeros(), Vector3::zeros(), Vector3::zeros()));
    }

    #[test]
    fn huge_finite_input_overflows_into_an_error_not_infinity() {
        let (a, b, g, j, jdq) = system();
        let r = TaskDynamics::compute(&a, &(b * 1e308), &g, &(j * 1e-3), &jdq, &REG);
        assert_eq!(r, Err(Error::Overflow));
        // J A^-1 J^T itself overflows.
        let r = TaskDynamics::compute(&a, &b, &g, &(j * 1e160), &jdq, &REG);
        assert_eq!(r, Err(Error::Overflow));
    }

    /// The step's combined terms are TaskDynamics' at random JS-10 states, regular, damped
    /// (near the wrist singularity) and singular (q = 0): Lambda, mu + p, the conditioning and
    /// Jbar^T; and the same errors for the same bad input.
    #[test]
    fn cycle_terms_agree_with_task_dynamics() {
        use crate::model::{Js10, RobotDynamics};
        let mut seed = 0x5eed_u64;
        let mut uniform = move |lo: f64, hi: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut regular, mut damped) = (0, 0);
        for k in 0..2000 {
            let mut q = SVector::<f64, 6>::from_fn(|_, _| uniform(-3.2, 3.2));
            match k % 4 {
                // Near and at the wrist singularity q5 = 0.
                0 => q[4] = uniform(-0.02, 0.02),
                1 if k % 400 == 1 => q = SVector::zeros(),
                _ => {}
            }
            let qd = SVector::<f64, 6>::from_fn(|_, _| uniform(-2.0, 2.0));
            let state = Js10::default().cycle(&q, &qd);
            let t = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG).unwrap();
            let c = CycleTerms::new(&state, &REG).unwrap();
            assert_eq!(c.conditioning(), t.conditioning, "{q}");
            let lambda = SMatrix::<f64, 6, 6>::from_fn(|r, col| c.lambda_times(&core::array::from_fn(|i| (i == col) as u8 as f64))[r]);
            assert_eq!(lambda, t.lambda, "{q}");
            let bias = t.mu + t.p;
            let scale = t.lambda.norm() * (state.bias + state.gravity).norm() / state.jacobian.norm() + bias.norm();
            assert!((SVector::from(c.bias) - bias).norm() <= 1e-12 * scale, "{q}: {:?} vs {bias}", c.bias);
            assert_eq!(c.jbar_t(), t.jbar_t());
            regular += t.conditioning.is_regular() as usize;
            damped += matches!(t.conditioning, Conditioning::Damped { .. }) as usize;
        }
        assert!(regular > 1000 && damped > 100, "{regular} regular, {damped} damped");
        let mut state = Js10::default().cycle(&SVector::zeros(), &SVector::zeros());
        state.gravity[3] = f64::NAN;
        assert_eq!(CycleTerms::new(&state, &REG).err(), TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG).err());
        state.gravity[3] = 0.0;
        state.mass_matrix[(5, 5)] = -1.0;
        assert_eq!(CycleTerms::new(&state, &REG).err(), Some(Error::MassMatrixNotPositiveDefinite));
    }

    #[test]
    fn threshold_range_is_checked() {
        assert!(Regularization::new(0.5).is_none() && Regularization::new(f64::NAN).is_none() && Regularization::new(1e13).is_none());
        assert_eq!(Regularization::new(1e5), Some(Regularization::DEFAULT));
    }
}
