//! `js10 generate TABLE -o FILE.rs [--report FILE.json] [--strict] [--prune TOL] [--cpu-dispatch]`.

use clap::Args;
use codegen::generate::{Options, generate_with};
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
    /// Significance pruning of A, B, C and g at this tolerance (a fraction in [0, 1): 0.01 is
    /// 1 %), with certified error bounds in the report (docs/pruning.md).
    #[arg(long, value_name = "TOLERANCE")]
    prune: Option<f64>,
    /// Build the long functions (400 operations or more) for AVX-512 too and choose at run time
    /// (`Builder::cpu_dispatch`): a portable build then runs their AVX-512 code where the CPU
    /// has it. Adds `unsafe` blocks (the dispatch).
    #[arg(long)]
    cpu_dispatch: bool,
}

pub fn run(args: &GenerateArgs) -> Result<(), String> {
    let loaded = Robot::from_path_with(&args.table, &LoadOptions { strict: args.strict }).map_err(|e| e.to_string())?;
    loaded.robot.check_size(Purpose::Generate).map_err(|e| e.with_path(&args.table).to_string())?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let source = args.table.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let generated = generate_with(
        &loaded.robot,
        &source,
        &Options { prune: args.prune, cpu_dispatch: args.cpu_dispatch.then_some(codegen::generate::CPU_DISPATCH_MIN_OPERATIONS) },
    )
    .map_err(|e| e.to_string())?;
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
    if let Some(p) = &r.pruning {
        eprintln!(
            "pruned at {} %: {} of {} terms dropped; certified worst-case |error| over the joint-limit box:",
            p.tolerance * 100.0,
            p.dropped_terms,
            p.dropped_terms + p.kept_terms
        );
        for f in &p.functions {
            let exact = if f.emitted_exact { " (the module's function is the exact fused code)" } else { "" };
            eprintln!("  {:<20} {:>4} dropped, largest element bound {:.3e}{exact}", f.name, f.dropped_terms, f.max_error_bound);
        }
        let bias = p
            .bias
            .at_velocity_limits
            .iter()
            .map(|b| b.map_or("none (no velocity limit)".to_string(), |b| format!("{b:.3e}")))
            .collect::<Vec<_>>();
        eprintln!("  b = B[qd qd] + C[qd^2] at the velocity limits: [{}]", bias.join(", "));
        eprintln!("  {}", p.exact);
    }
    Ok(())
}
