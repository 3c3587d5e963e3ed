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
//!   make it a signed permutation, which costs nothing. Where the table's frames are turned about
//!   their axes (CAD exports, URDF `rpy` on every joint), the frames are re-chosen so that only
//!   `Tz(d) Tx(a) Rx(alpha)` is left between joints (`frames`). The joint motion is `Rz(q)` (4
//!   products per vector) or `Tz(q)`. No 6 x 6 matrix is formed.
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
//! - Forward dynamics: an LDL^T of A on the graph (`ldlt`), or Featherstone's articulated-body
//!   algorithm with spatial quantities as pairs of 3-vectors in the joint frames (`aba`); the
//!   generator keeps the shorter (the LDL^T, for every table of the repository: A's structural
//!   zeros make its factor sparse, while the articulated inertias fill in).

mod aba;
mod chain;
mod christoffel;
mod crba;
mod derivatives;
mod frames;
mod inertia;
mod kinematics;
mod ldlt;
mod rnea;
mod vector;

pub use christoffel::coriolis_and_centrifugal;
pub use derivatives::{
    forward_dynamics_derivatives_from_inverse, forward_mode, inverse_dynamics, lanes_forward, lanes_forward_from_inverse, lanes_inverse,
    reverse_mode,
};
pub use kinematics::kinematics;
pub use ldlt::{Ldlt, forward_dynamics};

use crate::graph::{Graph, Id, Input, Node, OpCount};
use crate::model::Robot;
use crate::parameters::{self, LinkParameter, PER_LINK};
use chain::Chain;
use crba::crba_and_gravity;
use inertia::link_inertias;
use rnea::{rnea_bias, rnea_torques};

type V3 = [Id; 3];
type M3 = [[Id; 3]; 3];

/// A `param` closure for [`dynamics`]: `Input::Parameter(parameters::index(link, p))` nodes, created
/// in `g` now, and (with `propagate_zeros`) `lit(0)` for parameters that are exactly zero in the
/// table, so that their structure propagates; see [`is_live`].
pub fn table_parameters(robot: &Robot, g: &mut Graph, propagate_zeros: bool) -> impl FnMut(usize, LinkParameter) -> Id + use<> {
    let ids: Vec<Id> = (0..robot.links.len())
        .flat_map(|link| LinkParameter::ALL.map(|p| (link, p)))
        .map(
            |(link, p)| {
                if propagate_zeros && !is_live(robot, link, p) { g.zero() } else { g.input(Input::Parameter(parameters::index(link, p))) }
            },
        )
        .collect();
    move |link, p| ids[parameters::index(link, p)]
}

/// Whether a standard parameter is a run-time input of the fused functions (rather than a
/// literal zero): every parameter that is non-zero in the table, and every rotor armature,
/// which costs one addition per joint and which identification estimates even where the table
/// gives no rotor.
pub fn is_live(robot: &Robot, link: usize, p: LinkParameter) -> bool {
    p == LinkParameter::Armature || parameters::value(robot, link, p) != 0.0
}

/// The input values for [`Graph::eval`] at state `(q, qd)`: joint values, their sines and
/// cosines, and the parameters of `robot` for `Input::Parameter(parameters::index(..))`.
pub fn input_values(robot: &Robot, q: &[f64], qd: &[f64]) -> impl Fn(Input) -> f64 + use<> {
    input_values_with_torques(robot, q, qd, &[])
}

/// [`input_values`] with the joint torques `tau` too, for forward dynamics (a torque not given
/// is NaN).
pub fn input_values_with_torques(robot: &Robot, q: &[f64], qd: &[f64], tau: &[f64]) -> impl Fn(Input) -> f64 + use<> {
    let params = parameters::values(robot);
    let (q, qd, tau) = (q.to_vec(), qd.to_vec(), tau.to_vec());
    move |input| match input {
        Input::Q(i) => q[i],
        Input::Qd(i) => qd[i],
        Input::Tau(i) => tau.get(i).copied().unwrap_or(f64::NAN),
        // The recursive algorithms here take no accelerations.
        Input::Qdd(_) => f64::NAN,
        Input::Sin(i) => q[i].sin(),
        Input::Cos(i) => q[i].cos(),
        Input::Parameter(k) => params[k],
        // AKB constants are not inputs of the recursive algorithms.
        Input::Constant(_) => f64::NAN,
    }
}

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

    /// `b + g`, entry by entry: the right-hand side's nonlinear effects for
    /// [`forward_dynamics`].
    pub fn nonlinear_effects(&self, g: &mut Graph) -> Vec<Id> {
        self.bias.iter().zip(&self.gravity).map(|(&b, &gr)| g.add(b, gr)).collect()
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

/// The run-time operations of `outputs` (the first part of [`count_split`]): what the generator
/// compares when it chooses between ways to compute the same quantity.
pub fn runtime_operations(g: &Graph, outputs: &[Id]) -> usize {
    count_split(g, outputs).0.arithmetic()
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
            Node::Lit(_) | Node::Input(Input::Constant(_) | Input::Parameter(_)) => false,
            Node::Input(_) => true,
            _ => node.operands().any(|x| runtime[x.0 as usize]),
        };
        runtime[id.0 as usize] = r;
        if r { &mut run } else { &mut param }.add(node);
    }
    (run, param)
}

/// `A`, `b` and `g` of `robot` in `g`, with the inertial parameters given by `param(link, p)`
/// (pass `Input::Constant` nodes, or `lit(0.0)` for parameters that are exactly zero so that
/// they propagate; see [`table_parameters`]). Gravity is the table's, as a literal.
pub fn dynamics(robot: &Robot, g: &mut Graph, param: &mut dyn FnMut(usize, LinkParameter) -> Id) -> Dynamics {
    dynamics_with(robot, g, param, true)
}

/// `tau(q, qd, qdd) = A qdd + b + g` of `robot` by one Newton-Euler recursion (with
/// `Input::Qdd` nodes), the parameters given by `param` as for [`dynamics`]: linear in them,
/// so its gradient with respect to them is the regressor.
pub fn inverse_dynamics_recursive(robot: &Robot, g: &mut Graph, param: &mut dyn FnMut(usize, LinkParameter) -> Id) -> Vec<Id> {
    let chain = Chain::new(robot, g);
    let params: Vec<[Id; PER_LINK]> = (0..chain.len()).map(|i| LinkParameter::ALL.map(|p| param(i, p))).collect();
    let armature: Vec<Id> = params.iter().map(|p| p[LinkParameter::Armature.index()]).collect();
    let links = link_inertias(g, &chain, &params, true);
    let qdd: Vec<Id> = (0..chain.len()).map(|j| g.input(Input::Qdd(j))).collect();
    rnea_torques(g, &chain, &links, &armature, &qdd)
}

/// `qdd = A^-1 (tau - b - g)` of `robot` by the articulated-body algorithm (with `Input::Tau`
/// nodes), the parameters given by `param` as for [`dynamics`]: the alternative to factoring A
/// ([`forward_dynamics`]).
pub fn forward_dynamics_articulated(robot: &Robot, g: &mut Graph, param: &mut dyn FnMut(usize, LinkParameter) -> Id) -> Vec<Id> {
    let chain = Chain::new(robot, g);
    let params: Vec<[Id; PER_LINK]> = (0..chain.len()).map(|i| LinkParameter::ALL.map(|p| param(i, p))).collect();
    let armature: Vec<Id> = params.iter().map(|p| p[LinkParameter::Armature.index()]).collect();
    let links = link_inertias(g, &chain, &params, true);
    aba::articulated_body(g, &chain, &links, &armature)
}

fn dynamics_with(robot: &Robot, g: &mut Graph, param: &mut dyn FnMut(usize, LinkParameter) -> Id, group: bool) -> Dynamics {
    let chain = Chain::new(robot, g);
    let params: Vec<[Id; PER_LINK]> = (0..chain.len()).map(|i| LinkParameter::ALL.map(|p| param(i, p))).collect();
    let armature: Vec<Id> = params.iter().map(|p| p[LinkParameter::Armature.index()]).collect();
    let links = link_inertias(g, &chain, &params, group);
    let (mass_matrix, gravity) = crba_and_gravity(g, &chain, &links, &armature);
    let bias = rnea_bias(g, &chain, &links);
    Dynamics { mass_matrix, bias, gravity }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fleet::tables;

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
