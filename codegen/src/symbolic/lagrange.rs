//! The energies of the chain in AKB form: A(q) by eq. (18) written in the link frames, which is
//! linear in the standard parameters, and the potential energy V(q).

// Index loops over (symmetric) matrices read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::OverBudget;
use super::algebra::{Algebra, Poly, SymTransform};
use super::trig::TrigSum;
use crate::model::{JointKind, Robot, Transform};
use crate::parameters::{LinkParameter, index};

/// A(q) (both triangles filled) and V(q), reduced modulo `s^2 + c^2 - 1`; or where the
/// expansion went over the algebra's budget.
pub(super) fn mass_matrix_and_potential(alg: &Algebra, robot: &Robot) -> Result<(Vec<Vec<TrigSum>>, TrigSum), OverBudget> {
    let n = robot.dof();
    let kinds: Vec<JointKind> = robot.joints.iter().map(|j| j.kind).collect();
    let local = local_transforms(alg, robot);
    let mut a = vec![vec![TrigSum::default(); n]; n];
    let mut potential = TrigSum::default();
    let mut world = alg.numeric(&Transform::identity());
    for i in 0..n {
        world = alg.compose(&world, &local[i]);
        let (v, w) = link_jacobians(alg, robot, &local, i);
        add_link_inertia(alg, &mut a, i, &v, &w);
        add_link_potential(alg, &mut potential, i, &world, robot);
        if alg.over_budget() {
            return Err(OverBudget { stage: format!("the inertia of link {}", i + 1), work: alg.work() });
        }
    }
    for j in 0..n {
        for k in j..n {
            a[j][k] = a[j][k].reduce(&kinds);
            a[k][j] = a[j][k].clone();
        }
    }
    Ok((a, potential.reduce(&kinds)))
}

/// `T(i-1, i) = before * joint(q) * after` for every joint.
fn local_transforms(alg: &Algebra, robot: &Robot) -> Vec<SymTransform> {
    let joint_frame = |(i, j): (usize, &crate::model::Joint)| {
        let before = alg.compose(&alg.numeric(&j.before), &alg.joint(i));
        alg.compose(&before, &alg.numeric(&j.after))
    };
    robot.joints.iter().enumerate().map(joint_frame).collect()
}

/// Columns `j <= i` of frame i's linear and angular Jacobians, in frame i's axes.
fn link_jacobians(alg: &Algebra, robot: &Robot, local: &[SymTransform], i: usize) -> (Vec<[Poly; 3]>, Vec<[Poly; 3]>) {
    let (mut v, mut w) = (Vec::with_capacity(i + 1), Vec::with_capacity(i + 1));
    for j in 0..=i {
        // rel = T(J_j, i): frame i seen from joint j's frame.
        let mut rel = alg.numeric(&robot.joints[j].after);
        for l in local.iter().take(i + 1).skip(j + 1) {
            rel = alg.compose(&rel, l);
        }
        // R_rel^T e_z is the third row of R_rel.
        let z_in_i = [rel.r[2][0].clone(), rel.r[2][1].clone(), rel.r[2][2].clone()];
        match robot.joints[j].kind {
            JointKind::Revolute => {
                // R_rel^T (e_z x p_rel), with e_z x p = (-p_y, p_x, 0).
                let zp = [-rel.p[1].clone(), rel.p[0].clone(), alg.zero.clone()];
                v.push(std::array::from_fn(|a| alg.dot3(&[rel.r[0][a].clone(), rel.r[1][a].clone(), rel.r[2][a].clone()], &zp)));
                w.push(z_in_i);
            }
            JointKind::Prismatic => {
                v.push(z_in_i);
                w.push([alg.zero.clone(), alg.zero.clone(), alg.zero.clone()]);
            }
        }
    }
    (v, w)
}

/// Link i's share of A: `m V^T V + h . (V x W + W x V) + W^T I W` per element, and its armature.
fn add_link_inertia(alg: &Algebra, a: &mut [Vec<TrigSum>], i: usize, v: &[[Poly; 3]], w: &[[Poly; 3]]) {
    use LinkParameter::*;
    let tensor = [(Ixx, 0, 0), (Iyy, 1, 1), (Izz, 2, 2), (Ixy, 0, 1), (Ixz, 0, 2), (Iyz, 1, 2)];
    for j in 0..=i {
        for k in j..=i {
            let e = &mut a[j][k];
            alg.regress(e, &alg.dot3(&v[j], &v[k]), index(i, Mass));
            let (vw, wv) = (alg.cross(&v[j], &w[k]), alg.cross(&v[k], &w[j]));
            for (ax, p) in [Hx, Hy, Hz].into_iter().enumerate() {
                alg.regress(e, &(&vw[ax] + &wv[ax]), index(i, p));
            }
            for (p, x, y) in tensor {
                let mut term = alg.mul(&w[j][x], &w[k][y]);
                if x != y {
                    term = &term + &alg.mul(&w[j][y], &w[k][x]);
                }
                alg.regress(e, &term, index(i, p));
            }
        }
    }
    alg.regress(&mut a[i][i], &alg.constant(1.0), index(i, Armature));
}

/// Link i's potential energy `V = -g0 . (m o_i + R_i h_i)`.
fn add_link_potential(alg: &Algebra, potential: &mut TrigSum, i: usize, world: &SymTransform, robot: &Robot) {
    use LinkParameter::*;
    let gravity: [Poly; 3] = std::array::from_fn(|k| alg.constant(robot.gravity[k]));
    alg.regress(potential, &-alg.dot3(&gravity, &world.p), index(i, Mass));
    for (ax, p) in [Hx, Hy, Hz].into_iter().enumerate() {
        let column = [world.r[0][ax].clone(), world.r[1][ax].clone(), world.r[2][ax].clone()];
        alg.regress(potential, &-alg.dot3(&gravity, &column), index(i, p));
    }
}
