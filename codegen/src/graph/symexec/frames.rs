//! Joint frames chosen for sparse constant transforms.
//!
//! The algorithms may place body i in any frame whose z axis is joint i's axis and whose origin
//! lies on it: the motion subspace stays `e_z`. The table's frames `J_i` (a URDF joint's frame, a
//! CAD export's) can be turned about and slid along that axis arbitrarily, which makes the
//! constant transform between consecutive joints a full rotation: 9 products per vector instead
//! of 4. Here each such transform `M` is written the Denavit-Hartenberg way,
//! `M = Rz(theta) Tz(d) Tx(a) Rx(alpha) Rz(phi) Tz(delta)`, and the chain is re-expressed in the
//! frames `J'_i = J_i Tz(delta)^-1 Rz(...)^-1` that keep only `Tz(d) Tx(a) Rx(alpha)` between
//! joints: `phi` and the next joint's `theta` become an angle offset of the joint (`Rz(q + o)`,
//! 6 operations per call), `delta` and the rest move into the constant frames of the link
//! (`after`, the tool), which only touch parameters. Transforms that are already signed
//! permutations (the D-H tables of the fleet, right-angle URDF frames) are kept as they are.

use super::chain::{SNAP, snap_unit};
use crate::model::{JointKind, Robot, Transform};
use nalgebra::Vector3;

/// The chain's constant transforms in the chosen frames `J'_i`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Frames {
    /// `K'_i` in `J'_(i-1)` (the base for i = 0).
    pub(super) trees: Vec<Transform>,
    /// The joint angle offsets: `J'_i = K'_i Rz(q_i + offset_i)` (zero for prismatic joints).
    pub(super) offsets: Vec<f64>,
    /// D-H frame i (where link i's parameters are given) in `J'_i`.
    pub(super) after: Vec<Transform>,
    /// The end effector in `J'_n`.
    pub(super) tool: Transform,
}

impl Frames {
    pub(super) fn new(robot: &Robot) -> Frames {
        let joints = &robot.joints;
        let n = joints.len();
        let mut trees = Vec::with_capacity(n);
        let mut offsets = vec![0.0; n];
        // `fix[i]`: `J_i = J'_i fix[i]`, the table's joint frame in the chosen one.
        let mut fix = vec![Transform::identity(); n];
        for (i, joint) in joints.iter().enumerate() {
            let tree = if i == 0 { joint.before } else { joints[i - 1].after.compose(&joint.before) };
            let m = if i == 0 { tree } else { fix[i - 1].compose(&tree) };
            let Some(dh) = Twist::of(&m).filter(|_| !is_signed_permutation(&m)) else {
                trees.push(m);
                continue;
            };
            // theta turns the previous revolute joint instead (the base cannot turn).
            let fold = i > 0 && joints[i - 1].kind == JointKind::Revolute;
            if fold {
                offsets[i - 1] += dh.theta;
                fix[i - 1] = Transform::rot_z(-dh.theta).compose(&fix[i - 1]);
            }
            trees.push(dh.link(!fold));
            match joint.kind {
                JointKind::Revolute => {
                    offsets[i] = dh.phi;
                    fix[i] = Transform::trans(0.0, 0.0, dh.delta);
                }
                // Rz(phi) commutes with Tz(q): it stays in the link's frame.
                JointKind::Prismatic => fix[i] = Transform::rot_z(dh.phi).compose(&Transform::trans(0.0, 0.0, dh.delta)),
            }
        }
        let after = joints.iter().zip(&fix).map(|(j, f)| f.compose(&j.after)).collect();
        let tool = fix[n - 1].compose(&joints[n - 1].after).compose(&robot.tool);
        Frames { trees, offsets, after, tool }
    }
}

/// A rotation whose entries are all 0 or +-1 costs no products.
fn is_signed_permutation(t: &Transform) -> bool {
    t.rotation.iter().all(|&x| {
        let s = snap_unit(x);
        s == 0.0 || s.abs() == 1.0
    })
}

/// `M = Rz(theta) Tz(d) Tx(a) Rx(alpha) Rz(phi) Tz(delta)` for a transform `M` between two
/// frames whose z axes are joint axes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Twist {
    theta: f64,
    d: f64,
    a: f64,
    alpha: f64,
    phi: f64,
    delta: f64,
}

impl Twist {
    /// The decomposition; `None` if it does not reproduce `M` (it always should).
    fn of(m: &Transform) -> Option<Twist> {
        let z = m.rotation.column(2).into_owned();
        let p = m.translation;
        let normal = Vector3::z().cross(&z);
        let (x, d, a) = if normal.norm() > 1e-9 {
            // Skew or intersecting axes: the common normal, from the closest points.
            let x = normal.normalize();
            let b = z[2];
            let s = (b * p[2] - z.dot(&p)) / (1.0 - b * b);
            let d = p[2] + s * b;
            (x, d, (p + s * z).dot(&x))
        } else {
            // Parallel axes: the normal through the origin (d = 0).
            let radial = Vector3::new(p[0], p[1], 0.0);
            let r = radial.norm();
            (if r > SNAP { radial / r } else { Vector3::x() }, 0.0, r)
        };
        let theta = x[1].atan2(x[0]);
        let alpha = normal.norm().atan2(z[2]);
        let f = Transform::rot_z(theta)
            .compose(&Transform::trans(0.0, 0.0, d))
            .compose(&Transform::trans(a, 0.0, 0.0))
            .compose(&Transform::rot_x(alpha));
        let rest = f.inverse().compose(m);
        let (r, t) = (rest.rotation, rest.translation);
        let along_z = (r[(2, 2)] - 1.0).abs() < 1e-9 && t[0].abs() < 1e-9 && t[1].abs() < 1e-9;
        along_z.then(|| Twist { theta, d, a, alpha, phi: r[(1, 0)].atan2(r[(0, 0)]), delta: t[2] })
    }

    /// `Tz(d) Tx(a) Rx(alpha)`, after `Rz(theta)` when `with_theta`.
    fn link(&self, with_theta: bool) -> Transform {
        let rest = Transform::trans(self.a, 0.0, self.d).compose(&Transform::rot_x(self.alpha));
        if with_theta { Transform::rot_z(self.theta).compose(&rest) } else { rest }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Transform, b: &Transform) -> bool {
        (a.rotation - b.rotation).abs().max() < 1e-12 && (a.translation - b.translation).abs().max() < 1e-12
    }

    #[test]
    fn twists_reproduce_skew_parallel_and_coincident_axes() {
        let skew = Transform::from_xyz_rpy([0.05, 0.02, 0.2], [0.3, 0.2, 0.1]);
        let parallel = Transform::from_xyz_rpy([0.4, -0.1, 0.3], [0.0, 0.0, 0.7]);
        let coincident = Transform::from_xyz_rpy([0.0, 0.0, 0.3], [0.0, 0.0, -1.2]);
        let flipped = Transform::from_xyz_rpy([0.1, 0.0, 0.0], [std::f64::consts::PI, 0.0, 0.4]);
        for m in [skew, parallel, coincident, flipped] {
            let t = Twist::of(&m).expect("a transform between joint axes");
            let back = t.link(true).compose(&Transform::rot_z(t.phi)).compose(&Transform::trans(0.0, 0.0, t.delta));
            assert!(close(&back, &m), "{t:?}");
        }
    }

    #[test]
    fn a_twisted_chain_keeps_only_x_rotations_between_joints() {
        let table = crate::model::synthetic::chain_table(4, true);
        let robot = Robot::from_toml_str(&table).unwrap().robot;
        let frames = Frames::new(&robot);
        for tree in &frames.trees[1..] {
            let r = tree.rotation.map(snap_unit);
            assert_eq!((r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 0)], r[(2, 0)]), (1.0, 0.0, 0.0, 0.0, 0.0), "{r}");
        }
        assert!(frames.offsets.iter().any(|o| o.abs() > 1e-3));
    }

    #[test]
    fn fleet_frames_are_kept() {
        for (name, robot) in crate::fleet::tables() {
            let frames = Frames::new(&robot);
            assert!(frames.offsets.iter().all(|&o| o == 0.0), "{name}");
            assert_eq!(frames.after, robot.joints.iter().map(|j| j.after).collect::<Vec<_>>(), "{name}");
        }
    }
}
