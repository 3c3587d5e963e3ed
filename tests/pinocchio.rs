//! The numeric reference and the generated code against Pinocchio, an independent rigid-body
//! dynamics library.
//!
//! `tests/data/pinocchio/<robot>.json` holds what Pinocchio computes for each robot, built from
//! the robot's table by `scripts/pinocchio/reference.py` without any of this repository's code
//! (D-H tables joint by joint, the URDF by Pinocchio's own parser; see that script's README). For
//! every state in those files, the numeric reference (`codegen::numeric::Model`) and the
//! generated code (`js10_dynamics`, `js10::fleet::*`, through `all()` and the separate functions)
//! must agree with Pinocchio to [`TOLERANCE`] in every quantity, and the operational-space
//! Lambda, mu and p (`controller::TaskDynamics` on either path) to [`TASK_TOLERANCE`] where the
//! files give them.
//!
//! The error of a quantity at a state is `max |ours - pinocchio| / max |pinocchio|` over its
//! entries: relative to the quantity's size, so that entries that cancel to ~1e-17 do not count
//! as large relative errors. Where Pinocchio's value is exactly zero (b and Jdot qd at rest) it is
//! the absolute `max |ours|`.
//!
//! A second test reruns the script when Pinocchio can be imported and checks that it reproduces
//! the committed data; without Pinocchio it says so and passes.

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use controller::{CycleState, Regularization, TaskDynamics, TaskRows};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Tolerance of the joint-space quantities and the kinematics, relative to each quantity's size.
///
/// Measured worst case (README in `scripts/pinocchio/`): 5.6e-15 for the numeric reference and
/// 7.4e-15 for the generated code (both the UR5's B) over all robots, states and quantities; most
/// are below 1e-15. That is a few tens of units of double rounding (1.1e-16), as expected from
/// recursions and sums of tens of terms. 1e-13 leaves a factor of 13 for other compilers, libms
/// and Pinocchio builds, and is still far below any modelling difference: a link mass changed by
/// one part in 1e9, a D-H length by a nanometre or gravity by one part in 1e10 fail it (see
/// `a_changed_table_fails_the_comparison`), and so would the UR5's nine-digit right angles (4e-8).
const TOLERANCE: f64 = 1e-13;

/// Lambda, mu and p come from inverting `J A^-1 J^T`, which amplifies the inputs' rounding by its
/// condition number; the files give them only where that is at most 1e4, and the inputs agree to
/// about 1e-15, so about 1e-11. Measured worst case: 9.7e-14 (the JS-10's p at a state whose
/// condition number is 9.2e3).
const TASK_TOLERANCE: f64 = 1e-11;

/// The robots the data must cover.
const REQUIRED: &[&str] = &["js10", "puma560-akb", "lbr7", "scara", "planar-2r", "ur5"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn data_dir() -> PathBuf {
    root().join("tests/data/pinocchio")
}

/// One robot's reference data.
struct Reference {
    robot: String,
    table: String,
    version: String,
    states: Vec<Value>,
}

fn read_reference(name: &str) -> Reference {
    let path = data_dir().join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let field = |k: &str| doc[k].as_str().unwrap_or_else(|| panic!("{}: no string `{k}`", path.display())).to_string();
    let states = doc["states"].as_array().unwrap_or_else(|| panic!("{}: no `states`", path.display())).clone();
    assert!(!states.is_empty(), "{}: no states", path.display());
    Reference { robot: field("robot"), table: field("table"), version: field("pinocchio_version"), states }
}

/// A JSON number or (nested) array of numbers, flattened row-major.
fn flatten(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Array(items) => items.iter().for_each(|x| flatten(x, out)),
        Value::Number(x) => out.push(x.as_f64().unwrap_or(f64::NAN)),
        other => panic!("not a number: {other}"),
    }
}

fn numbers(state: &Value, key: &str) -> Vec<f64> {
    let mut out = Vec::new();
    flatten(&state[key], &mut out);
    out
}

/// `max |ours - reference| / max |reference|`, or `max |ours|` where the reference is all zero.
fn relative_error(ours: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(ours.len(), reference.len(), "entry counts differ");
    let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = ours.iter().zip(reference).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    // Never NaN, so that `e > tol` fails on anything non-finite.
    if ours.iter().chain(reference).any(|x| !x.is_finite()) {
        return f64::INFINITY;
    }
    if scale > 0.0 { diff / scale } else { ours.iter().fold(0.0f64, |m, x| m.max(x.abs())) }
}

/// Our values of the quantities the files hold, by key, row-major.
type Values = BTreeMap<&'static str, Vec<f64>>;

fn state_of<const N: usize>(state: &Value) -> ([f64; N], [f64; N]) {
    let (q, qd) = (numbers(state, "q"), numbers(state, "qd"));
    assert_eq!((q.len(), qd.len()), (N, N), "the state has the wrong joint count");
    (std::array::from_fn(|i| q[i]), std::array::from_fn(|i| qd[i]))
}

/// Lambda, mu and p of the full 6-D task, for arms with at least six joints.
fn task_values<const N: usize>(state: &CycleState<N>, out: &mut Values) {
    if N < 6 {
        return;
    }
    match TaskDynamics::<6, N>::from_cycle(state, &TaskRows::FULL, &Regularization::DEFAULT) {
        Ok(t) if t.conditioning.is_regular() => {
            out.insert("Lambda", (0..6).flat_map(|r| (0..6).map(move |c| (r, c))).map(|(r, c)| t.lambda[(r, c)]).collect());
            out.insert("mu", t.mu.iter().copied().collect());
            out.insert("p", t.p.iter().copied().collect());
        }
        // Not regular (damped) or an error: no Lambda to compare; the comparison then reports
        // the missing quantity where the reference has one.
        _ => {}
    }
}

fn numeric<const N: usize>(robot: &Robot, state: &Value) -> Values {
    let model = Model::<N>::new(robot).unwrap();
    let (q, qd) = state_of::<N>(state);
    let (q, qd) = (Vector::<N>::from_column_slice(&q), Vector::<N>::from_column_slice(&qd));
    let rows = |m: &dyn Fn(usize, usize) -> f64, r: usize, c: usize| -> Vec<f64> {
        (0..r).flat_map(|i| (0..c).map(move |j| (i, j))).map(|(i, j)| m(i, j)).collect()
    };
    let a = model.mass_matrix(&q);
    let coriolis = model.coriolis_matrix(&q);
    let c = model.centrifugal_matrix(&q);
    let j = model.jacobian(&q);
    let ee = model.end_effector(&q);
    let mut out = Values::new();
    out.insert("A", rows(&|r, c| a[(r, c)], N, N));
    out.insert("B", (0..N).flat_map(|i| coriolis.row(i).collect::<Vec<_>>()).collect());
    out.insert("C", rows(&|r, k| c[(r, k)], N, N));
    out.insert("g", model.gravity_torques(&q).iter().copied().collect());
    out.insert("b", model.bias(&q, &qd).iter().copied().collect());
    out.insert("J", rows(&|r, c| j[(r, c)], 6, N));
    out.insert("position", ee.translation.iter().copied().collect());
    out.insert("rotation", rows(&|r, c| ee.rotation[(r, c)], 3, 3));
    out.insert("jdot_qdot", model.jdot_qdot(&q, &qd).iter().copied().collect());
    let cycle = CycleState {
        mass_matrix: a,
        bias: model.bias(&q, &qd),
        gravity: model.gravity_torques(&q),
        position: ee.translation,
        rotation: ee.rotation,
        jacobian: j,
        jdot_qdot: model.jdot_qdot(&q, &qd),
    };
    task_values(&cycle, &mut out);
    out
}

/// The generated code's values: the separate functions for A, B, C, g, b, `all()` for the rest;
/// `dynamics()` and `kinematics()` must give `all()`'s numbers exactly.
fn generated(name: &str, state: &Value) -> Values {
    js10::with_generated_robot!(name, m => {
        const N: usize = m::DOF;
        let (q, qd) = state_of::<N>(state);
        let k = m::Constants::TABLE;
        let all = m::all(&k, &q, &qd);
        assert_eq!(all.dynamics, m::dynamics(&k, &q, &qd), "{name}: all() vs dynamics()");
        assert_eq!(all.kinematics, m::kinematics(&q, &qd), "{name}: all() vs kinematics()");
        let (d, x) = (&all.dynamics, &all.kinematics);
        let mut out = Values::new();
        out.insert("A", m::mass_matrix(&k, &q).iter().flatten().copied().collect());
        out.insert("B", m::coriolis_matrix(&k, &q).iter().flatten().copied().collect());
        out.insert("C", m::centrifugal_matrix(&k, &q).iter().flatten().copied().collect());
        out.insert("g", m::gravity(&k, &q).to_vec());
        out.insert("b", m::bias(&k, &q, &qd).to_vec());
        out.insert("dynamics().A", d.mass_matrix.iter().flatten().copied().collect());
        out.insert("dynamics().b", d.bias.to_vec());
        out.insert("dynamics().g", d.gravity.to_vec());
        out.insert("J", x.jacobian.iter().flatten().copied().collect());
        out.insert("position", x.position.to_vec());
        out.insert("rotation", x.rotation.iter().flatten().copied().collect());
        out.insert("jdot_qdot", x.jdot_qdot.to_vec());
        let cycle = CycleState::from_arrays(&d.mass_matrix, &d.bias, &d.gravity, &x.position, &x.rotation, &x.jacobian, &x.jdot_qdot);
        task_values(&cycle, &mut out);
        out
    }, _ => panic!("{name}: no generated module (js10::fleet::ROBOTS: {:?})", js10::fleet::ROBOTS))
}

/// The key in the reference file a computed quantity is compared with.
fn reference_key(key: &str) -> &str {
    key.strip_prefix("dynamics().").unwrap_or(key)
}

const JOINT_SPACE: &[&str] = &["A", "B", "C", "g", "b", "J", "position", "rotation", "jdot_qdot"];
const TASK: &[&str] = &["Lambda", "mu", "p"];

/// Worst error per (path, quantity) over the states, and every failure with its state.
#[derive(Default)]
struct Comparison {
    worst: BTreeMap<(String, String), (f64, usize)>,
    failures: Vec<String>,
}

impl Comparison {
    fn compare(&mut self, robot: &str, path: &str, index: usize, state: &Value, ours: &Values) {
        for &key in JOINT_SPACE.iter().chain(TASK) {
            let in_reference = state.get(key).is_some();
            let computed: Vec<&&str> = ours.keys().filter(|k| reference_key(k) == key).collect();
            if in_reference && computed.is_empty() {
                // Only the task quantities may be missing: where the controller damps Lambda.
                self.failures.push(format!("{robot}, {path}, state {index}: {key} not computed (the reference has it)"));
            }
            if !in_reference {
                continue;
            }
            let reference = numbers(state, key);
            let tol = if TASK.contains(&key) { TASK_TOLERANCE } else { TOLERANCE };
            for k in computed {
                let e = relative_error(&ours[*k], &reference);
                let entry = self.worst.entry((path.to_string(), k.to_string())).or_insert((0.0, index));
                if e > entry.0 {
                    *entry = (e, index);
                }
                if e > tol {
                    self.failures
                        .push(format!("{robot}, {path}, state {index}: {k} differs from Pinocchio by {e:.3e} relative (> {tol:e})"));
                }
            }
        }
    }

    fn report(&self, robot: &str, version: &str) -> String {
        let mut s = format!("{robot} (Pinocchio {version}):");
        for ((path, key), (e, i)) in &self.worst {
            s.push_str(&format!("\n  {path:9} {key:13} {e:.2e} (state {i})"));
        }
        s
    }
}

fn compare_robot(reference: &Reference, robot: &Robot) -> Comparison {
    let mut cmp = Comparison::default();
    let name = reference.robot.as_str();
    for (i, state) in reference.states.iter().enumerate() {
        let ours = codegen::with_dof!(robot.dof(), N => numeric::<N>(robot, state), _ => panic!("{name}: too many joints"));
        cmp.compare(name, "numeric", i, state, &ours);
        cmp.compare(name, "generated", i, state, &generated(name, state));
    }
    cmp
}

fn load_table(reference: &Reference) -> Robot {
    let path = root().join(&reference.table);
    Robot::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).robot
}

#[test]
fn numeric_reference_and_generated_code_match_pinocchio() {
    let mut failures = Vec::new();
    let mut compared = 0;
    for &name in js10::fleet::ROBOTS {
        if !data_dir().join(format!("{name}.json")).exists() {
            assert!(!REQUIRED.contains(&name), "{name}: tests/data/pinocchio/{name}.json is missing");
            println!("{name}: no Pinocchio data (run scripts/pinocchio/reference.py to add it)");
            continue;
        }
        let reference = read_reference(name);
        assert_eq!(reference.robot, name, "{name}.json names another robot");
        let robot = load_table(&reference);
        let cmp = compare_robot(&reference, &robot);
        println!("{}", cmp.report(name, &reference.version));
        // Every quantity of both paths was compared, the task quantities where the data has them.
        let has_task = reference.states.iter().any(|s| s.get("Lambda").is_some());
        let expected = 2 * JOINT_SPACE.len() + 3 + if has_task { 2 * TASK.len() } else { 0 };
        assert_eq!(cmp.worst.len(), expected, "{name}: quantities compared: {:?}", cmp.worst.keys());
        failures.extend(cmp.failures);
        compared += 1;
    }
    assert!(compared >= REQUIRED.len(), "only {compared} robots compared");
    assert!(failures.is_empty(), "{} disagreements with Pinocchio:\n{}", failures.len(), failures.join("\n"));
}

/// The comparison is sharp enough to see small modelling differences: each change below makes
/// the numeric reference disagree with the data by more than the tolerance.
#[test]
fn a_changed_table_fails_the_comparison() {
    let reference = read_reference("js10");
    let table = load_table(&reference);
    type Change = fn(&mut Robot);
    let changes: [(&str, Change); 4] = [
        ("link 3 mass x (1 + 1e-9)", |r| r.links[2].mass *= 1.0 + 1e-9),
        ("link 6 inertia xx + 1e-12 kg m^2", |r| r.links[5].inertia[(0, 0)] += 1e-12),
        ("joint 2 D-H length + 1 nm", |r| r.joints[1].after.translation.x += 1e-9),
        ("gravity x (1 + 1e-10)", |r| r.gravity *= 1.0 + 1e-10),
    ];
    for (what, change) in changes {
        let mut robot = table.clone();
        change(&mut robot);
        let mut cmp = Comparison::default();
        for (i, state) in reference.states.iter().enumerate() {
            cmp.compare("js10", "numeric", i, state, &numeric::<6>(&robot, state));
        }
        assert!(!cmp.failures.is_empty(), "{what}: not detected\n{}", cmp.report("js10", &reference.version));
    }
    // And the unchanged table passes.
    let mut cmp = Comparison::default();
    for (i, state) in reference.states.iter().enumerate() {
        cmp.compare("js10", "numeric", i, state, &numeric::<6>(&table, state));
    }
    assert!(cmp.failures.is_empty(), "{:?}", cmp.failures);
}

/// The committed data is what the script computes: rerun it when Pinocchio is installed.
/// `JS10_PYTHON` names the interpreter (default `python3`).
#[test]
fn reference_script_reproduces_the_committed_data() {
    let python = std::env::var("JS10_PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = Command::new(&python).args(["-c", "import pinocchio, tomllib; print(pinocchio.__version__)"]).output();
    let version = match probe {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).trim().to_string(),
        Ok(o) => {
            let why = String::from_utf8_lossy(&o.stderr);
            let why = why.lines().last().unwrap_or("import failed");
            println!(
                "skipped: `{python} -c \"import pinocchio\"` failed ({why}); `pip install pin` to rerun scripts/pinocchio/reference.py"
            );
            return;
        }
        Err(e) => {
            println!("skipped: cannot run `{python}` ({e}); set JS10_PYTHON to a Python 3.11+ with Pinocchio (`pip install pin`)");
            return;
        }
    };
    let script = root().join("scripts/pinocchio/reference.py");
    let out = Command::new(&python).arg(&script).arg("--check").output().expect("running the reference script");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    println!("Pinocchio {version}:\n{stdout}");
    assert!(out.status.success(), "scripts/pinocchio/reference.py --check failed ({}):\n{stdout}\n{stderr}", out.status);
    for &name in REQUIRED {
        assert!(stdout.contains(&format!("{name}: reproduced")), "{name} not checked:\n{stdout}");
    }
}
