//! The table as written in TOML: spanned raw values in the table's own angle unit.

use super::validate::{self, Item, Location, TableError, ValidationError, ValidationErrorKind, ValidationErrors};
use super::{Joint, JointFrame, Limits, Link, Loaded, Robot, Transform};
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use std::collections::HashMap;
use std::fmt;
use toml::Spanned;

/// Denavit-Hartenberg convention of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// Distal: `T(i-1, i) = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`.
    Standard,
    /// Proximal (Craig): `T(i-1, i) = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i)`.
    Modified,
    /// General joint frames (URDF style): `T(i-1, i) = origin_i * motion(axis_i, q_i)`, with
    /// `origin` a fixed transform (xyz, rpy) and `axis` any direction in the joint's frame.
    Frames,
}

impl fmt::Display for Convention {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Convention::Standard => "standard",
            Convention::Modified => "modified",
            Convention::Frames => "frames",
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    Revolute,
    Prismatic,
}

impl fmt::Display for JointKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        })
    }
}

/// The unit of every angle in a table (alpha, theta, offset, revolute limits, tool rpy).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum AngleUnit {
    #[serde(rename = "deg")]
    Degree,
    #[serde(rename = "rad")]
    Radian,
}

impl AngleUnit {
    pub fn to_rad(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degree => v.to_radians(),
            AngleUnit::Radian => v,
        }
    }
    /// An angle in radians written in this unit, for messages.
    pub fn from_rad(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degree => v.to_degrees(),
            AngleUnit::Radian => v,
        }
    }
    pub fn symbol(self) -> &'static str {
        match self {
            AngleUnit::Degree => "deg",
            AngleUnit::Radian => "rad",
        }
    }
}

type S<T> = Spanned<T>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable {
    name: String,
    convention: Convention,
    angle_unit: AngleUnit,
    gravity: Option<S<[f64; 3]>>,
    joints: S<Vec<S<RawJoint>>>,
    links: S<Vec<S<RawLink>>>,
    tool: Option<S<RawTool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJoint {
    kind: JointKind,
    alpha: Option<S<f64>>,
    a: Option<S<f64>>,
    /// `convention = "frames"`: the fixed transform from the previous joint's frame.
    origin: Option<S<RawOrigin>>,
    /// `convention = "frames"`: the joint axis in the joint's frame (normalized when read).
    axis: Option<S<[f64; 3]>>,
    d: Option<S<f64>>,
    theta: Option<S<f64>>,
    offset: Option<S<f64>>,
    limits: Option<RawLimits>,
    #[serde(alias = "Jm")]
    rotor_inertia: Option<S<f64>>,
    #[serde(alias = "G")]
    gear_ratio: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOrigin {
    #[serde(default)]
    xyz: [f64; 3],
    /// Roll, pitch, yaw about fixed x, y, z (URDF's rpy), in the table's angle unit.
    #[serde(default)]
    rpy: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    position: Option<S<[f64; 2]>>,
    velocity: Option<S<f64>>,
    torque: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLink {
    mass: Option<S<f64>>,
    com: Option<S<[f64; 3]>>,
    inertia: Option<S<RawInertia>>,
    /// Instead of the three above: the mass properties of a closed triangle mesh.
    mesh: Option<S<RawMesh>>,
}

/// `mesh = { file = "link2.stl", density = 2700 }`: the CAD tool's mass-properties step.
#[derive(Deserialize)]
#[cfg_attr(not(feature = "mesh"), allow(dead_code))]
#[serde(deny_unknown_fields)]
struct RawMesh {
    /// STL (binary or ASCII) or OBJ, relative to the table's directory.
    file: String,
    /// kg/m^3 (of the mesh after `scale`), or the link's total `mass` in kg: exactly one.
    density: Option<f64>,
    mass: Option<f64>,
    /// The mesh's frame in the link frame (xyz in m, rpy in the table's angle unit).
    origin: Option<RawOrigin>,
    /// Multiplies the mesh's coordinates: 0.001 for a CAD export in millimetres.
    scale: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInertia {
    xx: f64,
    yy: f64,
    zz: f64,
    #[serde(default)]
    xy: f64,
    #[serde(default)]
    xz: f64,
    #[serde(default)]
    yz: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTool {
    translation: Option<S<[f64; 3]>>,
    /// Roll, pitch, yaw about fixed x, y, z (URDF's rpy), in the table's angle unit.
    rpy: Option<S<[f64; 3]>>,
}

/// Source positions of fields, for messages.
struct Spans<'t> {
    text: &'t str,
    at: HashMap<(Item, String), usize>,
}

impl Spans<'_> {
    fn put<T>(&mut self, item: Item, field: &str, s: &S<T>) {
        self.at.insert((item, field.to_string()), s.span().start);
    }
    fn locate(&self, item: Item, field: &str) -> Option<Location> {
        self.at.get(&(item, field.to_string())).map(|&o| Location::of_offset(self.text, o))
    }
}

/// Loads a table; `base` is the directory mesh files are relative to (the current directory
/// when `None`).
pub(super) fn load(text: &str, base: Option<&std::path::Path>) -> Result<Loaded, TableError> {
    let raw: RawTable = toml::from_str(text).map_err(|e| TableError::Parse {
        path: None,
        location: e.span().map(|s| Location::of_offset(text, s.start)),
        message: e.message().to_string(),
    })?;
    let mut spans = Spans { text, at: HashMap::new() };
    let unit = raw.angle_unit;
    let mut errors = Vec::new();

    let gravity = match &raw.gravity {
        Some(g) => {
            spans.put(Item::Robot, "gravity", g);
            Vector3::from(*g.get_ref())
        }
        None => Vector3::new(0.0, 0.0, -9.81),
    };
    spans.put(Item::Robot, "joints", &raw.joints);
    // A count mismatch points at the first unmatched entry.
    let (nj, nl) = (raw.joints.get_ref().len(), raw.links.get_ref().len());
    match nl.cmp(&nj) {
        std::cmp::Ordering::Greater => spans.put(Item::Robot, "links", &raw.links.get_ref()[nj]),
        std::cmp::Ordering::Less if nl > 0 => spans.put(Item::Robot, "links", &raw.links.get_ref()[nl - 1]),
        _ => spans.put(Item::Robot, "links", &raw.links),
    }

    let mut joints = Vec::with_capacity(nj);
    for (i, sj) in raw.joints.get_ref().iter().enumerate() {
        let it = Item::Joint(i);
        let j = sj.get_ref();
        let mut get = |name: &str, v: &Option<S<f64>>| {
            v.as_ref().map_or(0.0, |s| {
                spans.put(it, name, s);
                *s.get_ref()
            })
        };
        let alpha = unit.to_rad(get("alpha", &j.alpha));
        let a = get("a", &j.a);
        let d = get("d", &j.d);
        let theta = unit.to_rad(get("theta", &j.theta));
        let offset_raw = get("offset", &j.offset);
        let rotor_inertia = j.rotor_inertia.as_ref().map(|s| {
            spans.put(it, "rotor_inertia", s);
            *s.get_ref()
        });
        let gear_ratio = j.gear_ratio.as_ref().map(|s| {
            spans.put(it, "gear_ratio", s);
            *s.get_ref()
        });
        let (variable_given, offset) = match j.kind {
            JointKind::Revolute => (j.theta.is_some(), unit.to_rad(offset_raw)),
            JointKind::Prismatic => (j.d.is_some(), offset_raw),
        };
        if variable_given {
            let field = if j.kind == JointKind::Revolute { "theta" } else { "d" };
            errors.push(ValidationError {
                item: it,
                field: field.into(),
                location: spans.locate(it, field),
                kind: ValidationErrorKind::JointVariableGiven { kind: j.kind },
            });
        }
        // A revolute joint's limits are angles; a prismatic joint's are lengths.
        let linear = |v: f64| if j.kind == JointKind::Revolute { unit.to_rad(v) } else { v };
        let mut limits = Limits::default();
        if let Some(l) = &j.limits {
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
        }
        // Which fields describe the joint's geometry depends on the convention.
        let frames = raw.convention == Convention::Frames;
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
                ValidationErrorKind::NotInConvention { convention: raw.convention }
            } else if !given && belongs && matches!(field, "alpha" | "a" | "axis") {
                // `d`/`theta` default to 0 and a frames joint's `origin` to the identity.
                spans.put(it, field, sj);
                ValidationErrorKind::MissingField { convention: raw.convention }
            } else {
                continue;
            };
            errors.push(ValidationError { item: it, field: field.into(), location: spans.locate(it, field), kind });
        }
        let joint = if raw.convention == Convention::Frames {
            let origin = j.origin.as_ref().map_or_else(Transform::identity, |o| {
                let o = o.get_ref();
                Transform::from_xyz_rpy(o.xyz, o.rpy.map(|v| unit.to_rad(v)))
            });
            let axis = j.axis.as_ref().map_or([0.0, 0.0, 1.0], |x| *x.get_ref());
            let frame = JointFrame { origin, axis: Vector3::from(axis) };
            Joint::from_frame(j.kind, frame, offset, limits, rotor_inertia, gear_ratio)
        } else {
            let (theta, d) = match j.kind {
                JointKind::Revolute => (0.0, d),
                JointKind::Prismatic => (theta, 0.0),
            };
            Joint::from_dh(raw.convention, j.kind, alpha, a, d, theta, offset, limits, rotor_inertia, gear_ratio)
        };
        joints.push(joint);
    }

    let mut links = Vec::with_capacity(nl);
    let mut sources = Vec::new();
    for (i, sl) in raw.links.get_ref().iter().enumerate() {
        let it = Item::Link(i);
        let l = sl.get_ref();
        if let Some(m) = &l.mass {
            spans.put(it, "mass", m);
        }
        if let Some(c) = &l.com {
            spans.put(it, "com", c);
        }
        if let Some(t) = &l.inertia {
            spans.put(it, "inertia", t);
        }
        let mut fail = |field: &str, kind: ValidationErrorKind, spans: &mut Spans| {
            errors.push(ValidationError { item: it, field: field.into(), location: spans.locate(it, field), kind });
        };
        let link = match (&l.mesh, &l.mass, &l.com, &l.inertia) {
            (None, Some(mass), Some(com), Some(inertia)) => {
                let t = inertia.get_ref();
                Link {
                    mass: *mass.get_ref(),
                    com: Vector3::from(*com.get_ref()),
                    inertia: Matrix3::new(t.xx, t.xy, t.xz, t.xy, t.yy, t.yz, t.xz, t.yz, t.zz),
                }
            }
            (Some(mesh), None, None, None) => {
                spans.put(it, "mesh", mesh);
                match mesh_link(mesh.get_ref(), base, unit) {
                    Ok((link, file)) => {
                        sources.push(file);
                        link
                    }
                    Err(message) => {
                        fail("mesh", ValidationErrorKind::Mesh { message }, &mut spans);
                        Link { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
                    }
                }
            }
            (Some(mesh), ..) => {
                spans.put(it, "mesh", mesh);
                fail("mesh", ValidationErrorKind::MeshAndNumbers, &mut spans);
                Link { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
            }
            (None, mass, com, inertia) => {
                let missing = [("mass", mass.is_none()), ("com", com.is_none()), ("inertia", inertia.is_none())];
                spans.put(it, "link", sl);
                for (field, absent) in missing {
                    if absent {
                        let location = spans.locate(it, "link");
                        errors.push(ValidationError {
                            item: it,
                            field: field.into(),
                            location,
                            kind: ValidationErrorKind::MissingInertial,
                        });
                    }
                }
                Link { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
            }
        };
        links.push(link);
    }

    let tool = match &raw.tool {
        Some(t) => {
            let t = t.get_ref();
            let translation = t.translation.as_ref().map_or([0.0; 3], |s| {
                spans.put(Item::Tool, "translation", s);
                *s.get_ref()
            });
            let mut rpy = t.rpy.as_ref().map_or([0.0; 3], |s| {
                spans.put(Item::Tool, "rpy", s);
                *s.get_ref()
            });
            // Checked here, as written: the rotation built from a non-finite angle is all NaN.
            if let Some(&value) = rpy.iter().find(|v| !v.is_finite()) {
                let kind = ValidationErrorKind::NonFinite { value };
                errors.push(ValidationError { item: Item::Tool, field: "rpy".into(), location: spans.locate(Item::Tool, "rpy"), kind });
                rpy = [0.0; 3];
            }
            Transform::from_xyz_rpy(translation, rpy.map(|v| unit.to_rad(v)))
        }
        None => Transform::identity(),
    };

    let robot = Robot { name: raw.name, convention: raw.convention, gravity, joints, links, tool };
    let locate = |item: Item, field: &str| spans.locate(item, field);
    let checked = validate::validate(&robot, &locate, unit);
    match checked {
        Ok(warnings) if errors.is_empty() => Ok(Loaded { robot, warnings, sources }),
        Ok(_) => Err(TableError::Invalid { path: None, errors: ValidationErrors(errors) }),
        Err(ValidationErrors(more)) => {
            errors.extend(more);
            Err(TableError::Invalid { path: None, errors: ValidationErrors(errors) })
        }
    }
}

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
        Joint { kind, alpha, a, d, theta, offset, limits, rotor_inertia, gear_ratio, before, after, frame: None }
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
        Joint { kind, alpha: 0.0, a: 0.0, d: 0.0, theta: 0.0, offset, limits, rotor_inertia, gear_ratio, before, after, frame: Some(frame) }
    }
}

/// A link's mass properties from its mesh entry, and the mesh file's path.
#[cfg(feature = "mesh")]
fn mesh_link(m: &RawMesh, base: Option<&std::path::Path>, unit: AngleUnit) -> Result<(Link, std::path::PathBuf), String> {
    use super::mesh::{Amount, Mesh, Placement};
    let file = base.map_or_else(|| std::path::PathBuf::from(&m.file), |b| b.join(&m.file));
    let amount = match (m.density, m.mass) {
        (Some(rho), None) => Amount::Density(rho),
        (None, Some(mass)) => Amount::Mass(mass),
        _ => return Err("give exactly one of `density` (kg/m^3) and `mass` (kg)".into()),
    };
    let mesh = Mesh::from_path(&file).map_err(|e| e.to_string())?;
    let mesh = match m.scale {
        Some(s) => mesh.scaled(s).map_err(|e| e.to_string())?,
        None => mesh,
    };
    let origin = m.origin.as_ref().map_or(Placement::identity(), |o| Placement::from_xyz_rpy(o.xyz, o.rpy.map(|v| unit.to_rad(v))));
    let p = mesh.mass_properties(amount, &origin).map_err(|e| e.to_string())?;
    Ok((Link { mass: p.mass, com: p.com, inertia: p.inertia }, file))
}

#[cfg(not(feature = "mesh"))]
fn mesh_link(_: &RawMesh, _: Option<&std::path::Path>, _: AngleUnit) -> Result<(Link, std::path::PathBuf), String> {
    Err("this build has no mesh support: enable codegen's feature `mesh`".into())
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
