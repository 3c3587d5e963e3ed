//! The expression graph that generated code is built from, and the recursive algorithms
//! executed symbolically on it ([`symexec`]).
//!
//! Every node is hash-consed, so an expression built twice is one node (common-subexpression
//! elimination by construction), and the constructors fold constants and propagate zeros and
//! ones, so that structure known at generation time (a zero D-H length, a right-angle twist, a
//! vanishing inertia constant) costs nothing at run time. Nodes are created after their operands,
//! so the node list is already in evaluation order.

pub mod diff;
pub mod lanes;
pub mod symexec;

use std::collections::{HashMap, HashSet};

/// Index of a node in its [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

/// A run-time input of a generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Input {
    /// Joint position `q[i]` (used directly by prismatic joints).
    Q(usize),
    /// Joint velocity `qd[i]`.
    Qd(usize),
    /// Joint acceleration `qdd[i]`.
    Qdd(usize),
    /// Joint torque `tau[i]` (force for a prismatic joint).
    Tau(usize),
    /// `sin(q[i])`, `cos(q[i])`, evaluated once per call.
    Sin(usize),
    Cos(usize),
    /// A field of the generated `Constants` struct, by its slot in the constant table (the AKB
    /// backend's combined constants and their variants).
    Constant(usize),
    /// A standard inertial parameter by its flat index ([`crate::parameters::index`]): the fused
    /// backend's run-time parameters, also fields of `Constants`.
    Parameter(usize),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A literal, stored by its bits so that nodes can be hashed.
    Lit(u64),
    Input(Input),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    /// -1, 0 or 1: the sign of the operand, 0 at 0 (Coulomb friction at rest).
    Sign(Id),
}

impl Node {
    /// The operands of an operation; none for a literal or an input.
    pub fn operands(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => (Some(a), Some(b)),
            Node::Neg(a) | Node::Sign(a) => (Some(a), None),
            Node::Lit(_) | Node::Input(_) => (None, None),
        };
        a.into_iter().chain(b)
    }

    /// Whether the node is an operation (not a literal or an input).
    pub fn is_operation(&self) -> bool {
        !matches!(self, Node::Lit(_) | Node::Input(_))
    }
}

/// Operation counts of a set of outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct OpCount {
    pub multiplications: usize,
    /// Additions, subtractions, negations and sign selections.
    pub additions: usize,
    pub divisions: usize,
    /// sin/cos evaluations (a `sin_cos` pair counts as two).
    pub trig: usize,
}

impl OpCount {
    /// Counts one node.
    pub fn add(&mut self, node: Node) {
        match node {
            Node::Mul(..) => self.multiplications += 1,
            Node::Div(..) => self.divisions += 1,
            Node::Add(..) | Node::Sub(..) | Node::Neg(..) | Node::Sign(..) => self.additions += 1,
            Node::Input(Input::Sin(_) | Input::Cos(_)) => self.trig += 1,
            Node::Lit(_) | Node::Input(_) => {}
        }
    }

    /// Arithmetic operations (multiplications, additions, divisions), as AKB count them.
    pub fn arithmetic(&self) -> usize {
        self.multiplications + self.additions + self.divisions
    }
}

#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    memo: HashMap<Node, Id>,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.0 as usize]
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    fn intern(&mut self, n: Node) -> Id {
        if let Some(&id) = self.memo.get(&n) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(n);
        self.memo.insert(n, id);
        id
    }

    /// The literal value of a node, if it is one.
    pub fn literal(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Lit(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    pub fn lit(&mut self, v: f64) -> Id {
        // One zero: -0.0 and 0.0 are the same for generated arithmetic.
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Lit(v.to_bits()))
    }

    pub fn zero(&mut self) -> Id {
        self.lit(0.0)
    }

    pub fn one(&mut self) -> Id {
        self.lit(1.0)
    }

    pub fn input(&mut self, i: Input) -> Id {
        self.intern(Node::Input(i))
    }

    pub fn is_zero(&self, id: Id) -> bool {
        self.literal(id) == Some(0.0)
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.literal(a), self.literal(b)) {
            (Some(x), Some(y)) => return self.lit(x + y),
            (Some(0.0), _) => return b,
            (_, Some(0.0)) => return a,
            _ => {}
        }
        // (-a) + (-b) = -(a + b); a + (-b) = a - b; (-a) + b = b - a. Negations stay outside,
        // where a later product or sum absorbs them.
        if let (Node::Neg(na), Node::Neg(nb)) = (self.node(a), self.node(b)) {
            let s = self.add(na, nb);
            return self.neg(s);
        }
        if let Node::Neg(nb) = self.node(b) {
            return self.sub(a, nb);
        }
        if let Node::Neg(na) = self.node(a) {
            return self.sub(b, na);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        match (self.literal(a), self.literal(b)) {
            (Some(x), Some(y)) => return self.lit(x - y),
            (_, Some(0.0)) => return a,
            (Some(0.0), _) => return self.neg(b),
            _ => {}
        }
        if a == b {
            return self.zero();
        }
        if let Node::Neg(nb) = self.node(b) {
            return self.add(a, nb);
        }
        // (-a) - b = -(a + b)
        if let Node::Neg(na) = self.node(a) {
            let s = self.add(na, b);
            return self.neg(s);
        }
        self.intern(Node::Sub(a, b))
    }

    pub fn neg(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Lit(bits) => self.lit(-f64::from_bits(bits)),
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.literal(a), self.literal(b)) {
            (Some(x), Some(y)) => return self.lit(x * y),
            (Some(0.0), _) | (_, Some(0.0)) => return self.zero(),
            (Some(1.0), _) => return b,
            (_, Some(1.0)) => return a,
            (Some(-1.0), _) => return self.neg(b),
            (_, Some(-1.0)) => return self.neg(a),
            _ => {}
        }
        // Pull negations out so that (-a) b and a (-b) share the node a b.
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => return self.mul(x, y),
            (Node::Neg(x), _) => {
                let p = self.mul(x, b);
                return self.neg(p);
            }
            (_, Node::Neg(y)) => {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            _ => {}
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`. Division by a literal becomes a product with its reciprocal only when that is
    /// exact (a power of two), so that results stay bit-identical to the written formula.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.literal(a), self.literal(b)) {
            (Some(x), Some(y)) => return self.lit(x / y),
            (Some(0.0), _) => return self.zero(),
            (_, Some(1.0)) => return a,
            (_, Some(-1.0)) => return self.neg(a),
            (_, Some(y)) if y.is_finite() && y != 0.0 && (1.0 / y) * y == 1.0 && (1.0 / y).log2().fract() == 0.0 => {
                let r = self.lit(1.0 / y);
                return self.mul(a, r);
            }
            _ => {}
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => self.div(x, y),
            (Node::Neg(x), _) => {
                let q = self.div(x, b);
                self.neg(q)
            }
            (_, Node::Neg(y)) => {
                let q = self.div(a, y);
                self.neg(q)
            }
            _ => self.intern(Node::Div(a, b)),
        }
    }

    /// `sign(a)`: -1, 0 or 1.
    pub fn sign(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Lit(bits) => self.lit(sign(f64::from_bits(bits))),
            Node::Neg(x) => {
                let s = self.sign(x);
                self.neg(s)
            }
            _ => self.intern(Node::Sign(a)),
        }
    }

    /// `sum_k terms[k]`, zeros dropped.
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let mut acc = self.zero();
        for t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// `sum_k a[k] * b[k]`.
    pub fn dot(&mut self, a: &[Id], b: &[Id]) -> Id {
        let mut acc = self.zero();
        for (&x, &y) in a.iter().zip(b) {
            let p = self.mul(x, y);
            acc = self.add(acc, p);
        }
        acc
    }

    /// The nodes that `outputs` depend on, in evaluation order.
    pub fn reachable(&self, outputs: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = outputs.to_vec();
        while let Some(id) = stack.pop() {
            let k = id.0 as usize;
            if seen[k] {
                continue;
            }
            seen[k] = true;
            stack.extend(self.nodes[k].operands());
        }
        (0..self.nodes.len()).filter(|&k| seen[k]).map(|k| Id(k as u32)).collect()
    }

    /// The nodes `outputs` need when the `precomputed` nodes are given (as values computed once
    /// per parameter set): reachable without descending into a precomputed node, in evaluation
    /// order, the precomputed nodes themselves included.
    pub fn reachable_given(&self, outputs: &[Id], precomputed: &HashSet<Id>) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = outputs.to_vec();
        while let Some(id) = stack.pop() {
            let k = id.0 as usize;
            if seen[k] {
                continue;
            }
            seen[k] = true;
            if !precomputed.contains(&id) {
                stack.extend(self.nodes[k].operands());
            }
        }
        (0..self.nodes.len()).filter(|&k| seen[k]).map(|k| Id(k as u32)).collect()
    }

    /// Operation counts of everything `outputs` need (each shared node once). Trig inputs count
    /// one evaluation each.
    pub fn count(&self, outputs: &[Id]) -> OpCount {
        self.count_given(outputs, &HashSet::new())
    }

    /// [`Graph::count`] when the `precomputed` nodes are given.
    pub fn count_given(&self, outputs: &[Id], precomputed: &HashSet<Id>) -> OpCount {
        let mut c = OpCount::default();
        for id in self.reachable_given(outputs, precomputed) {
            if !precomputed.contains(&id) {
                c.add(self.node(id));
            }
        }
        c
    }

    /// The longest chain of dependent operations from the inputs to `outputs`.
    pub fn depth(&self, outputs: &[Id]) -> usize {
        self.depth_given(outputs, &HashSet::new())
    }

    /// The longest chain of dependent operations from the inputs to `outputs`, the `precomputed`
    /// nodes given (they, the inputs and the literals are at depth zero): what bounds the
    /// outputs' latency however many operations a processor runs side by side.
    pub fn depth_given(&self, outputs: &[Id], precomputed: &HashSet<Id>) -> usize {
        let mut depth = vec![0usize; self.nodes.len()];
        let mut deepest = 0;
        // Ids are in evaluation order: a node's operands were interned before it.
        for id in self.reachable_given(outputs, precomputed) {
            let node = self.node(id);
            if precomputed.contains(&id) || !node.is_operation() {
                continue;
            }
            let d = 1 + node.operands().map(|x| depth[x.0 as usize]).max().unwrap_or(0);
            depth[id.0 as usize] = d;
            deepest = deepest.max(d);
        }
        deepest
    }

    /// Whether each node depends on nothing but literals, constants and parameters (not on the
    /// joint state), by node index.
    pub fn parameter_only(&self) -> Vec<bool> {
        let mut only = vec![false; self.nodes.len()];
        for (k, node) in self.nodes.iter().enumerate() {
            only[k] = match node {
                Node::Lit(_) | Node::Input(Input::Constant(_) | Input::Parameter(_)) => true,
                Node::Input(_) => false,
                _ => node.operands().all(|x| only[x.0 as usize]),
            };
        }
        only
    }

    /// The parameter-only operations that the run-time part of `outputs` reads (or that are
    /// outputs themselves), in evaluation order: computed once per parameter set, they cost the
    /// per-call code nothing.
    pub fn parameter_frontier(&self, outputs: &[Id]) -> Vec<Id> {
        let only = self.parameter_only();
        let is_op = |id: Id| self.node(id).is_operation();
        let mut frontier = HashSet::new();
        for id in self.reachable(outputs) {
            if !only[id.0 as usize] {
                frontier.extend(self.node(id).operands().filter(|&x| only[x.0 as usize] && is_op(x)));
            }
        }
        frontier.extend(outputs.iter().copied().filter(|&o| only[o.0 as usize] && is_op(o)));
        let mut frontier: Vec<Id> = frontier.into_iter().collect();
        frontier.sort();
        frontier
    }

    /// `outputs` with some inputs replaced by nodes (`replace(input)`, `None` keeps it): the
    /// reachable nodes rebuilt, so that folding and sharing apply to the result.
    pub fn substitute(&mut self, outputs: &[Id], replace: &dyn Fn(Input) -> Option<Id>) -> Vec<Id> {
        let mut new: HashMap<Id, Id> = HashMap::new();
        for id in self.reachable(outputs) {
            let m = |x: Id| new[&x];
            let rebuilt = match self.nodes[id.0 as usize] {
                Node::Lit(_) => id,
                Node::Input(i) => replace(i).unwrap_or(id),
                Node::Add(a, b) => self.add(m(a), m(b)),
                Node::Sub(a, b) => self.sub(m(a), m(b)),
                Node::Mul(a, b) => self.mul(m(a), m(b)),
                Node::Div(a, b) => self.div(m(a), m(b)),
                Node::Neg(a) => self.neg(m(a)),
                Node::Sign(a) => self.sign(m(a)),
            };
            new.insert(id, rebuilt);
        }
        outputs.iter().map(|o| new[o]).collect()
    }

    /// Evaluates `outputs` with the inputs given by `value` (for tests and checks).
    pub fn eval(&self, outputs: &[Id], value: &dyn Fn(Input) -> f64) -> Vec<f64> {
        let mut v = vec![0.0; self.nodes.len()];
        for id in self.reachable(outputs) {
            let k = id.0 as usize;
            v[k] = match self.nodes[k] {
                Node::Lit(bits) => f64::from_bits(bits),
                Node::Input(i) => value(i),
                Node::Add(a, b) => v[a.0 as usize] + v[b.0 as usize],
                Node::Sub(a, b) => v[a.0 as usize] - v[b.0 as usize],
                Node::Mul(a, b) => v[a.0 as usize] * v[b.0 as usize],
                Node::Div(a, b) => v[a.0 as usize] / v[b.0 as usize],
                Node::Neg(a) => -v[a.0 as usize],
                Node::Sign(a) => sign(v[a.0 as usize]),
            };
        }
        outputs.iter().map(|o| v[o.0 as usize]).collect()
    }
}

/// -1, 0 or 1 (NaN stays NaN).
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x * 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Substituting an input rebuilds what depends on it, folding what becomes constant.
    #[test]
    fn substitute_replaces_inputs_and_folds() {
        let mut g = Graph::new();
        let (x, y) = (g.input(Input::Qdd(0)), g.input(Input::Q(1)));
        let f = g.mul(x, y);
        let h = g.add(f, y);
        let two = g.lit(2.0);
        let out = g.substitute(&[h, y], &|i| matches!(i, Input::Qdd(0)).then_some(two));
        assert_eq!(out[1], y, "an input that is not replaced is the same node");
        assert_eq!(g.eval(&out[..1], &|_| 3.0)[0], 9.0);
        let zero = g.zero();
        let out = g.substitute(&[f], &|i| matches!(i, Input::Qdd(0)).then_some(zero));
        assert!(g.is_zero(out[0]), "x y with x = 0 folds to 0");
    }

    #[test]
    fn folding_and_sharing() {
        let mut g = Graph::new();
        let x = g.input(Input::Q(0));
        let y = g.input(Input::Q(1));
        let zero = g.zero();
        let one = g.one();
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.mul(one, x), x);
        assert_eq!(g.add(x, zero), x);
        let xy = g.mul(x, y);
        assert_eq!(g.mul(y, x), xy, "commutative operands share a node");
        let nx = g.neg(x);
        let nxy = g.mul(nx, y);
        assert_eq!(g.neg(nxy), xy, "negation is pulled out of products");
        assert_eq!(g.sub(xy, xy), zero);
        let two = g.lit(2.0);
        let three = g.lit(3.0);
        let six = g.mul(two, three);
        assert_eq!(g.literal(six), Some(6.0));
        let e = g.add(xy, nx);
        assert_eq!(g.node(e), Node::Sub(xy, x));
        assert_eq!(g.count(&[e]), OpCount { multiplications: 1, additions: 1, divisions: 0, trig: 0 });
        let val = g.eval(&[e], &|i| match i {
            Input::Q(0) => 2.0,
            Input::Q(1) => 5.0,
            _ => 0.0,
        });
        assert_eq!(val, vec![8.0]);
    }

    #[test]
    fn parameter_only_parts_are_precomputed() {
        let mut g = Graph::new();
        let (m, h, q) = (g.input(Input::Parameter(0)), g.input(Input::Parameter(1)), g.input(Input::Sin(0)));
        let two = g.lit(2.0);
        let mh = g.mul(two, h);
        let k = g.add(m, mh);
        let out = g.mul(k, q);
        let constant_out = g.add(m, h);
        assert_eq!(g.parameter_frontier(&[out, constant_out]), vec![k, constant_out]);
        let given: HashSet<Id> = [k, constant_out].into_iter().collect();
        assert_eq!(g.count_given(&[out, constant_out], &given).arithmetic(), 1);
        assert_eq!(g.count(&[out, constant_out]).arithmetic(), 4);
    }

    #[test]
    fn depth_is_the_longest_chain_of_operations() {
        let mut g = Graph::new();
        let (x, y, m) = (g.input(Input::Q(0)), g.input(Input::Sin(1)), g.input(Input::Parameter(0)));
        // A chain of three beside a single product: the depth is the chain's.
        let xy = g.mul(x, y);
        let chain = g.add(xy, x);
        let chain = g.mul(chain, chain);
        let single = g.mul(y, m);
        assert_eq!(g.depth(&[chain, single]), 3);
        assert_eq!(g.depth(&[single]), 1);
        assert_eq!(g.depth(&[x, y]), 0, "inputs alone take no operation");
        // A precomputed node starts a chain afresh.
        let two = g.lit(2.0);
        let m2 = g.mul(m, two);
        let scaled = g.mul(m2, x);
        assert_eq!(g.depth(&[scaled]), 2);
        assert_eq!(g.depth_given(&[scaled], &[m2].into_iter().collect()), 1);
    }

    #[test]
    fn division_and_sign() {
        let mut g = Graph::new();
        let x = g.input(Input::Q(0));
        let (one, two, three) = (g.one(), g.lit(2.0), g.lit(3.0));
        assert_eq!(g.div(x, one), x);
        let half = g.div(x, two);
        assert!(matches!(g.node(half), Node::Mul(..)), "x / 2 is the exact product x * 0.5");
        let third = g.div(x, three);
        assert!(matches!(g.node(third), Node::Div(..)), "x / 3 stays a division");
        let nx = g.neg(x);
        let s = g.sign(nx);
        assert!(matches!(g.node(s), Node::Neg(_)));
        let val = g.eval(&[half, third, s], &|_| -6.0);
        assert_eq!(val, vec![-3.0, -2.0, 1.0]);
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(g.count(&[third, s]), OpCount { multiplications: 0, additions: 2, divisions: 1, trig: 0 });
    }
}
