//! The AKB backend (Armstrong, Khatib & Burdick 1986): derive A, B, C and g with Symbolica,
//! combine the parameter forms into named constants, and build each element in a nested
//! Horner form on the expression graph.
//!
//! Angle sums (`s23 = sin(q2 + q3)` for parallel axes) shorten arms whose dynamics depend on
//! absolute angles (gravity, the JS-10's shoulder and elbow) but lengthen others (a SCARA's,
//! which depend on the relative angle). The derivation takes milliseconds, so both bases are
//! derived and built, and the one with fewer operations for A, B, C and g together is kept; only
//! that one is emitted.

// Index loops over (symmetric) matrices read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::constant_table::{Formula, Slot, StructureCheck};
use super::prune::{self, PruneError, Pruning, TermTable, TermValue};
use super::report::TermCounts;
use crate::error::GenerateError;
use crate::graph::{Graph, Id, Input};
use crate::model::{JointKind, Robot};
use crate::symbolic::constants::{Combined, Term, coefficient_text, form_formula};
use crate::symbolic::trig::{LinearForm, TrigSum};
use crate::symbolic::{self, Derived, OverBudget, worker};
use std::time::Instant;

/// What the AKB backend built: A, B, C and g on one graph, and the constants they read.
#[derive(Clone, Debug)]
pub struct Akb {
    pub graph: Graph,
    /// Row-major outputs of each matrix, and g.
    pub mass_matrix: Vec<Id>,
    pub coriolis_matrix: Vec<Id>,
    pub centrifugal_matrix: Vec<Id>,
    pub gravity: Vec<Id>,
    /// The angle of each trigonometric input slot (see [`Derived::angles`]).
    pub angles: Vec<Vec<usize>>,
    /// Combined constants, then their scaled variants: `Input::Constant(slot)`.
    pub slots: Vec<Slot>,
    /// The combinations that vanished for the table.
    pub vanished: Vec<StructureCheck>,
    pub terms: TermCounts,
    pub vanished_terms: usize,
    /// Seconds spent in the Symbolica derivation, both bases.
    pub derivation_seconds: f64,
    /// The chosen basis's expansion work (see [`symbolic::BUDGET`]).
    pub work: u64,
    /// Every term of A, B, C and g in the chosen basis, before pruning.
    pub table: TermTable,
    /// The pruning decisions, when [`build_with`] was given a tolerance: then the graph holds
    /// the kept terms only.
    pub pruning: Option<Pruning>,
}

impl Akb {
    /// The backend when the expansion was given up: it builds nothing.
    pub fn unavailable() -> Akb {
        Akb {
            graph: Graph::new(),
            mass_matrix: Vec::new(),
            coriolis_matrix: Vec::new(),
            centrifugal_matrix: Vec::new(),
            gravity: Vec::new(),
            angles: Vec::new(),
            slots: Vec::new(),
            vanished: Vec::new(),
            terms: TermCounts::default(),
            vanished_terms: 0,
            derivation_seconds: 0.0,
            work: 0,
            table: TermTable {
                dof: 0,
                prismatic: Vec::new(),
                angles: Vec::new(),
                position: Vec::new(),
                velocity: Vec::new(),
                quantities: Default::default(),
            },
            pruning: None,
        }
    }

    /// Whether the backend built its functions.
    pub fn is_available(&self) -> bool {
        !self.mass_matrix.is_empty()
    }

    /// The graph nodes of a quantity this backend knows.
    pub fn quantity(&self, name: &str) -> Option<&[Id]> {
        Some(match name {
            "mass_matrix" => &self.mass_matrix,
            "coriolis_matrix" => &self.coriolis_matrix,
            "centrifugal_matrix" => &self.centrifugal_matrix,
            "gravity" => &self.gravity,
            _ => return None,
        })
    }

    /// Every output: A, B, C, g.
    pub fn outputs(&self) -> Vec<Id> {
        [&self.mass_matrix, &self.coriolis_matrix, &self.centrifugal_matrix, &self.gravity].into_iter().flatten().copied().collect()
    }

    /// A, B, C and g together, shared subexpressions counted once.
    pub fn operations(&self) -> usize {
        self.graph.count(&self.outputs()).arithmetic()
    }
}

/// Builds the AKB forms of `robot` (validated) on the Symbolica thread, in the better basis; or
/// why the expansion was given up (a chain whose frames are not axis-aligned, a long chain):
/// then the fused backend builds every function.
pub fn build(robot: &Robot) -> Result<Result<Akb, OverBudget>, GenerateError> {
    build_with(robot, None)
}

/// [`build`], then with `prune = Some(tolerance)` the terms that [`prune::prune`] drops are left
/// out of the graph. The basis is the one the exact forms are shortest in, so that the pruned
/// forms are the exact module's with terms removed (same constants, same variables). A tolerance
/// outside `[0, 1)` or a prismatic joint without position limits is an error, checked before
/// any derivation.
pub fn build_with(robot: &Robot, prune: Option<f64>) -> Result<Result<Akb, OverBudget>, GenerateError> {
    if let Some(tolerance) = prune {
        prune::check_tolerance(tolerance).map_err(GenerateError::Prune)?;
        prune::joint_box(robot).map_err(GenerateError::Prune)?;
    }
    let robot = robot.clone();
    worker::on_symbolica_thread(move || build_here(&robot, prune), &worker::say_waiting)?.map_err(GenerateError::Prune)
}

fn build_here(robot: &Robot, prune: Option<f64>) -> Result<Result<Akb, OverBudget>, PruneError> {
    let (plain, sums) = (symbolic::joint_angles(robot), symbolic::angle_sums(robot));
    let mut seconds = 0.0;
    let mut best = build_basis(robot, plain.clone(), &mut seconds, None)?;
    if sums != plain {
        let candidate = build_basis(robot, sums, &mut seconds, None)?;
        // Ties keep the angle sums: fewer distinct trigonometric inputs.
        best = match (best, candidate) {
            (Ok(b), Ok(c)) => Ok(if c.operations() <= b.operations() { c } else { b }),
            (Ok(b), Err(_)) => Ok(b),
            (Err(_), c) => c,
        };
    }
    if let (Some(tolerance), Ok(exact)) = (prune, &best) {
        // Derived again (milliseconds) in the chosen basis, and pruned there.
        best = build_basis(robot, exact.angles.clone(), &mut seconds, Some(tolerance))?;
    }
    Ok(best.map(|b| Akb { derivation_seconds: seconds, ..b }))
}

/// Derives, combines and builds the graph in one trigonometric basis, within the expansion's
/// budget, pruned at `prune` if given; adds the derivation time to `seconds`.
fn build_basis(
    robot: &Robot,
    angles: Vec<Vec<usize>>,
    seconds: &mut f64,
    prune: Option<f64>,
) -> Result<Result<Akb, OverBudget>, PruneError> {
    let start = Instant::now();
    let derived = symbolic::derive_here(robot, angles, symbolic::BUDGET);
    *seconds += start.elapsed().as_secs_f64();
    let derived = match derived {
        Ok(d) => d,
        Err(over) => return Ok(Err(over)),
    };
    let mut elements = Elements::combine(&derived);
    let table = elements.table(robot, &derived);
    let pruning = match prune {
        Some(tolerance) => {
            let pruning = prune::prune(&table, tolerance)?;
            elements.retain(&pruning);
            Some(pruning)
        }
        None => None,
    };
    let prismatic: Vec<bool> = derived.kinds.iter().map(|k| *k == JointKind::Prismatic).collect();
    let mut builder = GraphBuilder { graph: Graph::new(), variants: Vec::new(), constants: elements.combined.constants.len(), prismatic };
    let mass_matrix = builder.elements(elements.a.iter().flatten());
    let coriolis_matrix = builder.elements(elements.b.iter().flatten());
    let centrifugal_matrix = builder.elements(elements.c.iter().flatten());
    let gravity = builder.elements(elements.g.iter());
    let slots = slots(&elements.combined, &builder.variants);
    let vanished = elements.combined.vanished_forms.iter().map(check).collect();
    Ok(Ok(Akb {
        graph: builder.graph,
        mass_matrix,
        coriolis_matrix,
        centrifugal_matrix,
        gravity,
        angles: derived.angles,
        slots,
        vanished,
        terms: elements.term_counts(),
        vanished_terms: elements.combined.vanished,
        derivation_seconds: 0.0,
        work: derived.work,
        table,
        pruning,
    }))
}

/// The combined terms of every element of A, B, C and g.
struct Elements {
    a: Vec<Vec<Vec<Term>>>,
    b: Vec<Vec<Vec<Term>>>,
    c: Vec<Vec<Vec<Term>>>,
    g: Vec<Vec<Term>>,
    combined: Combined,
}

impl Elements {
    /// Registers constants in the order A (upper triangle), g, B, C, so that the names follow
    /// the order a reader meets them.
    fn combine(d: &Derived) -> Elements {
        let mut combined = Combined::default();
        let n = d.kinds.len();
        let mut a = vec![vec![Vec::new(); n]; n];
        for j in 0..n {
            for k in j..n {
                a[j][k] = combined.element(&d.mass_matrix[j][k], &d.parameters);
                a[k][j] = a[j][k].clone();
            }
        }
        let g = d.gravity.iter().map(|e| combined.element(e, &d.parameters)).collect();
        let mut rows = |m: &[Vec<TrigSum>]| -> Vec<Vec<Vec<Term>>> {
            m.iter().map(|row| row.iter().map(|e| combined.element(e, &d.parameters)).collect()).collect()
        };
        let b = rows(&d.coriolis);
        let c = rows(&d.centrifugal);
        Elements { a, b, c, g, combined }
    }

    /// The terms' values for the table, in the order of [`TermTable::quantities`].
    fn table(&self, robot: &Robot, d: &Derived) -> TermTable {
        let value = |t: &Term| TermValue { value: t.scale * self.combined.constants[t.constant].value, monomial: t.monomial.clone() };
        let values = |m: &[Vec<Vec<Term>>]| -> Vec<Vec<TermValue>> { m.iter().flatten().map(|e| e.iter().map(value).collect()).collect() };
        TermTable {
            dof: d.kinds.len(),
            prismatic: d.kinds.iter().map(|k| *k == JointKind::Prismatic).collect(),
            angles: d.angles.clone(),
            position: robot.joints.iter().map(|j| j.limits.position).collect(),
            velocity: robot.joints.iter().map(|j| j.limits.velocity).collect(),
            quantities: [values(&self.a), values(&self.b), values(&self.c), self.g.iter().map(|e| e.iter().map(value).collect()).collect()],
        }
    }

    /// Leaves out the terms that `pruning` drops (same element order as [`Elements::table`]).
    fn retain(&mut self, pruning: &Pruning) {
        let mut matrices = [&mut self.a, &mut self.b, &mut self.c];
        for (q, m) in matrices.iter_mut().enumerate() {
            for (terms, decision) in m.iter_mut().flatten().zip(&pruning.quantities[q]) {
                let mut keep = decision.keep.iter();
                terms.retain(|_| keep.next().copied().unwrap_or(true));
            }
        }
        for (terms, decision) in self.g.iter_mut().zip(&pruning.quantities[3]) {
            let mut keep = decision.keep.iter();
            terms.retain(|_| keep.next().copied().unwrap_or(true));
        }
    }

    fn term_counts(&self) -> TermCounts {
        let count = |m: &[Vec<Vec<Term>>], symmetric: bool| -> usize {
            let upper = |(i, row): (usize, &Vec<Vec<Term>>)| row.iter().skip(if symmetric { i } else { 0 }).map(Vec::len).sum::<usize>();
            m.iter().enumerate().map(upper).sum()
        };
        TermCounts {
            mass_matrix: count(&self.a, true),
            coriolis: count(&self.b, false),
            centrifugal: count(&self.c, false),
            gravity: self.g.iter().map(Vec::len).sum(),
        }
    }
}

/// Builds elements on one graph, discovering the scaled variants `|scale| * K` of the constants.
struct GraphBuilder {
    graph: Graph,
    /// `(constant, |scale|, |scale| as text)` of each variant, slots `constants..`.
    variants: Vec<(usize, f64, String)>,
    constants: usize,
    prismatic: Vec<bool>,
}

impl GraphBuilder {
    fn elements<'a>(&mut self, elements: impl Iterator<Item = &'a Vec<Term>>) -> Vec<Id> {
        elements.map(|terms| self.horner(terms)).collect()
    }

    /// The constant input that holds `|scale| * K` and whether the term is negative, so that
    /// scale factors are folded into constants instead of multiplied at run time.
    fn coefficient(&mut self, t: &Term) -> (Input, bool) {
        let (scale, negative) = (t.scale.abs(), t.scale < 0.0);
        if scale == 1.0 {
            return (Input::Constant(t.constant), negative);
        }
        let slot = match self.variants.iter().position(|&(c, s, _)| c == t.constant && s == scale) {
            Some(i) => i,
            None => {
                let magnitude = if negative { -t.exact_scale.clone() } else { t.exact_scale.clone() };
                self.variants.push((t.constant, scale, coefficient_text(&magnitude)));
                self.variants.len() - 1
            }
        };
        (Input::Constant(self.constants + slot), negative)
    }

    /// How the variables of a trigonometric monomial map to graph inputs.
    fn variable(&self, var: usize) -> Input {
        let joint = var / 2;
        match (self.prismatic[joint], var % 2) {
            (true, _) => Input::Q(joint),
            (false, 0) => Input::Sin(joint),
            (false, _) => Input::Cos(joint),
        }
    }

    /// `sum_t scale_t * K_t * monomial_t` in a nested (multivariate Horner) form: the variable
    /// that occurs in most terms is factored out first, recursively, so that monomials are never
    /// formed term by term and equal sub-forms across elements become one node.
    fn horner(&mut self, terms: &[Term]) -> Id {
        let items: Vec<(Vec<u8>, Id)> = terms
            .iter()
            .map(|t| {
                let (input, negative) = self.coefficient(t);
                let k = self.graph.input(input);
                (t.monomial.clone(), if negative { self.graph.neg(k) } else { k })
            })
            .collect();
        self.horner_items(items)
    }

    fn horner_items(&mut self, items: Vec<(Vec<u8>, Id)>) -> Id {
        let Some(first) = items.first() else { return self.graph.zero() };
        let vars = first.0.len();
        let most_frequent =
            (0..vars).map(|v| (items.iter().filter(|(m, _)| m[v] > 0).count(), v)).max_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)));
        match most_frequent {
            Some((count, v)) if count > 0 => {
                let (mut with, without): (Vec<_>, Vec<_>) = items.into_iter().partition(|(m, _)| m[v] > 0);
                for (m, _) in &mut with {
                    m[v] -= 1;
                }
                let quotient = self.horner_items(with);
                let rest = self.horner_items(without);
                let x = self.graph.input(self.variable(v));
                let product = self.graph.mul(x, quotient);
                self.graph.add(product, rest)
            }
            _ => self.graph.sum(items.into_iter().map(|(_, c)| c)),
        }
    }
}

/// The combined constants' and the variants' fields.
fn slots(combined: &Combined, variants: &[(usize, f64, String)]) -> Vec<Slot> {
    let mut slots: Vec<Slot> = combined
        .constants
        .iter()
        .map(|c| Slot {
            name: c.name.clone(),
            formula_text: form_formula(&c.form),
            value: c.value,
            formula: Formula::Linear(terms(&c.form)),
        })
        .collect();
    let mut uses = vec![0usize; combined.constants.len()];
    for (base, scale, text) in variants {
        let (base, scale) = (*base, *scale);
        uses[base] += 1;
        let name = format!("k{base}_{}", uses[base]);
        let formula_text = format!("{text} * k{base}");
        slots.push(Slot { name, formula_text, value: scale * combined.constants[base].value, formula: Formula::Scaled { base, scale } });
    }
    slots
}

fn terms(form: &LinearForm) -> Vec<(usize, f64)> {
    form.0.iter().map(|(&p, c)| (p, c.to_f64())).collect()
}

fn check(form: &LinearForm) -> StructureCheck {
    StructureCheck { combination: form_formula(form), terms: terms(form) }
}
