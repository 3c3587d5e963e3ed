//! Properties over random valid robots (1-7 joints; standard, modified and frames conventions;
//! revolute and prismatic joints; random masses, centres of mass and physically valid inertia
//! tensors; a tool), written as TOML so the loader is exercised too:
//! - the numeric reference: A symmetric positive definite, RNEA = A qdd + b + g, the kinetic
//!   energy 1/2 qd^T A qd, and the power balance d(T + V)/dt = qd . tau under forward dynamics;
//! - the generated path: the symbolically executed dynamics graph (what the emitted `dynamics()`
//!   and `all()` are printed from) equals the numeric reference;
//! - URDF export and import keep the dynamics.

use codegen::graph::symexec;
use codegen::model::{JointKind, Robot, to_urdf};
use codegen::numeric::{Model, Vector};
use proptest::prelude::*;
use std::fmt::Write as _;

#[derive(Clone, Debug)]
enum Geometry {
    Dh { alpha: f64, a: f64, d: f64 },
    Frame { xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3] },
}

#[derive(Clone, Debug)]
struct JointSpec {
    prismatic: bool,
    geometry: Geometry,
    mass: f64,
    com: [f64; 3],
    /// Second moments of the mass distribution along its principal axes, and the axes' rotation:
    /// `I = R diag(p2 + p3, p1 + p3, p1 + p2) R^T` is always a valid rigid-body tensor.
    moments: [f64; 3],
    axes: [f64; 3],
}

/// D-H twists are mostly the right angles real arms have, sometimes anything.
fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(90.0), Just(-90.0), Just(180.0), -180.0..180.0f64]
}

fn axis() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        Just([0.0, 0.0, 1.0]),
        Just([0.0, 1.0, 0.0]),
        Just([-1.0, 0.0, 0.0]),
        (-1.0..1.0f64, -1.0..1.0f64, 0.2..1.0f64).prop_map(|(x, y, z)| [x, y, z]),
    ]
}

fn joint(frames: bool) -> impl Strategy<Value = JointSpec> {
    let geometry = if frames {
        (prop::array::uniform3(-0.4..0.4f64), prop::array::uniform3(angle()), axis())
            .prop_map(|(xyz, rpy, axis)| Geometry::Frame { xyz, rpy, axis })
            .boxed()
    } else {
        (angle(), -0.5..0.5f64, -0.5..0.5f64).prop_map(|(alpha, a, d)| Geometry::Dh { alpha, a, d }).boxed()
    };
    (
        prop::bool::weighted(0.2),
        geometry,
        0.1..8.0f64,
        prop::array::uniform3(-0.3..0.3f64),
        prop::array::uniform3(1e-3..0.2f64),
        prop::array::uniform3(-3.0..3.0f64),
    )
        .prop_map(|(prismatic, geometry, mass, com, moments, axes)| JointSpec { prismatic, geometry, mass, com, moments, axes })
}

/// A robot of 1 to 7 joints as TOML text.
fn robot() -> impl Strategy<Value = String> {
    robot_of(1..=7)
}

/// A robot as TOML text with `joints` joints.
fn robot_of(joints: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = String> {
    (prop_oneof![Just("standard"), Just("modified"), Just("frames")], joints, prop::array::uniform3(-0.2..0.2f64))
        .prop_flat_map(|(convention, n, tool)| (Just(convention), prop::collection::vec(joint(convention == "frames"), n), Just(tool)))
        .prop_map(|(convention, joints, tool)| {
            let mut t = format!("name = \"random\"\nconvention = \"{convention}\"\nangle_unit = \"deg\"\n");
            for j in &joints {
                let kind = if j.prismatic { "prismatic" } else { "revolute" };
                let _ = writeln!(t, "[[joints]]\nkind = \"{kind}\"");
                match &j.geometry {
                    // A prismatic joint's variable is d; a revolute one's, theta.
                    Geometry::Dh { alpha, a, d } if j.prismatic => {
                        let _ = writeln!(t, "alpha = {alpha}\na = {a}\nlimits = {{ position = [-0.3, 0.3] }}\noffset = {d}");
                    }
                    Geometry::Dh { alpha, a, d } => {
                        let _ = writeln!(t, "alpha = {alpha}\na = {a}\nd = {d}");
                    }
                    Geometry::Frame { xyz, rpy, axis } => {
                        let _ = writeln!(t, "origin = {{ xyz = {xyz:?}, rpy = {rpy:?} }}\naxis = {axis:?}");
                        if j.prismatic {
                            let _ = writeln!(t, "limits = {{ position = [-0.3, 0.3] }}");
                        }
                    }
                }
            }
            for j in &joints {
                let r = nalgebra::Rotation3::from_euler_angles(j.axes[0], j.axes[1], j.axes[2]);
                let [p1, p2, p3] = j.moments;
                let i = r * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(p2 + p3, p1 + p3, p1 + p2)) * r.transpose() * j.mass;
                let _ = writeln!(
                    t,
                    "[[links]]\nmass = {}\ncom = {:?}\ninertia = {{ xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {} }}",
                    j.mass,
                    j.com,
                    i[(0, 0)],
                    i[(1, 1)],
                    i[(2, 2)],
                    i[(0, 1)],
                    i[(0, 2)],
                    i[(1, 2)]
                );
            }
            let _ = writeln!(t, "[tool]\ntranslation = {tool:?}");
            t
        })
}

fn state(robot: &Robot, seed: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = robot.dof();
    let q = (0..n).map(|i| if robot.joints[i].kind == JointKind::Prismatic { 0.3 * seed[i].sin() } else { 3.0 * seed[i].sin() }).collect();
    let qd = (0..n).map(|i| 2.0 * seed[i + 7].cos()).collect();
    let qdd = (0..n).map(|i| 5.0 * (seed[i] * seed[i + 7]).sin()).collect();
    (q, qd, qdd)
}

fn close(what: &str, a: &[f64], b: &[f64], tol: f64) -> Result<(), TestCaseError> {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.iter().zip(b) {
        prop_assert!((x - y).abs() <= tol * scale, "{what}: {a:?} vs {b:?}");
    }
    Ok(())
}

fn numeric_invariants<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), TestCaseError> {
    let model = Model::<N>::new(robot).unwrap();
    let (q, qd, qdd) = state(robot, seed);
    let (q, qd, qdd) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd), Vector::<N>::from_column_slice(&qdd));
    let a = model.mass_matrix(&q);
    prop_assert!((a - a.transpose()).amax() <= 1e-12 * a.amax(), "A not symmetric");
    prop_assert!(a.cholesky().is_some(), "A not positive definite: {a}");
    let tau = model.rnea(&q, &qd, &qdd);
    close("RNEA = A qdd + b + g", tau.as_slice(), (a * qdd + model.bias(&q, &qd) + model.gravity_torques(&q)).as_slice(), 1e-11)?;
    close("T = 1/2 qd^T A qd", &[model.kinetic_energy(&q, &qd)], &[0.5 * qd.dot(&(a * qd))], 1e-12)?;
    // Power balance: d(T + V)/dt = qd . tau, by a central difference along the motion.
    let h = 1e-6;
    let qdd_f = model.forward_dynamics(&q, &qd, &tau).unwrap();
    let energy = |s: f64| {
        let (qs, qds) = (q + qd * s + qdd_f * (0.5 * s * s), qd + qdd_f * s);
        model.kinetic_energy(&qs, &qds) + model.potential_energy(&qs)
    };
    let power = (energy(h) - energy(-h)) / (2.0 * h);
    let scale = tau.abs().dot(&qd.abs()).max(1.0);
    prop_assert!((power - qd.dot(&tau)).abs() <= 1e-5 * scale, "power {power} vs qd . tau {}", qd.dot(&tau));
    Ok(())
}

fn graph_matches_numeric<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), TestCaseError> {
    let model = Model::<N>::new(robot).unwrap();
    let mut g = codegen::graph::Graph::new();
    let mut param = symexec::table_parameters(robot, &mut g, true);
    let dy = symexec::dynamics(robot, &mut g, &mut param);
    let (q, qd, _) = state(robot, seed);
    let input = symexec::input_values(robot, &q, &qd);
    let (q, qd) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd));
    let a_ids: Vec<_> = dy.mass_matrix.iter().flatten().copied().collect();
    let a = model.mass_matrix(&q);
    let a_ref: Vec<f64> = (0..N).flat_map(|i| (0..N).map(move |j| (i, j))).map(|(i, j)| a[(i, j)]).collect();
    close("graph A", &g.eval(&a_ids, &input), &a_ref, 1e-12)?;
    close("graph b", &g.eval(&dy.bias, &input), model.bias(&q, &qd).as_slice(), 1e-12)?;
    close("graph g", &g.eval(&dy.gravity, &input), model.gravity_torques(&q).as_slice(), 1e-12)?;
    Ok(())
}

fn urdf_round_trip<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), TestCaseError> {
    let back = Robot::from_urdf_str(&to_urdf(robot), None).map_err(|e| TestCaseError::fail(e.to_string()))?.robot;
    let (ma, mb) = (Model::<N>::new(robot).unwrap(), Model::<N>::new(&back).unwrap());
    let (q, qd, _) = state(robot, seed);
    let (q, qd) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd));
    close("URDF A", mb.mass_matrix(&q).as_slice(), ma.mass_matrix(&q).as_slice(), 1e-11)?;
    close("URDF b", mb.bias(&q, &qd).as_slice(), ma.bias(&q, &qd).as_slice(), 1e-11)?;
    close("URDF g", mb.gravity_torques(&q).as_slice(), ma.gravity_torques(&q).as_slice(), 1e-11)?;
    close("URDF pose", mb.end_effector(&q).translation.as_slice(), ma.end_effector(&q).translation.as_slice(), 1e-11)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn random_robots_satisfy_the_invariants(text in robot(), seed in prop::array::uniform14(-10.0..10.0f64)) {
        let robot = Robot::from_toml_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?.robot;
        codegen::with_dof!(robot.dof(), N => {
            numeric_invariants::<N>(&robot, &seed)?;
            graph_matches_numeric::<N>(&robot, &seed)?;
            urdf_round_trip::<N>(&robot, &seed)?;
        }, _ => unreachable!())
    }
}

/// The Symbolica derivation (A, B, C, g in the AKB form the emitted `mass_matrix`,
/// `coriolis_matrix`, `centrifugal_matrix` and `gravity` are printed from) against the numeric
/// reference, for random robots: `b = B [qd qd] + C [qd^2]`.
fn derivation_matches_numeric<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), TestCaseError> {
    let d = codegen::symbolic::derive(robot).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let model = Model::<N>::new(robot).unwrap();
    let (q, qd, _) = state(robot, seed);
    let params: Vec<f64> = d.parameters.iter().map(|r| r.to_f64()).collect();
    // Slot pair i: (sin, cos) of its angle for a revolute joint, (q, 1) for a prismatic one.
    let vars: Vec<f64> = (0..N)
        .flat_map(|i| {
            let phi: f64 = d.angles[i].iter().map(|&j| q[j]).sum();
            if robot.joints[i].kind == JointKind::Revolute { [phi.sin(), phi.cos()] } else { [q[i], 1.0] }
        })
        .collect();
    let (qv, qdv) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd));
    let a = model.mass_matrix(&qv);
    for i in 0..N {
        for j in 0..N {
            close(&format!("derived A[{i}][{j}]"), &[d.mass_matrix[i][j].eval(&vars, &params)], &[a[(i, j)]], 1e-11)?;
        }
    }
    let g: Vec<f64> = d.gravity.iter().map(|e| e.eval(&vars, &params)).collect();
    close("derived g", &g, model.gravity_torques(&qv).as_slice(), 1e-11)?;
    // Eq. (16): (1,2), (1,3), ..., (n-1,n).
    let pairs: Vec<(usize, usize)> = (0..N).flat_map(|j| (j + 1..N).map(move |k| (j, k))).collect();
    let b: Vec<f64> = (0..N)
        .map(|i| {
            let coriolis: f64 = pairs.iter().enumerate().map(|(p, &(j, k))| d.coriolis[i][p].eval(&vars, &params) * qd[j] * qd[k]).sum();
            let centrifugal: f64 = (0..N).map(|j| d.centrifugal[i][j].eval(&vars, &params) * qd[j] * qd[j]).sum();
            coriolis + centrifugal
        })
        .collect();
    close("derived b = B [qd qd] + C [qd^2]", &b, model.bias(&qv, &qdv).as_slice(), 1e-11)?;
    Ok(())
}

proptest! {
    // Random twists and axes make dense polynomials: a 7-joint derivation can take seconds, so
    // these robots have up to 4 joints (the repository's real arms, up to 7, are derived in
    // the other tests).
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_robots_derive_to_the_numeric_dynamics(text in robot_of(1..=4), seed in prop::array::uniform14(-10.0..10.0f64)) {
        let robot = Robot::from_toml_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?.robot;
        codegen::with_dof!(robot.dof(), N => derivation_matches_numeric::<N>(&robot, &seed)?, _ => unreachable!())
    }
}
