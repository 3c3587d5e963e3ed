//! The finite Fourier series trajectory, its analytic derivatives, and sampled evaluation.

use super::ExcitationError;
use crate::log::{Layout, LogWriter, Row};
use std::f64::consts::PI;
use std::io::Write;

/// The most rows [`FourierTrajectory::write_csv`] writes (a guard against a mistyped rate).
const MAX_ROWS: f64 = 1e9;

/// A periodic trajectory, per joint i:
///
/// q_i(t) = q0_i + sum_{l=1..H} [ a_il / (w_f l) sin(w_f l t) - b_il / (w_f l) cos(w_f l t) ],
///
/// with w_f = 2 pi / T (Swevers et al. 1997). The mean of q_i over a period is q0_i; a_il and
/// b_il are velocity amplitudes: qd_i(t) = sum_l [a_il cos(w_f l t) + b_il sin(w_f l t)].
///
/// ```
/// use js10_identify::excitation::FourierTrajectory;
/// let trajectory = FourierTrajectory::new(2.0, vec![0.5], vec![vec![1.0]], vec![vec![0.0]]).unwrap();
/// let s = trajectory.state(0.5); // a quarter period: sin = 1, cos = 0
/// let w = std::f64::consts::PI;
/// assert!((s.q[0] - (0.5 + 1.0 / w)).abs() < 1e-15 && s.qd[0].abs() < 1e-15 && (s.qdd[0] + w).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct FourierTrajectory {
    period: f64,
    q0: Vec<f64>,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
}

/// Positions, velocities and accelerations of every joint at one time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointState {
    /// Positions, one per joint.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Accelerations.
    pub qdd: Vec<f64>,
}

impl FourierTrajectory {
    /// A trajectory of period `period` (s) with offsets `q0` (one per joint) and coefficients
    /// `a[j][l]`, `b[j][l]` (joint j, harmonic l + 1; every joint the same number of harmonics).
    pub fn new(period: f64, q0: Vec<f64>, a: Vec<Vec<f64>>, b: Vec<Vec<f64>>) -> Result<Self, ExcitationError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ExcitationError::Period { period });
        }
        if q0.is_empty() {
            return Err(ExcitationError::NoJoints);
        }
        let harmonics = a.first().map_or(0, Vec::len);
        if harmonics == 0 {
            return Err(ExcitationError::NoHarmonics);
        }
        for (name, rows) in [("a", &a), ("b", &b)] {
            let shape = |what: String, expected, found| ExcitationError::Shape { what, expected, found };
            if rows.len() != q0.len() {
                return Err(shape(format!("{name} (rows)"), q0.len(), rows.len()));
            }
            if let Some(j) = rows.iter().position(|r| r.len() != harmonics) {
                return Err(shape(format!("{name} of joint {}", j + 1), harmonics, rows[j].len()));
            }
        }
        let trajectory = FourierTrajectory { period, q0, a, b };
        trajectory.check_finite()?;
        Ok(trajectory)
    }

    fn check_finite(&self) -> Result<(), ExcitationError> {
        if let Some(j) = self.q0.iter().position(|v| !v.is_finite()) {
            return Err(ExcitationError::NonFinite { what: format!("q0 of joint {}", j + 1) });
        }
        for (name, rows) in [("a", &self.a), ("b", &self.b)] {
            for (j, row) in rows.iter().enumerate() {
                if let Some(l) = row.iter().position(|v| !v.is_finite()) {
                    return Err(ExcitationError::NonFinite { what: format!("{name} of joint {}, harmonic {}", j + 1, l + 1) });
                }
            }
        }
        Ok(())
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.q0.len()
    }

    /// The number of harmonics H.
    pub fn harmonics(&self) -> usize {
        self.a.first().map_or(0, Vec::len)
    }

    /// The period T (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The fundamental angular frequency w_f = 2 pi / T (rad/s).
    pub fn fundamental(&self) -> f64 {
        2.0 * PI / self.period
    }

    /// The offsets q0 (the mean positions).
    pub fn q0(&self) -> &[f64] {
        &self.q0
    }

    /// The sine coefficients a[joint][harmonic - 1] (velocity amplitudes).
    pub fn a(&self) -> &[Vec<f64>] {
        &self.a
    }

    /// The cosine coefficients b[joint][harmonic - 1] (velocity amplitudes).
    pub fn b(&self) -> &[Vec<f64>] {
        &self.b
    }

    /// The state at time `t` (s).
    pub fn state(&self, t: f64) -> JointState {
        let mut state = JointState::default();
        self.state_into(t, &mut state);
        state
    }

    /// The state at time `t` (s) into `state`, which is resized to the joint count.
    pub fn state_into(&self, t: f64, state: &mut JointState) {
        let trig: Vec<(f64, f64)> = (1..=self.harmonics()).map(|l| (self.fundamental() * l as f64 * t).sin_cos()).collect();
        self.fill(&trig, state);
    }

    /// The state from the harmonics' (sin, cos) at one time.
    pub(crate) fn fill(&self, trig: &[(f64, f64)], state: &mut JointState) {
        let n = self.dof();
        for v in [&mut state.q, &mut state.qd, &mut state.qdd] {
            v.clear();
            v.resize(n, 0.0);
        }
        let wf = self.fundamental();
        for j in 0..n {
            let (mut q, mut qd, mut qdd) = (self.q0[j], 0.0, 0.0);
            for (l, ((&a, &b), &(sin, cos))) in self.a[j].iter().zip(&self.b[j]).zip(trig).enumerate() {
                let w = wf * (l + 1) as f64;
                q += (a * sin - b * cos) / w;
                qd += a * cos + b * sin;
                qdd += w * (b * cos - a * sin);
            }
            (state.q[j], state.qd[j], state.qdd[j]) = (q, qd, qdd);
        }
    }

    /// Per joint, sum_l w_l^p sqrt(a_jl^2 + b_jl^2): bounds of |q - q0| (p = -1), |qd| (p = 0),
    /// |qdd| (p = 1), and of the next derivatives.
    pub(crate) fn amplitude_sum(&self, joint: usize, power: i32) -> f64 {
        let wf = self.fundamental();
        let (Some(a), Some(b)) = (self.a.get(joint), self.b.get(joint)) else { return 0.0 };
        a.iter().zip(b).enumerate().map(|(l, (a, b))| (wf * (l + 1) as f64).powi(power) * a.hypot(*b)).sum()
    }

    /// Multiplies joint `joint`'s coefficients by `factor`: positions about q0, velocities and
    /// accelerations all scale by it.
    pub(crate) fn scale_joint(&mut self, joint: usize, factor: f64) {
        for rows in [&mut self.a, &mut self.b] {
            if let Some(row) = rows.get_mut(joint) {
                row.iter_mut().for_each(|v| *v *= factor);
            }
        }
    }

    /// Writes `t, q1..qn, qd1..qdn, qdd1..qddn` (the log format without torques) at `rate_hz`
    /// for `periods` periods: rows at t = k / rate_hz for k = 0, 1, ... while t < periods T, so
    /// the next row would start the following period.
    ///
    /// ```
    /// use js10_identify::excitation::FourierTrajectory;
    /// let trajectory = FourierTrajectory::new(1.0, vec![0.0], vec![vec![0.5]], vec![vec![0.0]]).unwrap();
    /// let mut out = Vec::new();
    /// trajectory.write_csv(&mut out, 100.0, 2).unwrap();
    /// let text = String::from_utf8(out).unwrap();
    /// assert!(text.lines().any(|l| l == "t,q1,qd1,qdd1"));
    /// assert_eq!(text.lines().filter(|l| !l.starts_with('#')).count(), 1 + 200);
    /// ```
    pub fn write_csv<W: Write>(&self, out: W, rate_hz: f64, periods: usize) -> Result<(), ExcitationError> {
        let rows = self.row_count(rate_hz, periods)?;
        let layout = Layout { dof: self.dof(), velocity: true, acceleration: true, torque: false };
        let mut writer = LogWriter::new(out, layout)?;
        writer.comment(&format!(
            "Fourier excitation: period {} s, {} harmonics, {periods} periods at {rate_hz} Hz",
            self.period,
            self.harmonics()
        ))?;
        let mut state = JointState::default();
        for k in 0..rows {
            let t = k as f64 / rate_hz;
            self.state_into(t, &mut state);
            writer.write_row(&Row { t, q: &state.q, qd: Some(&state.qd), qdd: Some(&state.qdd), tau: None })?;
        }
        writer.finish()?;
        Ok(())
    }

    fn row_count(&self, rate_hz: f64, periods: usize) -> Result<usize, ExcitationError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            let requirement = "the sample rate must be a positive finite number (Hz)".to_string();
            return Err(ExcitationError::Option { name: "rate_hz", value: rate_hz.to_string(), requirement });
        }
        if periods == 0 {
            return Err(ExcitationError::Option { name: "periods", value: "0".into(), requirement: "write at least one period".into() });
        }
        let rows = (periods as f64 * self.period * rate_hz).round();
        if !(1.0..=MAX_ROWS).contains(&rows) {
            let requirement = format!("periods x period x rate gives {rows} rows; it must be between 1 and {MAX_ROWS:e}");
            return Err(ExcitationError::Option { name: "rate_hz", value: rate_hz.to_string(), requirement });
        }
        Ok(rows as usize)
    }
}

/// The harmonics' (sin, cos) at `points` equally spaced times over one period, computed once
/// for the many trajectories an optimizer evaluates.
pub(crate) struct Grid {
    times: Vec<f64>,
    trig: Vec<(f64, f64)>,
    harmonics: usize,
}

impl Grid {
    pub(crate) fn new(period: f64, harmonics: usize, points: usize) -> Self {
        let times: Vec<f64> = (0..points).map(|k| k as f64 * period / points as f64).collect();
        let wf = 2.0 * PI / period;
        let trig = times.iter().flat_map(|&t| (1..=harmonics).map(move |l| (wf * l as f64 * t).sin_cos())).collect();
        Grid { times, trig, harmonics }
    }

    pub(crate) fn len(&self) -> usize {
        self.times.len()
    }

    /// The spacing of the points.
    pub(crate) fn step(&self, period: f64) -> f64 {
        period / self.times.len().max(1) as f64
    }

    /// Time of point `k`, and the harmonics' (sin, cos) there.
    pub(crate) fn point(&self, k: usize) -> (f64, &[(f64, f64)]) {
        let h = self.harmonics;
        (self.times.get(k).copied().unwrap_or(0.0), self.trig.get(k * h..(k + 1) * h).unwrap_or_default())
    }
}
