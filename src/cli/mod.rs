//! Command-line interface. Data goes to stdout, messages to stderr; a failure exits non-zero.

mod check;
mod eval;
mod export;
mod generate;
mod identification;
mod identify;
mod inertia;
mod page;
mod simulate;
mod view;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "js10",
    version,
    about = "Robot tables, generated dynamics and operational-space control",
    long_about = "Robot tables, generated dynamics and operational-space control.\n\nWithout a command, runs every experiment of the paper (js10 simulate all) into results/."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a robot table and print a summary and its warnings.
    Check {
        /// The table (TOML, or URDF with a `.urdf` extension).
        table: PathBuf,
        /// Treat every warning as an error (snapped right angles, implausible inertias, ...).
        #[arg(long)]
        strict: bool,
    },
    /// Evaluate A, B, C, g, b, J, the end-effector pose and Jdot qd at one state.
    Eval(eval::EvalArgs),
    /// Generate a robot's dynamics module (Rust) and its report from a table.
    Generate(generate::GenerateArgs),
    /// A link's mass, centre of mass and inertia from a closed triangle mesh (STL, OBJ), as TOML.
    Inertia(inertia::InertiaArgs),
    /// Write a table as URDF (for viewers and simulators); importing it back gives the same dynamics.
    ExportUrdf(export::ExportArgs),
    /// Run a paper experiment in closed loop: report, CSV logs, PNG plots and the results page.
    Simulate(simulate::SimulateArgs),
    /// Write the results page (a 3D replay) for a log in the scenarios' CSV format.
    View(view::ViewArgs),
    /// Write an exciting joint trajectory for identification: a periodic Fourier series within
    /// the table's limits that minimizes the condition number of the stacked regressor.
    Excite(identify::ExciteArgs),
    /// Identify a robot's base parameters (and friction) from a joint log; write the identified
    /// table and a report.
    Identify(identify::IdentifyArgs),
}

pub fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Some(Command::Check { table, strict }) => check::run(&table, strict),
        Some(Command::Eval(args)) => eval::run(&args),
        Some(Command::Generate(args)) => generate::run(&args),
        Some(Command::ExportUrdf(args)) => export::run(&args),
        Some(Command::Inertia(args)) => inertia::run(&args),
        Some(Command::Simulate(args)) => simulate::run(&args),
        Some(Command::View(args)) => view::run(&args),
        Some(Command::Excite(args)) => identify::excite(&args),
        Some(Command::Identify(args)) => identify::identify(&args),
        // The main job: every experiment of the paper, into results/.
        None => simulate::run(&simulate::SimulateArgs::all()),
    }
}
