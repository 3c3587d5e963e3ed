//! The derivatives of the inverse dynamics, `dtau/dq` and `dtau/dqd`, by differentiating
//! `tau = A(q) qdd + b(q, qd) + g(q)` on the graph (`graph::diff`); `dtau/dqdd` is A itself.

use super::Dynamics;
use crate::graph::diff::{Wrt, derivative};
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

/// `(dtau/dq, dtau/dqd)`, each `[i][j] = d tau_i / d x_j`.
pub fn rnea_derivatives(g: &mut Graph, dynamics: &Dynamics) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let tau = inverse_dynamics(g, dynamics);
    let n = tau.len();
    let jacobian = |g: &mut Graph, wrt: fn(usize) -> Wrt| {
        let columns: Vec<Vec<Id>> = (0..n).map(|j| derivative(g, &tau, wrt(j))).collect();
        (0..n).map(|i| (0..n).map(|j| columns[j][i]).collect()).collect()
    };
    (jacobian(g, Wrt::Q), jacobian(g, Wrt::Qd))
}
