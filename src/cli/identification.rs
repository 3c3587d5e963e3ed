//! `js10 simulate identification`: the identification loop's report, CSV logs, plots and its
//! section of the results page (see `js10_sim::scenario::identification`).

use super::page::{add_plot, row};
use super::simulate::{chart, csv, png, series};
use js10_sim::Log;
use js10_sim::plot::{BarChart, write_bar_png};
use js10_sim::report::{Comparison, Identification, IdentifiedParameter, Page};
use js10_sim::scenario::RunOptions;
use js10_sim::scenario::identification::{self, IdentificationRun, IdentificationScenario};
use serde_json::{Value, json};
use std::path::Path;

/// Runs the scenario, prints its numbers and writes its files; returns its summary.
pub fn run(out: &Path, options: &RunOptions, page: &mut Page) -> Result<Value, String> {
    let run = identification::run(&IdentificationScenario::default(), options).map_err(|e| e.to_string())?;
    print_report(&run);
    write_files(out, &run)?;
    add_to_page(page, out, &run)?;
    Ok(summary(&run))
}

fn print_report(run: &IdentificationRun) {
    let (s, v, e) = (&run.scenario, &run.validation, &run.identification.estimate);
    println!(
        "identification: a JS-10 with parameters off the table by up to {:.0} % and friction, {} s of excitation ({} harmonics, \
         condition number {:.1}), torque noise {:.0} % of RMS, angle noise {:.0e} rad",
        s.parameter_error * 100.0,
        s.period * s.periods as f64,
        s.harmonics,
        run.condition_number,
        s.torque_noise * 100.0,
        s.angle_noise
    );
    println!(
        "  {} base parameters from {} samples in {:.3} s (weighted least squares, then the physically consistent fit); condition number {:.1}",
        e.beta.len(),
        run.identification.samples,
        run.identification_seconds,
        e.condition_number
    );
    println!(
        "  validation torque RMS error: identified {:.2} % of the RMS torque (least squares {:.2} %), table {:.2} %",
        v.identified_relative_error * 100.0,
        v.least_squares_relative_error * 100.0,
        v.table_relative_error * 100.0
    );
    println!(
        "  section 4.1 on the true robot, max position error: exact model {:.4e} m, identified {:.4e} m ({:+.1} %), table {:.4e} m\n",
        run.exact.max_error,
        run.identified_motion.max_error,
        excess(run) * 100.0,
        run.table_motion.max_error
    );
}

/// The identified model's section 4.1 error relative to the exact model's, minus one.
fn excess(run: &IdentificationRun) -> f64 {
    run.identified_motion.max_error / run.exact.max_error - 1.0
}

fn summary(run: &IdentificationRun) -> Value {
    let v = &run.validation;
    json!({
        "condition_number": run.condition_number,
        "samples": run.identification.samples,
        "identification_seconds": run.identification_seconds,
        "validation_rms_torque_nm": v.rms_torque,
        "validation_identified_rms_error_nm": v.identified_rms_error,
        "validation_table_rms_error_nm": v.table_rms_error,
        "validation_identified_relative_error": v.identified_relative_error,
        "validation_least_squares_relative_error": v.least_squares_relative_error,
        "validation_table_relative_error": v.table_relative_error,
        "section_4_1_max_error_m": { "exact": run.exact.max_error, "identified": run.identified_motion.max_error, "table": run.table_motion.max_error },
        "base_parameters": run.parameters.iter().map(|(name, truth, identified, table)| json!({
            "name": name, "true": truth, "identified": identified, "table": table,
        })).collect::<Vec<_>>(),
    })
}

fn write_files(out: &Path, run: &IdentificationRun) -> Result<(), String> {
    let v = &run.validation;
    csv(out, "identification-validation.csv", &v.log)?;
    let path = out.join("identification-log.csv");
    run.log.write_file(&path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let joint = |i: usize| {
        chart(
            &format!(
                "joint {i}: true torque and predictions (RMS error: identified {:.3e}, table {:.3e} N m)",
                v.identified_rms_error[i - 1],
                v.table_rms_error[i - 1]
            ),
            "N m",
            vec![
                series(&v.log, "true robot", &format!("tau{i}"), 1.0),
                series(&v.log, "identified", &format!("id{i}"), 1.0),
                series(&v.log, "table", &format!("tab{i}"), 1.0),
            ],
        )
    };
    let charts: Vec<_> = (1..=6).map(joint).collect();
    png(out, "identification.png", "Identification: torques on a validation trajectory, true robot vs models", &charts)?;
    let relative = |value: f64, truth: f64| Some(100.0 * (value - truth).abs() / truth.abs().max(1e-9));
    let inertial: Vec<_> = run.parameters.iter().filter(|(_, truth, _, _)| *truth != 0.0).collect();
    let bars = BarChart {
        title: "base parameter errors against the true robot, % (log scale)".into(),
        y_label: "%".into(),
        categories: inertial.iter().map(|(name, ..)| name.clone()).collect(),
        groups: vec![
            ("identified".into(), inertial.iter().map(|(_, t, id, _)| relative(*id, *t)).collect()),
            ("table".into(), inertial.iter().map(|(_, t, _, tab)| relative(*tab, *t)).collect()),
        ],
        log_y: true,
    };
    write_bar_png(&out.join("identification-parameters.png"), &bars, 1200, 500).map_err(|e| e.to_string())?;
    let mut rows = Log::new(["exact_m", "identified_m", "table_m"]);
    rows.push(&[run.exact.max_error, run.identified_motion.max_error, run.table_motion.max_error]);
    csv(out, "identification-motion.csv", &rows)
}

fn add_to_page(page: &mut Page, out: &Path, run: &IdentificationRun) -> Result<(), String> {
    let v = &run.validation;
    let parameters = run
        .parameters
        .iter()
        .map(|(name, truth, identified, table)| IdentifiedParameter {
            name: format!("{name} (true {truth:.5})"),
            estimate: *identified,
            reference: Some(*table),
        })
        .collect();
    let column = |prefix: &str| (1..=6).map(|i| v.log.column(&format!("{prefix}{i}")).unwrap_or_default()).collect();
    page.set_identification(Identification {
        title: "Identification: a JS-10 off its table by up to 30 %, with friction, identified from noisy torques".into(),
        parameters,
        time: v.log.column("t").unwrap_or_default(),
        measured: column("tau"),
        predicted: column("id"),
    });
    page.add_comparison(Comparison {
        title: "Identification: validation torques and section 4.1 on the true robot".into(),
        rows: vec![
            row("validation torque RMS error, identified model", format!("{:.2} % of RMS torque", v.identified_relative_error * 100.0), ""),
            row("validation torque RMS error, table model", format!("{:.2} % of RMS torque", v.table_relative_error * 100.0), ""),
            row("section 4.1 max error, exact model", format!("{:.4e} m", run.exact.max_error), ""),
            row(
                "section 4.1 max error, identified model",
                format!("{:.4e} m ({:+.1} %)", run.identified_motion.max_error, excess(run) * 100.0),
                "",
            ),
            row("section 4.1 max error, table model", format!("{:.4e} m", run.table_motion.max_error), ""),
        ],
        note: format!(
            "{} base parameters from {} samples in {:.3} s; excitation condition number {:.1}.",
            run.identification.estimate.beta.len(),
            run.identification.samples,
            run.identification_seconds,
            run.condition_number
        ),
    });
    add_plot(page, out, "identification.png", "Identification: validation torques")?;
    add_plot(page, out, "identification-parameters.png", "Identification: base parameter errors")
}
