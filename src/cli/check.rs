//! `js10 check TABLE`.

use codegen::model::{Convention, Robot};
use std::path::Path;

pub fn run(table: &Path) -> Result<(), String> {
    let loaded = Robot::from_path(table).map_err(|e| e.to_string())?;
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
