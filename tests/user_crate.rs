//! A crate outside the workspace that generates a robot in its build script, as a new user
//! writes it (`tests/user-crate/`, the Cargo.toml the README shows): it builds with warnings
//! denied although it uses one generated function of many, and runs to the numeric reference's
//! numbers.

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The fixture copied under the target directory, its `codegen` path made absolute and the
/// workspace's lock file beside it (so that an offline build resolves the same versions).
fn copy_fixture() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("user-crate");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let fixture = root().join("tests/user-crate");
    for file in ["build.rs", "arm.toml", "src/lib.rs", "src/main.rs"] {
        std::fs::copy(fixture.join(file), dir.join(file)).unwrap();
    }
    let manifest = std::fs::read_to_string(fixture.join("Cargo.toml")).unwrap();
    let codegen = root().join("codegen");
    std::fs::write(dir.join("Cargo.toml"), manifest.replace("\"../../codegen\"", &format!("{:?}", codegen.display().to_string()))).unwrap();
    std::fs::copy(root().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    dir
}

/// The workspace's target directory: the user crate reuses its compiled dependencies.
fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from)
}

fn holding_torques_reference(table: &Path, q: [f64; 2]) -> [f64; 2] {
    let robot = Robot::from_path(table).unwrap().robot;
    let g = Model::<2>::new(&robot).unwrap().gravity_torques(&Vector::<2>::from(q));
    [g[0], g[1]]
}

#[test]
fn a_users_crate_builds_without_warnings_and_runs() {
    let dir = copy_fixture();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["run", "--release", "--offline", "--quiet"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", target_dir())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the user crate did not build or run:\n{stderr}");
    assert!(!stderr.contains("warning"), "the build warned:\n{stderr}");
    let printed: Vec<f64> = String::from_utf8_lossy(&out.stdout).split_whitespace().map(|w| w.parse().unwrap()).collect();
    let expected = holding_torques_reference(&dir.join("arm.toml"), [0.3, -0.5]);
    assert_eq!(printed.len(), 2, "{printed:?}");
    for (a, b) in printed.iter().zip(expected) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
}

/// The README shows the fixture's Cargo.toml, as a user writes it (without the line that keeps
/// the fixture out of this workspace).
#[test]
fn the_readme_shows_the_users_cargo_toml() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let fixture = std::fs::read_to_string(root().join("tests/user-crate/Cargo.toml")).unwrap();
    let body = |text: &str| -> Vec<String> {
        let start = text.find("[package]").unwrap_or(0);
        text[start..]
            .lines()
            .take_while(|l| !l.starts_with("```") && !l.starts_with("# Not part of the repository"))
            .map(|l| l.trim_end().to_string())
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .skip_while(String::is_empty)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect()
    };
    let shown = readme.find("name = \"my-arm\"").map(|at| &readme[readme[..at].rfind("[package]").unwrap()..]);
    let shown = shown.unwrap_or_else(|| panic!("README.md shows no Cargo.toml of the crate `my-arm`"));
    assert_eq!(body(shown), body(&fixture), "README.md's Cargo.toml differs from tests/user-crate/Cargo.toml");
}
