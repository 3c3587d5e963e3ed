//! Joint friction in the closed loop: the plant has it, and the controller's compensation (on by
//! default when its configuration has friction) removes most of the tracking error it causes.

use codegen::model::Friction;
use codegen::numeric::Model;
use controller::{Config, Js10, Setpoint, UnifiedController};
use js10_sim::scenario::{home, js10_table};
use js10_sim::{Simulator, table_friction, torque_limits};
use nalgebra::Vector3;

/// The largest end-effector position error (m) over one second of a 5 cm, 1 Hz oscillation
/// along x, on a plant with `plant_friction` and a controller configured with `config_friction`
/// (compensating when it is not zero).
fn tracking_error(plant_friction: bool, config_friction: bool) -> f64 {
    let mut table = js10_table().unwrap();
    if plant_friction {
        for (i, joint) in table.joints.iter_mut().enumerate() {
            joint.friction = if i < 3 { Friction { viscous: 2.0, coulomb: 3.0 } } else { Friction { viscous: 0.3, coulomb: 0.5 } };
        }
    }
    let mut sim = Simulator::new(Model::<6>::new(&table).unwrap(), home(), 1e-4).unwrap();
    let mut config = Config::new(1e-3).with_torque_limits(&torque_limits(&table).unwrap()).unwrap();
    if config_friction {
        let (viscous, coulomb) = table_friction(&table).unwrap();
        config = config.with_friction(viscous, coulomb).unwrap();
    }
    let mut controller = UnifiedController::new(Js10::default(), config).unwrap();
    let (start, orientation) = sim.end_effector();
    let omega = 2.0 * std::f64::consts::PI;
    let mut worst: f64 = 0.0;
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        let mut setpoint = Setpoint::hold(start + Vector3::new(0.05 * (1.0 - (omega * t).cos()), 0.0, 0.0), orientation);
        setpoint.velocity = Vector3::new(0.05 * omega * (omega * t).sin(), 0.0, 0.0);
        setpoint.acceleration = Vector3::new(0.05 * omega * omega * (omega * t).cos(), 0.0, 0.0);
        let measurement = sim.measure(1e-3);
        worst = worst.max((sim.end_effector().0 - setpoint.position).norm());
        let command = controller.step(&setpoint, &measurement);
        sim.advance(&command.torque, 1e-3).unwrap();
    }
    worst
}

#[test]
fn compensation_removes_most_of_the_friction_error() {
    let (frictionless, uncompensated, compensated) =
        (tracking_error(false, false), tracking_error(true, false), tracking_error(true, true));
    // Friction the controller ignores costs accuracy; compensated, the run is close to the
    // frictionless one (the estimate is held over the control period, the plant's is not).
    assert!(uncompensated > 2.0 * frictionless, "{uncompensated:e} vs {frictionless:e}");
    assert!(
        (compensated - frictionless).abs() < 0.2 * (uncompensated - frictionless),
        "{compensated:e}, {frictionless:e}, {uncompensated:e}"
    );
    // No friction in the table: the configuration's is zero and the run is unchanged.
    assert_eq!(tracking_error(false, true), frictionless);
}
