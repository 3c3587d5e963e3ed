//! The paper's experiments in closed loop must reach their numbers: generated dynamics in the
//! controller, the numeric reference as the plant. Each test states the bound it holds a
//! scenario to (tracking error, model-error trend, force settling and limit).

use js10_sim::scenario::force::{self, ForceScenario};
use js10_sim::scenario::motion::{self, MotionScenario};
use js10_sim::scenario::{RunOptions, robustness};

/// Section 4.1 with the exact model: the plant's end effector stays within 1 mm of the
/// reference (it is in fact within about 0.07 mm), every signal finite, no torque clamped.
#[test]
fn motion_tracks_within_a_millimetre() {
    let run = motion::run(&MotionScenario::default(), &RunOptions::default()).unwrap();
    assert!(run.is_finite(), "a logged signal is not finite");
    assert!(run.max_error <= 1e-3, "max position error {} m", run.max_error);
    assert!(run.rms_error <= run.max_error && run.rms_error > 0.0);
    assert!(run.max_orientation_error <= 1e-3, "orientation error {} rad", run.max_orientation_error);
    assert_eq!((run.saturated_cycles, run.fault_cycles), (0, 0));
    // The log covers the whole run at 1 kHz and ends at the circle's end point, at rest.
    assert_eq!(run.log.rows(), 3250);
    let last = run.log.row(run.log.rows() - 1).unwrap();
    assert!((last[1] - 0.4).abs() < 1e-9 && (last[2] - 0.3).abs() < 1e-9 && (last[3] - 0.4).abs() < 1e-9, "{last:?}");
}

/// Table 4: the error grows with the model error, and every run stays finite and close.
#[test]
fn robustness_error_grows_with_model_error() {
    let table = robustness::run(&RunOptions::default()).unwrap();
    assert_eq!(table.runs.len(), 4);
    assert!(table.error_grows_with_mismatch(), "{table}");
    for run in &table.runs {
        assert!(run.is_finite() && run.max_error < 1e-3, "{table}");
    }
    // Printed beside the paper's numbers.
    let text = table.to_string();
    assert!(text.contains("3.2886e-4") && text.contains("5.9365e-4") && text.contains("-30"), "{text}");
}

/// Section 4.2: the impact is detected, the force settles within 5 % of the setpoint, stays
/// under 10 N after the transient, the arm holds its place along the wall, nothing is NaN.
#[test]
fn force_is_regulated_below_the_limit() {
    let scenario = ForceScenario::default();
    let run = force::run(&scenario, &RunOptions::default()).unwrap();
    assert!(run.is_finite());
    let impact = run.impact.expect("the wall was never hit");
    assert!(impact.time > 0.5 && impact.time < 3.0, "impact at {} s", impact.time);
    assert!(run.normal_error < 0.05, "normal estimated {} rad off", run.normal_error);
    let relative = run.steady_state_error.abs() / scenario.force_setpoint;
    assert!(relative <= 0.05, "steady-state force error {} N", run.steady_state_error);
    assert!(run.settle_time.is_some_and(|t| t < 1.5), "settle time {:?}", run.settle_time);
    assert!(run.transient_end.is_some(), "the impact transient never ended");
    assert!(run.max_force_after_transient < scenario.force_limit, "{} N after the transient", run.max_force_after_transient);
    assert!(run.peak_force > scenario.force_setpoint && run.peak_force.is_finite());
    assert!(run.tangential_drift < 1e-3, "drift along the wall {} m", run.tangential_drift);
    // A wall of 2e4 N/m at 5 N: 0.25 mm.
    assert!((run.steady_state_penetration - 5.0 / scenario.wall_stiffness).abs() < 2e-5, "{}", run.steady_state_penetration);
    assert_eq!(run.fault_cycles, 0);
}

/// A stiffer wall and a noisier sensor: still regulated, still finite (the gains are not tuned
/// to one wall).
#[test]
fn force_control_tolerates_another_wall_and_noise() {
    let scenario = ForceScenario { wall_stiffness: 5e4, sensor_noise: (0.2, 0.02), seed: 7, ..ForceScenario::default() };
    let run = force::run(&scenario, &RunOptions::default()).unwrap();
    assert!(run.is_finite() && run.impact.is_some());
    assert!(run.steady_state_error.abs() / scenario.force_setpoint <= 0.05, "{}", run.steady_state_error);
    assert!(run.max_force_after_transient < scenario.force_limit, "{}", run.max_force_after_transient);
}

/// Bad scenario parameters are errors that say what to fix, not panics.
#[test]
fn bad_scenario_parameters_are_reported() {
    let e = force::run(&ForceScenario { wall_stiffness: -1.0, ..ForceScenario::default() }, &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("stiffness"), "{e}");
    let e = force::run(&ForceScenario { force_setpoint: 20.0, ..ForceScenario::default() }, &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("below the limit"), "{e}");
    let e = motion::run(&MotionScenario { mismatch: -1.5, ..MotionScenario::default() }, &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("mismatch"), "{e}");
    let options = RunOptions { physics_step: 0.0, ..RunOptions::default() };
    assert!(motion::run(&MotionScenario::default(), &options).is_err());
}
