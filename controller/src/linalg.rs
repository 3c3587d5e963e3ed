//! Small dense kernels for the fixed sizes of one control cycle (N, M <= ~7).
//!
//! nalgebra's decompositions are written for any size, through column views of run-time length;
//! at 6 x 6 its Cholesky, triangular solves and inverse take 3-5 times longer than these plain
//! loops, which the compiler unrolls for constant sizes. Matrices here are row-major arrays
//! (`m[row][column]`); the public API converts to nalgebra types at its boundary.

// Index loops state the textbook recurrences directly; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

/// `A = L L^T` for a symmetric positive definite A, L lower triangular. The diagonal's
/// reciprocals are kept so that solves multiply instead of divide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cholesky<const N: usize> {
    l: [[f64; N]; N],
    inv_diag: [f64; N],
}

impl<const N: usize> Cholesky<N> {
    /// Factors the matrix whose element (i, j) is `a(i, j)`, reading only `j <= i`. `None` if a
    /// pivot is not positive (A is not positive definite) or NaN.
    #[inline]
    pub fn new(a: impl Fn(usize, usize) -> f64) -> Option<Self> {
        let mut l = [[0.0; N]; N];
        let mut inv_diag = [0.0; N];
        for i in 0..N {
            for j in 0..=i {
                let mut sum = a(i, j);
                for k in 0..j {
                    sum -= l[i][k] * l[j][k];
                }
                if i == j {
                    if sum.is_nan() || sum <= 0.0 {
                        return None;
                    }
                    let d = sum.sqrt();
                    l[i][i] = d;
                    inv_diag[i] = 1.0 / d;
                } else {
                    l[i][j] = sum * inv_diag[j];
                }
            }
        }
        Some(Cholesky { l, inv_diag })
    }

    /// The smallest squared pivot `L_ii^2` (the Schur complements; all within A's eigenvalue range).
    pub fn smallest_pivot(&self) -> f64 {
        self.l.iter().enumerate().map(|(i, row)| row[i] * row[i]).fold(f64::INFINITY, f64::min)
    }

    /// `B <- L^-1 B` for an N x C matrix B.
    #[inline]
    pub fn solve_lower<const C: usize>(&self, b: &mut [[f64; C]; N]) {
        for i in 0..N {
            for k in 0..i {
                let lik = self.l[i][k];
                for c in 0..C {
                    b[i][c] -= lik * b[k][c];
                }
            }
            for c in 0..C {
                b[i][c] *= self.inv_diag[i];
            }
        }
    }

    /// `x <- L^-1 x`.
    #[inline]
    pub fn solve_lower_vector(&self, x: &mut [f64; N]) {
        for i in 0..N {
            for k in 0..i {
                x[i] -= self.l[i][k] * x[k];
            }
            x[i] *= self.inv_diag[i];
        }
    }

    /// `B <- L^-T B` for an N x C matrix B.
    #[inline]
    pub fn solve_upper<const C: usize>(&self, b: &mut [[f64; C]; N]) {
        for i in (0..N).rev() {
            for k in i + 1..N {
                let lki = self.l[k][i];
                for c in 0..C {
                    b[i][c] -= lki * b[k][c];
                }
            }
            for c in 0..C {
                b[i][c] *= self.inv_diag[i];
            }
        }
    }

    /// `A^-1 = L^-T L^-1` (symmetric), through the triangular `W = L^-1`.
    #[inline]
    pub fn inverse(&self) -> [[f64; N]; N] {
        let mut w = [[0.0; N]; N];
        for i in 0..N {
            for c in 0..=i {
                let mut sum = if i == c { 1.0 } else { 0.0 };
                for k in c..i {
                    sum -= self.l[i][k] * w[k][c];
                }
                w[i][c] = sum * self.inv_diag[i];
            }
        }
        let mut inverse = [[0.0; N]; N];
        for i in 0..N {
            for j in i..N {
                let mut sum = 0.0;
                for k in j..N {
                    sum += w[k][i] * w[k][j];
                }
                inverse[i][j] = sum;
                inverse[j][i] = sum;
            }
        }
        inverse
    }
}

/// `Y^T Y` (M x M, symmetric) for an N x M matrix Y.
#[inline]
pub fn gram<const N: usize, const M: usize>(y: &[[f64; M]; N]) -> [[f64; M]; M] {
    let mut g = [[0.0; M]; M];
    for i in 0..M {
        for j in i..M {
            let mut sum = 0.0;
            for row in y {
                sum += row[i] * row[j];
            }
            g[i][j] = sum;
            g[j][i] = sum;
        }
    }
    g
}

/// `Y^T x` for an N x M matrix Y.
#[inline]
pub fn transpose_times<const N: usize, const M: usize>(y: &[[f64; M]; N], x: &[f64; N]) -> [f64; M] {
    let mut out = [0.0; M];
    for (row, xi) in y.iter().zip(x) {
        for c in 0..M {
            out[c] += row[c] * xi;
        }
    }
    out
}

/// `S x` for an M x M matrix S.
#[inline]
pub fn times<const M: usize>(s: &[[f64; M]; M], x: &[f64; M]) -> [f64; M] {
    core::array::from_fn(|i| s[i].iter().zip(x).map(|(a, b)| a * b).sum())
}

/// The 1-norm (largest absolute column sum) of a symmetric matrix, computed over rows.
#[inline]
pub fn one_norm_symmetric<const M: usize>(s: &[[f64; M]; M]) -> f64 {
    s.iter().map(|row| row.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, SMatrix};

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
        let c = Cholesky::<4>::new(|i, j| a[(i, j)]).unwrap();
        let reference = a.cholesky().unwrap();
        close(&c.l, &reference.l());
        close(&c.inverse(), &a.try_inverse().unwrap());
        let b = SMatrix::<f64, 4, 2>::new(1.0, -2.0, 0.5, 3.0, -1.5, 0.25, 2.0, 1.0);
        let mut x = array(&b);
        c.solve_lower(&mut x);
        close(&x, &reference.l().solve_lower_triangular(&b).unwrap());
        c.solve_upper(&mut x);
        close(&x, &(a.try_inverse().unwrap() * b));
        let mut v = [1.0, 2.0, 3.0, 4.0];
        c.solve_lower_vector(&mut v);
        close(&[v], &reference.l().solve_lower_triangular(&nalgebra::Vector4::new(1.0, 2.0, 3.0, 4.0)).unwrap().transpose());
        close(&gram(&array(&b)), &(b.transpose() * b));
        close(
            &[transpose_times(&array(&b), &[1.0, 2.0, 3.0, 4.0])],
            &(b.transpose() * nalgebra::Vector4::new(1.0, 2.0, 3.0, 4.0)).transpose(),
        );
        close(&[times(&array(&a), &[1.0, 2.0, 3.0, 4.0])], &(a * nalgebra::Vector4::new(1.0, 2.0, 3.0, 4.0)).transpose());
        assert_eq!(one_norm_symmetric(&array(&a)), a.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max));
        assert_eq!(c.smallest_pivot(), (0..4).map(|i| reference.l()[(i, i)].powi(2)).fold(f64::INFINITY, f64::min));
    }

    #[test]
    fn reads_only_the_lower_triangle_and_rejects_indefinite() {
        let a = spd();
        let c = Cholesky::<4>::new(|i, j| if j <= i { a[(i, j)] } else { f64::NAN }).unwrap();
        close(&c.inverse(), &a.try_inverse().unwrap());
        assert!(Cholesky::<2>::new(|i, j| [[1.0, 2.0], [2.0, 1.0]][i][j]).is_none());
        assert!(Cholesky::<2>::new(|_, _| f64::NAN).is_none());
        assert!(Cholesky::<2>::new(|_, _| 0.0).is_none());
    }
}
