//! Symbolic derivation of the joint-space dynamics with Symbolica (paper section 3.1, AKB 1986):
//! the first stage of the AKB backend.
//!
//! Kinematics are built as exact polynomials in `s_i, c_i` (or `q_i` for prismatic joints) over
//! the rationals, with the table's numbers folded in as the decimals they are written as (0.8 is
//! 4/5). The inertia matrix comes from eq. (18) written in the link frames, which makes it
//! *linear* in the standard inertial parameters of each link ([`crate::parameters`]):
//!
//!   A = sum_i [ m_i V_i^T V_i + sum_a h_ia (V_i x W_i + W_i x V_i)_a + W_i^T I_i W_i ] + diag(G^2 Jm)
//!
//! with `V_i`, `W_i` the linear and angular Jacobians of frame i's origin in frame i's axes. The
//! potential energy gives g(q) = dV/dq, and the Christoffel symbols of A give B and C. Every
//! element ends as a [`trig::TrigSum`]: trigonometric monomials times linear forms in the
//! parameters, which [`constants`] turns into combined inertia constants.
//!
//! Everything here runs on the Symbolica thread ([`worker`]).

mod algebra;
mod christoffel;
pub mod constants;
mod lagrange;
pub mod trig;
pub mod worker;

use crate::error::GenerateError;
use crate::model::{JointKind, Robot};
use crate::parameters::PER_LINK;
use symbolica::domains::rational::Rational;
use trig::TrigSum;

/// The work the AKB expansion may take: term products weighted by coefficient length (see
/// `Algebra::mul`), about 0.3-1 microsecond each here. The fleet's arms take at most 25 000; a
/// 9-joint axis-aligned chain 2.2 million (seconds, and code ten times longer than the fused
/// backend's); a 6-joint chain with twisted frames 18 million by its fifth link. Past the
/// budget the expansion stops and the fused backend builds every function.
pub const BUDGET: u64 = 300_000;

/// The largest A(q), in trigonometric terms, whose Christoffel symbols are derived: the fleet's
/// arms have at most 7 000.
pub const MAX_INERTIA_TERMS: usize = 30_000;

/// Why the AKB expansion stopped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OverBudget {
    /// Where it was: `"the inertia of link 5"`, `"the Christoffel symbols"`.
    pub stage: String,
    /// The work done when it stopped (see [`BUDGET`]).
    pub work: u64,
}

impl std::fmt::Display for OverBudget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the symbolic expansion went over its budget ({} of {BUDGET} term products) at {}", self.work, self.stage)
    }
}

/// The derived dynamics of one robot, in AKB form.
#[derive(Clone, Debug)]
pub struct Derived {
    pub kinds: Vec<JointKind>,
    /// The angle of each revolute slot pair: the joints whose variables it sums. A joint whose
    /// axis is parallel to its predecessor's (no rotation between their frames, e.g. the JS-10's
    /// joints 2 and 3) gets the absolute angle `q2 + q3`, the AKB `s23, c23` variables.
    pub angles: Vec<Vec<usize>>,
    /// A(q), n x n (symmetric; both triangles filled).
    pub mass_matrix: Vec<Vec<TrigSum>>,
    /// B(q), n x n(n-1)/2, columns in the pair order of eq. (16).
    pub coriolis: Vec<Vec<TrigSum>>,
    /// C(q), n x n.
    pub centrifugal: Vec<Vec<TrigSum>>,
    /// g(q), n.
    pub gravity: Vec<TrigSum>,
    /// The table's standard parameters, exact ([`crate::parameters::index`] order).
    pub parameters: Vec<Rational>,
    /// The expansion's work (see [`BUDGET`]).
    pub work: u64,
}

/// Derives A, B, C and g of a robot with the angle sums of [`angle_sums`].
pub fn derive(robot: &Robot) -> Result<Derived, GenerateError> {
    derive_with_angles(robot, angle_sums(robot))
}

/// Derives A, B, C and g with the given trigonometric slots (see [`Derived::angles`]), on the
/// Symbolica thread ([`worker`]), without a budget. The robot is validated first.
pub fn derive_with_angles(robot: &Robot, angles: Vec<Vec<usize>>) -> Result<Derived, GenerateError> {
    robot.validate().map_err(GenerateError::Invalid)?;
    let robot = robot.clone();
    let derived = worker::on_symbolica_thread(move || derive_here(&robot, angles, u64::MAX), &worker::say_waiting)?;
    // Without a budget the expansion runs to the end.
    derived.map_err(|e| GenerateError::Budget(e.to_string()))
}

/// [`derive_with_angles`] on the calling thread, which must be the Symbolica thread, with at
/// most `budget` work (see [`BUDGET`]).
pub(crate) fn derive_here(robot: &Robot, angles: Vec<Vec<usize>>, budget: u64) -> Result<Derived, OverBudget> {
    let kinds: Vec<JointKind> = robot.joints.iter().map(|j| j.kind).collect();
    let alg = algebra::Algebra::new(&kinds, angles.clone(), budget);
    let (mass_matrix, potential) = lagrange::mass_matrix_and_potential(&alg, robot)?;
    let terms: usize = mass_matrix.iter().flatten().map(TrigSum::terms).sum();
    if terms > MAX_INERTIA_TERMS {
        return Err(OverBudget {
            stage: format!("the Christoffel symbols of an A(q) of {terms} terms (at most {MAX_INERTIA_TERMS})"),
            work: alg.work(),
        });
    }
    let gravity = (0..robot.dof()).map(|j| potential.derivative(j, &kinds, &angles)).collect();
    let (coriolis, centrifugal) = christoffel::coriolis_and_centrifugal(&mass_matrix, &kinds, &angles);
    Ok(Derived { kinds, angles, mass_matrix, coriolis, centrifugal, gravity, parameters: exact_parameters(robot), work: alg.work() })
}

/// For each joint, the joints whose variables its trigonometric slot sums: `[i]`, or the
/// predecessor's angle plus `i` when both are revolute and no rotation separates their frames.
pub fn angle_sums(robot: &Robot) -> Vec<Vec<usize>> {
    let mut angles: Vec<Vec<usize>> = Vec::with_capacity(robot.dof());
    for (i, j) in robot.joints.iter().enumerate() {
        let mut angle = vec![i];
        if i > 0 && j.kind == JointKind::Revolute && robot.joints[i - 1].kind == JointKind::Revolute {
            let between = robot.joints[i - 1].after.compose(&j.before).rotation;
            if between.iter().zip(nalgebra::Matrix3::<f64>::identity().iter()).all(|(a, b)| snap(*a) == *b) {
                angle = angles[i - 1].clone();
                angle.push(i);
            }
        }
        angles.push(angle);
    }
    angles
}

/// Each joint's own angle: no angle sums.
pub fn joint_angles(robot: &Robot) -> Vec<Vec<usize>> {
    (0..robot.dof()).map(|i| vec![i]).collect()
}

/// Snaps values within 1e-12 of 0 or +-1 to them exactly (`cos(-90 deg)` is 6e-17 in f64) so
/// that structural zeros vanish from the derivation.
pub fn snap(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        0.0
    } else if (x.abs() - 1.0).abs() < 1e-12 {
        x.signum()
    } else {
        x
    }
}

/// `x` (snapped) as the exact rational of the shortest decimal that prints it: tables are
/// written in decimals, so 0.8 is 4/5 and 0.8^2 is 16/25, not the products of binary fractions
/// (which would print as 0.6400000000000001). Every entry point validates the robot first, so
/// `x` is finite; a non-finite value (unreachable) becomes 0 rather than abort the build.
pub fn rational(x: f64) -> Rational {
    let x = snap(x);
    if x == 0.0 || !x.is_finite() {
        return Rational::zero();
    }
    // `{:e}` prints the shortest digits that round-trip: "-8.660254037844387e-1".
    let text = format!("{x:e}");
    let Some((mantissa, exponent)) = text.split_once('e') else { return Rational::zero() };
    let fraction_digits = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let (Ok(significand), Ok(exponent)) = (digits.parse::<i64>(), exponent.parse::<i32>()) else { return Rational::zero() };
    let scale = exponent - fraction_digits;
    let mut power = Rational::one();
    for _ in 0..scale.unsigned_abs() {
        power = &power * &Rational::from(10);
    }
    let magnitude = if scale >= 0 { &Rational::from(significand) * &power } else { &Rational::from(significand) / &power };
    if x < 0.0 { -magnitude } else { magnitude }
}

/// The standard parameters from the table's numbers, exactly: `h = m c`,
/// `I_origin = I_com + m (|c|^2 1 - c c^T)`, `G^2 Jm`, so that combinations that are zero on
/// paper (a symmetric link's `ixx - iyy`) are zero here too. In `LinkParameter::ALL` order.
fn exact_parameters(robot: &Robot) -> Vec<Rational> {
    let mut values = Vec::with_capacity(robot.dof() * PER_LINK);
    for (link, joint) in robot.links.iter().zip(&robot.joints) {
        let m = rational(link.mass);
        let c: [Rational; 3] = std::array::from_fn(|k| rational(link.com[k]));
        let i = |r: usize, s: usize| rational(link.inertia[(r, s)]);
        let c2 = &(&(&c[0] * &c[0]) + &(&c[1] * &c[1])) + &(&c[2] * &c[2]);
        let diagonal = |k: usize| &i(k, k) + &(&m * &(&c2 - &(&c[k] * &c[k])));
        let product = |r: usize, s: usize| &i(r, s) - &(&m * &(&c[r] * &c[s]));
        let g = rational(joint.gear_ratio.unwrap_or(1.0));
        let armature = &(&g * &g) * &rational(joint.rotor_inertia.unwrap_or(0.0));
        let h: [Rational; 3] = std::array::from_fn(|k| &m * &c[k]);
        let [hx, hy, hz] = h;
        let (ixx, iyy, izz, ixy, ixz, iyz) = (diagonal(0), diagonal(1), diagonal(2), product(0, 1), product(0, 2), product(1, 2));
        values.extend([m.clone(), hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz, armature]);
    }
    values
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters;

    #[test]
    fn rationals_are_the_decimals_written() {
        assert_eq!(rational(0.8), Rational::from(4) / Rational::from(5));
        assert_eq!(&rational(0.8) * &rational(0.8), rational(0.64));
        assert_eq!(rational(-62.6111), -(Rational::from(626111) / Rational::from(10000)));
        assert_eq!(rational(291e-6), Rational::from(291) / Rational::from(1_000_000));
        assert_eq!(rational(6.1e-17), Rational::zero(), "snapped");
        assert_eq!(rational(1.0 - 1e-13), Rational::one(), "snapped");
        assert_eq!(rational(1.5e20), &(&Rational::from(15) * &Rational::from(10_000_000_000i64)) * &Rational::from(1_000_000_000));
    }

    #[test]
    fn exact_parameters_match_the_float_ones() {
        for (name, robot) in crate::fleet::tables() {
            let exact = exact_parameters(&robot);
            for (k, (e, f)) in exact.iter().zip(parameters::values(&robot)).enumerate() {
                assert!((e.to_f64() - f).abs() <= 1e-14 * f.abs().max(1.0), "{name} {}: {} vs {f}", parameters::name(k), e.to_f64());
            }
        }
    }
}
