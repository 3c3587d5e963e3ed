//! End-effector kinematics on the graph: pose, geometric Jacobian and `Jdot qd`.

use super::chain::{Chain, Motion};
use super::rnea::velocity_products;
use super::vector::{VecOps, zero3};
use super::{Kinematics, M3};
use crate::graph::Graph;
use crate::model::Robot;

/// End-effector position, rotation, geometric Jacobian and `Jdot qd` of `robot` in `g`.
pub fn kinematics(robot: &Robot, g: &mut Graph) -> Kinematics {
    let chain = Chain::new(robot, g);
    let n = chain.len();
    let (zero, one) = (g.zero(), g.one());
    // Pose of the current frame in the base, base to tip.
    let mut r: M3 = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { one } else { zero }));
    let mut o = zero3(g);
    // Joint axis (z of K_i = z of J_i) and a point on it, in base axes.
    let mut axes = Vec::with_capacity(n);
    let mut points = Vec::with_capacity(n);
    for jt in &chain.joints {
        let dp = g.mat_vec(&r, jt.tree.p);
        o = g.add3(o, dp);
        r = g.mat_mul(&r, &jt.tree.r);
        let z = [r[0][2], r[1][2], r[2][2]];
        axes.push(z);
        points.push(o);
        match jt.motion {
            Motion::Revolute(t) => {
                // R Rz(q): the first two columns turn.
                for row in r.iter_mut() {
                    let [x, y, _] = g.rz_t(t, [row[0], row[1], zero]);
                    (row[0], row[1]) = (x, y);
                }
            }
            Motion::Prismatic(q) => {
                let dz = g.scale3(q, z);
                o = g.add3(o, dz);
            }
        }
    }
    let tp = g.mat_vec(&r, chain.tool.p);
    let position = g.add3(o, tp);
    let rotation = g.mat_mul(&r, &chain.tool.r);
    let jacobian = chain
        .joints
        .iter()
        .zip(axes.iter().zip(&points))
        .map(|(jt, (&z, &p))| match jt.motion {
            Motion::Revolute(_) => {
                let d = g.sub3(position, p);
                let v = g.cross(z, d);
                [v[0], v[1], v[2], z[0], z[1], z[2]]
            }
            Motion::Prismatic(_) => [z[0], z[1], z[2], zero, zero, zero],
        })
        .collect();
    // Jdot qd: the tool point's classical acceleration, vd + U r, turned into base axes.
    let last = velocity_products(g, &chain)[n - 1];
    let ur = g.mat_vec(&last.u, chain.tool.p);
    let local = g.add3(last.vd, ur);
    let lin = g.mat_vec(&r, local);
    let ang = g.mat_vec(&r, last.wd);
    Kinematics { position, rotation, jacobian, jdot_qdot: [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]] }
}
