//! One generated function: signature, body and value.

use super::expr::{Naming, body};
use super::items::{type_tokens, value_tokens};
use super::{doc, quiet_code};
use crate::generate::catalogue::{Arg, Function, Sizes};
use crate::graph::{Graph, Id, OpCount};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use std::collections::HashSet;

/// A catalogue function with the graph and outputs a backend built for it.
pub struct FunctionCode<'a> {
    pub spec: &'a Function,
    pub graph: &'a Graph,
    /// The outputs in the order of the value's shape.
    pub outputs: Vec<Id>,
    pub naming: Naming<'a>,
    pub backend: crate::generate::catalogue::Backend,
    pub sizes: Sizes,
    /// A paragraph appended to the function's docs (a pruned module's bound).
    pub note: Option<String>,
}

impl FunctionCode<'_> {
    /// What one call costs: the nodes computed once per parameter set are not counted.
    pub fn counts(&self) -> OpCount {
        let given: HashSet<Id> = self.naming.precomputed.keys().copied().collect();
        self.graph.count_given(&self.outputs, &given)
    }
}

/// The function item.
pub fn function_item(f: &FunctionCode<'_>) -> TokenStream {
    let (stmts, outs) = body(f.graph, &f.outputs, &f.naming);
    let value = value_tokens(&f.spec.value, f.sizes, &mut outs.into_iter());
    let counts = f.counts();
    // Divisions are named only where there are any (forward dynamics, the inverse).
    let divisions = match counts.divisions {
        0 => String::new(),
        1 => " 1 division,".to_string(),
        d => format!(" {d} divisions,"),
    };
    let text = format!(
        "{}\n\nGenerated: {} multiplications, {} additions,{divisions} {} trigonometric evaluations.",
        f.spec.doc, counts.multiplications, counts.additions, counts.trig
    );
    let text = match &f.note {
        Some(note) => format!("{text}\n\n{note}"),
        None => text,
    };
    let (docs, q, name, ret) = (doc(&text), quiet_code(), format_ident!("{}", f.spec.name), type_tokens(&f.spec.value));
    let args = f.spec.args.iter().map(|a| match a {
        Arg::Constants => quote!(k: &Constants),
        Arg::Q => quote!(q: &[f64; DOF]),
        Arg::Qd => quote!(qd: &[f64; DOF]),
        Arg::Tau => quote!(tau: &[f64; DOF]),
        Arg::Qdd => quote!(qdd: &[f64; DOF]),
    });
    quote! {
        #docs
        #q
        #[inline]
        pub fn #name(#(#args),*) -> #ret {
            #stmts
            #value
        }
    }
}
