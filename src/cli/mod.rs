//! Command-line interface. Data goes to stdout, messages to stderr; a failure exits non-zero.

mod check;
mod eval;
mod generate;

use clap::{CommandFactory, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "js10", version, about = "Robot tables, generated dynamics and operational-space control")]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a robot table and print a summary and its warnings.
    Check {
        /// The table (TOML).
        table: PathBuf,
    },
    /// Evaluate A, B, C, g, b, J, the end-effector pose and Jdot qd at one state.
    Eval(eval::EvalArgs),
    /// Generate a robot's dynamics module (Rust) and its report from a table.
    Generate(generate::GenerateArgs),
}

pub fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Some(Command::Check { table }) => check::run(&table),
        Some(Command::Eval(args)) => eval::run(&args),
        Some(Command::Generate(args)) => generate::run(&args),
        // The paper's scenarios become the default job once they exist (issue 5).
        None => Cli::command().print_help().map_err(|e| e.to_string()),
    }
}
