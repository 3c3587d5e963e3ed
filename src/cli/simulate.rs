//! `js10 simulate SCENARIO`: the paper's experiments in closed loop, with CSV logs, PNG plots,
//! a report and the results page (`index.html`). Without arguments, `js10` runs them all into
//! `results/`.

use super::page;
use clap::{Args, ValueEnum};
use js10_sim::Log;
use js10_sim::plot::{BarChart, Chart, Reference, Series, write_bar_png, write_png};
use js10_sim::report::Page;
use js10_sim::scenario::force::{self, ForceRun, ForceScenario};
use js10_sim::scenario::motion::{self, MotionRun, MotionScenario};
use js10_sim::scenario::robustness::{self, MISMATCHES, Robustness, paper_error};
use js10_sim::scenario::{HOME_DEG, PlantDynamics, RunOptions, Timing};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Scenario {
    /// Section 4.1: line and circle, Kp = 5e4, Kv = 1e3.
    Motion,
    /// Table 4: the motion run with the controller's model off by 0, -10, -20, -30 %.
    Robustness,
    /// Section 4.2: approach an unknown wall, detect the impact, regulate the contact force.
    Force,
    /// The identification loop: excite a JS-10 that differs from its table, identify it from
    /// noisy torques, validate, and run section 4.1 with the identified model.
    Identification,
    /// All four.
    All,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// Which experiment.
    #[arg(value_enum)]
    scenario: Scenario,
    /// Where the CSV logs, PNG plots, summary.json and index.html go (created if missing).
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Pace the loop to the wall clock at the control rate (1 kHz) and report step-time
    /// percentiles and deadline misses.
    #[arg(long)]
    realtime: bool,
    /// The robustness sweep's model errors in percent: `START:STOP:STEP` (e.g. -50:50:5) or a
    /// comma-separated list; Table 4's 0, -10, -20, -30 by default. The cases run in parallel.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_errors)]
    errors: Option<ModelErrors>,
    /// The plant's forward dynamics: the numeric reference (independent of the controller's
    /// generated model), or the generated `forward_dynamics` (faster).
    #[arg(long, value_enum, default_value = "numeric")]
    plant: Plant,
    /// Also run the motion scenario with the controller's A, b and g pruned at this tolerance (a
    /// fraction in [0, 1), e.g. 0.01; docs/pruning.md) and report its position error beside the
    /// exact model's.
    #[arg(long, value_name = "TOLERANCE")]
    prune: Option<f64>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Plant {
    Numeric,
    Generated,
}

/// The robustness sweep's model errors, as fractions.
#[derive(Clone, Debug)]
pub struct ModelErrors(Vec<f64>);

/// Model errors in percent, as fractions: `START:STOP:STEP` or `A,B,C`.
fn parse_errors(spec: &str) -> Result<ModelErrors, String> {
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("`{s}` is not a number (percent)"));
    let percents = match spec.split(':').collect::<Vec<_>>()[..] {
        [start, stop, step] => {
            let (start, stop, step) = (number(start)?, number(stop)?, number(step)?);
            if step <= 0.0 || start > stop {
                return Err(format!("`{spec}`: write START:STOP:STEP with START <= STOP and STEP > 0, e.g. -50:50:5"));
            }
            let count = ((stop - start) / step + 1e-9).floor() as usize + 1;
            if count > MAX_CASES {
                return Err(format!("`{spec}` makes {count} cases; at most {MAX_CASES}: use a larger step"));
            }
            (0..count).map(|k| start + k as f64 * step).collect()
        }
        [_] => spec.split(',').map(number).collect::<Result<Vec<_>, _>>()?,
        _ => return Err(format!("`{spec}`: write START:STOP:STEP (e.g. -50:50:5) or a list (e.g. -10,-20)")),
    };
    match percents.iter().find(|&&p| p <= -100.0) {
        // A, mu and p scaled by 1 + e <= 0: no controller model is left.
        Some(p) => Err(format!("a model error of {p} % leaves the controller no model: every error must be above -100 %")),
        None => Ok(ModelErrors(percents.iter().map(|p| p / 100.0).collect())),
    }
}

/// The largest robustness sweep (each case is a 4.5 s closed-loop run).
const MAX_CASES: usize = 1000;

impl SimulateArgs {
    /// What `js10` with no arguments does.
    pub fn all() -> Self {
        SimulateArgs {
            scenario: Scenario::All,
            out: PathBuf::from("results"),
            realtime: false,
            errors: None,
            plant: Plant::Numeric,
            prune: None,
        }
    }
}

const WIDTH: u32 = 1200;
const PANEL: u32 = 380;

pub fn run(args: &SimulateArgs) -> Result<(), String> {
    if let Some(tolerance) = args.prune {
        codegen::generate::prune::check_tolerance(tolerance).map_err(|e| e.to_string())?;
        if !matches!(args.scenario, Scenario::Motion | Scenario::All) {
            return Err("--prune applies to the motion scenario (`js10 simulate motion --prune 0.01`)".into());
        }
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let plant = match args.plant {
        Plant::Numeric => PlantDynamics::Numeric,
        Plant::Generated => PlantDynamics::Generated,
    };
    let options = RunOptions { realtime: args.realtime, plant, ..RunOptions::default() };
    let home = HOME_DEG.map(|d| format!("{d}")).join(", ");
    println!("JS-10, generated dynamics in the controller, {} as the plant; home q = ({home}) deg", plant_name(&options));
    println!("control {:.0} Hz, RK4 physics step {} ms\n", 1.0 / options.control_period, options.physics_step * 1e3);
    let mut summary = serde_json::Map::new();
    let mut page = Page::new("JS-10 operational-space control: the paper's experiments", &subtitle(&options));
    let (all, out) = (args.scenario == Scenario::All, &args.out);
    if all || args.scenario == Scenario::Motion {
        let run = motion::run(&MotionScenario::default(), &options).map_err(|e| e.to_string())?;
        report_motion(&run);
        write_motion(out, &run)?;
        summary.insert("motion".into(), motion_json(&run));
        page::add_motion(&mut page, &run)?;
        page::add_plot(&mut page, out, "motion.png", "Motion, section 4.1")?;
        if let Some(tolerance) = args.prune {
            summary.insert("motion_pruned".into(), pruned_motion(tolerance, &run, &options, out)?);
        }
    }
    if all || args.scenario == Scenario::Robustness {
        let mismatches = args.errors.as_ref().map_or_else(|| MISMATCHES.to_vec(), |e| e.0.clone());
        let table = robustness::sweep(&mismatches, &options).map_err(|e| e.to_string())?;
        println!("robustness (paper Table 4): maximum position error over the section 4.1 run\n{table}");
        write_robustness(out, &table)?;
        summary.insert("robustness".into(), Value::Array(table.runs.iter().map(motion_json).collect()));
        page::add_robustness(&mut page, &table);
        page::add_plot(&mut page, out, "robustness-table.png", "Robustness, Table 4: this toolkit beside the paper")?;
        page::add_plot(&mut page, out, "robustness.png", "Robustness, Table 4: position error over time")?;
    }
    if all || args.scenario == Scenario::Force {
        let run = force::run(&ForceScenario::default(), &options).map_err(|e| e.to_string())?;
        report_force(&run);
        write_force(out, &run)?;
        summary.insert("force".into(), force_json(&run));
        page::add_force(&mut page, &run)?;
        page::add_plot(&mut page, out, "force.png", "Force, section 4.2 (cf. Fig. 4)")?;
    }
    if all || args.scenario == Scenario::Identification {
        summary.insert("identification".into(), super::identification::run(out, &options, &mut page)?);
    }
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&Value::Object(summary)).map_err(|e| e.to_string())?;
    std::fs::write(&path, text + "\n").map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    page.write(&out.join(page::FILE))?;
    println!("wrote {}/: *.csv, *.png, summary.json, {} (open it in a browser)", out.display(), page::FILE);
    Ok(())
}

/// The motion run with the controller's model pruned at `tolerance`, reported beside `exact`; its
/// log goes to `motion-pruned.csv`.
fn pruned_motion(tolerance: f64, exact: &MotionRun, options: &RunOptions, out: &Path) -> Result<Value, String> {
    let model = js10::pruned::PrunedJs10::new(tolerance).map_err(|e| e.to_string())?;
    let (kept, total) = (model.model.term_count(), js10::pruned::PrunedJs10::new(0.0).map_err(|e| e.to_string())?.model.term_count());
    let bounds: Vec<f64> = model.pruning.quantities.iter().map(|q| q.iter().map(|e| e.error_bound).fold(0.0, f64::max)).collect();
    let run = motion::run_with(&MotionScenario::default(), model, options).map_err(|e| e.to_string())?;
    println!(
        "motion with the controller's A, b, g pruned at {} % ({kept} of {total} terms kept; certified element bounds over the full circle: \
         A {:.3e}, B {:.3e}, C {:.3e}, g {:.3e})",
        tolerance * 100.0,
        bounds[0],
        bounds[1],
        bounds[2],
        bounds[3]
    );
    println!(
        "  position error: max {:.4e} m (exact model {:.4e} m), RMS {:.4e} m (exact {:.4e} m)\n",
        run.max_error, exact.max_error, run.rms_error, exact.rms_error
    );
    csv(out, "motion-pruned.csv", &run.log)?;
    let mut value = motion_json(&run);
    if let Some(map) = value.as_object_mut() {
        map.insert("tolerance".into(), json!(tolerance));
        map.insert("terms_kept".into(), json!(kept));
        map.insert("terms".into(), json!(total));
        map.insert("exact_max_error_m".into(), json!(exact.max_error));
        map.insert(
            "max_element_bounds".into(),
            json!({"mass_matrix": bounds[0], "coriolis_matrix": bounds[1], "centrifugal_matrix": bounds[2], "gravity": bounds[3]}),
        );
    }
    Ok(value)
}

/// The page's subtitle: how the runs were made.
fn plant_name(options: &RunOptions) -> &'static str {
    match options.plant {
        PlantDynamics::Numeric => "the numeric reference",
        PlantDynamics::Generated => "the generated forward dynamics",
    }
}

fn subtitle(options: &RunOptions) -> String {
    let home = HOME_DEG.map(|d| format!("{d}")).join(", ");
    format!(
        "Written by js10 simulate. Generated dynamics in the controller, {} as the plant; control {:.0} Hz, \
         RK4 step {} ms; home q = ({home}) deg.",
        plant_name(options),
        1.0 / options.control_period,
        options.physics_step * 1e3
    )
}

fn report_motion(run: &MotionRun) {
    println!("motion (paper section 4.1): to (0.4, 0.3, 0.4) m in 1 s, circle r = 0.2 m in 2 s, Kp = 5e4, Kv = 1e3 (eq. 18)");
    println!(
        "  position error: max {:.4e} m, RMS {:.4e} m; orientation error max {:.3e} rad",
        run.max_error, run.rms_error, run.max_orientation_error
    );
    let peaks = run.peak_torque.map(|t| format!("{t:.3}")).join(", ");
    println!("  peak joint torques ({peaks}) N m; saturated cycles {}, faults {}", run.saturated_cycles, run.fault_cycles);
    println!("  {}\n", run.timing);
}

fn report_force(run: &ForceRun) {
    let s = &run.scenario;
    println!(
        "force (paper section 4.2): wall unknown to the controller, {:.0} N/mm; setpoint {} N, limit {} N",
        s.wall_stiffness * 1e-3,
        s.force_setpoint,
        s.force_limit
    );
    match &run.impact {
        Some(impact) => println!(
            "  impact detected at t = {:.3} s ({:.2} N > {} N); normal estimated within {:.2} deg",
            impact.time,
            impact.force,
            s.impact_threshold,
            run.normal_error.to_degrees()
        ),
        None => println!("  no impact: the arm never reached the wall"),
    }
    println!(
        "  peak impact force {:.3} N; after the transient (from t = {}) max {:.3} N",
        run.peak_force,
        optional(run.transient_end, "s"),
        run.max_force_after_transient
    );
    println!(
        "  settles within 5 % in {}; steady-state force error {:+.4} N ({:+.2} %)",
        optional(run.settle_time, "s"),
        run.steady_state_error,
        100.0 * run.steady_state_error / s.force_setpoint
    );
    println!(
        "  penetration: steady {:.3e} m, max {:.3e} m; drift along the wall {:.3e} m; saturated cycles {}, faults {}",
        run.steady_state_penetration, run.max_penetration, run.tangential_drift, run.saturated_cycles, run.fault_cycles
    );
    println!("  {}\n", run.timing);
}

fn optional(value: Option<f64>, unit: &str) -> String {
    value.map_or("never".into(), |v| format!("{v:.3} {unit}"))
}

fn timing_json(t: &Timing) -> Value {
    json!({
        "step_us": { "p50": t.percentile(50.0) * 1e6, "p90": t.percentile(90.0) * 1e6, "p99": t.percentile(99.0) * 1e6, "max": t.percentile(100.0) * 1e6 },
        "paced": t.paced(),
        "deadline_misses": t.deadline_misses(),
        "real_time_factor": t.real_time_factor(),
    })
}

fn motion_json(run: &MotionRun) -> Value {
    json!({
        "mismatch": run.scenario.mismatch,
        "max_error_m": run.max_error,
        "rms_error_m": run.rms_error,
        "max_orientation_error_rad": run.max_orientation_error,
        "peak_torque_nm": run.peak_torque,
        "saturated_cycles": run.saturated_cycles,
        "fault_cycles": run.fault_cycles,
        "timing": timing_json(&run.timing),
    })
}

fn force_json(run: &ForceRun) -> Value {
    json!({
        "impact_time_s": run.impact.map(|i| i.time),
        "normal_error_rad": run.normal_error,
        "peak_force_n": run.peak_force,
        "transient_end_s": run.transient_end,
        "max_force_after_transient_n": run.max_force_after_transient,
        "settle_time_s": run.settle_time,
        "steady_state_error_n": run.steady_state_error,
        "steady_state_penetration_m": run.steady_state_penetration,
        "max_penetration_m": run.max_penetration,
        "tangential_drift_m": run.tangential_drift,
        "saturated_cycles": run.saturated_cycles,
        "fault_cycles": run.fault_cycles,
        "timing": timing_json(&run.timing),
    })
}

/// `(t, column)` points of a log.
pub(super) fn series(log: &Log, label: &str, column: &str, scale: f64) -> Series {
    let (t, y) = (log.column("t").unwrap_or_default(), log.column(column).unwrap_or_default());
    Series { label: label.into(), points: t.into_iter().zip(y).map(|(t, y)| (t, y * scale)).collect() }
}

pub(super) fn chart(title: &str, y_label: &str, series: Vec<Series>) -> Chart {
    Chart {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y_label.into(),
        series,
        references: vec![],
        markers: vec![],
        log_y: false,
    }
}

fn torques(log: &Log) -> Chart {
    chart("joint torques", "N m", (1..=6).map(|i| series(log, &format!("tau{i}"), &format!("tau{i}"), 1.0)).collect())
}

pub(super) fn csv(out: &Path, name: &str, log: &Log) -> Result<(), String> {
    let path = out.join(name);
    log.write_csv(&path).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

pub(super) fn png(out: &Path, name: &str, title: &str, charts: &[Chart]) -> Result<(), String> {
    write_png(&out.join(name), title, charts, WIDTH, PANEL).map_err(|e| e.to_string())
}

fn write_motion(out: &Path, run: &MotionRun) -> Result<(), String> {
    csv(out, "motion.csv", &run.log)?;
    let log = &run.log;
    let position = chart(
        "end-effector position: reference (_d) and plant (they overlap: the error is below 0.1 mm)",
        "m",
        vec![
            series(log, "x_d", "x_d", 1.0),
            series(log, "x", "x", 1.0),
            series(log, "y_d", "y_d", 1.0),
            series(log, "y", "y", 1.0),
            series(log, "z_d", "z_d", 1.0),
            series(log, "z", "z", 1.0),
        ],
    );
    let error = chart(
        &format!("position error |x_d - x| (max {:.3e} m, RMS {:.3e} m)", run.max_error, run.rms_error),
        "mm",
        vec![series(log, "|e|", "e", 1e3), series(log, "e_x", "e_x", 1e3), series(log, "e_y", "e_y", 1e3), series(log, "e_z", "e_z", 1e3)],
    );
    png(out, "motion.png", "JS-10 motion control, paper section 4.1", &[position, error, torques(log)])
}

fn write_robustness(out: &Path, table: &Robustness) -> Result<(), String> {
    let mut rows = Log::new(["mismatch", "max_error_m", "rms_error_m", "paper_m"]);
    for run in &table.runs {
        let paper = paper_error(run.scenario.mismatch);
        rows.push(&[run.scenario.mismatch, run.max_error, run.rms_error, paper.unwrap_or(f64::NAN)]);
    }
    csv(out, "robustness.csv", &rows)?;
    for run in &table.runs {
        csv(out, &format!("robustness{:+.0}.csv", run.scenario.mismatch * 100.0), &run.log)?;
    }
    let errors = chart(
        "position error with the controller's A, mu, p scaled by (1 + e)",
        "mm",
        table.runs.iter().map(|run| series(&run.log, &format!("e = {:+.0} %", run.scenario.mismatch * 100.0), "e", 1e3)).collect(),
    );
    png(out, "robustness.png", "JS-10 robustness to model error, paper Table 4", &[errors])?;
    let bars = BarChart {
        title: "maximum position error: this toolkit vs the paper's Table 4".into(),
        y_label: "m".into(),
        categories: table.runs.iter().map(|r| format!("{:+.0} %", r.scenario.mismatch * 100.0)).collect(),
        groups: vec![
            ("this toolkit".into(), table.runs.iter().map(|r| Some(r.max_error)).collect()),
            ("paper, Table 4".into(), table.runs.iter().map(|r| paper_error(r.scenario.mismatch)).collect()),
        ],
        log_y: true,
    };
    write_bar_png(&out.join("robustness-table.png"), &bars, WIDTH, 500).map_err(|e| e.to_string())
}

fn write_force(out: &Path, run: &ForceRun) -> Result<(), String> {
    csv(out, "force.csv", &run.log)?;
    let (log, s) = (&run.log, &run.scenario);
    let markers: Vec<(String, f64)> = run.impact.iter().map(|i| ("impact detected".to_string(), i.time)).collect();
    let mut force = chart(
        &format!(
            "contact force along the wall's normal (peak {:.2} N, steady-state error {:+.3} N)",
            run.peak_force, run.steady_state_error
        ),
        "N",
        vec![series(log, "true", "f_n", 1.0), series(log, "sensor (filtered)", "f_meas", 1.0), series(log, "setpoint", "f_d", 1.0)],
    );
    force.references = vec![Reference { label: format!("limit {} N", s.force_limit), y: s.force_limit }];
    force.markers = markers.clone();
    let mut contact = chart(
        "penetration into the wall and drift along it",
        "mm",
        vec![series(log, "penetration", "penetration", 1e3), series(log, "drift along the wall", "drift", 1e3)],
    );
    contact.markers = markers;
    let position =
        chart("end-effector position", "m", vec![series(log, "x", "x", 1.0), series(log, "y", "y", 1.0), series(log, "z", "z", 1.0)]);
    png(
        out,
        "force.png",
        "JS-10 unified motion and force control, paper section 4.2 (cf. Fig. 4)",
        &[force, contact, position, torques(log)],
    )
}
