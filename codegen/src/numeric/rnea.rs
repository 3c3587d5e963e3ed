//! Recursive Newton-Euler: inverse dynamics, the bias vector b(q, qd) and gravity g(q).

use super::spatial::{Force, Motion, PluckerExt};
use super::{Model, Vector};
use crate::model::Friction;
use nalgebra::Vector3;

impl<const N: usize> Model<N> {
    /// `Gamma = A qdd + b + g`, with the given gravity (base axes; pass zero for none).
    pub fn rnea_with_gravity(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>, gravity: &Vector3<f64>) -> Vector<N> {
        let local = self.joint_transforms(q);
        // Gravity enters as an upward acceleration of the base (Featherstone's trick).
        let (mut v, mut a) = (Motion::ZERO, Motion { angular: Vector3::zeros(), linear: -gravity });
        let mut f = [Force::default(); N];
        for i in 0..N {
            let s = self.subspace(i);
            let vj = s * qd[i];
            v = local[i].motion_to_child(&v) + vj;
            a = local[i].motion_to_child(&a) + s * qdd[i] + v.cross_motion(&vj);
            let momentum = self.inertia[i].apply(&v);
            f[i] = self.inertia[i].apply(&a) + v.cross_force(&momentum);
        }
        let mut tau = Vector::<N>::zeros();
        for i in (0..N).rev() {
            tau[i] = self.subspace(i).dot(&f[i]) + self.armature[i] * qdd[i];
            if i > 0 {
                let up = local[i].force_to_parent(&f[i]);
                f[i - 1] += up;
            }
        }
        tau
    }

    /// Inverse dynamics with the table's gravity: the rigid body and the rotors only, without
    /// friction (see [`Model::joint_torques`]).
    pub fn rnea(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Vector<N> {
        self.rnea_with_gravity(q, qd, qdd, &self.gravity)
    }

    /// Each joint's friction torque `fv qd + fc sign(qd)` at `qd`, with the exact sign (0 at
    /// rest): N m for a revolute joint, N for a prismatic one.
    ///
    /// ```
    /// use codegen::model::{Friction, Robot};
    /// use codegen::numeric::{Model, Vector};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
    /// let mut robot = Robot::from_path(path).unwrap().robot;
    /// robot.joints[0].friction = Friction { viscous: 0.5, coulomb: 2.0 };
    /// let model = Model::<2>::new(&robot).unwrap();
    /// assert_eq!(model.friction(&Vector::<2>::new(-2.0, 3.0)), Vector::<2>::new(-3.0, 0.0));
    /// assert_eq!(model.friction(&Vector::<2>::zeros()), Vector::<2>::zeros());
    /// ```
    pub fn friction(&self, qd: &Vector<N>) -> Vector<N> {
        Vector::<N>::from_fn(|i, _| self.friction[i].torque(qd[i]))
    }

    /// Each joint's friction coefficients, as the robot gave them.
    ///
    /// ```
    /// use codegen::model::Robot;
    /// use codegen::numeric::Model;
    /// let robot = Robot::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../js10-dynamics/js10.toml")).unwrap().robot;
    /// // The JS-10's table gives no friction.
    /// assert!(Model::<6>::new(&robot).unwrap().joint_friction().iter().all(|f| f.is_zero()));
    /// ```
    pub fn joint_friction(&self) -> &[Friction; N] {
        &self.friction
    }

    /// The torques the joints apply for `qdd` at `(q, qd)`, friction included:
    /// `tau = A qdd + b + g + fv qd + fc sign(qd)` ([`Model::rnea`] plus [`Model::friction`]).
    ///
    /// ```
    /// use codegen::model::{Friction, Robot};
    /// use codegen::numeric::{Model, Vector};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
    /// let mut robot = Robot::from_path(path).unwrap().robot;
    /// robot.joints[1].friction = Friction { viscous: 0.1, coulomb: 1.0 };
    /// let model = Model::<2>::new(&robot).unwrap();
    /// let (q, qd, qdd) = (Vector::<2>::new(0.3, -0.2), Vector::<2>::new(1.0, 2.0), Vector::<2>::new(0.5, -1.0));
    /// let tau = model.joint_torques(&q, &qd, &qdd);
    /// assert!((tau - model.rnea(&q, &qd, &qdd) - Vector::<2>::new(0.0, 1.2)).norm() < 1e-12);
    /// ```
    pub fn joint_torques(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Vector<N> {
        self.rnea(q, qd, qdd) + self.friction(qd)
    }

    /// The Coriolis and centrifugal torques `b(q, qd) = B [qd qd] + C [qd^2]`.
    pub fn bias(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<N> {
        self.rnea_with_gravity(q, qd, &Vector::zeros(), &Vector3::zeros())
    }

    /// The gravity torques g(q): what the motors supply to hold the arm still.
    pub fn gravity_torques(&self, q: &Vector<N>) -> Vector<N> {
        self.rnea(q, &Vector::zeros(), &Vector::zeros())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fleet;

    /// Friction adds `fv qd + fc sign(qd)` per joint to the rigid-body torques and nothing else:
    /// `rnea` stays rigid-body, a friction-free table gives `joint_torques == rnea` exactly.
    #[test]
    fn joint_torques_add_friction_to_rnea() {
        let mut robot = fleet::planar([2.0, 1.5], [-0.5, -0.3], [0.1, 0.05]);
        let (q, qd, qdd) = (Vector::<2>::new(0.4, -1.1), Vector::<2>::new(-0.7, 0.0), Vector::<2>::new(2.0, -3.0));
        let rigid = Model::<2>::new(&robot).unwrap();
        assert_eq!(rigid.joint_torques(&q, &qd, &qdd), rigid.rnea(&q, &qd, &qdd));
        robot.joints[0].friction = Friction { viscous: 0.8, coulomb: 1.5 };
        robot.joints[1].friction = Friction { viscous: 0.2, coulomb: 3.0 };
        let model = Model::<2>::new(&robot).unwrap();
        assert_eq!(model.rnea(&q, &qd, &qdd), rigid.rnea(&q, &qd, &qdd));
        // Joint 1 moves backwards: -(0.8 * 0.7) - 1.5; joint 2 is at rest: no friction.
        let expected = Vector::<2>::new(-0.8 * 0.7 - 1.5, 0.0);
        assert_eq!(model.friction(&qd), expected);
        assert!((model.joint_torques(&q, &qd, &qdd) - rigid.rnea(&q, &qd, &qdd) - expected).norm() < 1e-14);
        assert_eq!(model.joint_friction()[1], robot.joints[1].friction);
    }
}
