//! Helpers shared by the codegen integration tests: the repository's tables, random states and
//! comparisons. Each test file uses what it needs.
#![allow(dead_code)]

use codegen::model::{JointKind, Robot};
use codegen::numeric::{Model, Vector};
use rand::Rng;
use rand::rngs::SmallRng;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A path relative to the repository's root.
pub fn root(path: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

pub fn robots_dir() -> PathBuf {
    root("robots")
}

pub fn load(path: &Path) -> Robot {
    Robot::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).robot
}

/// A table of `robots/` by file name.
pub fn table(file: &str) -> Robot {
    load(&robots_dir().join(file))
}

/// Every table's path: every `robots/*.toml` and `robots/*.urdf` (the directory is listed, so a
/// new table is covered without editing a test), then the JS-10's.
pub fn table_paths() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(robots_dir())
        .expect("robots/ is listable")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 5, "expected the fleet's tables in {}", robots_dir().display());
    paths.push(root("js10-dynamics/js10.toml"));
    paths
}

/// Every table of the repository, with its file name for messages.
pub fn tables() -> Vec<(String, Robot)> {
    table_paths().iter().map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), load(p))).collect()
}

/// Runs `check::<N>(name, robot)` on every table, with `N` the table's number of joints.
#[macro_export]
macro_rules! on_every_table {
    ($check:ident) => {
        for (name, robot) in common::tables() {
            codegen::with_dof!(robot.dof(), N => $check::<N>(&name, &robot),
                _ => panic!("{name}: {} joints is more than with_dof! dispatches", robot.dof()))
        }
    };
}

pub fn model<const N: usize>(name: &str, robot: &Robot) -> Model<N> {
    Model::<N>::new(robot).unwrap_or_else(|e| panic!("{name}: {e}"))
}

pub fn uniform<const N: usize>(rng: &mut SmallRng, lo: f64, hi: f64) -> Vector<N> {
    Vector::<N>::from_fn(|_, _| rng.gen_range(lo..hi))
}

/// A random configuration: revolute joints in [-pi, pi], prismatic ones within their limits
/// (or [0, 0.3] m without limits).
pub fn random_q<const N: usize>(robot: &Robot, rng: &mut SmallRng) -> Vector<N> {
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
pub fn random_state<const N: usize>(robot: &Robot, rng: &mut SmallRng) -> (Vector<N>, Vector<N>, Vector<N>) {
    let q = random_q::<N>(robot, rng);
    (q, uniform::<N>(rng, -2.0, 2.0), uniform::<N>(rng, -2.0, 2.0))
}

/// Asserts `max |actual - expected| <= tol * scale`.
#[track_caller]
pub fn assert_close(what: &str, actual: &[f64], expected: &[f64], tol: f64, scale: f64) {
    assert_eq!(actual.len(), expected.len(), "{what}: lengths differ");
    let err = actual.iter().zip(expected).map(|(a, e)| (a - e).abs()).fold(0.0, f64::max);
    assert!(err <= tol * scale, "{what}: error {err:.3e} exceeds {tol:.0e} x {scale:.3e}\n  actual   {actual:?}\n  expected {expected:?}");
}

/// Asserts `|actual - expected| <= tol * max(1, |expected|)` entry by entry.
#[track_caller]
pub fn assert_relative(what: &str, actual: &[f64], expected: &[f64], tol: f64) {
    assert_eq!(actual.len(), expected.len(), "{what}: lengths differ");
    for (k, (a, e)) in actual.iter().zip(expected).enumerate() {
        let err = (a - e).abs() / e.abs().max(1.0);
        assert!(err <= tol, "{what}[{k}]: relative error {err:.3e}\n  actual   {actual:?}\n  expected {expected:?}");
    }
}

pub fn amax(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| v.abs().max(m))
}

/// The synthetic chain of [`codegen::model::synthetic::chain_table`].
pub fn chain_table(n: usize, twisted: bool) -> String {
    codegen::model::synthetic::chain_table(n, twisted)
}
