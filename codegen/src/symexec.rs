//! The recursive dynamics and kinematics algorithms executed symbolically on the [`Graph`].
//!
//! This is Khalil's *customized Newton-Euler* idea: run the recursive algorithm of
//! [`crate::numeric`] on graph nodes instead of numbers. The graph's constructors fold constants,
//! propagate zeros and ones and share identical nodes, so what is left is the arithmetic the
//! robot's structure needs at run time: a right-angle twist costs nothing, a zero D-H length or a
//! zero inertial parameter removes every product it would enter, and a rotation that several
//! outputs need is computed once. Only the nodes the outputs reach count ([`Graph::count`]), so
//! the code below computes quantities freely and lets reachability prune what is not used.
//!
//! Design choices, all for fewer run-time operations:
//! - Frames: body i is handled in its joint frame `J_i` (z along the joint axis, origin on it),
//!   as in the numeric reference, so the motion subspace is the constant `e_z` and a joint
//!   torque is one component of a wrench. The constant part of every transform (`after_(i-1) *
//!   before_i`) is a literal matrix with snapped entries; D-H twists of 0, +-90 and 180 degrees
//!   make it a signed permutation, which costs nothing. The joint motion is `Rz(q)` (4 products
//!   per vector) or `Tz(q)`. No 6 x 6 matrix is formed.
//! - Parameters: the standard parameters of link i (D-H frame i) are moved into `J_i` once and
//!   regrouped (Khalil & Kleinfinger's base-parameter grouping): the part of a link's inertia that
//!   its own joint motion leaves unchanged moves to the parent, where it costs no run-time
//!   products of its own. These steps depend on the parameters only; see [`count_split`].
//! - `A` by the composite-rigid-body algorithm; the column wrenches start from the composite
//!   inertia in the parent-side axes of the joint, which the composite transfer computes anyway.
//! - `g` from the same composites: with `qd = qdd = 0` the backward force recursion of the RNEA
//!   is the composite mass and first moment, so `g_i = z_i . (gravity x H_i)` costs a rotation of
//!   the gravity vector and two products per joint.
//! - `b` by the Newton-Euler recursion with classical accelerations (Khalil): angular velocity,
//!   angular acceleration and the linear acceleration of the frame origin only; no linear
//!   velocity is needed. Velocity products enter through `U = [wd]x + [w]x^2`, shared between the
//!   origin shifts and the link forces. The base is at rest, so the first link starts from zero.
//! - Kinematics: the same forward recursion gives `Jdot qd` (shared with `b` in one graph); the
//!   Jacobian uses the joint axes and origins of the forward kinematics in base axes.

use crate::ir::{Graph, Id, Input, Node, OpCount};
use crate::model::{JointKind, Robot, Transform};
use nalgebra::Matrix3;

type V3 = [Id; 3];
type M3 = [[Id; 3]; 3];

// ---------------------------------------------------------------------------------------------
// Parameters

/// Which inertial parameters are run-time inputs. Per link i, in the link's D-H frame i: the mass
/// m, the first moments `h = m c` (hx, hy, hz), the inertia tensor about the frame-i *origin*
/// (ixx, iyy, izz, ixy, ixz, iyz: tensor entries), and the rotor armature `G^2 Jm`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LinkParameter {
    Mass,
    Hx,
    Hy,
    Hz,
    Ixx,
    Iyy,
    Izz,
    Ixy,
    Ixz,
    Iyz,
    Armature,
}

impl LinkParameter {
    pub const ALL: [LinkParameter; 11] = [
        LinkParameter::Mass,
        LinkParameter::Hx,
        LinkParameter::Hy,
        LinkParameter::Hz,
        LinkParameter::Ixx,
        LinkParameter::Iyy,
        LinkParameter::Izz,
        LinkParameter::Ixy,
        LinkParameter::Ixz,
        LinkParameter::Iyz,
        LinkParameter::Armature,
    ];

    /// Parameters per link.
    pub const COUNT: usize = 11;

    pub fn name(&self) -> &'static str {
        match self {
            LinkParameter::Mass => "m",
            LinkParameter::Hx => "hx",
            LinkParameter::Hy => "hy",
            LinkParameter::Hz => "hz",
            LinkParameter::Ixx => "ixx",
            LinkParameter::Iyy => "iyy",
            LinkParameter::Izz => "izz",
            LinkParameter::Ixy => "ixy",
            LinkParameter::Ixz => "ixz",
            LinkParameter::Iyz => "iyz",
            LinkParameter::Armature => "ia",
        }
    }

    /// Position in [`LinkParameter::ALL`].
    pub fn index(&self) -> usize {
        *self as usize
    }
}

/// The numeric value of parameter `p` of link `link`: `h = m c`, `I_origin = I_com + m (|c|^2 1 -
/// c c^T)`, armature `G^2 Jm`.
pub fn parameter_value(robot: &Robot, link: usize, p: LinkParameter) -> f64 {
    let l = &robot.links[link];
    let (m, c) = (l.mass, l.com);
    let origin = l.inertia + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m;
    match p {
        LinkParameter::Mass => m,
        LinkParameter::Hx => m * c.x,
        LinkParameter::Hy => m * c.y,
        LinkParameter::Hz => m * c.z,
        LinkParameter::Ixx => origin[(0, 0)],
        LinkParameter::Iyy => origin[(1, 1)],
        LinkParameter::Izz => origin[(2, 2)],
        LinkParameter::Ixy => origin[(0, 1)],
        LinkParameter::Ixz => origin[(0, 2)],
        LinkParameter::Iyz => origin[(1, 2)],
        LinkParameter::Armature => robot.joints[link].armature(),
    }
}

/// The index of a parameter in the constant table used by [`table_parameters`] and
/// [`input_values`]: `link * 11 + p`.
pub fn constant_index(link: usize, p: LinkParameter) -> usize {
    link * LinkParameter::COUNT + p.index()
}

/// A `param` closure for [`dynamics`]: `Input::Constant(constant_index(link, p))` nodes, created
/// in `g` now, and (with `propagate_zeros`) `lit(0)` for parameters that are exactly zero in the
/// table, so that their structure propagates.
pub fn table_parameters(robot: &Robot, g: &mut Graph, propagate_zeros: bool) -> impl FnMut(usize, LinkParameter) -> Id + use<> {
    let ids: Vec<Id> = (0..robot.links.len())
        .flat_map(|link| LinkParameter::ALL.map(|p| (link, p)))
        .map(|(link, p)| {
            if propagate_zeros && parameter_value(robot, link, p) == 0.0 {
                g.zero()
            } else {
                g.input(Input::Constant(constant_index(link, p)))
            }
        })
        .collect();
    move |link, p| ids[constant_index(link, p)]
}

/// The input values for [`Graph::eval`] at state `(q, qd)`: joint values, their sines and
/// cosines, and the parameters of `robot` for `Input::Constant(constant_index(..))`.
pub fn input_values(robot: &Robot, q: &[f64], qd: &[f64]) -> impl Fn(Input) -> f64 + use<> {
    let params: Vec<f64> = (0..robot.links.len()).flat_map(|link| LinkParameter::ALL.map(|p| parameter_value(robot, link, p))).collect();
    let (q, qd) = (q.to_vec(), qd.to_vec());
    move |input| match input {
        Input::Q(i) => q[i],
        Input::Qd(i) => qd[i],
        Input::Sin(i) => q[i].sin(),
        Input::Cos(i) => q[i].cos(),
        Input::Constant(k) => params[k],
    }
}

// ---------------------------------------------------------------------------------------------
// Outputs

/// The joint-space dynamics `A qdd + b + g = Gamma` as graph nodes.
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// n x n; `[i][j]` and `[j][i]` are the same node.
    pub mass_matrix: Vec<Vec<Id>>,
    /// Coriolis and centrifugal torques b(q, qd).
    pub bias: Vec<Id>,
    /// Gravity torques g(q).
    pub gravity: Vec<Id>,
}

impl Dynamics {
    /// The distinct entries of A (upper triangle, row by row).
    pub fn mass_matrix_outputs(&self) -> Vec<Id> {
        let n = self.mass_matrix.len();
        (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).map(|(i, j)| self.mass_matrix[i][j]).collect()
    }

    /// Every output: A's upper triangle, then b, then g.
    pub fn outputs(&self) -> Vec<Id> {
        let mut v = self.mass_matrix_outputs();
        v.extend(&self.bias);
        v.extend(&self.gravity);
        v
    }
}

/// End-effector kinematics as graph nodes, in base axes.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// End-effector origin (frame n composed with the tool).
    pub position: [Id; 3],
    /// End-effector rotation, row-major.
    pub rotation: [[Id; 3]; 3],
    /// One column per joint: linear velocity then angular velocity per unit joint rate.
    pub jacobian: Vec<[Id; 6]>,
    /// `Jdot qd`: the end effector's classical acceleration (linear; angular) when `qdd = 0`.
    pub jdot_qdot: [Id; 6],
}

impl Kinematics {
    /// Every output: position, rotation, Jacobian columns, `Jdot qd`.
    pub fn outputs(&self) -> Vec<Id> {
        let mut v = self.position.to_vec();
        v.extend(self.rotation.iter().flatten());
        v.extend(self.jacobian.iter().flatten());
        v.extend(&self.jdot_qdot);
        v
    }
}

/// Operation counts of `outputs` split into the run-time part (nodes that depend on q or qd) and
/// the parameter-only part (nodes built from constants alone, which generated code can evaluate
/// once per parameter set instead of once per call). The two add up to [`Graph::count`].
pub fn count_split(g: &Graph, outputs: &[Id]) -> (OpCount, OpCount) {
    let mut runtime = vec![false; g.len()];
    let (mut run, mut param) = (OpCount::default(), OpCount::default());
    for id in g.reachable(outputs) {
        let node = g.node(id);
        let r = match node {
            Node::Lit(_) | Node::Input(Input::Constant(_)) => false,
            Node::Input(_) => true,
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => runtime[a.0 as usize] || runtime[b.0 as usize],
            Node::Neg(a) => runtime[a.0 as usize],
        };
        runtime[id.0 as usize] = r;
        let c = if r { &mut run } else { &mut param };
        match node {
            Node::Mul(..) => c.multiplications += 1,
            Node::Add(..) | Node::Sub(..) | Node::Neg(..) => c.additions += 1,
            Node::Input(Input::Sin(_) | Input::Cos(_)) => c.trig += 1,
            _ => {}
        }
    }
    (run, param)
}

// ---------------------------------------------------------------------------------------------
// Vector algebra on nodes

/// Sums that keep a negation outermost, where a later sum or product absorbs it for free:
/// `(-x) - b` becomes `-(x + b)` and `(-x) + (-y)` becomes `-(x + y)` (the graph itself turns
/// `a + (-b)` into `a - b` and pulls negations out of products).
trait Signed {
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
trait VecOps {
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

fn zero3(g: &mut Graph) -> V3 {
    [g.zero(); 3]
}

/// `(a x b) . e_z`.
fn cross_z(g: &mut Graph, a: V3, b: V3) -> Id {
    let x = g.mul(a[0], b[1]);
    let y = g.mul(a[1], b[0]);
    g.minus(x, y)
}

/// `U = [wd]x + [w]x^2`: `U r` is the acceleration of a body point at `r` relative to the
/// origin, beyond the origin's own. All nine entries are built; only those an output reaches
/// are counted (and hash-consing shares the products with the link forces).
fn u_matrix(g: &mut Graph, w: V3, wd: V3) -> M3 {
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

// ---------------------------------------------------------------------------------------------
// The chain

/// Entries within this of 0 or +-1 are taken as exact, so that `cos(-90 deg) = 6e-17` is a
/// structural zero.
const SNAP: f64 = 1e-12;

fn snap_unit(x: f64) -> f64 {
    if x.abs() < SNAP {
        0.0
    } else if (x - 1.0).abs() < SNAP {
        1.0
    } else if (x + 1.0).abs() < SNAP {
        -1.0
    } else {
        x
    }
}

fn snap_zero(x: f64) -> f64 {
    if x.abs() < SNAP { 0.0 } else { x }
}

/// A constant rigid transform (child pose in the parent) as literal nodes.
#[derive(Clone, Copy, Debug)]
struct Rigid {
    r: M3,
    p: V3,
}

impl Rigid {
    fn new(g: &mut Graph, t: &Transform) -> Self {
        let r = std::array::from_fn(|i| std::array::from_fn(|j| g.lit(snap_unit(t.rotation[(i, j)]))));
        let p = std::array::from_fn(|i| g.lit(snap_zero(t.translation[i])));
        Rigid { r, p }
    }

    /// A wrench (force, moment about the child origin) in child axes, to the parent origin and axes.
    fn wrench_to_parent(&self, g: &mut Graph, f: V3, n: V3) -> (V3, V3) {
        let f = g.mat_vec(&self.r, f);
        let rn = g.mat_vec(&self.r, n);
        let pf = g.cross(self.p, f);
        (f, g.add3(rn, pf))
    }
}

#[derive(Clone, Copy, Debug)]
struct Trig {
    c: Id,
    s: Id,
}

/// The motion of one joint: `Rz(q)` or `Tz(q)` between its parent-side frame `K_i` and `J_i`.
#[derive(Clone, Copy, Debug)]
enum Motion {
    Revolute(Trig),
    Prismatic(Id),
}

#[derive(Clone, Copy, Debug)]
struct ChainJoint {
    motion: Motion,
    qd: Id,
    /// `K_i` in `J_(i-1)` (the base for i = 0): `after_(i-1) * before_i`.
    tree: Rigid,
}

impl ChainJoint {
    /// A vector in `K_i` axes, in `J_i` axes.
    fn vector_to_child(&self, g: &mut Graph, v: V3) -> V3 {
        match self.motion {
            Motion::Revolute(t) => g.rz_t(t, v),
            Motion::Prismatic(_) => v,
        }
    }

    /// A wrench at the `J_i` origin in `J_i` axes, at the `K_i` origin in `K_i` axes.
    fn wrench_to_parent(&self, g: &mut Graph, f: V3, n: V3) -> (V3, V3) {
        match self.motion {
            Motion::Revolute(t) => (g.rz(t, f), g.rz(t, n)),
            Motion::Prismatic(q) => {
                let z = g.zero();
                let qf = g.cross([z, z, q], f);
                (f, g.add3(n, qf))
            }
        }
    }

    /// An inertia in `J_i`, in `K_i`.
    fn inertia_to_parent(&self, g: &mut Graph, i: &Inertia) -> Inertia {
        match self.motion {
            Motion::Revolute(t) => i.rotate_z(g, t),
            Motion::Prismatic(q) => {
                let z = g.zero();
                i.shift(g, [z, z, q])
            }
        }
    }

    /// The joint's entry of a wrench in `J_i` (or `K_i`): the moment or force along z.
    fn component(&self, f: V3, n: V3) -> Id {
        match self.motion {
            Motion::Revolute(_) => n[2],
            Motion::Prismatic(_) => f[2],
        }
    }
}

/// The robot as joint frames: per joint the constant `tree` transform and the joint motion, the
/// D-H frame of each link in its joint frame, and the end effector in the last joint frame.
struct Chain {
    joints: Vec<ChainJoint>,
    /// `after_i`: D-H frame i in `J_i`.
    after: Vec<Rigid>,
    /// `after_n * tool`: the end effector in `J_n`.
    tool: Rigid,
    /// Gravity in base axes (a generation-time literal).
    gravity: V3,
}

impl Chain {
    fn new(robot: &Robot, g: &mut Graph) -> Chain {
        let j = &robot.joints;
        let n = j.len();
        assert!(n > 0 && robot.links.len() == n, "a chain needs as many links as joints, at least one");
        let joints = (0..n)
            .map(|i| {
                let tree = if i == 0 { j[0].before } else { j[i - 1].after.compose(&j[i].before) };
                let motion = match j[i].kind {
                    JointKind::Revolute => Motion::Revolute(Trig { c: g.input(Input::Cos(i)), s: g.input(Input::Sin(i)) }),
                    JointKind::Prismatic => Motion::Prismatic(g.input(Input::Q(i))),
                };
                ChainJoint { motion, qd: g.input(Input::Qd(i)), tree: Rigid::new(g, &tree) }
            })
            .collect();
        let after = j.iter().map(|jt| Rigid::new(g, &jt.after)).collect();
        let tool = Rigid::new(g, &j[n - 1].after.compose(&robot.tool));
        let gravity = std::array::from_fn(|k| g.lit(robot.gravity[k]));
        Chain { joints, after, tool, gravity }
    }

    fn len(&self) -> usize {
        self.joints.len()
    }
}

// ---------------------------------------------------------------------------------------------
// Inertia

/// A spatial inertia about a frame's origin in its axes: mass, first moment `h = m c` and the
/// rotational inertia `j` about the origin (symmetric: `j[k][l]` and `j[l][k]` are one node).
#[derive(Clone, Copy, Debug)]
struct Inertia {
    m: Id,
    h: V3,
    j: M3,
}

fn symmetric(d: V3, xy: Id, xz: Id, yz: Id) -> M3 {
    [[d[0], xy, xz], [xy, d[1], yz], [xz, yz, d[2]]]
}

impl Inertia {
    fn from_params(p: &[Id; 11]) -> Inertia {
        use LinkParameter as P;
        let at = |x: P| p[x.index()];
        Inertia {
            m: at(P::Mass),
            h: [at(P::Hx), at(P::Hy), at(P::Hz)],
            j: symmetric([at(P::Ixx), at(P::Iyy), at(P::Izz)], at(P::Ixy), at(P::Ixz), at(P::Iyz)),
        }
    }

    fn add(&self, g: &mut Graph, o: &Inertia) -> Inertia {
        let d: V3 = std::array::from_fn(|k| g.plus(self.j[k][k], o.j[k][k]));
        let (xy, xz, yz) = (g.plus(self.j[0][1], o.j[0][1]), g.plus(self.j[0][2], o.j[0][2]), g.plus(self.j[1][2], o.j[1][2]));
        Inertia { m: g.plus(self.m, o.m), h: g.add3(self.h, o.h), j: symmetric(d, xy, xz, yz) }
    }

    /// The same inertia in axes rotated by `r` (child axes to parent axes): `h' = r h`,
    /// `j' = r j r^T`.
    fn rotate(&self, g: &mut Graph, r: &M3) -> Inertia {
        let rj = g.mat_mul(r, &self.j);
        let e = |g: &mut Graph, k: usize, l: usize| g.dot3(&rj[k], &r[l]);
        let d = [e(g, 0, 0), e(g, 1, 1), e(g, 2, 2)];
        let (xy, xz, yz) = (e(g, 0, 1), e(g, 0, 2), e(g, 1, 2));
        Inertia { m: self.m, h: g.mat_vec(r, self.h), j: symmetric(d, xy, xz, yz) }
    }

    /// The same inertia about a new origin, the old one being at `p` from it (same axes):
    /// `h' = h + m p`, `j'_kl = j_kl + d_kl (h.p + h'.p) - h_k p_l - p_k h'_l`.
    fn shift(&self, g: &mut Graph, p: V3) -> Inertia {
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
    fn in_parent(&self, g: &mut Graph, t: &Rigid) -> Inertia {
        self.rotate(g, &t.r).shift(g, t.p)
    }

    /// The inertia in axes turned by `Rz(q)` (child to parent), with the double-angle form:
    /// with `w = (jxx - jyy) s^2 + jxy sin 2q`, `jxx' = jxx - w`, `jyy' = jyy + w`,
    /// `jxy' = (jxx - jyy) s c + jxy cos 2q`: 8 products instead of 18 for `R j R^T`.
    fn rotate_z(&self, g: &mut Graph, t: Trig) -> Inertia {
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
    fn split(&self, g: &mut Graph, motion: &Motion) -> (Inertia, Inertia) {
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
fn link_inertias(g: &mut Graph, chain: &Chain, params: &[[Id; 11]], group: bool) -> Vec<Inertia> {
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

// ---------------------------------------------------------------------------------------------
// Dynamics

/// `A`, `b` and `g` of `robot` in `g`, with the inertial parameters given by `param(link, p)`
/// (pass `Input::Constant` nodes, or `lit(0.0)` for parameters that are exactly zero so that
/// they propagate; see [`table_parameters`]). Gravity is the table's, as a literal.
pub fn dynamics(robot: &Robot, g: &mut Graph, param: &mut dyn FnMut(usize, LinkParameter) -> Id) -> Dynamics {
    dynamics_with(robot, g, param, true)
}

fn dynamics_with(robot: &Robot, g: &mut Graph, param: &mut dyn FnMut(usize, LinkParameter) -> Id, group: bool) -> Dynamics {
    let chain = Chain::new(robot, g);
    let params: Vec<[Id; 11]> = (0..chain.len()).map(|i| LinkParameter::ALL.map(|p| param(i, p))).collect();
    let armature: Vec<Id> = params.iter().map(|p| p[LinkParameter::Armature.index()]).collect();
    let links = link_inertias(g, &chain, &params, group);
    let (mass_matrix, gravity) = crba_and_gravity(g, &chain, &links, &armature);
    let bias = rnea_bias(g, &chain, &links);
    Dynamics { mass_matrix, bias, gravity }
}

/// The composite-rigid-body algorithm for A, and g from the same composites.
fn crba_and_gravity(g: &mut Graph, chain: &Chain, links: &[Inertia], armature: &[Id]) -> (Vec<Vec<Id>>, Vec<Id>) {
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
fn gravity_torque(g: &mut Graph, motion: &Motion, gv: V3, c: &Inertia) -> Id {
    match motion {
        Motion::Revolute(_) => cross_z(g, gv, c.h),
        Motion::Prismatic(_) => {
            let down = g.neg(gv[2]);
            g.mul(c.m, down)
        }
    }
}

/// The motion of one body with `qdd = 0` and no gravity, in its joint frame: angular velocity,
/// angular acceleration, the classical acceleration of the frame origin, and `U`.
#[derive(Clone, Copy, Debug)]
struct BodyMotion {
    w: V3,
    wd: V3,
    vd: V3,
    u: M3,
}

/// The forward recursion of the Newton-Euler algorithm with classical accelerations, base at
/// rest, `qdd = 0`, no gravity.
fn velocity_products(g: &mut Graph, chain: &Chain) -> Vec<BodyMotion> {
    let zero = zero3(g);
    let mut parent = BodyMotion { w: zero, wd: zero, vd: zero, u: [zero; 3] };
    let mut out = Vec::with_capacity(chain.len());
    for jt in &chain.joints {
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
                let wd = [g.plus(wd[0], a), g.minus(wd[1], b), wd[2]];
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
                BodyMotion { w, wd, vd: g.add3(vd, cor), u }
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
fn body_wrench(g: &mut Graph, l: &Inertia, b: &BodyMotion) -> (V3, V3) {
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
fn rnea_bias(g: &mut Graph, chain: &Chain, links: &[Inertia]) -> Vec<Id> {
    let motion = velocity_products(g, chain);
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

// ---------------------------------------------------------------------------------------------
// Kinematics

/// End-effector position, rotation, geometric Jacobian and `Jdot qd` of `robot` in `g`.
pub fn kinematics(robot: &Robot, g: &mut Graph) -> Kinematics {
    let chain = Chain::new(robot, g);
    let n = chain.len();
    let (zero, one) = (g.zero(), g.one());
    // Pose of the current frame in the base, base to tip.
    let mut r: M3 = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { one } else { zero }));
    let mut o = zero3(g);
    // Joint axis (z of K_i = z of J_i) and a point on it, in base axes.
    let mut axes = Vec::with_capacity(n);
    let mut points = Vec::with_capacity(n);
    for jt in &chain.joints {
        let dp = g.mat_vec(&r, jt.tree.p);
        o = g.add3(o, dp);
        r = g.mat_mul(&r, &jt.tree.r);
        let z = [r[0][2], r[1][2], r[2][2]];
        axes.push(z);
        points.push(o);
        match jt.motion {
            Motion::Revolute(t) => {
                // R Rz(q): the first two columns turn.
                for row in r.iter_mut() {
                    let [x, y, _] = g.rz_t(t, [row[0], row[1], zero]);
                    (row[0], row[1]) = (x, y);
                }
            }
            Motion::Prismatic(q) => {
                let dz = g.scale3(q, z);
                o = g.add3(o, dz);
            }
        }
    }
    let tp = g.mat_vec(&r, chain.tool.p);
    let position = g.add3(o, tp);
    let rotation = g.mat_mul(&r, &chain.tool.r);
    let jacobian = chain
        .joints
        .iter()
        .zip(axes.iter().zip(&points))
        .map(|(jt, (&z, &p))| match jt.motion {
            Motion::Revolute(_) => {
                let d = g.sub3(position, p);
                let v = g.cross(z, d);
                [v[0], v[1], v[2], z[0], z[1], z[2]]
            }
            Motion::Prismatic(_) => [z[0], z[1], z[2], zero, zero, zero],
        })
        .collect();
    // Jdot qd: the tool point's classical acceleration, vd + U r, turned into base axes.
    let last = velocity_products(g, &chain)[n - 1];
    let ur = g.mat_vec(&last.u, chain.tool.p);
    let local = g.add3(last.vd, ur);
    let lin = g.mat_vec(&r, local);
    let ang = g.mat_vec(&r, last.wd);
    Kinematics { position, rotation, jacobian, jdot_qdot: [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]] }
}

// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::spatial::RigidInertia;
    use std::path::PathBuf;

    fn tables() -> Vec<(String, Robot)> {
        let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
        let mut paths: Vec<PathBuf> = std::fs::read_dir(root.join("robots"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
            .collect();
        paths.sort();
        paths.push(root.join("js10-dynamics/js10.toml"));
        paths.iter().map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), Robot::from_path(p).unwrap().robot)).collect()
    }

    #[test]
    fn parameter_names_and_order() {
        let names: Vec<&str> = LinkParameter::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(names, ["m", "hx", "hy", "hz", "ixx", "iyy", "izz", "ixy", "ixz", "iyz", "ia"]);
        assert!(LinkParameter::ALL.iter().enumerate().all(|(k, p)| p.index() == k));
        assert_eq!(constant_index(2, LinkParameter::Hz), 25);
    }

    #[test]
    fn parameter_values_match_the_spatial_inertia() {
        for (name, robot) in tables() {
            for (i, l) in robot.links.iter().enumerate() {
                let r = RigidInertia::from_com(l.mass, l.com, l.inertia);
                let v = |p| parameter_value(&robot, i, p);
                use LinkParameter as P;
                let got = [v(P::Mass), v(P::Hx), v(P::Hy), v(P::Hz), v(P::Ixx), v(P::Iyy), v(P::Izz), v(P::Ixy), v(P::Ixz), v(P::Iyz)];
                let want = [r.mass, r.h.x, r.h.y, r.h.z, r.i[(0, 0)], r.i[(1, 1)], r.i[(2, 2)], r.i[(0, 1)], r.i[(0, 2)], r.i[(1, 2)]];
                for (a, b) in got.iter().zip(&want) {
                    assert!((a - b).abs() <= 1e-15 * b.abs().max(1.0), "{name} link {i}: {got:?} vs {want:?}");
                }
                assert_eq!(v(P::Armature), robot.joints[i].armature());
            }
        }
    }

    #[test]
    fn snapping() {
        assert_eq!(snap_unit((-90f64).to_radians().cos()), 0.0);
        assert_eq!(snap_unit(std::f64::consts::PI.cos()), -1.0);
        assert_eq!(snap_unit(0.5), 0.5);
        assert_eq!(snap_zero(1e-17), 0.0);
    }

    /// Grouping changes the parameters each body carries, not the dynamics; and it saves
    /// run-time operations.
    #[test]
    fn grouping_preserves_the_dynamics() {
        for (name, robot) in tables() {
            let n = robot.dof();
            let mut g = Graph::new();
            let mut param = table_parameters(&robot, &mut g, true);
            let grouped = dynamics_with(&robot, &mut g, &mut param, true).outputs();
            let plain = dynamics_with(&robot, &mut g, &mut param, false).outputs();
            let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.4 * i as f64).collect();
            let qd: Vec<f64> = (0..n).map(|i| 1.1 - 0.35 * i as f64).collect();
            let input = input_values(&robot, &q, &qd);
            let (a, b) = (g.eval(&grouped, &input), g.eval(&plain, &input));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{name}: {a:?} vs {b:?}");
            }
            let (rg, rp) = (count_split(&g, &grouped).0, count_split(&g, &plain).0);
            assert!(rg.arithmetic() <= rp.arithmetic(), "{name}: grouped {rg:?} vs plain {rp:?}");
        }
    }

    #[test]
    fn split_counts_add_up() {
        let robot = tables().pop().unwrap().1;
        let mut g = Graph::new();
        let mut param = table_parameters(&robot, &mut g, true);
        let out = dynamics(&robot, &mut g, &mut param).outputs();
        let (run, par) = count_split(&g, &out);
        let all = g.count(&out);
        assert_eq!(run.multiplications + par.multiplications, all.multiplications);
        assert_eq!(run.additions + par.additions, all.additions);
        assert_eq!(run.trig, all.trig);
        assert_eq!(par.trig, 0);
    }
}
