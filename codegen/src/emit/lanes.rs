//! Functions computed by lanes ([`crate::graph::lanes`]): the scalar statements first (every
//! scalar a vector operation reads bound to a name), then one `let` per vector operation, and
//! the outputs read from their lanes.

use super::expr::{Naming, body, index};
use super::ident;
use crate::graph::lanes::{LaneFunction, LaneOp, LaneOutput};
use crate::graph::{Graph, Id};
use proc_macro2::TokenStream;
use quote::quote;
use std::collections::{BTreeSet, HashMap};

/// The statements computing `f` and the expression of each output.
pub fn lane_body(g: &Graph, f: &LaneFunction, naming: &Naming<'_>) -> (TokenStream, Vec<TokenStream>) {
    let scalars = f.scalars();
    let (mut stmts, exprs) = body(g, &scalars, naming);
    let mut names: HashMap<Id, proc_macro2::Ident> = HashMap::with_capacity(scalars.len());
    for (k, (&id, e)) in scalars.iter().zip(exprs).enumerate() {
        let x = ident::lane_scalar(k);
        stmts.extend(quote!(let #x = #e;));
        names.insert(id, x);
    }
    for (p, program) in f.programs.iter().enumerate() {
        for (j, op) in program.ops.iter().enumerate() {
            let v = ident::vector(p, j);
            let e = vector_expr(p, op, &names);
            stmts.extend(quote!(let #v = #e;));
        }
    }
    // Each output vector's lanes taken out once.
    let read: BTreeSet<(usize, usize)> = f
        .outputs
        .iter()
        .filter_map(|o| match *o {
            LaneOutput::Lane { program, vector: Some(v), .. } => Some((program, v)),
            _ => None,
        })
        .collect();
    for &(p, v) in &read {
        let (a, v) = (ident::vector_lanes(p, v), ident::vector(p, v));
        stmts.extend(quote!(let #a = Lanes::to_array(#v);));
    }
    let outs = f
        .outputs
        .iter()
        .map(|o| match *o {
            LaneOutput::Scalar(id) => names.get(&id).map_or_else(|| quote!(f64::NAN), |x| quote!(#x)),
            LaneOutput::Lane { program, vector: Some(v), lane } => {
                let (a, lane) = (ident::vector_lanes(program, v), index(lane));
                quote!(#a[#lane])
            }
            LaneOutput::Lane { vector: None, .. } => quote!(0.0),
        })
        .collect();
    (stmts, outs)
}

/// One vector operation of program `p`, written as a path call (`Lanes::add(a, b)`): clippy's
/// type-certainty analysis follows a method call's receiver back through its `let`, and through
/// a chain of a thousand vectors that took it over half an hour.
fn vector_expr(p: usize, op: &LaneOp, names: &HashMap<Id, proc_macro2::Ident>) -> TokenStream {
    let v = |x: usize| ident::vector(p, x);
    // Every scalar an operation reads is in `names` (`LaneFunction::scalars`).
    let s = |id: Id| names.get(&id).map_or_else(|| quote!(f64::NAN), |x| quote!(#x));
    match *op {
        LaneOp::Seed { lane, value } => {
            let (lane, x) = (index(lane), s(value));
            quote!(Lanes::seed::<#lane>(#x))
        }
        LaneOp::Add(a, b) => {
            let (a, b) = (v(a), v(b));
            quote!(Lanes::add(#a, #b))
        }
        LaneOp::Sub(a, b) => {
            let (a, b) = (v(a), v(b));
            quote!(Lanes::sub(#a, #b))
        }
        LaneOp::Neg(a) => {
            let a = v(a);
            quote!(Lanes::neg(#a))
        }
        LaneOp::Scale(a, x) => {
            let (a, x) = (v(a), s(x));
            quote!(Lanes::scale(#a, #x))
        }
        LaneOp::ScaleSum(a, x, b, y) => {
            let (a, x, b, y) = (v(a), s(x), v(b), s(y));
            quote!(Lanes::scale_sum(#a, #x, #b, #y))
        }
        LaneOp::AddScaled(a, b, x) => {
            let (a, b, x) = (v(a), v(b), s(x));
            quote!(Lanes::add_scaled(#a, #b, #x))
        }
    }
}
