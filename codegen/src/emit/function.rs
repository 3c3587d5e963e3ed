//! One generated function: signature, body and value.

use super::expr::{Naming, body};
use super::items::{type_tokens, value_tokens};
use super::{doc, quiet_code};
use crate::generate::catalogue::{Arg, Function, Sizes};
use crate::graph::{Graph, Id, OpCount};
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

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
    /// The function's lanes build, where it has one (see [`crate::graph::lanes`]): its programs
    /// and outputs, emitted beside the scalar code of `outputs` by the dispatch.
    pub lanes: Option<&'a crate::graph::lanes::LaneFunction>,
}

impl FunctionCode<'_> {
    /// What one call costs: the nodes computed once per parameter set are not counted.
    pub fn counts(&self) -> OpCount {
        self.graph.count_given(&self.outputs, &self.naming.precomputed_nodes())
    }

    /// The longest chain of dependent operations in the function's body (the constants'
    /// precomputed parts and the sines and cosines at depth zero).
    pub fn depth(&self) -> usize {
        self.graph.depth_given(&self.outputs, &self.naming.precomputed_nodes())
    }

    /// The function's name.
    pub fn name(&self) -> Ident {
        format_ident!("{}", self.spec.name)
    }

    /// The parameters, `k: &Constants, q: &[f64; DOF], ...`.
    pub fn parameters(&self) -> Vec<TokenStream> {
        self.spec
            .args
            .iter()
            .map(|a| {
                let (name, ty) = (arg_name(a), arg_type(a));
                quote!(#name: #ty)
            })
            .collect()
    }

    /// The arguments of a call passing the parameters on, `k, q, ...`.
    pub fn arguments(&self) -> Vec<Ident> {
        self.spec.args.iter().map(arg_name).collect()
    }

    /// The return type.
    pub fn return_type(&self) -> TokenStream {
        type_tokens(&self.spec.value)
    }

    /// The function's documentation: the catalogue's text, its operation counts, the note.
    pub fn docs(&self) -> String {
        let counts = self.counts();
        // Divisions are named only where there are any (forward dynamics, the inverse).
        let divisions = match counts.divisions {
            0 => String::new(),
            1 => " 1 division,".to_string(),
            d => format!(" {d} divisions,"),
        };
        let text = format!(
            "{}\n\nGenerated: {} multiplications, {} additions,{divisions} {} trigonometric evaluations.",
            self.spec.doc, counts.multiplications, counts.additions, counts.trig
        );
        let text = match self.lane_counts() {
            Some((scalar, vector)) => format!(
                "{text} Where the CPU has AVX-512, by forward mode in lanes: {} scalar operations and {vector} eight-lane vector instructions.",
                scalar.arithmetic()
            ),
            None => text,
        };
        match &self.note {
            Some(note) => format!("{text}\n\n{note}"),
            None => text,
        }
    }

    /// The statements and the value: what the function computes.
    pub fn body(&self) -> TokenStream {
        let (stmts, outs) = body(self.graph, &self.outputs, &self.naming);
        let value = value_tokens(&self.spec.value, self.sizes, &mut outs.into_iter());
        quote!(#stmts #value)
    }

    /// The same computed by lanes, for a function that has them (empty otherwise).
    pub fn lanes_body(&self) -> TokenStream {
        let Some(f) = self.lanes else { return TokenStream::new() };
        let (stmts, outs) = super::lanes::lane_body(self.graph, f, &self.naming);
        let value = value_tokens(&self.spec.value, self.sizes, &mut outs.into_iter());
        quote!(#stmts #value)
    }

    /// What one call computed by lanes costs: the scalar operations (the constants' precomputed
    /// parts not counted) and the vector operations.
    pub fn lane_counts(&self) -> Option<(OpCount, usize)> {
        let f = self.lanes?;
        Some((self.graph.count_given(&f.scalars(), &self.naming.precomputed_nodes()), f.vector_operations()))
    }
}

fn arg_name(a: &Arg) -> Ident {
    format_ident!(
        "{}",
        match a {
            Arg::Constants => "k",
            Arg::Q => "q",
            Arg::Qd => "qd",
            Arg::Tau => "tau",
            Arg::Qdd => "qdd",
        }
    )
}

fn arg_type(a: &Arg) -> TokenStream {
    match a {
        Arg::Constants => quote!(&Constants),
        _ => quote!(&[f64; DOF]),
    }
}

/// The function item.
pub fn function_item(f: &FunctionCode<'_>) -> TokenStream {
    let (docs, q, name, params, ret, body) = (doc(&f.docs()), quiet_code(), f.name(), f.parameters(), f.return_type(), f.body());
    quote! {
        #docs
        #q
        #[inline]
        pub fn #name(#(#params),*) -> #ret {
            #body
        }
    }
}
