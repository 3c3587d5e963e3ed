//! The fused backend: the recursive algorithms (CRBA, Newton-Euler, the kinematic recursion)
//! executed symbolically on one expression graph, with the standard parameters as run-time
//! inputs and the table's exact zeros as literals (see [`crate::graph::symexec`]).

use super::base::BaseParameters;
use crate::graph::lanes::LaneFunction;
use crate::graph::symexec::{self, Dynamics, Kinematics};
use crate::graph::{Graph, Id};
use crate::model::Robot;
use crate::parameters;

/// Dynamics and kinematics on one graph.
#[derive(Clone, Debug)]
pub struct Fused {
    pub graph: Graph,
    pub dynamics: Dynamics,
    pub kinematics: Kinematics,
    /// `b + g` in one function: the two recursions' sum or one Newton-Euler recursion at
    /// `qdd = 0`, whichever is shorter.
    pub nonlinear_effects: Vec<Id>,
    /// B and C from unit-velocity Newton-Euler passes.
    pub coriolis: Vec<Vec<Id>>,
    pub centrifugal: Vec<Vec<Id>>,
    /// `qdd = A^-1 (tau - b - g)`, from an LDL^T factorization of A or by the articulated-body
    /// algorithm, whichever is shorter (`forward_dynamics_methods`), and `A^-1` from the
    /// factorization.
    pub forward_dynamics: Vec<Id>,
    pub forward_dynamics_methods: ForwardDynamicsMethods,
    pub mass_matrix_inverse: Vec<Vec<Id>>,
    /// `dtau/dq` and `dtau/dqd` of `tau = A qdd + b + g`, by differentiation on the graph.
    pub dtau_dq: Vec<Vec<Id>>,
    pub dtau_dqd: Vec<Vec<Id>>,
    /// `dqdd/dq` and `dqdd/dqd` of the forward dynamics (`dqdd/dtau` is A^-1).
    pub dqdd_dq: Vec<Vec<Id>>,
    pub dqdd_dqd: Vec<Vec<Id>>,
    /// The same derivatives by forward mode in lanes (`graph::lanes`), the shortest way.
    pub rnea_lanes: LaneFunction,
    pub forward_dynamics_lanes: LaneFunction,
    /// The standard parameters that are run-time inputs ([`symexec::is_live`]; the others are
    /// literal zeros).
    pub live: Vec<usize>,
    /// The base parameters and the regressor `tau = Y_b(q, qd, qdd) beta`.
    pub base: BaseParameters,
}

impl Fused {
    pub fn build(robot: &Robot) -> Fused {
        let mut graph = Graph::new();
        let mut param = symexec::table_parameters(robot, &mut graph, true);
        let dynamics = symexec::dynamics(robot, &mut graph, &mut param);
        let kinematics = symexec::kinematics(robot, &mut graph);
        let (coriolis, centrifugal) = symexec::coriolis_and_centrifugal(robot, &mut graph, &mut param);
        let crba_tau = symexec::inverse_dynamics(&mut graph, &dynamics);
        let recursive_tau = symexec::inverse_dynamics_recursive(robot, &mut graph, &mut param);
        // b + g: the two recursions summed or one Newton-Euler pass at rest, whichever is
        // shortest on its own and, separately, beside A in the forward dynamics.
        let candidates = nonlinear_effects_candidates(&mut graph, &dynamics, &recursive_tau);
        let runtime = symexec::runtime_operations;
        let nonlinear_effects = candidates.iter().min_by_key(|h| runtime(&graph, h)).cloned().unwrap_or_default();
        let factorizations = candidates.map(|h| symexec::forward_dynamics(&mut graph, &dynamics.mass_matrix, &h));
        // A^-1 does not depend on the right-hand side: both factorizations give the same nodes.
        let [(by_sum, mass_matrix_inverse), (by_pass, _)] = factorizations;
        let factored = if runtime(&graph, &by_pass) < runtime(&graph, &by_sum) { by_pass } else { by_sum };
        let articulated = symexec::forward_dynamics_articulated(robot, &mut graph, &mut param);
        let forward_dynamics_methods =
            ForwardDynamicsMethods { factorization: runtime(&graph, &factored), articulated_body: runtime(&graph, &articulated) };
        let forward_dynamics =
            if forward_dynamics_methods.articulated_body < forward_dynamics_methods.factorization { articulated } else { factored };
        // Derivatives: forward or reverse mode, of the CRBA torques or of one Newton-Euler
        // recursion, whichever is shortest for this robot.
        let candidates = [
            symexec::forward_mode(&mut graph, &crba_tau),
            symexec::forward_mode(&mut graph, &recursive_tau),
            symexec::reverse_mode(&mut graph, &recursive_tau),
            symexec::reverse_mode(&mut graph, &crba_tau),
        ];
        let (dtau_dq, dtau_dqd) = shortest(&graph, candidates);
        // The forward dynamics' derivatives: differentiated through the LDL^T solve, or -A^-1
        // times the inverse dynamics' partials at qdd, whichever is shortest.
        let partials = (dtau_dq.clone(), dtau_dqd.clone());
        let through_inverse =
            symexec::forward_dynamics_derivatives_from_inverse(&mut graph, partials, &forward_dynamics, &mass_matrix_inverse);
        let candidates =
            [symexec::forward_mode(&mut graph, &forward_dynamics), symexec::reverse_mode(&mut graph, &forward_dynamics), through_inverse];
        let (dqdd_dq, dqdd_dqd) = shortest(&graph, candidates);
        let candidates = [symexec::lanes_inverse(&mut graph, &recursive_tau), symexec::lanes_inverse(&mut graph, &crba_tau)];
        let rnea_lanes = cheapest(&graph, candidates);
        let candidates = [
            symexec::lanes_forward_from_inverse(&mut graph, &recursive_tau, &forward_dynamics, &mass_matrix_inverse),
            symexec::lanes_forward_from_inverse(&mut graph, &crba_tau, &forward_dynamics, &mass_matrix_inverse),
            symexec::lanes_forward(&mut graph, &forward_dynamics, &mass_matrix_inverse),
        ];
        let forward_dynamics_lanes = cheapest(&graph, candidates);
        let live = (0..robot.dof() * parameters::PER_LINK)
            .filter(|&k| {
                let (link, p) = parameters::split(k);
                symexec::is_live(robot, link, p)
            })
            .collect();
        let base = BaseParameters::find(robot, &mut graph, &recursive_tau);
        Fused {
            graph,
            dynamics,
            kinematics,
            nonlinear_effects,
            coriolis,
            centrifugal,
            forward_dynamics,
            forward_dynamics_methods,
            mass_matrix_inverse,
            dtau_dq,
            dtau_dqd,
            dqdd_dq,
            dqdd_dqd,
            rnea_lanes,
            forward_dynamics_lanes,
            live,
            base,
        }
    }

    /// The lane function computing a catalogue function, where lanes compute it.
    pub fn lanes(&self, function: &str) -> Option<&LaneFunction> {
        match function {
            "rnea_derivatives" => Some(&self.rnea_lanes),
            "forward_dynamics_derivatives" => Some(&self.forward_dynamics_lanes),
            _ => None,
        }
    }

    /// The graph nodes of a quantity this backend knows, row-major.
    pub fn quantity(&self, name: &str) -> Option<Vec<Id>> {
        let (d, k) = (&self.dynamics, &self.kinematics);
        Some(match name {
            "mass_matrix" => d.mass_matrix.iter().flatten().copied().collect(),
            "bias" => d.bias.clone(),
            "gravity" => d.gravity.clone(),
            "nonlinear_effects" => self.nonlinear_effects.clone(),
            "coriolis_matrix" => self.coriolis.iter().flatten().copied().collect(),
            "centrifugal_matrix" => self.centrifugal.iter().flatten().copied().collect(),
            "qdd" => self.forward_dynamics.clone(),
            "mass_matrix_inverse" => self.mass_matrix_inverse.iter().flatten().copied().collect(),
            "dtau_dq" => self.dtau_dq.iter().flatten().copied().collect(),
            "dtau_dqd" => self.dtau_dqd.iter().flatten().copied().collect(),
            "dqdd_dq" => self.dqdd_dq.iter().flatten().copied().collect(),
            "dqdd_dqd" => self.dqdd_dqd.iter().flatten().copied().collect(),
            "dqdd_dtau" => self.mass_matrix_inverse.iter().flatten().copied().collect(),
            "position" => k.position.to_vec(),
            "rotation" => k.rotation.iter().flatten().copied().collect(),
            "jacobian" => (0..6).flat_map(|r| k.jacobian.iter().map(move |column| column[r])).collect(),
            "jdot_qdot" => k.jdot_qdot.to_vec(),
            "regressor" => self.base.regressor.iter().flatten().copied().collect(),
            _ => return None,
        })
    }
}

/// Run-time operations of `qdd` by each method: A, b and g then an LDL^T solve, or the
/// articulated-body algorithm (which never forms A).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ForwardDynamicsMethods {
    pub factorization: usize,
    pub articulated_body: usize,
}

/// `b + g` two ways: the sum of the bias and gravity recursions (which share the kinematics with
/// A), and the inverse dynamics `tau` with `qdd = 0` (one Newton-Euler pass with gravity as the
/// base's acceleration).
fn nonlinear_effects_candidates(g: &mut Graph, dynamics: &Dynamics, tau: &[Id]) -> [Vec<Id>; 2] {
    let summed = dynamics.nonlinear_effects(g);
    let zero = g.zero();
    let at_rest = g.substitute(tau, &|i| matches!(i, crate::graph::Input::Qdd(_)).then_some(zero));
    [summed, at_rest]
}

/// What one call of a lanes build costs: its run-time scalar operations and its vector
/// instructions, counted alike.
pub fn lanes_operations(g: &Graph, f: &LaneFunction) -> usize {
    symexec::runtime_operations(g, &f.scalars()) + f.vector_operations()
}

/// The lane function of the fewest [`lanes_operations`] (ties: the first).
fn cheapest<const K: usize>(g: &Graph, candidates: [LaneFunction; K]) -> LaneFunction {
    candidates.into_iter().min_by_key(|f| lanes_operations(g, f)).unwrap_or_default()
}

type Jacobians = (Vec<Vec<Id>>, Vec<Vec<Id>>);

/// The pair of Jacobians whose run-time code takes the fewest operations (ties: the first).
fn shortest<const K: usize>(g: &Graph, candidates: [Jacobians; K]) -> Jacobians {
    let cost = |(a, b): &Jacobians| {
        let outputs: Vec<Id> = a.iter().chain(b).flatten().copied().collect();
        symexec::runtime_operations(g, &outputs)
    };
    candidates.into_iter().min_by_key(cost).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Input;
    use crate::graph::lanes::eval_function;

    /// The lanes builds give the scalar derivatives on every fleet robot and on a twisted
    /// 12-joint chain (two programs of eight lanes per Jacobian).
    #[test]
    fn lanes_give_the_scalar_derivatives() {
        let mut robots = crate::fleet::tables();
        let chain = crate::model::synthetic::chain_table(12, true);
        robots.push(("chain-12".to_string(), Robot::from_toml_str(&chain).unwrap().robot));
        for (name, robot) in robots {
            let n = robot.dof();
            let fused = Fused::build(&robot);
            let at = |i: usize, a: f64, b: f64| a + b * (i as f64 * 0.7).sin();
            let values = |a: f64, b: f64| -> Vec<f64> { (0..n).map(|i| at(i, a, b)).collect() };
            let (q, qd, qdd, tau) = (values(0.2, 1.3), values(-0.3, 1.7), values(0.5, 2.0), values(1.0, 9.0));
            let base = symexec::input_values_with_torques(&robot, &q, &qd, &tau);
            let input = |i: Input| match i {
                Input::Qdd(j) => qdd[j],
                other => base(other),
            };
            let flat = |m: &[Vec<Id>]| m.iter().flatten().copied().collect::<Vec<Id>>();
            let rnea = [flat(&fused.dtau_dq), flat(&fused.dtau_dqd)].concat();
            let forward = [flat(&fused.dqdd_dq), flat(&fused.dqdd_dqd), flat(&fused.mass_matrix_inverse)].concat();
            for (what, scalar, lanes) in [("rnea", rnea, &fused.rnea_lanes), ("forward", forward, &fused.forward_dynamics_lanes)] {
                let (want, got) = (fused.graph.eval(&scalar, &input), eval_function(&fused.graph, lanes, &input));
                assert_eq!(want.len(), got.len(), "{name}: {what}");
                let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for (k, (w, g)) in want.iter().zip(&got).enumerate() {
                    assert!((w - g).abs() <= 1e-12 * scale, "{name}: {what} output {k}: lanes {g} against {w}");
                }
            }
        }
    }
}
