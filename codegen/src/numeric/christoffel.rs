//! The Armstrong-Khatib-Burdick matrices: `b = B(q) [qd qd] + C(q) [qd^2]` (paper eq. 15).
//!
//! `C[i][j] = G_ijj` is b at `qd = e_j`; `B[i][pair(j,k)] = 2 G_ijk` is what b at
//! `qd = e_j + e_k` has beyond the two centrifugal columns.

use super::{Matrix, Model, Vector};

/// The Coriolis matrix B, n x n(n-1)/2, stored by joint pair: `get(i, j, k)` for `j < k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coriolis<const N: usize> {
    /// `by_pair[i][j][k]` for `j < k`; entries with `j >= k` are zero.
    pub by_pair: [[[f64; N]; N]; N],
}

impl<const N: usize> Coriolis<N> {
    /// Number of columns of B: n(n-1)/2.
    pub const COLUMNS: usize = N * (N - 1) / 2;

    pub fn get(&self, i: usize, j: usize, k: usize) -> f64 {
        self.by_pair[i][j][k]
    }

    /// Row i in the order of eq. (16): (1,2), (1,3), ..., (1,n), (2,3), ..., (n-1,n).
    pub fn row(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        pairs::<N>().map(move |(j, k)| self.by_pair[i][j][k])
    }

    /// `B [qd qd]`.
    pub fn apply(&self, qd: &Vector<N>) -> Vector<N> {
        Vector::<N>::from_fn(|i, _| pairs::<N>().map(|(j, k)| self.by_pair[i][j][k] * qd[j] * qd[k]).sum())
    }
}

/// Joint pairs j < k in the order of eq. (16).
pub fn pairs<const N: usize>() -> impl Iterator<Item = (usize, usize)> {
    pairs_dyn(N)
}

/// [`pairs`] for a joint count known at run time.
pub fn pairs_dyn(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(move |j| (j + 1..n).map(move |k| (j, k)))
}

fn unit<const N: usize>(j: usize) -> Vector<N> {
    let mut e = Vector::<N>::zeros();
    e[j] = 1.0;
    e
}

impl<const N: usize> Model<N> {
    /// The centrifugal matrix C(q), n x n.
    pub fn centrifugal_matrix(&self, q: &Vector<N>) -> Matrix<N> {
        let mut c = Matrix::<N>::zeros();
        for j in 0..N {
            c.set_column(j, &self.bias(q, &unit::<N>(j)));
        }
        c
    }

    /// The Coriolis matrix B(q), n x n(n-1)/2.
    pub fn coriolis_matrix(&self, q: &Vector<N>) -> Coriolis<N> {
        let c = self.centrifugal_matrix(q);
        let mut out = Coriolis { by_pair: [[[0.0; N]; N]; N] };
        for (j, k) in pairs::<N>() {
            let both = self.bias(q, &(unit::<N>(j) + unit::<N>(k)));
            for i in 0..N {
                out.by_pair[i][j][k] = both[i] - c[(i, j)] - c[(i, k)];
            }
        }
        out
    }
}
