//! Composite-rigid-body algorithm: the joint-space inertia matrix A(q).

use super::spatial::{PluckerExt, RigidInertia};
use super::{Matrix, Model, Vector};

impl<const N: usize> Model<N> {
    /// The joint-space inertia matrix A(q), rotor inertia included.
    pub fn mass_matrix(&self, q: &Vector<N>) -> Matrix<N> {
        let local = self.joint_transforms(q);
        let mut composite: [RigidInertia; N] = self.inertia;
        for i in (1..N).rev() {
            let up = composite[i].to_parent(&local[i]);
            composite[i - 1] = composite[i - 1] + up;
        }
        let mut a = Matrix::<N>::zeros();
        for i in 0..N {
            let mut f = composite[i].apply(&self.subspace(i));
            a[(i, i)] = self.subspace(i).dot(&f) + self.armature[i];
            for j in (0..i).rev() {
                f = local[j + 1].force_to_parent(&f);
                let aij = self.subspace(j).dot(&f);
                a[(i, j)] = aij;
                a[(j, i)] = aij;
            }
        }
        a
    }
}
