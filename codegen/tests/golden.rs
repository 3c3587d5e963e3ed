//! prost-build's fixture style: the generated modules of a few robots are committed, so a change
//! to the generator that changes them shows up in review. `UPDATE_GOLDEN=1 cargo test
//! --workspace --release --test golden` rewrites them.
//!
//! - the planar 2R: the smallest complete module, and the same with run-time CPU dispatch;
//! - the SCARA: a prismatic joint (its variable enters as `q[2]`, not as a sine and cosine);
//! - the PUMA 560: angle sums (`s23`, `c23`) for its parallel shoulder and elbow axes;
//! - the PUMA 560's report (operation counts, constants with formulas, the basis), without the
//!   timings, which differ from run to run.

mod common;

use codegen::generate::{Generated, Options, generate, generate_with};
use std::path::PathBuf;

fn generated(table: &str) -> Generated {
    let robot = common::load(&common::root(table));
    let source = std::path::Path::new(table).file_name().unwrap().to_string_lossy().into_owned();
    generate(&robot, &source).unwrap()
}

/// Compares `text` with `tests/golden/<file>`, or rewrites that file under `UPDATE_GOLDEN`.
#[track_caller]
fn assert_golden(file: &str, text: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(file);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, text).unwrap();
    }
    let expected =
        std::fs::read_to_string(&path).unwrap_or_else(|_| panic!("{}: missing; run with UPDATE_GOLDEN=1 to create it", path.display()));
    if text != expected {
        let line =
            text.lines().zip(expected.lines()).position(|(a, b)| a != b).map_or(text.lines().count().min(expected.lines().count()), |i| i);
        panic!(
            "{} differs from the generated text at line {} (generated: {:?}, golden: {:?}); review the change and rerun with UPDATE_GOLDEN=1",
            path.display(),
            line + 1,
            text.lines().nth(line).unwrap_or("<end>"),
            expected.lines().nth(line).unwrap_or("<end>")
        );
    }
}

#[test]
fn planar_2r() {
    assert_golden("planar_2r_expected.rs", &generated("robots/planar-2r.toml").code);
}

#[test]
fn planar_2r_with_cpu_dispatch() {
    let robot = common::load(&common::root("robots/planar-2r.toml"));
    let code = generate_with(&robot, "planar-2r.toml", &Options { cpu_dispatch: Some(0), ..Options::default() }).unwrap().code;
    assert_golden("planar_2r_dispatch_expected.rs", &code);
}

#[test]
fn scara_with_a_prismatic_joint() {
    let code = generated("robots/scara.toml").code;
    assert!(code.contains("q[2]"), "the prismatic joint's variable is read directly");
    assert_golden("scara_expected.rs", &code);
}

#[test]
fn puma560_with_angle_sums() {
    let g = generated("robots/puma560-akb.toml");
    assert_eq!(g.report.basis, "angle sums");
    // s23 and c23 are one angle of the module's sincos, not products of s2, c2, s3, c3.
    assert!(g.code.contains("[s2, s23, s4, s5], [c2, c23, c4, c5]") && g.code.contains("q[1] + q[2]"), "s23 and c23 from one sincos");
    assert_golden("puma560_akb_expected.rs", &g.code);
    let report = serde_json::to_string_pretty(&g.report.to_json_without_timings()).unwrap() + "\n";
    assert_golden("puma560_akb_report_expected.json", &report);
}
