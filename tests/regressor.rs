//! The generated base-parameter regressor of every robot: `tau = Y(q, qd, qdd) beta` against the
//! numeric reference with friction, its minimality (full column rank), and `Constants::from_base`
//! (identified values dropped into every generated function).

mod common;

use codegen::model::{Friction, JointKind, Robot};
use codegen::numeric::{Model, Vector};
use common::fleet_robot;
use js10::fleet::ROBOTS;
use js10::with_generated_robot;
use nalgebra::DMatrix;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const STATES: usize = 10_000;
const TOLERANCE: f64 = 1e-12;

/// q within the limits (revolute: the circle without), qd and qdd in [-2, 2].
fn random_state<const N: usize>(robot: &Robot, rng: &mut SmallRng) -> [[f64; N]; 3] {
    let q = std::array::from_fn(|i| {
        let j = &robot.joints[i];
        match (j.kind, j.limits.position) {
            (_, Some([lo, hi])) => rng.gen_range(lo..=hi),
            (JointKind::Revolute, None) => rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI),
            (JointKind::Prismatic, None) => rng.gen_range(0.0..0.3),
        }
    });
    [q, std::array::from_fn(|_| rng.gen_range(-2.0..2.0)), std::array::from_fn(|_| rng.gen_range(-2.0..2.0))]
}

/// The robot with friction on every joint (the fleet's tables have none), and its values.
fn with_friction(mut robot: Robot, rng: &mut SmallRng) -> Robot {
    for j in &mut robot.joints {
        j.friction = Friction { viscous: rng.gen_range(0.1..2.0), coulomb: rng.gen_range(0.1..3.0) };
    }
    robot
}

fn reference_torques<const N: usize>(model: &Model<N>, robot: &Robot, [q, qd, qdd]: &[[f64; N]; 3]) -> [f64; N] {
    let v = |x: &[f64; N]| Vector::<N>::from_column_slice(x);
    let tau = model.rnea(&v(q), &v(qd), &v(qdd));
    std::array::from_fn(|i| tau[i] + robot.joints[i].friction.torque(qd[i]))
}

fn y_times<const N: usize, const B: usize>(y: &[[f64; B]; N], beta: &[f64; B]) -> [f64; N] {
    std::array::from_fn(|i| y[i].iter().zip(beta).map(|(a, b)| a * b).sum())
}

/// `tau = Y beta` equals RNEA + friction to 1e-12 of max(1, |tau|), for the table's parameters
/// with friction added, at 10 000 random states per robot.
#[test]
fn regressor_times_base_parameters_is_the_inverse_dynamics() {
    for &name in ROBOTS {
        let mut rng = SmallRng::seed_from_u64(0x5245_4752);
        let robot = with_friction(fleet_robot(name), &mut rng);
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let model = Model::<N>::new(&robot).unwrap();
            let mut p = m::Parameters::TABLE;
            for (l, j) in p.links.iter_mut().zip(&robot.joints) {
                (l.viscous_friction, l.coulomb_friction) = (j.friction.viscous, j.friction.coulomb);
            }
            let beta = p.base();
            let mut worst: f64 = 0.0;
            for _ in 0..STATES {
                let state = random_state::<N>(&robot, &mut rng);
                let [q, qd, qdd] = &state;
                let tau = y_times(&m::regressor(q, qd, qdd), &beta);
                let reference = reference_torques(&model, &robot, &state);
                for i in 0..N {
                    worst = worst.max((tau[i] - reference[i]).abs() / reference[i].abs().max(1.0));
                }
            }
            assert!(worst <= TOLERANCE, "{name}: Y beta differs from RNEA + friction by {worst:e}");
        }, _ => panic!("{name} has no generated module"));
    }
}

/// Minimality: the regressor stacked over random states has full column rank, so no base
/// parameter is a combination of the others (each is identifiable from exciting motion).
#[test]
fn base_parameters_are_minimal() {
    for &name in ROBOTS {
        let robot = fleet_robot(name);
        let mut rng = SmallRng::seed_from_u64(0x004d_494e);
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let samples = 4 * m::BASE / N + 20;
            let mut w = DMatrix::<f64>::zeros(samples * N, m::BASE);
            for s in 0..samples {
                let [q, qd, qdd] = random_state::<N>(&robot, &mut rng);
                let y = m::regressor(&q, &qd, &qdd);
                for i in 0..N {
                    for k in 0..m::BASE {
                        w[(s * N + i, k)] = y[i][k];
                    }
                }
            }
            // Unit columns, so that the rank does not depend on the parameters' units.
            for mut column in w.column_iter_mut() {
                let norm = column.norm();
                assert!(norm > 0.0, "{name}: a base parameter whose column is zero");
                column /= norm;
            }
            let sv = w.singular_values();
            let (max, min) = (sv.max(), sv.min());
            assert!(min > 1e-7 * max, "{name}: the stacked regressor is rank deficient (singular values {min:e} .. {max:e})");
            assert_eq!(m::BASE_NAMES.len(), m::BASE);
            assert!(m::BASE_FORMULAS.iter().zip(m::BASE_TERMS).all(|(f, t)| !f.is_empty() && !t.is_empty()));
            assert_eq!(&m::BASE_NAMES[m::BASE - 2 * N..m::BASE - 2 * N + 2], ["fv1", "fc1"], "{name}: friction comes last");
        }, _ => panic!("{name} has no generated module"));
    }
}

/// `from_base(TABLE.base())` gives the table's constants back; and base parameters of a changed
/// robot (masses, centres of mass, armature, friction) drop into every generated function: its
/// A, C, g (AKB or fused), dynamics, forward dynamics and friction are the changed robot's.
#[test]
fn constants_from_base_parameters_give_that_robots_dynamics() {
    for &name in ROBOTS {
        let mut rng = SmallRng::seed_from_u64(0x4652_4f4d);
        let mut robot = with_friction(fleet_robot(name), &mut rng);
        with_generated_robot!(name, m => {
            const N: usize = m::DOF;
            let table = m::Constants::from_base(&m::Constants::TABLE.base()).unwrap_or_else(|e| panic!("{name}: {e:?}"));
            let mut p = m::Parameters::TABLE;
            for (i, l) in p.links.iter_mut().enumerate() {
                // Scale what is non-zero (the table's zeros are the generated code's structure).
                l.mass *= 1.0 + rng.gen_range(-0.3..0.3);
                for c in &mut l.com { *c *= 1.0 + rng.gen_range(-0.2..0.2); }
                (l.rotor_inertia, l.gear_ratio) = (rng.gen_range(0.0..0.05), 1.0);
                let (j, link) = (&mut robot.joints[i], &mut robot.links[i]);
                (l.viscous_friction, l.coulomb_friction) = (j.friction.viscous, j.friction.coulomb);
                (link.mass, link.com) = (l.mass, nalgebra::Vector3::from(l.com));
                (j.rotor_inertia, j.gear_ratio) = (Some(l.rotor_inertia), Some(1.0));
            }
            let beta = p.base();
            let k = m::Constants::from_base(&beta).unwrap_or_else(|e| panic!("{name}: {e:?}"));
            assert_eq!(k.base(), beta);
            let model = Model::<N>::new(&robot).unwrap();
            let mut worst: f64 = 0.0;
            let mut check = |a: f64, b: f64| worst = worst.max((a - b).abs() / b.abs().max(1.0));
            for _ in 0..500 {
                let state = random_state::<N>(&robot, &mut rng);
                let [q, qd, qdd] = &state;
                let d = m::dynamics(&k, q, qd);
                let friction = m::friction(&k, qd);
                let reference = reference_torques(&model, &robot, &state);
                let (d0, t0) = (m::dynamics(&table, q, qd), m::dynamics(&m::Constants::TABLE, q, qd));
                // The functions the AKB backend may build read the same constants.
                let v = |x: &[f64; N]| Vector::<N>::from_column_slice(x);
                let (a, g, c) = (m::mass_matrix(&k, q), m::gravity(&k, q), m::centrifugal_matrix(&k, q));
                let (a_ref, g_ref, c_ref) = (model.mass_matrix(&v(q)), model.gravity_torques(&v(q)), model.centrifugal_matrix(&v(q)));
                for i in 0..N {
                    check(g[i], g_ref[i]);
                    for j in 0..N {
                        check(a[i][j], a_ref[(i, j)]);
                        check(c[i][j], c_ref[(i, j)]);
                    }
                }
                for i in 0..N {
                    let tau: f64 = (0..N).map(|j| d.mass_matrix[i][j] * qdd[j]).sum::<f64>() + d.bias[i] + d.gravity[i] + friction[i];
                    check(tau, reference[i]);
                    check(d0.gravity[i], t0.gravity[i]);
                    check(d0.bias[i], t0.bias[i]);
                }
                // Forward dynamics under the torques of (q, qd, qdd), friction taken off: qdd.
                let rigid: [f64; N] = std::array::from_fn(|i| reference[i] - friction[i]);
                let qdd_back = m::forward_dynamics(&k, q, qd, &rigid);
                for i in 0..N {
                    check(qdd_back[i], qdd[i]);
                }
            }
            // The forward dynamics lose cond(A) times the rounding: 1e-9 covers the fleet.
            assert!(worst <= 1e-9, "{name}: dynamics from from_base differ from the changed robot's by {worst:e}");
        }, _ => panic!("{name} has no generated module"));
    }
}

/// The friction torques: `fv qd + fc sign(qd)`, 0 at rest.
#[test]
fn generated_friction_is_viscous_plus_coulomb() {
    use js10_dynamics as m;
    let mut k = m::Constants::TABLE;
    assert_eq!(m::friction(&k, &[1.0; 6]), [0.0; 6], "the JS-10 table has no friction");
    (k.viscous, k.coulomb) = ([0.5; 6], [2.0; 6]);
    let f = m::friction(&k, &[2.0, -2.0, 0.0, 1e-300, -1.0, 4.0]);
    assert_eq!(f, [3.0, -3.0, 0.0, 2.0, -2.5, 4.0]);
}
