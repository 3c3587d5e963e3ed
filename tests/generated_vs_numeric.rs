//! The generated code of every robot (the JS-10 and the fleet in `robots/`) against the numeric
//! reference (RNEA, CRBA, recursive kinematics) at many random states.

mod common;

use codegen::model::{JointKind, Robot};
use codegen::numeric::{Model, Vector};
use common::fleet_robot;
use js10::fleet::ROBOTS;
use js10::with_generated_robot;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const STATES: usize = 10_000;
const TOLERANCE: f64 = 1e-12;

/// A random state within the joint limits (revolute: [-pi, pi] without limits).
fn random_state(robot: &Robot, rng: &mut SmallRng) -> (Vec<f64>, Vec<f64>) {
    let q = robot
        .joints
        .iter()
        .map(|j| match (j.kind, j.limits.position) {
            (_, Some([lo, hi])) => rng.gen_range(lo..=hi),
            (JointKind::Revolute, None) => rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI),
            (JointKind::Prismatic, None) => rng.gen_range(0.0..0.3),
        })
        .collect();
    let qd = (0..robot.dof()).map(|_| rng.gen_range(-2.0..2.0)).collect();
    (q, qd)
}

/// Tracks max |generated - reference| / max(1, |reference|) per quantity.
#[derive(Default)]
struct Worst(Vec<(String, f64)>);

impl Worst {
    fn check(&mut self, what: &str, generated: f64, reference: f64) {
        self.check_scaled(what, generated, reference, 1.0);
    }
    /// As [`Worst::check`], with the error divided by `scale` (a tolerance `scale` times wider).
    fn check_scaled(&mut self, what: &str, generated: f64, reference: f64, scale: f64) {
        let e = (generated - reference).abs() / reference.abs().max(1.0) / scale;
        assert!(generated.is_finite(), "{what}: generated value is not finite");
        match self.0.iter_mut().find(|(w, _)| w == what) {
            Some((_, m)) => *m = m.max(e),
            None => self.0.push((what.to_string(), e)),
        }
    }
    fn assert_within(&self, robot: &str, tol: f64, quantities: usize) {
        for (what, e) in &self.0 {
            assert!(*e <= tol, "{robot}: {what} differs from the numeric reference by {e:e} (> {tol:e})");
        }
        assert_eq!(self.0.len(), quantities, "{robot}: quantities compared: {:?}", self.0);
    }
}

#[test]
fn generated_matches_numeric_for_every_robot() {
    assert!(ROBOTS.contains(&"js10") && ROBOTS.len() >= 5, "fleet: {ROBOTS:?}");
    for &name in ROBOTS {
        let robot = fleet_robot(name);
        let mut rng = SmallRng::seed_from_u64(0x4a53_3130);
        let mut worst = Worst::default();
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let model = Model::<N>::new(&robot).unwrap();
            let k = m::Constants::TABLE;
            for _ in 0..STATES {
                let (qv, qdv) = random_state(&robot, &mut rng);
                let q: [f64; N] = std::array::from_fn(|i| qv[i]);
                let qd: [f64; N] = std::array::from_fn(|i| qdv[i]);
                let (qn, qdn) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd));
                let a_ref = model.mass_matrix(&qn);
                let c_ref = model.centrifugal_matrix(&qn);
                let b_ref = model.coriolis_matrix(&qn);
                let g_ref = model.gravity_torques(&qn);
                let bias_ref = model.bias(&qn, &qdn);
                let (a, b, c, g, bias) = (m::mass_matrix(&k, &q), m::coriolis_matrix(&k, &q), m::centrifugal_matrix(&k, &q), m::gravity(&k, &q), m::bias(&k, &q, &qd));
                let fused = m::dynamics(&k, &q, &qd);
                let nonlinear = m::nonlinear_effects(&k, &q, &qd);
                for i in 0..N {
                    for j in 0..N {
                        worst.check("A", a[i][j], a_ref[(i, j)]);
                        worst.check("C", c[i][j], c_ref[(i, j)]);
                        worst.check("dynamics().mass_matrix", fused.mass_matrix[i][j], a_ref[(i, j)]);
                    }
                    for (p, reference) in b_ref.row(i).enumerate() {
                        worst.check("B", b[i][p], reference);
                    }
                    worst.check("g", g[i], g_ref[i]);
                    worst.check("bias", bias[i], bias_ref[i]);
                    worst.check("nonlinear_effects", nonlinear[i], bias_ref[i] + g_ref[i]);
                    worst.check("dynamics().bias", fused.bias[i], bias_ref[i]);
                    worst.check("dynamics().gravity", fused.gravity[i], g_ref[i]);
                }
                let kin = m::kinematics(&q, &qd);
                let all = m::all(&k, &q, &qd);
                // The fused and the separate functions compute the same numbers.
                assert_eq!(all.kinematics, kin, "{name}: all() vs kinematics()");
                assert_eq!(all.dynamics, fused, "{name}: all() vs dynamics()");
                assert_eq!(m::pose(&q), m::Pose { position: kin.position, rotation: kin.rotation });
                assert_eq!(m::jacobian(&q), kin.jacobian);
                assert_eq!(m::jdot_qdot(&q, &qd), kin.jdot_qdot);
                let ee = model.end_effector(&qn);
                let jac = model.jacobian(&qn);
                let jdq = model.jdot_qdot(&qn, &qdn);
                for r in 0..3 {
                    worst.check("position", kin.position[r], ee.translation[r]);
                    for c in 0..3 {
                        worst.check("rotation", kin.rotation[r][c], ee.rotation[(r, c)]);
                    }
                }
                for r in 0..6 {
                    for c in 0..N {
                        worst.check("J", kin.jacobian[r][c], jac[(r, c)]);
                    }
                    worst.check("Jdot qd", kin.jdot_qdot[r], jdq[r]);
                }
            }
        }, _ => panic!("{name} has no generated module"));
        worst.assert_within(name, TOLERANCE, 13);
    }
}

#[test]
fn constants_from_table_parameters_are_the_table_constants() {
    for &name in ROBOTS {
        with_generated_robot!(name, m => {
            let recomputed = m::Constants::from_parameters(&m::Parameters::TABLE);
            let (a, b) = (format!("{recomputed:?}"), format!("{:?}", m::Constants::TABLE));
            // Compare field by field through Debug's numbers.
            let nums = |s: &str| -> Vec<f64> {
                s.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
                    .filter_map(|t| t.parse::<f64>().ok())
                    .collect()
            };
            let (x, y) = (nums(&a), nums(&b));
            assert_eq!(x.len(), y.len(), "{name}");
            for (u, v) in x.iter().zip(&y) {
                assert!((u - v).abs() <= 1e-12 * v.abs().max(1.0), "{name}: from_parameters gives {u}, TABLE has {v}");
            }
        }, _ => unreachable!());
    }
}

/// Identification updates: new masses and centres of mass through `try_from_parameters` give
/// the dynamics of the correspondingly edited table, without regeneration.
#[test]
fn constants_from_perturbed_parameters_match_the_perturbed_table() {
    for &name in ROBOTS {
        let mut robot = fleet_robot(name);
        let mut rng = SmallRng::seed_from_u64(7);
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let mut p = m::Parameters::TABLE;
            for (i, l) in p.links.iter_mut().enumerate() {
                // Scale what is non-zero, so no zero parameter of the table is touched; the
                // inertia about the COM keeps its shape, so symmetric links stay symmetric.
                l.mass *= 1.0 + rng.gen_range(-0.3..0.3);
                for c in &mut l.com { *c *= 1.0 + rng.gen_range(-0.2..0.2); }
                l.rotor_inertia *= 1.5;
                let link = &mut robot.links[i];
                link.mass = l.mass;
                link.com = nalgebra::Vector3::from(l.com);
                if let Some(jm) = robot.joints[i].rotor_inertia.as_mut() { *jm = l.rotor_inertia; }
            }
            let k = m::Constants::try_from_parameters(&p).unwrap_or_else(|e| panic!("{name}: {e:?}"));
            assert_ne!(k, m::Constants::TABLE, "{name}: the perturbation must change the constants");
            let model = Model::<N>::new(&robot).unwrap();
            let mut worst = Worst::default();
            for _ in 0..500 {
                let (qv, qdv) = random_state(&robot, &mut rng);
                let q: [f64; N] = std::array::from_fn(|i| qv[i]);
                let qd: [f64; N] = std::array::from_fn(|i| qdv[i]);
                let (qn, qdn) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd));
                let (a, g, d) = (m::mass_matrix(&k, &q), m::gravity(&k, &q), m::dynamics(&k, &q, &qd));
                let (c, b) = (m::centrifugal_matrix(&k, &q), m::coriolis_matrix(&k, &q));
                let (a_ref, g_ref, b_ref) = (model.mass_matrix(&qn), model.gravity_torques(&qn), model.bias(&qn, &qdn));
                let (c_ref, cb_ref) = (model.centrifugal_matrix(&qn), model.coriolis_matrix(&qn));
                for i in 0..N {
                    for j in 0..N {
                        worst.check("A", a[i][j], a_ref[(i, j)]);
                        worst.check("C", c[i][j], c_ref[(i, j)]);
                        worst.check("dynamics A", d.mass_matrix[i][j], a_ref[(i, j)]);
                    }
                    for (pi, r) in cb_ref.row(i).enumerate() { worst.check("B", b[i][pi], r); }
                    worst.check("g", g[i], g_ref[i]);
                    worst.check("dynamics b", d.bias[i], b_ref[i]);
                    worst.check("dynamics g", d.gravity[i], g_ref[i]);
                }
            }
            worst.assert_within(name, TOLERANCE, 7);
        }, _ => unreachable!());
    }
}

/// A change that breaks a structural zero of the table is reported, not silently ignored: the
/// illustrative LBR table has `ixy3 = ixz4` exactly, so the generator dropped `ixy3 - ixz4`.
#[test]
fn a_change_of_structure_is_reported() {
    use js10::fleet::lbr7 as m;
    let mut p = m::Parameters::TABLE;
    p.links[2].inertia[3] *= 1.1;
    let err = m::Constants::try_from_parameters(&p).unwrap_err();
    assert!(err.combination.contains("ixy3"), "{err:?}");
    // A symmetric link made asymmetric.
    let mut p = m::Parameters::TABLE;
    p.links[6].inertia[0] *= 1.2;
    let err = m::Constants::try_from_parameters(&p).unwrap_err();
    assert!(err.combination.contains("ixx7") && err.combination.contains("iyy7"), "{err:?}");
    // A zero parameter made non-zero (the JS-10's link 1 has its COM on the z axis).
    let mut p = js10_dynamics::Parameters::TABLE;
    p.links[0].com[0] = 0.01;
    assert!(js10_dynamics::Constants::try_from_parameters(&p).is_err());
    assert!(js10_dynamics::Constants::try_from_parameters(&js10_dynamics::Parameters::TABLE).is_ok());
}

/// Each fleet robot has a controller model type that evaluates its fused `all()`.
#[test]
fn fleet_robots_have_controller_models() {
    use controller::RobotDynamics;
    let q = [0.3, -0.4, 0.2, 0.5, -0.6, 0.1, 0.7];
    let qd = [0.2, 0.1, -0.3, 0.4, 0.5, -0.2, 0.3];
    let state = js10::fleet::Lbr7::default().cycle(&q.into(), &qd.into());
    let all = js10::fleet::lbr7::all(&js10::fleet::lbr7::Constants::TABLE, &q, &qd);
    assert_eq!(state.mass_matrix[(2, 5)], all.dynamics.mass_matrix[2][5]);
    assert_eq!(state.jacobian[(4, 6)], all.kinematics.jacobian[4][6]);
    let puma = js10::fleet::Puma560Akb::default().cycle(&[0.1; 6].into(), &[0.0; 6].into());
    assert!(puma.mass_matrix[(0, 0)] > 1.0, "PUMA's A[0][0] includes the rotor inertia G^2 Jm = 1.14");
}

/// A random state and the torques that give it accelerations in [-5, 5] (tau = RNEA(q, qd, qdd)).
fn state_and_torques<const N: usize>(robot: &Robot, model: &Model<N>, rng: &mut SmallRng) -> ([f64; N], [f64; N], [f64; N]) {
    let (qv, qdv) = random_state(robot, rng);
    let (q, qd) = (Vector::<N>::from_column_slice(&qv), Vector::<N>::from_column_slice(&qdv));
    let tau = model.rnea(&q, &qd, &Vector::<N>::from_fn(|_, _| rng.gen_range(-5.0..5.0)));
    (q.into(), qd.into(), tau.into())
}

/// How much wider than `tolerance` a solve with a matrix of these eigenvalues may be off: it can
/// lose cond(A) times the rounding of its inputs.
fn conditioning_scale(eigenvalues: &[f64], tolerance: f64) -> f64 {
    let (max, min) = eigenvalues.iter().fold((f64::MIN, f64::MAX), |(hi, lo), &e| (hi.max(e), lo.min(e)));
    (max / min * f64::EPSILON / tolerance).max(1.0)
}

/// Forward dynamics and the inverse inertia matrix (LDL^T on the graph) against the numeric
/// reference's CRBA + Cholesky, at torques that give accelerations in [-5, 5] (tau = RNEA(q, qd,
/// qdd)); and `A A^-1 = I`. A solve can lose cond(A) times the rounding of A, b and g, so qdd
/// is held to `max(TOLERANCE, cond(A) eps)` (the UR5's cond(A) reaches 5e4: 1.2e-11 there); A^-1
/// and the identity to `TOLERANCE`.
#[test]
fn forward_dynamics_matches_numeric_for_every_robot() {
    for &name in ROBOTS {
        let robot = fleet_robot(name);
        let mut rng = SmallRng::seed_from_u64(0x4644);
        let mut worst = Worst::default();
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let model = Model::<N>::new(&robot).unwrap();
            let k = m::Constants::TABLE;
            for _ in 0..STATES {
                let (q, qd, tau) = state_and_torques(&robot, &model, &mut rng);
                let (qn, qdn, tau_n) = (Vector::from(q), Vector::from(qd), Vector::from(tau));
                let qdd_ref = model.forward_dynamics(&qn, &qdn, &tau_n).unwrap();
                let a_ref = model.mass_matrix(&qn);
                let inv_ref = a_ref.cholesky().unwrap().inverse();
                let scale = conditioning_scale(a_ref.symmetric_eigenvalues().as_slice(), TOLERANCE);
                let (qdd, inv, a) = (m::forward_dynamics(&k, &q, &qd, &tau), m::mass_matrix_inverse(&k, &q), m::mass_matrix(&k, &q));
                for i in 0..N {
                    worst.check_scaled("forward_dynamics", qdd[i], qdd_ref[i], scale);
                    for j in 0..N {
                        worst.check("mass_matrix_inverse", inv[i][j], inv_ref[(i, j)]);
                        let product: f64 = (0..N).map(|l| a[i][l] * inv[l][j]).sum();
                        worst.check("A * mass_matrix_inverse", product, if i == j { 1.0 } else { 0.0 });
                    }
                }
            }
        }, _ => panic!("{name} has no generated module"));
        worst.assert_within(name, TOLERANCE, 3);
    }
}

/// The inverse-dynamics derivatives (differentiation on the graph) against the
/// numeric reference's (differentiation of the recursions, itself checked against central
/// differences), to 1e-10 of max(1, |reference|), at qdd in [-5, 5].
#[test]
fn rnea_derivatives_match_numeric_for_every_robot() {
    for &name in ROBOTS {
        let robot = fleet_robot(name);
        let mut rng = SmallRng::seed_from_u64(0x5244);
        let mut worst = Worst::default();
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let model = Model::<N>::new(&robot).unwrap();
            let k = m::Constants::TABLE;
            for _ in 0..STATES {
                let (qv, qdv) = random_state(&robot, &mut rng);
                let q: [f64; N] = std::array::from_fn(|i| qv[i]);
                let qd: [f64; N] = std::array::from_fn(|i| qdv[i]);
                let qdd: [f64; N] = std::array::from_fn(|_| rng.gen_range(-5.0..5.0));
                let v = |x: &[f64; N]| Vector::<N>::from_column_slice(x);
                let (dq_ref, dqd_ref) = model.rnea_derivatives(&v(&q), &v(&qd), &v(&qdd));
                let d = m::rnea_derivatives(&k, &q, &qd, &qdd);
                for i in 0..N {
                    for j in 0..N {
                        worst.check("dtau_dq", d.dtau_dq[i][j], dq_ref[(i, j)]);
                        worst.check("dtau_dqd", d.dtau_dqd[i][j], dqd_ref[(i, j)]);
                    }
                }
            }
        }, _ => panic!("{name} has no generated module"));
        worst.assert_within(name, 1e-10, 2);
    }
}

/// The forward-dynamics derivatives (differentiation on the graph) against the
/// numeric reference's (-A^-1 dtau/dx, A^-1), at torques that give accelerations in [-5, 5]. Like
/// qdd itself, they can lose cond(A) times the rounding: held to max(1e-10, cond(A) eps).
#[test]
fn forward_dynamics_derivatives_match_numeric_for_every_robot() {
    for &name in ROBOTS {
        let robot = fleet_robot(name);
        let mut rng = SmallRng::seed_from_u64(0x4644_4444);
        let mut worst = Worst::default();
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let model = Model::<N>::new(&robot).unwrap();
            let k = m::Constants::TABLE;
            for _ in 0..STATES {
                let (q, qd, tau) = state_and_torques(&robot, &model, &mut rng);
                let (qn, qdn, tau_n) = (Vector::from(q), Vector::from(qd), Vector::from(tau));
                let (dq_ref, dqd_ref, dtau_ref) = model.forward_dynamics_derivatives(&qn, &qdn, &tau_n).unwrap();
                let scale = conditioning_scale(model.mass_matrix(&qn).symmetric_eigenvalues().as_slice(), 1e-10);
                let d = m::forward_dynamics_derivatives(&k, &q, &qd, &tau);
                for i in 0..N {
                    for j in 0..N {
                        worst.check_scaled("dqdd_dq", d.dqdd_dq[i][j], dq_ref[(i, j)], scale);
                        worst.check_scaled("dqdd_dqd", d.dqdd_dqd[i][j], dqd_ref[(i, j)], scale);
                        worst.check_scaled("dqdd_dtau", d.dqdd_dtau[i][j], dtau_ref[(i, j)], scale);
                    }
                }
            }
        }, _ => panic!("{name} has no generated module"));
        worst.assert_within(name, 1e-10, 3);
    }
}
