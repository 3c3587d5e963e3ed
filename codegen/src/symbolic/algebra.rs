//! Exact polynomial kinematics: rigid transforms whose entries are polynomials over Q in
//! `s_i = sin q_i`, `c_i = cos q_i` (or `q_i` for a prismatic joint), reduced modulo
//! `s_i^2 + c_i^2 - 1` after every product.

// Index loops over (symmetric) matrices read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::rational;
use super::trig::{LinearForm, TrigSum};
use crate::model::{JointKind, Transform};
use std::sync::Arc;
use symbolica::domains::rational::{Q, Rational, RationalField};
use symbolica::poly::polynomial::MultivariatePolynomial;
use symbolica::symbol;

pub(super) type Poly = MultivariatePolynomial<RationalField, u8>;

pub(super) struct Algebra {
    pub(super) zero: Poly,
    /// Term products done so far (the work of schoolbook multiplication), against `budget`.
    work: std::cell::Cell<u64>,
    budget: u64,
    kinds: Vec<JointKind>,
    angles: Vec<Vec<usize>>,
}

#[derive(Clone)]
pub(super) struct SymTransform {
    pub(super) r: [[Poly; 3]; 3],
    pub(super) p: [Poly; 3],
}

impl Algebra {
    /// An algebra whose products stop (giving zero) once `budget` term products are done; the
    /// caller checks [`Algebra::over_budget`] and discards the result.
    pub(super) fn new(kinds: &[JointKind], angles: Vec<Vec<usize>>, budget: u64) -> Self {
        let names: Vec<String> = (0..kinds.len())
            .flat_map(|i| match kinds[i] {
                JointKind::Revolute => [format!("s{}", i + 1), format!("c{}", i + 1)],
                JointKind::Prismatic => [format!("q{}", i + 1), format!("unused{}", i + 1)],
            })
            .collect();
        let vars: Vec<_> = names.iter().map(|n| symbol!(n).into()).collect();
        Algebra { zero: Poly::new(&Q, None, Arc::new(vars)), work: std::cell::Cell::new(0), budget, kinds: kinds.to_vec(), angles }
    }

    /// `a * b`, counted against the budget: the expansion of a chain whose frames are not
    /// axis-aligned grows exponentially with its length, and this is where it shows. The work of
    /// a product is its term products, weighted by the size of the coefficients (twisted frames
    /// bring long rationals, whose products cost far more than those of small integers).
    pub(super) fn mul(&self, a: &Poly, b: &Poly) -> Poly {
        if self.over_budget() {
            return self.zero.clone();
        }
        let terms = (a.nterms() as u64).saturating_mul(b.nterms() as u64);
        let weight = 1 + coefficient_digits(a).saturating_mul(coefficient_digits(b)) / 256;
        self.work.set(self.work.get().saturating_add(terms.saturating_mul(weight)));
        if self.over_budget() { self.zero.clone() } else { a * b }
    }

    /// Term products done so far.
    pub(super) fn work(&self) -> u64 {
        self.work.get()
    }

    pub(super) fn over_budget(&self) -> bool {
        self.work.get() > self.budget
    }

    /// `a x b`.
    pub(super) fn cross(&self, a: &[Poly; 3], b: &[Poly; 3]) -> [Poly; 3] {
        let m = |x: &Poly, y: &Poly| self.mul(x, y);
        [&m(&a[1], &b[2]) - &m(&a[2], &b[1]), &m(&a[2], &b[0]) - &m(&a[0], &b[2]), &m(&a[0], &b[1]) - &m(&a[1], &b[0])]
    }

    /// `a . b`.
    pub(super) fn dot3(&self, a: &[Poly; 3], b: &[Poly; 3]) -> Poly {
        &(&self.mul(&a[0], &b[0]) + &self.mul(&a[1], &b[1])) + &self.mul(&a[2], &b[2])
    }

    pub(super) fn constant(&self, x: f64) -> Poly {
        self.zero.constant(rational(x))
    }

    pub(super) fn var(&self, idx: usize) -> Poly {
        let mut exps = vec![0u8; 2 * self.kinds.len()];
        exps[idx] = 1;
        self.zero.monomial(Rational::one(), exps)
    }

    pub(super) fn numeric(&self, t: &Transform) -> SymTransform {
        SymTransform {
            r: std::array::from_fn(|i| std::array::from_fn(|j| self.constant(t.rotation[(i, j)]))),
            p: std::array::from_fn(|i| self.constant(t.translation[i])),
        }
    }

    /// The joint's own motion: Rz(q_i) or Tz(q_i). When slot i holds an angle sum, q_i is the
    /// difference of the absolute angles: Rz(q_i) = Rz(phi_i) Rz(phi_(i-1))^T.
    pub(super) fn joint(&self, i: usize) -> SymTransform {
        let mut t = self.numeric(&Transform::identity());
        match self.kinds[i] {
            JointKind::Revolute => {
                let (mut s, mut c) = (self.var(2 * i), self.var(2 * i + 1));
                if self.angles[i].len() > 1 {
                    let (sp, cp) = (self.var(2 * i - 2), self.var(2 * i - 1));
                    (s, c) = (&self.mul(&s, &cp) - &self.mul(&c, &sp), &self.mul(&c, &cp) + &self.mul(&s, &sp));
                }
                t.r[0][0] = c.clone();
                t.r[0][1] = -s.clone();
                t.r[1][0] = s;
                t.r[1][1] = c;
            }
            JointKind::Prismatic => t.p[2] = self.var(2 * i),
        }
        t
    }

    /// A polynomial reduced modulo `s^2 + c^2 - 1` for every revolute slot.
    pub(super) fn reduce(&self, p: &Poly) -> Poly {
        let mut out = self.zero.clone();
        for t in p.into_iter() {
            let mut exps = t.exponents.to_vec();
            let mut term = self.zero.one();
            for (j, kind) in self.kinds.iter().enumerate() {
                if *kind == JointKind::Revolute && exps[2 * j] >= 2 {
                    // s^a = s^(a mod 2) (1 - c^2)^(a div 2)
                    let one_minus_c2 = &self.zero.one() - &(&self.var(2 * j + 1) * &self.var(2 * j + 1));
                    for _ in 0..exps[2 * j] / 2 {
                        term = &term * &one_minus_c2;
                    }
                    exps[2 * j] %= 2;
                }
            }
            out = &out + &(&term * &self.zero.monomial(t.coefficient.clone(), exps));
        }
        out
    }

    /// `a * b`, reduced.
    pub(super) fn compose(&self, a: &SymTransform, b: &SymTransform) -> SymTransform {
        let t = self.compose_raw(a, b);
        SymTransform { r: t.r.map(|row| row.map(|e| self.reduce(&e))), p: t.p.map(|e| self.reduce(&e)) }
    }

    pub(super) fn compose_raw(&self, a: &SymTransform, b: &SymTransform) -> SymTransform {
        let dot = |row: &[Poly; 3], col: &dyn Fn(usize) -> Poly| {
            let mut acc = self.zero.clone();
            for k in 0..3 {
                if !row[k].is_zero() {
                    acc = &acc + &self.mul(&row[k], &col(k));
                }
            }
            acc
        };
        SymTransform {
            r: std::array::from_fn(|i| std::array::from_fn(|j| dot(&a.r[i], &|k| b.r[k][j].clone()))),
            p: std::array::from_fn(|i| &dot(&a.r[i], &|k| b.p[k].clone()) + &a.p[i]),
        }
    }

    /// A polynomial times a parameter, as an AKB sum (not yet reduced).
    pub(super) fn regress(&self, out: &mut TrigSum, p: &Poly, param: usize) {
        let form = LinearForm([(param, Rational::one())].into_iter().collect());
        for t in p.into_iter() {
            out.add(t.exponents.to_vec(), &form, t.coefficient);
        }
    }
}

/// The length of a polynomial's first coefficient written out: a cheap, deterministic measure
/// of how long its rationals are.
fn coefficient_digits(p: &Poly) -> u64 {
    p.into_iter().next().map_or(1, |t| t.coefficient.to_string().len() as u64)
}
