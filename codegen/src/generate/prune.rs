//! Significance pruning with a certified error bound (Armstrong, Khatib & Burdick 1986 dropped
//! the terms of the PUMA 560's A, B, C and g below 1 % of the largest term of each element and
//! checked the result by sampling; here the bound is proven instead).
//!
//! Each element of A, B, C and g is a sum of terms `value * monomial`, the monomial a product of
//! powers of `sin` and `cos` of a (possibly summed) joint angle, or of a prismatic joint's
//! position ([`TermTable`]). Over the **box** of the joint-position limits (the full circle for
//! a revolute joint without limits; a prismatic joint without limits cannot be bounded and is
//! refused) each term's largest magnitude is bounded exactly per angle ([`monomial_bound`]):
//! `|sin^a x cos^b x|` over an interval of `x` is largest at an end of the interval or at one of
//! its critical points inside (`tan^2 x = a/b`), and the factors of different angles multiply.
//! No sampling is involved.
//!
//! The rule: a term is dropped when its bound is below `tolerance` times the **reference** of its
//! element, the largest bound of any of the element's terms (AKB's "largest term of each
//! element", over the box). The reference never exceeds the element's certified upper bound (the
//! sum of its terms' bounds). The element's **certified error** is the sum of its dropped terms'
//! bounds: `|pruned - exact| <= error_bound` at every state in the box, whatever the reference.
//! The largest term is never dropped (the tolerance is below one), so no element loses all its
//! terms.
//!
//! The fused functions (`bias`, `dynamics`, `all`, `forward_dynamics`, the derivatives, ...) are
//! built by the recursive algorithms from the full model and stay exact; so do A, B, C or g when
//! the recursive algorithms' code for them is shorter than the pruned AKB form.

use crate::model::{JointKind, Robot};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the reference of an element is defined (written into the report).
pub const REFERENCE: &str = "the largest bound of any one term of the element over the joint-limit box";

/// The quantities that can be pruned, in [`TermTable`] order.
pub const QUANTITIES: [&str; 4] = ["mass_matrix", "coriolis_matrix", "centrifugal_matrix", "gravity"];

/// Relative allowance for the rounding of `sin`/`cos` (at most an ulp or two each) and of the
/// products in a bound: every bound is inflated by it, so that bounds stay upper bounds.
const ROUNDING: f64 = 1e-12;

/// Why a model cannot be pruned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PruneError {
    /// The tolerance is not a number in `[0, 1)`.
    #[error("prune tolerance {0} is invalid: it must be a fraction in [0, 1), e.g. 0.01 for 1 %")]
    Tolerance(f64),
    /// A prismatic joint without position limits: its terms grow without bound.
    #[error(
        "joint {joint} is prismatic and has no `limits.position`: its terms have no bound, so the model cannot be pruned (give the joint position limits)"
    )]
    UnboundedPrismatic {
        /// 1-based, as in the table.
        joint: usize,
    },
}

/// `tolerance` if it is a fraction in `[0, 1)`.
///
/// ```
/// use codegen::generate::prune::check_tolerance;
/// assert_eq!(check_tolerance(0.01), Ok(0.01));
/// assert!(check_tolerance(1.0).is_err() && check_tolerance(-0.1).is_err() && check_tolerance(f64::NAN).is_err());
/// ```
pub fn check_tolerance(tolerance: f64) -> Result<f64, PruneError> {
    if (0.0..1.0).contains(&tolerance) { Ok(tolerance) } else { Err(PruneError::Tolerance(tolerance)) }
}

/// The box of joint positions the bounds hold over: each joint's `limits.position`, or the full
/// circle `[-pi, pi]` for a revolute joint without limits (its terms are periodic).
pub fn joint_box(robot: &Robot) -> Result<Vec<[f64; 2]>, PruneError> {
    let position = robot.joints.iter().map(|j| j.limits.position).collect::<Vec<_>>();
    let prismatic = robot.joints.iter().map(|j| j.kind == JointKind::Prismatic).collect::<Vec<_>>();
    box_of(&position, &prismatic)
}

fn box_of(position: &[Option<[f64; 2]>], prismatic: &[bool]) -> Result<Vec<[f64; 2]>, PruneError> {
    position
        .iter()
        .zip(prismatic)
        .enumerate()
        .map(|(i, (p, &prismatic))| match (p, prismatic) {
            (Some(p), _) => Ok(*p),
            (None, false) => Ok([-PI, PI]),
            (None, true) => Err(PruneError::UnboundedPrismatic { joint: i + 1 }),
        })
        .collect()
}

/// One term of an element: `value * monomial`, the value its combined constant times its
/// coefficient, for the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TermValue {
    pub value: f64,
    /// Exponents `[s_1, c_1, s_2, c_2, ...]` of slot k's angle (see [`TermTable::angles`]); for a
    /// prismatic joint the first of its pair is the exponent of `q_k`.
    pub monomial: Vec<u8>,
}

/// The terms of every element of A, B, C and g in one trigonometric basis: what pruning decides
/// on. Written by the generator ([`crate::generate::akb::Akb::table`]); serializable, so that a
/// program can prune and evaluate a model at run time without the symbolic derivation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TermTable {
    pub dof: usize,
    pub prismatic: Vec<bool>,
    /// The joints whose angles slot k sums (`[k]`, or `[1, 2]` for `s23`-style angle sums).
    pub angles: Vec<Vec<usize>>,
    /// Each joint's `limits.position` (rad or m) and `limits.velocity`, from the table.
    pub position: Vec<Option<[f64; 2]>>,
    pub velocity: Vec<Option<f64>>,
    /// Row-major elements: A n x n, B n x n(n-1)/2, C n x n, g n ([`QUANTITIES`] order).
    pub quantities: [Vec<Vec<TermValue>>; 4],
}

impl TermTable {
    /// Columns of quantity `q` ([`QUANTITIES`] order).
    pub fn columns(&self, q: usize) -> usize {
        let n = self.dof;
        [n, n * n.saturating_sub(1) / 2, n, 1][q]
    }

    /// The box of [`joint_box`].
    pub fn joint_box(&self) -> Result<Vec<[f64; 2]>, PruneError> {
        box_of(&self.position, &self.prismatic)
    }

    /// The monomials' variables at `q`: `[sin, cos]` of each slot's angle, or `[q_k, 0]`.
    pub fn variables(&self, q: &[f64]) -> Vec<f64> {
        let mut vars = Vec::with_capacity(2 * self.dof);
        for (k, angle) in self.angles.iter().enumerate() {
            if self.prismatic[k] {
                vars.extend([q[k], 0.0]);
            } else {
                let x: f64 = angle.iter().map(|&j| q[j]).sum();
                vars.extend([x.sin(), x.cos()]);
            }
        }
        vars
    }
}

/// `sum value * monomial` at the variables of [`TermTable::variables`].
pub fn eval_terms(terms: &[TermValue], vars: &[f64]) -> f64 {
    terms
        .iter()
        .map(|t| t.value * t.monomial.iter().zip(vars).filter(|(e, _)| **e > 0).map(|(&e, &v)| v.powi(e as i32)).product::<f64>())
        .sum()
}

/// The largest `|monomial|` over the box: per slot, the exact maximum of `|sin^a x cos^b x|` over
/// the interval of its (summed) angle, or `max |q|^a` over a prismatic joint's limits; the slots'
/// maxima multiplied (an upper bound: the slots' angles may not reach their maxima together).
pub fn monomial_bound(monomial: &[u8], table: &TermTable, joint_box: &[[f64; 2]]) -> f64 {
    let mut bound = 1.0;
    for (k, angle) in table.angles.iter().enumerate() {
        let (a, b) = (monomial[2 * k], monomial[2 * k + 1]);
        if a == 0 && b == 0 {
            continue;
        }
        if table.prismatic[k] {
            let [lo, hi] = joint_box[k];
            bound *= lo.abs().max(hi.abs()).powi(a as i32);
        } else {
            let lo: f64 = angle.iter().map(|&j| joint_box[j][0]).sum();
            let hi: f64 = angle.iter().map(|&j| joint_box[j][1]).sum();
            bound *= trig_bound(a, b, lo, hi);
        }
    }
    bound * (1.0 + ROUNDING)
}

/// `max |sin^a x cos^b x|` over `x in [lo, hi]` (a + b > 0): the largest value at the ends and at
/// the critical points inside, `x = +-atan(sqrt(a/b)) + m pi`.
pub fn trig_bound(a: u8, b: u8, lo: f64, hi: f64) -> f64 {
    let f = |x: f64| (x.sin().abs().powi(a as i32) * x.cos().abs().powi(b as i32)).min(1.0);
    let critical = if b == 0 { PI / 2.0 } else { (a as f64 / b as f64).sqrt().atan() };
    let mut best = f(lo).max(f(hi));
    // |sin^a cos^b| has period pi: an interval of pi or more holds a global maximum.
    if hi - lo >= PI {
        return best.max(f(critical));
    }
    let slack = 1e-9;
    for base in [critical, -critical] {
        let first = ((lo - base) / PI).floor() as i64;
        for m in first..=first + 2 {
            let x = base + m as f64 * PI;
            if x >= lo - slack && x <= hi + slack {
                best = best.max(f(x));
            }
        }
    }
    best
}

/// The decision on one element.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementPruning {
    /// Whether each term (in [`TermTable`] order) is kept.
    pub keep: Vec<bool>,
    /// The bound of each term over the box.
    pub bounds: Vec<f64>,
    /// See [`REFERENCE`].
    pub reference: f64,
    /// The sum of the dropped terms' bounds: `|pruned - exact| <= error_bound` over the box.
    pub error_bound: f64,
    /// The sum of all terms' bounds: an upper bound of the element's magnitude over the box.
    pub magnitude_bound: f64,
}

impl ElementPruning {
    pub fn dropped(&self) -> usize {
        self.keep.iter().filter(|k| !**k).count()
    }
}

/// The decisions on every element of A, B, C and g.
#[derive(Clone, Debug, PartialEq)]
pub struct Pruning {
    pub tolerance: f64,
    pub joint_box: Vec<[f64; 2]>,
    /// [`QUANTITIES`] order, row-major as in [`TermTable::quantities`].
    pub quantities: [Vec<ElementPruning>; 4],
}

/// Decides which terms of `table` to drop at `tolerance` (see the module's docs). Deterministic:
/// it depends on the table's numbers only.
pub fn prune(table: &TermTable, tolerance: f64) -> Result<Pruning, PruneError> {
    let tolerance = check_tolerance(tolerance)?;
    let joint_box = table.joint_box()?;
    let bounds: [Vec<Vec<f64>>; 4] = std::array::from_fn(|q| {
        table.quantities[q]
            .iter()
            .map(|terms| terms.iter().map(|t| t.value.abs() * monomial_bound(&t.monomial, table, &joint_box)).collect())
            .collect()
    });
    let quantities = std::array::from_fn(|q| {
        bounds[q]
            .iter()
            .map(|bounds| {
                let reference = bounds.iter().fold(0.0, |m: f64, &x| m.max(x));
                let keep: Vec<bool> = bounds.iter().map(|&b| b >= tolerance * reference).collect();
                let error_bound = bounds.iter().zip(&keep).filter(|(_, k)| !**k).map(|(b, _)| b).sum::<f64>() * (1.0 + ROUNDING);
                ElementPruning { keep, bounds: bounds.clone(), reference, error_bound, magnitude_bound: bounds.iter().sum() }
            })
            .collect()
    });
    Ok(Pruning { tolerance, joint_box, quantities })
}

impl Pruning {
    /// The kept terms of every element.
    pub fn kept(&self, table: &TermTable) -> [Vec<Vec<TermValue>>; 4] {
        std::array::from_fn(|q| {
            table.quantities[q]
                .iter()
                .zip(&self.quantities[q])
                .map(|(terms, e)| terms.iter().zip(&e.keep).filter(|(_, k)| **k).map(|(t, _)| t.clone()).collect())
                .collect()
        })
    }

    /// The bound of `b(q, qd) = B [qd qd] + C [qd^2]` from the pruned B and C, per row, when
    /// `|qd_j| <= speeds[j]`: `sum_(j<k) e(B_i,jk) v_j v_k + sum_j e(C_ij) v_j^2` with `e` the
    /// elements' error bounds. `None` for a row that needs a speed that is `None`.
    pub fn bias_bound(&self, dof: usize, speeds: &[Option<f64>]) -> Vec<Option<f64>> {
        let pairs: Vec<(usize, usize)> = (0..dof).flat_map(|j| (j + 1..dof).map(move |k| (j, k))).collect();
        let (b, c) = (&self.quantities[1], &self.quantities[2]);
        (0..dof)
            .map(|i| {
                let mut sum = 0.0;
                let mut add = |e: f64, j: usize, k: usize| -> Option<()> {
                    if e > 0.0 {
                        sum += e * speeds[j]? * speeds[k]?;
                    }
                    Some(())
                };
                for (p, &(j, k)) in pairs.iter().enumerate() {
                    add(b[i * pairs.len() + p].error_bound, j, k)?;
                }
                for j in 0..dof {
                    add(c[i * dof + j].error_bound, j, j)?;
                }
                Some(sum * (1.0 + ROUNDING))
            })
            .collect()
    }

    /// The report's part on pruning; `backends` names the backend chosen for each of
    /// [`QUANTITIES`] (`None` where unknown).
    pub fn report(&self, table: &TermTable, backends: [Option<super::catalogue::Backend>; 4]) -> PruningReport {
        let n = table.dof;
        let functions: Vec<FunctionBound> = (0..4)
            .map(|q| {
                let cols = table.columns(q);
                let elements: Vec<ElementBound> = self.quantities[q]
                    .iter()
                    .enumerate()
                    .map(|(k, e)| ElementBound {
                        row: k / cols,
                        col: k % cols,
                        kept_terms: e.keep.len() - e.dropped(),
                        dropped_terms: e.dropped(),
                        reference: e.reference,
                        error_bound: e.error_bound,
                    })
                    .collect();
                // A's lower triangle repeats the upper one: count it once, as the report's terms do.
                let counted = |e: &&ElementBound| q != 0 || e.col >= e.row;
                let backend = backends[q];
                let exact = backend == Some(super::catalogue::Backend::Fused);
                FunctionBound {
                    name: QUANTITIES[q].to_string(),
                    backend,
                    emitted_exact: exact,
                    kept_terms: elements.iter().filter(counted).map(|e| e.kept_terms).sum(),
                    dropped_terms: elements.iter().filter(counted).map(|e| e.dropped_terms).sum(),
                    max_error_bound: elements.iter().fold(0.0, |m: f64, e| m.max(e.error_bound)),
                    elements,
                }
            })
            .collect();
        let unit = vec![Some(1.0); n];
        PruningReport {
            tolerance: self.tolerance,
            reference: REFERENCE.to_string(),
            joint_box: self.joint_box.clone(),
            kept_terms: functions.iter().map(|f| f.kept_terms).sum(),
            dropped_terms: functions.iter().map(|f| f.dropped_terms).sum(),
            functions,
            bias: BiasBound {
                velocity_limits: table.velocity.clone(),
                at_velocity_limits: self.bias_bound(n, &table.velocity),
                at_unit_velocity: self.bias_bound(n, &unit).into_iter().map(|b| b.unwrap_or(f64::INFINITY)).collect(),
            },
            exact: EXACT.to_string(),
        }
    }
}

/// What stays exact (written into the report).
pub const EXACT: &str = "bias, dynamics, all, forward_dynamics, mass_matrix_inverse and the derivatives are built by the recursive algorithms from the full model and are exact; so is any of A, B, C, g whose backend is `fused`";

/// Pruning in the generator's report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PruningReport {
    pub tolerance: f64,
    /// See [`REFERENCE`].
    pub reference: String,
    /// The joint-position box the bounds hold over (rad or m per joint).
    pub joint_box: Vec<[f64; 2]>,
    /// Terms kept and dropped over A (upper triangle), B, C and g.
    pub kept_terms: usize,
    pub dropped_terms: usize,
    /// Per function of [`QUANTITIES`].
    pub functions: Vec<FunctionBound>,
    pub bias: BiasBound,
    /// What is not pruned (see [`EXACT`]).
    pub exact: String,
}

/// The pruning of one of A, B, C, g.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FunctionBound {
    pub name: String,
    /// The backend whose code the module has for it.
    pub backend: Option<super::catalogue::Backend>,
    /// The module's function is the fused backend's exact code (shorter than the pruned AKB
    /// form): its error is zero; the bounds below are those of the pruned AKB form.
    pub emitted_exact: bool,
    pub kept_terms: usize,
    pub dropped_terms: usize,
    /// The largest element's certified error over the box.
    pub max_error_bound: f64,
    /// Every element, row-major.
    pub elements: Vec<ElementBound>,
}

/// The pruning of one element.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ElementBound {
    pub row: usize,
    pub col: usize,
    pub kept_terms: usize,
    pub dropped_terms: usize,
    /// See [`REFERENCE`].
    pub reference: f64,
    /// `|pruned - exact| <= error_bound` everywhere in the box: the sum of the dropped terms' bounds.
    pub error_bound: f64,
}

/// The certified error of `b = B [qd qd] + C [qd^2]` from the pruned B and C, per row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BiasBound {
    /// The table's `limits.velocity` per joint.
    pub velocity_limits: Vec<Option<f64>>,
    /// The bound for `|qd_j|` up to the velocity limits; `null` for a row whose dropped terms
    /// involve a joint without a velocity limit.
    pub at_velocity_limits: Vec<Option<f64>>,
    /// The bound for `|qd_j| <= 1` (rad/s or m/s); at a uniform speed `v` it scales by `v^2`.
    pub at_unit_velocity: Vec<f64>,
}

/// A, b and g evaluated from kept terms at run time: a pruned model without generated code (the
/// CLI's `simulate motion --prune`).
#[derive(Clone, Debug, PartialEq)]
pub struct TermModel {
    pub table: TermTable,
    pub terms: [Vec<Vec<TermValue>>; 4],
}

impl TermModel {
    /// The exact model of the table (every term).
    pub fn exact(table: TermTable) -> TermModel {
        TermModel { terms: table.quantities.clone(), table }
    }

    /// The pruned model at `tolerance`, with its decisions.
    pub fn pruned(table: TermTable, tolerance: f64) -> Result<(TermModel, Pruning), PruneError> {
        let pruning = prune(&table, tolerance)?;
        Ok((TermModel { terms: pruning.kept(&table), table }, pruning))
    }

    /// Kept terms over A (upper triangle), B, C and g.
    pub fn term_count(&self) -> usize {
        let n = self.table.dof;
        let a: usize = (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).map(|(i, j)| self.terms[0][i * n + j].len()).sum();
        a + self.terms[1..].iter().flatten().map(Vec::len).sum::<usize>()
    }

    /// A(q), row-major; b(q, qd) = B [qd qd] + C [qd^2]; g(q).
    pub fn dynamics(&self, q: &[f64], qd: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.table.dof;
        let vars = self.table.variables(q);
        let eval = |quantity: usize| -> Vec<f64> { self.terms[quantity].iter().map(|t| eval_terms(t, &vars)).collect() };
        let (a, b, c, g) = (eval(0), eval(1), eval(2), eval(3));
        let pairs: Vec<(usize, usize)> = (0..n).flat_map(|j| (j + 1..n).map(move |k| (j, k))).collect();
        let bias = (0..n)
            .map(|i| {
                let coriolis: f64 = pairs.iter().enumerate().map(|(p, &(j, k))| b[i * pairs.len() + p] * qd[j] * qd[k]).sum();
                coriolis + (0..n).map(|j| c[i * n + j] * qd[j] * qd[j]).sum::<f64>()
            })
            .collect();
        (a, bias, g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trigonometric_bounds_are_exact_at_peaks_and_ends() {
        assert!((trig_bound(1, 0, 0.1, 0.2) - 0.2f64.sin()).abs() < 1e-15);
        assert_eq!(trig_bound(1, 0, 0.0, 2.0), 1.0, "holds pi/2");
        assert_eq!(trig_bound(0, 1, -0.5, 0.5), 1.0, "holds 0");
        assert!((trig_bound(0, 1, 1.0, 2.0) - 1.0f64.cos().abs().max(2.0f64.cos().abs())).abs() < 1e-15);
        // |s c| peaks at 1/2 (x = pi/4); |s^2 c| at 2/(3 sqrt 3).
        assert!((trig_bound(1, 1, 0.0, 1.0) - 0.5).abs() < 1e-15);
        assert!((trig_bound(2, 1, -4.0, 4.0) - 2.0 / (3.0 * 3f64.sqrt())).abs() < 1e-12);
        // Dense sampling never exceeds the bound and comes close to it.
        for (a, b, lo, hi) in [(1, 2, -2.0, -0.3), (3, 1, 2.0, 2.9), (2, 2, -0.2, 0.1), (1, 0, -7.0, -6.0)] {
            let bound = trig_bound(a, b, lo, hi);
            let sampled = (0..=10_000)
                .map(|k| lo + (hi - lo) * k as f64 / 10_000.0)
                .map(|x: f64| x.sin().abs().powi(a as i32) * x.cos().abs().powi(b as i32))
                .fold(0.0, f64::max);
            assert!(sampled <= bound * (1.0 + 1e-12) && sampled >= bound - 1e-6, "{a} {b} [{lo}, {hi}]: {sampled} vs {bound}");
        }
    }

    #[test]
    fn tolerances_outside_the_unit_interval_are_refused() {
        for t in [f64::NAN, -0.01, 1.0, 5.0, f64::INFINITY] {
            let e = check_tolerance(t).unwrap_err();
            assert!(e.to_string().contains("[0, 1)"), "{e}");
        }
        assert_eq!(check_tolerance(0.0), Ok(0.0));
    }

    #[test]
    fn a_prismatic_joint_without_limits_is_named() {
        let e = box_of(&[None, None], &[false, true]).unwrap_err();
        assert_eq!(e, PruneError::UnboundedPrismatic { joint: 2 });
        assert!(e.to_string().contains("joint 2 is prismatic"), "{e}");
        assert_eq!(box_of(&[None], &[false]).unwrap(), vec![[-PI, PI]]);
    }
}
