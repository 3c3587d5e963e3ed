//! The joint-torque regressor: `tau = Y(q, qd, qdd) p`, linear in the standard inertial
//! parameters `p` of every link.
//!
//! Per link j the parameters are those of [`LinkParameter::ALL`], in that order, in link frame j
//! (the D-H frame, `J_j * after_j`): mass, first moments `h = m c`, the inertia tensor about the
//! frame's origin, the rotor armature `G^2 Jm`. This module is the numeric reference's one
//! dependence on that enum.
//!
//! Algorithm (Atkeson, An & Hollerbach 1986): body j's Newton-Euler wrench
//! `f_j = I_j a_j + v_j x* I_j v_j` is linear in its parameters, `f_j = Phi_j p_j` with the 6 x 10
//! body regressor `Phi_j` of the link's velocity and acceleration in frame j; joint i's torque
//! takes body j's wrench through the chain, `tau_i = S_i . X^T f_j`. That projection is written
//! in the dual form `(X S_i) . f_j`: joint i's axis carried into link frame j, one motion
//! transform per joint and body instead of one force transform per column.

use super::spatial::{Force, Motion, PluckerExt};
use super::{DofMismatch, Model, Vector};
use crate::model::Robot;
use crate::parameters::{LinkParameter, PER_LINK, value as parameter_value};
use nalgebra::{Matrix3, Vector3};

/// Standard parameters per link, [`PER_LINK`].
pub const LINK_PARAMETERS: usize = PER_LINK;

/// The parameters the body regressor covers: all but the armature, which acts on its own joint.
const BODY_PARAMETERS: usize = 10;

/// `Y(q, qd, qdd)`: `columns[joint][link][parameter]`, zero for `link < joint` (a link's inertia
/// loads only the joints before it), parameters in [`LinkParameter::ALL`]'s order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regressor<const N: usize> {
    pub columns: [[[f64; LINK_PARAMETERS]; N]; N],
}

impl<const N: usize> Regressor<N> {
    /// `d tau_joint / d p`, with `p` parameter `parameter` of link `link` (0-based indices);
    /// `None` when `joint` or `link` is not below N.
    pub fn get(&self, joint: usize, link: usize, parameter: LinkParameter) -> Option<f64> {
        self.columns.get(joint)?.get(link).map(|p| p[parameter.index()])
    }

    /// `Y p`: the joint torques for parameters `parameters[link][LinkParameter::index()]`.
    pub fn torques(&self, parameters: &[[f64; LINK_PARAMETERS]; N]) -> Vector<N> {
        Vector::<N>::from_fn(|joint, _| {
            self.columns[joint].iter().zip(parameters).map(|(y, p)| y.iter().zip(p).map(|(y, p)| y * p).sum::<f64>()).sum()
        })
    }

    /// A robot's standard parameters in the regressor's layout (see [`parameter_value`]).
    ///
    /// # Errors
    /// [`DofMismatch`] when the robot does not have N joints and N links.
    pub fn parameters(robot: &Robot) -> Result<[[f64; LINK_PARAMETERS]; N], DofMismatch> {
        if robot.dof() != N || robot.links.len() != N {
            return Err(DofMismatch { joints: robot.dof(), links: robot.links.len(), model: N });
        }
        Ok(std::array::from_fn(|link| LinkParameter::ALL.map(|p| parameter_value(robot, link, p))))
    }
}

/// A link's velocity and acceleration (gravity included) in its own link frame.
struct LinkMotion {
    velocity: Motion,
    acceleration: Motion,
}

impl LinkMotion {
    /// `Phi`: the wrench `I a + v x* I v` per unit of each body parameter
    /// (m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz), in the link frame.
    fn body_regressor(&self) -> [Force; BODY_PARAMETERS] {
        let (w, v) = (self.velocity.angular, self.velocity.linear);
        let (dw, dv) = (self.acceleration.angular, self.acceleration.linear);
        // The classical acceleration of the frame origin: what the mass and h feel.
        let origin = dv + w.cross(&v);
        let zero = Vector3::zeros();
        let first_moment = |e: Vector3<f64>| Force { moment: e.cross(&origin), force: dw.cross(&e) + w.cross(&w.cross(&e)) };
        let rotational = |e: Matrix3<f64>| Force { moment: e * dw + w.cross(&(e * w)), force: zero };
        // The tensor with entries (a, b) and (b, a) one, the others zero.
        let entry = |a: usize, b: usize| {
            let mut e = Matrix3::zeros();
            e[(a, b)] = 1.0;
            e[(b, a)] = 1.0;
            e
        };
        [
            Force { moment: zero, force: origin },
            first_moment(Vector3::x()),
            first_moment(Vector3::y()),
            first_moment(Vector3::z()),
            rotational(entry(0, 0)),
            rotational(entry(1, 1)),
            rotational(entry(2, 2)),
            rotational(entry(0, 1)),
            rotational(entry(0, 2)),
            rotational(entry(1, 2)),
        ]
    }
}

/// Columns that load only the link's own joint: the rotor, `G^2 Jm qdd_j`. Joint friction
/// (viscous `fv qd_j`, Coulomb `fc sign(qd_j)`) will join here as further per-link parameters.
fn own_joint_columns(qdd: f64) -> [(LinkParameter, f64); 1] {
    [(LinkParameter::Armature, qdd)]
}

impl<const N: usize> Model<N> {
    /// The joint-torque regressor `Y(q, qd, qdd)` with respect to the standard parameters:
    /// `Y.torques(p) = rnea(q, qd, qdd)` for the table's parameters `p`, gravity included.
    ///
    /// ```
    /// # use codegen::model::Robot;
    /// # use codegen::numeric::{Model, Vector, regressor::Regressor};
    /// # let table = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
    /// let robot = Robot::from_path(table)?.robot;
    /// let model = Model::<2>::new(&robot)?;
    /// let (q, qd, qdd) = (Vector::<2>::new(0.3, -0.5), Vector::<2>::new(1.0, 2.0), Vector::<2>::new(0.5, -1.0));
    /// let y = model.torque_regressor(&q, &qd, &qdd);
    /// let tau = y.torques(&Regressor::<2>::parameters(&robot)?);
    /// assert!((tau - model.rnea(&q, &qd, &qdd)).norm() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn torque_regressor(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Regressor<N> {
        let local = self.joint_transforms(q);
        let mut y = Regressor { columns: [[[0.0; LINK_PARAMETERS]; N]; N] };
        // Joint axes 0..=j carried into joint frame j.
        let mut axes = [Motion::ZERO; N];
        // Gravity enters as an upward acceleration of the base, as in the RNEA.
        let (mut v, mut a) = (Motion::ZERO, Motion { angular: Vector3::zeros(), linear: -self.gravity });
        for j in 0..N {
            let s = self.subspace(j);
            let vj = s * qd[j];
            v = local[j].motion_to_child(&v) + vj;
            a = local[j].motion_to_child(&a) + s * qdd[j] + v.cross_motion(&vj);
            for axis in &mut axes[..j] {
                *axis = local[j].motion_to_child(axis);
            }
            axes[j] = s;
            // The parameters are in link frame j: take the motion and the axes there.
            let after = &self.after[j];
            let link = LinkMotion { velocity: after.motion_to_child(&v), acceleration: after.motion_to_child(&a) };
            let phi = link.body_regressor();
            for (i, axis) in axes[..=j].iter().enumerate() {
                let axis = after.motion_to_child(axis);
                for (column, wrench) in y.columns[i][j].iter_mut().zip(&phi) {
                    *column = axis.dot(wrench);
                }
            }
            for (parameter, value) in own_joint_columns(qdd[j]) {
                y.columns[j][j][parameter.index()] = value;
            }
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::super::spatial::RigidInertia;
    use super::super::{Model, Vector};
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    #[test]
    fn body_parameters_come_first_in_link_parameter_order() {
        // body_regressor's array follows LinkParameter::ALL; the armature is the one after it.
        let order = ["m", "hx", "hy", "hz", "ixx", "iyy", "izz", "ixy", "ixz", "iyz"];
        let names: Vec<&str> = LinkParameter::ALL[..BODY_PARAMETERS].iter().map(|p| p.name()).collect();
        assert_eq!(names, order);
        assert_eq!(LinkParameter::Armature.index(), BODY_PARAMETERS);
    }

    /// Link j's inertia with parameter p = 1 and every other zero, in joint frame j.
    fn unit_inertia(after: &crate::model::Transform, p: LinkParameter) -> RigidInertia {
        let mut unit = RigidInertia::ZERO;
        let index = p.index();
        match index {
            0 => unit.mass = 1.0,
            1..=3 => unit.h[index - 1] = 1.0,
            _ => {
                let (a, b) = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)][index - 4];
                unit.i[(a, b)] = 1.0;
                unit.i[(b, a)] = 1.0;
            }
        }
        unit.to_parent(after)
    }

    /// Each column is the RNEA of a model whose only parameter is that one, set to 1.
    fn check_columns<const N: usize>(robot: &Robot) {
        let model = Model::<N>::new(robot).unwrap();
        let mut rng = SmallRng::seed_from_u64(41);
        for _ in 0..20 {
            let [q, qd, qdd] = [(); 3].map(|_| Vector::<N>::from_fn(|_, _| rng.gen_range(-2.0..2.0)));
            let y = model.torque_regressor(&q, &qd, &qdd);
            for link in 0..N {
                for p in LinkParameter::ALL {
                    let mut single = model.clone();
                    single.inertia = [RigidInertia::ZERO; N];
                    single.armature = [0.0; N];
                    match p {
                        LinkParameter::Armature => single.armature[link] = 1.0,
                        _ => single.inertia[link] = unit_inertia(&model.after[link], p),
                    }
                    let expected = single.rnea(&q, &qd, &qdd);
                    let column = Vector::<N>::from_fn(|joint, _| y.get(joint, link, p).unwrap());
                    let err = (column - expected).amax();
                    assert!(err <= 1e-12 * expected.amax().max(1.0), "{}: link {link} {p:?}: {column} vs {expected}", robot.name);
                }
            }
        }
    }

    #[test]
    fn columns_are_single_parameter_rnea() {
        // Every table of the repository (the directory is listed) and the JS-10.
        let root = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
        let mut tables: Vec<_> = std::fs::read_dir(root.join("robots"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"))
            .collect();
        assert!(tables.len() >= 5, "the fleet's tables are in robots/");
        tables.push(root.join("js10-dynamics/js10.toml"));
        for table in tables {
            let robot = Robot::from_path(&table).unwrap().robot;
            crate::with_dof!(robot.dof(), N => check_columns::<N>(&robot), _ => panic!("{}: too many joints", table.display()));
        }
    }

    #[test]
    fn parameters_need_a_matching_model() {
        let robot = Robot::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml")).unwrap().robot;
        assert_eq!(Regressor::<3>::parameters(&robot), Err(DofMismatch { joints: 2, links: 2, model: 3 }));
        let y = Model::<2>::new(&robot).unwrap().torque_regressor(&Vector::zeros(), &Vector::zeros(), &Vector::zeros());
        assert_eq!(y.get(2, 0, LinkParameter::Mass), None);
        assert_eq!(y.get(0, 1, LinkParameter::Armature), Some(0.0));
    }
}
