//! The Newton-Euler recursion on the graph with classical accelerations (Khalil): b(q, qd).

use super::chain::{Chain, Motion};
use super::inertia::Inertia;
use super::vector::{Signed, VecOps, u_matrix, zero3};
use super::{M3, V3};
use crate::graph::{Graph, Id};

/// The motion of one body with `qdd = 0` and no gravity, in its joint frame: angular velocity,
/// angular acceleration, the classical acceleration of the frame origin, and `U`.
#[derive(Clone, Copy, Debug)]
pub(super) struct BodyMotion {
    pub(super) w: V3,
    pub(super) wd: V3,
    pub(super) vd: V3,
    pub(super) u: M3,
}

/// The forward recursion of the Newton-Euler algorithm with classical accelerations, base at
/// rest, `qdd = 0`, no gravity.
pub(super) fn velocity_products(g: &mut Graph, chain: &Chain) -> Vec<BodyMotion> {
    let zero = zero3(g);
    body_motions(g, chain, None, zero)
}

/// The forward recursion with joint accelerations `qdd` (none: 0) and the base's classical
/// acceleration `base` (minus gravity, for the full inverse dynamics).
fn body_motions(g: &mut Graph, chain: &Chain, qdd: Option<&[Id]>, base: V3) -> Vec<BodyMotion> {
    let zero = zero3(g);
    let mut parent = BodyMotion { w: zero, wd: zero, vd: base, u: [zero; 3] };
    let mut out = Vec::with_capacity(chain.len());
    for (i, jt) in chain.joints.iter().enumerate() {
        let qdd = qdd.map_or_else(|| g.zero(), |a| a[i]);
        let t = &jt.tree;
        // The K_i origin is a point of the parent body at t.p.
        let up = g.mat_vec(&parent.u, t.p);
        let vd = g.add3(parent.vd, up);
        let (w, wd, vd) = (g.mat_t_vec(&t.r, parent.w), g.mat_t_vec(&t.r, parent.wd), g.mat_t_vec(&t.r, vd));
        let body = match jt.motion {
            Motion::Revolute(trig) => {
                let w = g.rz_t(trig, w);
                let wd = g.rz_t(trig, wd);
                // wd_i = wd' + w' x (qd e_z) = wd' + qd (w'_y, -w'_x, 0).
                let (a, b) = (g.mul(w[1], jt.qd), g.mul(w[0], jt.qd));
                let wd = [g.plus(wd[0], a), g.minus(wd[1], b), g.plus(wd[2], qdd)];
                let w = [w[0], w[1], g.plus(w[2], jt.qd)];
                BodyMotion { w, wd, vd: g.rz_t(trig, vd), u: u_matrix(g, w, wd) }
            }
            Motion::Prismatic(q) => {
                // The body does not turn relative to the parent: U is the parent's in K_i axes.
                let u = u_matrix(g, w, wd);
                // vd_i = vd_K + U (q e_z) + 2 w x (qd e_z).
                let uq = g.scale3(q, [u[0][2], u[1][2], u[2][2]]);
                let (a, b) = (g.mul(w[1], jt.qd), g.mul(w[0], jt.qd));
                let (a2, b2) = (g.plus(a, a), g.plus(b, b));
                let z = g.zero();
                let cor = [a2, g.neg(b2), z];
                let vd = g.add3(vd, uq);
                let [x, y, z] = g.add3(vd, cor);
                BodyMotion { w, wd, vd: [x, y, g.plus(z, qdd)], u }
            }
        };
        out.push(body);
        parent = body;
    }
    out
}

/// The wrench body `b` needs for its motion (force, and moment about its origin), written
/// linearly in the parameters so that each parameter costs one product per component it
/// reaches: `F = m vd + U h`, `N = j wd + w x (j w) + h x vd`. The coefficient of each entry of
/// `j` in `j wd + w x (j w)` is an entry of `U`, a product `w_k w_l` or a difference of squares,
/// all shared with `U` (e.g. `jxy` multiplies `(wd_y - w_x w_z, wd_x + w_y w_z, w_x^2 - w_y^2)`).
pub(super) fn body_wrench(g: &mut Graph, l: &Inertia, b: &BodyMotion) -> (V3, V3) {
    let (w, wd, u) = (b.w, b.wd, &b.u);
    let mvd = g.scale3(l.m, b.vd);
    let uh = g.mat_vec(u, l.h);
    let force = g.add3(mvd, uh);
    let sq: V3 = std::array::from_fn(|k| g.mul(w[k], w[k]));
    let (xy, xz, yz) = (g.mul(w[0], w[1]), g.mul(w[0], w[2]), g.mul(w[1], w[2]));
    let (nxy, nxz, nyz) = (g.neg(xy), g.neg(xz), g.neg(yz));
    let coefficients: [(Id, V3); 6] = [
        (l.j[0][0], [wd[0], xz, nxy]),
        (l.j[1][1], [nyz, wd[1], xy]),
        (l.j[2][2], [yz, nxz, wd[2]]),
        (l.j[0][1], [g.neg(u[2][0]), u[2][1], g.minus(sq[0], sq[1])]),
        (l.j[0][2], [u[1][0], g.minus(sq[2], sq[0]), g.neg(u[1][2])]),
        (l.j[1][2], [g.minus(sq[1], sq[2]), g.neg(u[0][1]), u[0][2]]),
    ];
    let hv = g.cross(l.h, b.vd);
    let moment = std::array::from_fn(|k| {
        let mut acc = hv[k];
        for (p, c) in &coefficients {
            let t = g.mul(*p, c[k]);
            acc = g.plus(acc, t);
        }
        acc
    });
    (force, moment)
}

/// `b(q, qd)`: the Newton-Euler recursion with `qdd = 0` and no gravity.
pub(super) fn rnea_bias(g: &mut Graph, chain: &Chain, links: &[Inertia]) -> Vec<Id> {
    let motion = velocity_products(g, chain);
    backward(g, chain, links, &motion)
}

/// `tau = A qdd + b + g`: the whole recursion, with the accelerations `qdd`, gravity (as the
/// base's upward acceleration) and the rotor armatures `ia qdd`. The regressor is its gradient
/// with respect to the parameters: reverse mode through the backward pass carries each joint's
/// axis out to the links, which the parameters' columns share.
pub(super) fn rnea_torques(g: &mut Graph, chain: &Chain, links: &[Inertia], armature: &[Id], qdd: &[Id]) -> Vec<Id> {
    let base = chain.gravity.map(|x| g.neg(x));
    let motion = body_motions(g, chain, Some(qdd), base);
    let mut tau = backward(g, chain, links, &motion);
    for ((t, &ia), &a) in tau.iter_mut().zip(armature).zip(qdd) {
        let rotor = g.mul(ia, a);
        *t = g.plus(*t, rotor);
    }
    tau
}

/// The backward recursion: each body's wrench plus its children's, projected on its joint.
fn backward(g: &mut Graph, chain: &Chain, links: &[Inertia], motion: &[BodyMotion]) -> Vec<Id> {
    let n = chain.len();
    let mut tau = vec![g.zero(); n];
    // The wrench the child exerts on body i, at the J_i origin in J_i axes.
    let (mut fc, mut nc) = (zero3(g), zero3(g));
    for i in (0..n).rev() {
        let (b, l) = (&motion[i], &links[i]);
        let (force, moment) = body_wrench(g, l, b);
        let f = g.add3(force, fc);
        let m = g.add3(moment, nc);
        let jt = &chain.joints[i];
        tau[i] = jt.component(f, m);
        if i > 0 {
            let (f, m) = jt.wrench_to_parent(g, f, m);
            (fc, nc) = jt.tree.wrench_to_parent(g, f, m);
        }
    }
    tau
}
