//! A table's `[[joints]]` entry: D-H numbers or a frame, limits, rotor, and the checks that
//! need the entry as written (which fields the convention allows, the joint variable).

use super::{RawFriction, RawJoint, RawLimits, RawTable, S, Spans, error};
use crate::model::validate::{Item, ValidationError, ValidationErrorKind};
use crate::model::{AngleUnit, Convention, Friction, Joint, JointFrame, JointKind, Limits, Transform};
use nalgebra::Vector3;

/// Joint `i` in SI units and radians; what is wrong with it goes to `errors`.
pub(super) fn read(sj: &S<RawJoint>, i: usize, raw: &RawTable, spans: &mut Spans, errors: &mut Vec<ValidationError>) -> Joint {
    let (it, j, unit) = (Item::Joint(i), sj.get_ref(), raw.angle_unit);
    let mut number = |name: &str, v: &Option<S<f64>>| {
        v.as_ref().map(|s| {
            spans.put(it, name, s);
            *s.get_ref()
        })
    };
    let (alpha, a) = (unit.to_rad(number("alpha", &j.alpha).unwrap_or(0.0)), number("a", &j.a).unwrap_or(0.0));
    let (d, theta) = (number("d", &j.d).unwrap_or(0.0), unit.to_rad(number("theta", &j.theta).unwrap_or(0.0)));
    let offset_raw = number("offset", &j.offset).unwrap_or(0.0);
    let (rotor_inertia, gear_ratio) = (number("rotor_inertia", &j.rotor_inertia), number("gear_ratio", &j.gear_ratio));
    let offset = match j.kind {
        JointKind::Revolute => unit.to_rad(offset_raw),
        JointKind::Prismatic => offset_raw,
    };
    check_variable(j, it, spans, errors);
    let limits = j.limits.as_ref().map_or_else(Limits::default, |l| read_limits(l, j.kind, unit, it, spans));
    check_geometry(sj, it, raw.convention, spans, errors);
    let friction = j.friction.as_ref().map_or_else(Friction::default, |f| read_friction(f, it, spans));
    let mut joint = if raw.convention == Convention::Frames {
        let origin = j.origin.as_ref().map_or_else(Transform::identity, |o| {
            let o = o.get_ref();
            Transform::from_xyz_rpy(o.xyz, o.rpy.map(|v| unit.to_rad(v)))
        });
        let axis = j.axis.as_ref().map_or([0.0, 0.0, 1.0], |x| *x.get_ref());
        Joint::from_frame(j.kind, JointFrame { origin, axis: Vector3::from(axis) }, offset, limits, rotor_inertia, gear_ratio)
    } else {
        let (theta, d) = match j.kind {
            JointKind::Revolute => (0.0, d),
            JointKind::Prismatic => (theta, 0.0),
        };
        Joint::from_dh(raw.convention, j.kind, alpha, a, d, theta, offset, limits, rotor_inertia, gear_ratio)
    };
    joint.friction = friction;
    joint
}

/// `friction = { viscous, coulomb }` as written (no angle in it: N m s/rad is per radian
/// whatever the table's angle unit); a missing key is 0.
fn read_friction(f: &RawFriction, it: Item, spans: &mut Spans) -> Friction {
    let mut value = |name: &str, v: &Option<S<f64>>| {
        v.as_ref().map_or(0.0, |s| {
            spans.put(it, name, s);
            *s.get_ref()
        })
    };
    Friction { viscous: value("friction.viscous", &f.viscous), coulomb: value("friction.coulomb", &f.coulomb) }
}

/// `theta` on a revolute joint (or `d` on a prismatic one) is the joint variable, not a constant.
fn check_variable(j: &RawJoint, it: Item, spans: &Spans, errors: &mut Vec<ValidationError>) {
    let (field, given) = match j.kind {
        JointKind::Revolute => ("theta", j.theta.is_some()),
        JointKind::Prismatic => ("d", j.d.is_some()),
    };
    if given {
        errors.push(error(spans, it, field, ValidationErrorKind::JointVariableGiven { kind: j.kind }));
    }
}

/// A revolute joint's limits are angles; a prismatic joint's are lengths.
fn read_limits(l: &RawLimits, kind: JointKind, unit: AngleUnit, it: Item, spans: &mut Spans) -> Limits {
    let linear = |v: f64| if kind == JointKind::Revolute { unit.to_rad(v) } else { v };
    let mut limits = Limits::default();
    if let Some(p) = &l.position {
        spans.put(it, "limits.position", p);
        limits.position = Some(p.get_ref().map(linear));
    }
    if let Some(v) = &l.velocity {
        spans.put(it, "limits.velocity", v);
        limits.velocity = Some(linear(*v.get_ref()));
    }
    if let Some(t) = &l.torque {
        spans.put(it, "limits.torque", t);
        limits.torque = Some(*t.get_ref());
    }
    limits
}

/// Which fields describe the joint's geometry depends on the convention: D-H numbers, or an
/// origin and an axis.
fn check_geometry(sj: &S<RawJoint>, it: Item, convention: Convention, spans: &mut Spans, errors: &mut Vec<ValidationError>) {
    let j = sj.get_ref();
    let frames = convention == Convention::Frames;
    if let Some(o) = &j.origin {
        spans.put(it, "origin", o);
    }
    if let Some(x) = &j.axis {
        spans.put(it, "axis", x);
    }
    // The length (angle) that is not the joint variable is a D-H number too.
    let (other, other_given) = match j.kind {
        JointKind::Revolute => ("d", j.d.is_some()),
        JointKind::Prismatic => ("theta", j.theta.is_some()),
    };
    let geometry = [
        ("alpha", j.alpha.is_some(), !frames),
        ("a", j.a.is_some(), !frames),
        (other, other_given, !frames),
        ("origin", j.origin.is_some(), frames),
        ("axis", j.axis.is_some(), frames),
    ];
    for (field, given, belongs) in geometry {
        let kind = if given && !belongs {
            ValidationErrorKind::NotInConvention { convention }
        } else if !given && belongs && matches!(field, "alpha" | "a" | "axis") {
            // `d`/`theta` default to 0 and a frames joint's `origin` to the identity.
            spans.put(it, field, sj);
            ValidationErrorKind::MissingField { convention }
        } else {
            continue;
        };
        errors.push(error(spans, it, field, kind));
    }
}
