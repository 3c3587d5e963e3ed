//! The derivatives of the inverse dynamics, `dtau/dq` and `dtau/dqd` (`dtau/dqdd` being A itself),
//! and of the forward dynamics, by differentiation on the graph (`graph::diff`): forward or
//! reverse mode of any graph of the torques or accelerations, and the forward dynamics' as
//! `-A^-1` times the inverse dynamics' partials. The fused backend keeps the shortest.

use super::Dynamics;
use crate::graph::diff::{Wrt, derivative};
use crate::graph::lanes::{LANES, LaneFunction, LaneOp, LaneOutput, LaneProgram, Vector, lane_jacobian};
use crate::graph::{Graph, Id, Input};

/// `tau(q, qd, qdd)` with `qdd` as inputs.
pub fn inverse_dynamics(g: &mut Graph, dynamics: &Dynamics) -> Vec<Id> {
    let n = dynamics.bias.len();
    let qdd: Vec<Id> = (0..n).map(|j| g.input(Input::Qdd(j))).collect();
    (0..n)
        .map(|i| {
            let aq = g.dot(&dynamics.mass_matrix[i], &qdd);
            let bg = g.add(dynamics.bias[i], dynamics.gravity[i]);
            g.add(aq, bg)
        })
        .collect()
}

/// `(dtau/dq, dtau/dqd)` of torques `tau` (any graph of them) by forward mode, each `[i][j] = d
/// tau_i / d x_j`.
pub fn forward_mode(g: &mut Graph, tau: &[Id]) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    (jacobian(g, tau, Wrt::Q), jacobian(g, tau, Wrt::Qd))
}

/// The same by reverse mode: one sweep per torque.
pub fn reverse_mode(g: &mut Graph, tau: &[Id]) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let n = tau.len();
    let wrt: Vec<Wrt> = (0..n).map(Wrt::Q).chain((0..n).map(Wrt::Qd)).collect();
    let rows = crate::graph::diff::gradients(g, tau, &wrt);
    let dq = rows.iter().map(|r| r[..n].to_vec()).collect();
    let dqd = rows.iter().map(|r| r[n..].to_vec()).collect();
    (dq, dqd)
}

/// `[i][j] = d f_i / d x_j` with `x_j = wrt(j)`.
fn jacobian(g: &mut Graph, f: &[Id], wrt: fn(usize) -> Wrt) -> Vec<Vec<Id>> {
    let n = f.len();
    let columns: Vec<Vec<Id>> = (0..n).map(|j| derivative(g, f, wrt(j))).collect();
    (0..n).map(|i| (0..n).map(|j| columns[j][i]).collect()).collect()
}

/// `(dqdd/dq, dqdd/dqd)` as `-A^-1 dtau/dx` at `qdd` = the forward dynamics (the route of
/// Carpentier & Mansard's analytical ABA derivatives): `dtau` are the inverse dynamics' partials
/// with the accelerations as `Input::Qdd` inputs, `qdd` the forward dynamics' nodes substituted
/// for them, `inverse` A^-1.
pub fn forward_dynamics_derivatives_from_inverse(
    g: &mut Graph,
    (dq, dqd): (Vec<Vec<Id>>, Vec<Vec<Id>>),
    qdd: &[Id],
    inverse: &[Vec<Id>],
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let n = qdd.len();
    let at_qdd = |m: Vec<Vec<Id>>, g: &mut Graph| -> Vec<Vec<Id>> {
        let flat: Vec<Id> = m.into_iter().flatten().collect();
        at_accelerations(g, &flat, qdd).chunks(n.max(1)).map(<[Id]>::to_vec).collect()
    };
    let (dq, dqd) = (at_qdd(dq, g), at_qdd(dqd, g));
    let times = |g: &mut Graph, d: &[Vec<Id>]| -> Vec<Vec<Id>> {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let column: Vec<Id> = (0..n).map(|k| d[k][j]).collect();
                        let sum = g.dot(&inverse[i], &column);
                        g.neg(sum)
                    })
                    .collect()
            })
            .collect()
    };
    (times(g, &dq), times(g, &dqd))
}

/// `(dtau/dq, dtau/dqd)` of torques `tau` by forward mode in lanes ([`crate::graph::lanes`]):
/// the outputs `dtau_dq` then `dtau_dqd`, row-major.
pub fn lanes_inverse(g: &mut Graph, tau: &[Id]) -> LaneFunction {
    let n = tau.len();
    let mut f = LaneFunction::default();
    let dq = lane_jacobian(g, &mut f, tau, &(0..n).map(Wrt::Q).collect::<Vec<_>>());
    let dqd = lane_jacobian(g, &mut f, tau, &(0..n).map(Wrt::Qd).collect::<Vec<_>>());
    f.outputs = dq.into_iter().chain(dqd).collect();
    f
}

/// `(dqdd/dq, dqdd/dqd, dqdd/dtau)` of accelerations `qdd` by forward mode in lanes, `inverse`
/// (A^-1) the last.
pub fn lanes_forward(g: &mut Graph, qdd: &[Id], inverse: &[Vec<Id>]) -> LaneFunction {
    let mut f = lanes_inverse(g, qdd);
    f.outputs.extend(inverse.iter().flatten().map(|&id| LaneOutput::Scalar(id)));
    f
}

/// The same as `-A^-1` times the inverse dynamics' partials (the lanes of [`lanes_inverse`] of
/// `tau`, with `Input::Qdd`) at `qdd` = the forward dynamics' nodes: each row of the result one
/// vector sum of six lanes' vectors.
pub fn lanes_forward_from_inverse(g: &mut Graph, tau: &[Id], qdd: &[Id], inverse: &[Vec<Id>]) -> LaneFunction {
    let n = qdd.len();
    let mut f = lanes_inverse(g, tau);
    let scalars: Vec<Id> = f.programs.iter().flat_map(LaneProgram::scalars).collect();
    let replaced = at_accelerations(g, &scalars, qdd);
    let at: std::collections::HashMap<Id, Id> = scalars.into_iter().zip(replaced).collect();
    let minus: Vec<Vec<Id>> = inverse.iter().map(|row| row.iter().map(|&x| g.neg(x)).collect()).collect();
    let mut outputs = vec![LaneOutput::Scalar(g.zero()); 2 * n * n];
    for (p, program) in f.programs.iter_mut().enumerate() {
        program.map_scalars(&|id| at.get(&id).copied().unwrap_or(id));
        let tangents = program.outputs.clone();
        let (block, first) = (p / n.div_ceil(LANES), (p % n.div_ceil(LANES)) * LANES);
        for i in 0..n {
            let mut sum: Option<Vector> = None;
            for (k, t) in tangents.iter().enumerate() {
                let Some(t) = *t else { continue };
                sum = Some(program.push(match sum {
                    None => LaneOp::Scale(t, minus[i][k]),
                    Some(s) => LaneOp::AddScaled(s, t, minus[i][k]),
                }));
            }
            for lane in 0..LANES.min(n - first) {
                outputs[block * n * n + i * n + first + lane] = LaneOutput::Lane { program: p, vector: sum, lane };
            }
        }
    }
    outputs.extend(inverse.iter().flatten().map(|&id| LaneOutput::Scalar(id)));
    f.outputs = outputs;
    f
}

/// `nodes` with the accelerations' inputs (`Input::Qdd`) replaced by the nodes `qdd`.
fn at_accelerations(g: &mut Graph, nodes: &[Id], qdd: &[Id]) -> Vec<Id> {
    g.substitute(nodes, &|i| match i {
        Input::Qdd(j) => qdd.get(j).copied(),
        _ => None,
    })
}
