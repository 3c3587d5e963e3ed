//! The environment: a plane the controller does not know, touched by the end-effector point.

use nalgebra::{Unit, Vector3};
use std::fmt;

/// A rigid plane modelled as a unilateral spring-damper (penalty contact). The free side is the
/// side the normal points to; the end-effector point penetrates when it is behind the plane.
/// Frictionless: the contact force is along the normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    point: Vector3<f64>,
    normal: Unit<Vector3<f64>>,
    stiffness: f64,
    damping: f64,
}

/// The contact at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Contact {
    /// How far the end effector is behind the plane (m); 0 when free.
    pub penetration: f64,
    /// The force the wall exerts on the end effector (N, base axes): along the normal, never
    /// pulling.
    pub force: Vector3<f64>,
}

impl Contact {
    pub fn is_touching(&self) -> bool {
        self.penetration > 0.0
    }
}

/// A wall parameter out of range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallError {
    Point,
    Normal,
    Stiffness(f64),
    Damping(f64),
}

impl fmt::Display for WallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WallError::Point => f.write_str("wall point: every coordinate must be finite (m)"),
            WallError::Normal => f.write_str("wall normal: give a finite, non-zero vector pointing out of the wall"),
            WallError::Stiffness(k) => write!(f, "wall stiffness {k} N/m: it must be finite and > 0"),
            WallError::Damping(c) => write!(f, "wall damping {c} N s/m: it must be finite and >= 0"),
        }
    }
}

impl std::error::Error for WallError {}

impl Wall {
    /// The plane through `point` with outward `normal` (any non-zero length), stiffness (N/m)
    /// and damping (N s/m).
    pub fn new(point: Vector3<f64>, normal: Vector3<f64>, stiffness: f64, damping: f64) -> Result<Self, WallError> {
        if !point.iter().all(|x| x.is_finite()) {
            return Err(WallError::Point);
        }
        let normal = Unit::try_new(normal, 1e-12).filter(|n| n.iter().all(|x| x.is_finite())).ok_or(WallError::Normal)?;
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(WallError::Stiffness(stiffness));
        }
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(WallError::Damping(damping));
        }
        Ok(Wall { point, normal, stiffness, damping })
    }

    /// The contact of the end-effector point at `position` moving with `velocity` (m, m/s):
    /// `f = max(0, k d + c d') n` with penetration `d = (point - position) . n`. The damping acts
    /// only while touching, and the force never pulls, so the wall releases cleanly.
    pub fn contact(&self, position: &Vector3<f64>, velocity: &Vector3<f64>) -> Contact {
        let depth = (self.point - position).dot(&self.normal);
        if depth.is_nan() || depth <= 0.0 {
            return Contact::default();
        }
        let rate = -velocity.dot(&self.normal);
        let magnitude = (self.stiffness * depth + self.damping * rate).max(0.0);
        Contact { penetration: depth, force: magnitude * self.normal.into_inner() }
    }

    pub fn point(&self) -> &Vector3<f64> {
        &self.point
    }

    pub fn normal(&self) -> &Unit<Vector3<f64>> {
        &self.normal
    }

    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The signed distance of `position` from the plane (m, positive on the free side).
    pub fn distance(&self, position: &Vector3<f64>) -> f64 {
        (position - self.point).dot(&self.normal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall() -> Wall {
        Wall::new(Vector3::new(0.7, 0.0, 0.0), Vector3::new(-2.0, 0.0, 0.0), 1e4, 50.0).unwrap()
    }

    #[test]
    fn free_side_has_no_force() {
        let c = wall().contact(&Vector3::new(0.69, 0.3, 0.1), &Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(c, Contact::default());
        assert!(!c.is_touching());
        assert!((wall().distance(&Vector3::new(0.69, 0.0, 0.0)) - 0.01).abs() < 1e-15);
    }

    #[test]
    fn penetration_gives_spring_and_damper_along_the_normal() {
        let c = wall().contact(&Vector3::new(0.701, 0.2, -0.1), &Vector3::new(0.1, 0.5, 0.0));
        assert!((c.penetration - 0.001).abs() < 1e-12);
        // k d + c d' = 10 + 5 N, pushing back along -x; the tangential velocity does nothing.
        assert!((c.force - Vector3::new(-15.0, 0.0, 0.0)).norm() < 1e-9, "{}", c.force);
    }

    #[test]
    fn never_pulls_while_leaving() {
        let c = wall().contact(&Vector3::new(0.7001, 0.0, 0.0), &Vector3::new(-1.0, 0.0, 0.0));
        assert!(c.is_touching() && c.force == Vector3::zeros());
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = Vector3::zeros();
        assert_eq!(Wall::new(p, Vector3::zeros(), 1.0, 0.0), Err(WallError::Normal));
        assert_eq!(Wall::new(p, Vector3::x(), -1.0, 0.0), Err(WallError::Stiffness(-1.0)));
        assert!(matches!(Wall::new(p, Vector3::x(), 1.0, f64::NAN), Err(WallError::Damping(_))));
        assert_eq!(Wall::new(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::x(), 1.0, 0.0), Err(WallError::Point));
        assert!(WallError::Normal.to_string().contains("normal"));
    }
}
