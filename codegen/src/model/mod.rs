//! The robot model: a serial chain of joints (Denavit-Hartenberg numbers or general joint frames)
//! and per-link inertial parameters, read from a TOML table or a URDF and validated.
//!
//! Two layers:
//! - the documents as written: `table` (TOML, spanned, in the table's angle unit) and `urdf`;
//!   [`to_table`] writes any robot as a table that reads back to it;
//! - [`Robot`], the validated model every algorithm uses: SI units, radians, each joint written
//!   as `T(i-1, i) = before * joint(q) * after` (`joint`) so that standard and modified D-H and
//!   general joint frames share one code path.
//!
//! With feature `mesh` (default), [`mesh`] computes a link's mass properties from a closed
//! triangle mesh, which a table may give instead of numbers.
//!
//! Conventions (`docs/conventions.md`): `theta_i = q_i + offset_i` for revolute joints,
//! `d_i = q_i + offset_i` for prismatic ones; link i is attached to frame i, its centre of mass is
//! given in frame i and its inertia tensor about the centre of mass, in axes parallel to frame i.

mod joint;
#[cfg(feature = "mesh")]
pub mod mesh;
mod size;
pub mod synthetic;
mod table;
mod urdf;
mod validate;

pub use size::{MAX_JOINTS_GENERATED, MAX_JOINTS_NUMERIC, Purpose};
pub use urdf::{MAX_URDF_BYTES, MAX_XML_ATTRIBUTES, MAX_XML_DEPTH, MAX_XML_NODES, RIGHT_ANGLE_SNAP, to_urdf};

pub use table::{AngleUnit, Convention, JointKind, to_table};
pub use validate::{Finding, Item, Location, TableError, ValidationError, ValidationErrorKind, ValidationErrors};

use nalgebra::{Matrix3, Rotation3, Vector3};
use std::path::Path;

/// A rigid transform: `p_parent = rotation * p_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Transform {
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }
    pub fn rot_x(angle: f64) -> Self {
        Self { rotation: *Rotation3::from_axis_angle(&Vector3::x_axis(), angle).matrix(), translation: Vector3::zeros() }
    }
    pub fn rot_z(angle: f64) -> Self {
        Self { rotation: *Rotation3::from_axis_angle(&Vector3::z_axis(), angle).matrix(), translation: Vector3::zeros() }
    }
    pub fn trans(x: f64, y: f64, z: f64) -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::new(x, y, z) }
    }
    /// Roll-pitch-yaw about fixed x, y, z axes (URDF's `rpy`): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self { rotation: *r.matrix(), translation: Vector3::from(xyz) }
    }
    /// `self * other`: first `other`, then `self` (frames compose left to right).
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform { rotation: self.rotation * other.rotation, translation: self.rotation * other.translation + self.translation }
    }
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform { rotation: rt, translation: -(rt * self.translation) }
    }
    pub fn is_identity(&self) -> bool {
        self.rotation == Matrix3::identity() && self.translation == Vector3::zeros()
    }
}

/// Limits of one joint, in SI units (rad, rad/s, N m for revolute; m, m/s, N for prismatic).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Limits {
    pub position: Option<[f64; 2]>,
    pub velocity: Option<f64>,
    /// Torque (N m) for a revolute joint, force (N) for a prismatic one.
    pub torque: Option<f64>,
}

/// One joint of the chain.
///
/// The D-H numbers are kept for reports and export; the algorithms use `before` and `after`:
/// `T(i-1, i) = before * joint(q_i + offset) * after`, where `joint` is a rotation about (or a
/// translation along) the local z axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub kind: JointKind,
    /// D-H numbers in SI units and radians. For a revolute joint `theta` is 0 (the joint
    /// variable plus `offset`); for a prismatic one `d` is 0 likewise.
    pub alpha: f64,
    pub a: f64,
    pub d: f64,
    pub theta: f64,
    pub offset: f64,
    pub limits: Limits,
    /// Rotor (armature) inertia `Jm` on the motor side, kg m^2.
    pub rotor_inertia: Option<f64>,
    /// Gear ratio `G` (motor turns per joint turn; sign allowed). Defaults to 1 when a rotor
    /// inertia is given without it.
    pub gear_ratio: Option<f64>,
    /// Joint friction, `fv qd + fc sign(qd)` (zero when the table gives none).
    pub friction: Friction,
    pub before: Transform,
    pub after: Transform,
    /// For a joint given by a fixed transform and an axis (`convention = "frames"`, URDF), as
    /// given (the axis normalized); `None` for a D-H joint.
    pub frame: Option<JointFrame>,
}

/// Friction of one joint: the torque `fv qd + fc sign(qd)` that opposes its motion, on top of
/// the rigid-body dynamics. N m s/rad and N m for a revolute joint; N s/m and N for a prismatic
/// one. Both are zero when the table gives none, and both must be >= 0.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Friction {
    /// Viscous coefficient `fv`.
    pub viscous: f64,
    /// Coulomb (dry) friction `fc`.
    pub coulomb: f64,
}

impl Friction {
    /// The friction torque at joint velocity `qd`, with the exact sign (0 at rest).
    ///
    /// ```
    /// use codegen::model::Friction;
    /// let f = Friction { viscous: 0.5, coulomb: 2.0 };
    /// assert_eq!(f.torque(2.0), 3.0);
    /// assert_eq!(f.torque(-2.0), -3.0);
    /// assert_eq!(f.torque(0.0), 0.0);
    /// ```
    pub fn torque(&self, qd: f64) -> f64 {
        let sign = if qd > 0.0 {
            1.0
        } else if qd < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.viscous * qd + self.coulomb * sign
    }

    /// True when the joint has no friction.
    pub fn is_zero(&self) -> bool {
        self.viscous == 0.0 && self.coulomb == 0.0
    }
}

/// A joint's geometry as URDF writes it: `T(i-1, i) = origin * motion(axis, q + offset)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFrame {
    /// The joint's frame at `q = 0` in the previous joint's (link's) frame.
    pub origin: Transform,
    /// The direction of rotation or translation in the joint's frame.
    pub axis: Vector3<f64>,
}

impl Joint {
    /// The inertia the rotor adds to `A[i][i]`: `G^2 Jm`.
    pub fn armature(&self) -> f64 {
        let g = self.gear_ratio.unwrap_or(1.0);
        self.rotor_inertia.map_or(0.0, |jm| g * g * jm)
    }
}

/// Inertial parameters of one link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    pub mass: f64,
    /// Centre of mass in the link's frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes parallel to the link's frame, kg m^2.
    pub inertia: Matrix3<f64>,
}

/// A validated serial-chain robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    pub name: String,
    pub convention: Convention,
    /// Gravity in the base frame, m/s^2.
    pub gravity: Vector3<f64>,
    pub joints: Vec<Joint>,
    pub links: Vec<Link>,
    /// End effector in frame n.
    pub tool: Transform,
}

/// A loaded table: the robot and the plausibility findings that are not errors.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub robot: Robot,
    pub warnings: Vec<Finding>,
    /// The files read besides the table itself (link meshes): a build script reruns when they
    /// change.
    pub sources: Vec<std::path::PathBuf>,
}

/// How a table or URDF is read.
///
/// ```
/// use codegen::model::{LoadOptions, Robot, TableError};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/ur5.urdf");
/// // The UR5 writes pi/2 as 1.570796325: read as exact, with a warning, which strict refuses.
/// assert!(!Robot::from_path(path).unwrap().warnings.is_empty());
/// let strict = Robot::from_path_with(path, &LoadOptions { strict: true });
/// assert!(matches!(strict, Err(TableError::Strict { .. })));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Every warning is an error ([`TableError::Strict`]): snapped right angles, an impossible
    /// inertia on a link that is merged or dropped, a radius of gyration beyond the reach, ...
    pub strict: bool,
}

impl LoadOptions {
    /// The loaded table, or its warnings as an error in strict mode.
    fn apply(&self, loaded: Loaded) -> Result<Loaded, TableError> {
        if self.strict && !loaded.warnings.is_empty() {
            return Err(TableError::Strict { path: None, warnings: loaded.warnings });
        }
        Ok(loaded)
    }
}

impl Robot {
    /// Reads, parses and validates a table file: TOML, or URDF for a `.urdf` file (its whole
    /// chain; see [`Robot::from_urdf_str`]).
    pub fn from_path(path: impl AsRef<Path>) -> Result<Loaded, TableError> {
        Self::from_path_with(path, &LoadOptions::default())
    }

    /// [`Robot::from_path`] with options (strict mode). A URDF over [`MAX_URDF_BYTES`] is
    /// refused from its size on disk, before it is read.
    pub fn from_path_with(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Loaded, TableError> {
        let path = path.as_ref();
        let io = |e: std::io::Error| TableError::Io { path: path.display().to_string(), message: e.to_string() };
        let urdf = path.extension().is_some_and(|x| x.eq_ignore_ascii_case("urdf"));
        if urdf {
            let bytes = std::fs::metadata(path).map_err(io)?.len();
            urdf::check_size(usize::try_from(bytes).unwrap_or(usize::MAX)).map_err(|e| e.with_path(path))?;
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        let loaded = if urdf { urdf::load(&text, None, options) } else { table::load(&text, path.parent()).and_then(|l| options.apply(l)) };
        loaded.map_err(|e| e.with_path(path))
    }

    /// Reads a URDF's serial chain from its root link to `tip` (the chain's last link if
    /// `None`) as a robot with general joint frames. See the `urdf` module for the rules.
    pub fn from_urdf_str(text: &str, tip: Option<&str>) -> Result<Loaded, TableError> {
        Self::from_urdf_str_with(text, tip, &LoadOptions::default())
    }

    /// [`Robot::from_urdf_str`] with options. The text is first checked against the input
    /// limits ([`MAX_URDF_BYTES`], [`MAX_XML_DEPTH`], [`MAX_XML_NODES`], [`MAX_XML_ATTRIBUTES`],
    /// no DTD), so that hostile XML is an error before any parser sees it.
    ///
    /// ```
    /// use codegen::model::{LoadOptions, Robot, TableError};
    /// let deep = format!("<robot>{}{}</robot>", "<a>".repeat(100), "</a>".repeat(100));
    /// let e = Robot::from_urdf_str_with(&deep, None, &LoadOptions::default()).unwrap_err();
    /// assert!(matches!(e, TableError::Limit { found: 101, limit: 64, .. }), "{e}");
    /// ```
    pub fn from_urdf_str_with(text: &str, tip: Option<&str>, options: &LoadOptions) -> Result<Loaded, TableError> {
        urdf::load(text, tip, options)
    }

    /// Parses and validates a table given as TOML text. Mesh files are relative to the current
    /// directory (to the table's with [`Robot::from_path`]).
    pub fn from_toml_str(text: &str) -> Result<Loaded, TableError> {
        table::load(text, None)
    }

    /// [`Robot::from_toml_str`] with options (strict mode).
    pub fn from_toml_str_with(text: &str, options: &LoadOptions) -> Result<Loaded, TableError> {
        table::load(text, None).and_then(|l| options.apply(l))
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Sum of the link masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// Checks a robot built in code (no source locations) with the rules of a table, except that an
    /// inertia breaking the triangle inequality is a warning, as for URDF (a URDF robot that
    /// loaded must also generate).
    pub fn validate(&self) -> Result<Vec<Finding>, ValidationErrors> {
        validate::validate(self, &|_, _| None, AngleUnit::Radian, validate::InertiaRule::Lenient)
    }

    /// A generous bound on the arm's reach: the sum of all D-H lengths (or joint origins) and the
    /// tool offset.
    pub fn reach(&self) -> f64 {
        let joints: f64 = self
            .joints
            .iter()
            .map(|j| {
                j.a.abs()
                    + j.d.abs()
                    + j.frame.map_or(0.0, |f| f.origin.translation.norm())
                    + if j.kind == JointKind::Prismatic {
                        j.limits.position.map_or(0.0, |p| p[0].abs().max(p[1].abs())) + j.offset.abs()
                    } else {
                        0.0
                    }
            })
            .sum();
        joints + self.tool.translation.norm()
    }
}
