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
