//! What a controller's configuration takes from a robot table: the joint torque limits and the
//! joints' friction, in the form the controller (which parses no tables) accepts.

use codegen::model::Robot;
use controller::unified::ConfigError;

/// The table's joint torque limits (`limits.torque`, N m or N) as
/// [`Config::with_torque_limits`](controller::Config::with_torque_limits) takes them:
/// `f64::INFINITY` for a joint without one. An error unless the table has `N` joints.
///
/// ```
/// let table = js10_sim::scenario::js10_table().unwrap();
/// let limits = js10_sim::torque_limits::<6>(&table).unwrap();
/// let config = controller::Config::new(1e-3).with_torque_limits(&limits).unwrap();
/// assert_eq!(Some(config.torque_limits[0]), table.joints[0].limits.torque);
/// ```
pub fn torque_limits<const N: usize>(robot: &Robot) -> Result<[f64; N], ConfigError> {
    same_joint_count::<N>(robot, "torque_limits", "come")?;
    Ok(std::array::from_fn(|i| robot.joints[i].limits.torque.unwrap_or(f64::INFINITY)))
}

/// The table's joint friction (`friction`, N m s/rad and N m; N s/m and N) as
/// [`Config::with_friction`](controller::Config::with_friction) takes it: `(viscous, coulomb)`.
/// An error unless the table has `N` joints.
///
/// ```
/// let mut table = js10_sim::scenario::js10_table().unwrap();
/// table.joints[1].friction = codegen::model::Friction { viscous: 0.8, coulomb: 1.5 };
/// let (viscous, coulomb) = js10_sim::table_friction::<6>(&table).unwrap();
/// let config = controller::Config::new(1e-3).with_friction(viscous, coulomb).unwrap();
/// assert_eq!((config.friction.viscous[1], config.friction.coulomb[1]), (0.8, 1.5));
/// ```
pub fn table_friction<const N: usize>(robot: &Robot) -> Result<([f64; N], [f64; N]), ConfigError> {
    same_joint_count::<N>(robot, "friction", "comes")?;
    Ok((std::array::from_fn(|i| robot.joints[i].friction.viscous), std::array::from_fn(|i| robot.joints[i].friction.coulomb)))
}

/// An error on `field` unless the table has the controller's `N` joints (`verb` agrees with the
/// field's name: the limits "come", the friction "comes").
fn same_joint_count<const N: usize>(robot: &Robot, field: &str, verb: &str) -> Result<(), ConfigError> {
    if robot.joints.len() == N {
        return Ok(());
    }
    Err(ConfigError {
        field: field.into(),
        problem: format!(
            "{verb} from a table with {} joints, but the controller has {N}; use the table of the robot it controls",
            robot.joints.len()
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::js10_table;

    #[test]
    fn each_joint_gets_its_limit_or_none() {
        let mut robot = js10_table().unwrap();
        robot.joints[5].limits.torque = None;
        let limits = torque_limits::<6>(&robot).unwrap();
        for (i, joint) in robot.joints.iter().take(5).enumerate() {
            assert_eq!(Some(limits[i]), joint.limits.torque, "joint {}", i + 1);
        }
        assert_eq!(limits[5], f64::INFINITY);
    }

    #[test]
    fn a_table_of_another_robot_is_an_error() {
        let e = torque_limits::<7>(&js10_table().unwrap()).unwrap_err();
        assert_eq!(e.field, "torque_limits");
        assert!(e.to_string().contains("come from a table with 6 joints, but the controller has 7"), "{e}");
        let e = table_friction::<5>(&js10_table().unwrap()).unwrap_err();
        assert_eq!(e.field, "friction");
        assert!(e.to_string().contains("comes from a table with 6 joints, but the controller has 5"), "{e}");
    }
}
