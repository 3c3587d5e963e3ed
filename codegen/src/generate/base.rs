//! The minimal (base) parameters of a module and the nodes of its regressor.
//!
//! The joint torques are linear in the standard parameters `theta` (eleven per link, see
//! [`crate::parameters`], then `fv, fc` per joint): `tau = W(q, qd, qdd) theta`. Columns of W
//! that are identically zero (a parameter the torques never see) or linear combinations of
//! other columns (Khalil's regrouping) cannot be identified. The base parameters are the
//! columns kept by a greedy pass in a fixed order, each absorbing the dependent columns:
//! `beta_k = theta_k + sum_d c_kd theta_d`, so that `tau = Y_b(q, qd, qdd) beta` exactly, with
//! `Y_b` the kept columns of W.
//!
//! The columns are the gradient of the fused graph's Newton-Euler `tau(q, qd, qdd)` with respect
//! to the standard parameters, by reverse mode (`graph::diff::parameter_gradients`: each joint's
//! axis carried out to the links once, shared by the links' columns), so `Y_b` is built from the
//! same recursions as the dynamics and is exact for every parameter set the module can represent: the parameters that are zero
//! in the table are literal zeros of the graph (structure), except the rotor armatures, which
//! are always live. Dependencies are found numerically, on W stacked over pseudo-random states
//! (fixed seed, so the choice is reproducible); the coefficients `c_kd` are solved by least
//! squares on the same samples and kept to twelve significant digits when that is what they are.
//! Friction columns (`qd_i`, `sign(qd_i)` on row i) are always independent and come last.

use crate::graph::diff::parameter_gradients;
use crate::graph::{Graph, Id, Input};
use crate::model::{JointKind, Robot};
use crate::parameters::{self, LinkParameter, PER_LINK};
use nalgebra::{DMatrix, DVector};

/// One base parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseParameter {
    /// Its name: the kept standard parameter's (`izz3`, `fv2`), with `r` appended when it
    /// absorbed others (`iyy1r`, Khalil's "regrouped").
    pub name: String,
    /// `beta = sum c theta_p` over `(p, c)`, `p` in the identification layout: `PER_LINK * link +
    /// parameter`, then `fv, fc` of joint 1, 2, ... (index `PER_LINK * dof + 2 j` and `+ 1`).
    pub terms: Vec<(usize, f64)>,
    /// The formula as a person reads it: `iyy1 + ia1 + 0.01*m1 + 0.2*hx1`.
    pub formula: String,
    /// Its value for the table.
    pub value: f64,
}

/// The base parameters and the regressor's nodes.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    pub parameters: Vec<BaseParameter>,
    /// `Y_b`, row-major: `regressor[i][k] = d tau_i / d beta_k`.
    pub regressor: Vec<Vec<Id>>,
}

/// States at which W is stacked for the rank decisions: twice as many rows as columns, and
/// some to spare.
fn sample_count(columns: usize, dof: usize) -> usize {
    2 * columns / dof.max(1) + 8
}
/// A column whose part outside the span of the kept ones is below this (relative to its norm)
/// is dependent on them. Dependent columns leave rounding, about 1e-15; independent ones, at
/// random states, far more than this.
const DEPENDENT: f64 = 1e-9;

/// Standard parameters in the order the greedy pass prefers to keep them (so that the
/// regrouped parameters are inertia entries and the absorbed ones masses and first moments,
/// as in Khalil's grouping): links base to tip, inertia entries first, the mass last.
const PREFERENCE: [LinkParameter; PER_LINK] = [
    LinkParameter::Izz,
    LinkParameter::Ixx,
    LinkParameter::Iyy,
    LinkParameter::Ixy,
    LinkParameter::Ixz,
    LinkParameter::Iyz,
    LinkParameter::Hx,
    LinkParameter::Hy,
    LinkParameter::Hz,
    LinkParameter::Armature,
    LinkParameter::Mass,
];

impl BaseParameters {
    /// The base parameters of `robot` from `tau` (graph nodes of `A qdd + b + g`, linear in the
    /// live standard parameters, which are `Input::Parameter` nodes), adding the regressor's
    /// nodes to `g`.
    pub fn find(robot: &Robot, g: &mut Graph, tau: &[Id]) -> BaseParameters {
        let n = robot.dof();
        let order: Vec<usize> = (0..n).flat_map(|link| PREFERENCE.map(|p| parameters::index(link, p))).collect();
        let gradients = parameter_gradients(g, tau, &order);
        let columns: Vec<(usize, Vec<Id>)> = order
            .iter()
            .enumerate()
            .map(|(k, &p)| (p, gradients.iter().map(|row| row[k]).collect::<Vec<Id>>()))
            .filter(|(_, column)| column.iter().any(|&id| !g.is_zero(id)))
            .collect();
        let samples = Samples::new(robot, sample_count(columns.len(), n));
        let nodes: Vec<Vec<Id>> = columns.iter().map(|(_, c)| c.clone()).collect();
        let stacked = samples.stack(g, &nodes);
        let (kept, combination) = select(&stacked);
        let values = parameters::values_with_friction(robot);
        let mut parameters: Vec<BaseParameter> = kept
            .iter()
            .zip(&combination)
            .map(|(&k, absorbed)| {
                let mut terms = vec![(columns[k].0, 1.0)];
                terms.extend(absorbed.iter().map(|&(d, c)| (columns[d].0, c)));
                base_parameter(&terms, &values)
            })
            .collect();
        let mut regressor: Vec<Vec<Id>> = (0..n).map(|i| kept.iter().map(|&k| columns[k].1[i]).collect()).collect();
        for j in 0..n {
            add_friction(g, robot, j, &mut parameters, &mut regressor, &values);
        }
        BaseParameters { parameters, regressor }
    }

    /// Number of base parameters.
    pub fn len(&self) -> usize {
        self.parameters.len()
    }

    /// True when there are none (a robot whose torques depend on no parameter).
    pub fn is_empty(&self) -> bool {
        self.parameters.is_empty()
    }
}

/// Joint j's viscous and Coulomb columns: `qd_j` and `sign(qd_j)` on row j.
fn add_friction(g: &mut Graph, robot: &Robot, j: usize, parameters: &mut Vec<BaseParameter>, regressor: &mut [Vec<Id>], values: &[f64]) {
    let n = robot.dof();
    let qd = g.input(Input::Qd(j));
    let sign = g.sign(qd);
    for (offset, node) in [(0, qd), (1, sign)] {
        parameters.push(base_parameter(&[(PER_LINK * n + 2 * j + offset, 1.0)], values));
        for (i, row) in regressor.iter_mut().enumerate() {
            row.push(if i == j { node } else { g.zero() });
        }
    }
}

fn base_parameter(terms: &[(usize, f64)], values: &[f64]) -> BaseParameter {
    let names: Vec<String> = terms.iter().map(|&(p, _)| parameters::name_with_friction(p, values.len() / (PER_LINK + 2))).collect();
    let name = if terms.len() == 1 { names[0].clone() } else { format!("{}r", names[0]) };
    let mut formula = names[0].clone();
    for (&(_, c), name) in terms.iter().zip(&names).skip(1) {
        let sign = if c < 0.0 { "-" } else { "+" };
        let magnitude = c.abs();
        formula += &if magnitude == 1.0 { format!(" {sign} {name}") } else { format!(" {sign} {magnitude}*{name}") };
    }
    let value = terms.iter().map(|&(p, c)| c * values[p]).sum();
    BaseParameter { name, terms: terms.to_vec(), formula, value }
}

/// The greedy pass: the columns kept, in order, and for each the dependent columns it absorbs
/// with their coefficients (`column_d = sum_k c_kd column_k`).
fn select(w: &DMatrix<f64>) -> (Vec<usize>, Vec<Vec<(usize, f64)>>) {
    let mut kept: Vec<usize> = Vec::new();
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut dependent = Vec::new();
    for k in 0..w.ncols() {
        let column = w.column(k).into_owned();
        let norm = column.norm();
        // Twice-orthogonalized Gram-Schmidt: what is left outside the kept columns' span.
        let mut rest = column.clone();
        for _ in 0..2 {
            for b in &basis {
                rest -= b * b.dot(&rest);
            }
        }
        if rest.norm() > DEPENDENT * norm {
            basis.push(&rest / rest.norm());
            kept.push(k);
        } else {
            dependent.push(k);
        }
    }
    let kept_columns = w.select_columns(&kept);
    let qr = kept_columns.clone().qr();
    let mut absorbed = vec![Vec::new(); kept.len()];
    for d in dependent {
        let rhs = qr.q().transpose() * w.column(d);
        let coefficients = qr.r().solve_upper_triangular(&rhs).unwrap_or_else(|| DVector::zeros(kept.len()));
        for (slot, &c) in coefficients.iter().enumerate() {
            let c = tidy(c);
            if c != 0.0 {
                absorbed[slot].push((d, c));
            }
        }
    }
    (kept, absorbed)
}

/// A least-squares coefficient as what it is: 0 below rounding, otherwise its value to twelve
/// significant digits when it is within rounding of that (`0.649^2 = 0.421201`).
fn tidy(c: f64) -> f64 {
    if c.abs() < 1e-11 {
        return 0.0;
    }
    let digits = 11 - c.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    let rounded = (c * scale).round() / scale;
    if (rounded - c).abs() <= 1e-12 * c.abs() { rounded } else { c }
}

/// Pseudo-random states for the rank decisions: q uniform on the circle (prismatic joints
/// within their limits or +-1 m), qd and qdd uniform in +-2.
struct Samples {
    states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

impl Samples {
    fn new(robot: &Robot, count: usize) -> Samples {
        let mut rng = SplitMix(0x5eed_ba5e);
        let state = |rng: &mut SplitMix| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
            let q = robot
                .joints
                .iter()
                .map(|j| match (j.kind, j.limits.position) {
                    (JointKind::Prismatic, Some([lo, hi])) => lo + (hi - lo) * rng.unit(),
                    (JointKind::Prismatic, None) => 2.0 * rng.unit() - 1.0,
                    (JointKind::Revolute, _) => std::f64::consts::PI * (2.0 * rng.unit() - 1.0),
                })
                .collect();
            let mut around = || (0..robot.dof()).map(|_| 4.0 * rng.unit() - 2.0).collect::<Vec<f64>>();
            let qd = around();
            (q, qd, around())
        };
        Samples { states: (0..count).map(|_| state(&mut rng)).collect() }
    }

    /// The columns' values at every sample, stacked: `dof` rows per sample.
    fn stack(&self, g: &Graph, columns: &[Vec<Id>]) -> DMatrix<f64> {
        let n = columns.first().map_or(0, Vec::len);
        let flat: Vec<Id> = columns.iter().flatten().copied().collect();
        let mut w = DMatrix::zeros(n * self.states.len(), columns.len());
        for (s, (q, qd, qdd)) in self.states.iter().enumerate() {
            let input = |i: Input| match i {
                Input::Q(j) => q[j],
                Input::Qd(j) => qd[j],
                Input::Qdd(j) => qdd[j],
                Input::Sin(j) => q[j].sin(),
                Input::Cos(j) => q[j].cos(),
                _ => f64::NAN,
            };
            for (k, v) in g.eval(&flat, &input).into_iter().enumerate() {
                w[(s * n + k % n, k / n)] = v;
            }
        }
        w
    }
}

/// A small deterministic generator (SplitMix64): the same samples on every machine.
struct SplitMix(u64);

impl SplitMix {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tidy_keeps_short_decimals_and_drops_rounding() {
        assert_eq!(tidy(0.421_201_000_000_000_3), 0.421201);
        assert_eq!(tidy(3e-13), 0.0);
        assert_eq!(tidy(-0.649), -0.649);
        let odd = 0.123_456_789_012_345_6;
        assert_eq!(tidy(odd), odd);
    }

    #[test]
    fn dependent_columns_are_absorbed_by_the_kept_ones() {
        // Columns: a, b, a + 2b, 0.5 a.
        let a = DVector::from_vec(vec![1.0, 0.0, 2.0, -1.0]);
        let b = DVector::from_vec(vec![0.0, 1.0, 1.0, 3.0]);
        let w = DMatrix::from_columns(&[a.clone(), b.clone(), &a + &b * 2.0, &a * 0.5]);
        let (kept, absorbed) = select(&w);
        assert_eq!(kept, [0, 1]);
        assert_eq!(absorbed[0], [(2, 1.0), (3, 0.5)]);
        assert_eq!(absorbed[1], [(2, 2.0)]);
    }
}
