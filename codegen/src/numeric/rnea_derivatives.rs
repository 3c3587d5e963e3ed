//! Exact partial derivatives of inverse dynamics, `dtau/dq` and `dtau/dqd` (`dtau/dqdd` is A).
//!
//! The RNEA differentiated step by step (forward-mode differentiation written out): each
//! direction `q_k` or `qd_k` enters the recursion at body k only, because only `X_k` depends on
//! `q_k` (`d(X_k m)/dq_k = (X_k m) x S_k`, `d(X_k^T f)/dq_k = X_k^T (S_k x* f)`, Featherstone
//! 2008, eq. 3.33) and only body k's joint velocity on `qd_k`. So the tangents of bodies before k
//! are zero, and a column costs about one RNEA: both matrices together about 2N RNEAs, O(N^2).

use super::spatial::{Force, Motion, PluckerExt};
use super::{Matrix, Model, Vector};
use crate::model::Transform;
use nalgebra::Vector3;

/// What the RNEA leaves at each body, in the body's joint frame: the values the tangents are
/// taken at.
struct Pass<const N: usize> {
    local: [Transform; N],
    velocity: [Motion; N],
    /// The parent's acceleration in this body's frame, `X_i a_(i-1)` (base: gravity's).
    parent_acceleration: [Motion; N],
    /// `I_i v_i`.
    momentum: [Force; N],
    /// The wrench joint i transmits: body i's and its descendants' `I a + v x* I v`.
    transmitted: [Force; N],
}

/// The tangent of body k's velocity and acceleration in one direction, where it enters.
struct Seed {
    body: usize,
    velocity: Motion,
    acceleration: Motion,
    /// What the direction adds to the wrench passed from body k to its parent.
    to_parent: Force,
}

impl<const N: usize> Model<N> {
    /// The partial derivatives `(dtau/dq, dtau/dqd)` of inverse dynamics
    /// `tau = A(q) qdd + b(q, qd) + g(q)` (rotor armature included), each N x N with
    /// `[(i, k)] = dtau_i / dx_k`. The third, `dtau/dqdd`, is [`Model::mass_matrix`].
    ///
    /// Exact up to round-off: the recursion differentiated analytically, not finite differences.
    ///
    /// ```
    /// # use codegen::model::Robot;
    /// # use codegen::numeric::{Model, Vector};
    /// # let table = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
    /// let model = Model::<2>::new(&Robot::from_path(table)?.robot)?;
    /// let (q, qd, qdd) = (Vector::<2>::new(0.3, -0.5), Vector::<2>::new(1.0, 2.0), Vector::<2>::new(0.5, -1.0));
    /// let (dtau_dq, dtau_dqd) = model.rnea_derivatives(&q, &qd, &qdd);
    /// // b is quadratic in qd, so (dtau/dqd) qd = 2 b.
    /// assert!((dtau_dqd * qd - 2.0 * model.bias(&q, &qd)).norm() < 1e-12);
    /// // A step in q1 changes the torques by dtau/dq1 to first order.
    /// let step = Vector::<2>::new(1e-7, 0.0);
    /// let change = model.rnea(&(q + step), &qd, &qdd) - model.rnea(&q, &qd, &qdd);
    /// assert!((change - dtau_dq * step).norm() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn rnea_derivatives(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> (Matrix<N>, Matrix<N>) {
        let pass = self.newton_euler_pass(q, qd, qdd);
        let mut dtau_dq = Matrix::<N>::zeros();
        let mut dtau_dqd = Matrix::<N>::zeros();
        for k in 0..N {
            dtau_dq.set_column(k, &self.tangent_torques(&pass, qd, &self.position_seed(&pass, qd, k)));
            dtau_dqd.set_column(k, &self.tangent_torques(&pass, qd, &self.velocity_seed(&pass, k)));
        }
        (dtau_dq, dtau_dqd)
    }

    /// The RNEA's forward and backward passes, keeping what the tangents need.
    fn newton_euler_pass(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Pass<N> {
        let local = self.joint_transforms(q);
        let mut pass = Pass {
            local,
            velocity: [Motion::ZERO; N],
            parent_acceleration: [Motion::ZERO; N],
            momentum: [Force::default(); N],
            transmitted: [Force::default(); N],
        };
        // Gravity enters as an upward acceleration of the base, as in the RNEA.
        let (mut v, mut a) = (Motion::ZERO, Motion { angular: Vector3::zeros(), linear: -self.gravity });
        for i in 0..N {
            let s = self.subspace(i);
            let vj = s * qd[i];
            v = local[i].motion_to_child(&v) + vj;
            pass.parent_acceleration[i] = local[i].motion_to_child(&a);
            a = pass.parent_acceleration[i] + s * qdd[i] + v.cross_motion(&vj);
            pass.velocity[i] = v;
            pass.momentum[i] = self.inertia[i].apply(&v);
            pass.transmitted[i] = self.inertia[i].apply(&a) + v.cross_force(&pass.momentum[i]);
        }
        for i in (1..N).rev() {
            let up = local[i].force_to_parent(&pass.transmitted[i]);
            pass.transmitted[i - 1] += up;
        }
        pass
    }

    /// Direction `q_k`: `X_k` turns, so body k's velocity and acceleration gain
    /// `(X_k v_(k-1)) x S_k` and `(X_k a_(k-1)) x S_k` (plus the velocity product's change), and
    /// the wrench it passes up gains `X_k^T (S_k x* F_k)`.
    fn position_seed(&self, pass: &Pass<N>, qd: &Vector<N>, k: usize) -> Seed {
        let s = self.subspace(k);
        let vj = s * qd[k];
        // X_k v_(k-1) = v_k - S qd_k, and S x S = 0, so its tangent is v_k x S.
        let velocity = pass.velocity[k].cross_motion(&s);
        let acceleration = pass.parent_acceleration[k].cross_motion(&s) + velocity.cross_motion(&vj);
        let to_parent = pass.local[k].force_to_parent(&s.cross_force(&pass.transmitted[k]));
        Seed { body: k, velocity, acceleration, to_parent }
    }

    /// Direction `qd_k`: body k's velocity gains `S_k`, its velocity product `v_k x S_k qd_k`
    /// gains `v_k x S_k`.
    fn velocity_seed(&self, pass: &Pass<N>, k: usize) -> Seed {
        let s = self.subspace(k);
        Seed { body: k, velocity: s, acceleration: pass.velocity[k].cross_motion(&s), to_parent: Force::default() }
    }

    /// The torques' tangent in one direction: the seed carried to the tip (forward), the body
    /// wrenches' tangents summed back to the base and projected on the joint axes.
    fn tangent_torques(&self, pass: &Pass<N>, qd: &Vector<N>, seed: &Seed) -> Vector<N> {
        let mut body_force = [Force::default(); N];
        let (mut dv, mut da) = (seed.velocity, seed.acceleration);
        for i in seed.body..N {
            if i > seed.body {
                dv = pass.local[i].motion_to_child(&dv);
                da = pass.local[i].motion_to_child(&da) + dv.cross_motion(&(self.subspace(i) * qd[i]));
            }
            let inertia = &self.inertia[i];
            body_force[i] = inertia.apply(&da) + dv.cross_force(&pass.momentum[i]) + pass.velocity[i].cross_force(&inertia.apply(&dv));
        }
        let mut dtau = Vector::<N>::zeros();
        let mut carried = Force::default();
        for i in (0..N).rev() {
            let transmitted = body_force[i] + carried;
            dtau[i] = self.subspace(i).dot(&transmitted);
            carried = pass.local[i].force_to_parent(&transmitted);
            if i == seed.body {
                carried += seed.to_parent;
            }
        }
        dtau
    }
}
