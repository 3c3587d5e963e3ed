use super::fourier::Grid;
use super::optimize::tests_support::{problem_trajectory_at_random, stacked_condition_naive};
use super::*;
use std::f64::consts::PI;

/// A pendulum with viscous and Coulomb friction: tau = I qdd + m g l sin q + fv qd + fc sign qd.
fn pendulum(q: &[f64], qd: &[f64], qdd: &[f64]) -> [[f64; 4]; 1] {
    [[qdd[0], 9.81 * q[0].sin(), qd[0], qd[0].signum()]]
}

/// A 2-link planar arm in a vertical plane, base parameters (I1 + m2 l1^2, I2, m2 l1 c2,
/// m1 c1 + m2 l1, m2 c2) with l1 = 1 and g = 9.81, plus viscous friction per joint.
fn planar_2r(q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<Vec<f64>> {
    let g = 9.81;
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let both = qdd[0] + qdd[1];
    vec![
        vec![
            qdd[0],
            both,
            c2 * (2.0 * qdd[0] + qdd[1]) - s2 * (qd[1] * qd[1] + 2.0 * qd[0] * qd[1]),
            g * q[0].cos(),
            g * (q[0] + q[1]).cos(),
            qd[0],
            0.0,
        ],
        vec![0.0, both, c2 * qdd[0] + s2 * qd[0] * qd[0], 0.0, g * (q[0] + q[1]).cos(), 0.0, qd[1]],
    ]
}

fn arm_limits() -> [JointLimits; 2] {
    [
        JointLimits::new().position(-1.5, 1.5).velocity(2.0).acceleration(8.0),
        JointLimits::new().position(-2.0, 2.0).velocity(2.5).acceleration(10.0),
    ]
}

fn sample_trajectory() -> FourierTrajectory {
    let a = vec![vec![0.3, -0.2, 0.1], vec![-0.4, 0.05, 0.2]];
    let b = vec![vec![0.1, 0.25, -0.15], vec![0.2, -0.3, 0.1]];
    FourierTrajectory::new(3.0, vec![0.2, -0.4], a, b).unwrap()
}

#[test]
fn analytic_derivatives_match_finite_differences() {
    let t = sample_trajectory();
    let h = 1e-5;
    for k in 0..25 {
        let time = 0.13 * k as f64;
        let (before, now, after) = (t.state(time - h), t.state(time), t.state(time + h));
        for j in 0..2 {
            let qd = (after.q[j] - before.q[j]) / (2.0 * h);
            let qdd = (after.qd[j] - before.qd[j]) / (2.0 * h);
            assert!((qd - now.qd[j]).abs() < 1e-8, "t = {time}, joint {j}: {qd} vs {}", now.qd[j]);
            assert!((qdd - now.qdd[j]).abs() < 1e-7, "t = {time}, joint {j}: {qdd} vs {}", now.qdd[j]);
        }
    }
}

#[test]
fn periodic_with_mean_q0() {
    let t = sample_trajectory();
    for time in [0.0, 0.7, 2.9] {
        let (s, later) = (t.state(time), t.state(time + 2.0 * t.period()));
        for (x, y) in [(&s.q, &later.q), (&s.qd, &later.qd), (&s.qdd, &later.qdd)] {
            assert!(x.iter().zip(y.iter()).all(|(a, b)| (a - b).abs() < 1e-12));
        }
    }
    let n = 1000;
    for j in 0..2 {
        let mean = (0..n).map(|k| t.state(k as f64 * t.period() / n as f64).q[j]).sum::<f64>() / n as f64;
        assert!((mean - t.q0()[j]).abs() < 1e-12, "{mean}");
    }
    assert_eq!((t.dof(), t.harmonics(), t.period()), (2, 3, 3.0));
    assert!((t.fundamental() - 2.0 * PI / 3.0).abs() < 1e-15);
}

#[test]
fn new_rejects_malformed_coefficients() {
    let new = |period, q0: Vec<f64>, a: Vec<Vec<f64>>, b: Vec<Vec<f64>>| FourierTrajectory::new(period, q0, a, b).unwrap_err();
    assert!(matches!(new(0.0, vec![0.0], vec![vec![1.0]], vec![vec![1.0]]), ExcitationError::Period { .. }));
    assert!(matches!(new(f64::NAN, vec![0.0], vec![vec![1.0]], vec![vec![1.0]]), ExcitationError::Period { .. }));
    assert!(matches!(new(1.0, vec![], vec![], vec![]), ExcitationError::NoJoints));
    assert!(matches!(new(1.0, vec![0.0], vec![vec![]], vec![vec![]]), ExcitationError::NoHarmonics));
    let e = new(1.0, vec![0.0, 0.0], vec![vec![1.0], vec![1.0]], vec![vec![1.0], vec![1.0, 2.0]]);
    assert!(matches!(&e, ExcitationError::Shape { what, expected: 1, found: 2 } if what == "b of joint 2"), "{e}");
    let e = new(1.0, vec![0.0], vec![vec![1.0], vec![1.0]], vec![vec![1.0]]);
    assert!(matches!(&e, ExcitationError::Shape { expected: 1, found: 2, .. }), "{e}");
    let e = new(1.0, vec![0.0], vec![vec![1.0, f64::INFINITY]], vec![vec![1.0, 0.0]]);
    assert_eq!(e.to_string(), "a of joint 1, harmonic 2 is not a finite number");
}

#[test]
fn write_csv_writes_the_trajectory_at_the_rate() {
    let t = sample_trajectory();
    let mut out = Vec::new();
    t.write_csv(&mut out, 200.0, 2).unwrap();
    let text = String::from_utf8(out).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(lines.next(), Some("t,q1,q2,qd1,qd2,qdd1,qdd2"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|f| f.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 1200);
    for (k, row) in rows.iter().enumerate() {
        let s = t.state(k as f64 / 200.0);
        assert_eq!(row[0], k as f64 / 200.0);
        assert_eq!(&row[1..], [s.q, s.qd, s.qdd].concat().as_slice());
    }
    for (rate, periods) in [(0.0, 1), (f64::NAN, 1), (100.0, 0), (1e12, 1)] {
        assert!(matches!(t.write_csv(Vec::new(), rate, periods), Err(ExcitationError::Option { .. })), "{rate} {periods}");
    }
}

/// Every limit at `points` times offset from any grid the optimizer used.
fn assert_within_limits(t: &FourierTrajectory, limits: &[JointLimits], points: usize) {
    for k in 0..points {
        let time = (k as f64 + 0.37) * t.period() / points as f64;
        let s = t.state(time);
        for (j, l) in limits.iter().enumerate() {
            if let Some((lower, upper)) = l.position {
                assert!(s.q[j] >= lower && s.q[j] <= upper, "joint {j} at t = {time}: q = {}", s.q[j]);
            }
            assert!(l.velocity.is_none_or(|v| s.qd[j].abs() <= v), "joint {j} at t = {time}: qd = {}", s.qd[j]);
            assert!(l.acceleration.is_none_or(|a| s.qdd[j].abs() <= a), "joint {j} at t = {time}: qdd = {}", s.qdd[j]);
        }
    }
}

fn small_options() -> OptimizeOptions {
    OptimizeOptions { samples: 40, check_factor: 20, restarts: 3, evaluations: 1500, seed: 7 }
}

#[test]
fn the_optimized_pendulum_trajectory_beats_random_feasible_ones_within_its_limits() {
    let limits = [JointLimits::new().position(-1.2, 1.2).velocity(3.0).acceleration(12.0)];
    let options = small_options();
    let found = optimize(1, 5.0, 3, &limits, pendulum, &options).unwrap();
    assert_within_limits(&found.trajectory, &limits, 40 * 100);
    let random: Vec<f64> = (0..20).map(|seed| problem_trajectory_at_random(1, 5.0, 3, &limits, pendulum, &options, seed)).collect();
    let best_random = random.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(found.condition_number < best_random, "optimized {} vs best of 20 random {best_random}", found.condition_number);
    assert!(found.evaluations <= options.restarts * (options.evaluations + 8));
}

#[test]
fn the_optimized_arm_trajectory_beats_random_ones_and_reports_its_own_condition_number() {
    let limits = arm_limits();
    let options = small_options();
    let found = optimize(2, 6.0, 3, &limits, planar_2r, &options).unwrap();
    assert_within_limits(&found.trajectory, &limits, 40 * 100);
    let random: Vec<f64> = (0..20).map(|seed| problem_trajectory_at_random(2, 6.0, 3, &limits, planar_2r, &options, seed)).collect();
    let best_random = random.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(found.condition_number < best_random, "optimized {} vs best of 20 random {best_random}", found.condition_number);
    // The same number from the returned trajectory: by the public function, bit for bit, and
    // by an independent evaluation (state(t) and a fresh SVD) to rounding.
    assert_eq!(condition_number(&found.trajectory, options.samples, planar_2r).unwrap(), found.condition_number);
    let naive = stacked_condition_naive(&found.trajectory, options.samples, planar_2r);
    assert!((naive / found.condition_number - 1.0).abs() < 1e-9, "{naive} vs {}", found.condition_number);
}

#[test]
fn the_search_is_deterministic_for_a_seed() {
    let limits = arm_limits();
    let options = OptimizeOptions { evaluations: 300, restarts: 2, ..small_options() };
    let first = optimize(2, 6.0, 2, &limits, planar_2r, &options).unwrap();
    let again = optimize(2, 6.0, 2, &limits, planar_2r, &options).unwrap();
    assert_eq!(first, again);
    let other = optimize(2, 6.0, 2, &limits, planar_2r, &OptimizeOptions { seed: 8, ..options }).unwrap();
    assert_ne!(first.trajectory, other.trajectory);
}

#[test]
fn missing_limits_leave_that_quantity_free_and_centre_on_zero() {
    // Joint 1 has only a velocity bound, joint 2 only an acceleration bound.
    let limits = [JointLimits::new().velocity(1.0), JointLimits::new().acceleration(4.0)];
    let options = OptimizeOptions { evaluations: 400, restarts: 1, ..small_options() };
    let found = optimize(2, 4.0, 2, &limits, planar_2r, &options).unwrap();
    assert_eq!(found.trajectory.q0(), [0.0, 0.0]);
    assert_within_limits(&found.trajectory, &limits, 4000);
}

#[test]
fn the_limits_hold_between_check_points_even_on_a_coarse_grid() {
    // A check grid of only 2 M points: the bound between points still keeps every limit.
    let limits = [JointLimits::new().position(-0.5, 0.5).velocity(1.5).acceleration(6.0)];
    let options = OptimizeOptions { samples: 12, check_factor: 1, restarts: 1, evaluations: 200, seed: 3 };
    let found = optimize(1, 3.0, 5, &limits, pendulum, &options).unwrap();
    assert_within_limits(&found.trajectory, &limits, 100_000);
}

#[test]
fn bad_problems_are_typed_errors() {
    let limits = arm_limits();
    let options = small_options();
    let run = |dof, harmonics, limits: &[JointLimits], options: &OptimizeOptions| {
        optimize(dof, 6.0, harmonics, limits, planar_2r, options).unwrap_err()
    };
    assert!(matches!(run(3, 2, &limits, &options), ExcitationError::LimitCount { expected: 3, found: 2 }));
    assert!(matches!(run(0, 2, &[], &options), ExcitationError::NoJoints));
    assert!(matches!(run(2, 0, &limits, &options), ExcitationError::NoHarmonics));
    let e = run(2, 20, &limits, &options);
    assert!(matches!(e, ExcitationError::Option { name: "samples", .. }), "{e}");
    for bad in [
        OptimizeOptions { check_factor: 0, ..options },
        OptimizeOptions { restarts: 0, ..options },
        OptimizeOptions { evaluations: 5, ..options },
    ] {
        assert!(matches!(run(2, 2, &limits, &bad), ExcitationError::Option { .. }), "{bad:?}");
    }
    let e = run(2, 2, &limits, &OptimizeOptions { samples: 100_000, check_factor: 1000, ..options });
    assert!(matches!(e, ExcitationError::Option { name: "check_factor", .. }), "{e}");
    let e = run(2, usize::MAX, &limits, &options);
    assert!(matches!(e, ExcitationError::Option { name: "samples", .. }), "{e}");
    let unbounded = [JointLimits::new(), JointLimits::new().velocity(1.0)];
    assert!(matches!(run(2, 2, &unbounded, &options), ExcitationError::Unbounded { joint: 1 }));
    assert!(matches!(optimize(2, -1.0, 2, &limits, planar_2r, &options), Err(ExcitationError::Period { .. })));
}

#[test]
fn bad_regressors_are_typed_errors() {
    let limits = arm_limits();
    let options = OptimizeOptions { samples: 5, restarts: 1, evaluations: 100, ..small_options() };
    let one_row = |_: &[f64], _: &[f64], _: &[f64]| vec![vec![1.0, 2.0]];
    let e = optimize(2, 6.0, 2, &limits, one_row, &options).unwrap_err();
    assert!(matches!(e, ExcitationError::RegressorShape { rows: 1, expected_rows: 2, .. }), "{e}");
    let ragged = |_: &[f64], _: &[f64], _: &[f64]| vec![vec![1.0, 2.0], vec![1.0]];
    let e = optimize(2, 6.0, 2, &limits, ragged, &options).unwrap_err();
    assert!(matches!(e, ExcitationError::RegressorShape { columns: None, .. }), "{e}");
    assert!(e.to_string().contains("rows of different lengths"), "{e}");
    let nan = |_: &[f64], _: &[f64], qdd: &[f64]| [[1.0, qdd[0]], [f64::NAN, 0.0]];
    let e = optimize(2, 6.0, 2, &limits, nan, &options).unwrap_err();
    assert!(matches!(e, ExcitationError::RegressorNotFinite { row: 2, column: 1, .. }), "{e}");
    let wide = |_: &[f64], _: &[f64], _: &[f64]| vec![vec![1.0; 11], vec![1.0; 11]];
    let e = optimize(2, 6.0, 2, &limits, wide, &options).unwrap_err();
    assert!(matches!(e, ExcitationError::TooFewRows { rows: 10, parameters: 11, dof: 2 }), "{e}");
    assert!(e.to_string().contains("use at least 6 samples"), "{e}");
    // Two columns that are the same for every motion: no trajectory separates them.
    let duplicate = |_: &[f64], qd: &[f64], qdd: &[f64]| [[qdd[0], qd[0], qd[0]], [qdd[1], qd[1], qd[1]]];
    let e = optimize(2, 6.0, 2, &limits, duplicate, &options).unwrap_err();
    assert!(matches!(e, ExcitationError::RankDeficient { parameters: 3 }), "{e}");
}

#[test]
fn grid_points_and_steps() {
    let grid = Grid::new(2.0, 3, 8);
    assert_eq!((grid.len(), grid.step(2.0)), (8, 0.25));
    let (t, trig) = grid.point(3);
    assert_eq!((t, trig.len()), (0.75, 3));
    assert!((trig[1].0 - (2.0 * PI * 2.0 * 0.75 / 2.0).sin()).abs() < 1e-15);
    assert_eq!(grid.point(8).1.len(), 0);
}
