//! The generator as a library: determinism, table edits, the builder's errors,
//! and the operation-count targets (counts, not timings).

mod common;

use codegen::generate::{AKB_TOTAL, Generated, generate};
use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use common::root;

fn generate_table(path: &str) -> Generated {
    let robot = Robot::from_path(root(path)).unwrap().robot;
    let source = std::path::Path::new(path).file_name().unwrap().to_string_lossy().into_owned();
    generate(&robot, &source).unwrap()
}

#[test]
fn generation_is_deterministic() {
    for t in ["js10-dynamics/js10.toml", "robots/lbr7.toml"] {
        assert_eq!(generate_table(t).code, generate_table(t).code, "{t}");
    }
}

#[test]
fn generated_code_is_allocation_and_panic_free_text() {
    let code = generate_table("js10-dynamics/js10.toml").code;
    for banned in ["unsafe", "Vec", "Box", "alloc", "panic!", "unwrap", "expect(", "std::", "String"] {
        assert!(!code.contains(banned), "generated code contains `{banned}`");
    }
    assert!(code.contains("pub fn dynamics(") && code.contains("pub fn mass_matrix("));
}

/// With run-time CPU dispatch, the only `unsafe` code is the dispatch itself: one call of the
/// AVX-512 build per function (two of the lanes build for a function computed by lanes: on a
/// target with AVX-512, and after the detection), and the detection's XGETBV.
#[test]
fn cpu_dispatch_confines_unsafe_to_the_dispatch() {
    let robot = Robot::from_path(root("js10-dynamics/js10.toml")).unwrap().robot;
    let options = codegen::generate::Options { cpu_dispatch: Some(0), ..Default::default() };
    let generated = codegen::generate::generate_with(&robot, "js10.toml", &options).unwrap();
    let code = generated.code;
    let functions = codegen::generate::catalogue::FUNCTIONS.len();
    let by_lanes: Vec<&str> = generated.report.functions.iter().filter(|f| f.lanes.is_some()).map(|f| f.name.as_str()).collect();
    assert_eq!(by_lanes, ["rnea_derivatives", "forward_dynamics_derivatives"], "the JS-10's functions computed by lanes");
    let lanes = by_lanes.len();
    assert_eq!(code.matches("unsafe {").count(), functions + lanes + 1, "unsafe blocks");
    assert_eq!(code.matches("unsafe { avx512::").count(), functions - lanes);
    assert_eq!(code.matches("unsafe { lanes::").count(), 2 * lanes);
    assert_eq!(code.matches("unsafe { _xgetbv(0) }").count(), 1);
    assert_eq!(code.matches("unsafe").count(), code.matches("unsafe {").count() + code.matches("unsafe_code").count(), "no other unsafe");
    for banned in ["Vec", "Box", "alloc", "panic!", "unwrap", "expect(", "std::", "String"] {
        assert!(!code.contains(banned), "generated code contains `{banned}`");
    }
    assert!(code.contains("pub mod portable") && code.contains("pub fn runs_avx512()"));
}

/// Editing the table changes the generated code and the values it computes.
#[test]
fn a_table_edit_changes_code_and_values() {
    let text = std::fs::read_to_string(root("js10-dynamics/js10.toml")).unwrap();
    let edited = text.replacen("mass = 0.3512", "mass = 3.512", 1);
    assert_ne!(text, edited, "the edit must hit the table");
    let (before, after) = (Robot::from_toml_str(&text).unwrap().robot, Robot::from_toml_str(&edited).unwrap().robot);
    let (gb, ga) = (generate(&before, "js10.toml").unwrap(), generate(&after, "js10.toml").unwrap());
    assert_ne!(gb.code, ga.code);
    // The derived A of the edited table is the numeric A of the edited table, not the old one.
    let d = codegen::symbolic::derive(&after).unwrap();
    let params: Vec<f64> = d.parameters.iter().map(|r| r.to_f64()).collect();
    let q = [0.3, -0.7, 1.1, 0.4, -0.9, 0.2];
    let vars: Vec<f64> = (0..6)
        .flat_map(|i| {
            let phi: f64 = d.angles[i].iter().map(|&j| q[j]).sum();
            [phi.sin(), phi.cos()]
        })
        .collect();
    let qv = Vector::<6>::from_column_slice(&q);
    let (a_new, a_old) = (Model::<6>::new(&after).unwrap().mass_matrix(&qv), Model::<6>::new(&before).unwrap().mass_matrix(&qv));
    let a12 = d.mass_matrix[1][1].eval(&vars, &params);
    assert!((a12 - a_new[(1, 1)]).abs() < 1e-12, "{a12} vs {}", a_new[(1, 1)]);
    assert!((a12 - a_old[(1, 1)]).abs() > 1e-3);
}

#[test]
fn builder_writes_module_and_report_and_rejects_bad_tables() {
    let dir = std::env::temp_dir().join(format!("codegen-builder-test-{}", std::process::id()));
    let out = codegen::Builder::new().table(root("robots/planar-2r.toml")).out_dir(&dir).cargo_metadata(false).generate().unwrap();
    assert_eq!(out[0].module, "planar_2r");
    assert!(std::fs::read_to_string(&out[0].code).unwrap().contains("pub const DOF: usize = 2"));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out[0].report_path).unwrap()).unwrap();
    assert!(report["functions"].as_array().unwrap().iter().any(|f| f["name"] == "mass_matrix"));

    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(root("robots/planar-2r.toml")).unwrap().replacen("mass = 1.5", "mass = -1.5", 1);
    std::fs::write(&bad, &text).unwrap();
    let line = text.lines().position(|l| l.contains("mass = -1.5")).unwrap() + 1;
    let err = codegen::Builder::new().table(&bad).out_dir(&dir).cargo_metadata(false).generate().unwrap_err().to_string();
    assert!(err.contains("link 2") && err.contains("`mass`") && err.contains(&format!("line {line}")), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The operation-count targets, read from the report (counts are deterministic).
#[test]
fn operation_counts_meet_the_targets() {
    let puma = generate_table("robots/puma560-akb.toml").report;
    let total = puma.function(AKB_TOTAL).unwrap().operations;
    assert!(total <= 700, "PUMA 560: A, B, C, g take {total} operations (target 700, AKB 1165)");
    let js10 = generate_table("js10-dynamics/js10.toml").report;
    let total = js10.function(AKB_TOTAL).unwrap().operations;
    assert!(total <= 3000, "JS-10: A, B, C, g take {total} operations (target 3000)");
    let fused = js10.function("dynamics").unwrap().operations;
    assert!(fused <= 1500, "JS-10: dynamics() takes {fused} operations (target 1500)");
}

/// Each function's depth, the longest chain of its operations: positive, within its operation
/// count, and ordered as the algorithms nest (the forward dynamics factors A; its derivatives
/// run through it). A dependency the count missed would show as a depth out of that order.
#[test]
fn depths_follow_the_algorithms() {
    let js10 = generate_table("js10-dynamics/js10.toml").report;
    for f in &js10.functions {
        assert!(f.depth >= 1 && f.depth <= f.operations, "{}: depth {} of {} operations", f.name, f.depth, f.operations);
    }
    let depth = |name: &str| js10.function(name).unwrap().depth;
    assert!(depth("mass_matrix") < depth("forward_dynamics"), "qdd needs A");
    assert!(depth("forward_dynamics") < depth("forward_dynamics_derivatives"), "dqdd needs qdd");
    assert_eq!(depth("dynamics"), depth("mass_matrix").max(depth("nonlinear_effects")), "A beside b + g");
}

/// An arm written as URDF (general joint frames) generates code as compact as the same arm in
/// D-H: the JS-10 and the PUMA 560 exported to URDF and imported back, and the UR5, whose URDF
/// writes its right angles with nine decimals. A lost exact permutation would cost 2x and more;
/// what remains is that the export gives each link in its joint frame, where its first moments
/// have more non-zero components than in the D-H frame (the JS-10's fused functions read 36
/// parameters instead of 32): 6 % at most.
#[test]
fn urdf_defined_arms_generate_code_as_compact_as_dh() {
    for table in ["js10-dynamics/js10.toml", "robots/puma560-akb.toml"] {
        let dh = Robot::from_path(root(table)).unwrap().robot;
        let urdf = Robot::from_urdf_str(&codegen::model::to_urdf(&dh), None).unwrap().robot;
        let (a, b) = (generate(&dh, table).unwrap().report, generate(&urdf, table).unwrap().report);
        for function in [AKB_TOTAL, "dynamics", "all"] {
            let (ops_dh, ops_urdf) = (a.function(function).unwrap().operations, b.function(function).unwrap().operations);
            eprintln!("{table} {function}: D-H {ops_dh}, URDF {ops_urdf}");
            assert!(ops_urdf as f64 <= 1.06 * ops_dh as f64, "{table} {function}: {ops_urdf} operations from URDF, {ops_dh} from D-H");
        }
    }
}

/// Chains the symbolic expansion cannot afford (twisted frames, many joints) give up AKB within
/// its budget, say so in the report, and are built by the fused backend alone; an affordable one
/// keeps the AKB functions where they are shorter.
#[test]
fn long_and_twisted_chains_fall_back_to_the_fused_backend() {
    for (n, twisted) in [(6, true), (7, true), (12, false)] {
        let robot = Robot::from_toml_str(&common::chain_table(n, twisted)).unwrap().robot;
        let report = generate(&robot, "chain.toml").unwrap().report;
        assert!(report.akb.starts_with("not used: the symbolic expansion went over its budget"), "{n} joints: {}", report.akb);
        assert!(report.function(AKB_TOTAL).is_none());
        for f in &report.functions {
            assert_eq!(f.backend, Some(codegen::generate::catalogue::Backend::Fused), "{n} joints: {}", f.name);
        }
    }
    let robot = Robot::from_toml_str(&common::chain_table(6, false)).unwrap().robot;
    let report = generate(&robot, "chain.toml").unwrap().report;
    assert_eq!(report.akb, "derived");
    assert!(report.functions.iter().any(|f| f.backend == Some(codegen::generate::catalogue::Backend::Akb)));
}

/// Joint frames turned about their axes cost the fused `dynamics` less than twice the operations
/// of the same chain with aligned frames.
#[test]
fn twisted_frames_cost_less_than_twice_aligned() {
    for n in [6, 7, 12] {
        let ops = |twisted| {
            let robot = Robot::from_toml_str(&common::chain_table(n, twisted)).unwrap().robot;
            generate(&robot, "chain.toml").unwrap().report.function("dynamics").unwrap().operations
        };
        let (aligned, twisted) = (ops(false), ops(true));
        assert!(twisted <= 2 * aligned, "{n} joints: twisted {twisted} operations, aligned {aligned}");
    }
}
