//! The wrist force/torque sensor and impact detection.

use nalgebra::{Vector3, Vector6};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::f64::consts::TAU;

/// A six-axis force/torque sensor at the wrist: it reads the wrench the end effector exerts on
/// the environment (N; N m at the end-effector point, base axes), plus white Gaussian noise, then
/// a first-order low-pass filter. Deterministic for a given seed.
#[derive(Clone, Debug)]
pub struct WristSensor {
    /// Noise standard deviation of the forces (N) and of the moments (N m).
    noise: (f64, f64),
    /// The low-pass filter's cutoff (Hz); None: unfiltered.
    cutoff: Option<f64>,
    rng: SmallRng,
    filtered: Option<Vector6<f64>>,
    /// An injected fault, and the last sample delivered with its age (periods).
    fault: Option<SensorFault>,
    last: (Vector6<f64>, u32),
}

/// A sensor failure to inject.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorFault {
    /// No new samples: the driver repeats the last one, older by one period each read.
    Dropout,
    /// Samples arrive but hold NaN (a corrupted packet).
    NotANumber,
}

impl WristSensor {
    /// A perfect sensor: no noise, no filter.
    pub fn ideal() -> Self {
        WristSensor {
            noise: (0.0, 0.0),
            cutoff: None,
            rng: SmallRng::seed_from_u64(0),
            filtered: None,
            fault: None,
            last: (Vector6::zeros(), 0),
        }
    }

    /// Noise `force_noise` N and `moment_noise` N m (standard deviations), a low-pass filter at
    /// `cutoff` Hz, pseudo-random numbers from `seed`. `None` if a value is negative, not finite,
    /// or the cutoff is not positive.
    pub fn new(force_noise: f64, moment_noise: f64, cutoff: Option<f64>, seed: u64) -> Option<Self> {
        let ok = |x: f64| x.is_finite() && x >= 0.0;
        if !ok(force_noise) || !ok(moment_noise) || cutoff.is_some_and(|c| !(c.is_finite() && c > 0.0)) {
            return None;
        }
        Some(WristSensor {
            noise: (force_noise, moment_noise),
            cutoff,
            rng: SmallRng::seed_from_u64(seed),
            filtered: None,
            fault: None,
            last: (Vector6::zeros(), 0),
        })
    }

    /// Starts (`Some`) or ends (`None`) an injected fault.
    pub fn inject(&mut self, fault: Option<SensorFault>) {
        self.fault = fault;
    }

    /// One sample of the true contact `wrench`, `dt` s after the previous one, with its age in
    /// periods (0: taken now). An injected fault changes what is delivered.
    pub fn sample(&mut self, wrench: &Vector6<f64>, dt: f64) -> (Vector6<f64>, u32) {
        self.last = match self.fault {
            None => (self.read(wrench, dt), 0),
            Some(SensorFault::Dropout) => (self.last.0, self.last.1.saturating_add(1)),
            Some(SensorFault::NotANumber) => (Vector6::repeat(f64::NAN), 0),
        };
        self.last
    }

    /// One reading of the true contact `wrench`, `dt` s after the previous one.
    pub fn read(&mut self, wrench: &Vector6<f64>, dt: f64) -> Vector6<f64> {
        let mut raw = *wrench;
        for (i, x) in raw.iter_mut().enumerate() {
            let sigma = if i < 3 { self.noise.0 } else { self.noise.1 };
            if sigma > 0.0 {
                *x += sigma * gaussian(&mut self.rng);
            }
        }
        let Some(cutoff) = self.cutoff else { return raw };
        // Exact discretization of 1 / (1 + s / (2 pi fc)) for a held input.
        let alpha = 1.0 - (-TAU * cutoff * dt.max(0.0)).exp();
        let y = match self.filtered {
            Some(previous) => previous + alpha * (raw - previous),
            None => raw,
        };
        self.filtered = Some(y);
        y
    }
}

/// A standard normal number (Box-Muller).
fn gaussian(rng: &mut SmallRng) -> f64 {
    let u1: f64 = 1.0 - rng.r#gen::<f64>(); // (0, 1]: ln is finite
    let u2: f64 = rng.r#gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// Detects an impact when the measured contact force exceeds a threshold, and estimates the
/// surface normal from the force's direction at that moment (frictionless contact: the force is
/// along the normal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactDetector {
    threshold: f64,
    impact: Option<Impact>,
}

/// What the detector saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// When (s).
    pub time: f64,
    /// The outward surface normal: opposite to the force the end effector exerts.
    pub normal: Vector3<f64>,
    /// The force magnitude that triggered it (N).
    pub force: f64,
}

impl ImpactDetector {
    /// `None` unless `threshold` (N) is finite and positive.
    pub fn new(threshold: f64) -> Option<Self> {
        (threshold.is_finite() && threshold > 0.0).then_some(ImpactDetector { threshold, impact: None })
    }

    /// Feeds one reading; returns the impact the first time the force exceeds the threshold.
    pub fn update(&mut self, time: f64, wrench: &Vector6<f64>) -> Option<Impact> {
        if self.impact.is_some() {
            return None;
        }
        let force = wrench.fixed_rows::<3>(0).into_owned();
        let magnitude = force.norm();
        if magnitude.is_finite() && magnitude > self.threshold {
            let impact = Impact { time, normal: -force / magnitude, force: magnitude };
            self.impact = Some(impact);
            return Some(impact);
        }
        None
    }

    pub fn impact(&self) -> Option<&Impact> {
        self.impact.as_ref()
    }

    pub fn threshold(&self) -> f64 {
        self.threshold
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_sensor_reads_the_truth() {
        let w = Vector6::new(1.0, -2.0, 3.0, 0.1, 0.2, 0.3);
        assert_eq!(WristSensor::ideal().read(&w, 1e-3), w);
    }

    #[test]
    fn noise_has_the_requested_spread() {
        let mut s = WristSensor::new(0.5, 0.01, None, 7).unwrap();
        let n = 20_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let x = s.read(&Vector6::zeros(), 1e-3)[0];
            sum += x;
            sum2 += x * x;
        }
        let (mean, var) = (sum / n as f64, sum2 / n as f64 - (sum / n as f64).powi(2));
        assert!(mean.abs() < 0.02 && (var.sqrt() - 0.5).abs() < 0.02, "mean {mean}, sd {}", var.sqrt());
    }

    #[test]
    fn low_pass_filter_has_its_time_constant() {
        let mut s = WristSensor::new(0.0, 0.0, Some(10.0), 0).unwrap();
        s.read(&Vector6::zeros(), 1e-3);
        let step = Vector6::repeat(1.0);
        let tau = 1.0 / (TAU * 10.0);
        let steps = (tau / 1e-3).round() as usize;
        let mut y = Vector6::zeros();
        for _ in 0..steps {
            y = s.read(&step, 1e-3);
        }
        let expected = 1.0 - (-(steps as f64) * 1e-3 / tau).exp();
        assert!((y[0] - expected).abs() < 1e-12, "{} vs {expected}", y[0]);
    }

    #[test]
    fn injected_faults_change_the_samples() {
        let mut s = WristSensor::ideal();
        let w = Vector6::repeat(2.0);
        assert_eq!(s.sample(&w, 1e-3), (w, 0));
        s.inject(Some(SensorFault::Dropout));
        assert_eq!(s.sample(&(w * 3.0), 1e-3), (w, 1));
        assert_eq!(s.sample(&(w * 3.0), 1e-3), (w, 2));
        s.inject(Some(SensorFault::NotANumber));
        assert!(s.sample(&w, 1e-3).0.iter().all(|x| x.is_nan()));
        s.inject(None);
        assert_eq!(s.sample(&(w * 3.0), 1e-3), (w * 3.0, 0));
    }

    #[test]
    fn invalid_sensor_parameters_are_rejected() {
        assert!(WristSensor::new(-1.0, 0.0, None, 0).is_none());
        assert!(WristSensor::new(0.0, f64::NAN, None, 0).is_none());
        assert!(WristSensor::new(0.0, 0.0, Some(0.0), 0).is_none());
    }

    #[test]
    fn impact_is_detected_once_with_the_normal() {
        let mut d = ImpactDetector::new(2.0).unwrap();
        assert!(d.update(0.1, &Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0)).is_none());
        let hit = d.update(0.2, &Vector6::new(3.0, 0.0, -4.0, 0.0, 0.0, 0.0)).unwrap();
        assert_eq!(hit.time, 0.2);
        assert!((hit.normal - Vector3::new(-0.6, 0.0, 0.8)).norm() < 1e-15 && hit.force == 5.0);
        assert!(d.update(0.3, &Vector6::repeat(10.0)).is_none());
        assert_eq!(d.impact().unwrap().time, 0.2);
        assert!(ImpactDetector::new(0.0).is_none() && ImpactDetector::new(f64::INFINITY).is_none());
    }
}
