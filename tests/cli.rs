//! The `js10` binary as a user drives it.

mod common;

use common::{js10, scratch, stderr};
use serde_json::Value;
use std::process::{Command, Output};

const Q: &str = "0.1,-0.4,0.7,0.2,-0.5,0.3";
const QD: &str = "0.3,-0.2,0.5,-0.1,0.4,-0.6";
const TAU: &str = "20,-35,12,1.5,-0.8,0.4";
const KEYS: [&str; 12] = ["A", "B", "C", "g", "b", "nonlinear_effects", "J", "position", "rotation", "jdot_qdot", "Ainv", "friction"];

fn json(o: &Output) -> Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

fn flatten(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Array(a) => a.iter().for_each(|x| flatten(x, out)),
        Value::Number(n) => out.push(n.as_f64().unwrap()),
        other => panic!("unexpected {other}"),
    }
}

#[test]
fn check_accepts_every_table() {
    let mut tables = vec!["js10-dynamics/js10.toml".to_string()];
    for e in std::fs::read_dir(format!("{}/robots", env!("CARGO_MANIFEST_DIR"))).unwrap() {
        tables.push(format!("robots/{}", e.unwrap().file_name().to_string_lossy()));
    }
    for t in &tables {
        let o = js10(&["check", t]);
        assert!(o.status.success(), "{t}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("joints") && out.contains("total mass"), "{t}: {out}");
    }
    let out = String::from_utf8_lossy(&js10(&["check", "js10-dynamics/js10.toml"]).stdout).into_owned();
    assert!(out.contains("6 joints") && out.contains("standard D-H") && out.contains("warning: link 3"), "{out}");
}

#[test]
fn check_rejects_malformed_tables_naming_field_and_line() {
    let good = std::fs::read_to_string(format!("{}/robots/planar-2r.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let dir = std::env::temp_dir().join(format!("js10-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("mass = 1.5", "mass = -1.5", "mass"),
        ("mass = 1.5", "mas = 1.5", "mas"),
        ("convention = \"standard\"", "convention = \"distal\"", "distal"),
        ("a = 0.8", "a = nan", "`a`"),
        ("inertia = { xx = 0.01, yy = 0.08, zz = 0.08 }", "inertia = { xx = 0.01, yy = 0.08, zz = 0.2 }", "inertia"),
    ];
    for (from, to, field) in cases {
        let text = good.replacen(from, to, 1);
        assert_ne!(text, good, "{from}");
        let line = text.lines().position(|l| l.contains(to)).unwrap() + 1;
        let path = dir.join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let o = js10(&["check", path.to_str().unwrap()]);
        assert!(!o.status.success(), "{to} was accepted");
        let err = stderr(&o);
        assert!(err.contains(field) && err.contains(&format!("line {line}")), "{to}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn eval_prints_exactly_the_documented_keys() {
    let v = json(&js10(&["eval", "--table", "js10-dynamics/js10.toml", "--q", Q, "--qd", QD, "--json"]));
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    let mut expected = KEYS.to_vec();
    expected.sort();
    assert_eq!(keys, expected);
    let shape = |k: &str| (v[k].as_array().unwrap().len(), v[k][0].as_array().map_or(0, |r| r.len()));
    assert_eq!(shape("A"), (6, 6));
    assert_eq!(shape("Ainv"), (6, 6));
    assert_eq!(shape("B"), (6, 15));
    assert_eq!(shape("J"), (6, 6));
    assert_eq!(shape("rotation"), (3, 3));
    assert_eq!(shape("jdot_qdot"), (6, 0));
}

/// Without `--json` the same values come as text: every key, then its numbers.
#[test]
fn eval_without_json_prints_the_values_as_text() {
    let args = ["eval", "--table", "js10-dynamics/js10.toml", "--q", Q, "--qd", QD];
    let text = String::from_utf8(js10(&args).stdout).unwrap();
    let v = json(&js10(&[&args[..], &["--json"]].concat()));
    for key in KEYS {
        let block: Vec<f64> = text
            .split_once(&format!("{key}:"))
            .unwrap_or_else(|| panic!("no `{key}:` in\n{text}"))
            .1
            .lines()
            .take_while(|l| !l.contains(':') || l.trim().starts_with(|c: char| c == '-' || c.is_ascii_digit()))
            .flat_map(|l| l.split_whitespace().filter_map(|w| w.parse::<f64>().ok()).collect::<Vec<_>>())
            .collect();
        let mut expected = Vec::new();
        flatten(&v[key], &mut expected);
        assert_eq!(block.len(), expected.len(), "{key}: {block:?} vs {expected:?}");
        for (a, b) in block.iter().zip(&expected) {
            assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-300), "{key}: {a} vs {b}");
        }
    }
}

/// The generated code through the CLI agrees with the numeric reference through the CLI, A^-1,
/// the forward dynamics (`--tau`) and the inverse-dynamics derivatives (`--qdd`) included.
#[test]
fn eval_robot_matches_eval_table() {
    for (robot, table, q, qd, tau) in [
        ("js10", "js10-dynamics/js10.toml", Q, QD, TAU),
        ("puma560-akb", "robots/puma560-akb.toml", Q, QD, TAU),
        ("scara", "robots/scara.toml", "0.3,-0.5,0.12,1.0", "0.2,0.4,-0.1,0.8", "5,-3,40,0.2"),
    ] {
        // The torques' numbers double as accelerations for the derivatives.
        let generated = json(&js10(&["eval", "--robot", robot, "--q", q, "--qd", qd, "--tau", tau, "--qdd", tau, "--json"]));
        let numeric = json(&js10(&["eval", "--table", table, "--q", q, "--qd", qd, "--tau", tau, "--qdd", tau, "--json"]));
        for k in KEYS.iter().chain(&["qdd", "dtau_dq", "dtau_dqd", "dqdd_dq", "dqdd_dqd"]) {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            flatten(&generated[k], &mut a);
            flatten(&numeric[k], &mut b);
            assert!(!a.is_empty() && a.len() == b.len(), "{robot} {k}: {} vs {} numbers", a.len(), b.len());
            let tolerance = if k.starts_with("dtau") || k.starts_with("dqdd") { 1e-10 } else { 1e-12 };
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= tolerance * y.abs().max(1.0), "{robot} {k}: {x} vs {y}");
            }
        }
    }
}

/// `friction` is `fv qd + fc sign(qd)` of the table's joints (0 at rest), from a table and from
/// its URDF export alike.
#[test]
fn eval_prints_the_friction_torques() {
    let dir = scratch("eval-friction");
    let text = std::fs::read_to_string("robots/planar-2r.toml").unwrap().replacen(
        "d = 0.0\n",
        "d = 0.0\nfriction = { viscous = 0.5, coulomb = 2.0 }\n",
        1,
    );
    let table = dir.join("planar.toml");
    std::fs::write(&table, text).unwrap();
    let v = json(&js10(&["eval", "--table", table.to_str().unwrap(), "--q", "0.3,0.4", "--qd", "-2,0.5", "--json"]));
    assert_eq!(v["friction"], serde_json::json!([-3.0, 0.0]));
    let urdf = dir.join("planar.urdf");
    let o = js10(&["export-urdf", table.to_str().unwrap(), "-o", urdf.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&js10(&["eval", "--table", urdf.to_str().unwrap(), "--q", "0.3,0.4", "--qd", "-2,0.5", "--json"]));
    assert_eq!(v["friction"], serde_json::json!([-3.0, 0.0]));
    let v = json(&js10(&["eval", "--table", urdf.to_str().unwrap(), "--q", "0.3,0.4", "--qd", "0,0.5", "--json"]));
    assert_eq!(v["friction"], serde_json::json!([0.0, 0.0]), "no friction at rest");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--tau` adds `qdd`, the generated forward dynamics: `A qdd + b + g = tau` with the printed A,
/// b and g; `Ainv` (always printed) inverts A; the text output carries the same numbers.
#[test]
fn eval_with_tau_prints_the_forward_dynamics() {
    use nalgebra::{DMatrix, DVector};
    let args = ["eval", "--robot", "js10", "--q", Q, "--qd", QD, "--tau", TAU];
    let v = json(&js10(&[&args[..], &["--json"]].concat()));
    let values = |k: &str| {
        let mut x = Vec::new();
        flatten(&v[k], &mut x);
        x
    };
    let (a, a_inv) = (DMatrix::from_row_slice(6, 6, &values("A")), DMatrix::from_row_slice(6, 6, &values("Ainv")));
    assert!((&a * a_inv - DMatrix::<f64>::identity(6, 6)).amax() < 1e-12);
    let (qdd, b, g) = (DVector::from_vec(values("qdd")), DVector::from_vec(values("b")), DVector::from_vec(values("g")));
    let tau = DVector::from_vec(TAU.split(',').map(|t| t.parse().unwrap()).collect());
    assert!((a * qdd + b + g - tau).amax() < 1e-10);
    let text = String::from_utf8(js10(&args).stdout).unwrap();
    let line = text.lines().find_map(|l| l.strip_prefix("qdd:")).unwrap_or_else(|| panic!("no `qdd:` in\n{text}"));
    let printed: Vec<f64> = line.split_whitespace().map(|w| w.parse().unwrap()).collect();
    for (p, x) in printed.iter().zip(values("qdd")) {
        assert!((p - x).abs() <= 1e-6 * x.abs(), "{p} vs {x}");
    }
    assert!(text.contains("Ainv:"), "{text}");
    // Without --tau there is no qdd; a bad torque is named.
    assert!(json(&js10(&["eval", "--robot", "js10", "--q", Q, "--qd", QD, "--json"])).get("qdd").is_none());
    let o = js10(&["eval", "--robot", "js10", "--q", Q, "--qd", QD, "--tau", "1,2,x,4,5,6"]);
    assert!(!o.status.success() && stderr(&o).contains("--tau: element 3"), "{}", stderr(&o));
}

#[test]
fn eval_reports_bad_input() {
    let o = js10(&["eval", "--robot", "nope", "--q", Q, "--qd", QD]);
    assert!(!o.status.success() && stderr(&o).contains("puma560-akb"), "{}", stderr(&o));
    let o = js10(&["eval", "--robot", "js10", "--q", "0.1,0.2", "--qd", QD]);
    assert!(!o.status.success() && stderr(&o).contains("6 joints"), "{}", stderr(&o));
    let o = js10(&["eval", "--robot", "js10", "--q", "0.1,0.2,nan,0,0,0", "--qd", QD]);
    assert!(!o.status.success() && stderr(&o).contains("element 3"), "{}", stderr(&o));
}

#[test]
fn generate_writes_code_and_report_to_files_not_stdout() {
    let dir = std::env::temp_dir().join(format!("js10-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, report) = (dir.join("puma.rs"), dir.join("puma.json"));
    let o = js10(&["generate", "robots/puma560-akb.toml", "-o", code.to_str().unwrap(), "--report", report.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&code).unwrap();
    assert!(text.contains("pub fn mass_matrix(") && text.contains("pub const DOF: usize = 6;"));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("pub fn"), "generated code leaked to stdout");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(r["constants"].as_array().unwrap().len() > 10 && r["derivation_seconds"].as_f64().unwrap() > 0.0);
    assert!(!text.contains("unsafe"), "without --cpu-dispatch the module has no unsafe code");
    // --cpu-dispatch: the long functions dispatch, the short ones (A: 184 operations) do not.
    let o = js10(&["generate", "robots/puma560-akb.toml", "-o", code.to_str().unwrap(), "--cpu-dispatch"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&code).unwrap();
    assert!(text.contains("pub mod portable") && text.contains("unsafe { avx512::mass_matrix_inverse(k, q) }"));
    assert!(text.contains("unsafe { lanes::rnea_derivatives(k, q, qd, qdd) }"), "the derivatives are computed by lanes");
    assert!(!text.contains("avx512::mass_matrix("), "the short A is not dispatched");
    std::fs::remove_dir_all(&dir).ok();
}

/// `eval --robot` adds the 6-D task's Lambda, mu, p and status; Lambda inverts J A^-1 J^T built
/// from the printed A and J; at the JS-10's wrist singularity they are null and status says why.
#[test]
fn eval_robot_prints_operational_space() {
    use nalgebra::DMatrix;
    let v = json(&js10(&["eval", "--robot", "js10", "--q", Q, "--qd", QD, "--json"]));
    assert!(v["status"].as_str().unwrap().starts_with("regular"), "{}", v["status"]);
    let matrix = |k: &str, r: usize, c: usize| {
        let mut x = Vec::new();
        flatten(&v[k], &mut x);
        assert_eq!(x.len(), r * c, "{k}");
        DMatrix::from_row_slice(r, c, &x)
    };
    let (a, j, lambda) = (matrix("A", 6, 6), matrix("J", 6, 6), matrix("Lambda", 6, 6));
    let product = &lambda * (&j * a.try_inverse().unwrap() * j.transpose());
    assert!((product - DMatrix::<f64>::identity(6, 6)).amax() < 1e-9);
    assert_eq!((matrix("mu", 6, 1).len(), matrix("p", 6, 1).len()), (6, 6));

    let o = js10(&["eval", "--robot", "js10", "--q", "0,0,0,0,0,0", "--qd", QD, "--json"]);
    let v = json(&o);
    for k in ["Lambda", "mu", "p"] {
        assert!(v[k].is_null(), "{k} at q = 0: {}", v[k]);
    }
    let status = v["status"].as_str().unwrap();
    assert!(status.starts_with("singular") || status.starts_with("ill-conditioned"), "{status}");
    // A 2-joint arm has no 6-D task at any state.
    let v = json(&js10(&["eval", "--robot", "planar-2r", "--q", "0.3,0.4", "--qd", "0,0", "--json"]));
    assert!(v["Lambda"].is_null() && !v["status"].as_str().unwrap().starts_with("regular"), "{}", v["status"]);
}

/// A fresh, empty directory for one test.
/// A PNG of at least `height` pixels and the CLI's width.
fn assert_png(path: &std::path::Path, height: u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let (w, h) = (u32::from_be_bytes(bytes[16..20].try_into().unwrap()), u32::from_be_bytes(bytes[20..24].try_into().unwrap()));
    assert!(w == 1200 && h >= height, "{}: {w} x {h}", path.display());
}

/// `js10` with no arguments is the main job: every scenario, its report, CSVs, plots, a summary
/// and the results page, into `results/` of the working directory.
#[test]
fn no_arguments_runs_every_scenario() {
    let dir = scratch("main");
    let o = Command::new(env!("CARGO_BIN_EXE_js10")).current_dir(&dir).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for needle in ["section 4.1", "Table 4", "3.2886e-4", "section 4.2", "impact detected", "steady-state force error"] {
        assert!(out.contains(needle), "`{needle}` missing from:\n{out}");
    }
    let results = dir.join("results");
    for png in ["motion.png", "robustness.png", "force.png"] {
        assert_png(&results.join(png), 380);
    }
    assert_png(&results.join("robustness-table.png"), 500);
    // The results page (its content: tests/view.rs; in a browser: tests/browser).
    assert!(std::fs::read_to_string(results.join("index.html")).unwrap().contains(r#""name":"force""#));
    let motion = std::fs::read_to_string(results.join("motion.csv")).unwrap();
    assert!(motion.starts_with("t,x_d,y_d,z_d,x,y,z,") && motion.lines().count() == 3251);
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(results.join("summary.json")).unwrap()).unwrap();
    assert!(summary["motion"]["max_error_m"].as_f64().unwrap() <= 1e-3);
    assert_eq!(summary["robustness"].as_array().unwrap().len(), 4);
    assert!(summary["force"]["steady_state_error_n"].as_f64().unwrap().abs() < 0.25);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--realtime` paces the loop to the wall clock and reports step-time percentiles and misses.
#[test]
fn simulate_realtime_reports_step_times() {
    let dir = scratch("realtime");
    let started = std::time::Instant::now();
    let o = js10(&["simulate", "motion", "--realtime", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    // 3.25 s of simulated time cannot take less wall-clock time when paced.
    assert!(started.elapsed().as_secs_f64() >= 3.2, "{:?}", started.elapsed());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("p99") && out.contains("deadline misses"), "{out}");
    assert!(dir.join("motion.csv").exists() && !dir.join("force.csv").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_rejects_unknown_scenarios_and_unwritable_outputs() {
    let o = js10(&["simulate", "walk"]);
    assert!(!o.status.success() && stderr(&o).contains("motion"), "{}", stderr(&o));
    let dir = scratch("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let o = js10(&["simulate", "force", "--out", file.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("a-file"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// `check` and `generate` take URDF; `export-urdf` writes one that `check` reads back.
#[test]
fn urdf_in_and_out_on_the_command_line() {
    let o = js10(&["check", "robots/ur5.urdf"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("ur5: 6 joints") && out.contains("joint frames"), "{out}");

    let dir = scratch("urdf");
    let urdf = dir.join("js10.urdf");
    let o = js10(&["export-urdf", "js10-dynamics/js10.toml", "-o", urdf.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&urdf).unwrap();
    assert!(text.contains("<robot name=\"JS-10\">") && text.contains("<joint name=\"joint6\" type=\"continuous\">"), "{text}");
    let o = js10(&["check", urdf.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same dynamics from the table and from its URDF, through `eval`.
    let (a, b) = (
        json(&js10(&["eval", "--table", "js10-dynamics/js10.toml", "--q", Q, "--qd", QD, "--json"])),
        json(&js10(&["eval", "--table", urdf.to_str().unwrap(), "--q", Q, "--qd", QD, "--json"])),
    );
    for key in ["A", "b", "g", "position", "rotation"] {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        flatten(&a[key], &mut x);
        flatten(&b[key], &mut y);
        let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert!(x.iter().zip(&y).all(|(p, q)| (p - q).abs() <= 1e-12 * scale), "{key}: {x:?} vs {y:?}");
    }
    let code = dir.join("ur5.rs");
    let o = js10(&["generate", "robots/ur5.urdf", "-o", code.to_str().unwrap()]);
    assert!(o.status.success() && std::fs::read_to_string(&code).unwrap().contains("pub fn all("), "{}", stderr(&o));
    // A broken URDF: the element is named, the exit code is non-zero.
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, text.replace("<joint name=\"joint3\" type=\"continuous\">", "<joint name=\"joint3\" type=\"floating\">")).unwrap();
    let o = js10(&["check", bad.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("joint \"joint3\" is floating"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// `inertia` prints a mesh's mass properties as TOML; a bad mesh is an error naming the file.
#[test]
fn inertia_from_a_mesh() {
    let dir = scratch("inertia");
    // A unit cube as OBJ (8 vertices, 12 triangles, outward).
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n\
               f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
    let cube = dir.join("cube.obj");
    std::fs::write(&cube, obj).unwrap();
    let o = js10(&["inertia", cube.to_str().unwrap(), "--density", "1000", "--scale", "0.1", "--origin", "-0.05,-0.05,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    // The TOML block is a table's link: paste it under a joint and load it.
    let block: String = out.lines().filter(|l| !l.starts_with('#')).map(|l| format!("{l}\n")).collect();
    let table = format!(
        "name = \"cube\"\nconvention = \"standard\"\nangle_unit = \"deg\"\n[[joints]]\nkind = \"revolute\"\nalpha = 0\na = 0.1\n{block}"
    );
    let link = codegen::model::Robot::from_toml_str(&table).unwrap_or_else(|e| panic!("{e}\n{table}")).robot.links[0];
    // A 0.1 m cube of water: 1 kg, I = m a^2 / 6 = 1/600 about its centre, which --origin puts
    // on the z axis at 0.05 m.
    assert!((link.mass - 1.0).abs() < 1e-12, "{out}");
    assert!((link.com - nalgebra::Vector3::new(0.0, 0.0, 0.05)).norm() < 1e-12, "{out}");
    assert!((link.inertia - nalgebra::Matrix3::identity() / 600.0).norm() < 1e-12, "{out}");
    // Rounding noise is printed as 0.
    assert!(out.contains("com = [0.0, 0.0, "), "{out}");
    // An open mesh.
    std::fs::write(&cube, obj.replace("f 2 8 6\n", "")).unwrap();
    let o = js10(&["inertia", cube.to_str().unwrap(), "--mass", "1"]);
    assert!(!o.status.success() && stderr(&o).contains("cube.obj") && stderr(&o).contains("not closed"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// A serial chain of `n` revolute joints as URDF.
fn urdf_chain(n: usize) -> String {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let mut out = String::from("<robot name=\"chain\"><link name=\"l0\"/>\n");
    for i in 1..=n {
        out += &format!(
            "<link name=\"l{i}\">{inertial}</link><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>\n",
            i - 1
        );
    }
    out + "</robot>\n"
}

#[test]
fn check_refuses_hostile_and_oversized_urdf_with_exit_code_1() {
    let dir = scratch("limits");
    let deep = dir.join("deep.urdf");
    std::fs::write(&deep, format!("<robot name=\"deep\">{}{}</robot>", "<a>".repeat(20_000), "</a>".repeat(20_000))).unwrap();
    let o = js10(&["check", deep.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("deep.urdf") && err.contains("element nesting depth is 20001, over the limit of 64"), "{err}");
    assert!(!err.contains("panicked") && !err.contains("overflow"), "{err}");

    let laughs = dir.join("laughs.urdf");
    std::fs::write(&laughs, "<?xml version=\"1.0\"?>\n<!DOCTYPE r [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">]>\n<robot name=\"&b;\"/>\n").unwrap();
    let o = js10(&["check", laughs.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("DTD declarations (<!DOCTYPE, <!ENTITY) are not allowed"), "{}", stderr(&o));

    let many = dir.join("many.urdf");
    std::fs::write(&many, urdf_chain(5000)).unwrap();
    for args in [vec!["check"], vec!["generate", "-o", "unused.rs"], vec!["eval", "--q", "0", "--qd", "0", "--table"]] {
        let o = js10(&[args.as_slice(), &[many.to_str().unwrap()]].concat());
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let err = stderr(&o);
        assert!(err.contains("5000 joints") && err.contains("at most 12"), "{args:?}: {err}");
    }
    assert!(!std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("unused.rs").exists());
}

#[test]
fn check_strict_turns_warnings_into_errors() {
    let o = js10(&["check", "robots/ur5.urdf"]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("warning:"), "{}", stderr(&o));
    let o = js10(&["check", "--strict", "robots/ur5.urdf"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("errors in strict mode"), "{}", stderr(&o));
    assert!(js10(&["check", "--strict", "robots/planar-2r.toml"]).status.success());
}

/// A robustness sweep beyond Table 4: its cases in the report, in order; bad ranges refused.
#[test]
fn robustness_sweeps_take_a_range_of_model_errors() {
    let dir = scratch("sweep");
    let out = js10(&["simulate", "robustness", "--errors", "-40:20:30", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = report.lines().filter(|l| l.trim_start().starts_with(['-', '+']) && l.contains('|')).collect();
    assert_eq!(rows.iter().map(|l| l.split('|').next().unwrap().trim()).collect::<Vec<_>>(), ["-40", "-10", "+20"], "{report}");
    for path in ["robustness-40.csv", "robustness-10.csv", "robustness+20.csv", "index.html"] {
        assert!(dir.join(path).exists(), "{path}");
    }
    for (spec, message) in [("5:0:1", "START <= STOP"), ("-120:0:10", "above -100 %"), ("1:2", "START:STOP:STEP"), ("x", "not a number")] {
        let out = js10(&["simulate", "robustness", "--errors", spec, "--out", dir.to_str().unwrap()]);
        assert!(!out.status.success() && stderr(&out).contains(message), "{spec}: {}", stderr(&out));
    }
}

/// The plant on the generated forward dynamics: the same section 4.1 numbers, and it says which.
#[test]
fn simulate_runs_on_the_generated_plant_when_asked() {
    let (a, b) = (scratch("plant-numeric"), scratch("plant-generated"));
    let numeric = js10(&["simulate", "motion", "--out", a.to_str().unwrap()]);
    let generated = js10(&["simulate", "motion", "--plant", "generated", "--out", b.to_str().unwrap()]);
    assert!(numeric.status.success() && generated.status.success(), "{}", stderr(&generated));
    let max_error = |o: &Output| {
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        let line = text.lines().find(|l| l.contains("position error: max")).unwrap_or_else(|| panic!("{text}")).to_string();
        line.split_whitespace().nth(3).unwrap().parse::<f64>().unwrap()
    };
    assert!((max_error(&numeric) - max_error(&generated)).abs() < 1e-9);
    assert!(String::from_utf8_lossy(&generated.stdout).contains("the generated forward dynamics as the plant"));
    let bad = js10(&["simulate", "motion", "--plant", "fast"]);
    assert!(!bad.status.success() && stderr(&bad).contains("generated"), "{}", stderr(&bad));
}

/// `generate --prune` writes a pruned module and the bounds; `simulate motion --prune` reports the
/// pruned run beside the exact one; a tolerance outside [0, 1) is refused before any work.
#[test]
fn prune_on_the_command_line() {
    let dir = scratch("prune");
    let (code, report) = (dir.join("puma.rs"), dir.join("puma.json"));
    let o = js10(&[
        "generate",
        "robots/puma560-akb.toml",
        "-o",
        code.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--prune",
        "0.01",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&code).unwrap().contains("Pruned at 1 %:"));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["pruning"]["tolerance"], 0.01);
    assert!(r["pruning"]["functions"].as_array().unwrap().iter().all(|f| f["max_error_bound"].as_f64().is_some()));
    assert!(stderr(&o).contains("certified worst-case |error|"), "{}", stderr(&o));
    for bad in ["--prune=1", "--prune=-0.1", "--prune=NaN"] {
        let o = js10(&["generate", "robots/puma560-akb.toml", "-o", code.to_str().unwrap(), bad]);
        assert!(!o.status.success() && stderr(&o).contains("[0, 1)"), "{bad}: {}", stderr(&o));
    }
    let sim = js10(&["simulate", "motion", "--prune", "0.01", "--out", dir.to_str().unwrap()]);
    assert!(sim.status.success(), "{}", stderr(&sim));
    let text = String::from_utf8_lossy(&sim.stdout);
    assert!(text.contains("pruned at 1 %") && text.contains("(exact model"), "{text}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let (pruned, exact) = (summary["motion_pruned"]["max_error_m"].as_f64().unwrap(), summary["motion"]["max_error_m"].as_f64().unwrap());
    assert!(pruned <= 1e-3 && exact <= 1e-3, "{pruned} {exact}");
    assert!(dir.join("motion-pruned.csv").exists());
    let bad = js10(&["simulate", "motion", "--prune", "2"]);
    assert!(!bad.status.success() && stderr(&bad).contains("prune tolerance 2"), "{}", stderr(&bad));
    let force = js10(&["simulate", "force", "--prune", "0.01"]);
    assert!(!force.status.success() && stderr(&force).contains("motion scenario"), "{}", stderr(&force));
}
