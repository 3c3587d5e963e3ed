//! Spatial (6-D) vectors and rigid-body inertia in the Plücker form of Featherstone's
//! "Rigid Body Dynamics Algorithms", written out in 3-D parts so that no 6 x 6 matrix is formed.

use crate::model::Transform;
use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, AddAssign, Mul, Sub};

/// A spatial motion vector (velocity or acceleration) at a frame's origin, in that frame's axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    pub angular: Vector3<f64>,
    pub linear: Vector3<f64>,
}

/// A spatial force vector (moment about a frame's origin, and force), in that frame's axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    pub moment: Vector3<f64>,
    pub force: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion { angular: Vector3::new(0.0, 0.0, 0.0), linear: Vector3::new(0.0, 0.0, 0.0) };

    /// `self x m` (Featherstone's crm).
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion { angular: self.angular.cross(&m.angular), linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular) }
    }
    /// `self x* f` (Featherstone's crf).
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { moment: self.angular.cross(&f.moment) + self.linear.cross(&f.force), force: self.angular.cross(&f.force) }
    }
    /// Power pairing `m . f`.
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.moment) + self.linear.dot(&f.force)
    }
}

impl Add for Motion {
    type Output = Motion;
    fn add(self, o: Motion) -> Motion {
        Motion { angular: self.angular + o.angular, linear: self.linear + o.linear }
    }
}
impl Sub for Motion {
    type Output = Motion;
    fn sub(self, o: Motion) -> Motion {
        Motion { angular: self.angular - o.angular, linear: self.linear - o.linear }
    }
}
impl Mul<f64> for Motion {
    type Output = Motion;
    fn mul(self, s: f64) -> Motion {
        Motion { angular: self.angular * s, linear: self.linear * s }
    }
}
impl Add for Force {
    type Output = Force;
    fn add(self, o: Force) -> Force {
        Force { moment: self.moment + o.moment, force: self.force + o.force }
    }
}
impl Sub for Force {
    type Output = Force;
    fn sub(self, o: Force) -> Force {
        Force { moment: self.moment - o.moment, force: self.force - o.force }
    }
}
impl Mul<f64> for Force {
    type Output = Force;
    fn mul(self, s: f64) -> Force {
        Force { moment: self.moment * s, force: self.force * s }
    }
}
impl AddAssign for Force {
    fn add_assign(&mut self, o: Force) {
        self.moment += o.moment;
        self.force += o.force;
    }
}

/// The Plücker transform between a parent frame and a child frame, given by the child's pose in
/// the parent (`p_parent = rotation * p_child + translation`).
pub trait PluckerExt {
    /// Motion vector from parent to child coordinates (`^cX_p m`).
    fn motion_to_child(&self, m: &Motion) -> Motion;
    /// Force vector from child to parent coordinates (`^cX_p^T f`).
    fn force_to_parent(&self, f: &Force) -> Force;
}

impl PluckerExt for Transform {
    fn motion_to_child(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion { angular: rt * m.angular, linear: rt * (m.linear + m.angular.cross(&self.translation)) }
    }
    fn force_to_parent(&self, f: &Force) -> Force {
        let force = self.rotation * f.force;
        Force { moment: self.rotation * f.moment + self.translation.cross(&force), force }
    }
}

/// Spatial inertia of a rigid body (or a composite of bodies) about a frame's origin: mass `m`,
/// first moment `h = m c` and rotational inertia `i` about the origin, in the frame's axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub i: Matrix3<f64>,
}

fn skew_sq_term(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    // (a . b) 1 - a b^T: the parallel-axis kernel, -[a]x[b]x.
    Matrix3::identity() * a.dot(b) - a * b.transpose()
}

impl RigidInertia {
    pub const ZERO: RigidInertia =
        RigidInertia { mass: 0.0, h: Vector3::new(0.0, 0.0, 0.0), i: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0) };

    /// From mass, centre of mass and the rotational inertia about the centre of mass.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        RigidInertia { mass, h: com * mass, i: inertia_com + skew_sq_term(&com, &com) * mass }
    }

    /// `I m`: momentum of the body moving with `m`.
    pub fn apply(&self, m: &Motion) -> Force {
        Force { moment: self.i * m.angular + self.h.cross(&m.linear), force: m.linear * self.mass - self.h.cross(&m.angular) }
    }

    /// The same inertia expressed in the parent frame of `x` (`X^T I X`).
    pub fn to_parent(&self, x: &Transform) -> RigidInertia {
        let r = &x.rotation;
        let p = &x.translation;
        let h = r * self.h;
        let i_rot = r * self.i * r.transpose();
        // Shift the reference point from the child origin to the parent origin.
        let shift = Matrix3::identity() * (2.0 * h.dot(p) + self.mass * p.dot(p))
            - (h * p.transpose() + p * h.transpose() + p * p.transpose() * self.mass);
        RigidInertia { mass: self.mass, h: h + p * self.mass, i: i_rot + shift }
    }
}

/// A symmetric spatial inertia that need not be a rigid body's: the articulated-body inertia of
/// Featherstone's ABA. As a map from motion `(w, v)` to force `(n, f)`:
/// `n = angular w + coupling v`, `f = coupling^T w + linear v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    pub angular: Matrix3<f64>,
    pub coupling: Matrix3<f64>,
    pub linear: Matrix3<f64>,
}

impl From<RigidInertia> for ArticulatedInertia {
    fn from(r: RigidInertia) -> Self {
        ArticulatedInertia { angular: r.i, coupling: r.h.cross_matrix(), linear: Matrix3::identity() * r.mass }
    }
}

impl ArticulatedInertia {
    /// `I m`.
    pub fn apply(&self, m: &Motion) -> Force {
        Force {
            moment: self.angular * m.angular + self.coupling * m.linear,
            force: self.coupling.tr_mul(&m.angular) + self.linear * m.linear,
        }
    }

    /// `self - u u^T / d`: the inertia less what the joint with force column `u` and pivot `d`
    /// takes up.
    pub fn minus_outer(&self, u: &Force, d: f64) -> ArticulatedInertia {
        let (n, f) = (u.moment / d, u.force / d);
        ArticulatedInertia {
            angular: self.angular - n * u.moment.transpose(),
            coupling: self.coupling - n * u.force.transpose(),
            linear: self.linear - f * u.force.transpose(),
        }
    }

    /// The same inertia expressed in the parent frame of `x` (`X^T I X`).
    pub fn to_parent(&self, x: &Transform) -> ArticulatedInertia {
        let r = &x.rotation;
        let a = r * self.angular * r.transpose();
        let b = r * self.coupling * r.transpose();
        let c = r * self.linear * r.transpose();
        // Shift from the child origin to the parent origin: with P = [p]x,
        // X^T I X = [[A - B P + P B^T - P C P, B + P C], [., C]], and P B^T = -(B P)^T.
        let p = x.translation.cross_matrix();
        let bp = b * p;
        ArticulatedInertia { angular: a - bp - bp.transpose() - p * c * p, coupling: b + p * c, linear: c }
    }
}

impl Add for ArticulatedInertia {
    type Output = ArticulatedInertia;
    fn add(self, o: ArticulatedInertia) -> ArticulatedInertia {
        ArticulatedInertia { angular: self.angular + o.angular, coupling: self.coupling + o.coupling, linear: self.linear + o.linear }
    }
}

impl Add for RigidInertia {
    type Output = RigidInertia;
    fn add(self, o: RigidInertia) -> RigidInertia {
        RigidInertia { mass: self.mass + o.mass, h: self.h + o.h, i: self.i + o.i }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose() -> Transform {
        Transform::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -0.7, 1.1])
    }

    #[test]
    fn inertia_transform_preserves_kinetic_energy() {
        // A body's kinetic energy does not depend on the frame it is written in.
        let x = pose();
        let child =
            RigidInertia::from_com(2.5, Vector3::new(0.1, -0.05, 0.2), Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2));
        let parent = child.to_parent(&x);
        let v_parent = Motion { angular: Vector3::new(0.3, -1.2, 0.7), linear: Vector3::new(-0.4, 0.9, 0.2) };
        let v_child = x.motion_to_child(&v_parent);
        let t_child = v_child.dot(&child.apply(&v_child));
        let t_parent = v_parent.dot(&parent.apply(&v_parent));
        assert!((t_child - t_parent).abs() < 1e-12 * t_child.abs().max(1.0), "{t_child} vs {t_parent}");
        // And the power pairing is invariant under the dual transforms.
        let f_child = child.apply(&v_child);
        assert!((v_parent.dot(&x.force_to_parent(&f_child)) - v_child.dot(&f_child)).abs() < 1e-12);
    }

    #[test]
    fn articulated_transform_matches_rigid() {
        // A rigid inertia written as an articulated one transforms the same way.
        let x = pose();
        let child =
            RigidInertia::from_com(2.5, Vector3::new(0.1, -0.05, 0.2), Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2));
        let expected = ArticulatedInertia::from(child.to_parent(&x));
        let actual = ArticulatedInertia::from(child).to_parent(&x);
        let err = (actual.angular - expected.angular).abs().max()
            + (actual.coupling - expected.coupling).abs().max()
            + (actual.linear - expected.linear).abs().max();
        assert!(err < 1e-14, "{err:e}");
        let m = Motion { angular: Vector3::new(0.3, -1.2, 0.7), linear: Vector3::new(-0.4, 0.9, 0.2) };
        let (f_art, f_rigid) = (ArticulatedInertia::from(child).apply(&m), child.apply(&m));
        assert!((f_art.moment - f_rigid.moment).norm() + (f_art.force - f_rigid.force).norm() < 1e-15);
    }

    #[test]
    fn from_com_parallel_axis() {
        let i = RigidInertia::from_com(2.0, Vector3::new(0.0, 0.0, 0.5), Matrix3::zeros());
        assert!((i.i[(0, 0)] - 0.5).abs() < 1e-15 && (i.i[(2, 2)]).abs() < 1e-15);
    }
}
