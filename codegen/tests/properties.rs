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
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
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
fn angle(rng: &mut SmallRng) -> f64 {
    match rng.gen_range(0..5) {
        0 => 0.0,
        1 => 90.0,
        2 => -90.0,
        3 => 180.0,
        _ => rng.gen_range(-180.0..180.0),
    }
}

fn axis(rng: &mut SmallRng) -> [f64; 3] {
    match rng.gen_range(0..4) {
        0 => [0.0, 0.0, 1.0],
        1 => [0.0, 1.0, 0.0],
        2 => [-1.0, 0.0, 0.0],
        _ => [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(0.2..1.0)],
    }
}

fn array3(rng: &mut SmallRng, lo: f64, hi: f64) -> [f64; 3] {
    std::array::from_fn(|_| rng.gen_range(lo..hi))
}

fn joint(rng: &mut SmallRng, frames: bool) -> JointSpec {
    let geometry = if frames {
        Geometry::Frame { xyz: array3(rng, -0.4, 0.4), rpy: std::array::from_fn(|_| angle(rng)), axis: axis(rng) }
    } else {
        Geometry::Dh { alpha: angle(rng), a: rng.gen_range(-0.5..0.5), d: rng.gen_range(-0.5..0.5) }
    };
    JointSpec {
        prismatic: rng.gen_bool(0.2),
        geometry,
        mass: rng.gen_range(0.1..8.0),
        com: array3(rng, -0.3, 0.3),
        moments: array3(rng, 1e-3, 0.2),
        axes: array3(rng, -3.0, 3.0),
    }
}

/// A random robot with `joints` joints as TOML text.
fn robot_text(rng: &mut SmallRng, joints: std::ops::RangeInclusive<usize>) -> String {
    let convention = ["standard", "modified", "frames"][rng.gen_range(0..3)];
    let n = rng.gen_range(joints);
    let joints: Vec<JointSpec> = (0..n).map(|_| joint(rng, convention == "frames")).collect();
    let tool = array3(rng, -0.2, 0.2);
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
}

/// Runs `check` on `cases` random robots (`PROPERTY_CASES` overrides), each from its own seed;
/// a failure names the seed, and `PROPERTY_SEED=<seed>` runs that case alone.
fn for_random_robots(cases: u64, joints: std::ops::RangeInclusive<usize>, check: impl Fn(&Robot, &[f64; 14]) -> Result<(), String>) {
    let from_env = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<u64>().ok());
    let seeds: Vec<u64> = match from_env("PROPERTY_SEED") {
        Some(seed) => vec![seed],
        None => (0..from_env("PROPERTY_CASES").unwrap_or(cases)).collect(),
    };
    for seed in seeds {
        let mut rng = SmallRng::seed_from_u64(seed);
        let text = robot_text(&mut rng, joints.clone());
        let state: [f64; 14] = std::array::from_fn(|_| rng.gen_range(-10.0..10.0));
        let robot = Robot::from_toml_str(&text).unwrap_or_else(|e| panic!("seed {seed}: {e}\n{text}")).robot;
        if let Err(e) = check(&robot, &state) {
            panic!("seed {seed} (rerun alone with PROPERTY_SEED={seed}): {e}\n{text}");
        }
    }
}

fn state(robot: &Robot, seed: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = robot.dof();
    let q = (0..n).map(|i| if robot.joints[i].kind == JointKind::Prismatic { 0.3 * seed[i].sin() } else { 3.0 * seed[i].sin() }).collect();
    let qd = (0..n).map(|i| 2.0 * seed[i + 7].cos()).collect();
    let qdd = (0..n).map(|i| 5.0 * (seed[i] * seed[i + 7]).sin()).collect();
    (q, qd, qdd)
}

fn close(what: &str, a: &[f64], b: &[f64], tol: f64) -> Result<(), String> {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    match a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale) {
        true => Ok(()),
        false => Err(format!("{what}: {a:?} vs {b:?}")),
    }
}

/// `Err(message)` unless `condition`.
fn ensure(condition: bool, message: impl FnOnce() -> String) -> Result<(), String> {
    if condition { Ok(()) } else { Err(message()) }
}

fn numeric_invariants<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), String> {
    let model = Model::<N>::new(robot).unwrap();
    let (q, qd, qdd) = state(robot, seed);
    let (q, qd, qdd) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd), Vector::<N>::from_column_slice(&qdd));
    let a = model.mass_matrix(&q);
    ensure((a - a.transpose()).amax() <= 1e-12 * a.amax(), || "A not symmetric".into())?;
    ensure(a.cholesky().is_some(), || format!("A not positive definite: {a}"))?;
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
    ensure((power - qd.dot(&tau)).abs() <= 1e-5 * scale, || format!("power {power} vs qd . tau {}", qd.dot(&tau)))?;
    Ok(())
}

fn graph_matches_numeric<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), String> {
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

fn urdf_round_trip<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), String> {
    let back = Robot::from_urdf_str(&to_urdf(robot), None).map_err(|e| e.to_string())?.robot;
    let (ma, mb) = (Model::<N>::new(robot).unwrap(), Model::<N>::new(&back).unwrap());
    let (q, qd, _) = state(robot, seed);
    let (q, qd) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd));
    close("URDF A", mb.mass_matrix(&q).as_slice(), ma.mass_matrix(&q).as_slice(), 1e-11)?;
    close("URDF b", mb.bias(&q, &qd).as_slice(), ma.bias(&q, &qd).as_slice(), 1e-11)?;
    close("URDF g", mb.gravity_torques(&q).as_slice(), ma.gravity_torques(&q).as_slice(), 1e-11)?;
    close("URDF pose", mb.end_effector(&q).translation.as_slice(), ma.end_effector(&q).translation.as_slice(), 1e-11)?;
    Ok(())
}

#[test]
fn random_robots_satisfy_the_invariants() {
    for_random_robots(200, 1..=7, |robot, seed| {
        codegen::with_dof!(robot.dof(), N => {
            numeric_invariants::<N>(robot, seed)?;
            graph_matches_numeric::<N>(robot, seed)?;
            urdf_round_trip::<N>(robot, seed)
        }, _ => Err(format!("{} joints", robot.dof())))
    });
}

/// The Symbolica derivation (A, B, C, g in the AKB form the emitted `mass_matrix`,
/// `coriolis_matrix`, `centrifugal_matrix` and `gravity` are printed from) against the numeric
/// reference, for random robots: `b = B [qd qd] + C [qd^2]`.
fn derivation_matches_numeric<const N: usize>(robot: &Robot, seed: &[f64]) -> Result<(), String> {
    let d = codegen::symbolic::derive(robot).map_err(|e| e.to_string())?;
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

/// Random twists and axes make dense polynomials: a 7-joint derivation can take seconds, so
/// these robots have up to 4 joints (the repository's real arms, up to 7, are derived in the
/// other tests).
#[test]
fn random_robots_derive_to_the_numeric_dynamics() {
    for_random_robots(
        64,
        1..=4,
        |robot, seed| codegen::with_dof!(robot.dof(), N => derivation_matches_numeric::<N>(robot, seed), _ => Err(format!("{} joints", robot.dof()))),
    );
}
