//! The parameter items of a generated module: `LinkParameters` and `Parameters` (the table's
//! numbers), `Constants` (what the functions read) and the structure check.

use super::expr::{Naming, Parameters, body};
use super::{doc, f64_tokens, index, quiet_code, quiet_item};
use crate::generate::constant_table::{ConstantTable, Formula};
use crate::graph::{Graph, Id};
use crate::model::Robot;
use crate::parameters::PER_LINK;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use std::collections::HashMap;

/// The parameter-only nodes of a graph that `Formula::Derived(k)` slots hold (the `k`-th).
pub struct Derived<'a> {
    pub graph: &'a Graph,
    pub nodes: &'a [Id],
}

/// `StructureChange`, `LinkParameters`, `Parameters` and `Constants` with their constructors.
pub fn constants_items(robot: &Robot, table: &ConstantTable, derived: &Derived<'_>) -> TokenStream {
    let (structure, parameters, constants) = (structure_items(), parameters_items(robot), constants_struct(table, derived));
    quote!(#structure #parameters #constants)
}

fn structure_items() -> TokenStream {
    let (qi, qc) = (quiet_item(), quiet_code());
    quote! {
        /// A parameter change that the generated code cannot follow: it makes non-zero a
        /// combination of standard parameters that is exactly zero for the table (a structural
        /// zero, removed at generation time). Regenerate from the edited table instead.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #qi
        pub struct StructureChange {
            /// The combination, e.g. `ixx7 - iyy7` (a link that was symmetric) or `hx3`.
            pub combination: &'static str,
        }

        /// Whether `sum(terms)` is still zero, relative to the terms' sizes.
        #qc
        fn structure_holds(terms: &[f64], combination: &'static str) -> Result<(), StructureChange> {
            let (mut sum, mut size) = (0.0, 0.0);
            for t in terms {
                sum += t;
                size += if *t < 0.0 { -t } else { *t };
            }
            let negligible = if sum < 0.0 { -sum } else { sum } <= 1e-9 * size;
            if negligible && !sum.is_nan() { Ok(()) } else { Err(StructureChange { combination }) }
        }
    }
}

/// One link's table numbers as a `LinkParameters` literal.
fn link_literal(robot: &Robot, i: usize) -> TokenStream {
    let (l, j) = (&robot.links[i], &robot.joints[i]);
    let mass = f64_tokens(l.mass);
    let com = l.com.iter().map(|&v| f64_tokens(v));
    let t = &l.inertia;
    let inertia = [t[(0, 0)], t[(1, 1)], t[(2, 2)], t[(0, 1)], t[(0, 2)], t[(1, 2)]].map(f64_tokens);
    let (jm, gr) = (f64_tokens(j.rotor_inertia.unwrap_or(0.0)), f64_tokens(j.gear_ratio.unwrap_or(1.0)));
    quote!(LinkParameters { mass: #mass, com: [#(#com),*], inertia: [#(#inertia),*], rotor_inertia: #jm, gear_ratio: #gr })
}

/// The standard parameters of link i from its table numbers, unrolled so every index is a constant.
fn standard_statements(i: usize) -> TokenStream {
    let [m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz, ia] = std::array::from_fn(|p| index(i * PER_LINK + p));
    let i = index(i);
    quote! {
        let l = &self.links[#i];
        let (m, [cx, cy, cz], [xx, yy, zz, xy, xz, yz]) = (l.mass, l.com, l.inertia);
        s[#m] = m;
        s[#hx] = m * cx;
        s[#hy] = m * cy;
        s[#hz] = m * cz;
        s[#ixx] = xx + m * (cy * cy + cz * cz);
        s[#iyy] = yy + m * (cx * cx + cz * cz);
        s[#izz] = zz + m * (cx * cx + cy * cy);
        s[#ixy] = xy - m * cx * cy;
        s[#ixz] = xz - m * cx * cz;
        s[#iyz] = yz - m * cy * cz;
        s[#ia] = l.gear_ratio * l.gear_ratio * l.rotor_inertia;
    }
}

fn parameters_items(robot: &Robot) -> TokenStream {
    let n = robot.dof();
    let (count, qi, qc) = (index(n * PER_LINK), quiet_item(), quiet_code());
    let links = (0..n).map(|i| link_literal(robot, i));
    let standard = (0..n).map(standard_statements);
    quote! {
        /// Inertial parameters of one link, as a table gives them.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #qi
        pub struct LinkParameters {
            /// Mass, kg.
            pub mass: f64,
            /// Centre of mass in the link's frame, m.
            pub com: [f64; 3],
            /// Inertia about the centre of mass (xx, yy, zz, xy, xz, yz), kg m^2.
            pub inertia: [f64; 6],
            /// Rotor inertia Jm, kg m^2 (0 when the table gives none).
            pub rotor_inertia: f64,
            /// Gear ratio G (1 when the table gives none).
            pub gear_ratio: f64,
        }

        /// The inertial parameters of every link.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #qi
        pub struct Parameters {
            /// One entry per link, base to tip.
            pub links: [LinkParameters; DOF],
        }

        #qc
        impl Parameters {
            /// The values of the table this module was generated from.
            pub const TABLE: Parameters = Parameters { links: [#(#links),*] };

            /// The standard (linear) parameters per link: m, m c, the inertia about the link
            /// frame's origin (xx, yy, zz, xy, xz, yz), and G^2 Jm.
            pub fn standard(&self) -> [f64; #count] {
                let mut s = [0.0; #count];
                #(#standard)*
                s
            }
        }
    }
}

/// The terms `c * s[p]` of a linear formula as one sum, unit coefficients written as `s[p]`,
/// negative ones subtracted.
fn linear_sum(terms: &[(usize, f64)]) -> TokenStream {
    let mut sum = TokenStream::new();
    for (i, &(p, c)) in terms.iter().enumerate() {
        let (p, magnitude) = (index(p), f64_tokens(c.abs()));
        let term = if c.abs() == 1.0 { quote!(s[#p]) } else { quote!(#magnitude * s[#p]) };
        sum.extend(match (i, c < 0.0) {
            (0, true) => quote!(-#term),
            (0, false) => term,
            (_, true) => quote!(- #term),
            (_, false) => quote!(+ #term),
        });
    }
    if terms.is_empty() { quote!(0.0) } else { sum }
}

/// The terms `c * s[p]` of a linear formula, unit coefficients written as `s[p]` and `-s[p]`.
fn linear_terms(terms: &[(usize, f64)]) -> Vec<TokenStream> {
    let term = |&(p, c): &(usize, f64)| {
        let p = index(p);
        match c {
            1.0 => quote!(s[#p]),
            -1.0 => quote!(-s[#p]),
            _ => {
                let c = f64_tokens(c);
                quote!(#c * s[#p])
            }
        }
    };
    terms.iter().map(term).collect()
}

fn formula_tokens(table: &ConstantTable, formula: &Formula, derived: &[TokenStream]) -> TokenStream {
    match formula {
        Formula::Linear(terms) => linear_sum(terms),
        Formula::Scaled { base, scale } => {
            let (base, scale) = (format_ident!("{}", table.slots[*base].name), f64_tokens(*scale));
            quote!(#scale * #base)
        }
        Formula::Standard(p) => {
            let p = index(*p);
            quote!(s[#p])
        }
        Formula::Derived(k) => derived.get(*k).cloned().unwrap_or_else(|| quote!(f64::NAN)),
    }
}

fn field_doc(slot: &crate::generate::constant_table::Slot) -> String {
    match slot.formula {
        Formula::Linear(_) => format!("`{}`", slot.formula_text),
        Formula::Scaled { .. } => format!("`{}`: a scaled use, folded so it costs no multiplication.", slot.formula_text),
        Formula::Standard(_) => format!("Standard parameter `{}` (fused functions).", slot.name),
        Formula::Derived(_) => format!("`{}`: computed once per parameter set for the fused functions.", slot.formula_text),
    }
}

fn constants_struct(table: &ConstantTable, derived: &Derived<'_>) -> TokenStream {
    let fields: Vec<_> = table.slots.iter().map(|s| format_ident!("{}", s.name)).collect();
    let docs = table.slots.iter().map(|s| doc(&field_doc(s)));
    let values = table.slots.iter().map(|s| f64_tokens(s.value));
    // The derived fields' shared subexpressions, from the standard parameters `s`.
    let (none, angles) = (HashMap::new(), Vec::new());
    let naming = Naming { angles: &angles, constants: &[], precomputed: &none, parameters: Parameters::Standard };
    let (derived_stmts, derived_exprs) = body(derived.graph, derived.nodes, &naming);
    let formulas = table.slots.iter().map(|s| formula_tokens(table, &s.formula, &derived_exprs));
    let checks = table.checks.iter().map(|c| {
        let (terms, combination) = (linear_terms(&c.terms), &c.combination);
        quote!(structure_holds(&[#(#terms),*], #combination)?;)
    });
    let (qi, qc) = (quiet_item(), quiet_code());
    quote! {
        /// The combined inertia constants (Armstrong, Khatib & Burdick 1986) and the standard
        /// parameters the fused functions use. Constants that are exactly zero for the table
        /// were removed at generation time, with the terms they multiplied.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #qi
        pub struct Constants {
            #(#docs pub #fields: f64,)*
        }

        #qc
        impl Constants {
            /// The values for the table this module was generated from.
            pub const TABLE: Constants = Constants { #(#fields: #values),* };

            /// Recomputes every constant from inertial parameters (identification updates,
            /// model-mismatch studies) without regenerating. Combinations that were exactly
            /// zero in the table (zero parameters, a symmetric link's `ixx - iyy`) stay zero:
            /// [`Constants::try_from_parameters`] reports a change that breaks one.
            pub fn from_parameters(p: &Parameters) -> Constants {
                let s = p.standard();
                #derived_stmts
                #(let #fields = #formulas;)*
                Constants { #(#fields),* }
            }

            /// [`Constants::from_parameters`], after checking that the parameters keep the
            /// table's structural zeros; otherwise the combination that became non-zero.
            pub fn try_from_parameters(p: &Parameters) -> Result<Constants, StructureChange> {
                let s = p.standard();
                #(#checks)*
                Ok(Self::from_parameters(p))
            }
        }
    }
}
