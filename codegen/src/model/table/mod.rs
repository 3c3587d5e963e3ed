//! The table as written in TOML: spanned raw values in the table's own angle unit.

mod joint;
mod link;
mod tool;
mod write;

pub use write::to_table;

use super::validate::{self, Item, Location, TableError, ValidationError, ValidationErrorKind, ValidationErrors};
use super::{Loaded, Robot};
use nalgebra::Vector3;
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
pub(super) struct RawTable {
    pub(super) name: String,
    pub(super) convention: Convention,
    pub(super) angle_unit: AngleUnit,
    pub(super) gravity: Option<S<[f64; 3]>>,
    pub(super) joints: S<Vec<S<RawJoint>>>,
    pub(super) links: S<Vec<S<RawLink>>>,
    pub(super) tool: Option<S<RawTool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawJoint {
    pub(super) kind: JointKind,
    pub(super) alpha: Option<S<f64>>,
    pub(super) a: Option<S<f64>>,
    /// `convention = "frames"`: the fixed transform from the previous joint's frame.
    pub(super) origin: Option<S<RawOrigin>>,
    /// `convention = "frames"`: the joint axis in the joint's frame (normalized when read).
    pub(super) axis: Option<S<[f64; 3]>>,
    pub(super) d: Option<S<f64>>,
    pub(super) theta: Option<S<f64>>,
    pub(super) offset: Option<S<f64>>,
    pub(super) limits: Option<RawLimits>,
    #[serde(alias = "Jm")]
    pub(super) rotor_inertia: Option<S<f64>>,
    #[serde(alias = "G")]
    pub(super) gear_ratio: Option<S<f64>>,
    /// `friction = { viscous = 0.8, coulomb = 1.5 }`: N m s/rad and N m (N s/m and N for a
    /// prismatic joint); each key defaults to 0.
    pub(super) friction: Option<RawFriction>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFriction {
    pub(super) viscous: Option<S<f64>>,
    pub(super) coulomb: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOrigin {
    #[serde(default)]
    pub(super) xyz: [f64; 3],
    /// Roll, pitch, yaw about fixed x, y, z (URDF's rpy), in the table's angle unit.
    #[serde(default)]
    pub(super) rpy: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLimits {
    pub(super) position: Option<S<[f64; 2]>>,
    pub(super) velocity: Option<S<f64>>,
    pub(super) torque: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLink {
    pub(super) mass: Option<S<f64>>,
    pub(super) com: Option<S<[f64; 3]>>,
    pub(super) inertia: Option<S<RawInertia>>,
    /// Instead of the three above: the mass properties of a closed triangle mesh.
    pub(super) mesh: Option<S<RawMesh>>,
}

/// `mesh = { file = "link2.stl", density = 2700 }`: the CAD tool's mass-properties step.
#[derive(Deserialize)]
#[cfg_attr(not(feature = "mesh"), allow(dead_code))]
#[serde(deny_unknown_fields)]
pub(super) struct RawMesh {
    /// STL (binary or ASCII) or OBJ, relative to the table's directory.
    pub(super) file: String,
    /// kg/m^3 (of the mesh after `scale`), or the link's total `mass` in kg: exactly one.
    pub(super) density: Option<f64>,
    pub(super) mass: Option<f64>,
    /// The mesh's frame in the link frame (xyz in m, rpy in the table's angle unit).
    pub(super) origin: Option<RawOrigin>,
    /// Multiplies the mesh's coordinates: 0.001 for a CAD export in millimetres.
    pub(super) scale: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawInertia {
    pub(super) xx: f64,
    pub(super) yy: f64,
    pub(super) zz: f64,
    #[serde(default)]
    pub(super) xy: f64,
    #[serde(default)]
    pub(super) xz: f64,
    #[serde(default)]
    pub(super) yz: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTool {
    pub(super) translation: Option<S<[f64; 3]>>,
    /// Roll, pitch, yaw about fixed x, y, z (URDF's rpy), in the table's angle unit.
    pub(super) rpy: Option<S<[f64; 3]>>,
}

/// Source positions of fields, for messages.
pub(super) struct Spans<'t> {
    text: &'t str,
    at: HashMap<(Item, String), usize>,
}

impl Spans<'_> {
    pub(super) fn put<T>(&mut self, item: Item, field: &str, s: &S<T>) {
        self.at.insert((item, field.to_string()), s.span().start);
    }
    pub(super) fn locate(&self, item: Item, field: &str) -> Option<Location> {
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
    let mut errors = Vec::new();
    let gravity = read_gravity(&raw, &mut spans);
    locate_counts(&raw, &mut spans);
    let joints = raw.joints.get_ref().iter().enumerate().map(|(i, j)| joint::read(j, i, &raw, &mut spans, &mut errors)).collect();
    let (mut links, mut sources) = (Vec::new(), Vec::new());
    for (i, l) in raw.links.get_ref().iter().enumerate() {
        links.push(link::read(l, i, base, raw.angle_unit, &mut spans, &mut errors, &mut sources));
    }
    let tool = tool::read(raw.tool.as_ref(), raw.angle_unit, &mut spans, &mut errors);
    let robot = Robot { name: raw.name, convention: raw.convention, gravity, joints, links, tool };
    let checked =
        validate::validate(&robot, &|item: Item, field: &str| spans.locate(item, field), raw.angle_unit, validate::InertiaRule::Physical);
    match checked {
        Ok(warnings) if errors.is_empty() => Ok(Loaded { robot, warnings, sources }),
        Ok(_) => Err(TableError::Invalid { path: None, errors: ValidationErrors(errors) }),
        Err(ValidationErrors(more)) => {
            errors.extend(more);
            Err(TableError::Invalid { path: None, errors: ValidationErrors(errors) })
        }
    }
}

fn read_gravity(raw: &RawTable, spans: &mut Spans) -> Vector3<f64> {
    match &raw.gravity {
        Some(g) => {
            spans.put(Item::Robot, "gravity", g);
            Vector3::from(*g.get_ref())
        }
        None => Vector3::new(0.0, 0.0, -9.81),
    }
}

/// Where a joint/link count mismatch is reported: at the first unmatched entry.
fn locate_counts(raw: &RawTable, spans: &mut Spans) {
    spans.put(Item::Robot, "joints", &raw.joints);
    let (nj, nl) = (raw.joints.get_ref().len(), raw.links.get_ref().len());
    match nl.cmp(&nj) {
        std::cmp::Ordering::Greater => spans.put(Item::Robot, "links", &raw.links.get_ref()[nj]),
        std::cmp::Ordering::Less if nl > 0 => spans.put(Item::Robot, "links", &raw.links.get_ref()[nl - 1]),
        _ => spans.put(Item::Robot, "links", &raw.links),
    }
}

/// An error about `field` of `item`, located from the spans recorded so far.
fn error(spans: &Spans, item: Item, field: &str, kind: ValidationErrorKind) -> ValidationError {
    ValidationError { item, field: field.into(), location: spans.locate(item, field), kind }
}
