//! The numeric reference checked against identities that do not depend on how it is computed:
//! symmetry and definiteness of A, `Gamma = A qdd + b + g`, the Christoffel structure of b, finite
//! differences of the kinematics and of the energies, an independent D-H forward kinematics,
//! energy balance under forward dynamics, and the textbook closed form of a planar 2R arm.
//!
//! Every table of the repository is checked: `js10-dynamics/js10.toml` and every `robots/*.toml`
//! (the directory is listed, so a new table is covered without editing this file).

use codegen::model::{Convention, JointKind, Robot, Transform};
use codegen::numeric::{DofMismatch, Matrix, Model, Vector};
use nalgebra::{DMatrix, Matrix3, Matrix4, SMatrix, Vector3, Vector6};
mod common;

use common::{assert_close, model, random_q, random_state, table, uniform};
use rand::SeedableRng;
use rand::rngs::SmallRng;

/// Random states per table and check.
const STATES: usize = 200;
/// Step of the central finite differences: truncation ~h^2, round-off ~1e-16/h, both << 1e-6.
const H: f64 = 1e-5;

// ---------------------------------------------------------------------------------------------
// Tables and random states

fn unit<const N: usize>(i: usize) -> Vector<N> {
    let mut e = Vector::<N>::zeros();
    e[i] = 1.0;
    e
}

// ---------------------------------------------------------------------------------------------
// Comparisons

/// The axial vector of the skew-symmetric part of `w` (`w = [v]x` gives `v`).
fn vee(w: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)])
}

/// Angular velocity from the rotations a step `h` before and after: `dR/dt R^T`.
fn angular_velocity(before: &Matrix3<f64>, now: &Matrix3<f64>, after: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    vee(&((after - before) / (2.0 * h) * now.transpose()))
}

// ---------------------------------------------------------------------------------------------
// An independent forward kinematics: the D-H products written out from the textbook formulas.

fn rot_x(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    Matrix4::new(1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0)
}

fn rot_z(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    Matrix4::new(c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}

fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    Matrix4::new(1.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, y, 0.0, 0.0, 1.0, z, 0.0, 0.0, 0.0, 1.0)
}

fn homogeneous(t: &Transform) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&t.rotation);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t.translation);
    m
}

fn rotation(m: &Matrix4<f64>) -> Matrix3<f64> {
    m.fixed_view::<3, 3>(0, 0).into_owned()
}

fn origin(m: &Matrix4<f64>) -> Vector3<f64> {
    m.fixed_view::<3, 1>(0, 3).into_owned()
}

/// `T(0, i)` for i = 1..n: standard `Rz(theta) Tz(d) Tx(a) Rx(alpha)`, modified (Craig)
/// `Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i)`; the joint variable adds to theta or d.
fn dh_frames(robot: &Robot, q: &[f64]) -> Vec<Matrix4<f64>> {
    let mut t = Matrix4::identity();
    robot
        .joints
        .iter()
        .zip(q)
        .map(|(j, &qi)| {
            let (theta, d) = match j.kind {
                JointKind::Revolute => (qi + j.offset, j.d),
                JointKind::Prismatic => (j.theta, qi + j.offset),
            };
            t *= match robot.convention {
                Convention::Standard => rot_z(theta) * trans(0.0, 0.0, d) * trans(j.a, 0.0, 0.0) * rot_x(j.alpha),
                Convention::Modified => rot_x(j.alpha) * trans(j.a, 0.0, 0.0) * rot_z(theta) * trans(0.0, 0.0, d),
                // origin * (rotation about / translation along the axis), by Rodrigues.
                Convention::Frames => {
                    let f = j.frame.expect("a frames joint has its frame");
                    let mut origin = Matrix4::identity();
                    origin.fixed_view_mut::<3, 3>(0, 0).copy_from(&f.origin.rotation);
                    origin.fixed_view_mut::<3, 1>(0, 3).copy_from(&f.origin.translation);
                    let mut motion = Matrix4::identity();
                    match j.kind {
                        JointKind::Revolute => {
                            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(f.axis), qi + j.offset);
                            motion.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
                        }
                        JointKind::Prismatic => motion.fixed_view_mut::<3, 1>(0, 3).copy_from(&(f.axis * (qi + j.offset))),
                    }
                    origin * motion
                }
            };
            t
        })
        .collect()
}

/// Kinetic energy summed link by link from the independent kinematics: each centre-of-mass
/// velocity and angular velocity by central differences along `q + t qd`, plus the rotors'
/// `1/2 G^2 Jm qd_i^2`.
fn link_kinetic_energy(robot: &Robot, q: &[f64], qd: &[f64]) -> f64 {
    let at = |s: f64| -> Vec<Matrix4<f64>> {
        let qs: Vec<f64> = q.iter().zip(qd).map(|(q, v)| q + s * v).collect();
        dh_frames(robot, &qs)
    };
    let (before, now, after) = (at(-H), at(0.0), at(H));
    let com = |t: &Matrix4<f64>, c: &Vector3<f64>| rotation(t) * c + origin(t);
    let links: f64 = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let v = (com(&after[i], &l.com) - com(&before[i], &l.com)) / (2.0 * H);
            let r = rotation(&now[i]);
            let w = angular_velocity(&rotation(&before[i]), &r, &rotation(&after[i]), H);
            0.5 * l.mass * v.norm_squared() + 0.5 * w.dot(&(r * l.inertia * r.transpose() * w))
        })
        .sum();
    let rotors: f64 = robot.joints.iter().zip(qd).map(|(j, v)| 0.5 * j.armature() * v * v).sum();
    links + rotors
}

/// `V = -sum m_i g . c_i` from the independent kinematics.
fn link_potential_energy(robot: &Robot, q: &[f64]) -> f64 {
    dh_frames(robot, q).iter().zip(&robot.links).map(|(t, l)| -l.mass * robot.gravity.dot(&(rotation(t) * l.com + origin(t)))).sum()
}

// ---------------------------------------------------------------------------------------------
// Checks run on every table

fn check_mass_matrix<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(1);
    for _ in 0..STATES {
        let q = random_q::<N>(robot, &mut rng);
        let a = m.mass_matrix(&q);
        assert_close(&format!("{name}: A - A^T at q = {q:?}"), a.as_slice(), a.transpose().as_slice(), 1e-12, a.amax());
        assert!(a.cholesky().is_some(), "{name}: Cholesky of A fails at q = {q:?}: {a}");
        // (The eigen-solver needs a dynamic matrix when N is generic.)
        let smallest = DMatrix::from_column_slice(N, N, a.as_slice()).symmetric_eigenvalues().min();
        assert!(smallest > 0.0, "{name}: smallest eigenvalue of A is {smallest:e} at q = {q:?}");
    }
}

/// A against the kinetic energy of the links computed from the independent kinematics:
/// `1/2 qd^T A qd = sum 1/2 (m |v_c|^2 + w^T I w) + rotors`.
fn check_mass_matrix_against_link_energy<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(2);
    for _ in 0..STATES {
        let (q, qd, _) = random_state::<N>(robot, &mut rng);
        let t = m.kinetic_energy(&q, &qd);
        let expected = link_kinetic_energy(robot, q.as_slice(), qd.as_slice());
        assert_close(&format!("{name}: kinetic energy at q = {q:?}, qd = {qd:?}"), &[t], &[expected], 1e-7, expected.max(1e-3));
        let v = m.potential_energy(&q);
        let expected = link_potential_energy(robot, q.as_slice());
        let scale = robot.total_mass() * robot.gravity.norm() * robot.reach();
        assert_close(&format!("{name}: potential energy at q = {q:?}"), &[v], &[expected], 1e-12, scale);
    }
}

fn check_rnea_decomposition<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(3);
    for _ in 0..STATES {
        let (q, qd, qdd) = random_state::<N>(robot, &mut rng);
        let a_qdd = m.mass_matrix(&q) * qdd;
        let (b, g) = (m.bias(&q, &qd), m.gravity_torques(&q));
        let tau = m.rnea(&q, &qd, &qdd);
        let scale = a_qdd.amax() + b.amax() + g.amax();
        let what = format!("{name}: rnea vs A qdd + b + g at q = {q:?}, qd = {qd:?}, qdd = {qdd:?}");
        assert_close(&what, tau.as_slice(), (a_qdd + b + g).as_slice(), 1e-10, scale);
        // Passing the table's gravity explicitly changes nothing; zero gravity removes g.
        let explicit = m.rnea_with_gravity(&q, &qd, &qdd, &robot.gravity);
        assert_close(&format!("{name}: rnea_with_gravity(table gravity)"), explicit.as_slice(), tau.as_slice(), 1e-14, scale);
        let free = m.rnea_with_gravity(&q, &qd, &qdd, &Vector3::zeros());
        assert_close(&format!("{name}: rnea without gravity"), free.as_slice(), (a_qdd + b).as_slice(), 1e-10, scale);
    }
}

/// `b = B [qd qd] + C [qd^2]`, and B, C are the Christoffel symbols of A:
/// `C_ij = dA_ij/dq_j - 1/2 dA_jj/dq_i`, `B_i,jk = dA_ij/dq_k + dA_ik/dq_j - dA_jk/dq_i`.
fn check_coriolis_centrifugal<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(4);
    let pairs: Vec<(usize, usize)> = (0..N).flat_map(|j| (j + 1..N).map(move |k| (j, k))).collect();
    for _ in 0..STATES {
        let (q, qd, _) = random_state::<N>(robot, &mut rng);
        let (b, c, bm) = (m.bias(&q, &qd), m.centrifugal_matrix(&q), m.coriolis_matrix(&q));
        let at = format!("at q = {q:?}, qd = {qd:?}");

        // b from the documented layout: [qd qd] = (qd1 qd2, qd1 qd3, ..., qd(n-1) qdn).
        let qdqd: Vec<f64> = pairs.iter().map(|&(j, k)| qd[j] * qd[k]).collect();
        let from_rows = Vector::<N>::from_fn(|i, _| bm.row(i).zip(&qdqd).map(|(bij, p)| bij * p).sum::<f64>());
        let expected = from_rows + c * qd.component_mul(&qd);
        assert_close(&format!("{name}: b vs B[qd qd] + C[qd^2] {at}"), b.as_slice(), expected.as_slice(), 1e-10, b.amax().max(1e-3));
        assert_close(
            &format!("{name}: B.apply vs rows {at}"),
            bm.apply(&qd).as_slice(),
            from_rows.as_slice(),
            1e-12,
            from_rows.amax().max(1e-3),
        );

        // dA/dq_k by central differences.
        let da: Vec<Matrix<N>> =
            (0..N).map(|k| (m.mass_matrix(&(q + unit::<N>(k) * H)) - m.mass_matrix(&(q - unit::<N>(k) * H))) / (2.0 * H)).collect();
        let scale = c.amax().max(1.0);
        for i in 0..N {
            // A_ii does not depend on q_i (a joint's own motion does not change the composite
            // inertia it drives), so the diagonal of C is zero.
            if robot.joints[i].kind == JointKind::Revolute {
                assert!(c[(i, i)].abs() <= 1e-12 * scale, "{name}: C[{i}][{i}] = {:e} {at}", c[(i, i)]);
            }
            for j in 0..N {
                let expected = da[j][(i, j)] - 0.5 * da[i][(j, j)];
                assert_close(&format!("{name}: C[{i}][{j}] {at}"), &[c[(i, j)]], &[expected], 1e-6, scale);
            }
            for &(j, k) in &pairs {
                let expected = da[k][(i, j)] + da[j][(i, k)] - da[i][(j, k)];
                assert_close(&format!("{name}: B[{i}][({j},{k})] {at}"), &[bm.get(i, j, k)], &[expected], 1e-6, scale);
            }
        }
    }
}

/// The D-H frames and the end effector against the independent forward kinematics.
fn check_forward_kinematics<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(5);
    for _ in 0..STATES {
        let q = random_q::<N>(robot, &mut rng);
        let expected = dh_frames(robot, q.as_slice());
        for (i, (f, e)) in m.frames(&q).iter().zip(&expected).enumerate() {
            assert_close(&format!("{name}: frame {} at q = {q:?}", i + 1), homogeneous(f).as_slice(), e.as_slice(), 1e-12, 1.0);
        }
        let ee = expected[N - 1] * homogeneous(&robot.tool);
        assert_close(&format!("{name}: end effector at q = {q:?}"), homogeneous(&m.end_effector(&q)).as_slice(), ee.as_slice(), 1e-12, 1.0);
    }
}

/// J against central differences of the end-effector position and rotation.
fn check_jacobian<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(6);
    for _ in 0..STATES {
        let q = random_q::<N>(robot, &mut rng);
        let jac = m.jacobian(&q);
        let now = m.end_effector(&q).rotation;
        let expected = SMatrix::<f64, 6, N>::from_fn(|row, i| {
            let (before, after) = (m.end_effector(&(q - unit::<N>(i) * H)), m.end_effector(&(q + unit::<N>(i) * H)));
            if row < 3 {
                (after.translation[row] - before.translation[row]) / (2.0 * H)
            } else {
                angular_velocity(&before.rotation, &now, &after.rotation, H)[row - 3]
            }
        });
        assert_close(&format!("{name}: J at q = {q:?}"), jac.as_slice(), expected.as_slice(), 1e-6, expected.amax().max(1.0));
    }
}

/// `Jdot qd` at qdd = 0 is `d/dt (J(q(t)) qd)` along `q(t) = q + t qd`.
fn check_jdot_qdot<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(7);
    for _ in 0..STATES {
        let (q, qd, _) = random_state::<N>(robot, &mut rng);
        let expected: Vector6<f64> = (m.jacobian(&(q + qd * H)) - m.jacobian(&(q - qd * H))) * qd / (2.0 * H);
        let actual = m.jdot_qdot(&q, &qd);
        let what = format!("{name}: Jdot qd at q = {q:?}, qd = {qd:?}");
        assert_close(&what, actual.as_slice(), expected.as_slice(), 1e-6, expected.amax().max(1.0));
    }
}

/// `g = dV/dq`.
fn check_gravity_is_potential_gradient<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(8);
    for _ in 0..STATES {
        let q = random_q::<N>(robot, &mut rng);
        let expected = Vector::<N>::from_fn(|i, _| {
            (m.potential_energy(&(q + unit::<N>(i) * H)) - m.potential_energy(&(q - unit::<N>(i) * H))) / (2.0 * H)
        });
        let g = m.gravity_torques(&q);
        assert_close(&format!("{name}: g vs dV/dq at q = {q:?}"), g.as_slice(), expected.as_slice(), 1e-6, expected.amax().max(1.0));
    }
}

/// Under `qdd = forward_dynamics(q, qd, Gamma)` the power balance `d/dt (T + V) = qd . Gamma`
/// holds; the derivative is a central difference along `(q + t qd, qd + t qdd)` (the missing
/// second-order terms of the path cancel in a central difference).
fn check_energy_balance<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(9);
    for _ in 0..STATES {
        let (q, qd, _) = random_state::<N>(robot, &mut rng);
        let tau = uniform::<N>(&mut rng, -5.0, 5.0);
        let qdd = m.forward_dynamics(&q, &qd, &tau).unwrap_or_else(|e| panic!("{name}: {e} at q = {q:?}"));
        let energy = |s: f64| {
            let (q, qd) = (q + qd * s, qd + qdd * s);
            m.kinetic_energy(&q, &qd) + m.potential_energy(&q)
        };
        let rate = (energy(H) - energy(-H)) / (2.0 * H);
        let power = qd.dot(&tau);
        // Gravity's power moves between T and V; count it in the scale.
        let scale = qd.abs().dot(&tau.abs()) + qd.abs().dot(&m.gravity_torques(&q).abs());
        let what = format!("{name}: d(T+V)/dt vs qd . Gamma at q = {q:?}, qd = {qd:?}, Gamma = {tau:?}");
        assert_close(&what, &[rate], &[power], 1e-6, scale);
    }
}

fn check_forward_dynamics_inverts_rnea<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(10);
    for _ in 0..STATES {
        let (q, qd, _) = random_state::<N>(robot, &mut rng);
        let tau = uniform::<N>(&mut rng, -5.0, 5.0);
        let qdd = m.forward_dynamics(&q, &qd, &tau).unwrap_or_else(|e| panic!("{name}: {e} at q = {q:?}"));
        let back = m.rnea(&q, &qd, &qdd);
        let scale = tau.amax() + (m.mass_matrix(&q) * qdd).amax();
        assert_close(&format!("{name}: rnea(fd(tau)) at q = {q:?}, qd = {qd:?}"), back.as_slice(), tau.as_slice(), 1e-10, scale);
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    on_every_table!(check_mass_matrix);
}

#[test]
fn mass_matrix_matches_link_kinetic_energy() {
    on_every_table!(check_mass_matrix_against_link_energy);
}

#[test]
fn rnea_is_mass_matrix_plus_bias_plus_gravity() {
    on_every_table!(check_rnea_decomposition);
}

#[test]
fn bias_is_coriolis_plus_centrifugal() {
    on_every_table!(check_coriolis_centrifugal);
}

#[test]
fn frames_match_denavit_hartenberg_products() {
    on_every_table!(check_forward_kinematics);
}

#[test]
fn jacobian_matches_finite_differences() {
    on_every_table!(check_jacobian);
}

#[test]
fn jdot_qdot_matches_finite_differences() {
    on_every_table!(check_jdot_qdot);
}

#[test]
fn gravity_torques_are_potential_gradient() {
    on_every_table!(check_gravity_is_potential_gradient);
}

#[test]
fn forward_dynamics_conserves_energy_balance() {
    on_every_table!(check_energy_balance);
}

#[test]
fn forward_dynamics_inverts_rnea() {
    on_every_table!(check_forward_dynamics_inverts_rnea);
}

// ---------------------------------------------------------------------------------------------
// Particular robots

/// The planar 2R arm against the closed form of every textbook (e.g. Spong, Hutchinson &
/// Vidyasagar, section 7.4), with the numbers written in robots/planar-2r.toml.
#[test]
fn planar_2r_matches_closed_form() {
    let (l1, l2, m1, lc1, i1, m2, lc2, i2, g0) = (1.0, 0.8, 2.0, 0.5, 0.17, 1.5, 0.5, 0.08, 9.81);
    let robot = table("planar-2r.toml");
    let m = Model::<2>::new(&robot).unwrap();
    let mut rng = SmallRng::seed_from_u64(11);
    for _ in 0..STATES {
        let (q, qd, qdd) = random_state::<2>(&robot, &mut rng);
        let (c1, s1, c2, s2) = (q[0].cos(), q[0].sin(), q[1].cos(), q[1].sin());
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        let at = format!("at q = {q:?}, qd = {qd:?}");

        let a12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
        let a =
            Matrix::<2>::new(i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2), a12, a12, i2 + m2 * lc2 * lc2);
        assert_close(&format!("A {at}"), m.mass_matrix(&q).as_slice(), a.as_slice(), 1e-12, a.amax());

        let h = m2 * l1 * lc2 * s2;
        let b = Vector::<2>::new(-h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), h * qd[0] * qd[0]);
        assert_close(&format!("b {at}"), m.bias(&q, &qd).as_slice(), b.as_slice(), 1e-12, 1.0);
        // The AKB split of b: B = [-2h; 0], C = [0 -h; h 0].
        let c = Matrix::<2>::new(0.0, -h, h, 0.0);
        assert_close(&format!("C {at}"), m.centrifugal_matrix(&q).as_slice(), c.as_slice(), 1e-12, 1.0);
        let bm = m.coriolis_matrix(&q);
        assert_close(&format!("B {at}"), &[bm.get(0, 0, 1), bm.get(1, 0, 1)], &[-2.0 * h, 0.0], 1e-12, 1.0);

        let g = Vector::<2>::new(g0 * ((m1 * lc1 + m2 * l1) * c1 + m2 * lc2 * c12), g0 * m2 * lc2 * c12);
        assert_close(&format!("g {at}"), m.gravity_torques(&q).as_slice(), g.as_slice(), 1e-12, g.amax().max(1.0));

        let tau = a * qdd + b + g;
        assert_close(&format!("rnea {at}"), m.rnea(&q, &qd, &qdd).as_slice(), tau.as_slice(), 1e-12, tau.amax().max(1.0));

        let tip = Vector3::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0);
        assert_close(&format!("end point {at}"), m.end_effector(&q).translation.as_slice(), tip.as_slice(), 1e-12, 1.0);
        // Rows (v_x, v_y, v_z, w_x, w_y, w_z), columns q1, q2.
        #[rustfmt::skip]
        let jac = SMatrix::<f64, 6, 2>::new(
            -l1 * s1 - l2 * s12, -l2 * s12,
            l1 * c1 + l2 * c12,  l2 * c12,
            0.0, 0.0,
            0.0, 0.0,
            0.0, 0.0,
            1.0, 1.0,
        );
        assert_close(&format!("J {at}"), m.jacobian(&q).as_slice(), jac.as_slice(), 1e-12, 1.0);
    }
}

/// The JS-10 table's comment: at q = 0 the flange is at (0.749, 0, 0.725) m, z axis up.
#[test]
fn js10_flange_at_zero() {
    let robot = common::load(&common::root("js10-dynamics/js10.toml"));
    let m = Model::<6>::new(&robot).unwrap();
    let flange = m.frames(&Vector::<6>::zeros())[5];
    assert_close("JS-10 flange origin", flange.translation.as_slice(), &[0.749, 0.0, 0.725], 1e-12, 1.0);
    assert_close("JS-10 flange z axis", flange.rotation.column(2).as_slice(), &[0.0, 0.0, 1.0], 1e-12, 1.0);
}

/// The LBR tool: 0.1 m along the flange z axis, rpy = (10, 0, 45) deg, i.e. `Rz(45) Rx(10)`.
#[test]
fn lbr7_tool_transform() {
    let tool = homogeneous(&table("lbr7.toml").tool);
    let expected = trans(0.0, 0.0, 0.1) * rot_z(45f64.to_radians()) * rot_x(10f64.to_radians());
    assert_close("LBR tool", tool.as_slice(), expected.as_slice(), 1e-15, 1.0);
}

/// The PUMA's rotor inertias add `G^2 Jm` to the diagonal of A and `G^2 Jm qdd` to the torques,
/// and nothing else.
#[test]
fn puma560_rotor_inertia() {
    // (G, Jm) as written in robots/puma560-akb.toml.
    let rotors = [(-62.6111, 291e-6), (107.815, 409e-6), (-53.7063, 299e-6), (76.0364, 35e-6), (71.923, 35e-6), (76.686, 35e-6)];
    let robot = table("puma560-akb.toml");
    let mut bare = robot.clone();
    for j in &mut bare.joints {
        j.rotor_inertia = None;
    }
    let (with, without) = (Model::<6>::new(&robot).unwrap(), Model::<6>::new(&bare).unwrap());
    let armature = Matrix::<6>::from_diagonal(&Vector::<6>::from_fn(|i, _| rotors[i].0 * rotors[i].0 * rotors[i].1));
    assert!((armature[(0, 0)] - 62.6111f64.powi(2) * 291e-6).abs() < 1e-15);
    let mut rng = SmallRng::seed_from_u64(12);
    for _ in 0..STATES {
        let (q, qd, qdd) = random_state::<6>(&robot, &mut rng);
        let (a, a_bare) = (with.mass_matrix(&q), without.mass_matrix(&q));
        assert_close(&format!("A - A(no rotors) at q = {q:?}"), (a - a_bare).as_slice(), armature.as_slice(), 1e-12, a.amax());
        let (tau, tau_bare) = (with.rnea(&q, &qd, &qdd), without.rnea(&q, &qd, &qdd));
        let what = format!("rnea - rnea(no rotors) at q = {q:?}, qd = {qd:?}, qdd = {qdd:?}");
        assert_close(&what, (tau - tau_bare).as_slice(), (armature * qdd).as_slice(), 1e-10, tau.amax());
    }
}

#[test]
fn model_size_must_match_table() {
    let robot = table("planar-2r.toml");
    assert_eq!(Model::<3>::new(&robot).unwrap_err(), DofMismatch { joints: 2, links: 2, model: 3 });
    assert_eq!(Model::<1>::new(&robot).unwrap_err(), DofMismatch { joints: 2, links: 2, model: 1 });
    // A robot built in code with a link missing is refused as well.
    let mut short = robot.clone();
    short.links.pop();
    assert!(Model::<2>::new(&short).is_err());
    assert!(Model::<2>::new(&robot).is_ok());
}
