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

/// What to differentiate by: a joint position (through its sine and cosine too), a joint
/// velocity, or a standard parameter (`Input::Parameter`: the torques are linear in them, so
/// their derivatives are the columns of the regressor).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
/// d outputs[o] / d `Input::Parameter(parameters[k])`. One backward sweep per output carries its
/// adjoint only through the nodes that depend on a parameter, so that the sweeps share the
/// parameter-free nodes (a joint's axis carried out to each link) instead of repeating them
/// per parameter as forward mode would. A parameter in a denominator (not linear) gives NaN.
pub fn parameter_gradients(g: &mut Graph, outputs: &[Id], parameters: &[usize]) -> Vec<Vec<Id>> {
    let order = g.reachable(outputs);
    let mut depends = vec![false; g.len()];
    for &id in &order {
        depends[id.0 as usize] = match g.node(id) {
            Node::Input(Input::Parameter(_)) => true,
            node => node.operands().any(|x| depends[x.0 as usize]),
        };
    }
    outputs
        .iter()
        .map(|&o| {
            let mut adjoint: std::collections::HashMap<Id, Id> = std::collections::HashMap::new();
            let mut found = std::collections::HashMap::new();
            adjoint.insert(o, g.one());
            for &id in order.iter().rev() {
                let Some(&a) = adjoint.get(&id).filter(|_| depends[id.0 as usize]) else { continue };
                sweep_node(g, id, a, &depends, &mut adjoint, &mut found);
            }
            parameters.iter().map(|p| found.get(p).copied().unwrap_or_else(|| g.zero())).collect()
        })
        .collect()
}

/// Passes node `id`'s adjoint `a` to its operands that depend on a parameter.
fn sweep_node(
    g: &mut Graph,
    id: Id,
    a: Id,
    depends: &[bool],
    adjoint: &mut std::collections::HashMap<Id, Id>,
    found: &mut std::collections::HashMap<usize, Id>,
) {
    let mut pass = |g: &mut Graph, x: Id, v: Id| {
        if depends[x.0 as usize] {
            let sum = match adjoint.get(&x) {
                Some(&old) => g.add(old, v),
                None => v,
            };
            adjoint.insert(x, sum);
        }
    };
    match g.node(id) {
        Node::Input(Input::Parameter(p)) => {
            found.insert(p, a);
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
        Node::Div(x, y) => {
            if depends[y.0 as usize] {
                let nan = g.lit(f64::NAN);
                pass(g, y, nan);
            }
            let v = g.div(a, y);
            pass(g, x, v);
        }
        Node::Lit(_) | Node::Input(_) | Node::Sign(_) => {}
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
