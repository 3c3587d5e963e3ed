//! Combined inertia constants (Armstrong, Khatib & Burdick 1986).
//!
//! Every coefficient of a trigonometric monomial in A, B, C or g is a linear form in the
//! inertial parameters. Forms equal up to sign and scale become one named constant, reused
//! wherever they appear; a constant whose value is exactly zero for the table vanishes.

use crate::derive::trig::{LinearForm, Monomial, TrigSum};
use crate::symexec::LinkParameter;
use std::collections::HashMap;
use symbolica::domains::rational::Rational;

/// A combined constant: its formula in the standard link parameters and its table value.
#[derive(Clone, Debug, PartialEq)]
pub struct Constant {
    pub name: String,
    pub form: LinearForm,
    pub value: f64,
}

/// `scale * constant * monomial`.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    pub monomial: Monomial,
    pub scale: f64,
    pub constant: usize,
}

/// The constant table being built and the terms that refer to it.
#[derive(Clone, Debug, Default)]
pub struct Combined {
    pub constants: Vec<Constant>,
    index: HashMap<LinearForm, usize>,
    /// Terms dropped because their constant is exactly zero for the table.
    pub vanished: usize,
    /// The distinct (normalized) forms that vanished, in order of appearance: a parameter change
    /// that makes one of them non-zero is a change of structure the generated code cannot follow.
    pub vanished_forms: Vec<LinearForm>,
    vanished_seen: std::collections::HashSet<LinearForm>,
}

/// The name of standard parameter `k` (link numbers from 1): `m3`, `hx3`, `ixy3`, `ia3`.
pub fn parameter_name(k: usize) -> String {
    let per = LinkParameter::ALL.len();
    format!("{}{}", LinkParameter::ALL[k % per].name(), k / per + 1)
}

impl Combined {
    /// The terms of one element, registering new constants as they appear.
    pub fn element(&mut self, sum: &TrigSum, params: &[Rational]) -> Vec<Term> {
        let mut terms = Vec::with_capacity(sum.terms());
        for (mono, form) in &sum.0 {
            let Some((scale, normalized)) = form.normalize() else { continue };
            let value = normalized.value(params);
            if value.is_zero() {
                self.vanished += 1;
                if self.vanished_seen.insert(normalized.clone()) {
                    self.vanished_forms.push(normalized);
                }
                continue;
            }
            let next = self.constants.len();
            let constant = *self.index.entry(normalized.clone()).or_insert(next);
            if constant == next {
                self.constants.push(Constant { name: format!("k{next}"), form: normalized, value: value.to_f64() });
            }
            terms.push(Term { monomial: mono.clone(), scale: scale.to_f64(), constant });
        }
        terms
    }

    /// A constant's formula, e.g. `izz3 + 0.649*hx3 - ixx3`.
    pub fn formula(&self, k: usize) -> String {
        form_formula(&self.constants[k].form)
    }
}

/// A linear form written with the parameters' names.
pub fn form_formula(form: &LinearForm) -> String {
    let mut s = String::new();
    for (i, (&p, c)) in form.0.iter().enumerate() {
        let c = c.to_f64();
        let name = parameter_name(p);
        let (sign, mag) = if c < 0.0 { ("-", -c) } else { ("+", c) };
        let factor = if mag == 1.0 { String::new() } else { format!("{mag}*") };
        match i {
            0 => s.push_str(&format!("{}{factor}{name}", if c < 0.0 { "-" } else { "" })),
            _ => s.push_str(&format!(" {sign} {factor}{name}")),
        }
    }
    s
}
