//! The generalized selection matrices Omega and Omega-bar of the unified approach (paper eqs. 6-7,
//! Khatib 1987): which directions of the 6-D task are motion-controlled and which are
//! force-controlled, in a task frame of any orientation.

use nalgebra::{Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};

const IDENTITY: Matrix3<f64> = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);

/// `Omega = T diag(sigma) T^T` and `Omega-bar = I - Omega`, with `T = diag(R, R)` the task
/// frame's rotation (its columns: the task axes in base coordinates) and `sigma_i = 1` for a
/// motion-controlled axis, 0 for a force-controlled one. Axes 0-2 are the task frame's linear
/// axes (force), 3-5 its rotational axes (moment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Selection {
    frame: Matrix3<f64>,
    motion: [bool; 6],
    /// The frame is the identity: task and base coordinates agree, the rotations are skipped.
    aligned: bool,
}

impl Selection {
    /// Every direction motion-controlled (Omega = I): pure motion control.
    pub const MOTION: Selection = Selection { frame: IDENTITY, motion: [true; 6], aligned: true };
    /// Every direction force-controlled (Omega = 0): pure force control.
    pub const FORCE: Selection = Selection { frame: IDENTITY, motion: [false; 6], aligned: true };

    /// The axes `motion[i]` motion-controlled, the others force-controlled, in the task frame
    /// whose orientation in the base frame is `frame`.
    pub fn new(frame: Rotation3<f64>, motion: [bool; 6]) -> Self {
        let frame = frame.into_inner();
        Selection { frame, motion, aligned: frame == IDENTITY }
    }

    /// Force control along `normal` (base axes; any length but zero), motion control in the two
    /// directions perpendicular to it and in all three rotations: a frictionless contact with a
    /// plane. The task frame's z axis is the normal. `None` for a zero or non-finite normal.
    pub fn force_along(normal: &Vector3<f64>) -> Option<Self> {
        let z = Unit::try_new(*normal, 1e-12).filter(|z| z.iter().all(|c| c.is_finite()))?;
        // Any x perpendicular to z: from the base axis least aligned with it.
        let least = (0..3).min_by(|&i, &j| z[i].abs().total_cmp(&z[j].abs())).unwrap_or(0);
        let x = Unit::new_normalize(z.cross(&Vector3::ith(least, 1.0)));
        let y = z.cross(&x);
        let frame = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x.into_inner(), y, z.into_inner()]));
        Some(Selection::new(frame, [true, true, false, true, true, true]))
    }

    /// The task frame's orientation in the base frame.
    pub fn frame(&self) -> &Matrix3<f64> {
        &self.frame
    }

    /// Whether task axis `i` (0-5) is motion-controlled.
    pub fn motion(&self) -> &[bool; 6] {
        &self.motion
    }

    /// Whether any direction is force-controlled.
    pub fn has_force(&self) -> bool {
        self.motion.iter().any(|m| !m)
    }

    /// A base-frame 6-vector in task-frame coordinates: `T^T x`.
    #[inline]
    pub fn to_task(&self, x: &Vector6<f64>) -> Vector6<f64> {
        if self.aligned {
            return *x;
        }
        let r = self.frame.transpose();
        let (lin, ang) = (r * x.fixed_rows::<3>(0), r * x.fixed_rows::<3>(3));
        Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    }

    /// A task-frame 6-vector in base coordinates: `T x`.
    #[inline]
    pub fn to_base(&self, x: &Vector6<f64>) -> Vector6<f64> {
        if self.aligned {
            return *x;
        }
        let (lin, ang) = (self.frame * x.fixed_rows::<3>(0), self.frame * x.fixed_rows::<3>(3));
        Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    }

    /// Omega (base axes).
    pub fn omega(&self) -> Matrix6<f64> {
        self.projector(true)
    }

    /// Omega-bar = I - Omega (base axes).
    pub fn omega_bar(&self) -> Matrix6<f64> {
        self.projector(false)
    }

    fn projector(&self, motion: bool) -> Matrix6<f64> {
        let mut t = Matrix6::zeros();
        t.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.frame);
        t.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.frame);
        let sigma = Vector6::from_fn(|i, _| if self.motion[i] == motion { 1.0 } else { 0.0 });
        t * Matrix6::from_diagonal(&sigma) * t.transpose()
    }
}

impl Default for Selection {
    fn default() -> Self {
        Selection::MOTION
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn omega_and_omega_bar_are_complementary_projectors() {
        let frame = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let s = Selection::new(frame, [true, false, true, false, true, true]);
        let (o, ob) = (s.omega(), s.omega_bar());
        assert!((o + ob - Matrix6::identity()).norm() < 1e-14);
        assert!((o * o - o).norm() < 1e-14 && (ob * ob - ob).norm() < 1e-14 && (o * ob).norm() < 1e-14);
        assert!((o.trace() - 4.0).abs() < 1e-14);
        let x = Vector6::new(0.1, -2.0, 3.0, 0.4, 0.5, -0.6);
        assert!((s.to_base(&s.to_task(&x)) - x).norm() < 1e-14);
    }

    /// The shortcut for an identity frame gives what the rotation would.
    #[test]
    fn aligned_frame_is_the_identity_transform() {
        let x = Vector6::new(0.1, -2.0, 3.0, 0.4, 0.5, -0.6);
        let aligned = Selection::new(Rotation3::identity(), [true, false, true, true, false, true]);
        assert!(aligned.aligned && Selection::MOTION.aligned && Selection::FORCE.aligned);
        assert_eq!((aligned.to_task(&x), aligned.to_base(&x)), (x, x));
        let turned = Selection::new(Rotation3::from_euler_angles(0.0, 0.0, 1e-3), [true; 6]);
        assert!(!turned.aligned && turned.to_task(&x) != x);
        assert!((turned.to_base(&turned.to_task(&x)) - x).norm() < 1e-14);
    }

    #[test]
    fn motion_and_force_are_identity_and_zero() {
        assert_eq!(Selection::MOTION.omega(), Matrix6::identity());
        assert_eq!(Selection::FORCE.omega(), Matrix6::zeros());
        assert!(!Selection::MOTION.has_force() && Selection::FORCE.has_force());
    }

    #[test]
    fn force_along_a_normal_projects_onto_it() {
        let n = Vector3::new(-0.9, 0.3, 0.2);
        let s = Selection::force_along(&n).unwrap();
        let u = n.normalize();
        let mut expected = Matrix6::zeros();
        expected.fixed_view_mut::<3, 3>(0, 0).copy_from(&(u * u.transpose()));
        assert!((s.omega_bar() - expected).norm() < 1e-14, "{}", s.omega_bar());
        assert!((s.frame().determinant() - 1.0).abs() < 1e-14);
        assert!(Selection::force_along(&Vector3::zeros()).is_none());
        assert!(Selection::force_along(&Vector3::new(f64::NAN, 0.0, 1.0)).is_none());
    }
}
