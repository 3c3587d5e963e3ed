//! The robot as a chain of joint frames on the graph: constant transforms as literals (snapped,
//! so that right angles are exact), joint motions as `Rz(q + offset)` or `Tz(q)`.

use super::frames::Frames;
use super::inertia::Inertia;
use super::vector::{Signed, VecOps};
use super::{M3, V3};
use crate::graph::{Graph, Id, Input};
use crate::model::{JointKind, Robot, Transform};

/// Entries within this of 0 or +-1 are taken as exact, so that `cos(-90 deg) = 6e-17` is a
/// structural zero.
pub(super) const SNAP: f64 = 1e-12;

pub(super) fn snap_unit(x: f64) -> f64 {
    if x.abs() < SNAP {
        0.0
    } else if (x - 1.0).abs() < SNAP {
        1.0
    } else if (x + 1.0).abs() < SNAP {
        -1.0
    } else {
        x
    }
}

pub(super) fn snap_zero(x: f64) -> f64 {
    if x.abs() < SNAP { 0.0 } else { x }
}

/// A constant rigid transform (child pose in the parent) as literal nodes.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rigid {
    pub(super) r: M3,
    pub(super) p: V3,
}

impl Rigid {
    pub(super) fn new(g: &mut Graph, t: &Transform) -> Self {
        let r = std::array::from_fn(|i| std::array::from_fn(|j| g.lit(snap_unit(t.rotation[(i, j)]))));
        let p = std::array::from_fn(|i| g.lit(snap_zero(t.translation[i])));
        Rigid { r, p }
    }

    /// A wrench (force, moment about the child origin) in child axes, to the parent origin and axes.
    pub(super) fn wrench_to_parent(&self, g: &mut Graph, f: V3, n: V3) -> (V3, V3) {
        let f = g.mat_vec(&self.r, f);
        let rn = g.mat_vec(&self.r, n);
        let pf = g.cross(self.p, f);
        (f, g.add3(rn, pf))
    }
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Trig {
    pub(super) c: Id,
    pub(super) s: Id,
}

impl Trig {
    /// `cos` and `sin` of `q_i + offset`, from those of `q_i`.
    fn of_joint(g: &mut Graph, i: usize, offset: f64) -> Trig {
        let (c, s) = (g.input(Input::Cos(i)), g.input(Input::Sin(i)));
        if offset == 0.0 {
            return Trig { c, s };
        }
        let (co, so) = (g.lit(snap_unit(offset.cos())), g.lit(snap_unit(offset.sin())));
        let (cc, ss) = (g.mul(c, co), g.mul(s, so));
        let (sc, cs) = (g.mul(s, co), g.mul(c, so));
        Trig { c: g.minus(cc, ss), s: g.plus(sc, cs) }
    }
}

/// The motion of one joint: `Rz(q)` or `Tz(q)` between its parent-side frame `K_i` and `J_i`.
#[derive(Clone, Copy, Debug)]
pub(super) enum Motion {
    Revolute(Trig),
    Prismatic(Id),
}

#[derive(Clone, Copy, Debug)]
pub(super) struct ChainJoint {
    pub(super) motion: Motion,
    pub(super) qd: Id,
    /// `K_i` in `J_(i-1)` (the base for i = 0): `after_(i-1) * before_i` in the table's frames.
    pub(super) tree: Rigid,
}

impl ChainJoint {
    /// A vector in `K_i` axes, in `J_i` axes.
    pub(super) fn vector_to_child(&self, g: &mut Graph, v: V3) -> V3 {
        match self.motion {
            Motion::Revolute(t) => g.rz_t(t, v),
            Motion::Prismatic(_) => v,
        }
    }

    /// A wrench at the `J_i` origin in `J_i` axes, at the `K_i` origin in `K_i` axes.
    pub(super) fn wrench_to_parent(&self, g: &mut Graph, f: V3, n: V3) -> (V3, V3) {
        match self.motion {
            Motion::Revolute(t) => (g.rz(t, f), g.rz(t, n)),
            Motion::Prismatic(q) => {
                let z = g.zero();
                let qf = g.cross([z, z, q], f);
                (f, g.add3(n, qf))
            }
        }
    }

    /// An inertia in `J_i`, in `K_i`.
    pub(super) fn inertia_to_parent(&self, g: &mut Graph, i: &Inertia) -> Inertia {
        match self.motion {
            Motion::Revolute(t) => i.rotate_z(g, t),
            Motion::Prismatic(q) => {
                let z = g.zero();
                i.shift(g, [z, z, q])
            }
        }
    }

    /// The joint's entry of a wrench in `J_i` (or `K_i`): the moment or force along z.
    pub(super) fn component(&self, f: V3, n: V3) -> Id {
        match self.motion {
            Motion::Revolute(_) => n[2],
            Motion::Prismatic(_) => f[2],
        }
    }
}

/// The robot as joint frames (chosen by [`Frames`]): per joint the constant `tree` transform and
/// the joint motion, the D-H frame of each link in its joint frame, and the end effector in the
/// last joint frame.
pub(super) struct Chain {
    pub(super) joints: Vec<ChainJoint>,
    /// `after_i`: D-H frame i in `J_i`.
    pub(super) after: Vec<Rigid>,
    /// `after_n * tool`: the end effector in `J_n`.
    pub(super) tool: Rigid,
    /// Gravity in base axes (a generation-time literal).
    pub(super) gravity: V3,
}

impl Chain {
    pub(super) fn new(robot: &Robot, g: &mut Graph) -> Chain {
        let qd: Vec<Id> = (0..robot.dof()).map(|i| g.input(Input::Qd(i))).collect();
        Self::with_velocities(robot, g, &qd)
    }

    /// The chain with the joint velocities given as nodes (literals for unit-velocity passes), in
    /// the sparse joint frames of [`Frames`].
    pub(super) fn with_velocities(robot: &Robot, g: &mut Graph, qd: &[Id]) -> Chain {
        let n = robot.joints.len();
        assert!(n > 0 && robot.links.len() == n, "a chain needs as many links as joints, at least one");
        let frames = Frames::new(robot);
        let joints = (0..n)
            .map(|i| {
                let motion = match robot.joints[i].kind {
                    JointKind::Revolute => Motion::Revolute(Trig::of_joint(g, i, frames.offsets[i])),
                    JointKind::Prismatic => Motion::Prismatic(g.input(Input::Q(i))),
                };
                ChainJoint { motion, qd: qd[i], tree: Rigid::new(g, &frames.trees[i]) }
            })
            .collect();
        let after = frames.after.iter().map(|t| Rigid::new(g, t)).collect();
        let tool = Rigid::new(g, &frames.tool);
        let gravity = std::array::from_fn(|k| g.lit(robot.gravity[k]));
        Chain { joints, after, tool, gravity }
    }

    pub(super) fn len(&self) -> usize {
        self.joints.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapping() {
        assert_eq!(snap_unit((-90f64).to_radians().cos()), 0.0);
        assert_eq!(snap_unit(std::f64::consts::PI.cos()), -1.0);
        assert_eq!(snap_unit(0.5), 0.5);
        assert_eq!(snap_zero(1e-17), 0.0);
    }
}
