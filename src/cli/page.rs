//! The results page's content for `js10 simulate` and `js10 view`: each scenario's replay, its
//! numbers beside the paper's, and the plots the run wrote.

use js10_sim::report::{Comparison, ComparisonRow, Page, Replay};
use js10_sim::scenario::force::ForceRun;
use js10_sim::scenario::motion::MotionRun;
use js10_sim::scenario::robustness::{Robustness, paper_error};
use js10_sim::scenario::{ScenarioError, js10_table};
use std::path::Path;

/// The page's file name in an output folder.
pub const FILE: &str = "index.html";

pub fn row(quantity: &str, value: String, paper: &str) -> ComparisonRow {
    ComparisonRow { quantity: quantity.into(), value, paper: paper.into() }
}

fn replay(name: &str, title: &str, log: &js10_sim::Log) -> Result<Replay, String> {
    let table = js10_table().map_err(|e: ScenarioError| e.to_string())?;
    Replay::from_log(name, title, log, &table).map_err(|e| format!("{name} replay: {e}"))
}

/// Section 4.1's replay and numbers (the paper gives the path and gains, no error for e = 0).
pub fn add_motion(page: &mut Page, run: &MotionRun) -> Result<(), String> {
    page.add_replay(replay("motion", "Motion, section 4.1", &run.log)?);
    let peaks = run.peak_torque.map(|t| format!("{t:.2}")).join(", ");
    page.add_comparison(Comparison {
        title: "Motion, section 4.1: line, then circle r = 0.2 m; Kp = 5e4, Kv = 1e3".into(),
        rows: vec![
            row("max position error", format!("{:.3e} m", run.max_error), ""),
            row("RMS position error", format!("{:.3e} m", run.rms_error), ""),
            row("max orientation error", format!("{:.2e} rad", run.max_orientation_error), ""),
            row("peak joint torques", format!("{peaks} N m"), ""),
            row("saturated / fault cycles", format!("{} / {}", run.saturated_cycles, run.fault_cycles), ""),
        ],
        note: format!("{}", run.timing),
    });
    Ok(())
}

/// Table 4: the maximum position error per model error, beside the paper's.
pub fn add_robustness(page: &mut Page, table: &Robustness) {
    let rows = table
        .runs
        .iter()
        .map(|run| {
            let paper = paper_error(run.scenario.mismatch);
            let quantity = format!("max error, model off by {:+.0} %", run.scenario.mismatch * 100.0);
            row(&quantity, format!("{:.4e} m", run.max_error), &paper.map_or(String::new(), |p| format!("{p:.4e} m")))
        })
        .collect();
    page.add_comparison(Comparison {
        title: "Robustness, Table 4: the controller's A, mu, p scaled by (1 + e)".into(),
        rows,
        note: "The trend is the paper's; the paper does not give its control rate, integrator or home, so the absolute \
               numbers are not expected to match."
            .into(),
    });
}

/// Section 4.2's replay (with the wall and the contact force) and numbers; the paper's one
/// number is the limit the force must stay under.
pub fn add_force(page: &mut Page, run: &ForceRun) -> Result<(), String> {
    page.add_replay(replay("force", "Force, section 4.2", &run.log)?.with_wall((&run.wall).into()));
    let s = &run.scenario;
    let seconds = |v: Option<f64>| v.map_or("never".to_string(), |v| format!("{v:.3} s"));
    page.add_comparison(Comparison {
        title: format!("Force, section 4.2: unknown wall, {:.0} N/mm; setpoint {} N", s.wall_stiffness * 1e-3, s.force_setpoint),
        rows: vec![
            row("impact detected at", seconds(run.impact.map(|i| i.time)), ""),
            row("wall normal estimated within", format!("{:.2} deg", run.normal_error.to_degrees()), ""),
            row("peak impact force", format!("{:.3} N", run.peak_force), ""),
            row("max force after the transient", format!("{:.3} N", run.max_force_after_transient), &format!("below {} N", s.force_limit)),
            row("settles within 5 % in", seconds(run.settle_time), ""),
            row("steady-state force error", format!("{:+.4} N", run.steady_state_error), ""),
            row("steady-state penetration", format!("{:.3e} m", run.steady_state_penetration), ""),
            row("drift along the wall", format!("{:.3e} m", run.tangential_drift), ""),
        ],
        note: format!("{}", run.timing),
    });
    Ok(())
}

/// Embeds a PNG the run wrote into `out`.
pub fn add_plot(page: &mut Page, out: &Path, file: &str, title: &str) -> Result<(), String> {
    let path = out.join(file);
    let png = std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    page.add_plot(title, file, &png);
    Ok(())
}
