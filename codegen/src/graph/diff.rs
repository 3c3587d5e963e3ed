//! Forward-mode differentiation on the expression graph: the derivative of a set of outputs
//! with respect to one input (a joint position or velocity, or a standard parameter), built as
//! new nodes of the same graph.
//!
//! Each node's tangent is formed from its operands' tangents by the rule of its operation, in
//! evaluation order. The derivative nodes reuse the primal nodes (the products `a' b + a b'`
//! read `a` and `b` themselves), and the graph's folding makes every tangent that is
//! structurally zero a literal 0 that costs nothing downstream, so a derivative costs what the
//! robot's structure needs.

use super::{Graph, Id, Input, Node};
use std::collections::HashMap;

/// What to differentiate by: a joint position (through its sine and cosine too), a joint
/// velocity, or a standard parameter (`Input::Parameter`: the torques are linear in them, so
/// their derivatives are the columns of the regressor).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrt {
    Q(usize),
    Qd(usize),
    Parameter(usize),
}

/// `d outputs / d wrt`, one node per output.
pub fn derivative(g: &mut Graph, outputs: &[Id], wrt: Wrt) -> Vec<Id> {
    let order = g.reachable(outputs);
    let mut tangent = std::collections::HashMap::with_capacity(order.len());
    for id in order {
        let d = tangent_of(g, id, wrt, &tangent);
        tangent.insert(id, d);
    }
    outputs.iter().map(|o| tangent[o]).collect()
}

/// The tangent of node `id`, its operands' tangents known.
fn tangent_of(g: &mut Graph, id: Id, wrt: Wrt, tangent: &std::collections::HashMap<Id, Id>) -> Id {
    let t = |x: &Id| tangent[x];
    match g.node(id) {
        Node::Lit(_) | Node::Sign(_) => g.zero(),
        Node::Input(input) => input_tangent(g, input, wrt),
        Node::Add(a, b) => g.add(t(&a), t(&b)),
        Node::Sub(a, b) => g.sub(t(&a), t(&b)),
        Node::Neg(a) => g.neg(t(&a)),
        Node::Mul(a, b) => {
            let (x, y) = (g.mul(t(&a), b), g.mul(a, t(&b)));
            g.add(x, y)
        }
        // (a / b)' = (a' - (a / b) b') (1 / b), with 1 / b the node itself when a = 1 (the
        // pivots' reciprocals of a factorization), so that a derivative adds no division.
        Node::Div(a, b) => {
            let qb = g.mul(id, t(&b));
            let top = g.sub(t(&a), qb);
            let reciprocal = if g.literal(a) == Some(1.0) {
                id
            } else {
                let one = g.one();
                g.div(one, b)
            };
            g.mul(top, reciprocal)
        }
    }
}

/// Reverse mode for functions linear in the standard parameters (the joint torques): `[o][k]` =
/// `d outputs[o] / d Input::Parameter(parameters[k])`; see [`gradients`].
pub fn parameter_gradients(g: &mut Graph, outputs: &[Id], parameters: &[usize]) -> Vec<Vec<Id>> {
    let wrt: Vec<Wrt> = parameters.iter().map(|&p| Wrt::Parameter(p)).collect();
    gradients(g, outputs, &wrt)
}

/// Reverse mode: `[o][k]` = `d outputs[o] / d wrt[k]`. One backward sweep per output carries its
/// adjoint only through the nodes that depend on what is differentiated by, so that the sweeps
/// share everything else (for the torques' parameter gradient: a joint's axis carried out to
/// each link, once for all the link's parameters, where forward mode repeats the backward
/// recursion per parameter). Few outputs and many inputs is where it wins.
pub fn gradients(g: &mut Graph, outputs: &[Id], wrt: &[Wrt]) -> Vec<Vec<Id>> {
    let order = g.reachable(outputs);
    let mut depends = vec![false; g.len()];
    for &id in &order {
        depends[id.0 as usize] = match g.node(id) {
            Node::Input(input) => leaf(input).is_some_and(|w| wrt.contains(&w)),
            node => node.operands().any(|x| depends[x.0 as usize]),
        };
    }
    outputs
        .iter()
        .map(|&o| {
            let mut adjoint: HashMap<Id, Id> = HashMap::new();
            let mut found: HashMap<Wrt, Id> = HashMap::new();
            adjoint.insert(o, g.one());
            for &id in order.iter().rev() {
                let Some(&a) = adjoint.get(&id).filter(|_| depends[id.0 as usize]) else { continue };
                sweep_node(g, id, a, &depends, &mut adjoint, &mut found);
            }
            wrt.iter().map(|w| found.get(w).copied().unwrap_or_else(|| g.zero())).collect()
        })
        .collect()
}

/// What an input is differentiated as: a sine or cosine of `q_i` through `q_i`.
fn leaf(input: Input) -> Option<Wrt> {
    match input {
        Input::Q(i) | Input::Sin(i) | Input::Cos(i) => Some(Wrt::Q(i)),
        Input::Qd(i) => Some(Wrt::Qd(i)),
        Input::Parameter(p) => Some(Wrt::Parameter(p)),
        _ => None,
    }
}

/// Adds `v` to the adjoint of `x` (kept per key).
fn accumulate<K: std::hash::Hash + Eq>(g: &mut Graph, map: &mut HashMap<K, Id>, x: K, v: Id) {
    let sum = match map.get(&x) {
        Some(&old) => g.add(old, v),
        None => v,
    };
    map.insert(x, sum);
}

/// Passes node `id`'s adjoint `a` to its operands that depend on what is differentiated by.
fn sweep_node(g: &mut Graph, id: Id, a: Id, depends: &[bool], adjoint: &mut HashMap<Id, Id>, found: &mut HashMap<Wrt, Id>) {
    let mut pass = |g: &mut Graph, x: Id, v: Id| {
        if depends[x.0 as usize] {
            accumulate(g, adjoint, x, v);
        }
    };
    match g.node(id) {
        Node::Input(input) => {
            let Some(w) = leaf(input) else { return };
            let v = match input {
                Input::Sin(i) => {
                    let c = g.input(Input::Cos(i));
                    g.mul(a, c)
                }
                Input::Cos(i) => {
                    let s = g.input(Input::Sin(i));
                    let t = g.mul(a, s);
                    g.neg(t)
                }
                _ => a,
            };
            accumulate(g, found, w, v);
        }
        Node::Add(x, y) => {
            pass(g, x, a);
            pass(g, y, a);
        }
        Node::Sub(x, y) => {
            pass(g, x, a);
            let minus = g.neg(a);
            pass(g, y, minus);
        }
        Node::Neg(x) => {
            let minus = g.neg(a);
            pass(g, x, minus);
        }
        Node::Mul(x, y) => {
            if depends[x.0 as usize] {
                let v = g.mul(a, y);
                pass(g, x, v);
            }
            if depends[y.0 as usize] {
                let v = g.mul(a, x);
                pass(g, y, v);
            }
        }
        // d(x / y) = (dx - (x / y) dy) / y: with v = a / y, x gets v and y gets -v (x / y).
        Node::Div(x, y) => {
            let v = g.div(a, y);
            if depends[y.0 as usize] {
                let t = g.mul(v, id);
                let minus = g.neg(t);
                pass(g, y, minus);
            }
            pass(g, x, v);
        }
        Node::Lit(_) | Node::Sign(_) => {}
    }
}

fn input_tangent(g: &mut Graph, input: Input, wrt: Wrt) -> Id {
    match (input, wrt) {
        (Input::Q(i), Wrt::Q(j)) | (Input::Qd(i), Wrt::Qd(j)) | (Input::Parameter(i), Wrt::Parameter(j)) if i == j => g.one(),
        (Input::Sin(i), Wrt::Q(j)) if i == j => g.input(Input::Cos(i)),
        (Input::Cos(i), Wrt::Q(j)) if i == j => {
            let s = g.input(Input::Sin(i));
            g.neg(s)
        }
        _ => g.zero(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reverse mode gives forward mode's derivatives (through sin, cos, products and quotients)
    /// and the parameters' coefficients of a linear form.
    #[test]
    fn reverse_mode_agrees_with_forward_mode() {
        let mut g = Graph::new();
        let (q0, s0, c1, qd1) = (g.input(Input::Q(0)), g.input(Input::Sin(0)), g.input(Input::Cos(1)), g.input(Input::Qd(1)));
        let (p0, p1) = (g.input(Input::Parameter(0)), g.input(Input::Parameter(1)));
        let (a, b) = (g.mul(s0, c1), g.mul(qd1, q0));
        let one = g.one();
        let bottom = g.add(one, b);
        let f = g.div(a, bottom);
        let (u, v) = (g.mul(p0, f), g.mul(p1, qd1));
        let h = g.sub(u, v);
        let wrt = [Wrt::Q(0), Wrt::Q(1), Wrt::Qd(1), Wrt::Parameter(0), Wrt::Parameter(1)];
        let reverse = gradients(&mut g, &[f, h], &wrt);
        let value = |i: Input| match i {
            Input::Q(j) => [0.7, -0.4][j],
            Input::Qd(j) => [0.0, 1.3][j],
            Input::Sin(j) => [0.7f64, -0.4][j].sin(),
            Input::Cos(j) => [0.7f64, -0.4][j].cos(),
            Input::Parameter(k) => [2.0, -3.0][k],
            _ => f64::NAN,
        };
        for (row, output) in reverse.iter().zip([f, h]) {
            for (&w, &r) in wrt.iter().zip(row) {
                let forward = match w {
                    Wrt::Parameter(_) => None,
                    w => Some(derivative(&mut g, &[output], w)[0]),
                };
                let got = g.eval(&[r], &value)[0];
                let want = match (forward, w) {
                    (Some(d), _) => g.eval(&[d], &value)[0],
                    (None, Wrt::Parameter(0)) if output == h => g.eval(&[f], &value)[0],
                    (None, Wrt::Parameter(1)) if output == h => -1.3,
                    (None, _) => 0.0,
                };
                assert!((got - want).abs() < 1e-14, "{w:?}: reverse {got} vs {want}");
            }
        }
    }

    /// d/dq (s^2 q / (1 + c)) against a central difference.
    #[test]
    fn products_quotients_and_trigonometric_inputs() {
        let mut g = Graph::new();
        let (q, s, c) = (g.input(Input::Q(0)), g.input(Input::Sin(0)), g.input(Input::Cos(0)));
        let (one, ss) = (g.one(), g.mul(s, s));
        let (top, bottom) = (g.mul(ss, q), g.add(one, c));
        let f = g.div(top, bottom);
        let df = derivative(&mut g, &[f], Wrt::Q(0));
        let value = |x: f64| {
            move |i: Input| match i {
                Input::Q(_) => x,
                Input::Sin(_) => x.sin(),
                Input::Cos(_) => x.cos(),
                _ => f64::NAN,
            }
        };
        let x = 0.7;
        let h = 1e-6;
        let numeric = (g.eval(&[f], &value(x + h))[0] - g.eval(&[f], &value(x - h))[0]) / (2.0 * h);
        let exact = g.eval(&df, &value(x))[0];
        assert!((exact - numeric).abs() < 1e-8, "{exact} vs {numeric}");
        // Nothing depends on qd: a literal zero.
        let by_velocity = derivative(&mut g, &[f], Wrt::Qd(0))[0];
        assert!(g.is_zero(by_velocity));
    }
}
