//! Solving `N x = b` for a symmetric positive semidefinite normal matrix, carefully: the columns
//! are scaled to unit norm first (`S N S` has a unit diagonal, which removes the conditioning
//! that only comes from units), the rank is judged on the scaled matrix's eigenvalues, and the
//! solve is a Cholesky factorization of the scaled matrix.

use crate::error::{Error, RankDeficiency};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Tied parameters whose scaled null-vector entry is below this are not listed.
const TIE_THRESHOLD: f64 = 0.05;
/// At most this many tied parameters per unexcited one in a message.
const MAX_TIES: usize = 6;

/// The solution of normal equations and what it tells about them.
#[derive(Clone, Debug)]
pub(crate) struct NormalSolution {
    pub solution: DVector<f64>,
    /// `N^-1`.
    pub inverse: DMatrix<f64>,
    /// `sqrt(lambda_max / lambda_min)` of `N`: the condition number of the stacked regressor.
    pub condition: f64,
    /// The same for the column-scaled `S N S`.
    pub scaled_condition: f64,
}

/// Solves `gram x = rhs`. `rank_tolerance` bounds `lambda_min / lambda_max` of the column-scaled
/// matrix from below; at or under it the problem is rank deficient and the error names the
/// parameters (columns) the data do not excite.
pub(crate) fn solve_normal(
    gram: &DMatrix<f64>,
    rhs: &DVector<f64>,
    names: &[String],
    rank_tolerance: f64,
) -> Result<NormalSolution, Error> {
    if gram.iter().chain(rhs.iter()).any(|v| !v.is_finite()) {
        return Err(Error::Numerical("the normal equations overflowed (regressor or torque values near 1e150?); rescale the data".into()));
    }
    let n = gram.nrows();
    let diagonal = gram.diagonal();
    let zero: Vec<usize> = (0..n).filter(|&k| diagonal[k] <= 0.0).collect();
    let scale = DVector::from_iterator(n, diagonal.iter().map(|&d| if d > 0.0 { 1.0 / d.sqrt() } else { 0.0 }));
    let scaled = DMatrix::from_fn(n, n, |i, j| gram[(i, j)] * scale[i] * scale[j]);
    let live: Vec<usize> = (0..n).filter(|k| !zero.contains(k)).collect();
    if live.is_empty() {
        let tied_to = vec![Vec::new(); n];
        return Err(Error::RankDeficient(RankDeficiency {
            rank: 0,
            parameters: n,
            unexcited: names.to_vec(),
            tied_to,
            eigenvalue_ratio: 0.0,
        }));
    }
    let live_matrix = DMatrix::from_fn(live.len(), live.len(), |i, j| scaled[(live[i], live[j])]);
    let eigen = symmetric_eigen(live_matrix)?;
    let (lo, hi) = extremes(&eigen.eigenvalues);
    if !zero.is_empty() || lo <= rank_tolerance * hi {
        return Err(Error::RankDeficient(diagnose(&eigen, &live, &zero, names, rank_tolerance)));
    }
    let Some(cholesky) = scaled.clone().cholesky() else {
        return Err(Error::RankDeficient(diagnose(&eigen, &live, &zero, names, 1.0_f64.max(rank_tolerance))));
    };
    let solution = cholesky.solve(&rhs.component_mul(&scale)).component_mul(&scale);
    let inverse = DMatrix::from_fn(n, n, |i, j| scale[i] * scale[j]).component_mul(&cholesky.inverse());
    let raw = symmetric_eigen(gram.clone())?;
    let (raw_lo, raw_hi) = extremes(&raw.eigenvalues);
    Ok(NormalSolution { solution, inverse, condition: ratio_sqrt(raw_hi, raw_lo), scaled_condition: ratio_sqrt(hi, lo) })
}

fn ratio_sqrt(hi: f64, lo: f64) -> f64 {
    if lo > 0.0 { (hi / lo).sqrt() } else { f64::INFINITY }
}

pub(crate) fn symmetric_eigen(m: DMatrix<f64>) -> Result<SymmetricEigen<f64, nalgebra::Dyn>, Error> {
    let n = m.nrows();
    SymmetricEigen::try_new(m, f64::EPSILON, 1000 * n.max(1))
        .ok_or_else(|| Error::Numerical(format!("the symmetric eigenvalue iteration on a {n} x {n} matrix did not converge")))
}

fn extremes(values: &DVector<f64>) -> (f64, f64) {
    values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
}

/// Names one parameter per missing rank (the null vectors' dominant entries after elimination
/// with complete pivoting) and the parameters each is tied to.
fn diagnose(
    eigen: &SymmetricEigen<f64, nalgebra::Dyn>,
    live: &[usize],
    zero: &[usize],
    names: &[String],
    rank_tolerance: f64,
) -> RankDeficiency {
    let (lo, hi) = extremes(&eigen.eigenvalues);
    let null: Vec<usize> = (0..live.len()).filter(|&k| eigen.eigenvalues[k] <= rank_tolerance * hi).collect();
    let mut basis = DMatrix::from_fn(live.len(), null.len(), |i, c| eigen.eigenvectors[(i, null[c])]);
    let pivots = eliminate(&mut basis);
    let mut unexcited: Vec<String> = zero.iter().map(|&k| names[k].clone()).collect();
    let mut tied_to: Vec<Vec<(String, f64)>> = vec![Vec::new(); zero.len()];
    for (column, &row) in pivots.iter().enumerate() {
        unexcited.push(names[live[row]].clone());
        tied_to.push(ties(&basis, column, row, live, names));
    }
    let parameters = names.len();
    let ratio = if hi > 0.0 && zero.is_empty() { lo / hi } else { 0.0 };
    RankDeficiency { rank: parameters - unexcited.len(), parameters, unexcited, tied_to, eigenvalue_ratio: ratio }
}

/// Gauss-Jordan elimination on the columns of a null basis with complete pivoting: afterwards
/// column c has a 1 in row `pivots[c]` and 0 in the other pivot rows. Returns the pivot rows.
fn eliminate(basis: &mut DMatrix<f64>) -> Vec<usize> {
    let (rows, columns) = basis.shape();
    let mut pivots = Vec::with_capacity(columns);
    for c in 0..columns {
        let mut best = (0, c, -1.0);
        for j in c..columns {
            for i in (0..rows).filter(|i| !pivots.contains(i)) {
                if basis[(i, j)].abs() > best.2 {
                    best = (i, j, basis[(i, j)].abs());
                }
            }
        }
        let (row, col, _) = best;
        basis.swap_columns(c, col);
        let p = basis[(row, c)];
        if p != 0.0 {
            basis.column_mut(c).scale_mut(1.0 / p);
        }
        for j in (0..columns).filter(|&j| j != c) {
            let factor = basis[(row, j)];
            let pivot_column = basis.column(c).clone_owned();
            basis.column_mut(j).axpy(-factor, &pivot_column, 1.0);
        }
        pivots.push(row);
    }
    pivots
}

fn ties(basis: &DMatrix<f64>, column: usize, pivot: usize, live: &[usize], names: &[String]) -> Vec<(String, f64)> {
    let mut tied: Vec<(usize, f64)> =
        (0..basis.nrows()).filter(|&i| i != pivot && basis[(i, column)].abs() > TIE_THRESHOLD).map(|i| (i, basis[(i, column)])).collect();
    tied.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    tied.truncate(MAX_TIES);
    tied.into_iter().map(|(i, c)| (names[live[i]].clone(), c)).collect()
}
