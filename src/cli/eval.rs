//! `js10 eval`: the dynamics and kinematics at one state, as JSON, and the joints' friction
//! torques `friction` (`fv qd + fc sign(qd)`, exact sign); A^-1, with `--tau` the
//! forward dynamics, with `--qdd` the inverse-dynamics derivatives; for generated code also the
//! operational-space dynamics of the full 6-D task.

use clap::Args;
use codegen::model::{LoadOptions, Purpose, Robot};
use codegen::numeric::{ForwardDynamicsError, Model, Vector};
use controller::{CycleState, Regularization, TaskDynamics, TaskRows};
use nalgebra::{Dim, Matrix, RawStorage};
use serde_json::{Value, json};
use std::path::PathBuf;

#[derive(Args)]
#[command(group = clap::ArgGroup::new("source").required(true).args(["table", "robot"]))]
pub struct EvalArgs {
    /// Evaluate the numeric reference on this table.
    #[arg(long)]
    table: Option<PathBuf>,
    /// Evaluate the generated code of this robot: `js10` or a fleet table's name (e.g. `puma560-akb`).
    /// Also prints the 6-D task's Lambda, mu and p (null unless regular) and their `status`.
    #[arg(long)]
    robot: Option<String>,
    /// Joint positions, comma-separated (rad; m for prismatic joints).
    #[arg(long, allow_hyphen_values = true)]
    q: String,
    /// Joint velocities, comma-separated (rad/s; m/s for prismatic joints).
    #[arg(long, allow_hyphen_values = true)]
    qd: String,
    /// Joint torques, comma-separated (N m; N for prismatic joints): adds `qdd`, the forward
    /// dynamics A^-1 (tau - b - g), and its derivatives `dqdd_dq` and `dqdd_dqd`.
    #[arg(long, allow_hyphen_values = true)]
    tau: Option<String>,
    /// Joint accelerations, comma-separated (rad/s^2; m/s^2 for prismatic joints): adds
    /// `dtau_dq` and `dtau_dqd`, the derivatives of the inverse dynamics at (q, qd, qdd).
    #[arg(long, allow_hyphen_values = true)]
    qdd: Option<String>,
    /// Print one JSON object (row-major nested arrays) instead of the readable text.
    #[arg(long)]
    json: bool,
    /// Treat every warning of the table as an error (with --table).
    #[arg(long)]
    strict: bool,
}

/// Parses a comma-separated vector of `n` finite numbers.
pub fn parse_vector(name: &str, text: &str, n: usize) -> Result<Vec<f64>, String> {
    let values: Vec<f64> = text
        .split(',')
        .enumerate()
        .map(|(i, s)| {
            let v: f64 = s.trim().parse().map_err(|_| format!("--{name}: element {} `{}` is not a number", i + 1, s.trim()))?;
            if v.is_finite() { Ok(v) } else { Err(format!("--{name}: element {} is not finite", i + 1)) }
        })
        .collect::<Result<_, _>>()?;
    if values.len() != n {
        return Err(format!("--{name}: the robot has {n} joints but {} values were given", values.len()));
    }
    Ok(values)
}

/// A matrix as row-major nested arrays.
pub fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Value {
    Value::from((0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>())
}

fn numeric<const N: usize>(robot: &Robot, q: &[f64], qd: &[f64], tau: Option<&[f64]>, qdd: Option<&[f64]>) -> Result<Value, String> {
    let model = Model::<N>::new(robot).map_err(|e| e.to_string())?;
    let q = Vector::<N>::from_column_slice(q);
    let qd = Vector::<N>::from_column_slice(qd);
    let ee = model.end_effector(&q);
    let b_mat = model.coriolis_matrix(&q);
    let b_rows: Vec<Vec<f64>> = (0..N).map(|i| b_mat.row(i).collect()).collect();
    let a = model.mass_matrix(&q);
    let not_positive_definite = || ForwardDynamicsError::NotPositiveDefinite { joint: None }.to_string();
    let a_inv = a.cholesky().ok_or_else(not_positive_definite)?.inverse();
    let mut value = json!({
        "A": rows(&a),
        "B": b_rows,
        "C": rows(&model.centrifugal_matrix(&q)),
        "g": model.gravity_torques(&q).as_slice(),
        "b": model.bias(&q, &qd).as_slice(),
        "nonlinear_effects": (model.bias(&q, &qd) + model.gravity_torques(&q)).as_slice(),
        "J": rows(&model.jacobian(&q)),
        "position": ee.translation.as_slice(),
        "rotation": rows(&ee.rotation),
        "jdot_qdot": model.jdot_qdot(&q, &qd).as_slice(),
        "Ainv": rows(&a_inv),
        "friction": model.friction(&qd).as_slice(),
    });
    if let Some(tau) = tau {
        let tau = Vector::<N>::from_column_slice(tau);
        let qdd = model.forward_dynamics(&q, &qd, &tau).map_err(|e| e.to_string())?;
        value["qdd"] = qdd.as_slice().into();
        let (dq, dqd, _) = model.forward_dynamics_derivatives(&q, &qd, &tau).map_err(|e| e.to_string())?;
        value["dqdd_dq"] = rows(&dq);
        value["dqdd_dqd"] = rows(&dqd);
    }
    if let Some(qdd) = qdd {
        let (dq, dqd) = model.rnea_derivatives(&q, &qd, &Vector::<N>::from_column_slice(qdd));
        value["dtau_dq"] = rows(&dq);
        value["dtau_dqd"] = rows(&dqd);
    }
    Ok(value)
}

/// Lambda, mu and p of the full 6-D task as JSON, `null` unless the task is regular, and the
/// conditioning (or the reason for `null`) as `status`.
struct OperationalSpace {
    lambda: Value,
    mu: Value,
    p: Value,
    status: String,
}

fn operational_space<const N: usize>(state: &CycleState<N>) -> OperationalSpace {
    match TaskDynamics::from_cycle(state, &TaskRows::FULL, &Regularization::DEFAULT) {
        // Damped values are a controller's fallback, not the model's Lambda: report only why.
        Ok(t) if t.conditioning.is_regular() => OperationalSpace {
            lambda: rows(&t.lambda),
            mu: t.mu.as_slice().into(),
            p: t.p.as_slice().into(),
            status: t.conditioning.to_string(),
        },
        Ok(t) => OperationalSpace {
            lambda: Value::Null,
            mu: Value::Null,
            p: Value::Null,
            status: format!("{} (the exact Lambda does not exist here: Lambda, mu and p omitted)", t.conditioning),
        },
        Err(e) => OperationalSpace { lambda: Value::Null, mu: Value::Null, p: Value::Null, status: format!("error: {e}") },
    }
}

/// The generated code's values, with the same keys as the numeric reference's, and the 6-D
/// task's operational-space dynamics (paper eqs. 9-11).
fn generated(name: &str, q: &str, qd: &str, tau: Option<&str>, qdd: Option<&str>) -> Result<Value, String> {
    js10::with_generated_robot!(name, m => {
        let to_array = |name: &str, text: &str| -> Result<[f64; m::DOF], String> {
            let v = parse_vector(name, text, m::DOF)?;
            Ok(std::array::from_fn(|i| v[i]))
        };
        let (q, qd) = (to_array("q", q)?, to_array("qd", qd)?);
        let k = m::Constants::TABLE;
        let all = m::all(&k, &q, &qd);
        let (d, x) = (&all.dynamics, &all.kinematics);
        let state = CycleState::from_arrays(&d.mass_matrix, &d.bias, &d.gravity, &x.position, &x.rotation, &x.jacobian, &x.jdot_qdot);
        let task = operational_space(&state);
        let mut value = json!({
            "A": m::mass_matrix(&k, &q),
            "B": m::coriolis_matrix(&k, &q),
            "C": m::centrifugal_matrix(&k, &q),
            "g": m::gravity(&k, &q),
            "b": m::bias(&k, &q, &qd),
            "nonlinear_effects": m::nonlinear_effects(&k, &q, &qd),
            "J": x.jacobian,
            "position": x.position,
            "rotation": x.rotation,
            "jdot_qdot": x.jdot_qdot,
            "Ainv": m::mass_matrix_inverse(&k, &q),
            "Lambda": task.lambda,
            "mu": task.mu,
            "p": task.p,
            "status": task.status,
            "friction": m::friction(&k, &qd),
        });
        if let Some(tau) = tau {
            let tau = to_array("tau", tau)?;
            value["qdd"] = json!(m::forward_dynamics(&k, &q, &qd, &tau));
            let d = m::forward_dynamics_derivatives(&k, &q, &qd, &tau);
            value["dqdd_dq"] = json!(d.dqdd_dq);
            value["dqdd_dqd"] = json!(d.dqdd_dqd);
        }
        if let Some(qdd) = qdd {
            let d = m::rnea_derivatives(&k, &q, &qd, &to_array("qdd", qdd)?);
            value["dtau_dq"] = json!(d.dtau_dq);
            value["dtau_dqd"] = json!(d.dtau_dqd);
        }
        Ok(value)
    }, _ => Err(format!("unknown robot `{name}`; the generated robots are: {}", js10::fleet::ROBOTS.join(", "))))
}

pub fn run(args: &EvalArgs) -> Result<(), String> {
    let value = match (&args.table, &args.robot) {
        (Some(table), _) => {
            let robot = Robot::from_path_with(table, &LoadOptions { strict: args.strict }).map_err(|e| e.to_string())?.robot;
            robot.check_size(Purpose::Numeric).map_err(|e| e.with_path(table).to_string())?;
            let n = robot.dof();
            let q = parse_vector("q", &args.q, n)?;
            let qd = parse_vector("qd", &args.qd, n)?;
            let tau = args.tau.as_deref().map(|t| parse_vector("tau", t, n)).transpose()?;
            let qdd = args.qdd.as_deref().map(|t| parse_vector("qdd", t, n)).transpose()?;
            codegen::with_dof!(n, N => numeric::<N>(&robot, &q, &qd, tau.as_deref(), qdd.as_deref())?, _ => {
                return Err(format!("{n} joints: the numeric reference handles up to {}", codegen::model::MAX_JOINTS_NUMERIC));
            })
        }
        (None, Some(name)) => generated(name, &args.q, &args.qd, args.tau.as_deref(), args.qdd.as_deref())?,
        (None, None) => return Err("give --table TABLE or --robot NAME".into()),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&value).map_err(|e| e.to_string())?);
    } else {
        print!("{}", text(&value));
    }
    Ok(())
}

/// The values for a person: each key, then its number, vector or matrix rows, aligned.
fn text(value: &Value) -> String {
    let mut out = String::new();
    for (key, v) in value.as_object().into_iter().flatten() {
        match v {
            Value::Array(items) if items.iter().all(Value::is_array) => {
                out.push_str(&format!("{key}:\n"));
                for row in items {
                    out.push_str(&format!("  {}\n", numbers(row)));
                }
            }
            Value::Array(_) => out.push_str(&format!("{key}: {}\n", numbers(v))),
            Value::String(s) => out.push_str(&format!("{key}: {s}\n")),
            Value::Null => out.push_str(&format!("{key}: (none)\n")),
            other => out.push_str(&format!("{key}: {other}\n")),
        }
    }
    out
}

/// A vector's numbers in one aligned line.
fn numbers(v: &Value) -> String {
    let cell = |x: &Value| x.as_f64().map_or_else(|| format!("{x:>13}"), |f| format!("{f:>13.6e}"));
    v.as_array().map_or_else(String::new, |items| items.iter().map(cell).collect::<Vec<_>>().join(" "))
}
