//! From a validated robot to the generated module's source and its report.

// Index loops over (symmetric) matrices read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

use crate::constants::{Combined, Term, form_formula, parameter_name};
use crate::derive::{self, Derived};
use crate::emit::{self, Naming, body, f64_tokens, horner, index, nested};
use crate::ir::{Graph, Id, Input, OpCount};
use crate::model::{JointKind, Robot};
use crate::symexec::{self, LinkParameter, parameter_value};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use serde::Serialize;
use std::time::Instant;

/// What the generator reports about one robot (written as JSON next to the code).
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub robot: String,
    pub dof: usize,
    /// Wall time of the symbolic derivation and of the whole generation, seconds.
    pub derivation_seconds: f64,
    pub generation_seconds: f64,
    pub functions: Vec<FunctionReport>,
    /// Trigonometric-monomial terms of the AKB forms (after combining, zeros removed).
    pub terms: TermCounts,
    pub constants: Vec<ConstantReport>,
    /// Terms that vanished because their combined constant is exactly zero for this table.
    pub vanished_terms: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct FunctionReport {
    pub name: String,
    pub operations: usize,
    #[serde(flatten)]
    pub counts: OpCount,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct TermCounts {
    pub mass_matrix: usize,
    pub coriolis: usize,
    pub centrifugal: usize,
    pub gravity: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct ConstantReport {
    pub name: String,
    pub formula: String,
    pub value: f64,
}

/// Generated source and report.
#[derive(Clone, Debug)]
pub struct Generated {
    pub code: String,
    pub report: Report,
}

impl Report {
    pub fn function(&self, name: &str) -> Option<&FunctionReport> {
        self.functions.iter().find(|f| f.name == name)
    }
}

/// Upper-triangle-shared terms of every AKB element.
struct Akb {
    a: Vec<Vec<Vec<Term>>>,
    b: Vec<Vec<Vec<Term>>>,
    c: Vec<Vec<Vec<Term>>>,
    g: Vec<Vec<Term>>,
    combined: Combined,
}

fn combine(d: &Derived) -> Akb {
    let mut combined = Combined::default();
    let n = d.kinds.len();
    let mut a = vec![vec![Vec::new(); n]; n];
    for j in 0..n {
        for k in j..n {
            a[j][k] = combined.element(&d.mass_matrix[j][k], &d.parameters);
            a[k][j] = a[j][k].clone();
        }
    }
    let g = d.gravity.iter().map(|e| combined.element(e, &d.parameters)).collect();
    let mut rows = |m: &Vec<Vec<derive::trig::TrigSum>>| -> Vec<Vec<Vec<Term>>> {
        m.iter().map(|row| row.iter().map(|e| combined.element(e, &d.parameters)).collect()).collect()
    };
    let b = rows(&d.coriolis);
    let c = rows(&d.centrifugal);
    Akb { a, b, c, g, combined }
}

/// One generated function: its graph, outputs, and how the outputs are returned.
struct Function {
    name: &'static str,
    doc: String,
    args: TokenStream,
    ret: TokenStream,
    graph: Graph,
    outputs: Vec<Id>,
    build: Shape,
    /// Built by symbolic execution of the recursive algorithms (joint angles, not angle sums).
    fused: bool,
}

/// Arranges a function's outputs into its return value's token shape (a matrix, a vector, ...).
type Shape = Box<dyn Fn(&[TokenStream]) -> TokenStream>;

fn matrix_shape(rows: usize, cols: usize) -> Shape {
    Box::new(move |outs: &[TokenStream]| {
        let r: Vec<Vec<TokenStream>> = (0..rows).map(|i| outs[i * cols..(i + 1) * cols].to_vec()).collect();
        nested(&r)
    })
}

fn vector_shape() -> Shape {
    Box::new(|outs: &[TokenStream]| quote!([#(#outs),*]))
}

/// Generates the module for `robot`; `source` names the table in the header.
///
/// Angle sums (`s23 = sin(q2 + q3)` for parallel axes) shorten arms whose dynamics depend on
/// absolute angles (gravity, the JS-10's shoulder and elbow) but lengthen others (a SCARA's,
/// which depend on the relative angle). The derivation takes milliseconds, so both bases are
/// derived and the one with fewer operations for A, B, C and g is kept.
///
/// Runs on the Symbolica thread (see [`derive::worker`]), so it may be called from any thread.
/// The robot is validated first (a robot built in code may hold anything).
pub fn generate(robot: &Robot, source: &str) -> Result<Generated, GenerateError> {
    robot.validate().map_err(GenerateError::Invalid)?;
    let (robot, source) = (robot.clone(), source.to_string());
    derive::worker::on_symbolica_thread(move || generate_here(&robot, &source), &derive::worker::say_waiting)
        .map_err(GenerateError::Worker)?
        .map_err(GenerateError::Emit)
}

/// Why no code was generated.
#[derive(Debug)]
pub enum GenerateError {
    /// The robot breaks a table rule (only for robots built in code: tables are validated when read).
    Invalid(crate::model::ValidationErrors),
    /// The emitted tokens did not parse as Rust: a generator bug.
    Emit(syn::Error),
    /// The Symbolica worker could not run the job (lock file, thread).
    Worker(derive::worker::WorkerError),
}

impl std::fmt::Display for GenerateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GenerateError::Invalid(e) => write!(f, "invalid robot:\n{e}"),
            GenerateError::Emit(e) => write!(f, "internal error: the emitted code is not valid Rust: {e}"),
            GenerateError::Worker(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for GenerateError {}

fn generate_here(robot: &Robot, source: &str) -> Result<Generated, syn::Error> {
    let start = Instant::now();
    let with_sums = derive::angle_sums(robot);
    let plain = derive::joint_angles(robot);
    let ops = |g: &Generated| g.report.function(AKB_TOTAL).map_or(usize::MAX, |f| f.operations);
    let mut best = generate_with(robot, source, plain.clone(), start)?;
    if with_sums != plain {
        let candidate = generate_with(robot, source, with_sums, start)?;
        // Ties keep the angle sums, as before: fewer distinct trigonometric inputs.
        if ops(&candidate) <= ops(&best) {
            best = candidate;
        }
    }
    best.report.generation_seconds = start.elapsed().as_secs_f64();
    Ok(best)
}

/// The report's name for A, B, C and g evaluated together, shared subexpressions counted once.
pub const AKB_TOTAL: &str = "mass_matrix+coriolis_matrix+centrifugal_matrix+gravity";

fn generate_with(robot: &Robot, source: &str, angles: Vec<Vec<usize>>, start: Instant) -> Result<Generated, syn::Error> {
    let t0 = Instant::now();
    let derived = derive::derive_here(robot, angles);
    let derivation_seconds = t0.elapsed().as_secs_f64();
    let n = robot.dof();
    let pairs = n * (n - 1) / 2;
    let akb = combine(&derived);
    let nk = akb.combined.constants.len();
    let prismatic: Vec<bool> = robot.joints.iter().map(|j| j.kind == JointKind::Prismatic).collect();
    let var = |v: usize| emit::monomial_variable(v, &prismatic);
    // Scaled variants `|scale| * K` of the constants, discovered while the AKB graphs are built:
    // slots nk.. of the Constants struct.
    let mut variants = Vec::<(usize, f64)>::new();
    let mut coefficient = |t: &Term| -> (Input, bool) {
        let (scale, negative) = (t.scale.abs(), t.scale < 0.0);
        if scale == 1.0 {
            return (Input::Constant(t.constant), negative);
        }
        let idx = match variants.iter().position(|&(c, s)| c == t.constant && s == scale) {
            Some(i) => i,
            None => {
                variants.push((t.constant, scale));
                variants.len() - 1
            }
        };
        (Input::Constant(nk + idx), negative)
    };

    let mut akb_matrix = |m: &Vec<Vec<Vec<Term>>>, cols: usize| {
        let mut g = Graph::new();
        let mut outs = Vec::new();
        for row in m {
            for e in row.iter().take(cols) {
                outs.push(horner(&mut g, e, &mut coefficient, &var));
            }
        }
        (g, outs)
    };

    let q_arg = quote!(k: &Constants, q: &[f64; DOF]);
    let qqd_arg = quote!(k: &Constants, q: &[f64; DOF], qd: &[f64; DOF]);
    let mut functions = Vec::new();
    let matrices = [
        (
            "mass_matrix",
            "The joint-space inertia matrix A(q) (kinetic energy matrix, paper eq. 18), rotor inertia included.",
            &akb.a,
            n,
            quote!([[f64; DOF]; DOF]),
        ),
        (
            "coriolis_matrix",
            "The Coriolis matrix B(q), DOF x PAIRS, columns in the order (1,2), (1,3), ..., (DOF-1,DOF) of eq. (16).",
            &akb.b,
            pairs,
            quote!([[f64; PAIRS]; DOF]),
        ),
        ("centrifugal_matrix", "The centrifugal matrix C(q), DOF x DOF (eq. 17).", &akb.c, n, quote!([[f64; DOF]; DOF])),
    ];
    for (name, doc, m, cols, ret) in matrices {
        let (graph, outputs) = akb_matrix(m, cols);
        let build = matrix_shape(n, cols);
        functions.push(Function { name, doc: doc.into(), args: q_arg.clone(), ret, graph, outputs, build, fused: false });
    }
    let mut g = Graph::new();
    let outs: Vec<Id> = akb.g.iter().map(|e| horner(&mut g, e, &mut coefficient, &var)).collect();
    functions.push(Function {
        name: "gravity",
        doc: "The gravity torques g(q): what the motors supply to hold the arm still.".into(),
        args: q_arg.clone(),
        ret: quote!([f64; DOF]),
        graph: g,
        outputs: outs,
        build: vector_shape(),
        fused: false,
    });

    // A, B, C and g in one graph, for the operation count with sharing across them.
    let mut all = Graph::new();
    let mut all_outs = Vec::new();
    for m in [&akb.a, &akb.b, &akb.c] {
        for e in m.iter().flatten() {
            all_outs.push(horner(&mut all, e, &mut coefficient, &var));
        }
    }
    for e in &akb.g {
        all_outs.push(horner(&mut all, e, &mut coefficient, &var));
    }
    let akb_total = all.count(&all_outs);
    let nv = variants.len();
    // Standard parameters that are non-zero in the table are run-time inputs of the fused path,
    // after the constants and their variants.
    let per = LinkParameter::ALL.len();
    let standard: Vec<(usize, f64)> =
        (0..n * per).map(|k| (k, parameter_value(robot, k / per, LinkParameter::ALL[k % per]))).filter(|&(_, v)| v != 0.0).collect();
    let std_slot = |k: usize| standard.iter().position(|&(s, _)| s == k).map(|p| nk + nv + p);

    // The fused path: the recursive algorithms executed symbolically.
    let fused = |g: &mut Graph| {
        // Parameter nodes first: exact zeros of the table become literals that propagate.
        let ids: Vec<Id> = (0..n * per)
            .map(|k| match std_slot(k) {
                Some(slot) => g.input(Input::Constant(slot)),
                None => g.zero(),
            })
            .collect();
        symexec::dynamics(robot, g, &mut |link, p| ids[link * per + p as usize])
    };
    let mut g = Graph::new();
    let d = fused(&mut g);
    functions.push(Function {
        name: "bias",
        doc: "The Coriolis and centrifugal torques b(q, qd) = B [qd qd] + C [qd^2], by a customized recursive Newton-Euler pass.".into(),
        args: qqd_arg.clone(),
        ret: quote!([f64; DOF]),
        graph: g,
        outputs: d.bias.clone(),
        build: vector_shape(),
        fused: true,
    });
    // Dynamics: outputs in the order A (n x n, row-major), b (n), g (n).
    let dynamics_outputs = |d: &symexec::Dynamics| -> Vec<Id> {
        let mut outs: Vec<Id> = d.mass_matrix.iter().flatten().copied().collect();
        outs.extend(&d.bias);
        outs.extend(&d.gravity);
        outs
    };
    let nn = n * n;
    let ndyn = nn + 2 * n;
    let dynamics_value = move |o: &[TokenStream]| {
        let a = matrix_shape(n, n)(&o[..nn]);
        let b = &o[nn..nn + n];
        let gr = &o[nn + n..ndyn];
        quote!(Dynamics { mass_matrix: #a, bias: [#(#b),*], gravity: [#(#gr),*] })
    };
    let mut g = Graph::new();
    let d = fused(&mut g);
    functions.push(Function {
        name: "dynamics",
        doc: "A(q), b(q, qd) and g(q) together, sharing trigonometric terms and subexpressions: the per-cycle call.".into(),
        args: qqd_arg.clone(),
        ret: quote!(Dynamics),
        graph: g,
        outputs: dynamics_outputs(&d),
        build: Box::new(dynamics_value),
        fused: true,
    });

    // Kinematics: outputs in the order position (3), rotation (9, row-major), J (6 x n,
    // row-major), Jdot qd (6).
    let kinematic_outputs = |kin: &symexec::Kinematics| -> Vec<Id> {
        let mut outs: Vec<Id> = kin.position.to_vec();
        outs.extend(kin.rotation.iter().flatten());
        outs.extend((0..6).flat_map(|r| kin.jacobian.iter().map(move |col| col[r])));
        outs.extend(kin.jdot_qdot);
        outs
    };
    let nkin = 12 + 6 * n + 6;
    let kinematics_value = move |o: &[TokenStream]| {
        let p = &o[..3];
        let r = matrix_shape(3, 3)(&o[3..12]);
        let j = matrix_shape(6, n)(&o[12..12 + 6 * n]);
        let jd = &o[12 + 6 * n..];
        quote!(Kinematics { position: [#(#p),*], rotation: #r, jacobian: #j, jdot_qdot: [#(#jd),*] })
    };
    let mut g = Graph::new();
    let kin = symexec::kinematics(robot, &mut g);
    let outs = kinematic_outputs(&kin);
    let q_only = quote!(q: &[f64; DOF]);
    functions.push(Function {
        name: "pose",
        doc: "The end-effector pose (tool included) in the base frame.".into(),
        args: q_only.clone(),
        ret: quote!(Pose),
        graph: g.clone(),
        outputs: outs[..12].to_vec(),
        build: Box::new(|o: &[TokenStream]| {
            let p = &o[..3];
            let r = matrix_shape(3, 3)(&o[3..12]);
            quote!(Pose { position: [#(#p),*], rotation: #r })
        }),
        fused: true,
    });
    functions.push(Function {
        name: "jacobian",
        doc: "The 6 x DOF geometric Jacobian of the end effector: rows (v; w) in base axes.".into(),
        args: q_only,
        ret: quote!([[f64; DOF]; 6]),
        graph: g.clone(),
        outputs: outs[12..12 + 6 * n].to_vec(),
        build: matrix_shape(6, n),
        fused: true,
    });
    functions.push(Function {
        name: "jdot_qdot",
        doc: "`Jdot qd`: the end effector's classical (linear; angular) acceleration when `qdd = 0`.".into(),
        args: quote!(q: &[f64; DOF], qd: &[f64; DOF]),
        ret: quote!([f64; 6]),
        graph: g.clone(),
        outputs: outs[12 + 6 * n..].to_vec(),
        build: vector_shape(),
        fused: true,
    });
    functions.push(Function {
        name: "kinematics",
        doc: "The end-effector pose (tool included), the 6 x DOF geometric Jacobian (linear rows, then angular, base axes) and Jdot qd."
            .into(),
        args: quote!(q: &[f64; DOF], qd: &[f64; DOF]),
        ret: quote!(Kinematics),
        graph: g,
        outputs: outs,
        build: Box::new(kinematics_value),
        fused: true,
    });
    // Everything a 1 kHz+ operational-space controller needs per cycle, in one graph.
    let mut g = Graph::new();
    let d = fused(&mut g);
    let kin = symexec::kinematics(robot, &mut g);
    let mut outs = dynamics_outputs(&d);
    outs.extend(kinematic_outputs(&kin));
    functions.push(Function {
        name: "all",
        doc: "A, b, g, the pose, J and Jdot qd in one call, every trigonometric term and shared subexpression computed once: the per-cycle call of an operational-space controller.".into(),
        args: qqd_arg.clone(),
        ret: quote!(All),
        graph: g,
        outputs: outs,
        build: Box::new(move |o: &[TokenStream]| {
            let d = dynamics_value(&o[..ndyn]);
            let k = kinematics_value(&o[ndyn..ndyn + nkin]);
            quote!(All { dynamics: #d, kinematics: #k })
        }),
        fused: true,
    });

    // Names of the Constants fields, by input slot.
    let mut field_names: Vec<proc_macro2::Ident> = (0..nk).map(|k| format_ident!("k{}", k)).collect();
    field_names.extend(variant_names(&variants));
    field_names.extend(standard.iter().map(|&(s, _)| format_ident!("{}", parameter_name(s))));
    let naming_fields = field_names.clone();
    let constant_expr = move |slot: usize| {
        let f = &naming_fields[slot];
        quote!(k.#f)
    };
    let single: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    let akb_naming = Naming { constant: &constant_expr, angles: &derived.angles };
    let fused_naming = Naming { constant: &constant_expr, angles: &single };

    let mut fn_tokens = TokenStream::new();
    let mut reports = Vec::new();
    for f in &functions {
        // The AKB forms use angle sums; the recursive (fused) forms use the joint angles.
        let naming = if f.fused { &fused_naming } else { &akb_naming };
        let (stmts, outs) = body(&f.graph, &f.outputs, naming);
        let ret_expr = (f.build)(&outs);
        let counts = f.graph.count(&f.outputs);
        let doc = format!(
            " {}\n\n Generated: {} multiplications, {} additions, {} trigonometric evaluations.",
            f.doc, counts.multiplications, counts.additions, counts.trig
        );
        let (name, args, ret) = (format_ident!("{}", f.name), &f.args, &f.ret);
        fn_tokens.extend(quote! {
            #[doc = #doc]
            #[allow(unused_variables, clippy::all)]
            #[inline]
            pub fn #name(#args) -> #ret {
                #stmts
                #ret_expr
            }
        });
        reports.push(FunctionReport { name: f.name.to_string(), operations: counts.arithmetic(), counts });
    }

    reports.push(FunctionReport { name: AKB_TOTAL.to_string(), operations: akb_total.arithmetic(), counts: akb_total });
    let constants_tokens = constants_items(robot, &akb.combined, &variants, &standard, &field_names);
    let (dof, pairs) = (proc_macro2::Literal::usize_unsuffixed(n), proc_macro2::Literal::usize_unsuffixed(pairs));
    let header = format!(" Generated by `codegen` from `{source}` ({}): do not edit; edit the table and rebuild.", robot.name);
    let tokens = quote! {
        #[doc = #header]
        pub const ROBOT: &str = #source;
        /// Number of joints.
        pub const DOF: usize = #dof;
        /// Number of joint pairs j < k: the columns of the Coriolis matrix B.
        pub const PAIRS: usize = #pairs;

        /// A(q), b(q, qd) and g(q) of one call to [`dynamics`].
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Dynamics {
            pub mass_matrix: [[f64; DOF]; DOF],
            pub bias: [f64; DOF],
            pub gravity: [f64; DOF],
        }

        /// The end-effector pose of one call to [`pose`].
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Pose {
            /// Position of the end effector in the base frame, m.
            pub position: [f64; 3],
            /// Orientation of the end effector in the base frame (columns: its axes).
            pub rotation: [[f64; 3]; 3],
        }

        /// Everything [`all`] computes.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct All {
            pub dynamics: Dynamics,
            pub kinematics: Kinematics,
        }

        /// End-effector kinematics of one call to [`kinematics`].
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Kinematics {
            /// Position of the end effector in the base frame, m.
            pub position: [f64; 3],
            /// Orientation of the end effector in the base frame (columns: its axes).
            pub rotation: [[f64; 3]; 3],
            /// Geometric Jacobian: rows (v; w) in base axes, one column per joint.
            pub jacobian: [[f64; DOF]; 6],
            /// `Jdot qd`: the end effector's (linear; angular) acceleration when `qdd = 0`.
            pub jdot_qdot: [f64; 6],
        }

        #constants_tokens
        #fn_tokens
    };
    let code = emit::format(tokens)?;
    let report = Report {
        robot: robot.name.clone(),
        dof: n,
        derivation_seconds,
        generation_seconds: start.elapsed().as_secs_f64(),
        functions: reports,
        terms: TermCounts {
            mass_matrix: count_terms(&akb.a, true),
            coriolis: count_terms(&akb.b, false),
            centrifugal: count_terms(&akb.c, false),
            gravity: akb.g.iter().map(Vec::len).sum(),
        },
        constants: (0..nk)
            .map(|k| ConstantReport {
                name: akb.combined.constants[k].name.clone(),
                formula: akb.combined.formula(k),
                value: akb.combined.constants[k].value,
            })
            .collect(),
        vanished_terms: akb.combined.vanished,
    };
    Ok(Generated { code, report })
}

/// `k<base>_<j>` for the j-th scaled variant of constant `base`.
fn variant_names(variants: &[(usize, f64)]) -> Vec<proc_macro2::Ident> {
    let mut seen = std::collections::HashMap::<usize, usize>::new();
    variants
        .iter()
        .map(|&(base, _)| {
            let j = seen.entry(base).or_insert(0);
            *j += 1;
            format_ident!("k{}_{}", base, *j)
        })
        .collect()
}

fn count_terms(m: &[Vec<Vec<Term>>], symmetric: bool) -> usize {
    m.iter().enumerate().flat_map(|(i, row)| row.iter().enumerate().filter(move |(j, _)| !symmetric || *j >= i).map(|(_, e)| e.len())).sum()
}

/// The terms `c * s[p]` of a linear form over the standard parameters `s`, with unit
/// coefficients written as `s[p]` and `-s[p]`.
fn form_terms(form: &crate::derive::trig::LinearForm) -> Vec<TokenStream> {
    form.0
        .iter()
        .map(|(&p, c)| {
            let (c, p) = (c.to_f64(), index(p));
            match c {
                1.0 => quote!(s[#p]),
                -1.0 => quote!(-s[#p]),
                _ => {
                    let c = f64_tokens(c);
                    quote!(#c * s[#p])
                }
            }
        })
        .collect()
}

/// The `LinkParameters`, `Parameters` and `Constants` items.
fn constants_items(
    robot: &Robot,
    combined: &Combined,
    variants: &[(usize, f64)],
    standard: &[(usize, f64)],
    fields: &[proc_macro2::Ident],
) -> TokenStream {
    let n = robot.dof();
    let per = LinkParameter::ALL.len();
    let nstd = index(n * per);
    let link_tables = robot.links.iter().zip(&robot.joints).map(|(l, j)| {
        let mass = f64_tokens(l.mass);
        let com = l.com.iter().map(|&v| f64_tokens(v));
        let i = &l.inertia;
        let inertia = [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]].map(f64_tokens);
        let jm = f64_tokens(j.rotor_inertia.unwrap_or(0.0));
        let gr = f64_tokens(j.gear_ratio.unwrap_or(1.0));
        quote!(LinkParameters { mass: #mass, com: [#(#com),*], inertia: [#(#inertia),*], rotor_inertia: #jm, gear_ratio: #gr })
    });
    // Standard parameters of link i, unrolled so every index is a constant.
    let standard_stmts = (0..n).map(|i| {
        let [m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz, ia] = std::array::from_fn(|p| index(i * per + p));
        let i = index(i);
        quote! {
            let l = &self.links[#i];
            let (m, [cx, cy, cz], [xx, yy, zz, xy, xz, yz]) = (l.mass, l.com, l.inertia);
            s[#m] = m;
            s[#hx] = m * cx;
            s[#hy] = m * cy;
            s[#hz] = m * cz;
            s[#ixx] = xx + m * (cy * cy + cz * cz);
            s[#iyy] = yy + m * (cx * cx + cz * cz);
            s[#izz] = zz + m * (cx * cx + cy * cy);
            s[#ixy] = xy - m * cx * cy;
            s[#ixz] = xz - m * cx * cz;
            s[#iyz] = yz - m * cy * cz;
            s[#ia] = l.gear_ratio * l.gear_ratio * l.rotor_inertia;
        }
    });
    let nk = combined.constants.len();
    let mut docs = Vec::new();
    let mut values = Vec::new();
    let mut formulas = Vec::new();
    for k in 0..nk {
        docs.push(format!(" `{}`", combined.formula(k)));
        values.push(f64_tokens(combined.constants[k].value));
        let terms = form_terms(&combined.constants[k].form);
        formulas.push(quote!(#(#terms)+*));
    }
    for &(base, scale) in variants {
        docs.push(format!(" `{scale} * k{base}`: a scaled use of k{base}, folded so it costs no multiplication."));
        values.push(f64_tokens(scale * combined.constants[base].value));
        let (f, scale) = (&fields[base], f64_tokens(scale));
        formulas.push(quote!(#scale * #f));
    }
    for &(p, v) in standard {
        docs.push(format!(" Standard parameter `{}` (fused path).", parameter_name(p)));
        values.push(f64_tokens(v));
        let p = index(p);
        formulas.push(quote!(s[#p]));
    }
    // Structure checks: the combinations that vanished for the table, and the zero parameters
    // the fused functions treat as structural zeros.
    let mut checks = Vec::new();
    for form in &combined.vanished_forms {
        let formula = form_formula(form);
        let terms = form_terms(form);
        checks.push(quote!(structure_holds(&[#(#terms),*], #formula)?;));
    }
    for p in (0..n * per).filter(|p| !standard.iter().any(|&(s, _)| s == *p)) {
        let (name, p) = (parameter_name(p), index(p));
        checks.push(quote!(structure_holds(&[s[#p]], #name)?;));
    }
    quote! {
        /// A parameter change that the generated code cannot follow: it makes non-zero a
        /// combination of standard parameters that is exactly zero for the table (a structural
        /// zero, removed at generation time). Regenerate from the edited table instead.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct StructureChange {
            /// The combination, e.g. `ixx7 - iyy7` (a link that was symmetric) or `hx3`.
            pub combination: &'static str,
        }

        /// Whether `sum(terms)` is still zero, relative to the terms' sizes.
        fn structure_holds(terms: &[f64], combination: &'static str) -> Result<(), StructureChange> {
            let (mut sum, mut size) = (0.0, 0.0);
            for t in terms {
                sum += t;
                size += if *t < 0.0 { -t } else { *t };
            }
            let negligible = if sum < 0.0 { -sum } else { sum } <= 1e-9 * size;
            if negligible && !sum.is_nan() { Ok(()) } else { Err(StructureChange { combination }) }
        }

        /// Inertial parameters of one link, as a table gives them.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct LinkParameters {
            /// kg
            pub mass: f64,
            /// Centre of mass in the link's frame, m.
            pub com: [f64; 3],
            /// Inertia about the centre of mass (xx, yy, zz, xy, xz, yz), kg m^2.
            pub inertia: [f64; 6],
            /// Rotor inertia Jm, kg m^2 (0 when the table gives none).
            pub rotor_inertia: f64,
            /// Gear ratio G (1 when the table gives none).
            pub gear_ratio: f64,
        }

        /// The inertial parameters of every link.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Parameters {
            pub links: [LinkParameters; DOF],
        }

        impl Parameters {
            /// The values of the table this module was generated from.
            pub const TABLE: Parameters = Parameters { links: [#(#link_tables),*] };

            /// The standard (linear) parameters per link: m, m c, the inertia about the link
            /// frame's origin (xx, yy, zz, xy, xz, yz), and G^2 Jm.
            pub fn standard(&self) -> [f64; #nstd] {
                let mut s = [0.0; #nstd];
                #(#standard_stmts)*
                s
            }
        }

        /// The combined inertia constants (Armstrong, Khatib & Burdick 1986) and the standard
        /// parameters the fused functions use. Constants that are exactly zero for the table
        /// were removed at generation time, with the terms they multiplied.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Constants {
            #(#[doc = #docs] pub #fields: f64,)*
        }

        impl Constants {
            /// The values for the table this module was generated from.
            pub const TABLE: Constants = Constants { #(#fields: #values),* };

            /// Recomputes every constant from inertial parameters (identification updates,
            /// model-mismatch studies) without regenerating. Combinations that were exactly
            /// zero in the table (zero parameters, a symmetric link's `ixx - iyy`) stay zero:
            /// [`Constants::try_from_parameters`] reports a change that breaks one.
            pub fn from_parameters(p: &Parameters) -> Constants {
                let s = p.standard();
                #(let #fields = #formulas;)*
                Constants { #(#fields),* }
            }

            /// [`Constants::from_parameters`], after checking that the parameters keep the
            /// table's structural zeros; otherwise the combination that became non-zero.
            pub fn try_from_parameters(p: &Parameters) -> Result<Constants, StructureChange> {
                let s = p.standard();
                #(#checks)*
                Ok(Self::from_parameters(p))
            }
        }
    }
}
