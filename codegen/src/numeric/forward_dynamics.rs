//! Forward dynamics: `qdd = A^-1 (Gamma - b - g)` by a Cholesky solve.

use super::{Model, Vector};
use std::fmt;

/// A(q) was not positive definite at this state (a table with a massless chain end and no
/// rotor inertia can make it singular).
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardDynamicsError;

impl fmt::Display for ForwardDynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the inertia matrix A(q) is not positive definite here: give every joint some inertia \
                   (a link mass/inertia beyond it or a rotor inertia)"
        )
    }
}
impl std::error::Error for ForwardDynamicsError {}

impl<const N: usize> Model<N> {
    /// Joint accelerations under torques `tau`.
    pub fn forward_dynamics(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>, ForwardDynamicsError> {
        let a = self.mass_matrix(q);
        let rhs = tau - self.rnea(q, qd, &Vector::zeros());
        if !rhs.iter().all(|v| v.is_finite()) {
            return Err(ForwardDynamicsError);
        }
        let chol = a.cholesky().ok_or(ForwardDynamicsError)?;
        Ok(chol.solve(&rhs))
    }
}
