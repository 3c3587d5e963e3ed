//! The zero-phase (forward-backward) Butterworth filter with reflection padding.

use super::FilterError;
use super::butterworth::{Biquad, CutoffPoint, Order, prewarp, sections, zero_phase_factor};
use std::f64::consts::PI;

/// How far the impulse response must decay before samples near an edge count as reliable.
const EDGE_DECAY: f64 = 1e-3;

/// A Butterworth low-pass applied forward and backward: no phase shift, squared magnitude.
///
/// Each end is padded by `edge` samples reflected through the end value (odd reflection, which
/// continues the signal's value and slope), and every section starts in the steady state of the
/// first padded value, so a constant comes out constant. `edge` is the number of samples over
/// which the slowest pole decays by 1e-3 (at least 3 (2 sections + 1), as SciPy's `sosfiltfilt`
/// pads): within that distance of either end the reflection still shows (a change of curvature,
/// or of level for a signal whose end value is off its local mean, as noise makes it), beyond
/// it less than 1e-3 of it is left.
///
/// ```
/// use js10_identify::filter::{Order, ZeroPhaseFilter};
/// let filter = ZeroPhaseFilter::butterworth(Order::Four, 10.0, 1000.0).unwrap();
/// assert!((filter.gain(10.0) - 0.5f64.sqrt()).abs() < 1e-12); // -3 dB at the cutoff
/// let constant = filter.apply(&vec![1.5; 600]).unwrap();
/// assert!(constant.iter().all(|v| (v - 1.5).abs() < 1e-12));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ZeroPhaseFilter {
    order: Order,
    cutoff_hz: f64,
    sample_rate_hz: f64,
    point: CutoffPoint,
    sections: Vec<Biquad>,
    edge: usize,
}

impl ZeroPhaseFilter {
    /// A zero-phase Butterworth low-pass whose forward-backward response is -3 dB at
    /// `cutoff_hz`, for samples at `sample_rate_hz`.
    pub fn butterworth(order: Order, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self, FilterError> {
        Self::new(order, cutoff_hz, sample_rate_hz, CutoffPoint::ZeroPhase)
    }

    /// As [`butterworth`](Self::butterworth), with the cutoff's meaning chosen by `point`.
    /// Errors if the rate is not finite and positive or the cutoff is not strictly between 0
    /// and the Nyquist frequency.
    ///
    /// ```
    /// use js10_identify::filter::{CutoffPoint, Order, ZeroPhaseFilter};
    /// let filter = ZeroPhaseFilter::new(Order::Two, 10.0, 1000.0, CutoffPoint::SinglePass).unwrap();
    /// assert!((filter.gain(10.0) - 0.5).abs() < 1e-12); // -6 dB: two passes of -3 dB
    /// let error = ZeroPhaseFilter::new(Order::Two, 600.0, 1000.0, CutoffPoint::SinglePass).unwrap_err();
    /// assert!(error.to_string().contains("between 0 and the Nyquist frequency 500 Hz"));
    /// ```
    pub fn new(order: Order, cutoff_hz: f64, sample_rate_hz: f64, point: CutoffPoint) -> Result<Self, FilterError> {
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(FilterError::SampleRate { sample_rate_hz });
        }
        let nyquist_hz = sample_rate_hz / 2.0;
        if !(cutoff_hz > 0.0 && cutoff_hz < nyquist_hz) {
            return Err(FilterError::Cutoff { cutoff_hz, nyquist_hz });
        }
        let factor = match point {
            CutoffPoint::ZeroPhase => zero_phase_factor(order),
            CutoffPoint::SinglePass => 1.0,
        };
        let sections = sections(order, prewarp(cutoff_hz, sample_rate_hz) * factor);
        let edge = edge_samples(&sections);
        Ok(ZeroPhaseFilter { order, cutoff_hz, sample_rate_hz, point, sections, edge })
    }

    /// The order of one pass.
    pub fn order(&self) -> Order {
        self.order
    }

    /// The cutoff frequency (Hz), in the sense of [`cutoff_point`](Self::cutoff_point).
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Which -3 dB point the cutoff is.
    pub fn cutoff_point(&self) -> CutoffPoint {
        self.point
    }

    /// The sample rate (Hz) the filter was designed for.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Samples padded at each end, and the number within which the padding still shows.
    pub fn edge_samples(&self) -> usize {
        self.edge
    }

    /// The forward-backward magnitude response at `frequency_hz`: real, no phase.
    pub fn gain(&self, frequency_hz: f64) -> f64 {
        let w = 2.0 * PI * frequency_hz / self.sample_rate_hz;
        self.sections.iter().map(|s| s.magnitude(w)).product::<f64>().powi(2)
    }

    /// The filtered signal, as long as `x`. Needs more than [`edge_samples`](Self::edge_samples)
    /// samples (the reflection reaches that far in). Non-finite input gives non-finite output.
    pub fn apply(&self, x: &[f64]) -> Result<Vec<f64>, FilterError> {
        let pad = self.edge;
        if x.len() <= pad {
            let reason = format!("the filter reflects {pad} samples at each end");
            return Err(FilterError::TooShort { samples: x.len(), needed: pad.saturating_add(1), reason });
        }
        let mut padded = odd_extension(x, pad);
        self.forward(&mut padded);
        padded.reverse();
        self.forward(&mut padded);
        padded.reverse();
        Ok(padded[pad..pad + x.len()].to_vec())
    }

    /// One pass through the sections, each starting in the steady state of its first input.
    fn forward(&self, x: &mut [f64]) {
        for section in &self.sections {
            let state = section.steady_state(x.first().copied().unwrap_or(0.0));
            section.run(x, state);
        }
    }
}

/// `x` with `pad` samples before and after, reflected through the end values:
/// x[-i] = 2 x[0] - x[i]. Needs `pad < x.len()`.
fn odd_extension(x: &[f64], pad: usize) -> Vec<f64> {
    let (Some(&first), Some(&last)) = (x.first(), x.last()) else { return Vec::new() };
    let before = x[1..=pad].iter().rev().map(|v| 2.0 * first - v);
    let after = x[x.len() - 1 - pad..x.len() - 1].iter().rev().map(|v| 2.0 * last - v);
    before.chain(x.iter().copied()).chain(after).collect()
}

/// The samples over which the slowest pole decays by [`EDGE_DECAY`]; at least 3 (2 sections + 1).
fn edge_samples(sections: &[Biquad]) -> usize {
    let radius = sections.iter().map(Biquad::pole_radius).fold(0.0, f64::max);
    // A cutoff too low to represent puts a pole on the unit circle: no log is long enough.
    if radius.is_nan() || radius >= 1.0 {
        return usize::MAX;
    }
    // A float-to-int cast saturates.
    let decay = (EDGE_DECAY.ln() / radius.ln()).ceil() as usize;
    decay.max(3 * (2 * sections.len() + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_extension_reflects_through_the_end_values() {
        let x = [1.0, 2.0, 4.0, 7.0];
        assert_eq!(odd_extension(&x, 2), [-2.0, 0.0, 1.0, 2.0, 4.0, 7.0, 10.0, 12.0]);
        assert!(odd_extension(&[], 0).is_empty());
    }

    #[test]
    fn edge_grows_as_the_cutoff_falls() {
        let edge = |fc| ZeroPhaseFilter::butterworth(Order::Four, fc, 1000.0).unwrap().edge_samples();
        // Never below SciPy's padding.
        assert!((1..100).all(|i| edge(i as f64 * 4.99) >= 15));
        assert!(edge(5.0) > edge(20.0));
        // Slowest pole of order 4: damping cos(3 pi / 8); decay by 1e-3 takes ln(1000) time constants.
        let f_pass = 20.0 * zero_phase_factor(Order::Four);
        let expected = 1000f64.ln() / ((3.0 * PI / 8.0).cos() * 2.0 * PI * f_pass / 1000.0);
        assert!((edge(20.0) as f64 / expected - 1.0).abs() < 0.05, "{} vs {expected}", edge(20.0));
        let order_two = |fc| ZeroPhaseFilter::butterworth(Order::Two, fc, 1000.0).unwrap().edge_samples();
        assert!((1..100).all(|i| order_two(i as f64 * 4.99) >= 9));
    }

    #[test]
    fn too_low_a_cutoff_needs_an_impossibly_long_log() {
        let filter = ZeroPhaseFilter::butterworth(Order::Four, 1e-300, 1000.0).unwrap();
        assert_eq!(filter.edge_samples(), usize::MAX);
        assert!(matches!(filter.apply(&[0.0; 10]), Err(FilterError::TooShort { .. })));
    }

    #[test]
    fn rejects_bad_rates_and_cutoffs() {
        let new = |fc, fs| ZeroPhaseFilter::butterworth(Order::Two, fc, fs);
        for (fc, fs) in [(0.0, 100.0), (-1.0, 100.0), (50.0, 100.0), (f64::NAN, 100.0), (f64::INFINITY, 100.0)] {
            assert!(matches!(new(fc, fs), Err(FilterError::Cutoff { .. })), "{fc} {fs}");
        }
        for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(new(1.0, fs), Err(FilterError::SampleRate { .. })), "{fs}");
        }
    }
}
