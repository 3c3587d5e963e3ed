//! What `urdf-rs` does not keep, read with roxmltree.

use super::snap::{RIGHT_ANGLE_SNAP, snap_rpy};
use super::urdf_error;
use crate::model::validate::{self, Item};
use crate::model::{Finding, Link, TableError, Transform};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// What `urdf-rs` does not keep: which links wrote an `<inertial>`, the `rpy` text of origins
/// (for the digits the right-angle rule reads), and our `<js10>` elements.
pub(super) struct Extras {
    /// `<js10 gravity="x y z"/>` under `<robot>` (URDF leaves gravity to the simulator).
    pub(super) gravity: Option<Vector3<f64>>,
    has_inertial: HashMap<String, bool>,
    rotors: HashMap<String, (Option<f64>, Option<f64>)>,
    /// `<joint name><origin rpy>` as written, by joint name.
    joint_rpy: HashMap<String, String>,
    /// `<link name><inertial><origin rpy>` as written, by link name.
    inertial_rpy: HashMap<String, String>,
}

/// What the import noticed on the way that is legal but worth saying: warnings.
#[derive(Debug, Default)]
pub(super) struct Notes {
    /// Angles taken as an exact multiple of 90 degrees.
    pub(super) snapped: usize,
    /// A link's own tensor that no body has, before it is merged or dropped.
    impossible: Vec<Finding>,
}

impl Notes {
    pub(super) fn findings(self) -> Vec<Finding> {
        let mut out = self.impossible;
        if self.snapped > 0 {
            out.push(Finding {
                item: Item::Robot,
                field: "origin rpy".into(),
                location: None,
                message: format!(
                    "{} joint- or inertial-origin angle(s) written as a multiple of 90 degrees to their own precision \
                     (within {RIGHT_ANGLE_SNAP:e} rad) were taken as exactly that; the generated code is then as compact as for \
                     D-H. Write the angle with more digits than it has to keep it as written",
                    self.snapped
                ),
            });
        }
        out
    }
}

/// The `rpy` text of an element's first `<origin>` child.
fn rpy_of(node: roxmltree::Node<'_, '_>) -> Option<String> {
    node.children().find(|c| c.has_tag_name("origin")).and_then(|o| o.attribute("rpy")).map(str::to_string)
}

impl Extras {
    pub(super) fn read(text: &str) -> Result<Extras, TableError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| urdf_error(format!("not valid XML: {e}")))?;
        let mut x = Extras {
            gravity: None,
            has_inertial: HashMap::new(),
            rotors: HashMap::new(),
            joint_rpy: HashMap::new(),
            inertial_rpy: HashMap::new(),
        };
        for node in doc.root_element().children().filter(|n| n.is_element()) {
            let name = node.attribute("name").unwrap_or_default().to_string();
            match node.tag_name().name() {
                "link" => {
                    let inertial = node.children().find(|c| c.has_tag_name("inertial"));
                    if let Some(rpy) = inertial.and_then(rpy_of) {
                        x.inertial_rpy.insert(name.clone(), rpy);
                    }
                    x.has_inertial.insert(name, inertial.is_some());
                }
                "joint" => {
                    if let Some(rpy) = rpy_of(node) {
                        x.joint_rpy.insert(name.clone(), rpy);
                    }
                    if let Some(js10) = node.children().find(|c| c.has_tag_name("js10")) {
                        let rotor = (number(&js10, &name, "rotor_inertia")?, number(&js10, &name, "gear_ratio")?);
                        x.rotors.insert(name, rotor);
                    }
                }
                "js10" => {
                    if let Some(g) = node.attribute("gravity") {
                        let v: Vec<f64> = g.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                        match v.as_slice() {
                            [gx, gy, gz] if v.iter().all(|c| c.is_finite()) => x.gravity = Some(Vector3::new(*gx, *gy, *gz)),
                            _ => return Err(urdf_error(format!("<js10 gravity=\"{g}\">: write three finite numbers (m/s^2)"))),
                        }
                    }
                }
                _ => {}
            }
        }
        Ok(x)
    }

    /// A joint's `<origin rpy>` as written.
    pub(super) fn joint_rpy(&self, joint: &str) -> Option<&str> {
        self.joint_rpy.get(joint).map(String::as_str)
    }

    /// A link's inertia in its own frame; an error for a moving link without `<inertial>`. A
    /// tensor no body has is noted (the merged tensor of a moving link is validated later).
    pub(super) fn inertial(&self, link: &urdf_rs::Link, moving: bool, notes: &mut Notes) -> Result<Option<Link>, TableError> {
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
        if tensor.iter().all(|v| v.is_finite())
            && let Some(problem) = validate::inertia_problem(&tensor)
        {
            notes.impossible.push(Finding {
                item: Item::Robot,
                field: format!("link \"{}\" <inertia>", link.name),
                location: None,
                message: format!("{problem} (the link is merged into the body it is fixed to, or dropped with the base)"),
            });
        }
        // Snapped like the joints' angles: a tensor written in axes turned by "1.5708" means
        // exactly 90 degrees, and keeps its structural zeros.
        let (rpy, snapped) = snap_rpy(i.origin.rpy.0, self.inertial_rpy.get(&link.name).map(String::as_str));
        notes.snapped += snapped;
        let r = Transform::from_xyz_rpy(i.origin.xyz.0, rpy).rotation;
        Ok(Some(Link { mass: i.mass.value, com: Vector3::from(i.origin.xyz.0), inertia: r * tensor * r.transpose() }))
    }

    pub(super) fn rotor(&self, joint: &str) -> (Option<f64>, Option<f64>) {
        self.rotors.get(joint).copied().unwrap_or((None, None))
    }
}

/// A `<js10>` attribute as a number, if given.
fn number(js10: &roxmltree::Node<'_, '_>, joint: &str, attr: &str) -> Result<Option<f64>, TableError> {
    js10.attribute(attr)
        .map(|v| v.trim().parse::<f64>().map_err(|_| urdf_error(format!("joint \"{joint}\": <js10 {attr}=\"{v}\"> is not a number"))))
        .transpose()
}
