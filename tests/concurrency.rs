//! Generators in several processes at once: Symbolica's restricted mode allows one thread per
//! user and aborts a second one, so `codegen` makes them take turns through a per-user lock.
//! Four `js10 generate` at once all succeed; so does a cargo build whose two build scripts
//! generate at the same time.

mod common;

use common::scratch;
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// A 7-joint axis-aligned chain: its derivation takes about a second, long enough to overlap.
fn slow_table() -> String {
    codegen::model::synthetic::chain_table(7, false)
}

#[test]
fn four_generators_at_once_all_succeed() {
    let dir = scratch("concurrent-generate");
    let table = dir.join("chain.toml");
    std::fs::write(&table, slow_table()).unwrap();
    let runs: Vec<_> = (0..4)
        .map(|i| {
            Command::new(env!("CARGO_BIN_EXE_js10"))
                .args(["generate", table.to_str().unwrap(), "-o", dir.join(format!("chain{i}.rs")).to_str().unwrap()])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let outputs: Vec<_> = runs.into_iter().map(|c| c.wait_with_output().unwrap()).collect();
    for (i, out) in outputs.iter().enumerate() {
        assert!(out.status.success(), "run {i} failed ({:?}):\n{}", out.status, String::from_utf8_lossy(&out.stderr));
        assert!(std::fs::read_to_string(dir.join(format!("chain{i}.rs"))).unwrap().contains("pub fn dynamics("));
    }
}

/// A workspace of two crates whose build scripts generate a slow robot each: cargo runs them at
/// the same time.
#[test]
fn two_generating_build_scripts_in_one_build_succeed() {
    let dir = scratch("concurrent-build");
    let codegen = format!("{:?}", common::root("codegen").display().to_string());
    std::fs::write(
        dir.join("Cargo.toml"),
        "[workspace]\nmembers = [\"a\", \"b\"]\nresolver = \"3\"\n\n[profile.release.build-override]\nopt-level = 3\ncodegen-units = 16\n\n[profile.release.package.symbolica]\nopt-level = 0\n",
    )
    .unwrap();
    for name in ["a", "b"] {
        let krate = dir.join(name);
        std::fs::create_dir_all(krate.join("src")).unwrap();
        let manifest = format!(
            "[package]\nname = \"{name}\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[dependencies]\nlibm = \"0.2\"\n\n[build-dependencies]\ncodegen = {{ path = {codegen} }}\n"
        );
        std::fs::write(krate.join("Cargo.toml"), manifest).unwrap();
        std::fs::write(krate.join("chain.toml"), slow_table()).unwrap();
        std::fs::write(krate.join("build.rs"), "fn main() { codegen::Builder::new().table(\"chain.toml\").generate().unwrap(); }\n")
            .unwrap();
        std::fs::write(krate.join("src/lib.rs"), "include!(concat!(env!(\"OUT_DIR\"), \"/chain.rs\"));\n").unwrap();
    }
    std::fs::copy(common::root("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| common::root("target"), PathBuf::from);
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["build", "--release", "--offline", "--jobs", "2"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", target)
        .output()
        .unwrap();
    assert!(out.status.success(), "the build failed:\n{}", String::from_utf8_lossy(&out.stderr));
}
