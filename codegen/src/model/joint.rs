//! Joint constructors: from D-H numbers or from a fixed transform and an axis, both written as
//! `T(i-1, i) = before * joint_z(q) * after` so that every algorithm has one code path.

use super::{Convention, Joint, JointFrame, JointKind, Limits, Transform};
use nalgebra::{Matrix3, Vector3};

impl Joint {
    /// A joint from its D-H numbers (SI, radians; the joint variable's own field is 0 and its
    /// constant part is `offset`).
    #[allow(clippy::too_many_arguments)]
    pub fn from_dh(
        convention: Convention,
        kind: JointKind,
        alpha: f64,
        a: f64,
        d: f64,
        theta: f64,
        offset: f64,
        limits: Limits,
        rotor_inertia: Option<f64>,
        gear_ratio: Option<f64>,
    ) -> Joint {
        // Rz(theta) and Tz(d) commute, so the joint's motion can be pulled to the side of the
        // transform that touches the joint axis: the left for standard D-H, the right for modified.
        let constant = match kind {
            JointKind::Revolute => Transform::rot_z(offset).compose(&Transform::trans(0.0, 0.0, d)),
            JointKind::Prismatic => Transform::rot_z(theta).compose(&Transform::trans(0.0, 0.0, offset)),
        };
        let (before, after) = match convention {
            Convention::Standard => {
                (Transform::identity(), constant.compose(&Transform::trans(a, 0.0, 0.0)).compose(&Transform::rot_x(alpha)))
            }
            Convention::Modified => {
                (Transform::rot_x(alpha).compose(&Transform::trans(a, 0.0, 0.0)).compose(&constant), Transform::identity())
            }
            // Not reached from a table (frames joints use `from_frame`); as written, no twist or
            // length: the joint's frame is its parent's.
            Convention::Frames => (constant, Transform::identity()),
        };
        Joint {
            kind,
            alpha,
            a,
            d,
            theta,
            offset,
            limits,
            rotor_inertia,
            gear_ratio,
            friction: Default::default(),
            before,
            after,
            frame: None,
        }
    }

    /// A joint given by a fixed transform and an axis: `T(i-1, i) = origin * motion(axis,
    /// q + offset)`, a rotation about or a translation along `axis` (any non-zero length; it is
    /// normalized). With `R` a rotation that takes z to the axis, `motion(axis, q) = R
    /// joint_z(q) R^T`, so `before = origin R joint_z(offset)` and `after = R^T`: the algorithms
    /// keep their single code path. For the axes along +-x, +-y, +-z, `R` is an exact signed
    /// permutation, so the generated code is as compact as for D-H.
    pub fn from_frame(
        kind: JointKind,
        frame: JointFrame,
        offset: f64,
        limits: Limits,
        rotor_inertia: Option<f64>,
        gear_ratio: Option<f64>,
    ) -> Joint {
        let norm = frame.axis.norm();
        let axis = if norm > 0.0 && norm.is_finite() { frame.axis / norm } else { frame.axis };
        let r = Transform { rotation: z_to(&axis), translation: Vector3::zeros() };
        let motion = match kind {
            JointKind::Revolute => Transform::rot_z(offset),
            JointKind::Prismatic => Transform::trans(0.0, 0.0, offset),
        };
        let before = frame.origin.compose(&r).compose(&motion);
        let after = r.inverse();
        let frame = JointFrame { origin: frame.origin, axis };
        let friction = Default::default();
        Joint {
            kind,
            alpha: 0.0,
            a: 0.0,
            d: 0.0,
            theta: 0.0,
            offset,
            limits,
            rotor_inertia,
            gear_ratio,
            friction,
            before,
            after,
            frame: Some(frame),
        }
    }
}

/// A rotation that takes the z axis to the unit vector `axis`: an exact signed permutation for
/// the coordinate axes, else the shortest rotation (Rodrigues). A non-finite or zero axis gives
/// NaN, which validation reports.
fn z_to(axis: &Vector3<f64>) -> Matrix3<f64> {
    let exact = [
        ([0.0, 0.0, 1.0], Matrix3::identity()),
        ([0.0, 0.0, -1.0], Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0)),
        ([1.0, 0.0, 0.0], Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0)),
        ([-1.0, 0.0, 0.0], Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0)),
        ([0.0, 1.0, 0.0], Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0)),
        ([0.0, -1.0, 0.0], Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0)),
    ];
    for (v, m) in exact {
        if (axis - Vector3::from(v)).norm() <= 1e-12 {
            return m;
        }
    }
    match nalgebra::Rotation3::rotation_between(&Vector3::z(), axis) {
        Some(r) if axis.iter().all(|x| x.is_finite()) && axis.norm() > 0.0 => r.into_inner(),
        _ => Matrix3::repeat(f64::NAN),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_to_takes_z_to_the_axis() {
        for axis in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.6, 0.0, 0.8],
            [0.0, 0.0, -1.0 + 1e-9],
        ] {
            let a = Vector3::from(axis).normalize();
            let r = z_to(&a);
            assert!((r * Vector3::z() - a).norm() < 1e-12, "{axis:?}");
            assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12 && (r.determinant() - 1.0).abs() < 1e-12, "{axis:?}");
        }
        assert!(z_to(&Vector3::zeros()).iter().all(|x| x.is_nan()));
    }
}
