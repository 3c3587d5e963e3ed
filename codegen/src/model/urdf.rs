//! URDF in and out: a serial chain of revolute, continuous, prismatic and fixed joints becomes a
//! [`Robot`] with general joint frames (`convention = "frames"`), and any robot can be written as
//! URDF for viewers and simulators.
//!
//! Import (parsed by the `urdf-rs` crate):
//! - The chain runs from the root link (the one that is no joint's child) to the tip: the named
//!   `tip` link, or the chain's last link. A link with two child joints (a branch), two parent
//!   joints (a loop) or a floating, planar or spherical joint is an error naming the element.
//! - A moving joint's origin is composed with every fixed joint before it; a link attached by a
//!   fixed joint merges its inertia into the moving link it hangs from (the base's are dropped,
//!   as they never move); the fixed joints after the last moving joint, up to the tip, become
//!   the tool transform.
//! - `<inertial>`'s origin (xyz and rpy) places the centre of mass and rotates the tensor into the
//!   link frame: `I_link = R I R^T`.
//! - Angles (joint and inertial origins) within [`RIGHT_ANGLE_SNAP`] of a multiple of 90 degrees
//!   are taken as exactly that, with a warning: URDF files write pi/2 with a few digits, and the
//!   exact angle keeps the structural zeros that make the generated code compact. A link that moves needs an `<inertial>`; a massless one says
//!   so with `mass value="0"`.
//! - `<limit>`: lower < upper becomes the position limit (a continuous joint has none); a
//!   positive `effort` and `velocity` the torque and velocity limits.
//! - URDF has no rotor inertia and no gravity: the export writes them as `<js10 rotor_inertia=".."
//!   gear_ratio=".."/>` inside the joint and `<js10 gravity="x y z"/>` under `<robot>`, which the
//!   import reads back and other tools ignore. Without it gravity is (0, 0, -9.81).
//!
//! Export: link i's URDF frame is the joint frame `J_i` of the model (the joint axis is z), so
//! every joint is `origin = after_(i-1) before_i` with `axis = 0 0 1`; the inertia is re-expressed
//! in `J_i`, and the tool becomes a fixed joint to a `tool0` link. Import after export gives the
//! same dynamics (to rounding).

use super::validate::{self, Item, TableError};
use super::{Convention, Joint, JointFrame, JointKind, Limits, Link, Loaded, Robot, Transform};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::HashMap;
use std::fmt::Write as _;

/// Reads a URDF document's serial chain up to `tip` (a link name; the chain's end if `None`).
pub fn load(text: &str, tip: Option<&str>) -> Result<Loaded, TableError> {
    let urdf = urdf_rs::read_from_string(text).map_err(|e| urdf_error(format!("not a valid URDF document: {e}")))?;
    let extras = Extras::read(text)?;
    let chain = Chain::new(&urdf, tip)?;

    let mut joints = Vec::new();
    let mut links: Vec<Link> = Vec::new();
    let mut names: Vec<(String, String)> = Vec::new();
    // The fixed transform from the current body's frame (the base, then the last moving link)
    // to the frame the chain has reached.
    let mut pending = Transform::identity();
    let mut snapped_angles = 0;
    for &j in &chain.joints {
        let joint = &urdf.joints[j];
        let (rpy, snapped) = snap_right_angles(joint.origin.rpy.0);
        snapped_angles += snapped;
        let origin = pending.compose(&Transform::from_xyz_rpy(joint.origin.xyz.0, rpy));
        let child = chain.link(&joint.child.link)?;
        let inertial = extras.inertial(&urdf.links[child], moving(&joint.joint_type))?;
        match joint.joint_type {
            urdf_rs::JointType::Fixed => {
                pending = origin;
                // Rigidly attached to the current body: merge (the base's never moves).
                if let (Some(body), Some(part)) = (links.last_mut(), inertial) {
                    *body = merge(body, &place(&part, &pending));
                }
            }
            ref kind => {
                let kind = match kind {
                    urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                    _ => JointKind::Revolute,
                };
                let axis = Vector3::from(joint.axis.xyz.0);
                if axis.norm().is_nan() || axis.norm() <= 0.0 {
                    return Err(urdf_error(format!(
                        "joint \"{}\": <axis xyz> has zero length; give the direction it moves along",
                        joint.name
                    )));
                }
                let limits = limits(joint);
                let (rotor_inertia, gear_ratio) = extras.rotor(&joint.name);
                joints.push(Joint::from_frame(kind, JointFrame { origin, axis }, 0.0, limits, rotor_inertia, gear_ratio));
                links.push(inertial.unwrap_or(Link { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }));
                names.push((joint.name.clone(), urdf.links[child].name.clone()));
                pending = Transform::identity();
            }
        }
    }
    if joints.is_empty() {
        return Err(urdf_error(format!("the chain from link \"{}\" has no moving joint", urdf.links[chain.root].name)));
    }
    // Parts fixed below the tip: placed from the tip's frame, carried by the last moving link.
    let mut below_tip: HashMap<&str, Transform> = HashMap::new();
    for &j in &chain.attached {
        let joint = &urdf.joints[j];
        let parent = below_tip.get(joint.parent.link.as_str()).copied().unwrap_or_else(Transform::identity);
        let at = parent.compose(&pose(&joint.origin));
        below_tip.insert(joint.child.link.as_str(), at);
        if let (Some(body), Some(part)) = (links.last_mut(), extras.inertial(&urdf.links[chain.link(&joint.child.link)?], false)?) {
            *body = merge(body, &place(&part, &pending.compose(&at)));
        }
    }
    let robot = Robot {
        name: if urdf.name.is_empty() { "robot".into() } else { urdf.name.clone() },
        convention: Convention::Frames,
        gravity: extras.gravity.unwrap_or(Vector3::new(0.0, 0.0, -9.81)),
        joints,
        links,
        tool: pending,
    };
    // The table's rules, with the URDF's element names in the messages.
    let rename = |item: Item, text: String| match item {
        Item::Joint(i) => text.replacen(&item.to_string(), &format!("joint \"{}\"", names[i].0), 1),
        Item::Link(i) => text.replacen(&item.to_string(), &format!("link \"{}\"", names[i].1), 1),
        _ => text,
    };
    match validate::validate(&robot, &|_, _| None, super::AngleUnit::Radian) {
        Ok(findings) => {
            // Findings keep the chain's numbering; their message says which URDF element it is.
            let warnings = findings
                .into_iter()
                .map(|mut w| {
                    w.message = format!("{}: {}", rename(w.item, w.item.to_string()), w.message);
                    w
                })
                .collect();
            let mut warnings: Vec<_> = warnings;
            if snapped_angles > 0 {
                warnings.push(super::Finding {
                    item: Item::Robot,
                    field: "joint origin rpy".into(),
                    location: None,
                    message: format!(
                        "{snapped_angles} joint-origin angle(s) within {RIGHT_ANGLE_SNAP:e} rad of a multiple of 90 degrees were \
                         taken as exactly that (URDF files write pi/2 with a few digits); the generated code is then as compact as for D-H"
                    ),
                });
            }
            Ok(Loaded { robot, warnings, sources: Vec::new() })
        }
        Err(errors) => Err(urdf_error(errors.0.iter().map(|e| rename(e.item, e.to_string())).collect::<Vec<_>>().join("\n"))),
    }
}

/// How far (rad) a joint origin's roll, pitch or yaw may be from a multiple of 90 degrees and
/// still be read as exactly that: `1.5708` (4 decimals) is 3.7e-6 from pi/2.
pub const RIGHT_ANGLE_SNAP: f64 = 1e-5;

/// The angles with those near a multiple of pi/2 made exact, and how many were changed.
fn snap_right_angles(rpy: [f64; 3]) -> ([f64; 3], usize) {
    let mut changed = 0;
    let snapped = rpy.map(|a| {
        let k = (a / std::f64::consts::FRAC_PI_2).round();
        let exact = k * std::f64::consts::FRAC_PI_2;
        if a.is_finite() && (a - exact).abs() <= RIGHT_ANGLE_SNAP {
            changed += usize::from(a != exact);
            exact
        } else {
            a
        }
    });
    (snapped, changed)
}

fn urdf_error(message: String) -> TableError {
    TableError::Urdf { path: None, message }
}

fn moving(kind: &urdf_rs::JointType) -> bool {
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
fn place(part: &Link, to_body: &Transform) -> Link {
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

/// The serial chain of a URDF's joints, in order from the root.
struct Chain {
    root: usize,
    joints: Vec<usize>,
    /// The fixed joints hanging below a named tip, each after its parent.
    attached: Vec<usize>,
    by_name: HashMap<String, usize>,
}

impl Chain {
    fn new(urdf: &urdf_rs::Robot, tip: Option<&str>) -> Result<Chain, TableError> {
        let by_name: HashMap<String, usize> = urdf.links.iter().enumerate().map(|(i, l)| (l.name.clone(), i)).collect();
        if urdf.links.is_empty() {
            return Err(urdf_error("the URDF has no <link>".into()));
        }
        let mut parent_of: HashMap<&str, &str> = HashMap::new();
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        for (j, joint) in urdf.joints.iter().enumerate() {
            use urdf_rs::JointType::*;
            if matches!(joint.joint_type, Floating | Planar | Spherical) {
                let kind = match joint.joint_type {
                    Floating => "floating",
                    Planar => "planar",
                    _ => "spherical",
                };
                return Err(urdf_error(format!(
                    "joint \"{}\" is {kind}: only revolute, continuous, prismatic and fixed joints make a serial arm",
                    joint.name
                )));
            }
            for link in [&joint.parent.link, &joint.child.link] {
                if !by_name.contains_key(link.as_str()) {
                    return Err(urdf_error(format!("joint \"{}\" names link \"{link}\", which the URDF does not define", joint.name)));
                }
            }
            if let Some(previous) = parent_of.insert(&joint.child.link, &joint.name) {
                return Err(urdf_error(format!(
                    "link \"{}\" is the child of both joint \"{previous}\" and joint \"{}\": a closed loop, which a serial chain cannot have",
                    joint.child.link, joint.name
                )));
            }
            children.entry(&joint.parent.link).or_default().push(j);
        }
        let roots: Vec<usize> = (0..urdf.links.len()).filter(|&l| !parent_of.contains_key(urdf.links[l].name.as_str())).collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] => return Err(urdf_error("every link is some joint's child: the joints form a loop".into())),
            many => {
                let names: Vec<String> = many.iter().map(|&l| format!("\"{}\"", urdf.links[l].name)).collect();
                return Err(urdf_error(format!(
                    "the URDF has {} root links ({}); connect them into one tree",
                    many.len(),
                    names.join(", ")
                )));
            }
        };
        if let Some(tip) = tip
            && !by_name.contains_key(tip)
        {
            return Err(urdf_error(format!("the tip link \"{tip}\" is not in the URDF")));
        }
        let mut joints = Vec::new();
        let mut attached = Vec::new();
        let mut link = urdf.links[root].name.as_str();
        loop {
            if Some(link) == tip {
                // Beyond the tip only rigidly attached parts may follow (a flange, a camera):
                // they are carried by the last moving link. Any tree of fixed joints is fine.
                let mut stack: Vec<usize> = children.get(link).cloned().unwrap_or_default();
                while let Some(j) = stack.pop() {
                    let joint = &urdf.joints[j];
                    if moving(&joint.joint_type) {
                        return Err(urdf_error(format!(
                            "joint \"{}\" moves beyond the tip link \"{tip}\"; name a link after the last moving joint as the tip",
                            joint.name,
                            tip = link
                        )));
                    }
                    attached.push(j);
                    stack.extend(children.get(joint.child.link.as_str()).into_iter().flatten());
                }
                break;
            }
            match children.get(link).map(Vec::as_slice) {
                None | Some([]) => break,
                Some([j]) => {
                    joints.push(*j);
                    link = urdf.joints[*j].child.link.as_str();
                }
                Some(many) => {
                    let names: Vec<String> = many.iter().map(|&j| format!("\"{}\"", urdf.joints[j].name)).collect();
                    return Err(urdf_error(format!(
                        "link \"{link}\" has {} child joints ({}): a branch; the chain must be serial",
                        many.len(),
                        names.join(", ")
                    )));
                }
            }
        }
        if let Some(tip) = tip
            && link != tip
        {
            return Err(urdf_error(format!("the tip link \"{tip}\" is not on the chain from the root \"{}\"", urdf.links[root].name)));
        }
        Ok(Chain { root, joints, attached, by_name })
    }

    /// The index of a link the chain was built from (so always known; an error otherwise).
    fn link(&self, name: &str) -> Result<usize, TableError> {
        self.by_name.get(name).copied().ok_or_else(|| urdf_error(format!("link \"{name}\" is not in the URDF")))
    }
}

/// What `urdf-rs` does not keep: which links wrote an `<inertial>`, and our `<js10>` elements.
struct Extras {
    /// `<js10 gravity="x y z"/>` under `<robot>` (URDF leaves gravity to the simulator).
    gravity: Option<Vector3<f64>>,
    has_inertial: HashMap<String, bool>,
    rotors: HashMap<String, (Option<f64>, Option<f64>)>,
}

impl Extras {
    fn read(text: &str) -> Result<Extras, TableError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| urdf_error(format!("not valid XML: {e}")))?;
        let mut has_inertial = HashMap::new();
        let mut rotors = HashMap::new();
        let mut gravity = None;
        for node in doc.root_element().children().filter(|n| n.is_element()) {
            let name = node.attribute("name").unwrap_or_default().to_string();
            match node.tag_name().name() {
                "link" => {
                    has_inertial.insert(name, node.children().any(|c| c.has_tag_name("inertial")));
                }
                "joint" => {
                    if let Some(js10) = node.children().find(|c| c.has_tag_name("js10")) {
                        let number = |attr: &str| -> Result<Option<f64>, TableError> {
                            js10.attribute(attr)
                                .map(|v| {
                                    v.trim()
                                        .parse::<f64>()
                                        .map_err(|_| urdf_error(format!("joint \"{name}\": <js10 {attr}=\"{v}\"> is not a number")))
                                })
                                .transpose()
                        };
                        rotors.insert(name.clone(), (number("rotor_inertia")?, number("gear_ratio")?));
                    }
                }
                "js10" => {
                    if let Some(g) = node.attribute("gravity") {
                        let v: Vec<f64> = g.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                        match v.as_slice() {
                            [x, y, z] if v.iter().all(|c| c.is_finite()) => gravity = Some(Vector3::new(*x, *y, *z)),
                            _ => return Err(urdf_error(format!("<js10 gravity=\"{g}\">: write three finite numbers (m/s^2)"))),
                        }
                    }
                }
                _ => {}
            }
        }
        Ok(Extras { gravity, has_inertial, rotors })
    }

    /// A link's inertia in its own frame; an error for a moving link without `<inertial>`.
    fn inertial(&self, link: &urdf_rs::Link, moving: bool) -> Result<Option<Link>, TableError> {
        if !self.has_inertial.get(&link.name).copied().unwrap_or(false) {
            if moving {
                return Err(urdf_error(format!(
                    "link \"{}\" moves but has no <inertial>: give its mass, origin and inertia (`js10 inertia MESH` computes them \
                     from a mesh), or <mass value=\"0\"/> with a zero <inertia> if it is massless",
                    link.name
                )));
            }
            return Ok(None);
        }
        let i = &link.inertial;
        let t = &i.inertia;
        let tensor = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
        // Snapped like the joints' angles: a tensor written in axes turned by "1.5708" means
        // exactly 90 degrees, and keeps its structural zeros.
        let r = Transform::from_xyz_rpy(i.origin.xyz.0, snap_right_angles(i.origin.rpy.0).0).rotation;
        Ok(Some(Link { mass: i.mass.value, com: Vector3::from(i.origin.xyz.0), inertia: r * tensor * r.transpose() }))
    }

    fn rotor(&self, joint: &str) -> (Option<f64>, Option<f64>) {
        self.rotors.get(joint).copied().unwrap_or((None, None))
    }
}

/// The robot as URDF (see the module's documentation). Numbers are written with Rust's shortest
/// round-trip formatting, so nothing is lost to printing.
pub fn to_urdf(robot: &Robot) -> String {
    let mut out = String::new();
    let name = xml_escape(&robot.name);
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    // The name is not repeated in the comment: "--" is not allowed there (found by fuzzing).
    let _ = writeln!(out, "<!-- Written by js10 export-urdf. Link i's frame is joint i's (axis z). -->");
    let _ = writeln!(out, "<robot name=\"{name}\">");
    let _ = writeln!(out, "  <js10 gravity=\"{}\"/>", triple(robot.gravity.as_slice()));
    let _ = writeln!(out, "  <link name=\"base_link\"/>");
    let n = robot.joints.len();
    for (i, (joint, link)) in robot.joints.iter().zip(&robot.links).enumerate() {
        let tree = if i == 0 { joint.before } else { robot.joints[i - 1].after.compose(&joint.before) };
        let placed = place(link, &joint.after);
        let parent = if i == 0 { "base_link".to_string() } else { format!("link{i}") };
        let kind = match (joint.kind, joint.limits.position) {
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::Revolute, Some(_)) => "revolute",
            (JointKind::Revolute, None) => "continuous",
        };
        let _ = writeln!(out, "  <link name=\"link{}\">", i + 1);
        let _ = writeln!(out, "    <inertial>");
        let _ = writeln!(out, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", triple(placed.com.as_slice()));
        let _ = writeln!(out, "      <mass value=\"{}\"/>", placed.mass);
        let m = placed.inertia;
        let _ = writeln!(
            out,
            "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
            m[(0, 0)],
            m[(0, 1)],
            m[(0, 2)],
            m[(1, 1)],
            m[(1, 2)],
            m[(2, 2)]
        );
        let _ = writeln!(out, "    </inertial>");
        let _ = writeln!(out, "  </link>");
        let _ = writeln!(out, "  <joint name=\"joint{}\" type=\"{kind}\">", i + 1);
        let _ = writeln!(out, "    <parent link=\"{parent}\"/>");
        let _ = writeln!(out, "    <child link=\"link{}\"/>", i + 1);
        let _ = writeln!(out, "    {}", origin(&tree));
        let _ = writeln!(out, "    <axis xyz=\"0 0 1\"/>");
        let l = &joint.limits;
        if kind != "continuous" || l.torque.is_some() || l.velocity.is_some() {
            // URDF needs `effort` and `velocity`; 0 means unknown (and reads back as no limit).
            let [lower, upper] = l.position.unwrap_or([0.0, 0.0]);
            let bounds = if kind == "continuous" { String::new() } else { format!(" lower=\"{lower}\" upper=\"{upper}\"") };
            let _ = writeln!(out, "    <limit effort=\"{}\" velocity=\"{}\"{bounds}/>", l.torque.unwrap_or(0.0), l.velocity.unwrap_or(0.0));
        }
        if joint.rotor_inertia.is_some() || joint.gear_ratio.is_some() {
            let mut attrs = String::new();
            if let Some(jm) = joint.rotor_inertia {
                let _ = write!(attrs, " rotor_inertia=\"{jm}\"");
            }
            if let Some(g) = joint.gear_ratio {
                let _ = write!(attrs, " gear_ratio=\"{g}\"");
            }
            let _ = writeln!(out, "    <js10{attrs}/>");
        }
        let _ = writeln!(out, "  </joint>");
    }
    let tool = robot.joints[n - 1].after.compose(&robot.tool);
    let _ = writeln!(out, "  <link name=\"tool0\"/>");
    let _ = writeln!(out, "  <joint name=\"tool0_joint\" type=\"fixed\">");
    let _ = writeln!(out, "    <parent link=\"link{n}\"/>");
    let _ = writeln!(out, "    <child link=\"tool0\"/>");
    let _ = writeln!(out, "    {}", origin(&tool));
    let _ = writeln!(out, "  </joint>");
    let _ = writeln!(out, "</robot>");
    out
}

fn origin(t: &Transform) -> String {
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(t.rotation).euler_angles();
    format!("<origin xyz=\"{}\" rpy=\"{}\"/>", triple(t.translation.as_slice()), triple(&[roll, pitch, yaw]))
}

/// Three numbers, shortest round-trip form, -0 written as 0.
fn triple(v: &[f64]) -> String {
    v.iter().map(|x| if *x == 0.0 { "0".to_string() } else { format!("{x}") }).collect::<Vec<_>>().join(" ")
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
