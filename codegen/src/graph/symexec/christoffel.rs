//! B(q) and C(q) on the graph, from the Newton-Euler bias at unit joint velocities: b(q, qd) is
//! a quadratic form in qd, `b = B [qd qd] + C [qd^2]`, so `C[:, j] = b(q, e_j)` and
//! `B[:, (j, k)] = b(q, e_j + e_k) - b(q, e_j) - b(q, e_k)`. Literal velocities fold away most of
//! each pass; no expansion, so the cost grows polynomially with the joint count.

use super::chain::Chain;
use super::inertia::link_inertias;
use super::rnea::rnea_bias;
use crate::graph::{Graph, Id};
use crate::model::Robot;
use crate::parameters::{LinkParameter, PER_LINK};

/// `(B, C)` as graph nodes: B is n x n(n-1)/2 in the pair order (1,2), (1,3), ..., C is n x n.
pub fn coriolis_and_centrifugal(
    robot: &Robot,
    g: &mut Graph,
    param: &mut dyn FnMut(usize, LinkParameter) -> Id,
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let n = robot.dof();
    let params: Vec<[Id; PER_LINK]> = (0..n).map(|i| LinkParameter::ALL.map(|p| param(i, p))).collect();
    let reference = Chain::new(robot, g);
    let links = link_inertias(g, &reference, &params, true);
    let bias_at = |g: &mut Graph, moving: &[usize]| -> Vec<Id> {
        let qd: Vec<Id> = (0..n).map(|i| if moving.contains(&i) { g.one() } else { g.zero() }).collect();
        let chain = Chain::with_velocities(robot, g, &qd);
        rnea_bias(g, &chain, &links)
    };
    let single: Vec<Vec<Id>> = (0..n).map(|j| bias_at(g, &[j])).collect();
    let centrifugal = (0..n).map(|i| (0..n).map(|j| single[j][i]).collect()).collect();
    let mut columns = Vec::new();
    for (j, k) in crate::numeric::christoffel::pairs_dyn(n) {
        let both = bias_at(g, &[j, k]);
        columns.push(
            (0..n)
                .map(|i| {
                    let (s, sj) = (both[i], single[j][i]);
                    let d = g.sub(s, sj);
                    g.sub(d, single[k][i])
                })
                .collect::<Vec<Id>>(),
        );
    }
    let coriolis = (0..n).map(|i| columns.iter().map(|c| c[i]).collect()).collect();
    (coriolis, centrifugal)
}
