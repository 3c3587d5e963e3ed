//! Linear equality constraints `C theta = d`, enforced exactly by optimizing on their solution
//! set `theta = theta_0 + Z w` (Z: an orthonormal basis of the null space of C).

use crate::error::Error;
use crate::layout::{Kind, Layout};
use crate::normal_solve::symmetric_eigen;
use nalgebra::{DMatrix, DVector};

/// `sum coefficients.1 * theta[coefficients.0] = value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Equality {
    pub coefficients: Vec<(usize, f64)>,
    pub value: f64,
}

impl Equality {
    /// `theta[index] = value`.
    pub fn fixed(index: usize, value: f64) -> Self {
        Equality { coefficients: vec![(index, 1.0)], value }
    }

    /// `sum c_k theta[k] = value`.
    pub fn new(coefficients: Vec<(usize, f64)>, value: f64) -> Self {
        Equality { coefficients, value }
    }

    /// Fixes at zero every inertial parameter and armature that is exactly zero in `reference`:
    /// the parameters the code generator treats as structural zeros when it propagates a
    /// table's zeros. Friction is left free.
    ///
    /// ```
    /// use js10_identify::{Equality, Layout};
    /// use nalgebra::DVector;
    /// let mut reference = DVector::zeros(13);
    /// reference[0] = 1.0;
    /// let zeros = Equality::table_zeros(&reference, &Layout::per_joint(1));
    /// assert_eq!(zeros.len(), 10); // hx .. iyz and ia; not m, fv, fc
    /// ```
    pub fn table_zeros(reference: &DVector<f64>, layout: &Layout) -> Vec<Equality> {
        let kinds = layout.kinds();
        (0..layout.len().min(reference.len()))
            .filter(|&k| reference[k] == 0.0 && !matches!(kinds[k].0, Kind::Viscous | Kind::Coulomb))
            .map(|k| Equality::fixed(k, 0.0))
            .collect()
    }

    /// True for `theta[k] = value` (one coefficient).
    fn single(&self) -> Option<(usize, f64)> {
        match self.coefficients.as_slice() {
            [(k, c)] if *c != 0.0 => Some((*k, self.value / c)),
            _ => None,
        }
    }
}

/// The solution set of the equalities.
#[derive(Clone, Debug)]
pub(crate) struct SolutionSet {
    /// A point of the set (the reference projected onto it).
    pub origin: DVector<f64>,
    /// Orthonormal null-space basis (np x free); `None` without equalities.
    pub basis: Option<DMatrix<f64>>,
    /// Coordinates the equalities fix (zero rows of the basis).
    pub fixed: Vec<bool>,
    /// Single-coefficient equalities, restored exactly at the end: `(index, value)`.
    pub exact: Vec<(usize, f64)>,
}

/// A singular value of C below this times the largest counts as zero.
const RANK_TOLERANCE: f64 = 1e-10;
/// A basis row shorter than this means the coordinate is fixed.
const FIXED_ROW: f64 = 1e-10;

pub(crate) fn solution_set(equalities: &[Equality], reference: &DVector<f64>) -> Result<SolutionSet, Error> {
    let np = reference.len();
    check(equalities, np)?;
    let exact: Vec<(usize, f64)> = equalities.iter().filter_map(Equality::single).collect();
    if equalities.is_empty() {
        return Ok(SolutionSet { origin: reference.clone(), basis: None, fixed: vec![false; np], exact });
    }
    let (c, d) = matrix(equalities, np);
    let eigen = symmetric_eigen(c.tr_mul(&c))?;
    let largest = eigen.eigenvalues.amax();
    let tolerance = RANK_TOLERANCE * RANK_TOLERANCE * largest;
    let (null, range): (Vec<usize>, Vec<usize>) = (0..np).partition(|&k| eigen.eigenvalues[k] <= tolerance);
    let mut basis = DMatrix::from_fn(np, null.len(), |i, c| eigen.eigenvectors[(i, null[c])]);
    // theta_0 = reference - C^+ (C reference - d), C^+ = V L^-1 V^T C^T on the range.
    let residual = &c * reference - &d;
    let rhs = c.tr_mul(&residual);
    let mut correction = DVector::zeros(np);
    for &k in &range {
        let v = eigen.eigenvectors.column(k);
        correction += v * (v.dot(&rhs) / eigen.eigenvalues[k]);
    }
    let mut origin = reference - correction;
    for &(k, value) in &exact {
        origin[k] = value;
    }
    let left = (&c * &origin - &d).amax();
    let scale = d.amax() + c.amax() * origin.amax();
    if left > 1e-9 * scale.max(f64::MIN_POSITIVE) {
        return Err(Error::ContradictoryEqualities { residual: left });
    }
    let fixed: Vec<bool> = (0..np).map(|i| basis.row(i).norm() <= FIXED_ROW).collect();
    for (i, _) in fixed.iter().enumerate().filter(|(_, f)| **f) {
        basis.row_mut(i).fill(0.0);
    }
    Ok(SolutionSet { origin, basis: Some(basis), fixed, exact })
}

fn check(equalities: &[Equality], np: usize) -> Result<(), Error> {
    for (e, equality) in equalities.iter().enumerate() {
        if equality.coefficients.is_empty() || !equality.value.is_finite() {
            return Err(Error::InvalidInput(format!("equality {e} has no coefficients or a non-finite value; give sum c_k theta_k = d")));
        }
        for &(k, c) in &equality.coefficients {
            if k >= np || !c.is_finite() {
                return Err(Error::InvalidInput(format!(
                    "equality {e}: coefficient ({k}, {c}) is out of range or not finite (theta has {np} entries)"
                )));
            }
        }
    }
    Ok(())
}

fn matrix(equalities: &[Equality], np: usize) -> (DMatrix<f64>, DVector<f64>) {
    let mut c = DMatrix::zeros(equalities.len(), np);
    for (row, e) in equalities.iter().enumerate() {
        for &(k, value) in &e.coefficients {
            c[(row, k)] += value;
        }
    }
    (c, DVector::from_iterator(equalities.len(), equalities.iter().map(|e| e.value)))
}
