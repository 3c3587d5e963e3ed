//! Which rows of the 6-D end-effector task a controller commands.
//!
//! The full task (position and orientation) does not exist at a singular configuration such as
//! the JS-10's `q = 0` (a wrist singularity); a reduced task (e.g. position only) can still be
//! controlled there. A selection of `M` rows turns the 6 x n Jacobian and `Jdot qd` into the
//! M x n task Jacobian and its drift.

use crate::model::CycleState;
use nalgebra::{SMatrix, SVector};

/// `M` distinct rows of the 6-D task `(v_x, v_y, v_z, w_x, w_y, w_z)`, in increasing order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskRows<const M: usize>([usize; M]);

impl<const M: usize> TaskRows<M> {
    /// The selection `rows`, or `None` unless every row is below 6 and the rows increase
    /// strictly (so none repeats: a repeated row would make `J A^-1 J^T` singular by itself).
    pub const fn new(rows: [usize; M]) -> Option<Self> {
        let mut i = 0;
        while i < M {
            if rows[i] >= 6 || (i > 0 && rows[i] <= rows[i - 1]) {
                return None;
            }
            i += 1;
        }
        Some(TaskRows(rows))
    }

    pub const fn rows(&self) -> &[usize; M] {
        &self.0
    }

    /// The task Jacobian (the selected rows of J) and its `Jdot qd`.
    pub fn select<const N: usize>(&self, state: &CycleState<N>) -> (SMatrix<f64, M, N>, SVector<f64, M>) {
        let j = SMatrix::from_fn(|r, c| state.jacobian[(self.0[r], c)]);
        let jdot_qdot = SVector::from_fn(|r, _| state.jdot_qdot[self.0[r]]);
        (j, jdot_qdot)
    }
}

impl TaskRows<6> {
    /// Position and orientation.
    pub const FULL: Self = TaskRows([0, 1, 2, 3, 4, 5]);
}

impl TaskRows<3> {
    /// Position only: regular at the wrist singularities of a spherical wrist.
    pub const POSITION: Self = TaskRows([0, 1, 2]);
    /// Orientation only.
    pub const ORIENTATION: Self = TaskRows([3, 4, 5]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_out_of_range_repeated_and_unordered_rows() {
        assert!(TaskRows::new([0, 1, 2]).is_some());
        assert!(TaskRows::new([0, 6]).is_none());
        assert!(TaskRows::new([2, 2]).is_none());
        assert!(TaskRows::new([3, 1]).is_none());
        assert_eq!(TaskRows::new([0, 1, 2, 3, 4, 5]), Some(TaskRows::FULL));
    }

    #[test]
    fn selects_rows_of_jacobian_and_drift() {
        let mut state = CycleState::<2>::from_arrays(
            &[[1.0, 0.0], [0.0, 1.0]],
            &[0.0; 2],
            &[0.0; 2],
            &[0.0; 3],
            &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            &[[0.0; 2]; 6],
            &[0.0; 6],
        );
        for r in 0..6 {
            state.jacobian[(r, 0)] = r as f64;
            state.jacobian[(r, 1)] = 10.0 * r as f64;
            state.jdot_qdot[r] = 100.0 * r as f64;
        }
        let (j, jdq) = TaskRows::new([1, 5]).unwrap().select(&state);
        assert_eq!(j, SMatrix::<f64, 2, 2>::new(1.0, 10.0, 5.0, 50.0));
        assert_eq!(jdq, SVector::<f64, 2>::new(100.0, 500.0));
    }
}
