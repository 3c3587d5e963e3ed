//! Kinetic and potential energy, for the energy-balance checks.

use super::{Model, Vector};

impl<const N: usize> Model<N> {
    /// `T = 1/2 qd^T A qd` (rotor inertia included).
    pub fn kinetic_energy(&self, q: &Vector<N>, qd: &Vector<N>) -> f64 {
        0.5 * qd.dot(&(self.mass_matrix(q) * qd))
    }

    /// `V = -sum_i m_i g . c_i` with the centres of mass in the base frame.
    pub fn potential_energy(&self, q: &Vector<N>) -> f64 {
        self.joint_frames(q).iter().zip(&self.inertia).map(|(f, i)| -self.gravity.dot(&(f.rotation * i.h + f.translation * i.mass))).sum()
    }
}
