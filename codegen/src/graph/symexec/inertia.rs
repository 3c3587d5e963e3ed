//! Spatial inertias on the graph, and the regrouping of link parameters that their own joint's
//! motion leaves unchanged.

use super::chain::{Chain, Motion, Rigid, Trig};
use super::vector::{Signed, VecOps};
use super::{M3, V3};
use crate::graph::{Graph, Id};
use crate::parameters::LinkParameter;

/// A spatial inertia about a frame's origin in its axes: mass, first moment `h = m c` and the
/// rotational inertia `j` about the origin (symmetric: `j[k][l]` and `j[l][k]` are one node).
#[derive(Clone, Copy, Debug)]
pub(super) struct Inertia {
    pub(super) m: Id,
    pub(super) h: V3,
    pub(super) j: M3,
}

pub(super) fn symmetric(d: V3, xy: Id, xz: Id, yz: Id) -> M3 {
    [[d[0], xy, xz], [xy, d[1], yz], [xz, yz, d[2]]]
}

impl Inertia {
    pub(super) fn from_params(p: &[Id; 11]) -> Inertia {
        use LinkParameter as P;
        let at = |x: P| p[x.index()];
        Inertia {
            m: at(P::Mass),
            h: [at(P::Hx), at(P::Hy), at(P::Hz)],
            j: symmetric([at(P::Ixx), at(P::Iyy), at(P::Izz)], at(P::Ixy), at(P::Ixz), at(P::Iyz)),
        }
    }

    pub(super) fn add(&self, g: &mut Graph, o: &Inertia) -> Inertia {
        let d: V3 = std::array::from_fn(|k| g.plus(self.j[k][k], o.j[k][k]));
        let (xy, xz, yz) = (g.plus(self.j[0][1], o.j[0][1]), g.plus(self.j[0][2], o.j[0][2]), g.plus(self.j[1][2], o.j[1][2]));
        Inertia { m: g.plus(self.m, o.m), h: g.add3(self.h, o.h), j: symmetric(d, xy, xz, yz) }
    }

    /// The same inertia in axes rotated by `r` (child axes to parent axes): `h' = r h`,
    /// `j' = r j r^T`.
    pub(super) fn rotate(&self, g: &mut Graph, r: &M3) -> Inertia {
        let rj = g.mat_mul(r, &self.j);
        let e = |g: &mut Graph, k: usize, l: usize| g.dot3(&rj[k], &r[l]);
        let d = [e(g, 0, 0), e(g, 1, 1), e(g, 2, 2)];
        let (xy, xz, yz) = (e(g, 0, 1), e(g, 0, 2), e(g, 1, 2));
        Inertia { m: self.m, h: g.mat_vec(r, self.h), j: symmetric(d, xy, xz, yz) }
    }

    /// The same inertia about a new origin, the old one being at `p` from it (same axes):
    /// `h' = h + m p`, `j'_kl = j_kl + d_kl (h.p + h'.p) - h_k p_l - p_k h'_l`.
    pub(super) fn shift(&self, g: &mut Graph, p: V3) -> Inertia {
        let mp = g.scale3(self.m, p);
        let h2 = g.add3(self.h, mp);
        // Diagonal: j'_kk = j_kk + sum over l != k of p_l (h_l + h'_l).
        let massless = g.is_zero(self.m);
        let s: V3 = std::array::from_fn(|l| match g.literal(p[l]) {
            // Regrouped revolute chains have massless composites: then p (h + h') = (2p) h.
            Some(x) if massless => {
                let two_p = g.lit(2.0 * x);
                g.mul(two_p, self.h[l])
            }
            _ => {
                let t = g.plus(self.h[l], h2[l]);
                g.mul(p[l], t)
            }
        });
        let d: V3 = std::array::from_fn(|k| {
            let other = g.plus(s[(k + 1) % 3], s[(k + 2) % 3]);
            g.plus(self.j[k][k], other)
        });
        let mut off = |k: usize, l: usize| {
            let x = g.mul(self.h[k], p[l]);
            let y = g.mul(p[k], h2[l]);
            let t = g.plus(x, y);
            g.minus(self.j[k][l], t)
        };
        let (xy, xz, yz) = (off(0, 1), off(0, 2), off(1, 2));
        Inertia { m: self.m, h: h2, j: symmetric(d, xy, xz, yz) }
    }

    /// Child inertia (child origin and axes) in the parent frame of the constant transform `t`.
    pub(super) fn in_parent(&self, g: &mut Graph, t: &Rigid) -> Inertia {
        self.rotate(g, &t.r).shift(g, t.p)
    }

    /// The inertia in axes turned by `Rz(q)` (child to parent), with the double-angle form:
    /// with `w = (jxx - jyy) s^2 + jxy sin 2q`, `jxx' = jxx - w`, `jyy' = jyy + w`,
    /// `jxy' = (jxx - jyy) s c + jxy cos 2q`: 8 products instead of 18 for `R j R^T`.
    pub(super) fn rotate_z(&self, g: &mut Graph, t: Trig) -> Inertia {
        let j = &self.j;
        let (ss, sc) = (g.mul(t.s, t.s), g.mul(t.s, t.c));
        let s2 = g.plus(sc, sc);
        let two_ss = g.plus(ss, ss);
        let one = g.one();
        let c2 = g.minus(one, two_ss);
        let diff = g.minus(j[0][0], j[1][1]);
        let (x, y) = (g.mul(diff, ss), g.mul(j[0][1], s2));
        let w = g.plus(x, y);
        let xx = g.minus(j[0][0], w);
        let yy = g.plus(j[1][1], w);
        let (x, y) = (g.mul(diff, sc), g.mul(j[0][1], c2));
        let xy = g.plus(x, y);
        let [xz, yz, zz] = g.rz(t, [j[0][2], j[1][2], j[2][2]]);
        Inertia { m: self.m, h: g.rz(t, self.h), j: symmetric([xx, yy, zz], xy, xz, yz) }
    }

    /// Splits the inertia (in `J_i`) into the part the joint's own motion changes and the part it
    /// leaves unchanged, which can ride on the parent instead (base-parameter grouping):
    /// revolute: mass, `h_z` and `jyy (1 - e_z e_z^T)` are invariant under `Rz(q)`; prismatic:
    /// the rotational inertia is invariant under `Tz(q)` (the body does not turn).
    pub(super) fn split(&self, g: &mut Graph, motion: &Motion) -> (Inertia, Inertia) {
        let z = g.zero();
        match motion {
            Motion::Revolute(_) => {
                let yy = self.j[1][1];
                let xx = g.minus(self.j[0][0], yy);
                let moving = Inertia {
                    m: z,
                    h: [self.h[0], self.h[1], z],
                    j: symmetric([xx, z, self.j[2][2]], self.j[0][1], self.j[0][2], self.j[1][2]),
                };
                let fixed = Inertia { m: self.m, h: [z, z, self.h[2]], j: symmetric([yy, yy, z], z, z, z) };
                (moving, fixed)
            }
            Motion::Prismatic(_) => {
                let moving = Inertia { m: self.m, h: self.h, j: [[z; 3]; 3] };
                let fixed = Inertia { m: z, h: [z; 3], j: self.j };
                (moving, fixed)
            }
        }
    }
}

/// Link inertias in the joint frames, optionally regrouped. Regrouping works from the tip: the
/// invariant part of link j moves to link j-1 (through the constant `tree_j`, as the invariant
/// part is the same in `J_j` and `K_j`); that of link 1 rides on the base and drops out.
pub(super) fn link_inertias(g: &mut Graph, chain: &Chain, params: &[[Id; 11]], group: bool) -> Vec<Inertia> {
    let mut links: Vec<Inertia> = params.iter().zip(&chain.after).map(|(p, after)| Inertia::from_params(p).in_parent(g, after)).collect();
    if group {
        for j in (0..chain.len()).rev() {
            let (moving, fixed) = links[j].split(g, &chain.joints[j].motion);
            links[j] = moving;
            if j > 0 {
                let up = fixed.in_parent(g, &chain.joints[j].tree);
                links[j - 1] = links[j - 1].add(g, &up);
            }
        }
    }
    links
}
