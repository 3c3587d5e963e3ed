//! The data side end to end on a 2-link planar arm: an optimized excitation is "executed"
//! (torques from the closed-form regressor and known parameters, optionally with noise),
//! logged, written and read back as CSV, filtered and differentiated; least squares on the
//! prepared samples must recover the parameters.

use js10_identify::JointSeries;
use js10_identify::excitation::{Excitation, JointLimits, OptimizeOptions, optimize};
use js10_identify::filter::{Samples, prepare};
use js10_identify::log::JointLog;
use nalgebra::{DMatrix, DVector};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// Base parameters: I1 + m2 l1^2, I2, m2 l1 c2, m1 c1 + m2 l1, m2 c2, fv1, fv2.
const BETA: [f64; 7] = [1.2, 0.35, 0.4, 6.0, 1.1, 0.8, 0.5];
const RATE_HZ: f64 = 500.0;

/// The planar 2R arm in a vertical plane (l1 = 1, g = 9.81) with viscous friction.
fn regressor(q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<Vec<f64>> {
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

fn torque(q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    regressor(q, qd, qdd).iter().map(|row| row.iter().zip(BETA).map(|(y, b)| y * b).sum()).collect()
}

fn excitation() -> Excitation {
    let limits = [
        JointLimits::new().position(-1.5, 1.5).velocity(2.0).acceleration(8.0),
        JointLimits::new().position(-2.0, 2.0).velocity(2.5).acceleration(10.0),
    ];
    let options = OptimizeOptions { samples: 40, restarts: 2, evaluations: 800, ..Default::default() };
    optimize(2, 6.0, 3, &limits, regressor, &options).unwrap()
}

/// Three periods at `RATE_HZ`, with Gaussian-ish noise of `q_noise` on q and `tau_noise` on tau,
/// through the CSV format and back.
fn logged(excitation: &Excitation, q_noise: f64, tau_noise: f64) -> JointLog {
    let trajectory = &excitation.trajectory;
    let mut rng = SmallRng::seed_from_u64(11);
    // Sum of 4 uniforms: unit variance, close enough to Gaussian for a test.
    let mut noise = |sigma: f64| sigma * (0..4).map(|_| rng.gen_range(-1.0..1.0)).sum::<f64>() * (3.0f64 / 4.0).sqrt();
    let rows = (3.0 * trajectory.period() * RATE_HZ) as usize;
    let (mut t, mut q, mut tau) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..rows {
        let time = k as f64 / RATE_HZ;
        let s = trajectory.state(time);
        t.push(time);
        tau.extend(torque(&s.q, &s.qd, &s.qdd).into_iter().map(|v| v + noise(tau_noise)));
        q.extend(s.q.iter().map(|v| v + noise(q_noise)));
    }
    let log = JointLog::new(t, JointSeries::from_flat(2, q).unwrap(), JointSeries::from_flat(2, tau).unwrap(), None, None).unwrap();
    let mut csv = Vec::new();
    log.write_csv(&mut csv).unwrap();
    JointLog::from_bytes(&csv, 2).unwrap()
}

/// Least squares on the stacked regressor of the prepared samples.
fn estimate(samples: &Samples) -> Vec<f64> {
    let (mut y, mut tau) = (Vec::new(), Vec::new());
    for k in 0..samples.len() {
        let (q, qd, qdd) = (samples.q().at(k).unwrap(), samples.qd().at(k).unwrap(), samples.qdd().at(k).unwrap());
        regressor(q, qd, qdd).iter().for_each(|row| y.extend_from_slice(row));
        tau.extend_from_slice(samples.tau().at(k).unwrap());
    }
    let y = DMatrix::from_row_slice(tau.len(), BETA.len(), &y);
    y.svd(true, true).solve(&DVector::from_vec(tau), 1e-12).unwrap().iter().copied().collect()
}

fn relative_errors(estimate: &[f64]) -> Vec<f64> {
    estimate.iter().zip(BETA).map(|(e, b)| (e - b).abs() / b.abs()).collect()
}

#[test]
fn noise_free_logs_give_the_parameters_to_1e_5() {
    let excitation = excitation();
    let log = logged(&excitation, 0.0, 0.0);
    // The highest harmonic is 3 / 6 s = 0.5 Hz; a 4 Hz cutoff leaves it untouched.
    let samples = prepare(&log, 4.0).unwrap();
    // Inside, the differences' own error: (w h)^2 / 6 of qd and / 12 of qdd for the 0.5 Hz
    // harmonic at 500 Hz, 7e-6 and 3e-6 relative. Within an edge of the ends, what is left of the
    // reflection (the curvature flips sign there): below 1e-3 of the acceleration.
    let edge = samples.filter().edge_samples();
    for (k, &t) in samples.t().iter().enumerate() {
        let s = excitation.trajectory.state(t);
        let (qd_tolerance, qdd_tolerance) = if k < edge || k + edge >= samples.len() { (1e-4, 3e-3) } else { (3e-5, 3e-5) };
        for j in 0..2 {
            let (qd, qdd) = (samples.qd().at(k).unwrap()[j], samples.qdd().at(k).unwrap()[j]);
            assert!((qd - s.qd[j]).abs() < qd_tolerance, "t = {t}, joint {j}: qd {qd} vs {}", s.qd[j]);
            assert!((qdd - s.qdd[j]).abs() < qdd_tolerance, "t = {t}, joint {j}: qdd {qdd} vs {}", s.qdd[j]);
        }
    }
    let errors = relative_errors(&estimate(&samples));
    assert!(errors.iter().all(|e| *e < 1e-5), "{errors:?}");
}

#[test]
fn noisy_logs_give_the_parameters_to_1_percent() {
    let excitation = excitation();
    // Encoder-like position noise and torque noise of about 1 % of the peak torque.
    let log = logged(&excitation, 1e-4, 0.1);
    let samples = prepare(&log, 4.0).unwrap();
    let errors = relative_errors(&estimate(&samples));
    assert!(errors.iter().all(|e| *e < 0.01), "{errors:?}");
}
