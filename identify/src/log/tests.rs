use super::*;

const TWO_JOINTS: &str = "t,q1,q2,tau1,tau2\n0,0.1,0.2,1,2\n0.01,0.11,0.21,1.1,2.1\n0.02,0.12,0.22,1.2,2.2\n";

fn error(text: &str, dof: usize) -> LogError {
    JointLog::parse(text, dof).unwrap_err()
}

/// The message of an error, checked to contain each of `parts`.
fn assert_message(e: &LogError, parts: &[&str]) {
    let message = e.to_string();
    for part in parts {
        assert!(message.contains(part), "{message:?} lacks {part:?}");
    }
}

#[test]
fn reads_columns_in_any_order_with_optional_groups() {
    let text = "qd1,tau1,qdd1,t,q1\n1,2,3,0,4\n5,6,7,1,8\n";
    let log = JointLog::parse(text, 1).unwrap();
    assert_eq!(log.t(), [0.0, 1.0]);
    assert_eq!(log.q().as_flat(), [4.0, 8.0]);
    assert_eq!(log.tau().as_flat(), [2.0, 6.0]);
    assert_eq!(log.qd().unwrap().as_flat(), [1.0, 5.0]);
    assert_eq!(log.qdd().unwrap().as_flat(), [3.0, 7.0]);
    let log = JointLog::parse(TWO_JOINTS, 2).unwrap();
    assert_eq!((log.dof(), log.len(), log.qd(), log.qdd()), (2, 3, None, None));
    assert_eq!(log.q().at(2), Some(&[0.12, 0.22][..]));
    assert_eq!(log.tau().joint(1).collect::<Vec<_>>(), [2.0, 2.1, 2.2]);
}

#[test]
fn tolerates_whitespace_crlf_comments_blank_lines_and_bom() {
    let text =
        "\u{feff}# logged on the bench\r\n\r\n t , q1 ,\ttau1 \r\n# a comment between rows\r\n 0 , 1e-1 , -2 \r\n\r\n0.5,0.2,-3\r\n\n";
    let log = JointLog::parse(text, 1).unwrap();
    assert_eq!((log.t(), log.q().as_flat(), log.tau().as_flat()), (&[0.0, 0.5][..], &[0.1, 0.2][..], &[-2.0, -3.0][..]));
    assert_eq!((log.line(0), log.line(1), log.line(2)), (Some(5), Some(7), None));
}

#[test]
fn empty_and_headerless_files() {
    for text in ["", "\n\n", "# only a comment\n  \n"] {
        assert_eq!(error(text, 1), LogError::Empty);
    }
    let e = error("# c\n0,1,2\n1,2,3\n", 1);
    assert_eq!(e, LogError::MissingHeader { line: 2 });
    assert_message(&e, &["line 2", "header"]);
    assert_eq!(error("t,q1,tau1\n# nothing\n", 1), LogError::NoRows { header_line: 1 });
    assert_eq!(error(TWO_JOINTS, 0), LogError::NoJoints);
}

#[test]
fn missing_columns_are_named() {
    let e = error("t,q1,q2,q3,q4,tau1,tau2,tau3\n", 4);
    assert_eq!(e, LogError::MissingColumns { line: 1, names: vec!["tau4".into()] });
    assert_message(&e, &["line 1", "missing column `tau4`;"]);
    let e = error("q1,tau1,x\n", 1);
    assert!(matches!(e, LogError::UnknownColumns { .. }), "{e:?}");
    let e = error("q1,tau1\n", 1);
    assert_message(&e, &["missing column `t`"]);
    let e = error("t,q2,tau2\n", 2);
    assert_message(&e, &["missing columns `q1`, `tau1`"]);
}

#[test]
fn unknown_columns_are_named_with_the_accepted_ones() {
    let e = error("t,q1,tau1,current1,Q1\n0,0,0,0,0\n", 1);
    assert_eq!(e, LogError::UnknownColumns { line: 1, names: vec!["current1".into(), "Q1".into()], dof: 1 });
    assert_message(
        &e,
        &["unknown columns `current1`, `Q1`", "t, q1..q1, tau1..tau1, and optionally all of qd1..qd1 and all of qdd1..qdd1"],
    );
    let e = error("t,q1,q2,tau1,tau2,qd3\n", 2);
    assert_message(&e, &["unknown column `qd3`;", "a log for 2 joints"]);
}

#[test]
fn a_log_of_another_robot_says_so() {
    let e = error("t,q1,q2,q3,tau1,tau2,tau3\n", 2);
    assert_eq!(e, LogError::JointCountMismatch { line: 1, found: 3, expected: 2 });
    assert_message(&e, &["a log of 3 joints but the robot has 2"]);
    assert_eq!(error("t,q1,tau1\n", 6), LogError::JointCountMismatch { line: 1, found: 1, expected: 6 });
}

#[test]
fn duplicate_and_empty_column_names() {
    let e = error("t,q1,tau1,q1\n", 1);
    assert_eq!(e, LogError::DuplicateColumn { line: 1, name: "q1".into(), first: 2, second: 4 });
    assert_eq!(e.column(), Some("q1"));
    assert_message(&e, &["`q1` appears twice (fields 2 and 4)"]);
    let e = error("t,q1,tau1,\n", 1);
    assert_eq!(e, LogError::EmptyColumnName { line: 1, position: 4 });
    assert_message(&e, &["field 4", "remove the extra comma"]);
}

#[test]
fn partial_groups_name_the_missing_columns() {
    let header = "t,q1,q2,q3,q4,q5,q6,tau1,tau2,tau3,tau4,tau5,tau6,qd1,qd2,qd3\n";
    let e = error(header, 6);
    assert_eq!(e, LogError::PartialGroup { line: 1, group: "qd".into(), missing: vec!["qd4".into(), "qd5".into(), "qd6".into()], dof: 6 });
    assert_message(&e, &["not `qd4`, `qd5`, `qd6`", "all of qd1..qd6 or none"]);
    let e = error("t,q1,q2,tau1,tau2,qd1,qd2,qdd2\n", 2);
    assert_message(&e, &["some qdd columns are given but not `qdd1`"]);
}

#[test]
fn rows_with_the_wrong_field_count() {
    let e = error("t,q1,tau1\n0,1,2\n1,2\n", 1);
    assert_eq!(e, LogError::FieldCount { line: 3, expected: 3, found: 2, header_line: 1 });
    assert_message(&e, &["line 3: 2 fields but the header (line 1) has 3"]);
    let e = error("t,q1,tau1\n0,1,2,\n", 1);
    assert_message(&e, &["line 2: 4 fields", "trailing comma"]);
}

#[test]
fn fields_that_are_not_finite_numbers() {
    let e = error("t,q1,tau1\n0,1,2\n1,2,abc\n", 1);
    assert_eq!(e, LogError::NotANumber { line: 3, column: "tau1".into(), text: "abc".into() });
    assert_eq!((e.line(), e.column()), (Some(3), Some("tau1")));
    assert_message(&error("t,q1,tau1\n0, ,2\n", 1), &["line 2, column `q1`: the field is empty"]);
    for bad in ["NaN", "inf", "-infinity", "1e400"] {
        let e = error(&format!("t,q1,tau1\n0,{bad},2\n"), 1);
        assert_eq!(e, LogError::NonFinite { line: 2, column: "q1".into(), text: bad.into() });
        assert_message(&e, &["line 2, column `q1`", "not a finite number"]);
    }
    let long = "x".repeat(100);
    let LogError::NotANumber { text, .. } = error(&format!("t,q1,tau1\n0,{long},2\n"), 1) else { panic!() };
    assert_eq!(text, format!("{}...", "x".repeat(40)));
    let e = JointLog::from_bytes(b"t,q1,tau1\n0,1\xff,2\n", 1).unwrap_err();
    assert_eq!((e.line(), e.column()), (Some(2), Some("q1")));
}

#[test]
fn time_must_strictly_increase() {
    let e = error("t,q1,tau1\n0,1,2\n# c\n0.1,1,2\n0.1,1,2\n", 1);
    assert_eq!(e, LogError::TimeNotIncreasing { line: 5, t: 0.1, previous_line: 4, previous: 0.1 });
    assert_message(&e, &["line 5, column `t`", "on line 4", "strictly increase"]);
    assert_eq!(error("t,q1,tau1\n1,1,2\n0.5,1,2\n", 1).line(), Some(3));
}

#[test]
fn sample_period_and_its_tolerance() {
    let log = JointLog::parse(TWO_JOINTS, 2).unwrap();
    assert!((log.sample_period(1e-9).unwrap() - 0.01).abs() < 1e-15);
    let text = "t,q1,tau1\n0,0,0\n0.010,0,0\n0.0201,0,0\n0.0300,0,0\n0.0420,0,0\n";
    let log = JointLog::parse(text, 1).unwrap();
    let e = log.sample_period(0.02).unwrap_err();
    assert!(matches!(e, LogError::NonUniformSampling { line: 6, tolerance: 0.02, .. }), "{e:?}");
    assert_message(&e, &["line 6, column `t`", "uniform sampling", "2.000 %"]);
    assert!(log.sample_period(0.2).is_ok());
    assert!(log.sample_period(f64::NAN).is_err());
    let one = JointLog::parse("t,q1,tau1\n0,0,0\n", 1).unwrap();
    assert_message(&one.sample_period(0.01).unwrap_err(), &["has 1 row but needs at least 2: a sample rate needs two samples"]);
}

#[test]
fn new_checks_like_the_reader() {
    let s = |dof, v: Vec<f64>| JointSeries::from_flat(dof, v).unwrap();
    let ok = JointLog::new(vec![0.0, 1.0], s(1, vec![0.0, 1.0]), s(1, vec![2.0, 3.0]), None, None).unwrap();
    assert_eq!(ok.line(1), Some(3));
    let e = JointLog::new(vec![0.0, 1.0], s(1, vec![0.0, 1.0]), s(2, vec![0.0; 4]), None, None).unwrap_err();
    assert_eq!(e, LogError::Shape { quantity: "tau".into(), expected: 1, found: 2, of: "joints" });
    let e = JointLog::new(vec![0.0, 1.0], s(1, vec![0.0, 1.0]), s(1, vec![0.0; 2]), Some(s(1, vec![0.0])), None).unwrap_err();
    assert_message(&e, &["qd has 1 samples, the log has 2"]);
    let e = JointLog::new(vec![0.0, 1.0], s(2, vec![0.0, 1.0, 2.0, f64::NAN]), s(2, vec![0.0; 4]), None, None).unwrap_err();
    assert_eq!((e.line(), e.column()), (Some(3), Some("q2")));
    let e = JointLog::new(vec![], s(1, vec![]), s(1, vec![]), None, None).unwrap_err();
    assert_eq!(e, LogError::NoRows { header_line: 1 });
    let e = JointLog::new(vec![0.0, f64::INFINITY], s(1, vec![0.0; 2]), s(1, vec![0.0; 2]), None, None).unwrap_err();
    assert!(matches!(&e, LogError::NonFinite { column, line: 3, .. } if column == "t"));
}

#[test]
fn written_logs_read_back_exactly() {
    let text = "t,q1,q2,tau1,tau2,qd1,qd2,qdd1,qdd2\n0,0.1,-0.2,1e-300,2,3,4,5,6\n0.001,0.30000000000000004,7,8,9,10,11,12,13\n";
    let log = JointLog::parse(text, 2).unwrap();
    let mut out = Vec::new();
    log.write_csv(&mut out).unwrap();
    let written = String::from_utf8(out).unwrap();
    assert!(written.starts_with("t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n"), "{written}");
    let again = JointLog::parse(&written, 2).unwrap();
    assert_eq!((again.t(), again.q(), again.qd(), again.qdd(), again.tau()), (log.t(), log.q(), log.qd(), log.qdd(), log.tau()));
}

#[test]
fn write_and_read_a_file() {
    let log = JointLog::parse(TWO_JOINTS, 2).unwrap();
    let path = std::env::temp_dir().join(format!("js10-identify-log-{}.csv", std::process::id()));
    log.write_file(&path).unwrap();
    let again = JointLog::read_file(&path, 2);
    std::fs::remove_file(&path).ok();
    assert_eq!(again.unwrap().q(), log.q());
    let missing = std::env::temp_dir().join("js10-identify-no-such-log.csv");
    assert!(matches!(JointLog::read_file(&missing, 2), Err(LogError::Io { .. })));
}

#[test]
fn the_writer_refuses_what_the_reader_would() {
    let layout = Layout { dof: 2, velocity: true, acceleration: false, torque: false };
    let mut w = LogWriter::new(Vec::new(), layout).unwrap();
    let row = |t, q: &'static [f64], qd: Option<&'static [f64]>| Row { t, q, qd, qdd: None, tau: None };
    w.comment("two lines\nof comment").unwrap();
    w.write_row(&row(0.0, &[1.0, 2.0], Some(&[0.0, 0.0]))).unwrap();
    let e = w.write_row(&row(0.0, &[1.0, 2.0], Some(&[0.0, 0.0]))).unwrap_err();
    assert!(matches!(e, WriteError::TimeNotIncreasing { line: 5, .. }), "{e}");
    let e = w.write_row(&row(1.0, &[1.0], Some(&[0.0, 0.0]))).unwrap_err();
    assert!(matches!(e, WriteError::Shape { quantity: "q", expected: 2, found: 1, .. }), "{e}");
    let e = w.write_row(&row(1.0, &[1.0, 2.0], None)).unwrap_err();
    assert!(matches!(e, WriteError::Layout { quantity: "qd", in_layout: true, .. }), "{e}");
    let e = w.write_row(&Row { tau: Some(&[1.0, 2.0]), ..row(1.0, &[1.0, 2.0], Some(&[0.0, 0.0])) }).unwrap_err();
    assert!(e.to_string().contains("has no tau columns"), "{e}");
    let e = w.write_row(&row(1.0, &[1.0, 2.0], Some(&[0.0, f64::NAN]))).unwrap_err();
    assert!(matches!(&e, WriteError::NonFinite { line: 5, column, .. } if column == "qd2"), "{e}");
    let e = w.write_row(&row(f64::NAN, &[1.0, 2.0], Some(&[0.0, 0.0]))).unwrap_err();
    assert!(matches!(&e, WriteError::NonFinite { column, .. } if column == "t"), "{e}");
    let text = String::from_utf8(w.finish().unwrap()).unwrap();
    assert_eq!(text, "t,q1,q2,qd1,qd2\n# two lines\n# of comment\n0e0,1e0,2e0,0e0,0e0\n");
    assert!(matches!(LogWriter::new(Vec::new(), Layout { dof: 0, ..layout }), Err(WriteError::NoJoints)));
}
