//! Forward dynamics: `qdd = A^-1 (Gamma - b - g)` by a Cholesky solve.

use super::{Model, Vector};
use std::fmt;

/// Why forward dynamics has no answer at this state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForwardDynamicsError {
    /// A(q) is not positive definite (a table with a massless chain end and no rotor inertia can
    /// make it singular). The articulated-body algorithm names the joint whose articulated
    /// inertia was not positive; the Cholesky solve cannot.
    NotPositiveDefinite { joint: Option<usize> },
    /// A joint position, velocity or torque, or a torque computed from them, is not finite.
    NonFinite,
}

impl fmt::Display for ForwardDynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ForwardDynamicsError::NotPositiveDefinite { joint } => {
                write!(f, "the inertia matrix A(q) is not positive definite here")?;
                if let Some(i) = joint {
                    write!(f, " (joint {} has no articulated inertia)", i + 1)?;
                }
                write!(f, ": give every joint some inertia (a link mass/inertia beyond it or a rotor inertia)")
            }
            ForwardDynamicsError::NonFinite => write!(f, "the joint state or torques are not finite"),
        }
    }
}
impl std::error::Error for ForwardDynamicsError {}

impl<const N: usize> Model<N> {
    /// Joint accelerations under torques `tau`: A(q) by the CRBA, `b + g` by the RNEA, then a
    /// Cholesky solve. [`Model::aba`] gives the same in O(N).
    ///
    /// # Errors
    /// [`ForwardDynamicsError::NonFinite`] when `tau - b - g` is not finite,
    /// [`ForwardDynamicsError::NotPositiveDefinite`] when the Cholesky factorization fails.
    pub fn forward_dynamics(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>, ForwardDynamicsError> {
        let a = self.mass_matrix(q);
        let rhs = tau - self.rnea(q, qd, &Vector::zeros());
        if !rhs.iter().all(|v| v.is_finite()) {
            return Err(ForwardDynamicsError::NonFinite);
        }
        let chol = a.cholesky().ok_or(ForwardDynamicsError::NotPositiveDefinite { joint: None })?;
        Ok(chol.solve(&rhs))
    }
}
