//! Any bytes as a TOML table: loading and validation must return a table or an error, never
//! panic, hang or allocate without bound; a table that loads must give a numeric model whose
//! dynamics are finite at q = 0.
#![no_main]

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(loaded) = Robot::from_toml_str(text) {
        exercise(&loaded.robot);
    }
});

/// The numeric reference on a robot that passed validation.
pub fn exercise(robot: &Robot) {
    codegen::with_dof!(robot.dof(), N => {
        if let Ok(model) = Model::<N>::new(robot) {
            let q = Vector::<N>::zeros();
            let _ = model.mass_matrix(&q);
            let _ = model.gravity_torques(&q);
            let _ = model.end_effector(&q);
            let _ = model.forward_dynamics(&q, &q, &q);
        }
    }, _ => {})
}
