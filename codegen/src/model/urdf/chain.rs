//! The serial chain from the root link to the tip, and the fixed parts below the tip.

use super::{moving, urdf_error};
use crate::model::TableError;
use std::collections::HashMap;

/// The serial chain of a URDF's joints, in order from the root.
pub(super) struct Chain {
    pub(super) root: usize,
    pub(super) joints: Vec<usize>,
    /// The fixed joints hanging below a named tip, each after its parent.
    pub(super) attached: Vec<usize>,
    by_name: HashMap<String, usize>,
}

impl Chain {
    pub(super) fn new(urdf: &urdf_rs::Robot, tip: Option<&str>) -> Result<Chain, TableError> {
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
        let (joints, attached) = walk(urdf, &children, root, tip)?;
        Ok(Chain { root, joints, attached, by_name })
    }

    /// The index of a link the chain was built from (so always known; an error otherwise).
    pub(super) fn link(&self, name: &str) -> Result<usize, TableError> {
        self.by_name.get(name).copied().ok_or_else(|| urdf_error(format!("link \"{name}\" is not in the URDF")))
    }
}

/// The moving and fixed joints from `root` to `tip` (or the end), and the fixed tree below the
/// tip; an error for a branch or a joint that moves beyond the tip.
fn walk(
    urdf: &urdf_rs::Robot,
    children: &HashMap<&str, Vec<usize>>,
    root: usize,
    tip: Option<&str>,
) -> Result<(Vec<usize>, Vec<usize>), TableError> {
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
    Ok((joints, attached))
}
