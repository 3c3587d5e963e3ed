//! Forward kinematics, the geometric Jacobian and the acceleration drift `Jdot qd`.

use super::spatial::{Motion, PluckerExt};
use super::{Model, Vector};
use crate::model::{JointKind, Transform};
use nalgebra::{SMatrix, Vector3, Vector6};

impl<const N: usize> Model<N> {
    /// Poses of the joint frames `J_i` in the base frame.
    pub fn joint_frames(&self, q: &Vector<N>) -> [Transform; N] {
        let local = self.joint_transforms(q);
        let mut world = local;
        for i in 1..N {
            world[i] = world[i - 1].compose(&local[i]);
        }
        world
    }

    /// Poses of the D-H frames 1..n in the base frame.
    pub fn frames(&self, q: &Vector<N>) -> [Transform; N] {
        let joints = self.joint_frames(q);
        std::array::from_fn(|i| joints[i].compose(&self.after[i]))
    }

    /// The end-effector pose (frame n composed with the tool) in the base frame.
    pub fn end_effector(&self, q: &Vector<N>) -> Transform {
        self.joint_frames(q)[N - 1].compose(&self.tool)
    }

    /// The 6 x n geometric Jacobian of the end-effector origin, base axes, rows (v; w).
    pub fn jacobian(&self, q: &Vector<N>) -> SMatrix<f64, 6, N> {
        let frames = self.joint_frames(q);
        let p = frames[N - 1].compose(&self.tool).translation;
        let mut jac = SMatrix::<f64, 6, N>::zeros();
        for (i, f) in frames.iter().enumerate() {
            let z = f.rotation.column(2).into_owned();
            let (lin, ang) = match self.kinds[i] {
                JointKind::Revolute => (z.cross(&(p - f.translation)), z),
                JointKind::Prismatic => (z, Vector3::zeros()),
            };
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
        }
        jac
    }

    /// `Jdot qd`: the end effector's classical (linear; angular) acceleration in base axes when
    /// `qdd = 0`.
    pub fn jdot_qdot(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector6<f64> {
        let local = self.joint_transforms(q);
        let (mut v, mut a) = (Motion::ZERO, Motion::ZERO);
        let mut rotation = nalgebra::Matrix3::identity();
        for i in 0..N {
            let vj = self.subspace(i) * qd[i];
            v = local[i].motion_to_child(&v) + vj;
            a = local[i].motion_to_child(&a) + v.cross_motion(&vj);
            rotation *= local[i].rotation;
        }
        // Spatial to classical acceleration at the end-effector point r (in J_n axes).
        let r = self.tool.translation;
        let v_point = v.linear + v.angular.cross(&r);
        let lin = a.linear + a.angular.cross(&r) + v.angular.cross(&v_point);
        let mut out = Vector6::zeros();
        out.fixed_rows_mut::<3>(0).copy_from(&(rotation * lin));
        out.fixed_rows_mut::<3>(3).copy_from(&(rotation * a.angular));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::Model;
    use nalgebra::{Vector2, Vector3};

    #[test]
    fn planar_forward_kinematics() {
        let robot = crate::fleet::planar([1.0, 1.0], [0.0, 0.0], [0.0, 0.0]);
        let m = Model::<2>::new(&robot).unwrap();
        let q = Vector2::new(0.3, 0.4);
        let p = m.end_effector(&q).translation;
        let expect = Vector3::new(0.3f64.cos() + 0.5 * 0.7f64.cos(), 0.3f64.sin() + 0.5 * 0.7f64.sin(), 0.0);
        assert!((p - expect).norm() < 1e-15, "{p} vs {expect}");
        let j = m.jacobian(&q);
        assert!((j[(0, 1)] + 0.5 * 0.7f64.sin()).abs() < 1e-15);
        assert_eq!(j[(5, 0)], 1.0);
    }
}
