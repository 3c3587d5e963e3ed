//! Symbolic derivation of the joint-space dynamics with Symbolica (paper section 3.1, AKB 1986).
//!
//! Kinematics are built as exact polynomials in `s_i, c_i` (or `q_i` for prismatic joints) over
//! the rationals, with the table's D-H numbers folded in. The inertia matrix comes from eq. (18)
//! written in the link frames, which makes it *linear* in the standard inertial parameters of
//! each link (mass m, first moment h = m c, inertia about the frame origin, rotor armature):
//!
//!   A = sum_i [ m_i V_i^T V_i + sum_a h_ia (V_i x W_i + W_i x V_i)_a + W_i^T I_i W_i ] + diag(G^2 Jm)
//!
//! with `V_i`, `W_i` the linear and angular Jacobians of frame i's origin in frame i's axes. The
//! potential energy gives g(q) = dV/dq, and the Christoffel symbols of A give B and C. Every element
//! ends as a [`trig::TrigSum`]: trigonometric monomials times linear forms in the parameters,
//! which [`crate::constants`] turns into combined inertia constants.

// Index loops over (symmetric) matrices read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod trig;
pub mod worker;

use crate::generate::GenerateError;
use crate::model::{JointKind, Robot, Transform};
use crate::symexec::{LinkParameter, parameter_value};
use std::sync::Arc;
use symbolica::domains::rational::{Q, Rational, RationalField};
use symbolica::poly::polynomial::MultivariatePolynomial;
use symbolica::symbol;
use trig::{LinearForm, TrigSum};

type Poly = MultivariatePolynomial<RationalField, u8>;

/// Index of a link parameter in the derivation's parameter vector.
pub fn parameter_index(link: usize, p: LinkParameter) -> usize {
    link * LinkParameter::ALL.len() + p as usize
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
    /// The table's parameter values, exact (the f64 values as rationals).
    pub parameters: Vec<Rational>,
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

/// `x` as an exact rational. Every entry point validates the robot first, so `x` is finite; a
/// non-finite value (unreachable) would become 0 rather than abort the build script.
fn rational(x: f64) -> Rational {
    Rational::try_from(snap(x)).unwrap_or_else(|_| Rational::zero())
}

struct Algebra {
    zero: Poly,
    kinds: Vec<JointKind>,
    angles: Vec<Vec<usize>>,
}

#[derive(Clone)]
struct SymTransform {
    r: [[Poly; 3]; 3],
    p: [Poly; 3],
}

impl Algebra {
    fn new(kinds: &[JointKind], angles: Vec<Vec<usize>>) -> Self {
        let names: Vec<String> = (0..kinds.len())
            .flat_map(|i| match kinds[i] {
                JointKind::Revolute => [format!("s{}", i + 1), format!("c{}", i + 1)],
                JointKind::Prismatic => [format!("q{}", i + 1), format!("unused{}", i + 1)],
            })
            .collect();
        let vars: Vec<_> = names.iter().map(|n| symbol!(n).into()).collect();
        Algebra { zero: Poly::new(&Q, None, Arc::new(vars)), kinds: kinds.to_vec(), angles }
    }

    fn constant(&self, x: f64) -> Poly {
        self.zero.constant(rational(x))
    }

    fn var(&self, idx: usize) -> Poly {
        let mut exps = vec![0u8; 2 * self.kinds.len()];
        exps[idx] = 1;
        self.zero.monomial(Rational::one(), exps)
    }

    fn numeric(&self, t: &Transform) -> SymTransform {
        SymTransform {
            r: std::array::from_fn(|i| std::array::from_fn(|j| self.constant(t.rotation[(i, j)]))),
            p: std::array::from_fn(|i| self.constant(t.translation[i])),
        }
    }

    /// The joint's own motion: Rz(q_i) or Tz(q_i). When slot i holds an angle sum, q_i is the
    /// difference of the absolute angles: Rz(q_i) = Rz(phi_i) Rz(phi_(i-1))^T.
    fn joint(&self, i: usize) -> SymTransform {
        let mut t = self.numeric(&Transform::identity());
        match self.kinds[i] {
            JointKind::Revolute => {
                let (mut s, mut c) = (self.var(2 * i), self.var(2 * i + 1));
                if self.angles[i].len() > 1 {
                    let (sp, cp) = (self.var(2 * i - 2), self.var(2 * i - 1));
                    (s, c) = (&(&s * &cp) - &(&c * &sp), &(&c * &cp) + &(&s * &sp));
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
    fn reduce(&self, p: &Poly) -> Poly {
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
    fn compose(&self, a: &SymTransform, b: &SymTransform) -> SymTransform {
        let t = self.compose_raw(a, b);
        SymTransform { r: t.r.map(|row| row.map(|e| self.reduce(&e))), p: t.p.map(|e| self.reduce(&e)) }
    }

    fn compose_raw(&self, a: &SymTransform, b: &SymTransform) -> SymTransform {
        let dot = |row: &[Poly; 3], col: &dyn Fn(usize) -> Poly| {
            let mut acc = self.zero.clone();
            for k in 0..3 {
                if !row[k].is_zero() {
                    acc = &acc + &(&row[k] * &col(k));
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
    fn regress(&self, out: &mut TrigSum, p: &Poly, param: usize) {
        let form = LinearForm([(param, Rational::one())].into_iter().collect());
        for t in p.into_iter() {
            out.add(t.exponents.to_vec(), &form, t.coefficient);
        }
    }
}

fn cross(a: &[Poly; 3], b: &[Poly; 3]) -> [Poly; 3] {
    [&(&a[1] * &b[2]) - &(&a[2] * &b[1]), &(&a[2] * &b[0]) - &(&a[0] * &b[2]), &(&a[0] * &b[1]) - &(&a[1] * &b[0])]
}

fn dot3(a: &[Poly; 3], b: &[Poly; 3]) -> Poly {
    &(&(&a[0] * &b[0]) + &(&a[1] * &b[1])) + &(&a[2] * &b[2])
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

/// Derives A, B, C and g of a robot with the angle sums of [`angle_sums`].
pub fn derive(robot: &Robot) -> Result<Derived, GenerateError> {
    derive_with_angles(robot, angle_sums(robot))
}

/// Derives A, B, C and g with the given trigonometric slots (see [`Derived::angles`]), on the
/// Symbolica thread ([`worker`]). The robot is validated first.
pub fn derive_with_angles(robot: &Robot, angles: Vec<Vec<usize>>) -> Result<Derived, GenerateError> {
    robot.validate().map_err(GenerateError::Invalid)?;
    let robot = robot.clone();
    worker::on_symbolica_thread(move || derive_here(&robot, angles), &worker::say_waiting).map_err(GenerateError::Worker)
}

/// [`derive_with_angles`] on the calling thread, which must be the Symbolica thread.
pub(crate) fn derive_here(robot: &Robot, angles: Vec<Vec<usize>>) -> Derived {
    let n = robot.dof();
    let kinds: Vec<JointKind> = robot.joints.iter().map(|j| j.kind).collect();
    let alg = Algebra::new(&kinds, angles.clone());
    let np = n * LinkParameter::ALL.len();

    // Local transforms T(i-1, i) = before * joint(q) * after.
    let local: Vec<SymTransform> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let before = alg.compose(&alg.numeric(&j.before), &alg.joint(i));
            alg.compose(&before, &alg.numeric(&j.after))
        })
        .collect();

    let mut a: Vec<Vec<TrigSum>> = vec![vec![TrigSum::default(); n]; n];
    let mut potential = TrigSum::default();
    let mut world = alg.numeric(&Transform::identity());
    let gravity: [Poly; 3] = std::array::from_fn(|k| alg.constant(robot.gravity[k]));
    let pid = |i: usize, p: LinkParameter| parameter_index(i, p);

    for i in 0..n {
        world = alg.compose(&world, &local[i]);
        // Columns j <= i of frame i's Jacobians, in frame i's axes. rel = T(J_j, i).
        let mut v: Vec<[Poly; 3]> = Vec::with_capacity(i + 1);
        let mut w: Vec<[Poly; 3]> = Vec::with_capacity(i + 1);
        for j in 0..=i {
            let mut rel = alg.numeric(&robot.joints[j].after);
            for l in j + 1..=i {
                rel = alg.compose(&rel, &local[l]);
            }
            // R_rel^T e_z is the third row of R_rel.
            let z_in_i = [rel.r[2][0].clone(), rel.r[2][1].clone(), rel.r[2][2].clone()];
            match kinds[j] {
                JointKind::Revolute => {
                    // R_rel^T (e_z x p_rel), e_z x p = (-p_y, p_x, 0).
                    let zp = [-rel.p[1].clone(), rel.p[0].clone(), alg.zero.clone()];
                    let lin = std::array::from_fn(|a| dot3(&[rel.r[0][a].clone(), rel.r[1][a].clone(), rel.r[2][a].clone()], &zp));
                    v.push(lin);
                    w.push(z_in_i);
                }
                JointKind::Prismatic => {
                    v.push(z_in_i);
                    w.push([alg.zero.clone(), alg.zero.clone(), alg.zero.clone()]);
                }
            }
        }
        use LinkParameter::*;
        let inertia = [(Ixx, 0, 0), (Iyy, 1, 1), (Izz, 2, 2), (Ixy, 0, 1), (Ixz, 0, 2), (Iyz, 1, 2)];
        for j in 0..=i {
            for k in j..=i {
                let e = &mut a[j][k];
                alg.regress(e, &dot3(&v[j], &v[k]), pid(i, Mass));
                let vw = cross(&v[j], &w[k]);
                let wv = cross(&v[k], &w[j]);
                for (ax, p) in [Hx, Hy, Hz].into_iter().enumerate() {
                    alg.regress(e, &(&vw[ax] + &wv[ax]), pid(i, p));
                }
                for (p, x, y) in inertia {
                    let mut term = &w[j][x] * &w[k][y];
                    if x != y {
                        term = &term + &(&w[j][y] * &w[k][x]);
                    }
                    alg.regress(e, &term, pid(i, p));
                }
            }
        }
        let one = alg.constant(1.0);
        alg.regress(&mut a[i][i], &one, pid(i, Armature));
        // V = -g0 . (m o_i + R_i h_i)
        alg.regress(&mut potential, &-dot3(&gravity, &world.p), pid(i, Mass));
        for (ax, p) in [Hx, Hy, Hz].into_iter().enumerate() {
            let col = [world.r[0][ax].clone(), world.r[1][ax].clone(), world.r[2][ax].clone()];
            alg.regress(&mut potential, &-dot3(&gravity, &col), pid(i, p));
        }
    }
    for j in 0..n {
        for k in j..n {
            a[j][k] = a[j][k].reduce(&kinds);
            a[k][j] = a[j][k].clone();
        }
    }
    let potential = potential.reduce(&kinds);
    let gravity_torques: Vec<TrigSum> = (0..n).map(|j| potential.derivative(j, &kinds, &angles)).collect();

    // dA[l][j][k] = dA_jk / dq_l
    let da: Vec<Vec<Vec<TrigSum>>> =
        (0..n).map(|l| (0..n).map(|j| (0..n).map(|k| a[j][k].derivative(l, &kinds, &angles)).collect()).collect()).collect();
    let half = Rational::from(1) / Rational::from(2);
    let one = Rational::one();
    let minus_one = -Rational::one();
    let centrifugal: Vec<Vec<TrigSum>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    // C_ij = G_ijj = dA_ij/dq_j - 1/2 dA_jj/dq_i
                    let mut e = TrigSum::default();
                    e.add_sum(&da[j][i][j], &one);
                    e.add_sum(&da[i][j][j], &-half.clone());
                    e
                })
                .collect()
        })
        .collect();
    let coriolis: Vec<Vec<TrigSum>> = (0..n)
        .map(|i| {
            crate::numeric::christoffel::pairs_dyn(n)
                .map(|(j, k)| {
                    // B_i(jk) = 2 G_ijk = dA_ij/dq_k + dA_ik/dq_j - dA_jk/dq_i
                    let mut e = TrigSum::default();
                    e.add_sum(&da[k][i][j], &one);
                    e.add_sum(&da[j][i][k], &one);
                    e.add_sum(&da[i][j][k], &minus_one);
                    e
                })
                .collect()
        })
        .collect();

    let parameters = (0..np)
        .map(|k| {
            let (link, p) = (k / LinkParameter::ALL.len(), LinkParameter::ALL[k % LinkParameter::ALL.len()]);
            rational(parameter_value(robot, link, p))
        })
        .collect();
    Derived { kinds, angles, mass_matrix: a, coriolis, centrifugal, gravity: gravity_torques, parameters }
}
