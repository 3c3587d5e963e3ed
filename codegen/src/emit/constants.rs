//! The parameter items of a generated module: `LinkParameters` and `Parameters` (the table's
//! numbers), `Constants` (what the functions read) and the structure check.

use super::expr::{Naming, Parameters, body};
use super::{doc, f64_tokens, index, quiet_code, quiet_item};
use crate::generate::base::BaseParameters;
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

/// `StructureChange`, `LinkParameters`, `Parameters`, `Constants` with their constructors, the
/// base parameters' names and formulas, and `friction`.
pub fn constants_items(robot: &Robot, table: &ConstantTable, derived: &Derived<'_>, base: &BaseParameters) -> TokenStream {
    let (structure, parameters) = (structure_items(), parameters_items(robot));
    let (constants, base_items, friction) = (constants_struct(robot, table, derived, base), base_items(robot, base), friction_item());
    quote!(#structure #parameters #constants #base_items #friction)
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
    let (fv, fc) = (f64_tokens(j.friction.viscous), f64_tokens(j.friction.coulomb));
    quote! {
        LinkParameters {
            mass: #mass, com: [#(#com),*], inertia: [#(#inertia),*], rotor_inertia: #jm, gear_ratio: #gr,
            viscous_friction: #fv, coulomb_friction: #fc,
        }
    }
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
            /// The joint's viscous friction `fv`: N m s/rad (N s/m for a prismatic joint).
            pub viscous_friction: f64,
            /// The joint's Coulomb friction `fc`: N m (N for a prismatic joint).
            pub coulomb_friction: f64,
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

            /// Each joint's `[fv, fc]`.
            pub fn friction(&self) -> [[f64; 2]; DOF] {
                let mut f = [[0.0; 2]; DOF];
                for (f, l) in f.iter_mut().zip(&self.links) {
                    *f = [l.viscous_friction, l.coulomb_friction];
                }
                f
            }

            /// The base parameters `beta` of these parameters (see [`BASE_FORMULAS`]): what
            /// [`regressor`] multiplies.
            pub fn base(&self) -> [f64; BASE] {
                base_parameters(&self.standard(), &self.friction())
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

fn constants_struct(robot: &Robot, table: &ConstantTable, derived: &Derived<'_>, base: &BaseParameters) -> TokenStream {
    let fields: Vec<_> = table.slots.iter().map(|s| format_ident!("{}", s.name)).collect();
    let docs = table.slots.iter().map(|s| doc(&field_doc(s)));
    let values = table.slots.iter().map(|s| f64_tokens(s.value));
    let viscous = robot.joints.iter().map(|j| f64_tokens(j.friction.viscous));
    let coulomb = robot.joints.iter().map(|j| f64_tokens(j.friction.coulomb));
    let base_values = base.parameters.iter().map(|b| f64_tokens(b.value));
    // The derived fields' shared subexpressions, from the standard parameters `s`.
    let (none, angles) = (HashMap::new(), Vec::new());
    let naming = Naming { angles: &angles, constants: &[], precomputed: &none, parameters: Parameters::Standard };
    let (derived_stmts, derived_exprs) = body(derived.graph, derived.nodes, &naming);
    let formulas = table.slots.iter().map(|s| formula_tokens(table, &s.formula, &derived_exprs));
    let checks: Vec<TokenStream> = table
        .checks
        .iter()
        .map(|c| {
            let (terms, combination) = (linear_terms(&c.terms), &c.combination);
            quote!(structure_holds(&[#(#terms),*], #combination)?;)
        })
        .collect();
    let count = index(robot.dof() * PER_LINK);
    let from_base = from_base_statements(robot, base);
    let (qi, qc) = (quiet_item(), quiet_code());
    quote! {
        /// The combined inertia constants (Armstrong, Khatib & Burdick 1986), the standard
        /// parameters the fused functions use, the joints' friction and the base parameters.
        /// Constants that are exactly zero for the table were removed at generation time, with
        /// the terms they multiplied.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #qi
        pub struct Constants {
            #(#docs pub #fields: f64,)*
            /// Each joint's viscous friction `fv` (see [`friction`]).
            pub viscous: [f64; DOF],
            /// Each joint's Coulomb friction `fc` (see [`friction`]).
            pub coulomb: [f64; DOF],
            /// The base parameters these constants were computed from ([`Constants::base`]);
            /// editing another field by hand does not update them.
            pub base: [f64; BASE],
        }

        #qc
        impl Constants {
            /// The values for the table this module was generated from.
            pub const TABLE: Constants = Constants {
                #(#fields: #values,)*
                viscous: [#(#viscous),*],
                coulomb: [#(#coulomb),*],
                base: [#(#base_values),*],
            };

            /// Recomputes every constant from inertial parameters (identification updates,
            /// model-mismatch studies) without regenerating. Combinations that were exactly
            /// zero in the table (zero parameters, a symmetric link's `ixx - iyy`) stay zero:
            /// [`Constants::try_from_parameters`] reports a change that breaks one.
            pub fn from_parameters(p: &Parameters) -> Constants {
                Self::from_standard(&p.standard(), &p.friction())
            }

            /// [`Constants::from_parameters`], after checking that the parameters keep the
            /// table's structural zeros; otherwise the combination that became non-zero.
            pub fn try_from_parameters(p: &Parameters) -> Result<Constants, StructureChange> {
                let s = p.standard();
                Self::check_structure(&s)?;
                Ok(Self::from_parameters(p))
            }

            /// The constants of base parameters `beta` (identified ones, say): every generated
            /// function then computes the dynamics `tau = Y beta` of [`regressor`], friction
            /// included. The standard parameters behind them are the table's, with each base
            /// parameter's leading parameter (see [`BASE_FORMULAS`]) moved to match `beta`.
            /// A `beta` that the table's structure cannot represent (it makes non-zero a
            /// combination the generated code removed) is a [`StructureChange`]: regenerate
            /// from the identified table instead.
            pub fn from_base(beta: &[f64; BASE]) -> Result<Constants, StructureChange> {
                let table = Parameters::TABLE;
                let (mut s, mut friction) = (table.standard(), table.friction());
                let old = base_parameters(&s, &friction);
                #from_base
                Self::check_structure(&s)?;
                let mut k = Self::from_standard(&s, &friction);
                k.base = *beta;
                Ok(k)
            }

            /// The base parameters (see [`BASE_NAMES`]): the inverse of [`Constants::from_base`].
            pub fn base(&self) -> [f64; BASE] {
                self.base
            }

            fn check_structure(s: &[f64; #count]) -> Result<(), StructureChange> {
                #(#checks)*
                Ok(())
            }

            fn from_standard(s: &[f64; #count], friction: &[[f64; 2]; DOF]) -> Constants {
                #derived_stmts
                #(let #fields = #formulas;)*
                Constants {
                    #(#fields,)*
                    viscous: friction.map(|f| f[0]),
                    coulomb: friction.map(|f| f[1]),
                    base: base_parameters(s, friction),
                }
            }
        }
    }
}

/// `from_base`'s moves: each inertial base parameter's leading standard parameter by the
/// difference, each friction coefficient set.
fn from_base_statements(robot: &Robot, base: &BaseParameters) -> TokenStream {
    let inertial = robot.dof() * PER_LINK;
    let moves = base.parameters.iter().enumerate().map(|(k, b)| {
        let (lead, k) = (b.terms[0].0, index(k));
        if lead < inertial {
            let lead = index(lead);
            quote!(s[#lead] += beta[#k] - old[#k];)
        } else {
            let (j, c) = (index((lead - inertial) / 2), index((lead - inertial) % 2));
            quote!(friction[#j][#c] = beta[#k];)
        }
    });
    quote!(#(#moves)*)
}

/// `BASE_NAMES`, `BASE_FORMULAS`, `BASE_TERMS` and the map from standard parameters to base ones.
fn base_items(robot: &Robot, base: &BaseParameters) -> TokenStream {
    let inertial = robot.dof() * PER_LINK;
    let (count, qi, qc) = (index(inertial), quiet_item(), quiet_code());
    let names = base.parameters.iter().map(|b| b.name.as_str());
    let formulas = base.parameters.iter().map(|b| b.formula.as_str());
    let terms = base.parameters.iter().map(|b| {
        let pairs = b.terms.iter().map(|&(p, c)| {
            let (p, c) = (index(p), f64_tokens(c));
            quote!((#p, #c))
        });
        quote!(&[#(#pairs),*])
    });
    let sums = base.parameters.iter().map(|b| {
        let parts = b.terms.iter().map(|&(p, c)| {
            let value = if p < inertial {
                let p = index(p);
                quote!(s[#p])
            } else {
                let (j, c) = (index((p - inertial) / 2), index((p - inertial) % 2));
                quote!(friction[#j][#c])
            };
            if c == 1.0 {
                value
            } else {
                let c = f64_tokens(c);
                quote!(#c * #value)
            }
        });
        quote!(#(#parts)+*)
    });
    quote! {
        /// The base parameters' names: the leading standard parameter's, with `r` where it
        /// absorbed others (regrouped); friction last (`fv1`, `fc1`, `fv2`, ...).
        #qi
        pub const BASE_NAMES: [&str; BASE] = [#(#names),*];

        /// Each base parameter in the standard parameters (`m2`, `hx2`, `ixx2`, ..., `ia2`
        /// about link 2's frame origin; `fv2`, `fc2` its joint's friction).
        #qi
        pub const BASE_FORMULAS: [&str; BASE] = [#(#formulas),*];

        /// The same as `(index, coefficient)` pairs, index `11 * link + parameter` (in the order
        /// `m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz, ia`), then `11 * DOF + 2 * joint` for
        /// `fv` and `+ 1` for `fc` (links and joints from 0): the rows of the map `beta = P theta`.
        #qi
        pub const BASE_TERMS: [&[(usize, f64)]; BASE] = [#(#terms),*];

        /// `beta` from the standard parameters and the friction coefficients.
        #qc
        fn base_parameters(s: &[f64; #count], friction: &[[f64; 2]; DOF]) -> [f64; BASE] {
            [#(#sums),*]
        }
    }
}

/// `friction(k, qd)`: the friction torques, written once for every robot.
fn friction_item() -> TokenStream {
    let qc = quiet_code();
    quote! {
        /// The joint friction torques `fv qd + fc sign(qd)` (`sign(0) = 0`): what the joints lose
        /// on top of the rigid-body dynamics, so that the motors supply
        /// `tau = A qdd + b + g + friction(k, qd)`. 2 multiplications and 1 addition per joint.
        #qc
        #[inline]
        pub fn friction(k: &Constants, qd: &[f64; DOF]) -> [f64; DOF] {
            let mut f = [0.0; DOF];
            for i in 0..DOF {
                let v = qd[i];
                // Without branches: the sign of measured velocities is unpredictable.
                let sign = (v > 0.0) as u8 as f64 - (v < 0.0) as u8 as f64;
                f[i] = k.viscous[i] * v + k.coulomb[i] * sign;
            }
            f
        }
    }
}
