//! The robot model as the controller sees it: one call per control cycle that returns everything
//! the operational-space formulation needs, so the controller is generic over robots and over
//! the source of the dynamics (generated code or the numeric reference).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};

/// The joint-space dynamics and end-effector kinematics of an `N`-joint robot at one state
/// `(q, qd)`, in the conventions of `conventions.md`: `A qdd + b + g = Gamma`, base-frame axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleState<const N: usize> {
    /// A(q): the joint-space inertia (kinetic energy) matrix, symmetric positive definite.
    pub mass_matrix: SMatrix<f64, N, N>,
    /// b(q, qd): Coriolis and centrifugal torques.
    pub bias: SVector<f64, N>,
    /// g(q): the torques that hold the arm still against gravity.
    pub gravity: SVector<f64, N>,
    /// End-effector position in the base frame, m.
    pub position: Vector3<f64>,
    /// End-effector orientation in the base frame (columns: its axes).
    pub rotation: Matrix3<f64>,
    /// Geometric Jacobian J(q), rows (v; w), base axes.
    pub jacobian: SMatrix<f64, 6, N>,
    /// `Jdot qd`: the end effector's (linear; angular) acceleration when `qdd = 0`.
    pub jdot_qdot: Vector6<f64>,
}

impl<const N: usize> CycleState<N> {
    /// Builds the state from the generated code's row-major arrays (the fields of `all()`).
    /// Copies into column-major storage on the stack; no allocation.
    pub fn from_arrays(
        mass_matrix: &[[f64; N]; N],
        bias: &[f64; N],
        gravity: &[f64; N],
        position: &[f64; 3],
        rotation: &[[f64; 3]; 3],
        jacobian: &[[f64; N]; 6],
        jdot_qdot: &[f64; 6],
    ) -> Self {
        CycleState {
            mass_matrix: SMatrix::from_fn(|i, j| mass_matrix[i][j]),
            bias: SVector::from_column_slice(bias),
            gravity: SVector::from_column_slice(gravity),
            position: Vector3::from_column_slice(position),
            rotation: Matrix3::from_fn(|i, j| rotation[i][j]),
            jacobian: SMatrix::from_fn(|i, j| jacobian[i][j]),
            jdot_qdot: Vector6::from_column_slice(jdot_qdot),
        }
    }
}

/// A robot model that can be evaluated once per control cycle.
pub trait RobotDynamics<const N: usize> {
    /// A, b, g, the end-effector pose, J and `Jdot qd` at `(q, qd)`.
    fn cycle(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> CycleState<N>;
}

/// The joint values as the `&[f64; N]` the generated functions take, without a copy: a column
/// vector's storage is `[[f64; N]; 1]`.
#[doc(hidden)]
#[inline(always)]
pub fn as_array<const N: usize>(v: &SVector<f64, N>) -> &[f64; N] {
    &v.data.0[0]
}

/// Defines a robot type for a module of generated code (`js10_dynamics` or a fleet module such as
/// `js10::fleet::lbr7`) and implements [`RobotDynamics`] for it by one call to the module's fused
/// `all()`. The type holds the module's combined inertia constants and defaults to the table's.
///
/// ```
/// use controller::RobotDynamics;
/// // In the root package: `controller::generated_robot!(pub struct Lbr7 for js10::fleet::lbr7);`
/// controller::generated_robot!(
///     /// The JS-10 again, to run with identified constants.
///     pub struct Identified for js10_dynamics
/// );
/// let state = Identified::default().cycle(&[0.1; 6].into(), &[0.0; 6].into());
/// assert!(state.mass_matrix[(0, 0)] > 0.0);
/// ```
#[macro_export]
macro_rules! generated_robot {
    ($(#[$attr:meta])* $vis:vis struct $name:ident for $($module:ident)::+) => {
        $(#[$attr])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        $vis struct $name {
            /// The combined inertia constants the generated code evaluates with.
            pub constants: $($module)::+::Constants,
        }

        impl ::core::default::Default for $name {
            /// The constants of the table the code was generated from.
            fn default() -> Self {
                $name { constants: $($module)::+::Constants::TABLE }
            }
        }

        impl $crate::model::RobotDynamics<{ $($module)::+::DOF }> for $name {
            #[inline]
            fn cycle(
                &self,
                q: &$crate::nalgebra::SVector<f64, { $($module)::+::DOF }>,
                qd: &$crate::nalgebra::SVector<f64, { $($module)::+::DOF }>,
            ) -> $crate::model::CycleState<{ $($module)::+::DOF }> {
                let all = $($module)::+::all(&self.constants, $crate::model::as_array(q), $crate::model::as_array(qd));
                let (d, k) = (&all.dynamics, &all.kinematics);
                $crate::model::CycleState::from_arrays(
                    &d.mass_matrix,
                    &d.bias,
                    &d.gravity,
                    &k.position,
                    &k.rotation,
                    &k.jacobian,
                    &k.jdot_qdot,
                )
            }
        }
    };
}

// Also in the unit tests, whose robot it is (js10-dynamics is a dev-dependency).
#[cfg(any(feature = "js10", test))]
generated_robot!(
    /// The Kawasaki JS-10 from its generated code (`js10_dynamics`); feature `js10`.
    pub struct Js10 for js10_dynamics
);

/// A model whose A, b and g are those of `inner` times `factor`: the controller's estimate with a
/// relative error `factor - 1` (paper Table 4: `A^, mu^, p^` off by -10, -20, -30 %). Lambda, mu
/// and p scale by the same factor, since they are linear in A, b, g jointly. Kinematics are exact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaled<R> {
    pub inner: R,
    factor: f64,
}

impl<R> Scaled<R> {
    /// `None` unless `factor` is finite and positive (a non-positive mass matrix is no model).
    pub fn new(inner: R, factor: f64) -> Option<Self> {
        (factor.is_finite() && factor > 0.0).then_some(Scaled { inner, factor })
    }

    pub fn factor(&self) -> f64 {
        self.factor
    }
}

impl<R: RobotDynamics<N>, const N: usize> RobotDynamics<N> for Scaled<R> {
    #[inline]
    fn cycle(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> CycleState<N> {
        let mut state = self.inner.cycle(q, qd);
        state.mass_matrix *= self.factor;
        state.bias *= self.factor;
        state.gravity *= self.factor;
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_scales_dynamics_not_kinematics() {
        let q = SVector::<f64, 6>::from([0.1, -0.4, 0.7, 0.2, -0.5, 0.3]);
        let qd = SVector::<f64, 6>::from([0.3, -0.2, 0.5, -0.1, 0.4, -0.6]);
        let (exact, scaled) = (Js10::default().cycle(&q, &qd), Scaled::new(Js10::default(), 0.7).unwrap().cycle(&q, &qd));
        assert_eq!(scaled.mass_matrix, exact.mass_matrix * 0.7);
        assert_eq!((scaled.bias, scaled.gravity), (exact.bias * 0.7, exact.gravity * 0.7));
        assert_eq!((scaled.jacobian, scaled.position), (exact.jacobian, exact.position));
        assert!(Scaled::new(Js10::default(), 0.0).is_none() && Scaled::new(Js10::default(), f64::NAN).is_none());
    }

    #[test]
    fn as_array_is_the_vector() {
        let v = SVector::<f64, 3>::new(1.0, 2.0, 3.0);
        assert_eq!(as_array(&v), &[1.0, 2.0, 3.0]);
    }
}
