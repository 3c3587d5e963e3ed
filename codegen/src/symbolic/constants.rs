//! Combined inertia constants (Armstrong, Khatib & Burdick 1986).
//!
//! Every coefficient of a trigonometric monomial in A, B, C or g is a linear form in the
//! inertial parameters. Forms equal up to sign and scale become one named constant, reused
//! wherever they appear; a constant whose value is exactly zero for the table vanishes.

use crate::symbolic::trig::{LinearForm, Monomial, TrigSum};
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
    /// `scale`, exactly.
    pub exact_scale: Rational,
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
            terms.push(Term { monomial: mono.clone(), scale: scale.to_f64(), exact_scale: scale, constant });
        }
        terms
    }

    /// A constant's formula, e.g. `izz3 + 0.649*hx3 - ixx3`.
    pub fn formula(&self, k: usize) -> String {
        form_formula(&self.constants[k].form)
    }
}

/// A linear form written with the parameters' names, coefficients as the decimals or fractions
/// they are: `izz3 + 0.649*hx3 - ixx3`, `(1/3)*m2`.
pub fn form_formula(form: &LinearForm) -> String {
    let mut s = String::new();
    for (i, (&p, c)) in form.0.iter().enumerate() {
        let negative = c < &Rational::zero();
        let magnitude = if negative { -c.clone() } else { c.clone() };
        let factor = if magnitude == Rational::one() { String::new() } else { format!("{}*", coefficient_text(&magnitude)) };
        let name = crate::parameters::name(p);
        match (i, negative) {
            (0, true) => s.push_str(&format!("-{factor}{name}")),
            (0, false) => s.push_str(&format!("{factor}{name}")),
            (_, true) => s.push_str(&format!(" - {factor}{name}")),
            (_, false) => s.push_str(&format!(" + {factor}{name}")),
        }
    }
    s
}

/// A positive rational as its shortest decimal when that decimal is exactly it, else `(p/q)`.
pub fn coefficient_text(c: &Rational) -> String {
    let f = c.to_f64();
    if &super::rational(f) == c { format!("{f}") } else { format!("({c})") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formulas_print_decimals_and_fractions() {
        let mut form = LinearForm::default();
        form.add_term(0, &Rational::one());
        form.add_term(12, &(Rational::from(-649) / Rational::from(1000)));
        form.add_term(13, &(Rational::from(1) / Rational::from(3)));
        assert_eq!(form_formula(&form), "m1 - 0.649*hx2 + (1/3)*hy2");
    }
}
