//! Expression graphs become statements: one `sincos` per trigonometric input, one `let` per
//! node used more than once (named `t0`, `t1`, ... in evaluation order), every other node
//! inline with only the parentheses the evaluation order needs.

use super::ident;
use crate::graph::{Graph, Id, Input, Node};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// How the inputs of a graph are written.
pub struct Naming<'a> {
    /// The joints whose variables the angle of `Input::Sin(i)` / `Input::Cos(i)` sums (`[i]`, or
    /// e.g. `[1, 2]` for `q2 + q3`).
    pub angles: &'a [Vec<usize>],
    /// The `Constants` field of `Input::Constant(slot)`, by slot.
    pub constants: &'a [String],
    /// Nodes computed once per parameter set, by their `Constants` field: read, not recomputed.
    pub precomputed: &'a HashMap<Id, String>,
    /// How `Input::Parameter(p)` is written.
    pub parameters: Parameters,
}

impl Naming<'_> {
    /// The nodes computed once per parameter set, which a function's body reads.
    pub fn precomputed_nodes(&self) -> HashSet<Id> {
        self.precomputed.keys().copied().collect()
    }
}

/// Where standard parameters come from in generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameters {
    /// The `Constants` field named after the parameter (`k.m2`): in the per-call functions.
    Fields,
    /// The standard-parameter array (`s[11]`): while the constants themselves are computed.
    Standard,
}

impl Naming<'_> {
    fn input(&self, input: Input) -> TokenStream {
        match input {
            Input::Q(i) => {
                let i = index(i);
                quote!(q[#i])
            }
            Input::Qd(i) => {
                let i = index(i);
                quote!(qd[#i])
            }
            Input::Qdd(i) => {
                let i = index(i);
                quote!(qdd[#i])
            }
            Input::Tau(i) => {
                let i = index(i);
                quote!(tau[#i])
            }
            Input::Sin(i) => ident::trig("s", &self.angles[i]).into_token_stream(),
            Input::Cos(i) => ident::trig("c", &self.angles[i]).into_token_stream(),
            Input::Constant(slot) => {
                let f = ident::field(&self.constants[slot]);
                quote!(k.#f)
            }
            Input::Parameter(p) if self.parameters == Parameters::Standard => {
                let p = index(p);
                quote!(s[#p])
            }
            Input::Parameter(p) => {
                let f = ident::field(&crate::parameters::name(p));
                quote!(k.#f)
            }
        }
    }
}

use quote::ToTokens;

/// Binding strength of an expression, tightest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Atom,
    Unary,
    Product,
    Sum,
}

impl Prec {
    /// The precedence a right operand needs to be written without parentheses.
    fn tighter(self) -> Prec {
        match self {
            Prec::Sum => Prec::Product,
            Prec::Product => Prec::Unary,
            p => p,
        }
    }
}

type Expr = (TokenStream, Prec);

/// The statements computing `outputs` and the expression of each output.
pub fn body(g: &Graph, outputs: &[Id], naming: &Naming<'_>) -> (TokenStream, Vec<TokenStream>) {
    let given = naming.precomputed_nodes();
    let order = g.reachable_given(outputs, &given);
    let uses = use_counts(g, &order, outputs, &given);
    let mut stmts = trig_preamble(g, &order, naming);
    let mut exprs: Vec<Option<Expr>> = vec![None; g.len()];
    let mut temporaries = 0;
    for &id in &order {
        if let Some(field) = naming.precomputed.get(&id) {
            let f = ident::field(field);
            exprs[id.0 as usize] = Some((quote!(k.#f), Prec::Atom));
            continue;
        }
        let e = node_expr(g, id, &exprs, naming);
        let internal = g.node(id).is_operation();
        exprs[id.0 as usize] = Some(if internal && uses[id.0 as usize] > 1 {
            let (t, value) = (ident::temporary(temporaries), e.0);
            temporaries += 1;
            stmts.extend(quote!(let #t = #value;));
            (quote!(#t), Prec::Atom)
        } else {
            e
        });
    }
    let outs = outputs.iter().map(|o| exprs[o.0 as usize].clone().map_or_else(|| quote!(0.0), |e| e.0)).collect();
    (stmts, outs)
}

/// How often each node is an operand or an output.
fn use_counts(g: &Graph, order: &[Id], outputs: &[Id], given: &HashSet<Id>) -> Vec<usize> {
    let mut uses = vec![0usize; g.len()];
    for &id in order.iter().filter(|id| !given.contains(id)) {
        for x in g.node(id).operands() {
            uses[x.0 as usize] += 1;
        }
    }
    for o in outputs {
        uses[o.0 as usize] += 1;
    }
    uses
}

/// One call of the module's `sincos` for every angle that needs its sine, its cosine or both.
fn trig_preamble(g: &Graph, order: &[Id], naming: &Naming<'_>) -> TokenStream {
    let mut trig = std::collections::BTreeMap::<usize, (bool, bool)>::new();
    for &id in order {
        match g.node(id) {
            Node::Input(Input::Sin(i)) => trig.entry(i).or_default().0 = true,
            Node::Input(Input::Cos(i)) => trig.entry(i).or_default().1 = true,
            _ => {}
        }
    }
    if trig.is_empty() {
        return TokenStream::new();
    }
    let name = |i: usize, used: bool, prefix: &str| if used { ident::trig(prefix, &naming.angles[i]) } else { format_ident!("_") };
    let sines = trig.iter().map(|(&i, &(s, _))| name(i, s, "s"));
    let cosines = trig.iter().map(|(&i, &(_, c))| name(i, c, "c"));
    let angles = trig.keys().map(|&i| {
        let joints = naming.angles[i].iter().map(|&j| index(j));
        quote!(#(q[#joints])+*)
    });
    // What one call computes: the nodes read from `Constants` are not counted.
    let operations = order.iter().filter(|&&id| !naming.precomputed.contains_key(&id) && g.node(id).is_operation()).count();
    let call = if operations > INLINE_TRIG_UP_TO { format_ident!("sincos_call") } else { format_ident!("sincos") };
    quote!(let ([#(#sines),*], [#(#cosines),*]) = #call([#(#angles),*]);)
}

/// Functions of up to this many operations inline the module's `sincos` (see `sincos.rs`);
/// longer ones call it. Measured on the JS-10 against five `libm::sincos`: inlined, `mass_matrix`
/// takes 20 % less time (30 % with `-C target-cpu=native`) but `rnea_derivatives` (2933
/// operations) 25 % more, the vector code's registers taken from the function's own values;
/// called, the derivatives take what they took with `libm`.
const INLINE_TRIG_UP_TO: usize = 2000;

/// The expression of one node from its operands' (float arithmetic is not associative: the
/// right operand of a sum or product keeps its parentheses).
fn node_expr(g: &Graph, id: Id, exprs: &[Option<Expr>], naming: &Naming<'_>) -> Expr {
    // Operands come first in the topological order; a missing one would be a generator bug,
    // written as NaN so that it cannot go unnoticed in the tests.
    let operand = |x: Id| exprs[x.0 as usize].clone().unwrap_or_else(|| (quote!(f64::NAN), Prec::Atom));
    let wrap = |(e, p): Expr, max: Prec| if p > max { quote!((#e)) } else { e };
    let binary = |a: Id, b: Id, prec: Prec| (wrap(operand(a), prec), wrap(operand(b), prec.tighter()));
    match g.node(id) {
        Node::Lit(bits) => {
            let v = f64::from_bits(bits);
            (f64_tokens(v), if v < 0.0 { Prec::Unary } else { Prec::Atom })
        }
        Node::Input(input) => (naming.input(input), Prec::Atom),
        Node::Add(a, b) => {
            let (a, b) = binary(a, b, Prec::Sum);
            (quote!(#a + #b), Prec::Sum)
        }
        Node::Sub(a, b) => {
            let (a, b) = binary(a, b, Prec::Sum);
            (quote!(#a - #b), Prec::Sum)
        }
        Node::Mul(a, b) => {
            let (a, b) = binary(a, b, Prec::Product);
            (quote!(#a * #b), Prec::Product)
        }
        Node::Div(a, b) => {
            let (a, b) = binary(a, b, Prec::Product);
            (quote!(#a / #b), Prec::Product)
        }
        Node::Neg(a) => {
            let a = wrap(operand(a), Prec::Atom);
            (quote!(-#a), Prec::Unary)
        }
        // Without branches: a sign of random velocities would mispredict half the time.
        Node::Sign(a) => {
            let a = wrap(operand(a), Prec::Atom);
            (quote!(((#a > 0.0) as u8 as f64 - (#a < 0.0) as u8 as f64)), Prec::Atom)
        }
    }
}

/// An index or size literal without the `usize` suffix that `quote` would give it.
pub fn index(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// An f64 literal for generated code (the shortest digits that round-trip).
pub fn f64_tokens(v: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(v.abs());
    if v < 0.0 { quote!(-#lit) } else { quote!(#lit) }
}

/// A parameter-only expression written with the parameters' names, for docs: `hx2 + 0.8*m2`
/// (long ones are cut after about 160 characters).
pub fn formula_text(g: &Graph, id: Id) -> String {
    const LONG: usize = 160;
    let mut texts: HashMap<Id, String> = HashMap::new();
    for x in g.reachable(&[id]) {
        let t = |y: Id| texts.get(&y).cloned().unwrap_or_default();
        let wrapped = |y: Id| match g.node(y) {
            Node::Add(..) | Node::Sub(..) => format!("({})", t(y)),
            _ => t(y),
        };
        let mut text = match g.node(x) {
            Node::Lit(bits) => format!("{}", f64::from_bits(bits)),
            Node::Input(Input::Parameter(p)) => crate::parameters::name(p),
            Node::Input(other) => format!("{other:?}"),
            Node::Add(a, b) => format!("{} + {}", t(a), t(b)),
            Node::Sub(a, b) => format!("{} - {}", t(a), wrapped(b)),
            Node::Mul(a, b) => format!("{}*{}", wrapped(a), wrapped(b)),
            Node::Div(a, b) => format!("{}/{}", wrapped(a), wrapped(b)),
            Node::Neg(a) => format!("-{}", wrapped(a)),
            Node::Sign(a) => format!("sign({})", t(a)),
        };
        if text.len() > LONG {
            text = format!("{}...", text.chars().take(LONG).collect::<String>());
        }
        texts.insert(x, text);
    }
    texts.remove(&id).unwrap_or_default()
}
