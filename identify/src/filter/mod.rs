//! Zero-phase low-pass filtering and differentiation of joint logs.
//!
//! [`prepare`] turns a [`JointLog`](crate::log::JointLog) into [`Samples`]: q and tau filtered
//! by the same zero-phase Butterworth low-pass ([`ZeroPhaseFilter`]), qd and qdd taken from the
//! log (filtered too) or estimated by central differences ([`first_derivative`],
//! [`second_derivative`]), and the ends, where the filter's edge handling still shows, trimmed.
//!
//! The cutoff is by default the -3 dB point of the zero-phase (forward-backward) response, the
//! attenuation the filtered signal actually sees; [`CutoffPoint::SinglePass`] gives the
//! MATLAB/SciPy `butter` + `filtfilt` convention (-3 dB per pass, -6 dB overall).

mod butterworth;
mod difference;
mod prepare;
mod zero_phase;

pub use butterworth::{CutoffPoint, Order};
pub use difference::{first_derivative, second_derivative};
pub use prepare::{Origin, PrepareOptions, Samples, prepare, prepare_with};
pub use zero_phase::ZeroPhaseFilter;

use crate::log::LogError;
use std::fmt;

/// Why a signal or log could not be filtered.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum FilterError {
    /// The cutoff is not strictly between 0 and the Nyquist frequency.
    Cutoff { cutoff_hz: f64, nyquist_hz: f64 },
    /// The sample rate is not finite and positive.
    SampleRate { sample_rate_hz: f64 },
    /// A differentiation step that is not finite and positive.
    Step { h: f64 },
    /// A signal shorter than the operation needs; `reason` says why.
    TooShort { samples: usize, needed: usize, reason: String },
    /// The log does not suit filtering (too few rows, non-uniform sampling).
    Log(LogError),
}

impl fmt::Display for FilterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FilterError::Cutoff { cutoff_hz, nyquist_hz } => write!(
                f,
                "cutoff {cutoff_hz} Hz is not between 0 and the Nyquist frequency {nyquist_hz} Hz; choose a cutoff a few times \
                 the highest frequency of the motion (for a Fourier excitation: its highest harmonic) and below {nyquist_hz} Hz"
            ),
            FilterError::SampleRate { sample_rate_hz } => {
                write!(f, "sample rate {sample_rate_hz} Hz is not a positive finite number")
            }
            FilterError::Step { h } => write!(f, "sample step {h} s is not a positive finite number"),
            FilterError::TooShort { samples, needed, reason } => {
                write!(f, "the signal has {samples} samples but needs at least {needed}: {reason}")
            }
            FilterError::Log(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for FilterError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            FilterError::Log(e) => Some(e),
            _ => None,
        }
    }
}

impl From<LogError> for FilterError {
    fn from(e: LogError) -> Self {
        FilterError::Log(e)
    }
}

#[cfg(test)]
mod tests;
