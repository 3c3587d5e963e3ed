//! The symbolically executed dynamics and kinematics graphs against the numeric reference, on
//! every table of the repository, at random states; a parameter change evaluated through the
//! same graph; and the operation counts (printed with `--nocapture`).

use codegen::graph::symexec::{self, Dynamics, Kinematics};
use codegen::graph::{Graph, Id, Input, OpCount};
use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use codegen::parameters::{self, LinkParameter, PER_LINK};
mod common;

use common::tables;
use rand::SeedableRng;
use rand::rngs::SmallRng;

/// Random states per table.
const STATES: usize = 2000;
/// `|graph - reference| <= TOL * max(1, |reference|)`, entry by entry.
const TOL: f64 = 1e-12;

/// A random state: q as [`common::random_q`], qd in [-3, 3].
fn random_state<const N: usize>(robot: &Robot, rng: &mut SmallRng) -> (Vector<N>, Vector<N>) {
    (common::random_q::<N>(robot, rng), common::uniform::<N>(rng, -3.0, 3.0))
}

#[track_caller]
fn assert_close(what: &str, actual: &[f64], expected: &[f64]) {
    common::assert_relative(what, actual, expected, TOL);
}

/// Both graphs of a robot in one graph, parameters as table constants.
fn build(robot: &Robot, propagate_zeros: bool) -> (Graph, Dynamics, Kinematics) {
    let mut g = Graph::new();
    let mut param = symexec::table_parameters(robot, &mut g, propagate_zeros);
    let dy = symexec::dynamics(robot, &mut g, &mut param);
    let ki = symexec::kinematics(robot, &mut g);
    (g, dy, ki)
}

/// Checks the dynamics graph (built for `built`, evaluated with the parameters of `evaluated`)
/// against the numeric model of `evaluated`.
fn check_dynamics<const N: usize>(what: &str, g: &Graph, dy: &Dynamics, evaluated: &Robot, states: usize, seed: u64) {
    let model = Model::<N>::new(evaluated).unwrap();
    let mut rng = SmallRng::seed_from_u64(seed);
    let a_ids: Vec<Id> = dy.mass_matrix.iter().flatten().copied().collect();
    for _ in 0..states {
        let (q, qd) = random_state::<N>(evaluated, &mut rng);
        let input = symexec::input_values(evaluated, q.as_slice(), qd.as_slice());
        let a_ref = model.mass_matrix(&q);
        let a_ref: Vec<f64> = (0..N).flat_map(|i| (0..N).map(move |j| (i, j))).map(|(i, j)| a_ref[(i, j)]).collect();
        assert_close(&format!("{what}: A at q = {q:?}"), &g.eval(&a_ids, &input), &a_ref);
        assert_close(&format!("{what}: b at q = {q:?}, qd = {qd:?}"), &g.eval(&dy.bias, &input), model.bias(&q, &qd).as_slice());
        assert_close(&format!("{what}: g at q = {q:?}"), &g.eval(&dy.gravity, &input), model.gravity_torques(&q).as_slice());
    }
}

fn check_kinematics<const N: usize>(what: &str, g: &Graph, ki: &Kinematics, robot: &Robot, seed: u64) {
    let model = Model::<N>::new(robot).unwrap();
    let mut rng = SmallRng::seed_from_u64(seed);
    let rot_ids: Vec<Id> = ki.rotation.iter().flatten().copied().collect();
    let jac_ids: Vec<Id> = ki.jacobian.iter().flatten().copied().collect();
    for _ in 0..STATES {
        let (q, qd) = random_state::<N>(robot, &mut rng);
        let input = symexec::input_values(robot, q.as_slice(), qd.as_slice());
        let ee = model.end_effector(&q);
        assert_close(&format!("{what}: position at q = {q:?}"), &g.eval(&ki.position, &input), ee.translation.as_slice());
        let r: Vec<f64> = (0..3).flat_map(|i| (0..3).map(move |j| (i, j))).map(|(i, j)| ee.rotation[(i, j)]).collect();
        assert_close(&format!("{what}: rotation at q = {q:?}"), &g.eval(&rot_ids, &input), &r);
        // Column-major in both: column i is (v; w) of joint i.
        let jac = model.jacobian(&q);
        assert_close(&format!("{what}: Jacobian at q = {q:?}"), &g.eval(&jac_ids, &input), jac.as_slice());
        assert_close(
            &format!("{what}: Jdot qd at q = {q:?}, qd = {qd:?}"),
            &g.eval(&ki.jdot_qdot, &input),
            model.jdot_qdot(&q, &qd).as_slice(),
        );
    }
}

fn matches_numeric<const N: usize>(name: &str, robot: &Robot) {
    let (g, dy, ki) = build(robot, true);
    check_dynamics::<N>(name, &g, &dy, robot, STATES, 1);
    check_kinematics::<N>(name, &g, &ki, robot, 2);
}

#[test]
fn dynamics_and_kinematics_match_the_numeric_reference() {
    on_every_table!(matches_numeric);
}

/// Without zero propagation every parameter is an input; the graph must still be right.
fn matches_numeric_all_inputs<const N: usize>(name: &str, robot: &Robot) {
    let (g, dy, _) = build(robot, false);
    check_dynamics::<N>(&format!("{name} (all parameters inputs)"), &g, &dy, robot, 200, 3);
}

#[test]
fn dynamics_without_zero_propagation_match() {
    on_every_table!(matches_numeric_all_inputs);
}

/// Forward dynamics and A^-1 by LDL^T on the graph, and qdd by the articulated-body algorithm on
/// the graph, against the numeric articulated-body algorithm and the Cholesky inverse: within
/// `max(TOL, cond(A) eps)`, as a solve loses up to cond(A) times the rounding of its inputs (A^-1
/// likewise); one division per pivot at most.
fn forward_dynamics_match<const N: usize>(name: &str, robot: &Robot) {
    let mut g = Graph::new();
    let mut param = symexec::table_parameters(robot, &mut g, true);
    let dy = symexec::dynamics(robot, &mut g, &mut param);
    let h = dy.nonlinear_effects(&mut g);
    let (qdd, inverse) = symexec::forward_dynamics(&mut g, &dy.mass_matrix, &h);
    let articulated = symexec::forward_dynamics_articulated(robot, &mut g, &mut param);
    assert!(g.count(&articulated).divisions <= N, "{name}: ABA {:?}", g.count(&articulated));
    let inverse: Vec<Id> = inverse.into_iter().flatten().collect();
    assert!(g.count(&qdd).divisions <= N && g.count(&inverse).divisions <= N, "{name}: {:?}", g.count(&qdd));
    let model = Model::<N>::new(robot).unwrap();
    let mut rng = SmallRng::seed_from_u64(9);
    for _ in 0..STATES / 4 {
        let (q, qd) = random_state::<N>(robot, &mut rng);
        let tau = common::uniform::<N>(&mut rng, -20.0, 20.0);
        let input = symexec::input_values_with_torques(robot, q.as_slice(), qd.as_slice(), tau.as_slice());
        let a = model.mass_matrix(&q);
        let inv = a.cholesky().unwrap().inverse();
        // |A|_F |A^-1|_F bounds cond(A) from above (generic N has no symmetric eigenvalues).
        let tol = TOL.max(a.norm() * inv.norm() * f64::EPSILON);
        let expected = model.aba(&q, &qd, &tau).unwrap();
        common::assert_relative(&format!("{name}: qdd at q = {q:?}"), &g.eval(&qdd, &input), expected.as_slice(), tol);
        common::assert_relative(&format!("{name}: ABA qdd at q = {q:?}"), &g.eval(&articulated, &input), expected.as_slice(), tol);
        // Row-major graph outputs, column-major nalgebra storage: A^-1 is symmetric.
        common::assert_relative(&format!("{name}: A^-1 at q = {q:?}"), &g.eval(&inverse, &input), inv.as_slice(), tol);
    }
}

#[test]
fn forward_dynamics_on_the_graph_match_the_articulated_body_algorithm() {
    on_every_table!(forward_dynamics_match);
}

/// Link masses +10% (and so h and the inertia about the origin change): the graph built for the
/// table, with the same zero pattern, evaluated with the perturbed parameters, must match the
/// numeric model of the perturbed robot.
fn parameter_change<const N: usize>(name: &str, robot: &Robot) {
    let (g, dy, _) = build(robot, true);
    let mut perturbed = robot.clone();
    for l in perturbed.links.iter_mut() {
        l.mass *= 1.1;
    }
    // The zero pattern is unchanged, so the graph's structural zeros still hold.
    for i in 0..N {
        for p in LinkParameter::ALL {
            let (a, b) = (parameters::value(robot, i, p), parameters::value(&perturbed, i, p));
            assert_eq!(a == 0.0, b == 0.0, "{name}: link {i} {} changed its zero pattern", p.name());
        }
    }
    // And the change is visible: the perturbed graph output differs from the original model's.
    let model = Model::<N>::new(robot).unwrap();
    let q = Vector::<N>::from_fn(|i, _| 0.2 + 0.3 * i as f64);
    let input = symexec::input_values(&perturbed, q.as_slice(), &[0.0; N]);
    let changed = g.eval(&dy.gravity, &input);
    let original = model.gravity_torques(&q);
    assert!(changed.iter().zip(original.iter()).any(|(a, b)| (a - b).abs() > 1e-6), "{name}: no change seen");
    check_dynamics::<N>(&format!("{name} (masses perturbed)"), &g, &dy, &perturbed, STATES, 4);
}

#[test]
fn parameter_change_through_the_same_graph() {
    on_every_table!(parameter_change);
}

/// A table with everything the repository's tables do not have: a prismatic first joint, twists
/// that are not right angles, revolute offsets, gravity off the base z axis, a rotated tool.
fn unusual(convention: &str) -> Robot {
    let text = format!(
        r#"
        name = "unusual"
        convention = "{convention}"
        angle_unit = "deg"
        gravity = [1.5, -2.0, -9.0]

        [[joints]]
        kind = "prismatic"
        alpha = 30
        a = 0.1
        theta = 20
        offset = 0.1
        limits = {{ position = [0.0, 0.5] }}

        [[joints]]
        kind = "revolute"
        alpha = -90
        a = 0.2
        d = 0.1
        offset = 15
        rotor_inertia = 2e-4
        gear_ratio = 50

        [[joints]]
        kind = "revolute"
        alpha = 45
        a = 0.3
        d = -0.05
        offset = -30

        [[joints]]
        kind = "prismatic"
        alpha = 90
        a = 0.05
        theta = 10
        offset = 0.2
        limits = {{ position = [-0.1, 0.1] }}

        [[joints]]
        kind = "revolute"
        alpha = 180
        a = 0.0
        d = 0.07

        [[links]]
        mass = 3.0
        com = [0.02, -0.01, 0.05]
        inertia = {{ xx = 0.05, yy = 0.06, zz = 0.04, xy = 0.005, xz = -0.003, yz = 0.002 }}

        [[links]]
        mass = 2.0
        com = [-0.1, 0.02, 0.0]
        inertia = {{ xx = 0.02, yy = 0.03, zz = 0.025, xy = -0.001, xz = 0.002, yz = 0.001 }}

        [[links]]
        mass = 1.5
        com = [0.0, 0.0, 0.1]
        inertia = {{ xx = 0.01, yy = 0.012, zz = 0.008 }}

        [[links]]
        mass = 0.8
        com = [0.01, 0.03, -0.02]
        inertia = {{ xx = 0.004, yy = 0.005, zz = 0.003, xy = 0.0002, xz = 0.0001, yz = -0.0003 }}

        [[links]]
        mass = 0.3
        com = [0.0, 0.01, 0.02]
        inertia = {{ xx = 0.001, yy = 0.001, zz = 0.0005, yz = 0.0001 }}

        [tool]
        translation = [0.01, -0.02, 0.1]
        rpy = [10.0, -20.0, 35.0]
        "#
    );
    Robot::from_toml_str(&text).unwrap_or_else(|e| panic!("{convention}: {e}")).robot
}

#[test]
fn unusual_tables_match() {
    for convention in ["standard", "modified"] {
        let robot = unusual(convention);
        for zeros in [true, false] {
            let (g, dy, ki) = build(&robot, zeros);
            check_dynamics::<5>(&format!("unusual {convention}"), &g, &dy, &robot, 500, 5);
            check_kinematics::<5>(&format!("unusual {convention}"), &g, &ki, &robot, 6);
        }
    }
}

/// One joint is a chain too.
#[test]
fn single_joint() {
    for kind in ["revolute", "prismatic"] {
        let field = if kind == "revolute" { "d = 0.2" } else { "theta = 0.3" };
        let text = format!(
            r#"
            name = "one"
            convention = "standard"
            angle_unit = "rad"
            gravity = [0.0, -9.81, 0.0]
            [[joints]]
            kind = "{kind}"
            alpha = 0.7
            a = 0.4
            {field}
            [[links]]
            mass = 1.2
            com = [0.1, 0.2, -0.1]
            inertia = {{ xx = 0.02, yy = 0.03, zz = 0.04, xy = 0.001 }}
            "#
        );
        let robot = Robot::from_toml_str(&text).unwrap().robot;
        let (g, dy, ki) = build(&robot, true);
        check_dynamics::<1>(kind, &g, &dy, &robot, 200, 7);
        check_kinematics::<1>(kind, &g, &ki, &robot, 8);
    }
}

fn fmt(c: OpCount) -> String {
    format!("{} ({}m {}a)", c.arithmetic(), c.multiplications, c.additions)
}

/// Prints the operation counts (run with `--nocapture`) with zero parameters propagated: per
/// output set the total `g.count`, and the run-time part (the rest depends on the parameters
/// only, so generated code can evaluate it once per parameter set). "given" rows are the
/// extra operations when the earlier outputs are in the same graph already.
#[test]
fn operation_counts() {
    for (name, robot) in tables() {
        let (g, dy, ki) = build(&robot, true);
        let a = dy.mass_matrix_outputs();
        let bg: Vec<Id> = dy.bias.iter().chain(&dy.gravity).copied().collect();
        let ag: Vec<Id> = a.iter().chain(&dy.gravity).copied().collect();
        let all = dy.outputs();
        let kin = ki.outputs();
        let fused: Vec<Id> = all.iter().chain(&kin).copied().collect();
        let total = |ids: &[Id]| g.count(ids);
        let run = |ids: &[Id]| symexec::count_split(&g, ids).0;
        let given = |ids: &[Id], before: &[Id]| {
            let both: Vec<Id> = before.iter().chain(ids).copied().collect();
            let (x, y) = (total(&both), total(before));
            OpCount {
                multiplications: x.multiplications - y.multiplications,
                additions: x.additions - y.additions,
                divisions: 0,
                trig: x.trig - y.trig,
            }
        };
        println!("\n{name} ({} joints; sin/cos used: {})", robot.dof(), total(&fused).trig);
        let rows: [(&str, OpCount, Option<OpCount>); 9] = [
            ("A", total(&a), Some(run(&a))),
            ("b", total(&dy.bias), Some(run(&dy.bias))),
            ("g", total(&dy.gravity), Some(run(&dy.gravity))),
            ("g given A", given(&dy.gravity, &a), None),
            ("b + g", total(&bg), Some(run(&bg))),
            ("A + g", total(&ag), Some(run(&ag))),
            ("A + b + g", total(&all), Some(run(&all))),
            ("kinematics", total(&kin), Some(run(&kin))),
            ("kinematics given A, b, g", given(&kin, &all), None),
        ];
        for (what, t, r) in rows {
            let r = r.map_or(String::new(), |r| format!("   run-time {}", fmt(r)));
            println!("  {what:26} {:22}{r}", fmt(t));
        }
        println!("  {:26} {:22}", "all fused", fmt(total(&fused)));
        if name == "js10.toml" {
            assert!(total(&all).arithmetic() <= 1500, "JS-10: A, b, g take {} operations", total(&all).arithmetic());
        }
        // Every constant the graph reads is one the evaluator knows.
        for id in g.reachable(&fused) {
            if let codegen::graph::Node::Input(Input::Parameter(k)) = g.node(id) {
                assert!(k < robot.dof() * PER_LINK);
            }
        }
    }
}

/// B and C from Newton-Euler passes at unit velocities equal the numeric Christoffel matrices.
fn coriolis_and_centrifugal_match<const N: usize>(name: &str, robot: &Robot) {
    let mut g = Graph::new();
    let mut param = symexec::table_parameters(robot, &mut g, true);
    let (b, c) = symexec::coriolis_and_centrifugal(robot, &mut g, &mut param);
    let model = Model::<N>::new(robot).unwrap();
    let mut rng = SmallRng::seed_from_u64(5);
    let (b_ids, c_ids): (Vec<Id>, Vec<Id>) = (b.iter().flatten().copied().collect(), c.iter().flatten().copied().collect());
    for _ in 0..200 {
        let (q, _) = random_state::<N>(robot, &mut rng);
        let input = symexec::input_values(robot, q.as_slice(), &[0.0; N]);
        let coriolis = model.coriolis_matrix(&q);
        let b_ref: Vec<f64> = (0..N).flat_map(|i| coriolis.row(i).collect::<Vec<_>>()).collect();
        assert_close(&format!("{name}: B at q = {q:?}"), &g.eval(&b_ids, &input), &b_ref);
        let centrifugal = model.centrifugal_matrix(&q);
        let c_ref: Vec<f64> = (0..N).flat_map(|i| (0..N).map(move |j| (i, j))).map(|(i, j)| centrifugal[(i, j)]).collect();
        assert_close(&format!("{name}: C at q = {q:?}"), &g.eval(&c_ids, &input), &c_ref);
    }
}

#[test]
fn coriolis_and_centrifugal_from_unit_velocities() {
    on_every_table!(coriolis_and_centrifugal_match);
}

/// Joint frames turned about their axes, tilted axes, prismatic joints between revolute ones:
/// the frames the fused backend re-chooses (`Tz Tx Rx` between joints, angle offsets) must give
/// the table's dynamics and kinematics.
fn twisted_mixed_chain() -> Robot {
    let joints = [
        ("revolute", "[0.1, 0.0, 0.3]", "[0.3, 0.2, 0.1]", "[0, 0, 1]"),
        ("prismatic", "[0.0, 0.2, 0.1]", "[-0.4, 0.1, 0.7]", "[0.2, 0.3, 0.9]"),
        ("revolute", "[0.3, -0.1, 0.0]", "[0.0, 0.0, 0.0]", "[0, 0, 1]"),
        ("revolute", "[0.0, 0.0, 0.25]", "[1.2, -0.3, 0.5]", "[1, 0, 0]"),
        ("prismatic", "[0.05, 0.05, 0.05]", "[0.1, 0.2, 0.3]", "[0, 1, 0]"),
        ("revolute", "[0.1, 0.1, 0.0]", "[0.0, 0.0, 0.9]", "[0, 0, 1]"),
    ];
    let mut text = String::from("name = \"twisted mixed\"\nconvention = \"frames\"\nangle_unit = \"rad\"\n");
    for (kind, xyz, rpy, axis) in joints {
        text += &format!("[[joints]]\nkind = \"{kind}\"\norigin = {{ xyz = {xyz}, rpy = {rpy} }}\naxis = {axis}\n");
    }
    for i in 0..joints.len() {
        text += &format!(
            "[[links]]\nmass = {}\ncom = [0.02, -0.01, 0.05]\ninertia = {{ xx = 0.03, yy = 0.02, zz = 0.025, xy = 0.002, xz = -0.001, yz = 0.0005 }}\n",
            1.0 + 0.2 * i as f64
        );
    }
    text += "[tool]\ntranslation = [0.0, 0.0, 0.1]\nrpy = [0.2, 0.0, 0.0]\n";
    Robot::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}")).robot
}

#[test]
fn twisted_frames_match() {
    let robot = twisted_mixed_chain();
    for zeros in [true, false] {
        let (g, dy, ki) = build(&robot, zeros);
        check_dynamics::<6>("twisted mixed", &g, &dy, &robot, 500, 7);
        check_kinematics::<6>("twisted mixed", &g, &ki, &robot, 8);
    }
    coriolis_and_centrifugal_match::<6>("twisted mixed", &robot);
    let twisted = Robot::from_toml_str(&common::chain_table(7, true)).unwrap().robot;
    let (g, dy, ki) = build(&twisted, true);
    check_dynamics::<7>("twisted 7", &g, &dy, &twisted, 500, 9);
    check_kinematics::<7>("twisted 7", &g, &ki, &twisted, 10);
}
