//! `js10 generate TABLE -o FILE.rs [--report FILE.json]`.

use clap::Args;
use codegen::generate::generate;
use codegen::model::{LoadOptions, Purpose, Robot};
use std::path::PathBuf;

#[derive(Args)]
pub struct GenerateArgs {
    /// The table (TOML, or URDF with a `.urdf` extension).
    table: PathBuf,
    /// Where to write the generated Rust module (never stdout: Symbolica prints its banner there).
    #[arg(short, long)]
    output: PathBuf,
    /// Where to write the JSON report (operation counts, constants, derivation time).
    #[arg(long)]
    report: Option<PathBuf>,
    /// Treat every warning of the table as an error.
    #[arg(long)]
    strict: bool,
}

pub fn run(args: &GenerateArgs) -> Result<(), String> {
    let loaded = Robot::from_path_with(&args.table, &LoadOptions { strict: args.strict }).map_err(|e| e.to_string())?;
    loaded.robot.check_size(Purpose::Generate).map_err(|e| e.with_path(&args.table).to_string())?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let source = args.table.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let generated = generate(&loaded.robot, &source).map_err(|e| e.to_string())?;
    std::fs::write(&args.output, &generated.code).map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
    if let Some(path) = &args.report {
        let json = serde_json::to_string_pretty(&generated.report).map_err(|e| e.to_string())?;
        std::fs::write(path, json).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    let r = &generated.report;
    eprintln!("{}: {} constants, derivation {:.3} s; wrote {}", r.robot, r.constants.len(), r.derivation_seconds, args.output.display());
    for f in &r.functions {
        eprintln!("  {:<60} {:>6} operations", f.name, f.operations);
    }
    Ok(())
}
