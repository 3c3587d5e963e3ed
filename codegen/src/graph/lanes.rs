//! Forward mode by lanes: the derivatives of a set of outputs with respect to up to [`LANES`]
//! inputs at once, each node's tangent a vector whose lane `k` is its derivative by the `k`-th
//! input.
//!
//! Scalar forward mode ([`super::diff::derivative`]) builds one tangent node per node and
//! direction, and the directions' tangents, though alike in shape, are separate operations:
//! a 6-joint arm's `dtau/dq` repeats each node's rule six times. Here each rule is one vector
//! operation for all the directions, which a CPU with wide vector registers (AVX-512: eight
//! f64) executes as one instruction. What the lanes give up is the scalar mode's folding of the
//! directions that are structurally zero (a joint's angle does not move the links before it):
//! a lane computes its zeros. Where most of a node's directions are live, the vector rule is
//! cheaper all the same.
//!
//! The scalar factors the rules need (a product's operands, a quotient's reciprocal) are nodes
//! of the graph itself, built here when they are new, so that the scalar code computes them
//! with the primal values.

use super::diff::Wrt;
use super::{Graph, Id, Input, Node};

/// The lanes of one vector: eight f64, an AVX-512 register.
pub const LANES: usize = 8;

/// A vector of the program, by its index in [`LaneProgram::ops`].
pub type Vector = usize;

/// One vector operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneOp {
    /// The seed of an input: `value` in lane `lane`, zero elsewhere.
    Seed {
        lane: usize,
        value: Id,
    },
    Add(Vector, Vector),
    Sub(Vector, Vector),
    Neg(Vector),
    /// Every lane times the scalar node.
    Scale(Vector, Id),
    /// `v x + w y`: a product's rule, `a' b + a b'`.
    ScaleSum(Vector, Id, Vector, Id),
    /// `u + v x`: a term of a matrix-vector product.
    AddScaled(Vector, Vector, Id),
}

impl LaneOp {
    /// The vector instructions it takes: a product and a fused multiply-add for `ScaleSum`, one
    /// for the others (a seed: the masked move).
    pub fn operations(&self) -> usize {
        match self {
            LaneOp::ScaleSum(..) => 2,
            _ => 1,
        }
    }
}

/// The vector operations giving the tangents of some outputs, in evaluation order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LaneProgram {
    /// What lane `k` differentiates by.
    pub wrt: Vec<Wrt>,
    pub ops: Vec<LaneOp>,
    /// The tangent of each output; `None` where it is zero in every lane.
    pub outputs: Vec<Option<Vector>>,
}

impl LaneProgram {
    /// Appends an operation; its vector.
    pub fn push(&mut self, op: LaneOp) -> Vector {
        self.ops.push(op);
        self.ops.len() - 1
    }

    /// The program with every scalar it reads replaced by `f` of it.
    pub fn map_scalars(&mut self, f: &dyn Fn(Id) -> Id) {
        for op in &mut self.ops {
            *op = match *op {
                LaneOp::Seed { lane, value } => LaneOp::Seed { lane, value: f(value) },
                LaneOp::Scale(a, x) => LaneOp::Scale(a, f(x)),
                LaneOp::ScaleSum(a, x, b, y) => LaneOp::ScaleSum(a, f(x), b, f(y)),
                LaneOp::AddScaled(a, b, x) => LaneOp::AddScaled(a, b, f(x)),
                other => other,
            };
        }
    }

    /// The scalar nodes the program reads: the code computing them comes first.
    pub fn scalars(&self) -> Vec<Id> {
        let mut seen = std::collections::BTreeSet::new();
        for op in &self.ops {
            match *op {
                LaneOp::Seed { value, .. } | LaneOp::Scale(_, value) => {
                    seen.insert(value);
                }
                LaneOp::ScaleSum(_, x, _, y) => {
                    seen.insert(x);
                    seen.insert(y);
                }
                LaneOp::AddScaled(_, _, x) => {
                    seen.insert(x);
                }
                _ => {}
            }
        }
        seen.into_iter().collect()
    }
}

/// A function whose outputs are scalar nodes or lanes of its programs' vectors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LaneFunction {
    pub programs: Vec<LaneProgram>,
    pub outputs: Vec<LaneOutput>,
}

/// One output of a [`LaneFunction`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneOutput {
    Scalar(Id),
    /// Lane `lane` of vector `vector` of program `program`; zero where `vector` is `None`.
    Lane {
        program: usize,
        vector: Option<Vector>,
        lane: usize,
    },
}

impl LaneFunction {
    /// The scalar nodes the function reads: its programs' and its scalar outputs.
    pub fn scalars(&self) -> Vec<Id> {
        let mut all: std::collections::BTreeSet<Id> = self.programs.iter().flat_map(LaneProgram::scalars).collect();
        all.extend(self.outputs.iter().filter_map(|o| match *o {
            LaneOutput::Scalar(id) => Some(id),
            LaneOutput::Lane { .. } => None,
        }));
        all.into_iter().collect()
    }

    /// The vector operations of all the programs, a sum of products counted by its operations.
    pub fn vector_operations(&self) -> usize {
        self.programs.iter().flat_map(|p| &p.ops).map(LaneOp::operations).sum()
    }
}

/// The Jacobian `[i][j] = d f_i / d wrt_j` by programs of up to [`LANES`] directions, appended
/// to `function`'s programs; the outputs in row-major order.
pub fn lane_jacobian(g: &mut Graph, function: &mut LaneFunction, f: &[Id], wrt: &[Wrt]) -> Vec<LaneOutput> {
    let first = function.programs.len();
    for chunk in wrt.chunks(LANES) {
        let program = forward_lanes(g, f, chunk);
        function.programs.push(program);
    }
    let mut outputs = Vec::with_capacity(f.len() * wrt.len());
    for i in 0..f.len() {
        for j in 0..wrt.len() {
            let program = first + j / LANES;
            outputs.push(LaneOutput::Lane { program, vector: function.programs[program].outputs[i], lane: j % LANES });
        }
    }
    outputs
}

/// Forward mode of `outputs` by the inputs `wrt`, one lane each ([`lane_jacobian`] takes any
/// number, in programs of [`LANES`]).
///
/// # Panics
/// With more than [`LANES`] inputs.
pub fn forward_lanes(g: &mut Graph, outputs: &[Id], wrt: &[Wrt]) -> LaneProgram {
    assert!(wrt.len() <= LANES, "at most {LANES} directions in one lane program");
    let order = g.reachable(outputs);
    let mut program = LaneProgram { wrt: wrt.to_vec(), ..LaneProgram::default() };
    let mut tangent: Vec<Option<Vector>> = vec![None; g.len()];
    for id in order {
        let t = rule(g, id, &tangent, &mut program);
        if tangent.len() < g.len() {
            tangent.resize(g.len(), None);
        }
        tangent[id.0 as usize] = t;
    }
    program.outputs = outputs.iter().map(|o| tangent[o.0 as usize]).collect();
    program
}

/// The tangent of node `id`, its operands' known, pushing the operations it needs.
fn rule(g: &mut Graph, id: Id, tangent: &[Option<Vector>], p: &mut LaneProgram) -> Option<Vector> {
    let t = |x: Id| tangent.get(x.0 as usize).copied().flatten();
    if let Node::Input(input) = g.node(id) {
        let (lane, value) = seed(g, input, &p.wrt)?;
        return Some(p.push(LaneOp::Seed { lane, value }));
    }
    let mut push = |op: LaneOp| Some(p.push(op));
    match g.node(id) {
        Node::Lit(_) | Node::Sign(_) | Node::Input(_) => None,
        Node::Add(a, b) => match (t(a), t(b)) {
            (Some(x), Some(y)) => push(LaneOp::Add(x, y)),
            (x, y) => x.or(y),
        },
        Node::Sub(a, b) => match (t(a), t(b)) {
            (Some(x), Some(y)) => push(LaneOp::Sub(x, y)),
            (Some(x), None) => Some(x),
            (None, Some(y)) => push(LaneOp::Neg(y)),
            (None, None) => None,
        },
        Node::Neg(a) => t(a).and_then(|x| push(LaneOp::Neg(x))),
        Node::Mul(a, b) => match (t(a), t(b)) {
            (Some(x), Some(y)) => push(LaneOp::ScaleSum(x, b, y, a)),
            (Some(x), None) => push(LaneOp::Scale(x, b)),
            (None, Some(y)) => push(LaneOp::Scale(y, a)),
            (None, None) => None,
        },
        // (a / b)' = a' (1 / b) - b' (a / b) (1 / b), with 1 / b the node itself when a = 1.
        Node::Div(a, b) => {
            let reciprocal = if g.literal(a) == Some(1.0) {
                id
            } else {
                let one = g.one();
                g.div(one, b)
            };
            let quotient_over_b = g.mul(id, reciprocal);
            let minus = g.neg(quotient_over_b);
            match (t(a), t(b)) {
                (Some(x), Some(y)) => push(LaneOp::ScaleSum(x, reciprocal, y, minus)),
                (Some(x), None) => push(LaneOp::Scale(x, reciprocal)),
                (None, Some(y)) => push(LaneOp::Scale(y, minus)),
                (None, None) => None,
            }
        }
    }
}

/// The lane an input seeds and its value there: `cos q_i` for `sin q_i`, `-sin q_i` for
/// `cos q_i`, 1 for the variable itself.
fn seed(g: &mut Graph, input: Input, wrt: &[Wrt]) -> Option<(usize, Id)> {
    let (by, value) = match input {
        Input::Q(i) => (Wrt::Q(i), g.one()),
        Input::Qd(i) => (Wrt::Qd(i), g.one()),
        Input::Parameter(i) => (Wrt::Parameter(i), g.one()),
        Input::Sin(i) => (Wrt::Q(i), g.input(Input::Cos(i))),
        Input::Cos(i) => {
            let s = g.input(Input::Sin(i));
            (Wrt::Q(i), g.neg(s))
        }
        _ => return None,
    };
    wrt.iter().position(|&w| w == by).map(|lane| (lane, value))
}

/// The program's values at one point: `[i][k]` = lane `k` of output `i`'s tangent (0 where it
/// is zero), the scalars from `scalar`.
pub fn eval(p: &LaneProgram, scalar: &dyn Fn(Id) -> f64) -> Vec<Vec<f64>> {
    let v = eval_vectors(p, scalar);
    p.outputs.iter().map(|o| (0..p.wrt.len()).map(|k| o.map_or(0.0, |x| v[x][k])).collect()).collect()
}

/// Every vector of the program, lane by lane, as the generated code computes them.
fn eval_vectors(p: &LaneProgram, scalar: &dyn Fn(Id) -> f64) -> Vec<Vec<f64>> {
    let mut v: Vec<[f64; LANES]> = Vec::with_capacity(p.ops.len());
    for op in &p.ops {
        let lanes = |f: &dyn Fn(usize) -> f64| std::array::from_fn(f);
        let x = match *op {
            LaneOp::Seed { lane, value } => lanes(&|k| if k == lane { scalar(value) } else { 0.0 }),
            LaneOp::Add(a, b) => lanes(&|k| v[a][k] + v[b][k]),
            LaneOp::Sub(a, b) => lanes(&|k| v[a][k] - v[b][k]),
            LaneOp::Neg(a) => lanes(&|k| -v[a][k]),
            LaneOp::Scale(a, s) => lanes(&|k| v[a][k] * scalar(s)),
            LaneOp::ScaleSum(a, s, b, r) => lanes(&|k| v[b][k].mul_add(scalar(r), v[a][k] * scalar(s))),
            LaneOp::AddScaled(a, b, s) => lanes(&|k| v[b][k].mul_add(scalar(s), v[a][k])),
        };
        v.push(x);
    }
    v.into_iter().map(|x| x.to_vec()).collect()
}

/// The outputs of `f` at one point (the inputs' values from `value`), in their order.
pub fn eval_function(g: &Graph, f: &LaneFunction, value: &dyn Fn(Input) -> f64) -> Vec<f64> {
    let scalars = f.scalars();
    let values: std::collections::HashMap<Id, f64> = scalars.iter().copied().zip(g.eval(&scalars, value)).collect();
    let scalar = |id: Id| values.get(&id).copied().unwrap_or(f64::NAN);
    let lanes: Vec<Vec<Vec<f64>>> = f.programs.iter().map(|p| eval_vectors(p, &scalar)).collect();
    f.outputs
        .iter()
        .map(|o| match *o {
            LaneOutput::Scalar(id) => scalar(id),
            LaneOutput::Lane { program, vector, lane } => vector.map_or(0.0, |v| lanes[program][v][lane]),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lanes give scalar forward mode's derivatives, through sin, cos, products and quotients.
    #[test]
    fn lanes_agree_with_scalar_forward_mode() {
        let mut g = Graph::new();
        let (s0, c0, s1, qd0, qd1) =
            (g.input(Input::Sin(0)), g.input(Input::Cos(0)), g.input(Input::Sin(1)), g.input(Input::Qd(0)), g.input(Input::Qd(1)));
        let p = g.mul(s0, s1);
        let r = g.div(qd0, c0);
        let sum = g.add(p, r);
        let three = g.lit(3.0);
        let scaled = g.mul(three, qd1);
        let f = [g.sub(sum, scaled), g.neg(p)];
        let wrt = [Wrt::Q(0), Wrt::Q(1), Wrt::Qd(0), Wrt::Qd(1)];
        let program = forward_lanes(&mut g, &f, &wrt);
        let at = |i: Input| match i {
            Input::Q(j) => [0.3, -1.1][j],
            Input::Sin(j) => [0.3f64, -1.1][j].sin(),
            Input::Cos(j) => [0.3f64, -1.1][j].cos(),
            Input::Qd(j) => [0.7, -2.0][j],
            _ => 0.0,
        };
        let scalars = |id: Id| g.eval(&[id], &at)[0];
        let lanes = eval(&program, &scalars);
        for (k, &w) in wrt.iter().enumerate() {
            let mut h = g.clone();
            let d = crate::graph::diff::derivative(&mut h, &f, w);
            let expected = h.eval(&d, &at);
            for i in 0..f.len() {
                assert!((lanes[i][k] - expected[i]).abs() < 1e-15, "output {i}, lane {k}: {} vs {}", lanes[i][k], expected[i]);
            }
        }
    }
}
