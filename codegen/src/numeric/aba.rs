//! Articulated-body algorithm: forward dynamics `qdd = A^-1 (tau - b - g)` in O(N), without
//! forming A.

use super::spatial::{ArticulatedInertia, Force, Motion, PluckerExt};
use super::{ForwardDynamicsError, Model, Vector};
use nalgebra::Vector3;

/// What the backward pass leaves for the forward pass, per joint.
#[derive(Clone, Copy)]
struct Projection {
    /// `U = I^A S`: the articulated inertia's force column along the joint.
    u_column: Force,
    /// `D = S^T I^A S + G^2 Jm`: the joint's effective inertia, positive when A is.
    d: f64,
    /// `u = tau - S^T p^A`: the torque left for accelerating the joint.
    u: f64,
}

impl<const N: usize> Model<N> {
    /// Joint accelerations under torques `tau` by Featherstone's articulated-body algorithm:
    /// the same result as [`Model::forward_dynamics`] (CRBA and Cholesky) in O(N) operations.
    ///
    /// The rotor armature `G^2 Jm` adds to each joint's articulated inertia `D_i = S^T I^A S`.
    ///
    /// # Errors
    /// [`ForwardDynamicsError::NonFinite`] when an input is not finite;
    /// [`ForwardDynamicsError::NotPositiveDefinite`] naming the first joint (from the tip) whose
    /// articulated inertia `D_i` is not positive, which happens exactly when A(q) is not positive
    /// definite (a massless chain end without rotor inertia).
    ///
    /// ```
    /// # use codegen::model::Robot;
    /// # use codegen::numeric::{Model, Vector};
    /// # let table = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
    /// let robot = Robot::from_path(table)?.robot;
    /// let model = Model::<2>::new(&robot)?;
    /// let (q, qd, tau) = (Vector::<2>::new(0.3, -0.5), Vector::<2>::new(1.0, 2.0), Vector::<2>::new(4.0, -1.0));
    /// let qdd = model.aba(&q, &qd, &tau)?;
    /// // Inverse dynamics gives the torques back.
    /// assert!((model.rnea(&q, &qd, &qdd) - tau).norm() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn aba(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>, ForwardDynamicsError> {
        if !q.iter().chain(qd.iter()).chain(tau.iter()).all(|x| x.is_finite()) {
            return Err(ForwardDynamicsError::NonFinite);
        }
        let local = self.joint_transforms(q);
        // Pass 1, base to tip: velocities, velocity-product accelerations and bias forces.
        let mut velocity = [Motion::ZERO; N];
        let mut bias_acceleration = [Motion::ZERO; N];
        let mut inertia: [ArticulatedInertia; N] = std::array::from_fn(|i| ArticulatedInertia::from(self.inertia[i]));
        let mut bias_force = [Force::default(); N];
        for i in 0..N {
            let vj = self.subspace(i) * qd[i];
            let parent = if i == 0 { Motion::ZERO } else { velocity[i - 1] };
            velocity[i] = local[i].motion_to_child(&parent) + vj;
            bias_acceleration[i] = velocity[i].cross_motion(&vj);
            bias_force[i] = velocity[i].cross_force(&self.inertia[i].apply(&velocity[i]));
        }
        // Pass 2, tip to base: articulated inertias and bias forces, projected joint by joint.
        let mut projection = [Projection { u_column: Force::default(), d: 0.0, u: 0.0 }; N];
        for i in (0..N).rev() {
            let s = self.subspace(i);
            let u_column = inertia[i].apply(&s);
            let d = s.dot(&u_column) + self.armature[i];
            // Also rejects NaN: an overflowing inertia must not pass as positive.
            if !(d > 0.0 && d.is_finite()) {
                return Err(ForwardDynamicsError::NotPositiveDefinite { joint: Some(i) });
            }
            let u = tau[i] - s.dot(&bias_force[i]);
            projection[i] = Projection { u_column, d, u };
            if i > 0 {
                let reduced = inertia[i].minus_outer(&u_column, d);
                let force = bias_force[i] + reduced.apply(&bias_acceleration[i]) + u_column * (u / d);
                inertia[i - 1] = inertia[i - 1] + reduced.to_parent(&local[i]);
                bias_force[i - 1] += local[i].force_to_parent(&force);
            }
        }
        // Pass 3, base to tip: accelerations. Gravity enters as an upward base acceleration.
        let mut acceleration = Motion { angular: Vector3::zeros(), linear: -self.gravity };
        let mut qdd = Vector::<N>::zeros();
        for i in 0..N {
            let Projection { u_column, d, u } = projection[i];
            let a = local[i].motion_to_child(&acceleration) + bias_acceleration[i];
            qdd[i] = (u - a.dot(&u_column)) / d;
            acceleration = a + self.subspace(i) * qdd[i];
        }
        Ok(qdd)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{ForwardDynamicsError, Model, Vector};
    use crate::model::Robot;

    fn planar(mass_2: f64) -> Robot {
        crate::fleet::planar([1.0, mass_2], [-0.5, 0.0], [0.01, 0.0])
    }

    #[test]
    fn matches_crba_cholesky() {
        let m = Model::<2>::new(&planar(0.7)).unwrap();
        let (q, qd, tau) = (Vector::<2>::new(0.4, -1.1), Vector::<2>::new(0.8, -0.3), Vector::<2>::new(2.0, 0.5));
        let (aba, crba) = (m.aba(&q, &qd, &tau).unwrap(), m.forward_dynamics(&q, &qd, &tau).unwrap());
        assert!((aba - crba).norm() < 1e-12 * crba.norm(), "{aba} vs {crba}");
    }

    #[test]
    fn massless_tip_is_an_error_naming_the_joint() {
        // Link 2 is massless and joint 2 has no rotor: nothing resists its acceleration.
        let m = Model::<2>::new(&planar(0.0)).unwrap();
        let (q, qd, tau) = (Vector::<2>::new(0.4, -1.1), Vector::<2>::zeros(), Vector::<2>::zeros());
        assert_eq!(m.aba(&q, &qd, &tau), Err(ForwardDynamicsError::NotPositiveDefinite { joint: Some(1) }));
        assert_eq!(m.aba(&Vector::<2>::new(f64::NAN, 0.0), &qd, &tau), Err(ForwardDynamicsError::NonFinite));
    }
}
