//! Featherstone's articulated-body algorithm on the graph: `qdd` without forming A, the
//! alternative to factoring A (see [`super::forward_dynamics`]); whichever is shorter for the
//! robot is generated.
//!
//! Spatial quantities are pairs of 3-vectors in a joint frame `J_i` (origin and axes): a motion
//! `(w, v)`, a force `(n, f)` (moment about the origin), and an articulated inertia as its three
//! blocks, `n = a w + b v`, `f = b^T w + c v`. The joint's motion subspace is `e_z` in the
//! angular (revolute) or linear (prismatic) half, so every projection on it is one entry.

use super::chain::{Chain, ChainJoint, Motion};
use super::inertia::{Inertia, symmetric};
use super::vector::{Signed, VecOps, zero3};
use super::{M3, V3};
use crate::graph::{Graph, Id, Input};

#[derive(Clone, Copy, Debug)]
struct SpatialMotion {
    w: V3,
    v: V3,
}

#[derive(Clone, Copy, Debug)]
struct SpatialForce {
    n: V3,
    f: V3,
}

/// `n = a w + b v`, `f = b^T w + c v` (a and c symmetric).
#[derive(Clone, Copy, Debug)]
struct Articulated {
    a: M3,
    b: M3,
    c: M3,
}

/// What the tip-to-base pass leaves for the base-to-tip pass, per joint.
struct Pivot {
    /// `U = I^A S`.
    u: SpatialForce,
    /// `1 / D`, `D = S^T I^A S + armature`.
    d_inv: Id,
    /// `tau - S^T p^A`.
    torque: Id,
}

/// `qdd = A^-1 (tau - b - g)` by the articulated-body algorithm, with `tau` as `Input::Tau`
/// nodes, gravity as the base's upward acceleration and the rotor armatures on the pivots.
pub(super) fn articulated_body(g: &mut Graph, chain: &Chain, links: &[Inertia], armature: &[Id]) -> Vec<Id> {
    let n = chain.len();
    // Pass 1, base to tip: velocities, velocity-product accelerations and bias forces.
    let zero = zero3(g);
    let mut parent = SpatialMotion { w: zero, v: zero };
    let (mut bias_acceleration, mut inertia, mut bias_force) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for (jt, link) in chain.joints.iter().zip(links) {
        let joint_velocity = subspace(g, jt, jt.qd);
        let v = motion_to_child(g, jt, parent);
        let v = add_motion(g, v, joint_velocity);
        bias_acceleration.push(cross_motion(g, v, joint_velocity));
        let rigid = from_rigid(g, link);
        let momentum = apply(g, &rigid, v);
        bias_force.push(cross_force(g, v, momentum));
        inertia.push(rigid);
        parent = v;
    }
    // Pass 2, tip to base: articulated inertias and bias forces, projected joint by joint.
    let mut pivots: Vec<Pivot> = Vec::with_capacity(n);
    for i in (0..n).rev() {
        let jt = &chain.joints[i];
        let u = project(&jt.motion, &inertia[i]);
        let d = g.plus(along(&jt.motion, u), armature[i]);
        let one = g.one();
        let d_inv = g.div(one, d);
        let tau = g.input(Input::Tau(i));
        let torque = g.minus(tau, along(&jt.motion, bias_force[i]));
        if i > 0 {
            let reduced = minus_outer(g, &inertia[i], u, d_inv);
            let pushed = apply(g, &reduced, bias_acceleration[i]);
            let share = g.mul(torque, d_inv);
            let carried = SpatialForce { n: g.scale3(share, u.n), f: g.scale3(share, u.f) };
            let force = add_force(g, bias_force[i], pushed);
            let force = add_force(g, force, carried);
            let up = inertia_to_parent(g, jt, &reduced);
            inertia[i - 1] = add_inertia(g, &inertia[i - 1], &up);
            let up = force_to_parent(g, jt, force);
            bias_force[i - 1] = add_force(g, bias_force[i - 1], up);
        }
        pivots.push(Pivot { u, d_inv, torque });
    }
    pivots.reverse();
    // Pass 3, base to tip: accelerations, from the base's upward acceleration.
    let up = chain.gravity.map(|x| g.neg(x));
    let mut acceleration = SpatialMotion { w: zero, v: up };
    let mut qdd = Vec::with_capacity(n);
    for (i, jt) in chain.joints.iter().enumerate() {
        let Pivot { u, d_inv, torque } = &pivots[i];
        let a = motion_to_child(g, jt, acceleration);
        let a = add_motion(g, a, bias_acceleration[i]);
        let (un, uf) = (g.dot3(&u.n, &a.w), g.dot3(&u.f, &a.v));
        let ua = g.plus(un, uf);
        let left = g.minus(*torque, ua);
        let qdd_i = g.mul(left, *d_inv);
        let joint_acceleration = subspace(g, jt, qdd_i);
        acceleration = add_motion(g, a, joint_acceleration);
        qdd.push(qdd_i);
    }
    qdd
}

/// `S x`: the joint's motion at rate `x`.
fn subspace(g: &mut Graph, jt: &ChainJoint, x: Id) -> SpatialMotion {
    let (z, zero) = ([g.zero(), g.zero(), x], zero3(g));
    match jt.motion {
        Motion::Revolute(_) => SpatialMotion { w: z, v: zero },
        Motion::Prismatic(_) => SpatialMotion { w: zero, v: z },
    }
}

/// The joint's entry of a force: `S^T f`.
fn along(motion: &Motion, f: SpatialForce) -> Id {
    match motion {
        Motion::Revolute(_) => f.n[2],
        Motion::Prismatic(_) => f.f[2],
    }
}

/// `I^A S`: the inertia's column along the joint.
fn project(motion: &Motion, i: &Articulated) -> SpatialForce {
    let (a, b, c) = (&i.a, &i.b, &i.c);
    match motion {
        Motion::Revolute(_) => SpatialForce { n: [a[0][2], a[1][2], a[2][2]], f: [b[2][0], b[2][1], b[2][2]] },
        Motion::Prismatic(_) => SpatialForce { n: [b[0][2], b[1][2], b[2][2]], f: [c[0][2], c[1][2], c[2][2]] },
    }
}

/// A motion in `J_(i-1)` (origin and axes), in `J_i`: through the constant `K_i` frame, then the
/// joint's `Rz(q)` or `Tz(q)`.
fn motion_to_child(g: &mut Graph, jt: &ChainJoint, m: SpatialMotion) -> SpatialMotion {
    let t = &jt.tree;
    // The velocity of the K_i origin, a point at t.p.
    let wp = g.cross(m.w, t.p);
    let v = g.add3(m.v, wp);
    let (w, v) = (g.mat_t_vec(&t.r, m.w), g.mat_t_vec(&t.r, v));
    match jt.motion {
        Motion::Revolute(trig) => SpatialMotion { w: g.rz_t(trig, w), v: g.rz_t(trig, v) },
        Motion::Prismatic(q) => {
            let z = g.zero();
            let wq = g.cross(w, [z, z, q]);
            SpatialMotion { w, v: g.add3(v, wq) }
        }
    }
}

/// A force in `J_i`, in `J_(i-1)`.
fn force_to_parent(g: &mut Graph, jt: &ChainJoint, x: SpatialForce) -> SpatialForce {
    let (f, n) = jt.wrench_to_parent(g, x.f, x.n);
    let (f, n) = jt.tree.wrench_to_parent(g, f, n);
    SpatialForce { n, f }
}

/// An articulated inertia in `J_i`, in `J_(i-1)`.
fn inertia_to_parent(g: &mut Graph, jt: &ChainJoint, i: &Articulated) -> Articulated {
    let in_k = match jt.motion {
        Motion::Revolute(t) => {
            let z = g.zero();
            let one = g.one();
            let ns = g.neg(t.s);
            let r = [[t.c, ns, z], [t.s, t.c, z], [z, z, one]];
            rotate(g, &r, i)
        }
        Motion::Prismatic(q) => {
            let z = g.zero();
            shift(g, [z, z, q], i)
        }
    };
    let rotated = rotate(g, &jt.tree.r, &in_k);
    shift(g, jt.tree.p, &rotated)
}

/// The inertia in axes turned by `r` (child axes to parent axes): each block `r M r^T`.
fn rotate(g: &mut Graph, r: &M3, i: &Articulated) -> Articulated {
    let turn = |g: &mut Graph, m: &M3| {
        let rm = g.mat_mul(r, m);
        std::array::from_fn(|k| std::array::from_fn(|l| g.dot3(&rm[k], &r[l])))
    };
    let (a, b, c): (M3, M3, M3) = (turn(g, &i.a), turn(g, &i.b), turn(g, &i.c));
    Articulated { a: upper(a), b, c: upper(c) }
}

/// The inertia about a new origin, the old one at `p` from it (same axes): with `P = [p]x`,
/// `a' = a - b P - (b P)^T - P c P`, `b' = b + P c`, `c' = c`.
fn shift(g: &mut Graph, p: V3, i: &Articulated) -> Articulated {
    let cross = cross_matrix(g, p);
    let bp = g.mat_mul(&i.b, &cross);
    let pc = g.mat_mul(&cross, &i.c);
    let pcp = g.mat_mul(&pc, &cross);
    let a: M3 = std::array::from_fn(|k| {
        std::array::from_fn(|l| {
            let s = g.plus(bp[k][l], bp[l][k]);
            let s = g.plus(s, pcp[k][l]);
            g.minus(i.a[k][l], s)
        })
    });
    let b: M3 = std::array::from_fn(|k| std::array::from_fn(|l| g.plus(i.b[k][l], pc[k][l])));
    Articulated { a: upper(a), b, c: i.c }
}

/// A symmetric matrix from its upper triangle, so that `[k][l]` and `[l][k]` are one node.
fn upper(m: M3) -> M3 {
    symmetric([m[0][0], m[1][1], m[2][2]], m[0][1], m[0][2], m[1][2])
}

/// `I - U U^T / D`.
fn minus_outer(g: &mut Graph, i: &Articulated, u: SpatialForce, d_inv: Id) -> Articulated {
    let (n, f) = (g.scale3(d_inv, u.n), g.scale3(d_inv, u.f));
    let outer = |g: &mut Graph, m: &M3, x: V3, y: V3| -> M3 {
        std::array::from_fn(|k| {
            std::array::from_fn(|l| {
                let p = g.mul(x[k], y[l]);
                g.minus(m[k][l], p)
            })
        })
    };
    let (a, b, c) = (outer(g, &i.a, n, u.n), outer(g, &i.b, n, u.f), outer(g, &i.c, f, u.f));
    Articulated { a: upper(a), b, c: upper(c) }
}

/// `[p]x`, the matrix of `x -> p x x`.
fn cross_matrix(g: &mut Graph, p: V3) -> M3 {
    let z = g.zero();
    let np: V3 = p.map(|x| g.neg(x));
    [[z, np[2], p[1]], [p[2], z, np[0]], [np[1], p[0], z]]
}

/// A rigid body's inertia as an articulated one: `a = j`, `b = [h]x`, `c = m 1` (the graph's
/// folding makes `apply` on it the rigid-body product `n = j w + h x v`, `f = m v - h x w`).
fn from_rigid(g: &mut Graph, l: &Inertia) -> Articulated {
    let z = g.zero();
    Articulated { a: l.j, b: cross_matrix(g, l.h), c: symmetric([l.m; 3], z, z, z) }
}

/// `I m` of an articulated inertia.
fn apply(g: &mut Graph, i: &Articulated, m: SpatialMotion) -> SpatialForce {
    let (aw, bv) = (g.mat_vec(&i.a, m.w), g.mat_vec(&i.b, m.v));
    let (btw, cv) = (g.mat_t_vec(&i.b, m.w), g.mat_vec(&i.c, m.v));
    SpatialForce { n: g.add3(aw, bv), f: g.add3(btw, cv) }
}

/// `v x m` for motions: `(w x m_w, w x m_v + v x m_w)`.
fn cross_motion(g: &mut Graph, v: SpatialMotion, m: SpatialMotion) -> SpatialMotion {
    let w = g.cross(v.w, m.w);
    let (a, b) = (g.cross(v.w, m.v), g.cross(v.v, m.w));
    SpatialMotion { w, v: g.add3(a, b) }
}

/// `v x* f` for forces: `(w x n + v x f, w x f)`.
fn cross_force(g: &mut Graph, v: SpatialMotion, f: SpatialForce) -> SpatialForce {
    let (a, b) = (g.cross(v.w, f.n), g.cross(v.v, f.f));
    SpatialForce { n: g.add3(a, b), f: g.cross(v.w, f.f) }
}

fn add_motion(g: &mut Graph, x: SpatialMotion, y: SpatialMotion) -> SpatialMotion {
    SpatialMotion { w: g.add3(x.w, y.w), v: g.add3(x.v, y.v) }
}

fn add_force(g: &mut Graph, x: SpatialForce, y: SpatialForce) -> SpatialForce {
    SpatialForce { n: g.add3(x.n, y.n), f: g.add3(x.f, y.f) }
}

fn add_inertia(g: &mut Graph, x: &Articulated, y: &Articulated) -> Articulated {
    let sum = |g: &mut Graph, p: &M3, q: &M3| -> M3 { std::array::from_fn(|k| std::array::from_fn(|l| g.plus(p[k][l], q[k][l]))) };
    let (a, b, c) = (sum(g, &x.a, &y.a), sum(g, &x.b, &y.b), sum(g, &x.c, &y.c));
    Articulated { a: upper(a), b, c: upper(c) }
}
