//! A user's arm: the generated module, used in part (the rest must not warn).
#![deny(warnings)]
#![no_std]

mod arm {
    include!(concat!(env!("OUT_DIR"), "/arm.rs"));
}

/// The torques that hold the arm still at `q`.
pub fn holding_torques(q: &[f64; 2]) -> [f64; 2] {
    arm::gravity(&arm::Constants::TABLE, q)
}
