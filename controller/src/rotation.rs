//! Orientation error as a rotation vector: the proper error between two orientations, not a
//! difference of Euler angles (which is not a rotation, and is undefined at the angles'
//! singularities).

use nalgebra::{Matrix3, Vector3};

/// The rotation vector `theta * axis` (base axes) of `R_e = R_desired R_actual^T`: rotating the
/// actual orientation by `theta` about `axis` gives the desired one. `theta` is in `[0, pi]`.
///
/// The result is the log map of `R_e`, exact for every angle: near 0 from the skew-symmetric part
/// (`sin theta * axis`), near pi (where that part vanishes) from the symmetric part
/// (`R_e + R_e^T = 2 cos theta I + 2 (1 - cos theta) axis axis^T`). Matrices that are not exactly
/// orthonormal (rounded kinematics) give a nearby vector; non-finite input gives non-finite
/// output, which the caller checks.
pub fn rotation_error(desired: &Matrix3<f64>, actual: &Matrix3<f64>) -> Vector3<f64> {
    let r = desired * actual.transpose();
    // 2 sin(theta) axis.
    let skew = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let cos = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin_norm = 0.5 * skew.norm();
    if cos > -0.9 {
        // theta < ~154 degrees: the skew part determines the axis well.
        if sin_norm < 1e-12 {
            // Within rounding of no rotation: theta / sin(theta) = 1.
            return 0.5 * skew;
        }
        return (theta_over_sin(sin_norm, cos) * 0.5) * skew;
    }
    let theta = sin_norm.atan2(cos);
    // Near pi: axis from the largest diagonal element of the symmetric part, signed by the skew
    // part (which still gives the direction for theta < pi).
    let s = (r + r.transpose()) * 0.5 - Matrix3::identity() * cos;
    let k = (0..3).max_by(|&i, &j| s[(i, i)].total_cmp(&s[(j, j)])).unwrap_or(0);
    let mut axis = s.column(k).into_owned();
    let n = axis.norm();
    if n.is_nan() || n <= 0.0 {
        return Vector3::repeat(f64::NAN);
    }
    axis /= n;
    if axis.dot(&skew) < 0.0 {
        axis = -axis;
    }
    theta * axis
}

/// `theta / sin(theta)` from `s = sin theta >= 0` and `c = cos theta`. For the small errors of
/// tracking, `s < 0.01` with `c > 0`, it is `asin(s) / s` by its series (Horner in `s^2`), within
/// 3e-22 relative of the exact value (the first term left out, `63 s^10 / 2816`), which spares
/// the cycle an `atan2`; beyond, `atan2(s, c) / s`.
#[inline]
fn theta_over_sin(s: f64, c: f64) -> f64 {
    if s < 1e-2 && c > 0.0 {
        let z = s * s;
        return 1.0 + z * (1.0 / 6.0 + z * (3.0 / 40.0 + z * (5.0 / 112.0 + z * (35.0 / 1152.0))));
    }
    s.atan2(c) / s
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn rot(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
        Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle).into_inner()
    }

    #[test]
    fn recovers_axis_and_angle_over_the_whole_range() {
        let actual = rot([0.3, -0.5, 0.8], 0.7);
        for angle in [0.0, 1e-9, 1e-4, 0.5, 1.5, 2.5, 2.9, 3.1, std::f64::consts::PI - 1e-7] {
            for axis in [[1.0, 0.0, 0.0], [0.2, 0.9, -0.4], [-0.6, -0.6, 0.5]] {
                let expected = Unit::new_normalize(Vector3::from(axis)).into_inner() * angle;
                let desired = rot(axis, angle) * actual;
                let e = rotation_error(&desired, &actual);
                assert!((e - expected).norm() <= 1e-7 * angle.max(1e-6), "angle {angle}, axis {axis:?}: {e} vs {expected}");
            }
        }
    }

    /// The series agrees with `atan2` to within an ulp or two on both sides of where it takes
    /// over, so that the error has no jump there.
    #[test]
    fn small_angle_series_is_atan2_to_rounding() {
        let mut angle: f64 = 1e-11;
        while angle < 0.05 {
            let (s, c) = angle.sin_cos();
            let (series, exact) = (theta_over_sin(s, c), s.atan2(c) / s);
            assert!((series - exact).abs() <= 2.0 * f64::EPSILON * exact, "angle {angle:e}: {series} vs {exact}");
            angle *= 1.07;
        }
        // Beyond the series' range, and with c <= 0, the exact formula.
        assert_eq!(theta_over_sin(0.5, 0.8), 0.5f64.atan2(0.8) / 0.5);
        assert_eq!(theta_over_sin(0.005, -1.0), 0.005f64.atan2(-1.0) / 0.005);
    }

    #[test]
    fn half_turn_has_length_pi() {
        let e = rotation_error(&rot([0.0, 0.0, 1.0], std::f64::consts::PI), &Matrix3::identity());
        assert!((e.norm() - std::f64::consts::PI).abs() < 1e-12 && (e.z.abs() - e.norm()).abs() < 1e-12, "{e}");
    }

    #[test]
    fn non_finite_input_is_not_hidden() {
        let mut bad = Matrix3::identity();
        bad[(0, 1)] = f64::NAN;
        assert!(!rotation_error(&bad, &Matrix3::identity()).iter().all(|x| x.is_finite()));
    }
}
