//! Forward dynamics: `qdd = A^-1 (Gamma - b - g)` by a Cholesky solve, and its derivatives.

use super::{Matrix, Model, Vector};
use nalgebra::{Cholesky, Const};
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

/// `d qdd / d(q, qd, tau)` at `qdd = FD(q, qd, tau)`: see [`Model::forward_dynamics_derivatives`].
pub type ForwardDynamicsDerivatives<const N: usize> = (Matrix<N>, Matrix<N>, Matrix<N>);

impl<const N: usize> Model<N> {
    /// Joint accelerations under torques `tau`: A(q) by the CRBA, `b + g` by the RNEA, then a
    /// Cholesky solve. [`Model::aba`] gives the same in O(N).
    ///
    /// # Errors
    /// [`ForwardDynamicsError::NonFinite`] when `tau - b - g` is not finite,
    /// [`ForwardDynamicsError::NotPositiveDefinite`] when the Cholesky factorization fails.
    pub fn forward_dynamics(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>, ForwardDynamicsError> {
        self.factored_forward_dynamics(q, qd, tau).map(|(_, qdd)| qdd)
    }

    /// The partial derivatives `(dqdd/dq, dqdd/dqd, dqdd/dtau)` of forward dynamics at
    /// `qdd = FD(q, qd, tau)`, each N x N with `[(i, k)] = dqdd_i / dx_k`.
    ///
    /// Differentiating `A(q) qdd + b(q, qd) + g(q) = tau` gives `dqdd/dtau = A^-1` and
    /// `dqdd/dx = -A^-1 dtau/dx` for x = q, qd, with `dtau/dx` from [`Model::rnea_derivatives`]
    /// at that `qdd`; one Cholesky factor of A serves the solve and the derivatives.
    ///
    /// # Errors
    /// As [`Model::forward_dynamics`].
    ///
    /// ```
    /// # use codegen::model::Robot;
    /// # use codegen::numeric::{Model, Vector};
    /// # let table = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
    /// let model = Model::<2>::new(&Robot::from_path(table)?.robot)?;
    /// let (q, qd, tau) = (Vector::<2>::new(0.3, -0.5), Vector::<2>::new(1.0, 2.0), Vector::<2>::new(4.0, -1.0));
    /// let (dqdd_dq, dqdd_dqd, dqdd_dtau) = model.forward_dynamics_derivatives(&q, &qd, &tau)?;
    /// // dqdd/dtau is the inverse of the inertia matrix.
    /// assert!((dqdd_dtau * model.mass_matrix(&q) - nalgebra::Matrix2::identity()).norm() < 1e-12);
    /// // A step in qd2 changes the accelerations by dqdd/dqd2 to first order.
    /// let step = Vector::<2>::new(0.0, 1e-7);
    /// let change = model.forward_dynamics(&q, &(qd + step), &tau)? - model.forward_dynamics(&q, &qd, &tau)?;
    /// assert!((change - dqdd_dqd * step).norm() < 1e-12);
    /// # let _ = dqdd_dq;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn forward_dynamics_derivatives(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        tau: &Vector<N>,
    ) -> Result<ForwardDynamicsDerivatives<N>, ForwardDynamicsError> {
        let (chol, qdd) = self.factored_forward_dynamics(q, qd, tau)?;
        let (dtau_dq, dtau_dqd) = self.rnea_derivatives(q, qd, &qdd);
        Ok((-chol.solve(&dtau_dq), -chol.solve(&dtau_dqd), chol.inverse()))
    }

    /// The Cholesky factor of A(q) and `qdd = A^-1 (tau - b - g)`.
    fn factored_forward_dynamics(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        tau: &Vector<N>,
    ) -> Result<(Cholesky<f64, Const<N>>, Vector<N>), ForwardDynamicsError> {
        let rhs = tau - self.rnea(q, qd, &Vector::zeros());
        if !rhs.iter().all(|v| v.is_finite()) {
            return Err(ForwardDynamicsError::NonFinite);
        }
        let chol = self.mass_matrix(q).cholesky().ok_or(ForwardDynamicsError::NotPositiveDefinite { joint: None })?;
        let qdd = chol.solve(&rhs);
        Ok((chol, qdd))
    }
}
