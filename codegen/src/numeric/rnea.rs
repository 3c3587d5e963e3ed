//! Recursive Newton-Euler: inverse dynamics, the bias vector b(q, qd) and gravity g(q).

use super::spatial::{Force, Motion, PluckerExt};
use super::{Model, Vector};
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

    /// Inverse dynamics with the table's gravity.
    pub fn rnea(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Vector<N> {
        self.rnea_with_gravity(q, qd, qdd, &self.gravity)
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
