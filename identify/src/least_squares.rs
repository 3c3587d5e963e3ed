//! Ordinary and weighted least squares on accumulated normal equations, with the statistics of
//! the estimate.
//!
//! The weighted estimate is Gautier's two-step method: ordinary least squares, then each joint's
//! residual variance `sigma_j^2 = ||tau_j - Y_j beta||^2 / (n_j - r_j)` (`r_j`: the parameters
//! joint j's torque depends on), then least squares with the rows of joint j weighted by
//! `1 / sigma_j^2`, optionally repeated until the weights settle. With those weights the
//! covariance of the estimate is the inverse of the information matrix `sum_j Y_j^T Y_j / sigma_j^2`.

use crate::error::Error;
use crate::normal_equations::NormalEquations;
use crate::normal_solve::{NormalSolution, solve_normal};
use nalgebra::{DMatrix, DVector};
use std::fmt;

/// A residual variance is never taken below this fraction of the joint's mean square torque:
/// an exact fit (synthetic data) would otherwise give an infinite weight.
const VARIANCE_FLOOR: f64 = 1e-20;

/// How the rows of the joints are weighted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weighting {
    /// Ordinary least squares; one residual variance for all rows.
    Ordinary,
    /// Ordinary least squares, then weighted least squares with `1 / sigma_j^2` per joint.
    TwoStep,
    /// Like `TwoStep`, re-estimating the variances from the weighted solution until the largest
    /// relative change of a weight is below `tolerance`, at most `max_iterations` weighted solves.
    Iterated { max_iterations: usize, tolerance: f64 },
}

/// Estimation options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub weighting: Weighting,
    /// The problem is rank deficient when the smallest eigenvalue of the column-scaled normal
    /// matrix is at most this times the largest (1e-12: a scaled condition number of 1e6, where
    /// normal equations in double precision keep about four digits).
    pub rank_tolerance: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options { weighting: Weighting::TwoStep, rank_tolerance: 1e-12 }
    }
}

/// An estimate of the base parameters and its statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Parameter names, in the order of `beta`.
    pub names: Vec<String>,
    pub beta: DVector<f64>,
    /// `(sum_j w_j Y_j^T Y_j)^-1`.
    pub covariance: DMatrix<f64>,
    /// Standard deviation of each parameter.
    pub std_dev: DVector<f64>,
    /// `100 std_dev_k / |beta_k|` (infinite where `beta_k = 0`).
    pub relative_std_dev_percent: DVector<f64>,
    /// The weight `1 / sigma_j^2` of each joint's rows (the same for every joint with
    /// [`Weighting::Ordinary`]; 0 for a joint whose torque depends on no parameter).
    pub weights: DVector<f64>,
    /// `sigma_j`: the residual standard deviation the weights come from.
    pub joint_std_dev: DVector<f64>,
    /// `sqrt(||tau_j - Y_j beta||^2 / n_j)` at `beta`, per joint. Computed from the sums
    /// (`tau^T tau - 2 beta^T Y^T tau + beta^T Y^T Y beta`), so a residual below about 1e-8 of the
    /// torques' rms is rounding: the fit is exact at that level.
    pub residual_rms: DVector<f64>,
    /// The same over all rows.
    pub residual_rms_overall: f64,
    /// Condition number of the weighted stacked regressor `W^1/2 Y` with its columns as they are:
    /// `sqrt(lambda_max / lambda_min)` of the information matrix. Depends on the parameters' units.
    pub condition_number: f64,
    /// The same with the columns of `W^1/2 Y` scaled to unit norm (unit-free; what the rank test uses).
    pub scaled_condition_number: f64,
    /// `sum_j w_j ||tau_j - Y_j beta||^2`: about `rows - parameters` when the weights are right.
    pub weighted_cost: f64,
    /// Samples and rows (samples x joints) used.
    pub samples: usize,
    pub rows: usize,
    /// Weighted solves done (0 for `Ordinary`, 1 for `TwoStep`).
    pub weighting_iterations: usize,
    /// `sum_j w_j Y_j^T Y_j`, the inverse of `covariance` (what the consistent fit minimizes against).
    pub information: DMatrix<f64>,
}

impl NormalEquations {
    /// [`estimate`] on these equations.
    pub fn estimate(&self, options: &Options) -> Result<Estimate, Error> {
        estimate(self, options)
    }
}

/// Least squares estimate of the base parameters from accumulated normal equations.
///
/// ```
/// use js10_identify::{Accumulator, Options, Weighting, estimate};
/// use nalgebra::{DMatrix, DVector};
/// let mut acc = Accumulator::new(2, ["a", "b"]).unwrap();
/// for k in 0..50 {
///     let x = k as f64 / 10.0;
///     let wobble = if k % 2 == 0 { 0.01 } else { -0.01 };
///     acc.add(&DMatrix::from_row_slice(2, 2, &[x, 1.0, 1.0, -x]), &DVector::from_vec(vec![2.0 * x + 1.0 + wobble, 2.0 - x])).unwrap();
/// }
/// let fit = estimate(&acc.finish(), &Options { weighting: Weighting::Ordinary, ..Options::default() }).unwrap();
/// assert!((fit.beta[0] - 2.0).abs() < 1e-2 && fit.std_dev[0] > 0.0);
/// assert_eq!(fit.samples, 50);
/// ```
pub fn estimate(equations: &NormalEquations, options: &Options) -> Result<Estimate, Error> {
    check_options(options)?;
    let (rows, parameters) = (equations.rows(), equations.parameters());
    if rows <= parameters {
        return Err(Error::TooFewRows { rows, parameters });
    }
    let names = equations.names();
    let ones = vec![1.0; equations.dof()];
    let (gram, moment) = equations.weighted(&ones);
    let mut beta = solve_normal(&gram, &moment, names, options.rank_tolerance)?.solution;
    let (weights, iterations) = match options.weighting {
        Weighting::Ordinary => (common_weights(equations, &beta)?, 0),
        Weighting::TwoStep => weighted_iterations(equations, &mut beta, options.rank_tolerance, 1, 0.0)?,
        Weighting::Iterated { max_iterations, tolerance } => {
            weighted_iterations(equations, &mut beta, options.rank_tolerance, max_iterations, tolerance)?
        }
    };
    let (information, rhs) = equations.weighted(&weights);
    let solution = solve_normal(&information, &rhs, names, options.rank_tolerance)?;
    Ok(statistics(equations, solution, weights, information, iterations))
}

fn check_options(options: &Options) -> Result<(), Error> {
    let tolerance = options.rank_tolerance;
    if tolerance.is_nan() || tolerance <= 0.0 || tolerance >= 1.0 {
        return Err(Error::InvalidInput(format!("rank_tolerance {} must be in (0, 1); the default is 1e-12", options.rank_tolerance)));
    }
    if let Weighting::Iterated { max_iterations, tolerance } = options.weighting
        && (max_iterations == 0 || tolerance.is_nan() || tolerance < 0.0)
    {
        return Err(Error::InvalidInput(format!(
            "Weighting::Iterated needs max_iterations >= 1 and tolerance >= 0 (got {max_iterations} and {tolerance})"
        )));
    }
    Ok(())
}

/// Weighted solves from the variances of the current `beta`, until the weights change by less
/// than `tolerance` (relative) or `max_iterations` solves are done.
fn weighted_iterations(
    equations: &NormalEquations,
    beta: &mut DVector<f64>,
    rank_tolerance: f64,
    max_iterations: usize,
    tolerance: f64,
) -> Result<(Vec<f64>, usize), Error> {
    let mut weights = joint_weights(equations, beta)?;
    for iteration in 1..=max_iterations {
        let (information, rhs) = equations.weighted(&weights);
        *beta = solve_normal(&information, &rhs, equations.names(), rank_tolerance)?.solution;
        if iteration == max_iterations {
            return Ok((weights, iteration));
        }
        let next = joint_weights(equations, beta)?;
        let change = weights.iter().zip(&next).map(|(&w, &n)| if w > 0.0 { (n - w).abs() / w } else { 0.0 }).fold(0.0, f64::max);
        weights = next;
        if change < tolerance {
            return Ok((weights, iteration));
        }
    }
    Ok((weights, max_iterations))
}

/// `1 / sigma_j^2` per joint, from the residuals of `beta`.
fn joint_weights(equations: &NormalEquations, beta: &DVector<f64>) -> Result<Vec<f64>, Error> {
    let mut weights = Vec::with_capacity(equations.dof());
    for (joint, sums) in equations.joints().iter().enumerate() {
        let involved = sums.parameters_involved();
        if involved == 0 {
            weights.push(0.0);
            continue;
        }
        if sums.rows <= involved {
            return Err(Error::TooFewJointRows { joint, rows: sums.rows, parameters: involved });
        }
        let variance = sums.residual_square(beta) / (sums.rows - involved) as f64;
        let mean_square = sums.torque_square.max(beta.dot(&(&sums.gram * beta))) / sums.rows as f64;
        weights.push(1.0 / floored(variance, mean_square));
    }
    Ok(weights)
}

/// One weight `1 / sigma^2` for every row.
fn common_weights(equations: &NormalEquations, beta: &DVector<f64>) -> Result<Vec<f64>, Error> {
    let joints = equations.joints();
    let residual: f64 = joints.iter().map(|s| s.residual_square(beta)).sum();
    let mean_square = joints.iter().map(|s| s.torque_square).sum::<f64>() / equations.rows() as f64;
    let variance = residual / (equations.rows() - equations.parameters()) as f64;
    Ok(vec![1.0 / floored(variance, mean_square); equations.dof()])
}

fn floored(variance: f64, mean_square: f64) -> f64 {
    if mean_square > 0.0 { variance.max(VARIANCE_FLOOR * mean_square) } else { 1.0 }
}

fn statistics(
    equations: &NormalEquations,
    solution: NormalSolution,
    weights: Vec<f64>,
    information: DMatrix<f64>,
    iterations: usize,
) -> Estimate {
    let beta = solution.solution;
    let residual: Vec<f64> = equations.joints().iter().map(|s| s.residual_square(&beta)).collect();
    let rms = DVector::from_iterator(residual.len(), equations.joints().iter().zip(&residual).map(|(s, &e)| rms(e, s.rows)));
    let std_dev = solution.inverse.diagonal().map(|v| v.max(0.0).sqrt());
    let relative = DVector::from_fn(beta.len(), |k, _| if beta[k] != 0.0 { 100.0 * std_dev[k] / beta[k].abs() } else { f64::INFINITY });
    let weighted_cost = weights.iter().zip(&residual).map(|(w, e)| w * e).sum();
    let joint_std_dev =
        DVector::from_iterator(weights.len(), weights.iter().map(|&w| if w > 0.0 { 1.0 / w.sqrt() } else { f64::INFINITY }));
    Estimate {
        names: equations.names().to_vec(),
        beta,
        covariance: solution.inverse,
        std_dev,
        relative_std_dev_percent: relative,
        weights: DVector::from_vec(weights),
        joint_std_dev,
        residual_rms: rms,
        residual_rms_overall: self::rms(residual.iter().sum(), equations.rows()),
        condition_number: solution.condition,
        scaled_condition_number: solution.scaled_condition,
        weighted_cost,
        samples: equations.samples(),
        rows: equations.rows(),
        weighting_iterations: iterations,
        information,
    }
}

fn rms(square: f64, rows: usize) -> f64 {
    if rows > 0 { (square / rows as f64).sqrt() } else { 0.0 }
}

/// A table: one line per parameter (name, value, standard deviation, relative standard
/// deviation), then the residuals and condition numbers.
impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{:<12} {:>14} {:>12} {:>9}", "parameter", "value", "std dev", "% std")?;
        for k in 0..self.beta.len() {
            let name = self.names.get(k).map_or("?", String::as_str);
            writeln!(f, "{name:<12} {:>14.6e} {:>12.3e} {:>9.2}", self.beta[k], self.std_dev[k], self.relative_std_dev_percent[k])?;
        }
        let joints: Vec<String> = self.residual_rms.iter().map(|v| format!("{v:.3e}")).collect();
        writeln!(f, "residual rms per joint: {} (overall {:.3e})", joints.join(" "), self.residual_rms_overall)?;
        write!(
            f,
            "{} samples, {} rows; condition number {:.3e} (columns scaled to unit norm: {:.3e})",
            self.samples, self.rows, self.condition_number, self.scaled_condition_number
        )
    }
}
