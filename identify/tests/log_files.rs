//! The example logs in tests/data (also the seeds of the `log` fuzz target): each reads, or
//! fails with the error, line and column a user would need to fix it.

use js10_identify::filter::prepare;
use js10_identify::log::{DEFAULT_RATE_TOLERANCE, JointLog, LogError};
use std::path::PathBuf;

fn read(name: &str, dof: usize) -> Result<JointLog, LogError> {
    JointLog::read_file(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name), dof)
}

#[test]
fn valid_logs_read() {
    let log = read("valid-2dof.csv", 2).unwrap();
    assert_eq!((log.len(), log.dof(), log.line(3)), (5, 2, Some(7)));
    assert!((log.sample_period(DEFAULT_RATE_TOLERANCE).unwrap() - 0.01).abs() < 1e-12);
    let log = read("valid-1dof-derivatives.csv", 1).unwrap();
    assert_eq!(log.qd().unwrap().as_flat(), [1.0, 0.99, 0.98]);
    assert_eq!(log.qdd().unwrap().as_flat(), [0.0, -0.1, -0.2]);
}

#[test]
fn the_sine_log_prepares() {
    // 1.2 s at 100 Hz of q = 0.5 sin(2 pi t): a 20 Hz cutoff trims a few samples at each end.
    let samples = prepare(&read("sine-1dof.csv", 1).unwrap(), 20.0).unwrap();
    let w = 2.0 * std::f64::consts::PI;
    for (t, qd) in samples.t().iter().zip(samples.qd().iter()) {
        // Six-digit positions and (w h)^2 / 6 = 7e-4 of difference error.
        assert!((qd[0] - 0.5 * w * (w * t).cos()).abs() < 3e-3, "t = {t}: {}", qd[0]);
    }
}

/// A file, the joint count it is read with, and the line, column and message part expected.
type Case = (&'static str, usize, Option<usize>, Option<&'static str>, &'static str);

#[test]
fn malformed_logs_name_line_and_column() {
    let cases: [Case; 8] = [
        ("missing-tau2.csv", 2, Some(1), None, "missing column `tau2`"),
        ("partial-qd.csv", 2, Some(1), None, "not `qd2`"),
        ("not-a-number.csv", 2, Some(3), Some("tau1"), "`1.5x` is not a number"),
        ("nan.csv", 2, Some(3), Some("q2"), "`NaN` is not a finite number"),
        ("time-backwards.csv", 2, Some(4), Some("t"), "does not come after t = 0.02 s on line 3"),
        ("wrong-field-count.csv", 2, Some(3), None, "4 fields but the header (line 1) has 5"),
        ("three-joints.csv", 2, Some(1), None, "a log of 3 joints but the robot has 2"),
        ("valid-2dof.csv", 3, Some(2), None, "a log of 2 joints but the robot has 3"),
    ];
    for (name, dof, line, column, message) in cases {
        let e = read(name, dof).unwrap_err();
        assert_eq!((e.line(), e.column()), (line, column), "{name}: {e}");
        assert!(e.to_string().contains(message), "{name}: {e}");
    }
}

#[test]
fn a_lost_sample_is_found() {
    let e = read("non-uniform.csv", 2).unwrap().sample_period(DEFAULT_RATE_TOLERANCE).unwrap_err();
    assert_eq!((e.line(), e.column()), (Some(5), Some("t")));
}
