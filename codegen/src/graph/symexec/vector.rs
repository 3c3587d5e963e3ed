//! 3-D vector algebra on graph nodes: every constructor folds, so a literal zero or one entry
//! costs nothing, and sums keep negations where a later operation absorbs them.

use super::chain::Trig;
use super::{M3, V3};
use crate::graph::{Graph, Id, Node};

/// Sums that keep a negation outermost, where a later sum or product absorbs it for free:
/// `(-x) - b` becomes `-(x + b)` and `(-x) + (-y)` becomes `-(x + y)` (the graph itself turns
/// `a + (-b)` into `a - b` and pulls negations out of products).
pub(super) trait Signed {
    fn plus(&mut self, a: Id, b: Id) -> Id;
    fn minus(&mut self, a: Id, b: Id) -> Id;
    fn dot3(&mut self, a: &[Id], b: &[Id]) -> Id;
}

impl Signed for Graph {
    fn plus(&mut self, a: Id, b: Id) -> Id {
        if let (Node::Neg(x), Node::Neg(y)) = (self.node(a), self.node(b)) {
            let s = self.plus(x, y);
            return self.neg(s);
        }
        self.add(a, b)
    }
    fn minus(&mut self, a: Id, b: Id) -> Id {
        if let (Node::Neg(x), false) = (self.node(a), matches!(self.node(b), Node::Neg(_))) {
            let s = self.plus(x, b);
            return self.neg(s);
        }
        self.sub(a, b)
    }
    fn dot3(&mut self, a: &[Id], b: &[Id]) -> Id {
        let mut acc = self.zero();
        for (&x, &y) in a.iter().zip(b) {
            let p = self.mul(x, y);
            acc = self.plus(acc, p);
        }
        acc
    }
}

/// 3-D vector and matrix operations on graph nodes; every constructor folds, so a literal zero
/// or one entry costs nothing.
pub(super) trait VecOps {
    fn add3(&mut self, a: V3, b: V3) -> V3;
    fn sub3(&mut self, a: V3, b: V3) -> V3;
    fn scale3(&mut self, s: Id, a: V3) -> V3;
    fn cross(&mut self, a: V3, b: V3) -> V3;
    /// `m v`.
    fn mat_vec(&mut self, m: &M3, v: V3) -> V3;
    /// `m^T v`.
    fn mat_t_vec(&mut self, m: &M3, v: V3) -> V3;
    /// `a b`.
    fn mat_mul(&mut self, a: &M3, b: &M3) -> M3;
    /// `Rz(q) v`.
    fn rz(&mut self, t: Trig, v: V3) -> V3;
    /// `Rz(q)^T v`.
    fn rz_t(&mut self, t: Trig, v: V3) -> V3;
}

impl VecOps for Graph {
    fn add3(&mut self, a: V3, b: V3) -> V3 {
        std::array::from_fn(|k| self.plus(a[k], b[k]))
    }
    fn sub3(&mut self, a: V3, b: V3) -> V3 {
        std::array::from_fn(|k| self.minus(a[k], b[k]))
    }
    fn scale3(&mut self, s: Id, a: V3) -> V3 {
        std::array::from_fn(|k| self.mul(s, a[k]))
    }
    fn cross(&mut self, a: V3, b: V3) -> V3 {
        std::array::from_fn(|k| {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let x = self.mul(a[i], b[j]);
            let y = self.mul(a[j], b[i]);
            self.minus(x, y)
        })
    }
    fn mat_vec(&mut self, m: &M3, v: V3) -> V3 {
        std::array::from_fn(|k| self.dot3(&m[k], &v))
    }
    fn mat_t_vec(&mut self, m: &M3, v: V3) -> V3 {
        std::array::from_fn(|k| {
            let col = [m[0][k], m[1][k], m[2][k]];
            self.dot3(&col, &v)
        })
    }
    fn mat_mul(&mut self, a: &M3, b: &M3) -> M3 {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let col = [b[0][j], b[1][j], b[2][j]];
                self.dot3(&a[i], &col)
            })
        })
    }
    fn rz(&mut self, t: Trig, v: V3) -> V3 {
        let (cx, sy, sx, cy) = (self.mul(t.c, v[0]), self.mul(t.s, v[1]), self.mul(t.s, v[0]), self.mul(t.c, v[1]));
        [self.minus(cx, sy), self.plus(sx, cy), v[2]]
    }
    fn rz_t(&mut self, t: Trig, v: V3) -> V3 {
        let (cx, sy, sx, cy) = (self.mul(t.c, v[0]), self.mul(t.s, v[1]), self.mul(t.s, v[0]), self.mul(t.c, v[1]));
        [self.plus(cx, sy), self.minus(cy, sx), v[2]]
    }
}

pub(super) fn zero3(g: &mut Graph) -> V3 {
    [g.zero(); 3]
}

/// `(a x b) . e_z`.
pub(super) fn cross_z(g: &mut Graph, a: V3, b: V3) -> Id {
    let x = g.mul(a[0], b[1]);
    let y = g.mul(a[1], b[0]);
    g.minus(x, y)
}

/// `U = [wd]x + [w]x^2`: `U r` is the acceleration of a body point at `r` relative to the
/// origin, beyond the origin's own. All nine entries are built; only those an output reaches
/// are counted (and hash-consing shares the products with the link forces).
pub(super) fn u_matrix(g: &mut Graph, w: V3, wd: V3) -> M3 {
    let sq: V3 = std::array::from_fn(|k| g.mul(w[k], w[k]));
    let (xy, xz, yz) = (g.mul(w[0], w[1]), g.mul(w[0], w[2]), g.mul(w[1], w[2]));
    let diag: V3 = std::array::from_fn(|k| {
        let s = g.plus(sq[(k + 1) % 3], sq[(k + 2) % 3]);
        g.neg(s)
    });
    [
        [diag[0], g.minus(xy, wd[2]), g.plus(xz, wd[1])],
        [g.plus(xy, wd[2]), diag[1], g.minus(yz, wd[0])],
        [g.minus(xz, wd[1]), g.plus(yz, wd[0]), diag[2]],
    ]
}
