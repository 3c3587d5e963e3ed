//! Helpers shared by the workspace's end-to-end tests: the repository's paths and tables, the
//! `js10` binary, scratch folders. Each test file uses what it needs.
#![allow(dead_code)]

use codegen::model::Robot;
use std::path::PathBuf;
use std::process::{Command, Output};

/// A path relative to the repository's root.
pub fn root(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A table by its path from the repository's root.
pub fn load(path: &str) -> Robot {
    Robot::from_path(root(path)).unwrap_or_else(|e| panic!("{path}: {e}")).robot
}

/// A generated robot's table by its name in `js10::fleet::ROBOTS`: `js10`, or a table in
/// `robots/` (TOML or URDF) by its stem.
pub fn fleet_robot(name: &str) -> Robot {
    if name == "js10" {
        return load("js10-dynamics/js10.toml");
    }
    let toml = format!("robots/{name}.toml");
    if root(&toml).exists() { load(&toml) } else { load(&format!("robots/{name}.urdf")) }
}

/// Runs the `js10` binary from the repository's root.
pub fn js10(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_js10")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// An empty folder of this test process under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
