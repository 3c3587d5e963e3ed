//! Prints the holding torques at one configuration.
#![deny(warnings)]

fn main() {
    let tau = my_arm::holding_torques(&[0.3, -0.5]);
    println!("{:.12e} {:.12e}", tau[0], tau[1]);
}
