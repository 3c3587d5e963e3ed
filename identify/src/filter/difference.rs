//! Derivatives of uniformly sampled signals by finite differences, second-order accurate
//! everywhere: central inside, one-sided (three or four points) at the ends.

use super::FilterError;

/// The first derivative of `x` sampled every `h` seconds: (x[k+1] - x[k-1]) / 2h inside,
/// (-3 x[0] + 4 x[1] - x[2]) / 2h and its mirror at the ends. Error O(h^2) everywhere
/// (relative (w h)^2 / 6 inside for sin(w t)). Needs 3 samples.
///
/// ```
/// use js10_identify::filter::first_derivative;
/// let x: Vec<f64> = (0..5).map(|k| (0.1 * k as f64).powi(2)).collect();
/// let dx = first_derivative(&x, 0.1).unwrap();
/// assert!(dx.iter().enumerate().all(|(k, d)| (d - 0.2 * k as f64).abs() < 1e-12)); // exact on parabolas
/// ```
pub fn first_derivative(x: &[f64], h: f64) -> Result<Vec<f64>, FilterError> {
    check(x, h, 3, "a one-sided first difference takes 3 samples")?;
    let n = x.len();
    let mut d = Vec::with_capacity(n);
    d.push((-3.0 * x[0] + 4.0 * x[1] - x[2]) / (2.0 * h));
    d.extend(x.windows(3).map(|w| (w[2] - w[0]) / (2.0 * h)));
    d.push((3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) / (2.0 * h));
    Ok(d)
}

/// The second derivative of `x` sampled every `h` seconds: (x[k+1] - 2 x[k] + x[k-1]) / h^2
/// inside, (2 x[0] - 5 x[1] + 4 x[2] - x[3]) / h^2 and its mirror at the ends. Error O(h^2)
/// everywhere (relative (w h)^2 / 12 inside for sin(w t)). Needs 4 samples.
///
/// ```
/// use js10_identify::filter::second_derivative;
/// let x: Vec<f64> = (0..6).map(|k| (0.5 * k as f64).powi(3)).collect();
/// let ddx = second_derivative(&x, 0.5).unwrap();
/// assert!(ddx.iter().enumerate().all(|(k, d)| (d - 3.0 * k as f64).abs() < 1e-12)); // exact on cubics
/// ```
pub fn second_derivative(x: &[f64], h: f64) -> Result<Vec<f64>, FilterError> {
    check(x, h, 4, "a one-sided second difference takes 4 samples")?;
    let n = x.len();
    let h2 = h * h;
    let mut d = Vec::with_capacity(n);
    d.push((2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / h2);
    d.extend(x.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]) / h2));
    d.push((2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) / h2);
    Ok(d)
}

fn check(x: &[f64], h: f64, needed: usize, reason: &str) -> Result<(), FilterError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(FilterError::Step { h });
    }
    if x.len() < needed {
        return Err(FilterError::TooShort { samples: x.len(), needed, reason: reason.to_string() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_order_accurate_on_a_sine_including_the_ends() {
        // A phase that keeps the leading error terms nonzero at the ends.
        let (w, phase) = (2.0 * std::f64::consts::PI * 2.0, 0.7);
        let errors = |h: f64| {
            let angle = |k: usize| w * k as f64 * h + phase;
            let x: Vec<f64> = (0..=(1.0 / h).round() as usize).map(|k| angle(k).sin()).collect();
            let d1 = first_derivative(&x, h).unwrap();
            let d2 = second_derivative(&x, h).unwrap();
            let e1 = d1.iter().enumerate().map(|(k, d)| (d - w * angle(k).cos()).abs()).fold(0.0, f64::max);
            let e2 = d2.iter().enumerate().map(|(k, d)| (d + w * w * angle(k).sin()).abs()).fold(0.0, f64::max);
            (e1, e2)
        };
        let (coarse, fine) = (errors(1e-3), errors(5e-4));
        // Halving h divides the error by 4 (second order), within 10 %.
        assert!((coarse.0 / fine.0 - 4.0).abs() < 0.4, "{coarse:?} {fine:?}");
        assert!((coarse.1 / fine.1 - 4.0).abs() < 0.4, "{coarse:?} {fine:?}");
    }

    #[test]
    fn short_signals_and_bad_steps_are_errors() {
        assert!(matches!(first_derivative(&[1.0, 2.0], 0.1), Err(FilterError::TooShort { needed: 3, .. })));
        assert!(matches!(second_derivative(&[1.0, 2.0, 3.0], 0.1), Err(FilterError::TooShort { needed: 4, .. })));
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(first_derivative(&[1.0; 5], h), Err(FilterError::Step { .. })));
        }
        assert_eq!(first_derivative(&[1.0, 2.0, 3.0], 1.0).unwrap(), [1.0, 1.0, 1.0]);
    }
}
