//! Right angles written with a few digits, taken as exact (the rule is in the `urdf` module's
//! documentation).

use std::f64::consts::FRAC_PI_2;

/// How far (rad) a roll, pitch or yaw may ever be from a multiple of 90 degrees and still be
/// read as exactly that: `1.5708` (4 decimals) is 3.7e-6 from pi/2.
pub const RIGHT_ANGLE_SNAP: f64 = 1e-5;

/// Below this distance from a multiple of pi/2 an angle is rounding noise whatever its digits
/// (`6.123233995736766e-17`, `1.5707963267948966`): 1e-12 rad is below any physical meaning.
const NOISE: f64 = 1e-12;

/// How many units of its last written digit an angle may be from the multiple of pi/2: files
/// round or truncate pi/2, and some write the widespread `1.570796325` (1.8 units off).
const UNITS: f64 = 2.0;

/// The angle `written` (its text, for its precision) with value `a`: the multiple of pi/2 it
/// stands for, or `a` itself. The second value is whether it changed.
///
/// ```text
/// "1.5708" -> pi/2          3.7e-6 off, 1 unit of 1e-4: pi/2 to 4 decimals
/// "1.570796325" -> pi/2     1.8e-9 off, 1.8 units of 1e-9
/// "1.570800" -> 1.5708      3.7e-6 off, 3.7 units of 1e-6: written precisely, so meant
/// "1.5707" -> 1.5707        9.6e-5 off: beyond RIGHT_ANGLE_SNAP
/// ```
pub(super) fn snap(a: f64, written: Option<&str>) -> (f64, bool) {
    let exact = (a / FRAC_PI_2).round() * FRAC_PI_2;
    let off = (a - exact).abs();
    if !a.is_finite() || off > RIGHT_ANGLE_SNAP || a == exact {
        return (a, false);
    }
    // Without the text (an angle not found in it) only noise is snapped.
    let tolerance = written.and_then(last_digit_unit).map_or(NOISE, |unit| (UNITS * unit).max(NOISE));
    if off <= tolerance { (exact, true) } else { (a, false) }
}

/// The three angles of an `rpy` attribute, snapped with the text's digits; how many changed.
pub(super) fn snap_rpy(rpy: [f64; 3], written: Option<&str>) -> ([f64; 3], usize) {
    let words: Vec<&str> = written.map(|w| w.split_whitespace().collect()).unwrap_or_default();
    let words = (words.len() == 3).then_some(words);
    let mut changed = 0;
    let mut out = rpy;
    for (k, a) in out.iter_mut().enumerate() {
        // A word is this angle's text only if it reads as this angle.
        let word = words.as_ref().map(|w| w[k]).filter(|w| w.parse::<f64>().ok() == Some(*a));
        let (value, snapped) = snap(*a, word);
        *a = value;
        changed += usize::from(snapped);
    }
    (out, changed)
}

/// The value of one unit in the last digit of a decimal number: `1.5708` -> 1e-4, `15708e-4` ->
/// 1e-4, `2` -> 1. `None` if it is not a plain decimal.
fn last_digit_unit(number: &str) -> Option<f64> {
    let number = number.trim().trim_start_matches(['+', '-']);
    let (mantissa, exponent) = match number.find(['e', 'E']) {
        Some(at) => (&number[..at], number[at + 1..].parse::<i32>().ok()?),
        None => (number, 0),
    };
    let decimals = match mantissa.split_once('.') {
        Some((whole, fraction)) if (whole.chars().chain(fraction.chars())).all(|c| c.is_ascii_digit()) => fraction.len(),
        None if !mantissa.is_empty() && mantissa.chars().all(|c| c.is_ascii_digit()) => 0,
        _ => return None,
    };
    let power = exponent.checked_sub(i32::try_from(decimals).ok()?)?;
    Some(10f64.powi(power))
}

#[cfg(test)]
// Approximations of pi/2 are what these tests are about.
#[allow(clippy::approx_constant)]
mod tests {
    use super::*;

    fn snapped(text: &str) -> bool {
        snap(text.parse().unwrap(), Some(text)).1
    }

    #[test]
    fn few_digit_right_angles_snap() {
        for text in [
            "1.5708",
            "1.570796327",
            "1.570796325",
            "1.5707963",
            "1.57079632679",
            "-1.5708",
            "3.1416",
            "-3.14159",
            "4.71239",
            "1.57079",
            "15708e-4",
        ] {
            assert!(snapped(text), "{text}");
        }
        assert_eq!(snap(1.5708, Some("1.5708")).0, FRAC_PI_2);
    }

    #[test]
    fn deliberate_angles_stay() {
        // Written past the digit where they leave pi/2: meant as written.
        for text in ["1.5707", "1.570800", "1.5707970", "1.5707963000", "0.000003", "1.571"] {
            let a: f64 = text.parse().unwrap();
            assert_eq!(snap(a, Some(text)), (a, false), "{text}");
        }
    }

    #[test]
    fn rounding_noise_snaps_whatever_its_digits() {
        assert!(snapped("6.123233995736766e-17"));
        assert!(snapped("1.5707963267948"));
        assert_eq!(snap(FRAC_PI_2 + 1e-13, None), (FRAC_PI_2, true));
        assert_eq!(snap(FRAC_PI_2 + 1e-7, None), (FRAC_PI_2 + 1e-7, false));
    }

    #[test]
    fn rpy_words_match_their_angles() {
        let (rpy, changed) = snap_rpy([1.5708, 0.0, 1.5707], Some(" 1.5708  0 1.5707 "));
        assert_eq!((rpy, changed), ([FRAC_PI_2, 0.0, 1.5707], 1));
        // Words that do not match the three angles: noise only.
        assert_eq!(snap_rpy([1.5708, 0.0, 0.0], Some("1.5708")).1, 0);
    }

    #[test]
    fn digit_units() {
        assert_eq!(last_digit_unit("1.5708"), Some(1e-4));
        assert_eq!(last_digit_unit("2"), Some(1.0));
        assert_eq!(last_digit_unit("1.5e-3"), Some(1e-4));
        for bad in ["", "1.5.3", "pi", "1e", "1e999999999999", "--1"] {
            assert!(last_digit_unit(bad).is_none_or(|u| u.is_finite()), "{bad}");
        }
    }
}
