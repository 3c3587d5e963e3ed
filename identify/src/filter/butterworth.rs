//! Butterworth low-pass design: second-order sections by the bilinear transform with
//! prewarping, so the digital response at a frequency equals the analog one at its prewarped
//! frequency.

use nalgebra::Complex;
use std::f64::consts::PI;

/// The order of the Butterworth low-pass (of one pass; the zero-phase filter squares it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Order {
    /// 12 dB per octave per pass: one second-order section.
    Two,
    /// 24 dB per octave per pass: two sections. The usual choice for identification.
    #[default]
    Four,
}

impl Order {
    /// The order as a number.
    pub fn get(self) -> usize {
        match self {
            Order::Two => 2,
            Order::Four => 4,
        }
    }
}

/// Which -3 dB point a cutoff frequency names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CutoffPoint {
    /// The forward-backward (zero-phase) response is -3 dB at the cutoff: what the filtered
    /// signal sees. The single pass is designed at a higher frequency to get there.
    #[default]
    ZeroPhase,
    /// One pass is -3 dB at the cutoff, so the zero-phase response is -6 dB there (the
    /// convention of MATLAB's and SciPy's `butter` followed by `filtfilt`).
    SinglePass,
}

/// How far above the cutoff one pass is designed so that the zero-phase response is -3 dB at the
/// cutoff: the squared magnitude 1 / (1 + (f / f_pass)^(2n)) is 1 / sqrt(2) at f = cutoff when
/// (cutoff / f_pass)^(2n) = sqrt(2) - 1.
pub(crate) fn zero_phase_factor(order: Order) -> f64 {
    (2f64.sqrt() - 1.0).powf(-1.0 / (2 * order.get()) as f64)
}

/// One second-order section, transposed direct form II: y = b0 x + s1, s1' = b1 x - a1 y + s2,
/// s2' = b2 x - a2 y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    /// The bilinear transform of wc^2 / (s^2 + wc s / q + wc^2), with `k = wc / (2 fs)` (the
    /// prewarped tan(pi f / fs)).
    fn low_pass(k: f64, q: f64) -> Self {
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Biquad { b: [b0, 2.0 * b0, b0], a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm] }
    }

    /// The states that make the output constant from the first sample on for a constant input
    /// `x` (no start-up transient).
    pub(crate) fn steady_state(&self, x: f64) -> [f64; 2] {
        let ([b0, b1, b2], [a1, a2]) = (self.b, self.a);
        let y = x * (b0 + b1 + b2) / (1.0 + a1 + a2);
        let s2 = b2 * x - a2 * y;
        [b1 * x - a1 * y + s2, s2]
    }

    /// Filters `x` in place from the states `s`.
    pub(crate) fn run(&self, x: &mut [f64], [mut s1, mut s2]: [f64; 2]) {
        let ([b0, b1, b2], [a1, a2]) = (self.b, self.a);
        for v in x {
            let input = *v;
            let y = b0 * input + s1;
            s1 = b1 * input - a1 * y + s2;
            s2 = b2 * input - a2 * y;
            *v = y;
        }
    }

    /// |H| at the normalized angular frequency `w` (rad per sample).
    pub(crate) fn magnitude(&self, w: f64) -> f64 {
        let z1 = Complex::from_polar(1.0, -w);
        let z2 = z1 * z1;
        let num = z1 * self.b[1] + z2 * self.b[2] + self.b[0];
        let den = z1 * self.a[0] + z2 * self.a[1] + 1.0;
        (num / den).norm()
    }

    /// The largest pole magnitude: how fast the section forgets.
    pub(crate) fn pole_radius(&self) -> f64 {
        let [a1, a2] = self.a;
        let disc = a1 * a1 - 4.0 * a2;
        if disc < 0.0 { a2.sqrt() } else { (a1.abs() + disc.sqrt()) / 2.0 }
    }
}

/// The sections of an `order` Butterworth low-pass whose one pass is -3 dB where the prewarped
/// frequency is `k` (see [`prewarp`]).
pub(crate) fn sections(order: Order, k: f64) -> Vec<Biquad> {
    let n = order.get();
    // Pole pair k of an order-n Butterworth sits at angle (2k - 1) pi / (2n) from the negative
    // real axis; its section's quality factor is 1 / (2 cos angle).
    (1..=n / 2).map(|i| Biquad::low_pass(k, 1.0 / (2.0 * ((2 * i - 1) as f64 * PI / (2 * n) as f64).cos()))).collect()
}

/// The prewarped `k = tan(pi f / fs)` for a one-pass -3 dB frequency `f`.
pub(crate) fn prewarp(f_hz: f64, fs_hz: f64) -> f64 {
    (PI * f_hz / fs_hz).tan()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn magnitude(sections: &[Biquad], f: f64, fs: f64) -> f64 {
        sections.iter().map(|s| s.magnitude(2.0 * PI * f / fs)).product()
    }

    #[test]
    fn one_pass_is_minus_3_db_at_its_design_frequency_and_flat_below() {
        for order in [Order::Two, Order::Four] {
            let s = sections(order, prewarp(10.0, 1000.0));
            assert!((magnitude(&s, 10.0, 1000.0) - 0.5f64.sqrt()).abs() < 1e-12, "{order:?}");
            assert!((magnitude(&s, 0.0, 1000.0) - 1.0).abs() < 1e-12);
            // The Butterworth magnitude, exact at the prewarped frequency.
            let f = 30.0;
            let ratio = prewarp(f, 1000.0) / prewarp(10.0, 1000.0);
            let expected = 1.0 / (1.0 + ratio.powi(2 * order.get() as i32)).sqrt();
            assert!((magnitude(&s, f, 1000.0) - expected).abs() < 1e-12);
            assert!(magnitude(&s, 499.999, 1000.0) < 1e-6);
        }
    }

    #[test]
    fn a_constant_input_starts_in_steady_state() {
        let s = sections(Order::Four, prewarp(3.0, 500.0));
        let mut x = vec![2.5; 50];
        for section in &s {
            let z = section.steady_state(x[0]);
            section.run(&mut x, z);
        }
        // Rounding in the recursion is amplified by the DC gain of the feedback, 1 / (1 + a1 + a2).
        assert!(x.iter().all(|v| (v - 2.5).abs() < 1e-11), "{x:?}");
    }

    #[test]
    fn the_zero_phase_factor_puts_the_squared_response_at_minus_3_db() {
        for order in [Order::Two, Order::Four] {
            let s = sections(order, prewarp(10.0, 1000.0) * zero_phase_factor(order));
            assert!((magnitude(&s, 10.0, 1000.0).powi(2) - 0.5f64.sqrt()).abs() < 1e-12);
        }
        assert!((zero_phase_factor(Order::Two) - 1.2465).abs() < 1e-4);
        assert!((zero_phase_factor(Order::Four) - 1.1165).abs() < 1e-4);
    }

    #[test]
    fn pole_radius_of_real_and_complex_pairs() {
        let real = Biquad { b: [1.0, 0.0, 0.0], a: [-0.9, 0.2] };
        assert!((real.pole_radius() - 0.5).abs() < 1e-12);
        let complex = Biquad { b: [1.0, 0.0, 0.0], a: [-1.0, 0.64] };
        assert!((complex.pole_radius() - 0.8).abs() < 1e-12);
    }
}
