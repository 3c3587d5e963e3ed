//! Choosing the Fourier coefficients: the condition number of the stacked regressor, minimized
//! by Nelder-Mead from seeded random starts, every candidate scaled exactly into the limits.

use super::ExcitationError;
use super::fourier::{FourierTrajectory, Grid, JointState};
use super::limits::{JointLimits, check_limits, scale_into_limits};
use super::nelder_mead::{self, Minimum};
use crate::rng::SplitMix64;
use nalgebra::DMatrix;

/// The initial simplex size in normalized coefficients (1 = one harmonic at the tightest limit).
const STEP: f64 = 0.3;

/// The most (sin, cos) pairs a grid tabulates (points x harmonics; 160 MB): a guard against
/// sizes no excitation needs.
const MAX_GRID_ENTRIES: usize = 10_000_000;

/// A regressor's value at one sample: `dof` rows, one column per parameter.
pub trait RegressorRows {
    /// Appends the entries row by row to `out`; returns the row count and the column count
    /// (`None` when the rows differ in length).
    fn append_rows(&self, out: &mut Vec<f64>) -> (usize, Option<usize>);
}

impl RegressorRows for Vec<Vec<f64>> {
    fn append_rows(&self, out: &mut Vec<f64>) -> (usize, Option<usize>) {
        let columns = self.first().map(Vec::len).filter(|&c| self.iter().all(|r| r.len() == c));
        self.iter().for_each(|r| out.extend_from_slice(r));
        (self.len(), columns)
    }
}

impl<const R: usize, const C: usize> RegressorRows for [[f64; C]; R] {
    fn append_rows(&self, out: &mut Vec<f64>) -> (usize, Option<usize>) {
        self.iter().for_each(|r| out.extend_from_slice(r));
        (R, Some(C))
    }
}

impl RegressorRows for DMatrix<f64> {
    fn append_rows(&self, out: &mut Vec<f64>) -> (usize, Option<usize>) {
        for row in self.row_iter() {
            out.extend(row.iter());
        }
        (self.nrows(), Some(self.ncols()))
    }
}

/// How [`optimize`] searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OptimizeOptions {
    /// M: samples per period at which the regressor is stacked (at least 2 H + 1).
    pub samples: usize,
    /// The limits are checked at `check_factor` x M points per period (plus a bound between
    /// points, so they hold at every time).
    pub check_factor: usize,
    /// Nelder-Mead runs from random starts; the best is returned.
    pub restarts: usize,
    /// Objective evaluations per run (at least the number of coefficients + 1).
    pub evaluations: usize,
    /// Seed of the random starts: the same seed gives the same trajectory.
    pub seed: u64,
}

impl Default for OptimizeOptions {
    /// M = 100, a check grid 20 x denser, 4 restarts of 4000 evaluations, seed 1.
    fn default() -> Self {
        OptimizeOptions { samples: 100, check_factor: 20, restarts: 4, evaluations: 4000, seed: 1 }
    }
}

/// An optimized excitation trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Excitation {
    /// Within every limit at all times.
    pub trajectory: FourierTrajectory,
    /// The condition number (2-norm) of the regressor stacked over `samples` samples of one
    /// period, as [`condition_number`] computes it for `trajectory`.
    pub condition_number: f64,
    /// M, the samples per period the condition number is taken over.
    pub samples: usize,
    /// Objective evaluations spent, over all restarts.
    pub evaluations: usize,
}

/// The condition number (largest over smallest singular value) of `regressor(q, qd, qdd)`
/// stacked over `samples` equally spaced samples of one period, t_k = k T / samples; infinite
/// if the stack is rank deficient.
///
/// ```
/// use js10_identify::excitation::{FourierTrajectory, condition_number};
/// // 1 joint, tau = I qdd + fv qd: the columns qdd and qd of a sine have equal norms for w = 1.
/// let period = 2.0 * std::f64::consts::PI;
/// let t = FourierTrajectory::new(period, vec![0.0], vec![vec![1.0]], vec![vec![0.0]]).unwrap();
/// let c = condition_number(&t, 40, |_q: &[f64], qd: &[f64], qdd: &[f64]| [[qdd[0], qd[0]]]).unwrap();
/// assert!((c - 1.0).abs() < 1e-9);
/// ```
pub fn condition_number<R: RegressorRows>(
    trajectory: &FourierTrajectory,
    samples: usize,
    regressor: impl Fn(&[f64], &[f64], &[f64]) -> R,
) -> Result<f64, ExcitationError> {
    if samples == 0 {
        return Err(option("samples", samples, "stack the regressor at one sample at least".into()));
    }
    let grid = grid(trajectory.period(), trajectory.harmonics(), samples, "samples")?;
    Ok(stacked(trajectory, &grid, &regressor)?.condition)
}

/// The coefficients of a `dof`-joint, `harmonics`-harmonic trajectory of period `period` that
/// minimize the condition number of `regressor` stacked over `options.samples` samples of one
/// period, within `limits` (one per joint).
///
/// Every candidate is scaled into the limits exactly: each joint's coefficients are multiplied
/// by the largest factor <= 1 for which its position, velocity and acceleration bounds hold at
/// all times (checked on a grid `check_factor` times denser than the samples, plus the most a
/// function can rise between grid points given its next derivative's bound). q0 is placed
/// within the position range (at 0 without one). Nelder-Mead runs from `restarts` seeded random
/// starts; the same options give the same result.
///
/// ```
/// use js10_identify::excitation::{JointLimits, OptimizeOptions, optimize};
/// // A pendulum with viscous friction: tau = I qdd + m g l sin q + fv qd.
/// let regressor = |q: &[f64], qd: &[f64], qdd: &[f64]| [[qdd[0], 9.81 * q[0].sin(), qd[0]]];
/// let limits = [JointLimits::new().position(-1.0, 1.0).velocity(2.0).acceleration(10.0)];
/// let options = OptimizeOptions { samples: 30, restarts: 2, evaluations: 300, ..Default::default() };
/// let found = optimize(1, 4.0, 2, &limits, regressor, &options).unwrap();
/// assert!(found.condition_number.is_finite());
/// assert!(found.trajectory.state(1.0).qd[0].abs() <= 2.0);
/// ```
pub fn optimize<R: RegressorRows>(
    dof: usize,
    period: f64,
    harmonics: usize,
    limits: &[JointLimits],
    regressor: impl Fn(&[f64], &[f64], &[f64]) -> R,
    options: &OptimizeOptions,
) -> Result<Excitation, ExcitationError> {
    let problem = Problem::new(dof, period, harmonics, limits, options)?;
    check_options(options, problem.dimension())?;
    let mut rng = SplitMix64::new(options.seed);
    let mut best: Option<Minimum> = None;
    let mut evaluations = 0;
    for _ in 0..options.restarts {
        let start = problem.random_start(&mut rng);
        let run = nelder_mead::minimize(|x| problem.objective(x, &regressor), &start, STEP, options.evaluations)?;
        evaluations += run.evaluations;
        if best.as_ref().is_none_or(|b| run.value < b.value) {
            best = Some(run);
        }
    }
    let best = best.map_or_else(|| problem.random_start(&mut rng), |b| b.x);
    let trajectory = problem.trajectory(&best)?;
    let stack = stacked(&trajectory, &problem.samples, &regressor)?;
    if stack.rank_deficient() {
        return Err(ExcitationError::RankDeficient { parameters: stack.columns });
    }
    Ok(Excitation { trajectory, condition_number: stack.condition, samples: options.samples, evaluations })
}

/// A grid of `points` per period, unless its table would exceed [`MAX_GRID_ENTRIES`].
fn grid(period: f64, harmonics: usize, points: usize, name: &'static str) -> Result<Grid, ExcitationError> {
    match points.checked_mul(harmonics) {
        Some(entries) if entries <= MAX_GRID_ENTRIES => Ok(Grid::new(period, harmonics, points)),
        _ => Err(option(name, points, format!("{points} points x {harmonics} harmonics exceeds {MAX_GRID_ENTRIES} tabulated values"))),
    }
}

fn option(name: &'static str, value: usize, requirement: String) -> ExcitationError {
    ExcitationError::Option { name, value: value.to_string(), requirement }
}

fn check_options(options: &OptimizeOptions, dimension: usize) -> Result<(), ExcitationError> {
    if options.check_factor == 0 {
        return Err(option("check_factor", 0, "check the limits at least at the samples (1), better 20 times denser".into()));
    }
    if options.restarts == 0 {
        return Err(option("restarts", 0, "run the search at least once".into()));
    }
    if options.evaluations <= dimension {
        let requirement = format!("the initial simplex of {dimension} coefficients takes {} evaluations; allow more", dimension + 1);
        return Err(option("evaluations", options.evaluations, requirement));
    }
    Ok(())
}

/// The search space: per joint the coefficients a_1..a_H, b_1..b_H in units of the joint's
/// velocity scale, then one variable in [-1, 1] per joint with a position range placing q0.
struct Problem<'a> {
    period: f64,
    harmonics: usize,
    limits: &'a [JointLimits],
    /// The velocity amplitude of a single fundamental harmonic at the joint's tightest limit.
    velocity_scale: Vec<f64>,
    samples: Grid,
    check: Grid,
}

impl<'a> Problem<'a> {
    fn new(
        dof: usize,
        period: f64,
        harmonics: usize,
        limits: &'a [JointLimits],
        options: &OptimizeOptions,
    ) -> Result<Self, ExcitationError> {
        if dof == 0 {
            return Err(ExcitationError::NoJoints);
        }
        if !(period.is_finite() && period > 0.0) {
            return Err(ExcitationError::Period { period });
        }
        if harmonics == 0 {
            return Err(ExcitationError::NoHarmonics);
        }
        check_limits(limits, dof)?;
        let twice = harmonics.saturating_mul(2);
        if options.samples <= twice {
            let requirement = format!("sample the period more than 2 H = {twice} times, so that harmonic H is seen");
            return Err(option("samples", options.samples, requirement));
        }
        let points = options.samples.saturating_mul(options.check_factor);
        let (samples, check) = (grid(period, harmonics, options.samples, "samples")?, grid(period, harmonics, points, "check_factor")?);
        let wf = 2.0 * std::f64::consts::PI / period;
        let velocity_scale = limits.iter().map(|l| velocity_scale(l, wf)).collect();
        Ok(Problem { period, harmonics, limits, velocity_scale, samples, check })
    }

    fn dimension(&self) -> usize {
        self.limits.len() * 2 * self.harmonics + self.limits.iter().filter(|l| l.position.is_some()).count()
    }

    fn random_start(&self, rng: &mut SplitMix64) -> Vec<f64> {
        let coefficients = self.limits.len() * 2 * self.harmonics;
        // q0 starts in the middle half of its range.
        (0..self.dimension()).map(|i| if i < coefficients { rng.symmetric() } else { 0.5 * rng.symmetric() }).collect()
    }

    /// The trajectory a point of the search space stands for, scaled into the limits.
    fn trajectory(&self, x: &[f64]) -> Result<FourierTrajectory, ExcitationError> {
        let h = self.harmonics;
        let mut placements = x.iter().skip(self.limits.len() * 2 * h);
        let mut q0 = Vec::with_capacity(self.limits.len());
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for (j, (limits, scale)) in self.limits.iter().zip(&self.velocity_scale).enumerate() {
            let row = |offset: usize| x.iter().skip(j * 2 * h + offset).take(h).map(|v| v * scale).collect::<Vec<_>>();
            a.push(row(0));
            b.push(row(h));
            let placement = if limits.position.is_some() { placements.next().copied().unwrap_or(0.0) } else { 0.0 };
            q0.push(place(limits, placement));
        }
        let mut trajectory = FourierTrajectory::new(self.period, q0, a, b)?;
        scale_into_limits(&mut trajectory, self.limits, &self.check);
        Ok(trajectory)
    }

    /// The condition number at `x` (infinite where the coefficients overflow).
    fn objective<R: RegressorRows>(&self, x: &[f64], regressor: &impl Fn(&[f64], &[f64], &[f64]) -> R) -> Result<f64, ExcitationError> {
        match self.trajectory(x) {
            Ok(trajectory) => Ok(stacked(&trajectory, &self.samples, regressor)?.condition),
            Err(ExcitationError::NonFinite { .. }) => Ok(f64::INFINITY),
            Err(e) => Err(e),
        }
    }
}

/// q0 for a placement in [-1, 1] (clamped): from the lower to the upper end of the range.
fn place(limits: &JointLimits, placement: f64) -> f64 {
    match limits.position {
        Some((lower, upper)) => limits.center() + 0.5 * (upper - lower) * placement.clamp(-1.0, 1.0),
        None => 0.0,
    }
}

/// The velocity amplitude a single harmonic at the fundamental may have under each limit
/// (range half-width x w_f, the velocity bound, the acceleration bound / w_f), the smallest.
fn velocity_scale(limits: &JointLimits, wf: f64) -> f64 {
    let from_range = limits.position.map(|(lower, upper)| 0.5 * (upper - lower) * wf);
    let from_acceleration = limits.acceleration.map(|a| a / wf);
    [from_range, limits.velocity, from_acceleration].into_iter().flatten().fold(f64::INFINITY, f64::min)
}

/// The stacked regressor's size and condition number.
struct Stack {
    rows: usize,
    columns: usize,
    condition: f64,
}

impl Stack {
    /// Numerically rank deficient: the smallest singular value below max(rows, columns) eps
    /// times the largest (the usual rank tolerance).
    fn rank_deficient(&self) -> bool {
        self.condition.is_nan() || self.condition * (self.rows.max(self.columns) as f64 * f64::EPSILON) >= 1.0
    }
}

fn stacked<R: RegressorRows>(
    trajectory: &FourierTrajectory,
    grid: &Grid,
    regressor: &impl Fn(&[f64], &[f64], &[f64]) -> R,
) -> Result<Stack, ExcitationError> {
    let dof = trajectory.dof();
    let mut data = Vec::new();
    let mut columns: Option<usize> = None;
    let mut state = JointState::default();
    for k in 0..grid.len() {
        let (t, trig) = grid.point(k);
        trajectory.fill(trig, &mut state);
        let before = data.len();
        let (rows, found) = regressor(&state.q, &state.qd, &state.qdd).append_rows(&mut data);
        let expected_columns = columns.or(found).unwrap_or(0);
        match found {
            Some(c) if rows == dof && c > 0 && c == expected_columns => columns = Some(c),
            _ => return Err(ExcitationError::RegressorShape { t, rows, columns: found, expected_rows: dof, expected_columns }),
        }
        if let Some(i) = data[before..].iter().position(|v| !v.is_finite()) {
            return Err(ExcitationError::RegressorNotFinite { t, row: i / expected_columns + 1, column: i % expected_columns + 1 });
        }
    }
    let (rows, columns) = (grid.len() * dof, columns.unwrap_or(0));
    if rows < columns || columns == 0 {
        return Err(ExcitationError::TooFewRows { rows, parameters: columns, dof });
    }
    Ok(Stack { rows, columns, condition: condition(DMatrix::from_row_slice(rows, columns, &data)) })
}

/// Largest over smallest singular value; infinite for a zero singular value or an SVD that does
/// not converge.
fn condition(matrix: DMatrix<f64>) -> f64 {
    let Some(svd) = matrix.try_svd_unordered(false, false, f64::EPSILON, 10_000) else { return f64::INFINITY };
    let s = svd.singular_values;
    let (min, max) = (s.min(), s.max());
    if min > 0.0 { max / min } else { f64::INFINITY }
}

#[cfg(test)]
pub(crate) mod tests_support {
    use super::*;

    /// The condition number of a random point of the search space, scaled into the limits: a
    /// random feasible trajectory.
    pub(crate) fn problem_trajectory_at_random<R: RegressorRows>(
        dof: usize,
        period: f64,
        harmonics: usize,
        limits: &[JointLimits],
        regressor: impl Fn(&[f64], &[f64], &[f64]) -> R,
        options: &OptimizeOptions,
        seed: u64,
    ) -> f64 {
        let problem = Problem::new(dof, period, harmonics, limits, options).unwrap();
        let x = problem.random_start(&mut SplitMix64::new(seed));
        problem.objective(&x, &regressor).unwrap()
    }

    /// The condition number from `state(t)` at t_k = k T / samples and nalgebra's ordered SVD.
    pub(crate) fn stacked_condition_naive<R: RegressorRows>(
        trajectory: &FourierTrajectory,
        samples: usize,
        regressor: impl Fn(&[f64], &[f64], &[f64]) -> R,
    ) -> f64 {
        let mut data = Vec::new();
        let mut columns = 0;
        for k in 0..samples {
            let s = trajectory.state(k as f64 * trajectory.period() / samples as f64);
            columns = regressor(&s.q, &s.qd, &s.qdd).append_rows(&mut data).1.unwrap();
        }
        let sv = DMatrix::from_row_slice(data.len() / columns, columns, &data).singular_values();
        sv.max() / sv.min()
    }
}
