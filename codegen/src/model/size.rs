//! How many joints each consumer of a [`Robot`] handles, and why: checked before any work so
//! that a 5000-joint URDF is a clear error at once, not a stack of arrays that does not exist or
//! a derivation that never ends.

use super::{Robot, TableError};
use std::fmt;

/// The most joints the numeric reference takes. It is generic over the joint count `N` and
/// keeps every per-joint quantity in fixed-size stack arrays (`[Transform; N]`, `SMatrix<N, N>`),
/// so one copy of each algorithm is compiled per size; `with_dof!` instantiates 1 to 12, which
/// covers every industrial arm (6 or 7 joints) and mobile manipulators with a few more, at a
/// compile time and binary size that stay small.
pub const MAX_JOINTS_NUMERIC: usize = 12;

/// The most joints the generator takes. The generated module grows steeply with the joint
/// count (B alone has n^2 (n-1) / 2 entries, each a sum over the links: A, B, C and g take 2516
/// operations for the 6-joint JS-10 and 4187 for the 7-joint LBR), and every generated module is
/// checked against the numeric reference, which stops at [`MAX_JOINTS_NUMERIC`]: a larger robot
/// would get code nothing in the toolkit can check, after a derivation without a useful bound.
pub const MAX_JOINTS_GENERATED: usize = 12;

/// What a robot is going to be used for, each with its own joint limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Purpose {
    /// The numeric reference ([`crate::numeric`], `js10 eval --table`): [`MAX_JOINTS_NUMERIC`].
    Numeric,
    /// Code generation (`Builder`, `js10 generate`): [`MAX_JOINTS_GENERATED`].
    Generate,
}

impl Purpose {
    /// The most joints this purpose handles.
    pub fn max_joints(self) -> usize {
        match self {
            Purpose::Numeric => MAX_JOINTS_NUMERIC,
            Purpose::Generate => MAX_JOINTS_GENERATED,
        }
    }

    /// Why the limit is what it is, for the error message.
    pub fn reason(self) -> &'static str {
        match self {
            Purpose::Numeric => {
                "the numeric reference keeps each joint's quantities in fixed-size stack arrays, compiled for 1 to 12 joints"
            }
            Purpose::Generate => {
                "the generated code grows steeply with the joint count, and it is checked against the numeric reference, which \
                 handles up to 12"
            }
        }
    }
}

impl fmt::Display for Purpose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Purpose::Numeric => "the numeric reference",
            Purpose::Generate => "the code generator",
        })
    }
}

impl Robot {
    /// An error unless the robot has at most `purpose.max_joints()` joints; call it before any
    /// work whose size grows with the joints.
    ///
    /// ```
    /// use codegen::model::{Purpose, Robot, TableError};
    /// let table = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml")).unwrap();
    /// let mut robot = Robot::from_toml_str(&table).unwrap().robot;
    /// assert!(robot.check_size(Purpose::Generate).is_ok());
    /// robot.joints = vec![robot.joints[0].clone(); 13];
    /// let e = robot.check_size(Purpose::Numeric).unwrap_err();
    /// assert!(matches!(e, TableError::TooManyJoints { joints: 13, limit: 12, .. }));
    /// ```
    pub fn check_size(&self, purpose: Purpose) -> Result<(), TableError> {
        let limit = purpose.max_joints();
        if self.dof() > limit {
            return Err(TableError::TooManyJoints { path: None, joints: self.dof(), limit, purpose });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_numeric_dispatch_covers_exactly_its_limit() {
        assert_eq!(crate::with_dof!(MAX_JOINTS_NUMERIC, N => N, _ => 0), MAX_JOINTS_NUMERIC);
        assert_eq!(crate::with_dof!(MAX_JOINTS_NUMERIC + 1, N => N, _ => 0), 0);
        assert_eq!(crate::numeric::MAX_DOF, MAX_JOINTS_NUMERIC);
    }

    #[test]
    fn each_purpose_names_its_limit_and_reason() {
        for p in [Purpose::Numeric, Purpose::Generate] {
            assert_eq!(p.max_joints(), 12);
            assert!(p.reason().contains("12"), "{p}");
        }
    }
}
