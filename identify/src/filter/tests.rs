use super::*;
use crate::JointSeries;
use crate::log::{JointLog, LogError};
use std::f64::consts::PI;

const FS: f64 = 1000.0;

/// A 1-joint log of `n` samples at `FS` with q = `q(t)`, tau = `tau(t)`.
fn log_of(n: usize, q: impl Fn(f64) -> f64, tau: impl Fn(f64) -> f64) -> JointLog {
    let t: Vec<f64> = (0..n).map(|k| k as f64 / FS).collect();
    let series = |f: &dyn Fn(f64) -> f64| JointSeries::from_flat(1, t.iter().map(|&t| f(t)).collect()).unwrap();
    JointLog::new(t.clone(), series(&q), series(&tau), None, None).unwrap()
}

/// The amplitude and phase of the `f_hz` component of `x` sampled at `t`, by least squares on
/// sin and cos over whole periods.
fn amplitude_and_phase(t: &[f64], x: impl Iterator<Item = f64>, f_hz: f64) -> (f64, f64) {
    let w = 2.0 * PI * f_hz;
    let (mut s, mut c) = (0.0, 0.0);
    for (&t, x) in t.iter().zip(x) {
        s += x * (w * t).sin();
        c += x * (w * t).cos();
    }
    let (s, c) = (2.0 * s / t.len() as f64, 2.0 * c / t.len() as f64);
    (s.hypot(c), c.atan2(s))
}

#[test]
fn sines_well_below_the_cutoff_pass_unchanged_without_phase_shift() {
    for order in [Order::Two, Order::Four] {
        let filter = ZeroPhaseFilter::butterworth(order, 20.0, FS).unwrap();
        for f in [0.5, 1.0, 2.0] {
            let n = 10_000;
            let x: Vec<f64> = (0..n).map(|k| (2.0 * PI * f * k as f64 / FS).sin()).collect();
            let y = filter.apply(&x).unwrap();
            let edge = filter.edge_samples();
            // Whole periods inside the trimmed range, for the fit.
            let samples_per_period = (FS / f) as usize;
            let start = edge.div_ceil(samples_per_period) * samples_per_period;
            let end = start + (n - edge - start) / samples_per_period * samples_per_period;
            let t: Vec<f64> = (start..end).map(|k| k as f64 / FS).collect();
            let (amplitude, phase) = amplitude_and_phase(&t, y[start..end].iter().copied(), f);
            assert!((amplitude - 1.0).abs() < 1e-3, "{order:?} {f} Hz: amplitude {amplitude}");
            assert!(phase.abs() < 1e-6, "{order:?} {f} Hz: phase {phase}");
            let worst = (edge..n - edge).map(|k| (y[k] - x[k]).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-3, "{order:?} {f} Hz: worst sample error {worst}");
        }
    }
}

#[test]
fn the_cutoff_is_the_zero_phase_minus_3_db_point() {
    for order in [Order::Two, Order::Four] {
        let filter = ZeroPhaseFilter::butterworth(order, 25.0, FS).unwrap();
        assert!((filter.gain(25.0) - 0.5f64.sqrt()).abs() < 1e-12, "{order:?}");
        // Measured on a sine at the cutoff, away from the ends.
        let n = 4000;
        let x: Vec<f64> = (0..n).map(|k| (2.0 * PI * 25.0 * k as f64 / FS).sin()).collect();
        let y = filter.apply(&x).unwrap();
        let t: Vec<f64> = (1000..3000).map(|k| k as f64 / FS).collect();
        let (amplitude, phase) = amplitude_and_phase(&t, y[1000..3000].iter().copied(), 25.0);
        assert!((amplitude - 0.5f64.sqrt()).abs() < 1e-6, "{order:?}: {amplitude}");
        assert!(phase.abs() < 1e-9);
        // The single-pass convention: -3 dB per pass, -6 dB overall.
        let single = ZeroPhaseFilter::new(order, 25.0, FS, CutoffPoint::SinglePass).unwrap();
        assert!((single.gain(25.0) - 0.5).abs() < 1e-12);
        assert!(single.gain(100.0) < filter.gain(100.0));
    }
}

/// The largest |x[k]| for k in `range`.
fn worst(x: &[f64], range: std::ops::Range<usize>) -> f64 {
    x[range].iter().map(|v| v.abs()).fold(0.0, f64::max)
}

#[test]
fn signals_above_the_cutoff_are_removed_and_the_edges_are_bounded() {
    let filter = ZeroPhaseFilter::butterworth(Order::Four, 10.0, FS).unwrap();
    assert!(filter.gain(200.0) < 1e-10);
    let (n, edge) = (3000, filter.edge_samples());
    // Ends at 0 and at -0.95: the reflection through -0.95 is a step the filter sees.
    let x: Vec<f64> = (0..n).map(|k| (2.0 * PI * 200.0 * k as f64 / FS).sin()).collect();
    let y = filter.apply(&x).unwrap();
    // What is left of the reflected step (twice the end's offset) is 1e-3 of it at the trimming
    // boundary, 1e-9 three edges in; then the stop band's own gain.
    let step = 2.0 * x[n - 1].abs();
    assert!(worst(&y, edge..n - edge) < 1e-3 * step, "{}", worst(&y, edge..n - edge));
    assert!(worst(&y, 3 * edge..n - 3 * edge) < 1e-9 * step + filter.gain(200.0));
    assert!(worst(&y, 0..n) > 1e-2, "the edge effect this test bounds is there");
}

#[test]
fn constants_stay_exact_up_to_the_ends_and_ramps_inside_the_trimmed_range() {
    let filter = ZeroPhaseFilter::butterworth(Order::Four, 5.0, FS).unwrap();
    let n = 2 * filter.edge_samples() + 5;
    let constant = filter.apply(&vec![-3.25; n]).unwrap();
    // Exact but for rounding, which the feedback of a low cutoff amplifies (about 1e3 eps here).
    assert!(constant.iter().all(|v| (v + 3.25).abs() < 1e-11), "{:?}", &constant[..5]);
    let ramp: Vec<f64> = (0..n).map(|k| 0.5 + 2.0 * k as f64 / FS).collect();
    let error: Vec<f64> = ramp.iter().zip(filter.apply(&ramp).unwrap()).map(|(a, b)| a - b).collect();
    // The level-only initial state lags a ramp by slope x delay (about 0.1 here); the padding
    // lets that decay by 1e-3 before the data starts.
    let edge = filter.edge_samples();
    assert!(worst(&error, 0..n) < 1e-4, "{}", worst(&error, 0..n));
    assert!(worst(&error, edge..n - edge) < 1e-6, "{}", worst(&error, edge..n - edge));
    let log = log_of(n, |_| 0.7, |_| -1.5);
    let s = prepare(&log, 5.0).unwrap();
    assert!(s.q().iter().all(|q| (q[0] - 0.7).abs() < 1e-11));
    assert!(s.tau().iter().all(|tau| (tau[0] + 1.5).abs() < 1e-11));
    assert!(s.qd().iter().chain(s.qdd().iter()).all(|v| v[0].abs() < 1e-6));
}

#[test]
fn derivatives_of_a_sine_match_the_analytic_ones() {
    // q = sin(w t) at 1 kHz with a 20 Hz cutoff: the differences' errors, (w h)^2 / 6 and
    // (w h)^2 / 12 relative, are below 1e-4; the filter's gain error at 1.5 Hz is 1e-10.
    let w = 2.0 * PI * 1.5;
    let s = prepare(&log_of(5000, |t| (w * t).sin(), |t| (w * t).cos()), 20.0).unwrap();
    assert_eq!((s.qd_origin(), s.qdd_origin()), (Origin::FromPosition, Origin::FromPosition));
    for (k, &t) in s.t().iter().enumerate() {
        let (qd, qdd) = (s.qd().at(k).unwrap()[0], s.qdd().at(k).unwrap()[0]);
        assert!((qd - w * (w * t).cos()).abs() < 1e-4 * w, "t = {t}: qd {qd}");
        assert!((qdd + w * w * (w * t).sin()).abs() < 1e-3 * w * w, "t = {t}: qdd {qdd}");
        assert!((s.tau().at(k).unwrap()[0] - (w * t).cos()).abs() < 1e-4);
    }
}

#[test]
fn logged_derivatives_are_filtered_and_used() {
    let w = 2.0 * PI;
    let n = 3000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / FS).collect();
    let of = |f: &dyn Fn(f64) -> f64| JointSeries::from_flat(1, t.iter().map(|&t| f(t)).collect()).unwrap();
    // The logged velocity carries a 300 Hz ripple (0.1 rad/s) that the filter must remove; its
    // end offset leaves at most 1e-3 of it at the trimming boundary.
    let qd = of(&|t| w * (w * t).cos() + 0.1 * (2.0 * PI * 300.0 * t).sin());
    let qdd = of(&|t| -w * w * (w * t).sin());
    let log = JointLog::new(t.clone(), of(&|t| (w * t).sin()), of(&|_| 0.0), Some(qd), Some(qdd)).unwrap();
    let s = prepare(&log, 20.0).unwrap();
    assert_eq!((s.qd_origin(), s.qdd_origin()), (Origin::Logged, Origin::Logged));
    let error: Vec<f64> = s.t().iter().zip(s.qd().iter()).map(|(t, qd)| qd[0] - w * (w * t).cos()).collect();
    assert!(worst(&error, 0..error.len()) < 1e-4, "{}", worst(&error, 0..error.len()));
    assert!(worst(&error, 200..error.len() - 200) < 1e-6);
    let clean_qd = of(&|t| w * (w * t).cos());
    let only_qd = JointLog::new(t.clone(), of(&|t| (w * t).sin()), of(&|_| 0.0), Some(clean_qd), None).unwrap();
    let s = prepare(&only_qd, 20.0).unwrap();
    assert_eq!((s.qd_origin(), s.qdd_origin()), (Origin::Logged, Origin::FromLoggedVelocity));
    for (k, &t) in s.t().iter().enumerate() {
        assert!((s.qdd().at(k).unwrap()[0] + w * w * (w * t).sin()).abs() < 1e-4 * w * w);
    }
}

#[test]
fn trimming_is_reported_and_indexes_the_log() {
    let log = log_of(1000, |t| t, |t| t);
    let s = prepare(&log, 50.0).unwrap();
    let (start, end) = s.trimmed();
    assert_eq!((start, end), (s.filter().edge_samples(), s.filter().edge_samples()));
    assert_eq!(s.len(), 1000 - start - end);
    assert_eq!(s.t()[0], log.t()[s.log_index(0)]);
    assert_eq!(s.dof(), 1);
    assert!((s.sample_period() - 1e-3).abs() < 1e-15);
    assert!(s.require_samples(s.len(), "fine").is_ok());
    let e = s.require_samples(2000, "identifying 4 parameters needs more samples than parameters").unwrap_err();
    assert!(matches!(e, LogError::TooFewRows { rows: 1000, .. }), "{e:?}");
    assert!(e.to_string().contains(&format!("filtering trims {start} rows at each end")), "{e}");
}

#[test]
fn errors_name_the_problem_and_the_fix() {
    let log = log_of(1000, |t| t, |t| t);
    let e = prepare(&log, 500.0).unwrap_err();
    assert!(matches!(e, FilterError::Cutoff { nyquist_hz, .. } if (nyquist_hz - 500.0).abs() < 1e-6), "{e:?}");
    assert!(prepare(&log, 0.0).is_err());
    let e = prepare(&log, 0.5).unwrap_err();
    let FilterError::Log(LogError::TooFewRows { rows: 1000, needed, reason }) = &e else { panic!("{e:?}") };
    assert!(*needed > 1000 && reason.contains("each end"), "{e}");
    assert!(e.to_string().contains("record a longer log"), "{e}");
    let mut text = String::from("t,q1,tau1\n");
    for k in 0..200 {
        let t = if k < 100 { k as f64 } else { k as f64 + 0.5 } * 1e-3;
        text += &format!("{t},0,0\n");
    }
    let e = prepare(&JointLog::parse(&text, 1).unwrap(), 50.0).unwrap_err();
    assert!(matches!(e, FilterError::Log(LogError::NonUniformSampling { line: 102, .. })), "{e:?}");
}

#[test]
fn several_joints_are_filtered_independently() {
    let n = 2000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / FS).collect();
    let q = JointSeries::from_flat(2, t.iter().flat_map(|&t| [t.sin(), 3.0 * (2.0 * t).cos()]).collect()).unwrap();
    let tau = JointSeries::from_flat(2, vec![1.0; 2 * n]).unwrap();
    let s = prepare(&JointLog::new(t, q, tau, None, None).unwrap(), 30.0).unwrap();
    for (k, &t) in s.t().iter().enumerate() {
        let qd = s.qd().at(k).unwrap();
        assert!((qd[0] - t.cos()).abs() < 1e-5 && (qd[1] + 6.0 * (2.0 * t).sin()).abs() < 1e-4, "{t}: {qd:?}");
    }
}
