//! Small dense kernels for the fixed sizes of one control cycle (N, M <= ~7).
//!
//! nalgebra's decompositions are written for any size, through column views of run-time length;
//! at 6 x 6 its Cholesky, triangular solves and inverse take 3-5 times longer than these plain
//! loops, which the compiler unrolls for constant sizes. Matrices here are row-major arrays
//! (`m[row][column]`); the public API converts to nalgebra types at its boundary.
//!
//! The factorization is `L D L^T` (L unit lower triangular, D diagonal), not `L L^T`: the same
//! pivots (`D_ii` is Cholesky's `L_ii^2`) without a square root per pivot. A pivot's square root
//! and reciprocal are on the critical path of the factorization, column after column; without
//! the root a 6 x 6 factorization's dependency chain is about half as long.

// Index loops state the textbook recurrences directly; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

/// `A = L D L^T` for a symmetric positive definite A, L unit lower triangular (its diagonal is
/// not stored: `l[i][i]` is 0), D diagonal and positive. The pivots' reciprocals are kept so that
/// solves multiply instead of divide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt<const N: usize> {
    l: [[f64; N]; N],
    d: [f64; N],
    inv_d: [f64; N],
}

impl<const N: usize> Ldlt<N> {
    /// Factors the matrix whose element (i, j) is `a(i, j)`, reading only `j <= i`. `None` if a
    /// pivot is not positive (A is not positive definite) or NaN.
    #[inline]
    pub fn new(a: impl Fn(usize, usize) -> f64) -> Option<Self> {
        let mut l = [[0.0; N]; N];
        // w[i][k] = L_ik D_k, the row before its scaling by 1 / D_k.
        let mut w = [[0.0; N]; N];
        let mut d = [0.0; N];
        let mut inv_d = [0.0; N];
        for i in 0..N {
            for j in 0..i {
                let mut sum = a(i, j);
                for k in 0..j {
                    sum -= w[i][k] * l[j][k];
                }
                w[i][j] = sum;
                l[i][j] = sum * inv_d[j];
            }
            let mut pivot = a(i, i);
            for k in 0..i {
                pivot -= w[i][k] * l[i][k];
            }
            if pivot.is_nan() || pivot <= 0.0 {
                return None;
            }
            d[i] = pivot;
            inv_d[i] = 1.0 / pivot;
        }
        Some(Ldlt { l, d, inv_d })
    }

    /// The smallest pivot `D_ii` (the Schur complements; all within A's eigenvalue range).
    pub fn smallest_pivot(&self) -> f64 {
        self.d.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// `B <- L^-1 B` for an N x C matrix B (L unit lower triangular).
    #[inline]
    pub fn solve_lower<const C: usize>(&self, b: &mut [[f64; C]; N]) {
        for i in 1..N {
            for k in 0..i {
                let lik = self.l[i][k];
                for c in 0..C {
                    b[i][c] -= lik * b[k][c];
                }
            }
        }
    }

    /// `x <- L^-1 x`.
    #[inline]
    pub fn solve_lower_vector(&self, x: &mut [f64; N]) {
        for i in 1..N {
            for k in 0..i {
                x[i] -= self.l[i][k] * x[k];
            }
        }
    }

    /// `B <- L^-T D^-1 B` for an N x C matrix B: with `B = L^-1 X` on entry, `A^-1 X` on exit.
    #[inline]
    pub fn solve_diagonal_upper<const C: usize>(&self, b: &mut [[f64; C]; N]) {
        for i in 0..N {
            for c in 0..C {
                b[i][c] *= self.inv_d[i];
            }
        }
        for i in (0..N).rev() {
            for k in i + 1..N {
                let lki = self.l[k][i];
                for c in 0..C {
                    b[i][c] -= lki * b[k][c];
                }
            }
        }
    }

    /// `Y^T D^-1 Y` (C x C, symmetric) for an N x C matrix Y: with `Y = L^-1 X`, `X^T A^-1 X`.
    #[inline]
    pub fn gram<const C: usize>(&self, y: &[[f64; C]; N]) -> [[f64; C]; C] {
        let mut g = [[0.0; C]; C];
        for k in 0..N {
            let scaled: [f64; C] = core::array::from_fn(|c| y[k][c] * self.inv_d[k]);
            for i in 0..C {
                for j in 0..C {
                    g[i][j] += scaled[i] * y[k][j];
                }
            }
        }
        // Exactly symmetric: the upper triangle mirrors the lower.
        for i in 0..C {
            for j in i + 1..C {
                g[i][j] = g[j][i];
            }
        }
        g
    }

    /// `Y^T D^-1 z` for an N x C matrix Y and an N-vector z: with `Y = L^-1 X`, `z = L^-1 x`,
    /// `X^T A^-1 x`.
    #[inline]
    pub fn transpose_times<const C: usize>(&self, y: &[[f64; C]; N], z: &[f64; N]) -> [f64; C] {
        let mut out = [0.0; C];
        for k in 0..N {
            let zk = z[k] * self.inv_d[k];
            for c in 0..C {
                out[c] += y[k][c] * zk;
            }
        }
        out
    }

    /// `A^-1 = L^-T D^-1 L^-1` (symmetric), through the unit lower triangular `W = L^-1`.
    #[inline]
    pub fn inverse(&self) -> [[f64; N]; N] {
        let mut w = [[0.0; N]; N];
        for i in 0..N {
            w[i][i] = 1.0;
            for c in 0..i {
                let mut sum = -self.l[i][c];
                for k in c + 1..i {
                    sum -= self.l[i][k] * w[k][c];
                }
                w[i][c] = sum;
            }
        }
        self.gram(&w)
    }
}

/// `S x` for a symmetric M x M matrix S, as a sum of S's rows (its columns) scaled by x: whole
/// rows at a time, which vectorizes, where dot products of rows would not.
#[inline]
pub fn symmetric_times<const M: usize>(s: &[[f64; M]; M], x: &[f64; M]) -> [f64; M] {
    let mut out = [0.0; M];
    for j in 0..M {
        for i in 0..M {
            out[i] += s[j][i] * x[j];
        }
    }
    out
}

/// The 1-norm (largest absolute column sum) of a symmetric matrix, computed over rows.
#[inline]
pub fn one_norm_symmetric<const M: usize>(s: &[[f64; M]; M]) -> f64 {
    let mut sums = [0.0; M];
    for i in 0..M {
        for j in 0..M {
            sums[j] += s[i][j].abs();
        }
    }
    let mut largest = 0.0;
    for sum in sums {
        largest = f64::max(largest, sum);
    }
    largest
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, SMatrix, Vector4};

    fn spd() -> Matrix4<f64> {
        let m = Matrix4::new(2.0, 0.3, -0.1, 0.5, 0.1, 1.5, 0.2, -0.3, 0.0, 0.4, 1.0, 0.2, 0.3, -0.2, 0.1, 0.8);
        m * m.transpose() + Matrix4::identity() * 0.1
    }

    fn array<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> [[f64; C]; R] {
        core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
    }

    fn close<const R: usize, const C: usize>(a: &[[f64; C]; R], b: &SMatrix<f64, R, C>) {
        for i in 0..R {
            for j in 0..C {
                assert!((a[i][j] - b[(i, j)]).abs() <= 1e-12 * b.abs().max(), "({i}, {j}): {} vs {}", a[i][j], b[(i, j)]);
            }
        }
    }

    #[test]
    fn kernels_match_nalgebra() {
        let a = spd();
        let f = Ldlt::<4>::new(|i, j| a[(i, j)]).unwrap();
        // L is the Cholesky factor with its columns divided by their diagonal, D that diagonal
        // squared; the unit diagonal is not stored.
        let chol = a.cholesky().unwrap().l();
        let unit = SMatrix::<f64, 4, 4>::from_fn(|i, j| chol[(i, j)] / chol[(j, j)]);
        close(&f.l, &(unit - Matrix4::identity()));
        let reconstructed = SMatrix::<f64, 4, 4>::from_fn(|i, j| (0..4).map(|k| (unit[(i, k)] * f.d[k]) * unit[(j, k)]).sum());
        assert!((reconstructed - a).norm() <= 1e-14 * a.norm());
        for i in 0..4 {
            assert!((f.d[i] - chol[(i, i)].powi(2)).abs() <= 1e-12 * f.d[i], "pivot {i}");
            assert!((f.d[i] * f.inv_d[i] - 1.0).abs() <= 1e-15);
        }
        let a_inv = a.try_inverse().unwrap();
        close(&f.inverse(), &a_inv);
        let x = SMatrix::<f64, 4, 2>::new(1.0, -2.0, 0.5, 3.0, -1.5, 0.25, 2.0, 1.0);
        let mut y = array(&x);
        f.solve_lower(&mut y);
        close(&y, &unit.solve_lower_triangular(&x).unwrap());
        close(&f.gram(&y), &(x.transpose() * a_inv * x));
        let v = Vector4::new(1.0, 2.0, 3.0, 4.0);
        let mut z = [1.0, 2.0, 3.0, 4.0];
        f.solve_lower_vector(&mut z);
        close(&[f.transpose_times(&y, &z)], &(x.transpose() * a_inv * v).transpose());
        f.solve_diagonal_upper(&mut y);
        close(&y, &(a_inv * x));
        close(&[symmetric_times(&array(&a), &[1.0, 2.0, 3.0, 4.0])], &(a * v).transpose());
        assert_eq!(one_norm_symmetric(&array(&a)), a.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max));
        assert_eq!(f.smallest_pivot(), f.d.iter().copied().fold(f64::INFINITY, f64::min));
    }

    #[test]
    fn reads_only_the_lower_triangle_and_rejects_indefinite() {
        let a = spd();
        let f = Ldlt::<4>::new(|i, j| if j <= i { a[(i, j)] } else { f64::NAN }).unwrap();
        close(&f.inverse(), &a.try_inverse().unwrap());
        assert!(Ldlt::<2>::new(|i, j| [[1.0, 2.0], [2.0, 1.0]][i][j]).is_none());
        assert!(Ldlt::<2>::new(|_, _| f64::NAN).is_none());
        assert!(Ldlt::<2>::new(|_, _| 0.0).is_none());
        assert!(Ldlt::<3>::new(|i, j| [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, f64::NAN]][i][j]).is_none());
    }
}
