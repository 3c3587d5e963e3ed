//! Forward dynamics and the inverse mass matrix by an LDL^T factorization of A on the graph.
//!
//! A(q) is symmetric positive definite, so `A = L D L^T` (L unit lower triangular, D diagonal)
//! exists without pivoting and without square roots. Executed on the graph, the factorization
//! keeps A's structural zeros (a decoupled prismatic joint, a constant row) out of L, and its
//! only divisions are the reciprocals `1/D_i`, each computed once and then multiplied. Which end
//! of the chain pivots first changes how many structural zeros survive, so both are tried.

use crate::graph::{Graph, Id, Input};

/// `A = L D L^T` as graph nodes.
#[derive(Clone, Debug)]
pub struct Ldlt {
    /// `l[i][j]` for `j < i`; the diagonal is one and the upper triangle zero (not stored).
    pub l: Vec<Vec<Id>>,
    /// The reciprocals `1/D_i` of the pivots.
    pub d_inv: Vec<Id>,
}

impl Ldlt {
    /// Factors the symmetric `a` (only its lower triangle is read), row by row.
    ///
    /// `e[i][j] = L_ij D_j` is kept, so that each term `L_ik D_k L_jk` of the updates costs one
    /// multiplication.
    pub fn factor(g: &mut Graph, a: &[Vec<Id>]) -> Ldlt {
        let n = a.len();
        let (zero, one) = (g.zero(), g.one());
        let mut l = vec![vec![zero; n]; n];
        let mut e = vec![vec![zero; n]; n];
        let mut d_inv = Vec::with_capacity(n);
        for j in 0..n {
            let d = minus_dot(g, a[j][j], &e[j][..j], &l[j][..j]);
            let r = g.div(one, d);
            d_inv.push(r);
            for i in j + 1..n {
                e[i][j] = minus_dot(g, a[i][j], &e[i][..j], &l[j][..j]);
                l[i][j] = g.mul(e[i][j], r);
            }
        }
        Ldlt { l, d_inv }
    }

    /// `x = A^-1 r`: `L y = r` forward, `z = D^-1 y`, `L^T x = z` backward.
    pub fn solve(&self, g: &mut Graph, r: &[Id]) -> Vec<Id> {
        let n = r.len();
        let mut y = Vec::with_capacity(n);
        for (i, &ri) in r.iter().enumerate() {
            let yi = minus_dot(g, ri, &self.l[i][..i], &y);
            y.push(yi);
        }
        let mut x: Vec<Id> = y.iter().zip(&self.d_inv).map(|(&yi, &ri)| g.mul(yi, ri)).collect();
        for i in (0..n).rev() {
            let column: Vec<Id> = (i + 1..n).map(|k| self.l[k][i]).collect();
            x[i] = minus_dot(g, x[i], &column, &x[i + 1..]);
        }
        x
    }

    /// `S = A^-1`, n x n (`[i][j]` and `[j][i]` the same node), by Takahashi's recurrence: from
    /// `L^T S = D^-1 L^-1`, for `j <= i`, `S_ji = [i = j] / D_j - sum_{k > j} L_kj S_ki`, from the
    /// last row up. It needs no `L^-1`, and each entry is one short dot product.
    pub fn inverse(&self, g: &mut Graph) -> Vec<Vec<Id>> {
        let n = self.d_inv.len();
        let zero = g.zero();
        let mut s = vec![vec![zero; n]; n];
        for j in (0..n).rev() {
            let column: Vec<Id> = (j + 1..n).map(|k| self.l[k][j]).collect();
            // Off-diagonal entries first: the diagonal one reads them (S_kj = S_jk).
            for i in (j..n).rev() {
                let start = if i == j { self.d_inv[j] } else { zero };
                let row: Vec<Id> = (j + 1..n).map(|k| s[k][i]).collect();
                s[j][i] = minus_dot(g, start, &column, &row);
                s[i][j] = s[j][i];
            }
        }
        s
    }
}

/// `start - sum_k a[k] b[k]`, zeros dropped.
fn minus_dot(g: &mut Graph, start: Id, a: &[Id], b: &[Id]) -> Id {
    let mut acc = start;
    for (&x, &y) in a.iter().zip(b) {
        let p = g.mul(x, y);
        acc = g.sub(acc, p);
    }
    acc
}

/// Forward dynamics on the graph: `qdd = A^-1 (tau - h)` with `tau` as `Input::Tau` nodes and
/// `h = b + g` the nonlinear effects, and `A^-1` (n x n), each from a factorization of
/// `mass_matrix`.
///
/// The pivots run in both orders, base to tip and tip to base (`A = L^T D L`, Featherstone's
/// order for kinematic trees), and each output takes the one with fewer run-time operations:
/// tip first is as short or shorter on every table of the repository (the PUMA 560's qdd: 718
/// against 739), but nothing guarantees that for every robot.
pub fn forward_dynamics(g: &mut Graph, mass_matrix: &[Vec<Id>], nonlinear_effects: &[Id]) -> (Vec<Id>, Vec<Vec<Id>>) {
    let n = nonlinear_effects.len();
    let rhs: Vec<Id> = (0..n)
        .map(|i| {
            let tau = g.input(Input::Tau(i));
            g.sub(tau, nonlinear_effects[i])
        })
        .collect();
    let base_first: Vec<usize> = (0..n).collect();
    let tip_first: Vec<usize> = (0..n).rev().collect();
    let (qdd_a, inverse_a) = in_order(g, mass_matrix, &rhs, &base_first);
    let (qdd_b, inverse_b) = in_order(g, mass_matrix, &rhs, &tip_first);
    let cost = super::runtime_operations;
    let flat = |m: &[Vec<Id>]| m.iter().flatten().copied().collect::<Vec<Id>>();
    let qdd = if cost(g, &qdd_b) <= cost(g, &qdd_a) { qdd_b } else { qdd_a };
    let inverse = if cost(g, &flat(&inverse_b)) <= cost(g, &flat(&inverse_a)) { inverse_b } else { inverse_a };
    (qdd, inverse)
}

/// `A^-1 r` and `A^-1` from the factorization of `A` with its rows and columns taken in `order`
/// (`P A P^T`), returned in the joints' order.
fn in_order(g: &mut Graph, a: &[Vec<Id>], r: &[Id], order: &[usize]) -> (Vec<Id>, Vec<Vec<Id>>) {
    let permuted: Vec<Vec<Id>> = order.iter().map(|&i| order.iter().map(|&j| a[i][j]).collect()).collect();
    let ldlt = Ldlt::factor(g, &permuted);
    let r: Vec<Id> = order.iter().map(|&i| r[i]).collect();
    let (x, s) = (ldlt.solve(g, &r), ldlt.inverse(g));
    let zero = g.zero();
    let (mut qdd, mut inverse) = (vec![zero; order.len()], vec![vec![zero; order.len()]; order.len()]);
    for (k, &i) in order.iter().enumerate() {
        qdd[i] = x[k];
        for (l, &j) in order.iter().enumerate() {
            inverse[i][j] = s[k][l];
        }
    }
    (qdd, inverse)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 x 3 matrix with a structural zero: its inverse and a solve are exact, and the zero
    /// costs nothing.
    #[test]
    fn factor_solve_and_invert() {
        let mut g = Graph::new();
        let x = g.input(Input::Q(0));
        let (two, one, zero, four) = (g.lit(2.0), g.one(), g.zero(), g.lit(4.0));
        let a = vec![vec![four, one, zero], vec![one, x, one], vec![zero, one, two]];
        let f = Ldlt::factor(&mut g, &a);
        assert!(g.is_zero(f.l[2][0]), "A's zero stays out of L");
        let r: Vec<Id> = [1.0, -2.0, 3.0].iter().map(|&v| g.lit(v)).collect();
        let solution = f.solve(&mut g, &r);
        let inverse: Vec<Id> = f.inverse(&mut g).into_iter().flatten().collect();
        let value = |_| 5.0;
        let (sol, inv) = (g.eval(&solution, &value), g.eval(&inverse, &value));
        let a = nalgebra::Matrix3::new(4.0, 1.0, 0.0, 1.0, 5.0, 1.0, 0.0, 1.0, 2.0);
        let expected = a.try_inverse().unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert!((inv[3 * i + j] - expected[(i, j)]).abs() < 1e-15, "{inv:?}");
            }
        }
        let x = a.lu().solve(&nalgebra::Vector3::new(1.0, -2.0, 3.0)).unwrap();
        assert!((nalgebra::Vector3::from_column_slice(&sol) - x).norm() < 1e-14, "{sol:?}");
        assert_eq!(g.count(&solution).divisions, 2, "one reciprocal per pivot (1/4 is a literal)");
    }
}
