//! Sums of trigonometric monomials with parameter-linear coefficients: the AKB form.
//!
//! A dynamics element is `sum_m mono_m(s, c) * L_m(p)`, where `mono_m` is a product of powers of
//! `s_i = sin q_i`, `c_i = cos q_i` (or of `q_i` for a prismatic joint) and `L_m` is a linear form
//! in the inertial parameters. The form is kept canonical by reducing modulo
//! `s_i^2 + c_i^2 - 1` (no `s_i` power above one), so that equal functions have equal
//! representations and d/dq_i is a rule on exponents.

use crate::model::JointKind;
use std::collections::BTreeMap;
use symbolica::domains::rational::Rational;

/// Exponents of the trigonometric variables: `[s_1, c_1, s_2, c_2, ...]`; for a prismatic joint
/// the first slot of its pair is `q_i` and the second stays zero.
pub type Monomial = Vec<u8>;

/// A linear form in the inertial parameters (parameter index -> rational coefficient).
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct LinearForm(pub BTreeMap<usize, Rational>);

impl LinearForm {
    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// `self += factor * other`.
    pub fn add_scaled(&mut self, other: &LinearForm, factor: &Rational) {
        for (&p, c) in &other.0 {
            self.add_term(p, &(c * factor));
        }
    }

    pub fn add_term(&mut self, param: usize, coeff: &Rational) {
        if coeff.is_zero() {
            return;
        }
        let entry = self.0.entry(param).or_insert_with(Rational::zero);
        *entry = &*entry + coeff;
        if entry.is_zero() {
            self.0.remove(&param);
        }
    }

    /// The value at exact parameter values.
    pub fn value(&self, params: &[Rational]) -> Rational {
        let mut v = Rational::zero();
        for (&p, c) in &self.0 {
            v = &v + &(c * &params[p]);
        }
        v
    }

    /// `(scale, normalized)` with `self = scale * normalized` and the normalized form's first
    /// coefficient equal to one: forms equal up to sign and scale share a normalized form.
    pub fn normalize(&self) -> Option<(Rational, LinearForm)> {
        let (_, first) = self.0.iter().next()?;
        let scale = first.clone();
        let inv = scale.inv();
        Some((scale, LinearForm(self.0.iter().map(|(&p, c)| (p, c * &inv)).collect())))
    }
}

/// One dynamics element in AKB form.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrigSum(pub BTreeMap<Monomial, LinearForm>);

impl TrigSum {
    pub fn add(&mut self, mono: Monomial, form: &LinearForm, factor: &Rational) {
        if factor.is_zero() || form.is_zero() {
            return;
        }
        let entry = self.0.entry(mono.clone()).or_default();
        entry.add_scaled(form, factor);
        if entry.is_zero() {
            self.0.remove(&mono);
        }
    }

    pub fn add_sum(&mut self, other: &TrigSum, factor: &Rational) {
        for (m, f) in &other.0 {
            self.add(m.clone(), f, factor);
        }
    }

    pub fn terms(&self) -> usize {
        self.0.len()
    }

    /// Reduces modulo `s_i^2 + c_i^2 - 1` for the revolute joints: `s^a -> s^(a-2) (1 - c^2)`.
    pub fn reduce(&self, kinds: &[JointKind]) -> TrigSum {
        let mut out = TrigSum::default();
        let one = Rational::one();
        for (m, f) in &self.0 {
            reduce_into(&mut out, m.clone(), f, &one, kinds);
        }
        out
    }

    /// `d/dq_j`, reduced, where slot k holds the angle `sum_{i in angles[k]} q_i`: the sum of
    /// the partial derivatives by every angle that contains `q_j`.
    pub fn derivative(&self, j: usize, kinds: &[JointKind], angles: &[Vec<usize>]) -> TrigSum {
        let mut out = TrigSum::default();
        for (k, angle) in angles.iter().enumerate() {
            if angle.contains(&j) {
                out.add_sum(&self.partial(k, kinds), &Rational::one());
            }
        }
        out.reduce(kinds)
    }

    /// The partial derivative by the angle (or prismatic variable) of slot pair `j`, unreduced.
    fn partial(&self, j: usize, kinds: &[JointKind]) -> TrigSum {
        let mut out = TrigSum::default();
        for (m, f) in &self.0 {
            let (a, b) = (m[2 * j], m[2 * j + 1]);
            match kinds[j] {
                JointKind::Revolute => {
                    // d(s^a c^b) = a s^(a-1) c^(b+1) - b s^(a+1) c^(b-1)
                    if a > 0 {
                        let mut d = m.clone();
                        d[2 * j] -= 1;
                        d[2 * j + 1] += 1;
                        out.add(d, f, &Rational::from(a as i64));
                    }
                    if b > 0 {
                        let mut d = m.clone();
                        d[2 * j] += 1;
                        d[2 * j + 1] -= 1;
                        out.add(d, f, &Rational::from(-(b as i64)));
                    }
                }
                JointKind::Prismatic => {
                    if a > 0 {
                        let mut d = m.clone();
                        d[2 * j] -= 1;
                        out.add(d, f, &Rational::from(a as i64));
                    }
                }
            }
        }
        out
    }

    /// Evaluates at the given trig values and parameter values (for checks).
    pub fn eval(&self, vars: &[f64], params: &[f64]) -> f64 {
        self.0
            .iter()
            .map(|(m, f)| {
                let mono: f64 = m.iter().zip(vars).map(|(&e, &v)| v.powi(e as i32)).product();
                let lin: f64 = f.0.iter().map(|(&p, c)| c.to_f64() * params[p]).sum();
                mono * lin
            })
            .sum()
    }
}

fn reduce_into(out: &mut TrigSum, m: Monomial, f: &LinearForm, factor: &Rational, kinds: &[JointKind]) {
    for (j, kind) in kinds.iter().enumerate() {
        if *kind == JointKind::Revolute && m[2 * j] >= 2 {
            let mut base = m.clone();
            base[2 * j] -= 2;
            let mut with_c2 = base.clone();
            with_c2[2 * j + 1] += 2;
            reduce_into(out, base, f, factor, kinds);
            reduce_into(out, with_c2, f, &(-factor.clone()), kinds);
            return;
        }
    }
    out.add(m, f, factor);
}
