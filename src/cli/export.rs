//! `js10 export-urdf TABLE -o FILE.urdf`: a table as URDF, for viewers and simulators.

use clap::Args;
use codegen::model::{Robot, to_urdf};
use std::path::PathBuf;

#[derive(Args)]
pub struct ExportArgs {
    /// The table (TOML or URDF).
    table: PathBuf,
    /// Where to write the URDF.
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(args: &ExportArgs) -> Result<(), String> {
    let robot = Robot::from_path(&args.table).map_err(|e| e.to_string())?.robot;
    std::fs::write(&args.output, to_urdf(&robot)).map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
    eprintln!("wrote {} ({} joints; link i's frame is joint i's, the end effector is link `tool0`)", args.output.display(), robot.dof());
    Ok(())
}
