//! The composite-rigid-body algorithm on the graph: A(q), and g(q) from the same composites.

use super::V3;
use super::chain::{Chain, Motion};
use super::inertia::Inertia;
use super::vector::{Signed, VecOps, cross_z};
use crate::graph::{Graph, Id};

/// The composite-rigid-body algorithm for A, and g from the same composites.
pub(super) fn crba_and_gravity(g: &mut Graph, chain: &Chain, links: &[Inertia], armature: &[Id]) -> (Vec<Vec<Id>>, Vec<Id>) {
    let n = chain.len();
    let zero = g.zero();
    // Gravity in K_i and in J_i axes, base to tip.
    let (mut in_k, mut in_j) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut gv = chain.gravity;
    for jt in &chain.joints {
        let k = g.mat_t_vec(&jt.tree.r, gv);
        gv = jt.vector_to_child(g, k);
        in_k.push(k);
        in_j.push(gv);
    }

    let mut a = vec![vec![zero; n]; n];
    let mut tau_g = vec![zero; n];
    // The composite inertia of links j..n in J_j.
    let mut composite = links[n - 1];
    for j in (0..n).rev() {
        let jt = &chain.joints[j];
        let diag = match jt.motion {
            Motion::Revolute(_) => composite.j[2][2],
            Motion::Prismatic(_) => composite.m,
        };
        a[j][j] = g.plus(diag, armature[j]);
        if j == 0 {
            // The first joint reads the composite in its own axes: no rotation needed.
            tau_g[0] = gravity_torque(g, &jt.motion, in_j[0], &composite);
            break;
        }
        // The composite in K_j axes: needed for the transfer to the parent anyway, and the
        // joint's column wrench and gravity torque read from it directly.
        let ck = jt.inertia_to_parent(g, &composite);
        tau_g[j] = gravity_torque(g, &jt.motion, in_k[j], &ck);
        let (mut f, mut m) = match jt.motion {
            // I S for S = (e_z; 0): moment j e_z, force e_z x h.
            Motion::Revolute(_) => ([g.neg(ck.h[1]), ck.h[0], zero], [ck.j[0][2], ck.j[1][2], ck.j[2][2]]),
            // S = (0; e_z): moment h x e_z, force m e_z.
            Motion::Prismatic(_) => ([zero, zero, ck.m], [ck.h[1], g.neg(ck.h[0]), zero]),
        };
        for i in (0..j).rev() {
            (f, m) = chain.joints[i + 1].tree.wrench_to_parent(g, f, m);
            let aij = chain.joints[i].component(f, m);
            a[i][j] = aij;
            a[j][i] = aij;
            if i > 0 {
                (f, m) = chain.joints[i].wrench_to_parent(g, f, m);
            }
        }
        let up = ck.in_parent(g, &jt.tree);
        composite = links[j - 1].add(g, &up);
    }
    (a, tau_g)
}

/// `g_i = dV/dq_i` of the bodies outboard of joint i, from their composite inertia `c` about a
/// point on the axis and gravity `gv`, both in axes with z along the joint axis:
/// revolute `(gravity x H) . e_z`, prismatic `-M gravity . e_z`.
pub(super) fn gravity_torque(g: &mut Graph, motion: &Motion, gv: V3, c: &Inertia) -> Id {
    match motion {
        Motion::Revolute(_) => cross_z(g, gv, c.h),
        Motion::Prismatic(_) => {
            let down = g.neg(gv[2]);
            g.mul(c.m, down)
        }
    }
}
