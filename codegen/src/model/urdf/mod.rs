//! URDF in and out: a serial chain of revolute, continuous, prismatic and fixed joints becomes a
//! [`Robot`] with general joint frames (`convention = "frames"`), and any robot can be written as
//! URDF for viewers and simulators.
//!
//! Input limits: before any parser sees the text, a linear, non-recursive pre-scan (`scan`)
//! refuses a document over [`MAX_URDF_BYTES`], nested deeper than [`MAX_XML_DEPTH`], with more
//! than [`MAX_XML_NODES`] nodes or [`MAX_XML_ATTRIBUTES`] attributes on one element, or with any
//! DTD (`<!DOCTYPE`, `<!ENTITY`: a robot needs none, and entities are how a small file expands to
//! gigabytes). The parsers recurse and allocate per node, so hostile XML would otherwise
//! overflow the stack or run for minutes; every real URDF is far inside these limits.
//!
//! Import (parsed by the `urdf-rs` crate):
//! - The chain runs from the root link (the one that is no joint's child) to the tip: the named
//!   `tip` link, or the chain's last link. A link with two child joints (a branch), two parent
//!   joints (a loop) or a floating, planar or spherical joint is an error naming the element.
//! - A moving joint's origin is composed with every fixed joint before it; a link attached by a
//!   fixed joint merges its inertia into the moving link it hangs from (the base's are dropped,
//!   as they never move); the fixed joints after the last moving joint, up to the tip, become
//!   the tool transform. A link whose own tensor no mass distribution has (negative principal
//!   moment, or the triangle inequality broken) is a warning when it is merged or dropped, and
//!   the merged tensor of every moving link is checked like a table's (an error).
//! - `<inertial>`'s origin (xyz and rpy) places the centre of mass and rotates the tensor into the
//!   link frame: `I_link = R I R^T`. A link that moves needs an `<inertial>`; a massless one says
//!   so with `mass value="0"`.
//! - Right angles: URDF files write pi/2 with a few digits (`1.5708`, `1.570796325`), and the
//!   exact angle keeps the structural zeros that make the generated code compact. A roll, pitch
//!   or yaw (of joint and inertial origins) is taken as the nearest multiple of 90 degrees, with a
//!   warning, when it is within [`RIGHT_ANGLE_SNAP`] of it *and* within two units of its own last
//!   written digit: `1.5708` and `1.570796325` snap, while `1.570800` or `1.5707970` (written
//!   past the digit where they leave pi/2) are meant as written and stay. Differences below
//!   1e-12 rad (`6.123233995736766e-17`, float noise) always snap.
//! - `<limit>`: lower < upper becomes the position limit (a continuous joint has none); a
//!   positive `effort` and `velocity` the torque and velocity limits.
//! - `<dynamics damping=".." friction=".."/>` of a moving joint is its friction: `damping` the
//!   viscous coefficient (N m s/rad, N s/m), `friction` the Coulomb one (N m, N); both default to
//!   0 and must be finite and >= 0 (an error naming the joint and `friction.viscous` or
//!   `friction.coulomb`). A fixed joint's `<dynamics>` is ignored.
//! - URDF has no rotor inertia and no gravity: the export writes them as `<js10 rotor_inertia=".."
//!   gear_ratio=".."/>` inside the joint and `<js10 gravity="x y z"/>` under `<robot>`, which the
//!   import reads back and other tools ignore. Without it gravity is (0, 0, -9.81).
//! - Strict mode ([`LoadOptions`]): every warning is an error.
//!
//! Export: link i's URDF frame is the joint frame `J_i` of the model (the joint axis is z), so
//! every joint is `origin = after_(i-1) before_i` with `axis = 0 0 1`; the inertia is re-expressed
//! in `J_i`, a joint's non-zero friction becomes its `<dynamics damping friction>`, and the tool becomes a fixed joint to a `tool0` link. Import after export gives the
//! same dynamics (to rounding).

mod chain;
mod export;
mod extras;
mod scan;
mod snap;

pub use export::to_urdf;
pub use scan::{MAX_URDF_BYTES, MAX_XML_ATTRIBUTES, MAX_XML_DEPTH, MAX_XML_NODES};
pub use snap::RIGHT_ANGLE_SNAP;

use super::validate::{self, Item, Location, TableError};
use super::{Convention, Finding, Friction, Joint, JointFrame, JointKind, Limits, Link, LoadOptions, Loaded, Robot, Transform};
use chain::Chain;
use extras::{Extras, Notes};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// Reads a URDF document's serial chain up to `tip` (a link name; the chain's end if `None`).
pub fn load(text: &str, tip: Option<&str>, options: &LoadOptions) -> Result<Loaded, TableError> {
    scan::scan(text).map_err(|e| limit_error(e, Some(text)))?;
    let urdf = urdf_rs::read_from_string(text).map_err(|e| urdf_error(format!("not a valid URDF document: {e}")))?;
    let extras = Extras::read(text)?;
    let chain = Chain::new(&urdf, tip)?;
    let mut notes = Notes::default();
    let mut body = Body::walk(&urdf, &extras, &chain, &mut notes)?;
    if body.joints.is_empty() {
        return Err(urdf_error(format!("the chain from link \"{}\" has no moving joint", urdf.links[chain.root].name)));
    }
    body.attach_below_tip(&urdf, &extras, &chain, &mut notes)?;
    let robot = Robot {
        name: if urdf.name.is_empty() { "robot".into() } else { urdf.name.clone() },
        convention: Convention::Frames,
        gravity: extras.gravity.unwrap_or(Vector3::new(0.0, 0.0, -9.81)),
        joints: body.joints,
        links: body.links,
        tool: body.pending,
    };
    let mut warnings = checked(&robot, &body.names)?;
    warnings.extend(notes.findings());
    options.apply(Loaded { robot, warnings, sources: Vec::new() })
}

/// The size limit alone, for a file not yet read.
pub(super) fn check_size(bytes: usize) -> Result<(), TableError> {
    scan::check_size(bytes).map_err(|e| limit_error(e, None))
}

fn limit_error(e: scan::Exceeded, text: Option<&str>) -> TableError {
    let location = text.zip(e.offset).map(|(text, at)| Location::of_offset(text, at));
    TableError::Limit { path: None, what: e.what, found: e.found, limit: e.limit, location, fix: e.fix }
}

/// The chain's moving joints and links as they are composed from the URDF.
struct Body {
    joints: Vec<Joint>,
    links: Vec<Link>,
    /// Each moving joint's and link's URDF names, for messages.
    names: Vec<(String, String)>,
    /// The fixed transform from the current body's frame (the base, then the last moving link)
    /// to the frame the chain has reached.
    pending: Transform,
}

impl Body {
    fn walk(urdf: &urdf_rs::Robot, extras: &Extras, chain: &Chain, notes: &mut Notes) -> Result<Body, TableError> {
        let mut body = Body { joints: Vec::new(), links: Vec::new(), names: Vec::new(), pending: Transform::identity() };
        for &j in &chain.joints {
            let joint = &urdf.joints[j];
            let (rpy, snapped) = snap::snap_rpy(joint.origin.rpy.0, extras.joint_rpy(&joint.name));
            notes.snapped += snapped;
            let origin = body.pending.compose(&Transform::from_xyz_rpy(joint.origin.xyz.0, rpy));
            let child = chain.link(&joint.child.link)?;
            let inertial = extras.inertial(&urdf.links[child], moving(&joint.joint_type), notes)?;
            if joint.joint_type == urdf_rs::JointType::Fixed {
                body.pending = origin;
                // Rigidly attached to the current body: merge (the base's never moves).
                if let (Some(last), Some(part)) = (body.links.last_mut(), inertial) {
                    *last = merge(last, &place(&part, &body.pending));
                }
                continue;
            }
            let kind = if joint.joint_type == urdf_rs::JointType::Prismatic { JointKind::Prismatic } else { JointKind::Revolute };
            let axis = Vector3::from(joint.axis.xyz.0);
            if axis.norm().is_nan() || axis.norm() <= 0.0 {
                return Err(urdf_error(format!("joint \"{}\": <axis xyz> has zero length; give the direction it moves along", joint.name)));
            }
            let (rotor_inertia, gear_ratio) = extras.rotor(&joint.name);
            let frame = JointFrame { origin, axis };
            let mut moving_joint = Joint::from_frame(kind, frame, 0.0, limits(joint), rotor_inertia, gear_ratio);
            moving_joint.friction =
                joint.dynamics.as_ref().map_or_else(Friction::default, |d| Friction { viscous: d.damping, coulomb: d.friction });
            body.joints.push(moving_joint);
            body.links.push(inertial.unwrap_or(Link { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }));
            body.names.push((joint.name.clone(), urdf.links[child].name.clone()));
            body.pending = Transform::identity();
        }
        Ok(body)
    }

    /// Parts fixed below the tip: placed from the tip's frame, carried by the last moving link.
    fn attach_below_tip(&mut self, urdf: &urdf_rs::Robot, extras: &Extras, chain: &Chain, notes: &mut Notes) -> Result<(), TableError> {
        let mut below_tip: HashMap<&str, Transform> = HashMap::new();
        for &j in &chain.attached {
            let joint = &urdf.joints[j];
            let parent = below_tip.get(joint.parent.link.as_str()).copied().unwrap_or_else(Transform::identity);
            let at = parent.compose(&pose(&joint.origin));
            below_tip.insert(joint.child.link.as_str(), at);
            let part = extras.inertial(&urdf.links[chain.link(&joint.child.link)?], false, notes)?;
            if let (Some(body), Some(part)) = (self.links.last_mut(), part) {
                *body = merge(body, &place(&part, &self.pending.compose(&at)));
            }
        }
        Ok(())
    }
}

/// The table's rules on the composed robot, with the URDF's element names in the messages: its
/// findings, or every error as one.
fn checked(robot: &Robot, names: &[(String, String)]) -> Result<Vec<Finding>, TableError> {
    let rename = |item: Item, text: String| match item {
        Item::Joint(i) => text.replacen(&item.to_string(), &format!("joint \"{}\"", names[i].0), 1),
        Item::Link(i) => text.replacen(&item.to_string(), &format!("link \"{}\"", names[i].1), 1),
        _ => text,
    };
    match validate::validate(robot, &|_, _| None, super::AngleUnit::Radian, validate::InertiaRule::Lenient) {
        // Findings keep the chain's numbering; their message says which URDF element it is.
        Ok(findings) => Ok(findings
            .into_iter()
            .map(|mut w| {
                w.message = format!("{}: {}", rename(w.item, w.item.to_string()), w.message);
                w
            })
            .collect()),
        Err(errors) => Err(urdf_error(errors.0.iter().map(|e| rename(e.item, e.to_string())).collect::<Vec<_>>().join("\n"))),
    }
}

pub(super) fn urdf_error(message: String) -> TableError {
    TableError::Urdf { path: None, message }
}

pub(super) fn moving(kind: &urdf_rs::JointType) -> bool {
    !matches!(kind, urdf_rs::JointType::Fixed)
}

/// `xyz` and `rpy` as a transform.
fn pose(p: &urdf_rs::Pose) -> Transform {
    Transform::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

fn limits(joint: &urdf_rs::Joint) -> Limits {
    let l = &joint.limit;
    let positive = |v: f64| (v.is_finite() && v > 0.0).then_some(v);
    let bounded = joint.joint_type != urdf_rs::JointType::Continuous && l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper;
    Limits { position: bounded.then_some([l.lower, l.upper]), velocity: positive(l.velocity), torque: positive(l.effort) }
}

/// The inertia `part` (given in some frame) seen from the frame that `to_body` places it in.
pub(super) fn place(part: &Link, to_body: &Transform) -> Link {
    let r = to_body.rotation;
    Link { mass: part.mass, com: to_body.rotation * part.com + to_body.translation, inertia: r * part.inertia * r.transpose() }
}

/// Two rigidly joined bodies (both in the same frame) as one: masses add, the centre of mass is
/// the weighted mean, the tensors move to it by the parallel-axis theorem.
fn merge(a: &Link, b: &Link) -> Link {
    let mass = a.mass + b.mass;
    if mass <= 0.0 {
        return Link { mass: 0.0, com: Vector3::zeros(), inertia: a.inertia + b.inertia };
    }
    let com = (a.com * a.mass + b.com * b.mass) / mass;
    let shift = |l: &Link| {
        let d = l.com - com;
        l.inertia + l.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
    };
    Link { mass, com, inertia: shift(a) + shift(b) }
}
