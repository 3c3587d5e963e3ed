//! Identification end to end: the scenario reaches its targets, and `js10 excite` / `js10
//! identify` work from the command line on a noisy log, with clear errors for bad logs.

mod common;

use codegen::model::Robot;
use common::{js10, scratch, stderr};
use js10_sim::scenario::RunOptions;
use js10_sim::scenario::identification::{self, IdentificationScenario};
use serde_json::Value;
use std::path::Path;

/// The targets: with 1 % torque noise, the identified model predicts the validation
/// torques within 2 % RMS (the table's model is far off), and section 4.1 with it is within
/// 10 % of the run with the exact model.
#[test]
fn the_identification_scenario_reaches_its_targets() {
    let run = identification::run(&IdentificationScenario::default(), &RunOptions::default()).unwrap();
    let v = &run.validation;
    assert!(v.identified_relative_error <= 0.02, "validation error {:.3} %", v.identified_relative_error * 100.0);
    assert!(v.table_relative_error > 5.0 * v.identified_relative_error, "the table's model should be far worse: {v:?}");
    let (exact, identified) = (run.exact.max_error, run.identified_motion.max_error);
    assert!((identified - exact).abs() <= 0.1 * exact, "section 4.1: identified {identified:e} m vs exact {exact:e} m");
    assert!(run.table_motion.max_error > identified, "the table's model should track worse than the identified one");
    // The identified robot can exist: its table loads and validates.
    let table = codegen::model::to_table(&run.identification.robot);
    Robot::from_toml_str(&table).unwrap_or_else(|e| panic!("the identified table does not load: {e}\n{table}"));
}

/// The scenario's noisy log, written by `js10 simulate identification`.
fn scenario_log(dir: &Path) -> std::path::PathBuf {
    let o = js10(&["simulate", "identification", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    dir.join("identification-log.csv")
}

#[test]
fn identify_writes_a_table_and_a_report_from_a_log() {
    let dir = scratch("identify-cli");
    let log = scenario_log(&dir);
    let (table, report) = (dir.join("identified.toml"), dir.join("report.json"));
    let args = ["identify", "--robot", "js10", "--log", log.to_str().unwrap(), "--consistent", "-o", table.to_str().unwrap()];
    let o = js10(&[&args[..], &["--report", report.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("condition number"));
    let check = js10(&["check", table.to_str().unwrap()]);
    assert!(check.status.success(), "the identified table must pass check: {}", stderr(&check));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let parameters = r["base_parameters"].as_array().unwrap();
    assert_eq!(parameters.len(), js10_dynamics::BASE);
    assert!(parameters.iter().all(|p| p["std_dev"].as_f64().is_some() && p["formula"].as_str().is_some_and(|f| !f.is_empty())));
    assert!(r["condition_number"].as_f64().unwrap() > 1.0 && r["residual_rms"].as_array().unwrap().len() == 6);
    // The identified table's friction is there and drives `eval`.
    let robot = Robot::from_path(&table).unwrap().robot;
    assert!(robot.joints.iter().all(|j| j.friction.viscous > 0.0), "{:?}", robot.joints.iter().map(|j| j.friction).collect::<Vec<_>>());
    // Without --consistent the noisy least-squares estimate has no realizable table: said so.
    let o = js10(&args[..args.len() - 3].iter().chain(&["-o", table.to_str().unwrap()]).copied().collect::<Vec<_>>());
    assert!(!o.status.success() && stderr(&o).contains("--consistent"), "{}", stderr(&o));
}

#[test]
fn excite_writes_a_trajectory_within_the_limits() {
    let dir = scratch("excite-cli");
    let out = dir.join("traj.csv");
    let o = js10(&[
        "excite",
        "--robot",
        "puma560-akb",
        "--duration",
        "5",
        "--harmonics",
        "3",
        "--velocity",
        "0.8",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let condition: f64 = stdout.trim().strip_prefix("condition number: ").unwrap().parse().unwrap();
    assert!(condition.is_finite() && condition >= 1.0, "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let qd1 = header.iter().position(|c| *c == "qd1").unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).filter(|l| !l.starts_with('#')).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 5000);
    assert!(rows.iter().all(|r| r[qd1..qd1 + 6].iter().all(|v| v.abs() <= 0.8 + 1e-9)), "a velocity above the limit");
    // Bad options are errors naming them.
    let o = js10(&["excite", "--robot", "js10", "--duration", "0", "-o", out.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).to_lowercase().contains("period"), "{}", stderr(&o));
}

/// Bad logs are errors naming the row or column, or the parameters the motion does not excite.
#[test]
fn identify_refuses_bad_logs_clearly() {
    let dir = scratch("identify-bad");
    let good = std::fs::read_to_string(scenario_log(&dir)).unwrap();
    let identify = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let o = js10(&["identify", "--robot", "js10", "--log", path.to_str().unwrap(), "-o", dir.join("out.toml").to_str().unwrap()]);
        assert!(!o.status.success(), "{name}: accepted");
        stderr(&o)
    };
    let lines: Vec<&str> = good.lines().collect();
    let data = |k: usize| lines.iter().enumerate().filter(|(_, l)| !l.starts_with('#')).nth(k).unwrap().0;
    // A NaN in row 100's q3.
    let mut nan: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let row = data(100);
    let mut cells: Vec<String> = nan[row].split(',').map(str::to_string).collect();
    cells[3] = "NaN".into();
    nan[row] = cells.join(",");
    let e = identify("nan.csv", &nan.join("\n"));
    assert!(e.contains("q3") && e.contains(&format!("{}", row + 1)), "{e}");
    // A missing torque column.
    let without: String = lines.iter().map(|l| l.rsplit_once(',').map_or(*l, |(a, _)| a).to_string() + "\n").collect();
    let e = identify("missing.csv", &without);
    assert!(e.contains("tau6"), "{e}");
    // Time going backwards.
    let mut back: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    back.swap(data(50), data(51));
    let e = identify("backwards.csv", &back.join("\n"));
    assert!(e.to_lowercase().contains("time") || e.contains(" t "), "{e}");
    // Too few rows.
    let e = identify("short.csv", &lines[..5].join("\n"));
    assert!(e.to_lowercase().contains("rows") || e.to_lowercase().contains("samples"), "{e}");
    // Only joint 1 moves: most parameters are not excited, and they are named.
    let still: String = lines
        .iter()
        .enumerate()
        .map(|(k, l)| {
            if k == 0 || l.starts_with('#') {
                return l.to_string() + "\n";
            }
            let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
            for c in cells.iter_mut().take(7).skip(2) {
                *c = "0.5".into();
            }
            cells.join(",") + "\n"
        })
        .collect();
    let e = identify("still.csv", &still);
    assert!(e.contains("izz2r") || e.contains("excite"), "{e}");
}
