//! The two objectives of the barrier method: the data fit (phase II) and the feasibility
//! search (phase I). Both are quadratics whose changes are computed from the step, so that no
//! large value is subtracted from another.

use super::path::Objective;
use crate::least_squares::Estimate;
use nalgebra::{DMatrix, DVector};

/// `f(theta) = (P theta - beta)^T F (P theta - beta) + gamma sum_k ((theta_k - ref_k) / scale_k)^2`.
pub(crate) struct DataObjective<'a> {
    projection: &'a DMatrix<f64>,
    information: &'a DMatrix<f64>,
    beta: &'a DVector<f64>,
    reference: &'a DVector<f64>,
    /// `gamma / scale_k^2`.
    weights: DVector<f64>,
    dense: DMatrix<f64>,
    /// `2 F`: the data part of the Hessian is `P^T (2 F) P`.
    twice_information: DMatrix<f64>,
}

impl<'a> DataObjective<'a> {
    pub fn new(
        estimate: &'a Estimate,
        projection: &'a DMatrix<f64>,
        reference: &'a DVector<f64>,
        scales: &DVector<f64>,
        gamma: f64,
    ) -> Self {
        let weights = scales.map(|s| gamma / (s * s));
        DataObjective {
            projection,
            information: &estimate.information,
            beta: &estimate.beta,
            reference,
            dense: DMatrix::from_diagonal(&(&weights * 2.0)),
            weights,
            twice_information: &estimate.information * 2.0,
        }
    }

    fn error(&self, theta: &DVector<f64>) -> DVector<f64> {
        self.projection * theta - self.beta
    }

    /// The data part (excess over the least squares cost) and the regularization at theta.
    pub fn parts(&self, theta: &DVector<f64>) -> (f64, f64) {
        let e = self.error(theta);
        let deviation = theta - self.reference;
        (e.dot(&(self.information * &e)), deviation.dot(&deviation.component_mul(&self.weights)))
    }

    pub fn value(&self, theta: &DVector<f64>) -> f64 {
        let (data, regularization) = self.parts(theta);
        data + regularization
    }
}

impl Objective for DataObjective<'_> {
    fn change(&self, theta: &DVector<f64>, step: &DVector<f64>) -> f64 {
        let (e, de) = (self.error(theta), self.projection * step);
        let data = 2.0 * de.dot(&(self.information * &e)) + de.dot(&(self.information * &de));
        let deviation = theta - self.reference;
        let regularization = (deviation * 2.0 + step).dot(&step.component_mul(&self.weights));
        data + regularization
    }

    fn gradient(&self, theta: &DVector<f64>) -> DVector<f64> {
        let data = self.projection.tr_mul(&(self.information * self.error(theta))) * 2.0;
        data + (theta - self.reference).component_mul(&self.weights) * 2.0
    }

    fn dense_hessian(&self) -> &DMatrix<f64> {
        &self.dense
    }

    fn gap_scale(&self, theta: &DVector<f64>) -> f64 {
        self.value(theta).max(1.0)
    }

    fn low_rank(&self) -> Option<(&DMatrix<f64>, &DMatrix<f64>)> {
        Some((self.projection, &self.twice_information))
    }
}

/// Phase I on `x = (theta, s)`: `f = s + eps sum_k ((theta_k - start_k) / scale_k)^2`.
pub(crate) struct PhaseOneObjective {
    start: DVector<f64>,
    /// `eps / scale_k^2`, and 0 for s.
    weights: DVector<f64>,
    dense: DMatrix<f64>,
}

impl PhaseOneObjective {
    pub fn new(start: &DVector<f64>, scales: &DVector<f64>, eps: f64) -> Self {
        let np = start.len();
        let weights = DVector::from_fn(np + 1, |k, _| if k < np { eps / (scales[k] * scales[k]) } else { 0.0 });
        PhaseOneObjective { start: start.clone().resize_vertically(np + 1, 0.0), dense: DMatrix::from_diagonal(&(&weights * 2.0)), weights }
    }
}

impl Objective for PhaseOneObjective {
    fn change(&self, x: &DVector<f64>, step: &DVector<f64>) -> f64 {
        let deviation = x - &self.start;
        step[step.len() - 1] + (deviation * 2.0 + step).dot(&step.component_mul(&self.weights))
    }

    fn gradient(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut g = (x - &self.start).component_mul(&self.weights) * 2.0;
        let last = g.len() - 1;
        g[last] = 1.0;
        g
    }

    fn dense_hessian(&self) -> &DMatrix<f64> {
        &self.dense
    }

    fn gap_scale(&self, _: &DVector<f64>) -> f64 {
        1.0
    }

    fn low_rank(&self) -> Option<(&DMatrix<f64>, &DMatrix<f64>)> {
        None
    }
}
