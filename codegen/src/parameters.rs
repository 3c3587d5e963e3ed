//! The standard inertial parameters: the one vocabulary that the derivation, the graph path, the
//! generated `Constants` and identification share.
//!
//! Per link i, in its own frame i (the frame its centre of mass and inertia are given in), the
//! joint torques are linear in eleven numbers: the mass `m`, the first moments `h = m c`
//! (`hx, hy, hz`), the inertia tensor about the frame's *origin* (`ixx, iyy, izz, ixy, ixz, iyz`:
//! tensor entries, `I_origin = I_com + m (|c|^2 1 - c c^T)`) and the rotor armature `ia = G^2 Jm`.
//! They are numbered link by link: parameter `p` of link `i` (from 0) has the flat index
//! `i * PER_LINK + p`, and is named `<p><i + 1>` (`m3`, `hx3`, `ixy3`, `ia3`).

use crate::model::Robot;
use nalgebra::Matrix3;

/// Standard parameters per link.
pub const PER_LINK: usize = 11;

/// One standard parameter of a link.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LinkParameter {
    Mass,
    Hx,
    Hy,
    Hz,
    Ixx,
    Iyy,
    Izz,
    Ixy,
    Ixz,
    Iyz,
    Armature,
}

impl LinkParameter {
    /// Every parameter, in index order.
    pub const ALL: [LinkParameter; PER_LINK] = [
        LinkParameter::Mass,
        LinkParameter::Hx,
        LinkParameter::Hy,
        LinkParameter::Hz,
        LinkParameter::Ixx,
        LinkParameter::Iyy,
        LinkParameter::Izz,
        LinkParameter::Ixy,
        LinkParameter::Ixz,
        LinkParameter::Iyz,
        LinkParameter::Armature,
    ];

    /// The parameter's name without the link number.
    ///
    /// ```
    /// use codegen::parameters::LinkParameter;
    /// assert_eq!(LinkParameter::Ixy.name(), "ixy");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            LinkParameter::Mass => "m",
            LinkParameter::Hx => "hx",
            LinkParameter::Hy => "hy",
            LinkParameter::Hz => "hz",
            LinkParameter::Ixx => "ixx",
            LinkParameter::Iyy => "iyy",
            LinkParameter::Izz => "izz",
            LinkParameter::Ixy => "ixy",
            LinkParameter::Ixz => "ixz",
            LinkParameter::Iyz => "iyz",
            LinkParameter::Armature => "ia",
        }
    }

    /// Position in [`LinkParameter::ALL`].
    pub fn index(&self) -> usize {
        *self as usize
    }
}

/// The flat index of parameter `p` of link `link` (from 0).
///
/// ```
/// use codegen::parameters::{LinkParameter, index};
/// assert_eq!(index(2, LinkParameter::Hz), 25);
/// ```
pub fn index(link: usize, p: LinkParameter) -> usize {
    link * PER_LINK + p.index()
}

/// The link (from 0) and parameter of a flat index.
pub fn split(k: usize) -> (usize, LinkParameter) {
    (k / PER_LINK, LinkParameter::ALL[k % PER_LINK])
}

/// The name of flat parameter `k`, link numbers from 1: `m3`, `hx3`, `ixy3`, `ia3`.
///
/// ```
/// assert_eq!(codegen::parameters::name(25), "hz3");
/// ```
pub fn name(k: usize) -> String {
    let (link, p) = split(k);
    format!("{}{}", p.name(), link + 1)
}

/// The value of parameter `p` of link `link`: `h = m c`, `I_origin = I_com + m (|c|^2 1 - c c^T)`,
/// armature `G^2 Jm`.
pub fn value(robot: &Robot, link: usize, p: LinkParameter) -> f64 {
    let l = &robot.links[link];
    let (m, c) = (l.mass, l.com);
    let origin = l.inertia + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m;
    match p {
        LinkParameter::Mass => m,
        LinkParameter::Hx => m * c.x,
        LinkParameter::Hy => m * c.y,
        LinkParameter::Hz => m * c.z,
        LinkParameter::Ixx => origin[(0, 0)],
        LinkParameter::Iyy => origin[(1, 1)],
        LinkParameter::Izz => origin[(2, 2)],
        LinkParameter::Ixy => origin[(0, 1)],
        LinkParameter::Ixz => origin[(0, 2)],
        LinkParameter::Iyz => origin[(1, 2)],
        LinkParameter::Armature => robot.joints[link].armature(),
    }
}

/// Every standard parameter of `robot`, by flat index.
pub fn values(robot: &Robot) -> Vec<f64> {
    (0..robot.dof() * PER_LINK)
        .map(|k| {
            let (link, p) = split(k);
            value(robot, link, p)
        })
        .collect()
}

/// Every standard parameter, then each joint's `fv, fc`: the layout identification estimates
/// (`PER_LINK * dof + 2 * joint` is `fv` of `joint`, from 0, and `+ 1` its `fc`).
///
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
/// let mut robot = codegen::model::Robot::from_path(path).unwrap().robot;
/// robot.joints[1].friction.viscous = 0.5;
/// let values = codegen::parameters::values_with_friction(&robot);
/// assert_eq!((values.len(), values[22], values[24], values[25]), (26, 0.0, 0.5, 0.0));
/// ```
pub fn values_with_friction(robot: &Robot) -> Vec<f64> {
    let mut values = values(robot);
    values.extend(robot.joints.iter().flat_map(|j| [j.friction.viscous, j.friction.coulomb]));
    values
}

/// The name of index `k` of [`values_with_friction`] for `dof` joints: `m3`, ..., `fv2`, `fc2`.
///
/// ```
/// use codegen::parameters::name_with_friction;
/// assert_eq!((name_with_friction(12, 2), name_with_friction(23, 2)), ("hx2".to_string(), "fc1".to_string()));
/// ```
pub fn name_with_friction(k: usize, dof: usize) -> String {
    let inertial = dof * PER_LINK;
    if k < inertial {
        return name(k);
    }
    let (joint, coulomb) = ((k - inertial) / 2, (k - inertial) % 2 == 1);
    format!("{}{}", if coulomb { "fc" } else { "fv" }, joint + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_indices_and_order() {
        let names: Vec<&str> = LinkParameter::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(names, ["m", "hx", "hy", "hz", "ixx", "iyy", "izz", "ixy", "ixz", "iyz", "ia"]);
        assert!(LinkParameter::ALL.iter().enumerate().all(|(k, p)| p.index() == k));
        for k in 0..3 * PER_LINK {
            let (link, p) = split(k);
            assert_eq!(index(link, p), k);
        }
        assert_eq!(name(0), "m1");
        assert_eq!(name(2 * PER_LINK + 10), "ia3");
    }

    #[test]
    fn values_match_the_spatial_inertia() {
        use crate::numeric::spatial::RigidInertia;
        for (name, robot) in crate::fleet::tables() {
            for (i, l) in robot.links.iter().enumerate() {
                let r = RigidInertia::from_com(l.mass, l.com, l.inertia);
                let v = |p| value(&robot, i, p);
                use LinkParameter as P;
                let got = [v(P::Mass), v(P::Hx), v(P::Hy), v(P::Hz), v(P::Ixx), v(P::Iyy), v(P::Izz), v(P::Ixy), v(P::Ixz), v(P::Iyz)];
                let want = [r.mass, r.h.x, r.h.y, r.h.z, r.i[(0, 0)], r.i[(1, 1)], r.i[(2, 2)], r.i[(0, 1)], r.i[(0, 2)], r.i[(1, 2)]];
                for (a, b) in got.iter().zip(&want) {
                    assert!((a - b).abs() <= 1e-15 * b.abs().max(1.0), "{name} link {i}: {got:?} vs {want:?}");
                }
                assert_eq!(v(P::Armature), robot.joints[i].armature());
            }
        }
    }
}
