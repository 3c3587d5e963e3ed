//! Per-joint normal equations accumulated sample by sample.
//!
//! The stacked regressor of a long log (100 000 samples of a 6-joint robot: 600 000 rows) is
//! never formed. Each joint j keeps `Y_j^T Y_j`, `Y_j^T tau_j`, `tau_j^T tau_j` and its row count,
//! which is all that least squares, the residual variances and the weighting need. Rows are
//! buffered in blocks so that the update is one matrix product per block (nalgebra hands those
//! to `matrixmultiply`) instead of one rank-one update per row.

use crate::error::{Entry, Error};
use nalgebra::{DMatrix, DMatrixView, DVector, DVectorView, Dim, Matrix, RawStorage, U1};

/// Rows per joint buffered before a block update. 128 keeps a 50-column block (50 KiB) in L2.
const BLOCK: usize = 128;

/// The sums of one joint's rows.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSums {
    /// `Y_j^T Y_j` (r x r, symmetric).
    pub gram: DMatrix<f64>,
    /// `Y_j^T tau_j`.
    pub moment: DVector<f64>,
    /// `tau_j^T tau_j`.
    pub torque_square: f64,
    /// Number of rows (samples) added.
    pub rows: usize,
}

impl JointSums {
    fn zeros(parameters: usize) -> Self {
        JointSums { gram: DMatrix::zeros(parameters, parameters), moment: DVector::zeros(parameters), torque_square: 0.0, rows: 0 }
    }

    /// `||tau_j - Y_j beta||^2` from the sums, clamped at zero (the subtraction cancels when the
    /// fit is nearly exact).
    pub fn residual_square(&self, beta: &DVector<f64>) -> f64 {
        let predicted = beta.dot(&(&self.gram * beta));
        (self.torque_square - 2.0 * beta.dot(&self.moment) + predicted).max(0.0)
    }

    /// Number of parameters this joint's torque depends on (non-zero columns in its rows).
    pub fn parameters_involved(&self) -> usize {
        self.gram.diagonal().iter().filter(|&&d| d > 0.0).count()
    }
}

/// The accumulated normal equations of one identification problem: what the estimators read.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalEquations {
    names: Vec<String>,
    joints: Vec<JointSums>,
    samples: usize,
}

impl NormalEquations {
    /// Parameter (column) names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of base parameters (columns of the regressor).
    pub fn parameters(&self) -> usize {
        self.names.len()
    }

    /// Number of joints (rows per sample).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Samples added.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Rows added over all joints.
    pub fn rows(&self) -> usize {
        self.joints.iter().map(|j| j.rows).sum()
    }

    /// The sums of each joint.
    pub fn joints(&self) -> &[JointSums] {
        &self.joints
    }

    /// `sum_j w_j Y_j^T Y_j` and `sum_j w_j Y_j^T tau_j`.
    pub fn weighted(&self, weights: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let r = self.parameters();
        let (mut gram, mut moment) = (DMatrix::zeros(r, r), DVector::zeros(r));
        for (joint, &w) in self.joints.iter().zip(weights) {
            gram += &joint.gram * w;
            moment += &joint.moment * w;
        }
        (gram, moment)
    }

    /// Adds another problem's sums (another log of the same robot, or a part accumulated on
    /// another thread).
    ///
    /// ```
    /// use js10_identify::Accumulator;
    /// use nalgebra::{DMatrix, DVector};
    /// let mut a = Accumulator::new(1, ["p"]).unwrap();
    /// let mut b = Accumulator::new(1, ["p"]).unwrap();
    /// a.add(&DMatrix::from_element(1, 1, 1.0), &DVector::from_element(1, 2.0)).unwrap();
    /// b.add(&DMatrix::from_element(1, 1, 3.0), &DVector::from_element(1, 6.0)).unwrap();
    /// let mut all = a.finish();
    /// all.merge(&b.finish()).unwrap();
    /// assert_eq!(all.samples(), 2);
    /// assert_eq!(all.joints()[0].gram[(0, 0)], 10.0);
    /// ```
    pub fn merge(&mut self, other: &NormalEquations) -> Result<(), Error> {
        if other.dof() != self.dof() {
            return Err(Error::Dimension { what: "joints of the merged problem".into(), expected: self.dof(), found: other.dof() });
        }
        if other.names != self.names {
            return Err(Error::InvalidInput(
                "the merged problem has other parameters (names or order differ); merge only problems with the same columns".into(),
            ));
        }
        for (mine, theirs) in self.joints.iter_mut().zip(&other.joints) {
            mine.gram += &theirs.gram;
            mine.moment += &theirs.moment;
            mine.torque_square += theirs.torque_square;
            mine.rows += theirs.rows;
        }
        self.samples += other.samples;
        Ok(())
    }
}

/// Builds [`NormalEquations`] from samples: `add` one sample (a dof x r block of the base
/// regressor and the dof measured torques) at a time, then [`finish`](Accumulator::finish).
///
/// ```
/// use js10_identify::{Accumulator, Options, estimate};
/// use nalgebra::{DMatrix, DVector};
/// // tau = 2 q + 3 qd on one joint.
/// let mut acc = Accumulator::new(1, ["a", "b"]).unwrap();
/// for k in 0..10 {
///     let (q, qd) = (k as f64, (k * k) as f64);
///     acc.add(&DMatrix::from_row_slice(1, 2, &[q, qd]), &DVector::from_element(1, 2.0 * q + 3.0 * qd)).unwrap();
/// }
/// let fit = estimate(&acc.finish(), &Options::default()).unwrap();
/// assert!((fit.beta[0] - 2.0).abs() < 1e-9 && (fit.beta[1] - 3.0).abs() < 1e-9);
/// ```
#[derive(Clone, Debug)]
pub struct Accumulator {
    sums: NormalEquations,
    /// Per joint, `BLOCK` buffered rows; buffered row s is column s (r contiguous values).
    rows: Vec<Vec<f64>>,
    torques: Vec<Vec<f64>>,
    pending: usize,
}

impl Accumulator {
    /// An empty problem with `dof` joints and one base parameter per name.
    pub fn new<N: Into<String>>(dof: usize, names: impl IntoIterator<Item = N>) -> Result<Self, Error> {
        let names: Vec<String> = names.into_iter().map(Into::into).collect();
        if dof == 0 || names.is_empty() {
            return Err(Error::InvalidInput(format!("{dof} joints and {} parameters: a problem needs at least one of each", names.len())));
        }
        let r = names.len();
        let joints = (0..dof).map(|_| JointSums::zeros(r)).collect();
        Ok(Accumulator {
            sums: NormalEquations { names, joints, samples: 0 },
            rows: vec![vec![0.0; r * BLOCK]; dof],
            torques: vec![vec![0.0; BLOCK]; dof],
            pending: 0,
        })
    }

    /// An empty problem whose parameters are named `beta1, beta2, ...`.
    pub fn unnamed(dof: usize, parameters: usize) -> Result<Self, Error> {
        Self::new(dof, (1..=parameters).map(|k| format!("beta{k}")))
    }

    /// Number of samples added so far.
    pub fn samples(&self) -> usize {
        self.sums.samples
    }

    /// Adds one sample: `regressor` is dof x r (row j is joint j's row of `Y_b`), `tau` the dof
    /// measured torques. A sample with a wrong shape or a non-finite entry is rejected whole
    /// and the accumulator is unchanged.
    pub fn add<R, C, S, D, T>(&mut self, regressor: &Matrix<f64, R, C, S>, tau: &Matrix<f64, D, U1, T>) -> Result<(), Error>
    where
        R: Dim,
        C: Dim,
        S: RawStorage<f64, R, C>,
        D: Dim,
        T: RawStorage<f64, D, U1>,
    {
        let (dof, r) = (self.sums.dof(), self.sums.parameters());
        let sample = self.sums.samples;
        if regressor.shape() != (dof, r) {
            let (rows, columns) = regressor.shape();
            return Err(Error::RegressorShape { sample, rows, columns, expected_rows: dof, expected_columns: r });
        }
        if tau.len() != dof {
            return Err(Error::TorqueLength { sample, len: tau.len(), expected: dof });
        }
        self.check_finite(|j, k| regressor[(j, k)], |j| tau[j])?;
        self.push(|j, k| regressor[(j, k)], |j| tau[j]);
        Ok(())
    }

    /// [`add`](Accumulator::add) for plain slices: `regressor` row-major (dof rows of r values).
    ///
    /// ```
    /// let mut acc = js10_identify::Accumulator::new(2, ["a", "b"]).unwrap();
    /// acc.add_slices(&[1.0, 0.0, 0.0, 1.0], &[0.5, f64::NAN]).unwrap_err(); // names sample 0, joint 2
    /// acc.add_slices(&[1.0, 0.0, 0.0, 1.0], &[0.5, 0.25]).unwrap();
    /// assert_eq!(acc.samples(), 1);
    /// ```
    pub fn add_slices(&mut self, regressor: &[f64], tau: &[f64]) -> Result<(), Error> {
        let (dof, r) = (self.sums.dof(), self.sums.parameters());
        let sample = self.sums.samples;
        if regressor.len() != dof * r {
            return Err(Error::Dimension {
                what: format!("sample {sample}: regressor values ({dof} joints x {r} parameters, row-major)"),
                expected: dof * r,
                found: regressor.len(),
            });
        }
        if tau.len() != dof {
            return Err(Error::TorqueLength { sample, len: tau.len(), expected: dof });
        }
        self.check_finite(|j, k| regressor[j * r + k], |j| tau[j])?;
        self.push(|j, k| regressor[j * r + k], |j| tau[j]);
        Ok(())
    }

    /// The accumulated sums (flushes the buffered rows).
    pub fn finish(mut self) -> NormalEquations {
        self.flush();
        for joint in &mut self.sums.joints {
            // The block products may round the two triangles differently.
            let gram = &joint.gram;
            joint.gram = (gram + gram.transpose()) * 0.5;
        }
        self.sums
    }

    /// The sums so far, leaving the accumulator open for more samples.
    pub fn snapshot(&self) -> NormalEquations {
        self.clone().finish()
    }

    fn check_finite(&self, y: impl Fn(usize, usize) -> f64, tau: impl Fn(usize) -> f64) -> Result<(), Error> {
        let sample = self.sums.samples;
        for row in 0..self.sums.dof() {
            if !tau(row).is_finite() {
                return Err(Error::NonFinite { sample, row, entry: Entry::Torque, value: tau(row) });
            }
            for column in 0..self.sums.parameters() {
                let value = y(row, column);
                if !value.is_finite() {
                    let name = self.sums.names[column].clone();
                    return Err(Error::NonFinite { sample, row, entry: Entry::Regressor { column, name }, value });
                }
            }
        }
        Ok(())
    }

    fn push(&mut self, y: impl Fn(usize, usize) -> f64, tau: impl Fn(usize) -> f64) {
        let (r, s) = (self.sums.parameters(), self.pending);
        for j in 0..self.sums.dof() {
            for (k, slot) in self.rows[j][s * r..(s + 1) * r].iter_mut().enumerate() {
                *slot = y(j, k);
            }
            self.torques[j][s] = tau(j);
        }
        self.pending += 1;
        self.sums.samples += 1;
        if self.pending == BLOCK {
            self.flush();
        }
    }

    fn flush(&mut self) {
        let (r, p) = (self.sums.parameters(), self.pending);
        if p == 0 {
            return;
        }
        for ((joint, rows), torques) in self.sums.joints.iter_mut().zip(&self.rows).zip(&self.torques) {
            // `block` is r x p (a column per row of Y_j); `block_t` is the same memory as p x r.
            let block = DMatrixView::from_slice(&rows[..r * p], r, p);
            let block_t = DMatrixView::from_slice_with_strides(&rows[..r * p], p, r, r, 1);
            let tau = DVectorView::from_slice(&torques[..p], p);
            joint.gram.gemm(1.0, &block, &block_t, 1.0);
            joint.moment.gemv(1.0, &block, &tau, 1.0);
            joint.torque_square += tau.norm_squared();
            joint.rows += p;
        }
        self.pending = 0;
    }
}
