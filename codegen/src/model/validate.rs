//! Validation rules and the errors that name the item, the field and the table line.

use super::{AngleUnit, Convention, Joint, JointKind, Link, Purpose, Robot};
use nalgebra::{Matrix3, SymmetricEigen};
use std::fmt;

/// Which part of the table a message is about (numbered from 1, as in the paper).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Item {
    Robot,
    Joint(usize),
    Link(usize),
    Tool,
}

impl fmt::Display for Item {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Item::Robot => write!(f, "robot"),
            Item::Joint(i) => write!(f, "joint {}", i + 1),
            Item::Link(i) => write!(f, "link {}", i + 1),
            Item::Tool => write!(f, "tool"),
        }
    }
}

/// A 1-based line and column in the table's text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

impl Location {
    /// The location of a byte offset in `text`.
    pub fn of_offset(text: &str, offset: usize) -> Location {
        let before = &text[..offset.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Location { line, column }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// What is wrong with a field.
#[derive(Clone, Debug, PartialEq)]
pub enum ValidationErrorKind {
    NonFinite {
        value: f64,
    },
    NegativeMass {
        value: f64,
    },
    NegativeRotorInertia {
        value: f64,
    },
    /// A friction coefficient (`friction.viscous`, `friction.coulomb`) below zero.
    NegativeFriction {
        value: f64,
    },
    InertiaNotPositiveSemidefinite {
        min_eigenvalue: f64,
    },
    TriangleInequality {
        principal: [f64; 3],
    },
    CountMismatch {
        joints: usize,
        links: usize,
    },
    NoJoints,
    /// `theta` on a revolute joint or `d` on a prismatic one: that is the joint variable.
    JointVariableGiven {
        kind: JointKind,
    },
    LimitOrder {
        lower: f64,
        upper: f64,
    },
    NonPositiveLimit {
        value: f64,
    },
    ZeroGearRatio,
    /// A geometric field of another convention (`alpha` in a frames table, `axis` in a D-H one).
    NotInConvention {
        convention: Convention,
    },
    /// A geometric field the convention needs.
    MissingField {
        convention: Convention,
    },
    /// A joint axis of zero length.
    ZeroAxis,
    /// A link's mesh could not be used (unreadable, not closed, ...).
    Mesh {
        message: String,
    },
    /// A link with both a mesh and numbers.
    MeshAndNumbers,
    /// A link without mass, com or inertia, and no mesh.
    MissingInertial,
}

/// One rule broken by one field.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationError {
    pub item: Item,
    pub field: String,
    pub location: Option<Location>,
    pub kind: ValidationErrorKind,
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}, field `{}`", self.item, self.field)?;
        if let Some(loc) = self.location {
            write!(f, " ({loc})")?;
        }
        write!(f, ": {}", self.kind)
    }
}

/// The rule's message, with the fix: `mass -1 kg is negative; a mass must be >= 0`.
impl fmt::Display for ValidationErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ValidationErrorKind::*;
        match self {
            NonFinite { value } => write!(f, "{value} is not a finite number; write a finite value"),
            NegativeMass { value } => write!(f, "mass {value} kg is negative; a mass must be >= 0"),
            NegativeRotorInertia { value } => {
                write!(f, "rotor inertia {value} kg m^2 is negative; it must be >= 0")
            }
            NegativeFriction { value } => write!(
                f,
                "friction coefficient {value} is negative, which would push the joint along its motion; \
                 it must be >= 0 (omit the key for none)"
            ),
            InertiaNotPositiveSemidefinite { min_eigenvalue } => write!(
                f,
                "the inertia tensor is not positive semi-definite (smallest eigenvalue {min_eigenvalue:.6e}); \
                 check the signs of the products of inertia (xy, xz, yz)"
            ),
            TriangleInequality { principal: [a, b, c] } => write!(
                f,
                "the principal moments ({a:.6e}, {b:.6e}, {c:.6e}) violate the triangle inequality \
                 (each must be <= the sum of the other two), so no mass distribution has this tensor; \
                 check that it is about the centre of mass and in kg m^2"
            ),
            CountMismatch { joints, links } => {
                write!(f, "the table has {joints} joints but {links} links; give one [[links]] entry per [[joints]] entry")
            }
            NoJoints => write!(f, "the table has no joints; add at least one [[joints]] entry"),
            JointVariableGiven { kind } => {
                let (field, var) = match kind {
                    JointKind::Revolute => ("theta", "angle"),
                    JointKind::Prismatic => ("d", "length"),
                };
                write!(f, "`{field}` is the joint variable of a {kind} joint; put a constant {var} in `offset` instead")
            }
            LimitOrder { lower, upper } => {
                write!(f, "lower limit {lower} is above upper limit {upper}; write [lower, upper]")
            }
            NonPositiveLimit { value } => write!(f, "limit {value} must be > 0"),
            ZeroGearRatio => write!(f, "a gear ratio of 0 disconnects the motor; omit it for a direct drive (G = 1)"),
            NotInConvention { convention: Convention::Frames } => write!(
                f,
                "a `convention = \"frames\"` joint is given by `origin = {{ xyz, rpy }}` and `axis`, not by D-H numbers; \
                 remove this field (or use a D-H convention)"
            ),
            NotInConvention { convention } => {
                write!(f, "a {convention} D-H joint is given by alpha, a, d, theta; `origin` and `axis` need `convention = \"frames\"`")
            }
            MissingField { convention: Convention::Frames } => {
                write!(f, "missing; a frames joint needs `axis = [x, y, z]` (its `origin` defaults to the identity)")
            }
            MissingField { convention } => write!(f, "missing; a {convention} D-H joint needs `alpha` and `a`"),
            ZeroAxis => write!(f, "the joint axis has zero length; give a direction such as [0, 0, 1]"),
            Mesh { message } => write!(f, "{message}"),
            MeshAndNumbers => write!(f, "a link takes either `mesh` or `mass`, `com` and `inertia`, not both; remove one"),
            MissingInertial => {
                write!(f, "missing; give `mass`, `com` and `inertia`, or `mesh = {{ file = \"link.stl\", density = ... }}`")
            }
        }
    }
}

/// Every rule a robot breaks, in table order.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationErrors(pub Vec<ValidationError>);

impl fmt::Display for ValidationErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, e) in self.0.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ValidationErrors {}

/// A plausibility finding: legal, but probably not what the author meant.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    pub item: Item,
    pub field: String,
    pub location: Option<Location>,
    pub message: String,
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}, field `{}`", self.item, self.field)?;
        if let Some(loc) = self.location {
            write!(f, " ({loc})")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// Any failure to load a table.
#[derive(Clone, Debug, PartialEq)]
pub enum TableError {
    Io {
        path: String,
        message: String,
    },
    /// The TOML does not parse or does not fit the table's shape (unknown field, unknown
    /// convention or kind, wrong type, missing field).
    Parse {
        path: Option<String>,
        location: Option<Location>,
        message: String,
    },
    Invalid {
        path: Option<String>,
        errors: ValidationErrors,
    },
    /// A URDF that is not a serial arm or breaks a rule; the message names the element.
    Urdf {
        path: Option<String>,
        message: String,
    },
    /// A document over one of the input limits (size, nesting, nodes, attributes, a DTD),
    /// found before it is parsed. `limit` 0 means the construct is not allowed at all.
    Limit {
        path: Option<String>,
        what: &'static str,
        found: usize,
        limit: usize,
        location: Option<Location>,
        fix: &'static str,
    },
    /// More joints than `purpose` handles ([`Robot::check_size`]).
    TooManyJoints {
        path: Option<String>,
        joints: usize,
        limit: usize,
        purpose: Purpose,
    },
    /// Strict loading ([`crate::model::LoadOptions`]): the warnings, which are errors there.
    Strict {
        path: Option<String>,
        warnings: Vec<Finding>,
    },
}

impl TableError {
    /// The same error, naming the file it came from.
    pub fn with_path(self, p: &std::path::Path) -> Self {
        let path = Some(p.display().to_string());
        match self {
            TableError::Parse { location, message, .. } => TableError::Parse { path, location, message },
            TableError::Invalid { errors, .. } => TableError::Invalid { path, errors },
            TableError::Urdf { message, .. } => TableError::Urdf { path, message },
            TableError::Limit { what, found, limit, location, fix, .. } => TableError::Limit { path, what, found, limit, location, fix },
            TableError::TooManyJoints { joints, limit, purpose, .. } => TableError::TooManyJoints { path, joints, limit, purpose },
            TableError::Strict { warnings, .. } => TableError::Strict { path, warnings },
            io => io,
        }
    }
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::Io { path, message } => write!(f, "cannot read table {path}: {message}"),
            TableError::Parse { path, location, message } => {
                write!(f, "table")?;
                if let Some(p) = path {
                    write!(f, " {p}")?;
                }
                if let Some(loc) = location {
                    write!(f, " ({loc})")?;
                }
                write!(f, ": {message}")
            }
            TableError::Invalid { path, errors } => {
                write!(f, "invalid table")?;
                if let Some(p) = path {
                    write!(f, " {p}")?;
                }
                write!(f, ":\n{errors}")
            }
            TableError::Urdf { path, message } => {
                write!(f, "URDF")?;
                if let Some(p) = path {
                    write!(f, " {p}")?;
                }
                write!(f, ": {message}")
            }
            TableError::Limit { path, what, found, limit, location, fix } => {
                write!(f, "URDF")?;
                if let Some(p) = path {
                    write!(f, " {p}")?;
                }
                if let Some(loc) = location {
                    write!(f, " ({loc})")?;
                }
                match limit {
                    0 => write!(f, ": {what} are not allowed (found {found}); {fix}"),
                    _ => write!(f, ": {what} is {found}, over the limit of {limit}; {fix}"),
                }
            }
            TableError::TooManyJoints { path, joints, limit, purpose } => {
                write!(f, "table")?;
                if let Some(p) = path {
                    write!(f, " {p}")?;
                }
                write!(
                    f,
                    ": the robot has {joints} joints, but {purpose} handles at most {limit}: {}; model the arm with at most \
                     {limit} moving joints (make the others fixed, or stop the chain at a tip link)",
                    purpose.reason()
                )
            }
            TableError::Strict { path, warnings } => {
                write!(f, "table")?;
                if let Some(p) = path {
                    write!(f, " {p}")?;
                }
                write!(f, ": {} warning(s), which are errors in strict mode (fix them, or load without strict):", warnings.len())?;
                for w in warnings {
                    write!(f, "\n{w}")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for TableError {}

/// Where a field was written, if known.
pub(crate) type Locator<'a> = dyn Fn(Item, &str) -> Option<Location> + 'a;

/// How strictly a link's inertia must be physical.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum InertiaRule {
    /// A tensor that breaks the triangle inequality is an error (a table written by hand).
    Physical,
    /// Only a warning: URDF files in the wild carry such tensors (the classic PUMA 560 ones give
    /// link 1 only `izz`), Pinocchio and ROS load them, and A(q) stays positive semidefinite as
    /// long as the tensor is. Negative masses and indefinite tensors stay errors.
    Lenient,
}

struct Checker<'a> {
    locate: &'a Locator<'a>,
    rule: InertiaRule,
    errors: Vec<ValidationError>,
    findings: Vec<Finding>,
}

impl Checker<'_> {
    fn error(&mut self, item: Item, field: &str, kind: ValidationErrorKind) {
        let location = (self.locate)(item, field);
        self.errors.push(ValidationError { item, field: field.to_string(), location, kind });
    }
    fn warn(&mut self, item: Item, field: &str, message: String) {
        let location = (self.locate)(item, field);
        self.findings.push(Finding { item, field: field.to_string(), location, message });
    }
    /// Reports the first non-finite value of a field; true when all are finite.
    fn finite(&mut self, item: Item, field: &str, values: &[f64]) -> bool {
        match values.iter().find(|v| !v.is_finite()) {
            Some(&value) => {
                self.error(item, field, ValidationErrorKind::NonFinite { value });
                false
            }
            None => true,
        }
    }
}

/// Relative tolerance for the inertia checks: tables are typed with a few digits.
const INERTIA_TOLERANCE: f64 = 1e-9;

/// A tensor's principal moments, smallest first.
fn principal_moments(inertia: &Matrix3<f64>) -> [f64; 3] {
    let mut principal: [f64; 3] = SymmetricEigen::new(*inertia).eigenvalues.into();
    principal.sort_by(f64::total_cmp);
    principal
}

/// Why no mass distribution has this (finite) inertia tensor about its centre of mass, if so:
/// a negative principal moment, or one larger than the sum of the other two.
pub(crate) fn inertia_problem(inertia: &Matrix3<f64>) -> Option<ValidationErrorKind> {
    let tol = INERTIA_TOLERANCE * inertia.abs().max();
    let principal = principal_moments(inertia);
    if principal[0] < -tol {
        Some(ValidationErrorKind::InertiaNotPositiveSemidefinite { min_eigenvalue: principal[0] })
    } else if principal[2] > principal[0] + principal[1] + tol {
        Some(ValidationErrorKind::TriangleInequality { principal })
    } else {
        None
    }
}

/// Checks every rule. `unit` is the table's angle unit, so that limits in messages read as written.
pub(crate) fn validate(robot: &Robot, locate: &Locator<'_>, unit: AngleUnit, rule: InertiaRule) -> Result<Vec<Finding>, ValidationErrors> {
    use ValidationErrorKind::*;
    let mut c = Checker { locate, rule, errors: Vec::new(), findings: Vec::new() };
    c.finite(Item::Robot, "gravity", robot.gravity.as_slice());
    if robot.joints.is_empty() {
        c.error(Item::Robot, "joints", NoJoints);
    }
    if robot.joints.len() != robot.links.len() {
        let kind = CountMismatch { joints: robot.joints.len(), links: robot.links.len() };
        c.error(Item::Robot, "links", kind);
    }
    for (i, j) in robot.joints.iter().enumerate() {
        c.joint(Item::Joint(i), j, unit);
    }
    let reach = robot.reach();
    for (i, l) in robot.links.iter().enumerate() {
        c.link(Item::Link(i), l, reach);
    }
    c.finite(Item::Tool, "translation", robot.tool.translation.as_slice());
    // A table's rpy is checked as written when it is read; a robot built in code has a matrix.
    c.finite(Item::Tool, "rotation", robot.tool.rotation.as_slice());
    if c.errors.is_empty() { Ok(c.findings) } else { Err(ValidationErrors(c.errors)) }
}

impl Checker<'_> {
    /// One joint's numbers, limits and drive.
    fn joint(&mut self, it: Item, j: &Joint, unit: AngleUnit) {
        use ValidationErrorKind::*;
        // Revolute limits are angles: report them in the table's unit.
        let shown = |v: f64| if j.kind == JointKind::Revolute { unit.from_rad(v) } else { v };
        for (name, v) in [("alpha", j.alpha), ("a", j.a), ("d", j.d), ("theta", j.theta), ("offset", j.offset)] {
            self.finite(it, name, &[v]);
        }
        if let Some(frame) = &j.frame {
            let origin_ok = self.finite(it, "origin", frame.origin.translation.as_slice())
                && self.finite(it, "origin", frame.origin.rotation.as_slice());
            if origin_ok && self.finite(it, "axis", frame.axis.as_slice()) && frame.axis.norm() == 0.0 {
                self.error(it, "axis", ZeroAxis);
            }
        }
        if let Some(p) = j.limits.position
            && self.finite(it, "limits.position", &p)
            && p[0] > p[1]
        {
            self.error(it, "limits.position", LimitOrder { lower: shown(p[0]), upper: shown(p[1]) });
        }
        let velocity = j.limits.velocity.map(shown);
        for (name, v) in [("limits.velocity", velocity), ("limits.torque", j.limits.torque)] {
            if let Some(v) = v
                && self.finite(it, name, &[v])
                && v <= 0.0
            {
                self.error(it, name, NonPositiveLimit { value: v });
            }
        }
        if let Some(jm) = j.rotor_inertia
            && self.finite(it, "rotor_inertia", &[jm])
            && jm < 0.0
        {
            self.error(it, "rotor_inertia", NegativeRotorInertia { value: jm });
        }
        for (name, v) in [("friction.viscous", j.friction.viscous), ("friction.coulomb", j.friction.coulomb)] {
            if self.finite(it, name, &[v]) && v < 0.0 {
                self.error(it, name, NegativeFriction { value: v });
            }
        }
        if let Some(g) = j.gear_ratio
            && self.finite(it, "gear_ratio", &[g])
            && g == 0.0
        {
            self.error(it, "gear_ratio", ZeroGearRatio);
        }
        if j.gear_ratio.is_some() && j.rotor_inertia.is_none() {
            self.warn(it, "gear_ratio", "a gear ratio without `rotor_inertia` has no effect on the dynamics".into());
        }
    }

    /// One link's mass properties, and whether they are plausible for an arm of this reach.
    fn link(&mut self, it: Item, l: &Link, reach: f64) {
        use ValidationErrorKind::*;
        if self.finite(it, "mass", &[l.mass]) && l.mass < 0.0 {
            self.error(it, "mass", NegativeMass { value: l.mass });
        }
        let com_ok = self.finite(it, "com", l.com.as_slice());
        if !self.finite(it, "inertia", l.inertia.as_slice()) {
            return;
        }
        let principal = principal_moments(&l.inertia);
        match inertia_problem(&l.inertia) {
            Some(kind @ TriangleInequality { .. }) if self.rule == InertiaRule::Lenient => {
                self.warn(it, "inertia", format!("{kind} (loaded as written; `--strict` refuses it)"))
            }
            Some(kind) => self.error(it, "inertia", kind),
            None => {}
        }
        if l.mass > 0.0 {
            let gyration = (principal[2] / l.mass).sqrt();
            if gyration > reach {
                self.warn(
                    it,
                    "inertia",
                    format!(
                        "radius of gyration {gyration:.3} m exceeds the arm's reach {reach:.3} m: \
                     is the mass too small or the inertia in the wrong unit?"
                    ),
                );
            }
        }
        if com_ok && l.com.norm() > reach {
            self.warn(it, "com", format!("centre of mass {:.3} m from its frame exceeds the arm's reach {reach:.3} m", l.com.norm()));
        }
    }
}
