//! The numeric reference: recursive spatial algorithms (Featherstone) on a table model.
//!
//! This is the oracle that generated code is tested against and the simulator's plant. It is
//! generic over the number of joints `N` at compile time, so every call works on the stack:
//! no heap allocation per call. One algorithm per module, as in Pinocchio:
//! [`kinematics`] (frames, Jacobian, Jdot qd), [`rnea`] (inverse dynamics, b, g),
//! [`crba`] (A), [`christoffel`] (the AKB matrices B and C), [`forward_dynamics`] (CRBA and
//! Cholesky; and its derivatives), [`aba`] (articulated-body forward dynamics),
//! [`rnea_derivatives`] (exact dtau/dq, dtau/dqd), [`regressor`] (tau linear in the standard
//! parameters).
//!
//! Body frames: body i's quantities are kept in its *joint frame* `J_i = T(0, i-1) * before_i *
//! joint(q_i)`, whose z axis is the joint axis, so the motion subspace is the constant
//! `S = [e_z; 0]` (revolute) or `[0; e_z]` (prismatic); the D-H frame i is `J_i * after_i`.

pub mod aba;
pub mod christoffel;
pub mod crba;
pub mod energy;
pub mod forward_dynamics;
pub mod kinematics;
pub mod regressor;
pub mod rnea;
pub mod rnea_derivatives;
pub mod spatial;

pub use christoffel::Coriolis;
pub use forward_dynamics::{ForwardDynamicsDerivatives, ForwardDynamicsError};
pub use regressor::Regressor;

use crate::model::{Friction, JointKind, Robot, Transform};
use nalgebra::{SMatrix, SVector, Vector3};
use spatial::{Motion, RigidInertia};
use std::fmt;

pub type Vector<const N: usize> = SVector<f64, N>;
pub type Matrix<const N: usize> = SMatrix<f64, N, N>;

/// The largest number of joints the CLI dispatches numerically (see [`with_dof!`](crate::with_dof)):
/// [`MAX_JOINTS_NUMERIC`](crate::model::MAX_JOINTS_NUMERIC), where the reason is given.
pub const MAX_DOF: usize = crate::model::MAX_JOINTS_NUMERIC;

/// The robot prepared for the recursive algorithms.
#[derive(Clone, Debug)]
pub struct Model<const N: usize> {
    kinds: [JointKind; N],
    /// `T(J_(i-1), J_i)` without the joint motion: `after_(i-1) * before_i` (`after_0` = identity).
    tree: [Transform; N],
    /// `after_i`: the D-H frame i in the joint frame J_i.
    after: [Transform; N],
    /// Link i's spatial inertia in its joint frame.
    inertia: [RigidInertia; N],
    /// `G_i^2 Jm_i`, added to `A[i][i]`.
    armature: [f64; N],
    /// Each joint's friction (the table's `friction`), outside the rigid-body algorithms:
    /// [`Model::friction`], [`Model::joint_torques`].
    friction: [Friction; N],
    /// The end effector in the last joint frame: `after_n * tool`.
    tool: Transform,
    gravity: Vector3<f64>,
}

/// The robot's joint or link count does not match the model's `N`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DofMismatch {
    pub joints: usize,
    pub links: usize,
    pub model: usize,
}

impl fmt::Display for DofMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the robot has {} joints and {} links but the model was built for {}", self.joints, self.links, self.model)
    }
}
impl std::error::Error for DofMismatch {}

impl<const N: usize> Model<N> {
    pub fn new(robot: &Robot) -> Result<Self, DofMismatch> {
        if robot.dof() != N || robot.links.len() != N {
            return Err(DofMismatch { joints: robot.dof(), links: robot.links.len(), model: N });
        }
        let j = &robot.joints;
        let tree = std::array::from_fn(|i| if i == 0 { j[0].before } else { j[i - 1].after.compose(&j[i].before) });
        let inertia = std::array::from_fn(|i| {
            let l = &robot.links[i];
            RigidInertia::from_com(l.mass, l.com, l.inertia).to_parent(&j[i].after)
        });
        Ok(Model {
            kinds: std::array::from_fn(|i| j[i].kind),
            tree,
            after: std::array::from_fn(|i| j[i].after),
            inertia,
            armature: std::array::from_fn(|i| j[i].armature()),
            friction: std::array::from_fn(|i| j[i].friction),
            tool: j[N - 1].after.compose(&robot.tool),
            gravity: robot.gravity,
        })
    }

    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The constant motion subspace of joint i in its joint frame.
    fn subspace(&self, i: usize) -> Motion {
        let z = Vector3::z();
        match self.kinds[i] {
            JointKind::Revolute => Motion { angular: z, linear: Vector3::zeros() },
            JointKind::Prismatic => Motion { angular: Vector3::zeros(), linear: z },
        }
    }

    /// `T(J_(i-1), J_i)` at joint value `qi`.
    fn joint_transform(&self, i: usize, qi: f64) -> Transform {
        let motion = match self.kinds[i] {
            JointKind::Revolute => Transform::rot_z(qi),
            JointKind::Prismatic => Transform::trans(0.0, 0.0, qi),
        };
        self.tree[i].compose(&motion)
    }

    /// Parent-to-child transforms of all joint frames at `q`.
    fn joint_transforms(&self, q: &Vector<N>) -> [Transform; N] {
        std::array::from_fn(|i| self.joint_transform(i, q[i]))
    }
}

/// Runs `$body` with `$n` bound to a const equal to the runtime `$dof` (1..=MAX_DOF), or
/// evaluates `$otherwise` when the robot is larger. Check [`Robot::check_size`] with
/// [`Purpose::Numeric`](crate::model::Purpose) first for the error that says why.
#[macro_export]
macro_rules! with_dof {
    ($dof:expr, $n:ident => $body:expr, _ => $otherwise:expr) => {
        $crate::with_dof!(@arms $dof, $n, $body, $otherwise, 1 2 3 4 5 6 7 8 9 10 11 12)
    };
    (@arms $dof:expr, $n:ident, $body:expr, $otherwise:expr, $($k:literal)*) => {
        match $dof {
            $( $k => { const $n: usize = $k; $body } )*
            _ => $otherwise,
        }
    };
}
