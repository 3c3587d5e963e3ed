//! What a generated module contains: every function, its arguments, the shape of its value,
//! the structs that hold the values, and which backend produces it.
//!
//! A function's value is a tree of named *quantities* (`mass_matrix`, `bias`, `jacobian`, ...),
//! each a fixed-size array filled row-major from the function's outputs. A backend provides
//! the graph nodes of each quantity it knows; the emitter turns the tree into the Rust type and
//! the value expression. The output structs are described once here and emitted from the same
//! description. A function that both backends can build is built by the one whose code is shorter
//! for the robot at hand (the report says which).

/// A dimension of a generated array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// The joint count, `DOF` in generated code.
    Dof,
    /// The joint pairs `j < k`, `PAIRS`: the columns of B.
    Pairs,
    /// The base parameters, `BASE`: the columns of the regressor.
    Base,
    Fixed(usize),
}

/// The robot-dependent dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    pub dof: usize,
    /// The number of base parameters.
    pub base: usize,
}

impl Dim {
    pub fn value(self, sizes: Sizes) -> usize {
        match self {
            Dim::Dof => sizes.dof,
            Dim::Pairs => sizes.dof * sizes.dof.saturating_sub(1) / 2,
            Dim::Base => sizes.base,
            Dim::Fixed(k) => k,
        }
    }
}

/// The shape of a value: an array of one quantity, or a struct of values.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    Vector { quantity: &'static str, len: Dim },
    Matrix { quantity: &'static str, rows: Dim, cols: Dim },
    Struct(&'static StructDef),
}

impl Shape {
    /// The number of outputs (f64 values) of the shape.
    pub fn len(&self, sizes: Sizes) -> usize {
        match self {
            Shape::Vector { len, .. } => len.value(sizes),
            Shape::Matrix { rows, cols, .. } => rows.value(sizes) * cols.value(sizes),
            Shape::Struct(s) => s.fields.iter().map(|f| f.shape.len(sizes)).sum(),
        }
    }

    /// The quantities of the shape, in output order.
    pub fn quantities(&self) -> Vec<&'static str> {
        match self {
            Shape::Vector { quantity, .. } | Shape::Matrix { quantity, .. } => vec![quantity],
            Shape::Struct(s) => s.fields.iter().flat_map(|f| f.shape.quantities()).collect(),
        }
    }
}

/// A generated struct of values.
#[derive(Debug)]
pub struct StructDef {
    pub name: &'static str,
    pub doc: &'static str,
    pub fields: &'static [Field],
}

#[derive(Debug)]
pub struct Field {
    pub name: &'static str,
    pub doc: &'static str,
    pub shape: Shape,
}

/// An argument of a generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arg {
    /// `k: &Constants`
    Constants,
    /// `q: &[f64; DOF]`
    Q,
    /// `qd: &[f64; DOF]`
    Qd,
    /// `tau: &[f64; DOF]`: joint torques (forces for prismatic joints).
    Tau,
    /// `qdd: &[f64; DOF]`
    Qdd,
}

/// Which backend builds a function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// Symbolica: derive, combine constants, nested Horner form (Armstrong, Khatib & Burdick).
    Akb,
    /// The recursive algorithms executed symbolically on the expression graph.
    Fused,
}

/// One generated function.
#[derive(Debug)]
pub struct Function {
    pub name: &'static str,
    pub doc: &'static str,
    pub args: &'static [Arg],
    pub value: Shape,
    /// The backends that can build it, preferred first: the one whose code takes the fewest
    /// operations is used (ties go to the first).
    pub backends: &'static [Backend],
}

/// A function either backend can build.
const EITHER: &[Backend] = &[Backend::Akb, Backend::Fused];
/// A function only the recursive algorithms build.
const FUSED: &[Backend] = &[Backend::Fused];

const fn vector(quantity: &'static str, len: Dim) -> Shape {
    Shape::Vector { quantity, len }
}

const fn matrix(quantity: &'static str, rows: Dim, cols: Dim) -> Shape {
    Shape::Matrix { quantity, rows, cols }
}

const POSITION: Field =
    Field { name: "position", doc: "Position of the end effector in the base frame, m.", shape: vector("position", Dim::Fixed(3)) };
const ROTATION: Field = Field {
    name: "rotation",
    doc: "Orientation of the end effector in the base frame (columns: its axes).",
    shape: matrix("rotation", Dim::Fixed(3), Dim::Fixed(3)),
};

pub const DYNAMICS: StructDef = StructDef {
    name: "Dynamics",
    doc: "A(q), b(q, qd) and g(q) of one call to [`dynamics`].",
    fields: &[
        Field { name: "mass_matrix", doc: "A(q), the joint-space inertia matrix.", shape: matrix("mass_matrix", Dim::Dof, Dim::Dof) },
        Field { name: "bias", doc: "b(q, qd), the Coriolis and centrifugal torques.", shape: vector("bias", Dim::Dof) },
        Field { name: "gravity", doc: "g(q), the gravity torques.", shape: vector("gravity", Dim::Dof) },
    ],
};

pub const POSE: StructDef =
    StructDef { name: "Pose", doc: "The end-effector pose of one call to [`pose`].", fields: &[POSITION, ROTATION] };

pub const KINEMATICS: StructDef = StructDef {
    name: "Kinematics",
    doc: "End-effector kinematics of one call to [`kinematics`].",
    fields: &[
        POSITION,
        ROTATION,
        Field {
            name: "jacobian",
            doc: "Geometric Jacobian: rows (v; w) in base axes, one column per joint.",
            shape: matrix("jacobian", Dim::Fixed(6), Dim::Dof),
        },
        Field {
            name: "jdot_qdot",
            doc: "`Jdot qd`: the end effector's (linear; angular) acceleration when `qdd = 0`.",
            shape: vector("jdot_qdot", Dim::Fixed(6)),
        },
    ],
};

pub const ALL: StructDef = StructDef {
    name: "All",
    doc: "Everything [`all`] computes.",
    fields: &[
        Field { name: "dynamics", doc: "A, b and g.", shape: Shape::Struct(&DYNAMICS) },
        Field { name: "kinematics", doc: "The pose, J and Jdot qd.", shape: Shape::Struct(&KINEMATICS) },
    ],
};

pub const RNEA_DERIVATIVES: StructDef = StructDef {
    name: "RneaDerivatives",
    doc: "The derivatives of the joint torques tau(q, qd, qdd) of one call to [`rnea_derivatives`]; d tau / d qdd is A(q).",
    fields: &[
        Field { name: "dtau_dq", doc: "`[i][j]` = d tau_i / d q_j.", shape: matrix("dtau_dq", Dim::Dof, Dim::Dof) },
        Field { name: "dtau_dqd", doc: "`[i][j]` = d tau_i / d qd_j.", shape: matrix("dtau_dqd", Dim::Dof, Dim::Dof) },
    ],
};

pub const FORWARD_DYNAMICS_DERIVATIVES: StructDef = StructDef {
    name: "ForwardDynamicsDerivatives",
    doc: "The derivatives of the joint accelerations qdd(q, qd, tau) of one call to [`forward_dynamics_derivatives`].",
    fields: &[
        Field { name: "dqdd_dq", doc: "`[i][j]` = d qdd_i / d q_j.", shape: matrix("dqdd_dq", Dim::Dof, Dim::Dof) },
        Field { name: "dqdd_dqd", doc: "`[i][j]` = d qdd_i / d qd_j.", shape: matrix("dqdd_dqd", Dim::Dof, Dim::Dof) },
        Field { name: "dqdd_dtau", doc: "`[i][j]` = d qdd_i / d tau_j: A(q)^-1.", shape: matrix("dqdd_dtau", Dim::Dof, Dim::Dof) },
    ],
};

/// The output structs, in the order they are emitted.
pub const STRUCTS: [&StructDef; 6] = [&DYNAMICS, &POSE, &KINEMATICS, &ALL, &RNEA_DERIVATIVES, &FORWARD_DYNAMICS_DERIVATIVES];

const K_Q: &[Arg] = &[Arg::Constants, Arg::Q];
const K_Q_QD: &[Arg] = &[Arg::Constants, Arg::Q, Arg::Qd];
const K_Q_QD_TAU: &[Arg] = &[Arg::Constants, Arg::Q, Arg::Qd, Arg::Tau];
const K_Q_QD_QDD: &[Arg] = &[Arg::Constants, Arg::Q, Arg::Qd, Arg::Qdd];

/// Every generated function, in the order they are emitted (`friction`, which reads the
/// constants alone, is written by the emitter beside `Constants`).
pub const FUNCTIONS: [Function; 17] = [
    Function {
        name: "mass_matrix",
        doc: "The joint-space inertia matrix A(q) (kinetic energy matrix, paper eq. 18), rotor inertia included.",
        args: K_Q,
        value: matrix("mass_matrix", Dim::Dof, Dim::Dof),
        backends: EITHER,
    },
    Function {
        name: "coriolis_matrix",
        doc: "The Coriolis matrix B(q), DOF x PAIRS, columns in the order (1,2), (1,3), ..., (DOF-1,DOF) of eq. (16).",
        args: K_Q,
        value: matrix("coriolis_matrix", Dim::Dof, Dim::Pairs),
        backends: EITHER,
    },
    Function {
        name: "centrifugal_matrix",
        doc: "The centrifugal matrix C(q), DOF x DOF (eq. 17).",
        args: K_Q,
        value: matrix("centrifugal_matrix", Dim::Dof, Dim::Dof),
        backends: EITHER,
    },
    Function {
        name: "gravity",
        doc: "The gravity torques g(q): what the motors supply to hold the arm still.",
        args: K_Q,
        value: vector("gravity", Dim::Dof),
        backends: EITHER,
    },
    Function {
        name: "bias",
        doc: "The Coriolis and centrifugal torques b(q, qd) = B [qd qd] + C [qd^2], by a customized recursive Newton-Euler pass.",
        args: K_Q_QD,
        value: vector("bias", Dim::Dof),
        backends: FUSED,
    },
    Function {
        name: "nonlinear_effects",
        doc: "b(q, qd) + g(q) in one call (Pinocchio's nonlinear effects): the torques that hold the arm at zero acceleration, \
              by one Newton-Euler pass with gravity as the base's acceleration or as the bias and gravity recursions summed, \
              whichever takes fewer operations for the robot.",
        args: K_Q_QD,
        value: vector("nonlinear_effects", Dim::Dof),
        backends: FUSED,
    },
    Function {
        name: "dynamics",
        doc: "A(q), b(q, qd) and g(q) together, sharing trigonometric terms and subexpressions: the per-cycle call.",
        args: K_Q_QD,
        value: Shape::Struct(&DYNAMICS),
        backends: FUSED,
    },
    Function {
        name: "forward_dynamics",
        doc: "The joint accelerations qdd = A^-1 (tau - b - g) under torques tau, by an LDL^T factorization of A (no square roots, \
              one reciprocal per pivot) or by the articulated-body algorithm executed on the expression graph, whichever takes \
              fewer operations for the robot (the report's `forward_dynamics_methods` gives both counts).",
        args: K_Q_QD_TAU,
        value: vector("qdd", Dim::Dof),
        backends: FUSED,
    },
    Function {
        name: "mass_matrix_inverse",
        doc: "The inverse inertia matrix A(q)^-1, by an LDL^T factorization of A and Takahashi's recurrence (no square roots, \
              one reciprocal per pivot).",
        args: K_Q,
        value: matrix("mass_matrix_inverse", Dim::Dof, Dim::Dof),
        backends: FUSED,
    },
    Function {
        name: "rnea_derivatives",
        doc: "The derivatives d tau / d q and d tau / d qd of the inverse dynamics tau = A(q) qdd + b(q, qd) + g(q), by differentiation on \
              the expression graph: forward or reverse mode, of the CRBA torques or of one Newton-Euler recursion, whichever \
              is shortest for the robot (d tau / d qdd is A).",
        args: K_Q_QD_QDD,
        value: Shape::Struct(&RNEA_DERIVATIVES),
        backends: FUSED,
    },
    Function {
        name: "forward_dynamics_derivatives",
        doc: "The derivatives d qdd / d q, d qdd / d qd and d qdd / d tau (= A^-1) of the forward dynamics, by \
              differentiation on the expression graph: of the LDL^T solve (forward or reverse mode), or as -A^-1 times the \
              inverse dynamics' partials at qdd, whichever is shortest for the robot.",
        args: K_Q_QD_TAU,
        value: Shape::Struct(&FORWARD_DYNAMICS_DERIVATIVES),
        backends: FUSED,
    },
    Function {
        name: "regressor",
        doc: "The regressor of the base parameters: `tau = Y(q, qd, qdd) beta` with `beta` = [`Constants::base`], friction \
              included (the last `2 DOF` columns: `qd_j`, `sign(qd_j)`). [`BASE_NAMES`] and [`BASE_FORMULAS`] say what \
              each column's parameter is. By reverse-mode differentiation of one Newton-Euler recursion with respect to the \
              standard parameters on the expression graph.",
        args: &[Arg::Q, Arg::Qd, Arg::Qdd],
        value: matrix("regressor", Dim::Dof, Dim::Base),
        backends: FUSED,
    },
    Function {
        name: "pose",
        doc: "The end-effector pose (tool included) in the base frame.",
        args: &[Arg::Q],
        value: Shape::Struct(&POSE),
        backends: FUSED,
    },
    Function {
        name: "jacobian",
        doc: "The 6 x DOF geometric Jacobian of the end effector: rows (v; w) in base axes.",
        args: &[Arg::Q],
        value: matrix("jacobian", Dim::Fixed(6), Dim::Dof),
        backends: FUSED,
    },
    Function {
        name: "jdot_qdot",
        doc: "`Jdot qd`: the end effector's classical (linear; angular) acceleration when `qdd = 0`.",
        args: &[Arg::Q, Arg::Qd],
        value: vector("jdot_qdot", Dim::Fixed(6)),
        backends: FUSED,
    },
    Function {
        name: "kinematics",
        doc: "The end-effector pose (tool included), the 6 x DOF geometric Jacobian (linear rows, then angular, base axes) and Jdot qd.",
        args: &[Arg::Q, Arg::Qd],
        value: Shape::Struct(&KINEMATICS),
        backends: FUSED,
    },
    Function {
        name: "all",
        doc: "A, b, g, the pose, J and Jdot qd in one call, every trigonometric term and shared subexpression computed once: \
              the per-cycle call of an operational-space controller.",
        args: K_Q_QD,
        value: Shape::Struct(&ALL),
        backends: FUSED,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_count_their_outputs() {
        let sizes = Sizes { dof: 6, base: 40 };
        assert_eq!(Shape::Struct(&ALL).len(sizes), 36 + 6 + 6 + 3 + 9 + 36 + 6);
        assert_eq!(Dim::Pairs.value(sizes), 15);
        assert_eq!(matrix("regressor", Dim::Dof, Dim::Base).len(sizes), 240);
        assert_eq!(Shape::Struct(&KINEMATICS).quantities(), ["position", "rotation", "jacobian", "jdot_qdot"]);
    }

    #[test]
    fn names_are_unique() {
        let mut names: Vec<&str> = FUNCTIONS.iter().map(|f| f.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), FUNCTIONS.len());
    }
}
