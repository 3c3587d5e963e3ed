//! Rust emission: expression graphs become allocation-free, panic-free, `no_std` functions.
//!
//! The module is built with `quote`, parsed back with `syn` (proof that it is valid Rust) and
//! formatted with `prettyplease`; everything iterates in a fixed order, so the same table gives
//! byte-identical output.

use crate::constants::Term;
use crate::ir::{Graph, Id, Input, Node};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// How the variables of a trigonometric monomial map to graph inputs.
pub fn monomial_variable(var: usize, prismatic: &[bool]) -> Input {
    let joint = var / 2;
    match (prismatic[joint], var % 2) {
        (true, _) => Input::Q(joint),
        (false, 0) => Input::Sin(joint),
        (false, _) => Input::Cos(joint),
    }
}

/// `sum_t scale_t * K_t * monomial_t` in a nested (multivariate Horner) form: the variable that
/// occurs in most terms is factored out first, recursively, so that monomials are never formed
/// term by term and equal sub-forms across elements become one node.
///
/// `coefficient` maps a term to the constant input that holds `|scale| * K` and whether the term
/// is negative, so that scale factors are folded into constants instead of multiplied at run time.
pub fn horner(g: &mut Graph, terms: &[Term], coefficient: &mut dyn FnMut(&Term) -> (Input, bool), var: &dyn Fn(usize) -> Input) -> Id {
    let items: Vec<(Vec<u8>, Id)> = terms
        .iter()
        .map(|t| {
            let (input, negative) = coefficient(t);
            let k = g.input(input);
            (t.monomial.clone(), if negative { g.neg(k) } else { k })
        })
        .collect();
    horner_items(g, items, var)
}

fn horner_items(g: &mut Graph, items: Vec<(Vec<u8>, Id)>, var: &dyn Fn(usize) -> Input) -> Id {
    let Some(first) = items.first() else { return g.zero() };
    let nvars = first.0.len();
    let best = (0..nvars).map(|v| (items.iter().filter(|(m, _)| m[v] > 0).count(), v)).max_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)));
    match best {
        Some((count, v)) if count > 0 => {
            let (mut with, without): (Vec<_>, Vec<_>) = items.into_iter().partition(|(m, _)| m[v] > 0);
            for (m, _) in &mut with {
                m[v] -= 1;
            }
            let q = horner_items(g, with, var);
            let r = horner_items(g, without, var);
            let x = g.input(var(v));
            let xq = g.mul(x, q);
            g.add(xq, r)
        }
        _ => g.sum(items.into_iter().map(|(_, c)| c)),
    }
}

/// Names the inputs in generated code.
pub struct Naming<'a> {
    /// The expression for `Input::Constant(k)`, e.g. `k.k17`.
    pub constant: &'a dyn Fn(usize) -> TokenStream,
    /// The joints whose variables the angle of `Input::Sin(i)` / `Input::Cos(i)` sums (`[i]`, or
    /// e.g. `[1, 2]` for `q2 + q3`).
    pub angles: &'a [Vec<usize>],
}

impl Naming<'_> {
    /// `s23` / `c23` style names of a trigonometric input.
    fn trig_name(&self, prefix: &str, i: usize) -> proc_macro2::Ident {
        let joints = &self.angles[i];
        let sep = if joints.iter().any(|&j| j >= 9) { "_" } else { "" };
        let digits: Vec<String> = joints.iter().map(|j| (j + 1).to_string()).collect();
        format_ident!("{}{}", prefix, digits.join(sep))
    }
}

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

fn literal(v: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(v.abs());
    if v < 0.0 { quote!(-#lit) } else { quote!(#lit) }
}

/// The statements computing `outputs` and the expression of each output.
pub fn body(g: &Graph, outputs: &[Id], naming: &Naming<'_>) -> (TokenStream, Vec<TokenStream>) {
    let order = g.reachable(outputs);
    let mut uses = vec![0usize; g.len()];
    for &id in &order {
        match g.node(id) {
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => {
                uses[a.0 as usize] += 1;
                uses[b.0 as usize] += 1;
            }
            Node::Neg(a) => uses[a.0 as usize] += 1,
            _ => {}
        }
    }
    for o in outputs {
        uses[o.0 as usize] += 1;
    }
    // Trig preamble: one sin_cos per joint that needs either.
    let mut trig = std::collections::BTreeMap::<usize, (bool, bool)>::new();
    for &id in &order {
        match g.node(id) {
            Node::Input(Input::Sin(i)) => trig.entry(i).or_default().0 = true,
            Node::Input(Input::Cos(i)) => trig.entry(i).or_default().1 = true,
            _ => {}
        }
    }
    let mut stmts = TokenStream::new();
    for (&i, &(s, c)) in &trig {
        let sn = if s { naming.trig_name("s", i) } else { format_ident!("_") };
        let cn = if c { naming.trig_name("c", i) } else { format_ident!("_") };
        let joints = naming.angles[i].iter().map(|&j| index(j));
        stmts.extend(quote!(let (#sn, #cn) = libm::sincos(#(q[#joints])+*);));
    }
    // Each node's expression and its precedence, so that only the parentheses that the
    // evaluation order needs are written (float arithmetic is not associative: the right operand
    // of a sum or product keeps its parentheses).
    let mut exprs: Vec<Option<(TokenStream, Prec)>> = vec![None; g.len()];
    for &id in &order {
        let k = id.0 as usize;
        // Invariant of the topological order, not reachable from input: a generator bug.
        #[allow(clippy::expect_used)]
        let operand = |x: Id, exprs: &Vec<Option<(TokenStream, Prec)>>| exprs[x.0 as usize].clone().expect("operands come first");
        let wrap = |(e, p): (TokenStream, Prec), max: Prec| if p > max { quote!((#e)) } else { e };
        let binary = |a: Id, b: Id, exprs: &Vec<Option<(TokenStream, Prec)>>, prec: Prec| {
            // The left operand may be of the same precedence (left associativity); the right
            // one must bind tighter.
            let left = wrap(operand(a, exprs), prec);
            let right = wrap(operand(b, exprs), prec.tighter());
            (left, right)
        };
        let (e, prec) = match g.node(id) {
            Node::Lit(bits) => {
                let v = f64::from_bits(bits);
                (literal(v), if v < 0.0 { Prec::Unary } else { Prec::Atom })
            }
            Node::Input(Input::Q(i)) => {
                let i = index(i);
                (quote!(q[#i]), Prec::Atom)
            }
            Node::Input(Input::Qd(i)) => {
                let i = index(i);
                (quote!(qd[#i]), Prec::Atom)
            }
            Node::Input(Input::Sin(i)) => {
                let s = naming.trig_name("s", i);
                (quote!(#s), Prec::Atom)
            }
            Node::Input(Input::Cos(i)) => {
                let c = naming.trig_name("c", i);
                (quote!(#c), Prec::Atom)
            }
            Node::Input(Input::Constant(c)) => ((naming.constant)(c), Prec::Atom),
            Node::Add(a, b) => {
                let (a, b) = binary(a, b, &exprs, Prec::Sum);
                (quote!(#a + #b), Prec::Sum)
            }
            Node::Sub(a, b) => {
                let (a, b) = binary(a, b, &exprs, Prec::Sum);
                (quote!(#a - #b), Prec::Sum)
            }
            Node::Mul(a, b) => {
                let (a, b) = binary(a, b, &exprs, Prec::Product);
                (quote!(#a * #b), Prec::Product)
            }
            Node::Neg(a) => {
                let a = wrap(operand(a, &exprs), Prec::Atom);
                (quote!(-#a), Prec::Unary)
            }
        };
        let internal = matches!(g.node(id), Node::Add(..) | Node::Sub(..) | Node::Mul(..) | Node::Neg(..));
        exprs[k] = Some(if internal && uses[k] > 1 {
            let t = format_ident!("t{}", k);
            stmts.extend(quote!(let #t = #e;));
            (quote!(#t), Prec::Atom)
        } else {
            (e, prec)
        });
    }
    // Every output is in `order` by construction, not by input: a generator bug otherwise.
    #[allow(clippy::expect_used)]
    let outs = outputs.iter().map(|o| exprs[o.0 as usize].clone().expect("outputs are reachable").0).collect();
    (stmts, outs)
}

/// `[[a, b], [c, d]]` from rows of expressions.
pub fn nested(rows: &[Vec<TokenStream>]) -> TokenStream {
    let rows = rows.iter().map(|r| quote!([#(#r),*]));
    quote!([#(#rows),*])
}

/// Parses the tokens as a file (proving they are valid Rust) and formats them.
pub fn format(tokens: TokenStream) -> Result<String, syn::Error> {
    let file: syn::File = syn::parse2(tokens)?;
    Ok(prettyplease::unparse(&file))
}

/// An index or size literal without the `usize` suffix that `quote` would give it.
pub fn index(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// An f64 literal for generated code.
pub fn f64_tokens(v: f64) -> TokenStream {
    literal(v)
}
