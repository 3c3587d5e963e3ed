//! `js10 excite` and `js10 identify`: an exciting trajectory for a generated robot, and its
//! parameters identified from a joint log, written as a table (see `js10_sim::identification`).

use super::view::builtin_robot;
use clap::Args;
use codegen::model::to_table;
use js10::with_generated_robot;
use js10_identify::excitation::OptimizeOptions;
use js10_identify::log::JointLog;
use js10_sim::base_regressor;
use js10_sim::identification::{Identification, IdentifyOptions};
use serde_json::json;
use std::path::PathBuf;

#[derive(Args)]
pub struct ExciteArgs {
    /// The robot: `js10` or a fleet table's name (e.g. `puma560-akb`).
    #[arg(long)]
    robot: String,
    /// The trajectory's period, s (one period is written; it repeats smoothly).
    #[arg(long, default_value_t = 10.0)]
    duration: f64,
    /// Harmonics of the Fourier series per joint.
    #[arg(long, default_value_t = 5)]
    harmonics: usize,
    /// Where to write the trajectory (CSV: t, q1..qn, qd1..qdn, qdd1..qddn).
    #[arg(short, long)]
    output: PathBuf,
    /// Samples per second in the CSV.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// The velocity limit of joints whose table gives none (rad/s; m/s for prismatic joints).
    #[arg(long, default_value_t = 1.0)]
    velocity: f64,
    /// The acceleration limit of every joint (tables give none): rad/s^2, m/s^2.
    #[arg(long, default_value_t = 5.0)]
    acceleration: f64,
    /// Seed of the optimizer's random starts: the same seed gives the same trajectory.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

pub fn excite(args: &ExciteArgs) -> Result<(), String> {
    let robot = builtin_robot(&args.robot)?;
    let options = OptimizeOptions { seed: args.seed, ..OptimizeOptions::default() };
    let found = with_generated_robot!(args.robot.as_str(), m => {
        base_regressor!(m).excite(&robot, args.duration, args.harmonics, args.velocity, args.acceleration, &options)
    }, _ => unreachable!("builtin_robot knows every generated robot"))
    .map_err(|e| e.to_string())?;
    let file = std::fs::File::create(&args.output).map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
    found.trajectory.write_csv(std::io::BufWriter::new(file), args.rate, 1).map_err(|e| e.to_string())?;
    println!("condition number: {:.4}", found.condition_number);
    eprintln!(
        "wrote {} ({} s, {} harmonics; condition number of the regressor stacked over {} samples of one period)",
        args.output.display(),
        args.duration,
        args.harmonics,
        found.samples
    );
    Ok(())
}

#[derive(Args)]
pub struct IdentifyArgs {
    /// The robot: `js10` or a fleet table's name; its table is the reference.
    #[arg(long)]
    robot: String,
    /// The joint log: CSV with a header t, q1..qn, tau1..taun and optionally qd1..qdn, qdd1..qddn.
    #[arg(long)]
    log: PathBuf,
    /// Fit physically consistent parameters (positive semidefinite pseudo-inertias, non-negative
    /// armature and friction) instead of reproducing the least-squares base parameters exactly.
    #[arg(long)]
    consistent: bool,
    /// Low-pass cutoff (Hz) of the zero-phase filter for q, qd and qdd.
    #[arg(long, default_value_t = 20.0)]
    cutoff: f64,
    /// Where to write the identified table (TOML).
    #[arg(short, long)]
    output: PathBuf,
    /// Where to write the report (JSON): base parameters, standard deviations, condition number,
    /// residuals.
    #[arg(long)]
    report: Option<PathBuf>,
}

pub fn identify(args: &IdentifyArgs) -> Result<(), String> {
    let table = builtin_robot(&args.robot)?;
    let log = JointLog::read_file(&args.log, table.dof()).map_err(|e| format!("{}: {e}", args.log.display()))?;
    let options = IdentifyOptions { consistent: args.consistent, cutoff_hz: args.cutoff };
    let (found, formulas) = with_generated_robot!(args.robot.as_str(), m => {
        let model = base_regressor!(m);
        model.identify(&table, &log, &options).map(|found| (found, model.formulas.to_vec()))
    }, _ => unreachable!("builtin_robot knows every generated robot"))
    .map_err(|e| e.to_string())?;
    std::fs::write(&args.output, to_table(&found.robot)).map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
    let report = report(&found, &formulas, args.consistent);
    if let Some(path) = &args.report {
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    print!("{}", summary(&found));
    eprintln!("wrote {} ({} samples)", args.output.display(), found.samples);
    Ok(())
}

/// The report: per base parameter its formula, estimate, standard deviation and the identified
/// table's value; the problem's condition number and the residuals.
fn report(found: &Identification, formulas: &[&str], consistent: bool) -> serde_json::Value {
    let e = &found.estimate;
    let parameters: Vec<serde_json::Value> = (0..e.beta.len())
        .map(|k| {
            json!({
                "name": e.names[k],
                "formula": formulas.get(k).copied().unwrap_or_default(),
                "estimate": e.beta[k],
                "std_dev": e.std_dev[k],
                "relative_std_dev_percent": e.relative_std_dev_percent[k],
                "identified": found.beta[k],
            })
        })
        .collect();
    json!({
        "method": if consistent { "physically consistent" } else { "weighted least squares" },
        "samples": found.samples,
        "base_parameters": parameters,
        "condition_number": e.condition_number,
        "scaled_condition_number": e.scaled_condition_number,
        "residual_rms": e.residual_rms.as_slice(),
        "residual_rms_overall": e.residual_rms_overall,
        "fit_cost": found.fit.cost,
        "least_squares_cost": found.fit.least_squares_cost,
        "min_pseudo_inertia_eigenvalues": found.fit.min_pseudo_inertia_eigenvalues,
    })
}

fn summary(found: &Identification) -> String {
    let e = &found.estimate;
    let mut out = format!("{:<10} {:>14} {:>10} {:>14}\n", "parameter", "estimate", "std dev %", "identified");
    for k in 0..e.beta.len() {
        out += &format!("{:<10} {:>14.6e} {:>10.2} {:>14.6e}\n", e.names[k], e.beta[k], e.relative_std_dev_percent[k], found.beta[k]);
    }
    let rms: Vec<String> = e.residual_rms.iter().map(|r| format!("{r:.3e}")).collect();
    out += &format!("condition number: {:.4e}\nresidual RMS per joint: {}\n", e.condition_number, rms.join(" "));
    out
}
