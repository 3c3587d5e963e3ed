//! `js10 check TABLE [--strict]`.

use codegen::model::{Convention, LoadOptions, Purpose, Robot};
use std::path::Path;

pub fn run(table: &Path, strict: bool) -> Result<(), String> {
    let loaded = Robot::from_path_with(table, &LoadOptions { strict }).map_err(|e| e.to_string())?;
    // A table nothing can use is not valid: too many joints for the generator or the reference.
    for purpose in [Purpose::Generate, Purpose::Numeric] {
        loaded.robot.check_size(purpose).map_err(|e| e.with_path(table).to_string())?;
    }
    let r = &loaded.robot;
    let kinds: Vec<String> = r.joints.iter().map(|j| j.kind.to_string()).collect();
    let geometry = match r.convention {
        Convention::Frames => "joint frames (origin and axis)".to_string(),
        dh => format!("{dh} D-H"),
    };
    println!("{}: {} joints ({}), {geometry}", r.name, r.dof(), kinds.join(", "));
    println!("total mass {:.4} kg, gravity ({}, {}, {}) m/s^2", r.total_mass(), r.gravity.x, r.gravity.y, r.gravity.z);
    if loaded.warnings.is_empty() {
        println!("no warnings");
    }
    for w in &loaded.warnings {
        println!("warning: {w}");
    }
    Ok(())
}
