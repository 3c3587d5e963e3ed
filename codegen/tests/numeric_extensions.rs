//! The numeric reference's articulated-body algorithm, dynamics derivatives and torque regressor,
//! each against an independent computation: ABA against CRBA + Cholesky, the derivatives against
//! central finite differences, the regressor against the RNEA.
//!
//! Only the numeric reference is needed: run with
//! `cargo test -p codegen --no-default-features --release --test numeric_extensions`.
//! Every table of the repository is checked: every `robots/*.toml` and `robots/*.urdf` and
//! `js10-dynamics/js10.toml` (the directory is listed, so a new table is covered).

use codegen::model::{JointKind, Robot};
use codegen::numeric::{Model, Vector};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Random states per table and check.
const STATES: usize = 200;

// ---------------------------------------------------------------------------------------------
// Tables and random states

fn robots_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots"))
}

fn load(path: &Path) -> Robot {
    Robot::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).robot
}

/// Every table of the repository, with a short name for messages.
fn tables() -> Vec<(String, Robot)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(robots_dir())
        .expect("robots/ is listable")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 5, "expected the fleet's tables in {}", robots_dir().display());
    paths.push(PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../js10-dynamics/js10.toml")));
    paths.iter().map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), load(p))).collect()
}

/// Runs `check::<N>(name, robot)` on every table, with `N` the table's number of joints.
macro_rules! on_every_table {
    ($check:ident) => {
        for (name, robot) in tables() {
            codegen::with_dof!(robot.dof(), N => $check::<N>(&name, &robot),
                _ => panic!("{name}: {} joints is more than with_dof! dispatches", robot.dof()))
        }
    };
}

fn model<const N: usize>(name: &str, robot: &Robot) -> Model<N> {
    Model::<N>::new(robot).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn uniform<const N: usize>(rng: &mut SmallRng, lo: f64, hi: f64) -> Vector<N> {
    Vector::<N>::from_fn(|_, _| rng.gen_range(lo..hi))
}

/// A random configuration: revolute joints in [-pi, pi], prismatic ones within their limits
/// (or [0, 0.3] m without limits).
fn random_q<const N: usize>(robot: &Robot, rng: &mut SmallRng) -> Vector<N> {
    Vector::<N>::from_fn(|i, _| {
        let j = &robot.joints[i];
        match j.kind {
            JointKind::Revolute => rng.gen_range(-PI..PI),
            JointKind::Prismatic => {
                let [lo, hi] = j.limits.position.unwrap_or([0.0, 0.3]);
                rng.gen_range(lo..=hi)
            }
        }
    })
}

/// A random state (q, qd, qdd), qd and qdd in [-2, 2].
fn random_state<const N: usize>(robot: &Robot, rng: &mut SmallRng) -> (Vector<N>, Vector<N>, Vector<N>) {
    let q = random_q::<N>(robot, rng);
    (q, uniform::<N>(rng, -2.0, 2.0), uniform::<N>(rng, -2.0, 2.0))
}

/// Asserts `max |actual - expected| <= tol * scale`.
#[track_caller]
fn assert_close(what: &str, actual: &[f64], expected: &[f64], tol: f64, scale: f64) {
    assert_eq!(actual.len(), expected.len(), "{what}: lengths differ");
    let err = actual.iter().zip(expected).map(|(a, e)| (a - e).abs()).fold(0.0, f64::max);
    assert!(err <= tol * scale, "{what}: error {err:.3e} exceeds {tol:.0e} x {scale:.3e}\n  actual   {actual:?}\n  expected {expected:?}");
}

fn amax(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| v.abs().max(m))
}

// ---------------------------------------------------------------------------------------------
// Articulated-body algorithm

/// ABA against CRBA + Cholesky. Both solve `A qdd = tau - b - g` with A's conditioning, so the
/// scale is |qdd| plus what round-off in the right-hand side becomes through A^-1.
fn check_aba<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(21);
    for k in 0..STATES {
        let (q, qd, qdd) = random_state::<N>(robot, &mut rng);
        // Half the torques are what a motion needs, half are arbitrary.
        let tau = if k % 2 == 0 { m.rnea(&q, &qd, &qdd) } else { uniform::<N>(&mut rng, -20.0, 20.0) };
        let expected = m.forward_dynamics(&q, &qd, &tau).unwrap_or_else(|e| panic!("{name}: {e} at q = {q:?}"));
        let actual = m.aba(&q, &qd, &tau).unwrap_or_else(|e| panic!("{name}: {e} at q = {q:?}"));
        let what = format!("{name}: aba vs crba + cholesky at q = {q:?}, qd = {qd:?}, tau = {tau:?}");
        assert_close(&what, actual.as_slice(), expected.as_slice(), 1e-12, amax(expected.as_slice()).max(1.0));
    }
}

#[test]
fn aba_matches_crba_cholesky() {
    on_every_table!(check_aba);
}

/// The fleet has revolute and prismatic joints, so both kinds are covered above.
#[test]
fn fleet_has_both_joint_kinds() {
    let kinds: Vec<JointKind> = tables().iter().flat_map(|(_, r)| r.joints.iter().map(|j| j.kind)).collect();
    assert!(kinds.contains(&JointKind::Revolute) && kinds.contains(&JointKind::Prismatic));
}
