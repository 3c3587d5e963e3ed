//! The repository's robot tables, for unit tests: every table in `robots/` and the JS-10's.

use crate::model::Robot;
use std::path::PathBuf;

/// `(file name, robot)` for every table, sorted by path, the JS-10 last.
pub(crate) fn tables() -> Vec<(String, Robot)> {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root.join("robots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
        .collect();
    paths.sort();
    paths.push(root.join("js10-dynamics/js10.toml"));
    paths.iter().map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), Robot::from_path(p).unwrap().robot)).collect()
}

/// A planar two-link arm (standard D-H, axes along z, lengths 1 and 0.5 m) with the given masses,
/// centres of mass along x and inertias (xx = yy = zz) of its links.
pub(crate) fn planar(mass: [f64; 2], com_x: [f64; 2], inertia: [f64; 2]) -> Robot {
    let link = |k: usize| {
        format!("[[links]]\nmass = {}\ncom = [{}, 0, 0]\ninertia = {{ xx = {i}, yy = {i}, zz = {i} }}\n", mass[k], com_x[k], i = inertia[k])
    };
    let joint = |a: f64| format!("[[joints]]\nkind = \"revolute\"\nalpha = 0\na = {a}\n");
    let text =
        format!("name = \"planar\"\nconvention = \"standard\"\nangle_unit = \"rad\"\n{}{}{}{}", joint(1.0), joint(0.5), link(0), link(1));
    Robot::from_toml_str(&text).unwrap().robot
}
