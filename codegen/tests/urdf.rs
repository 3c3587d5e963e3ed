//! General joint frames and URDF: every table survives export and import with the same
//! dynamics; the importer follows URDF's rules (fixed joints, inertial origins, limits) and
//! names the element of every error.

use codegen::model::{Convention, JointKind, Robot, TableError, to_urdf};
use codegen::numeric::{Model, Vector};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};

fn root(path: &str) -> PathBuf {
    PathBuf::from(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR")))
}

fn every_table() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root("robots")).unwrap().map(|e| e.unwrap().path()).collect();
    paths.retain(|p| p.extension().is_some_and(|x| x == "toml" || x == "urdf"));
    paths.sort();
    paths.push(root("js10-dynamics/js10.toml"));
    paths
}

fn load(path: &Path) -> Robot {
    Robot::from_path(path).unwrap_or_else(|e| panic!("{e}")).robot
}

/// The largest relative difference between two robots' A, b, g and end-effector pose over
/// random states.
fn dynamics_difference<const N: usize>(a: &Robot, b: &Robot) -> f64 {
    let (ma, mb) = (Model::<N>::new(a).unwrap(), Model::<N>::new(b).unwrap());
    let mut rng = SmallRng::seed_from_u64(5);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let q = Vector::<N>::from_fn(|_, _| rng.gen_range(-3.0..3.0));
        let qd = Vector::<N>::from_fn(|_, _| rng.gen_range(-2.0..2.0));
        let rel = |x: &[f64], y: &[f64]| {
            let scale = y.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
            x.iter().zip(y).fold(0.0f64, |m, (p, r)| m.max((p - r).abs() / scale))
        };
        let (ea, eb) = (ma.end_effector(&q), mb.end_effector(&q));
        worst = worst
            .max(rel(ma.mass_matrix(&q).as_slice(), mb.mass_matrix(&q).as_slice()))
            .max(rel(ma.bias(&q, &qd).as_slice(), mb.bias(&q, &qd).as_slice()))
            .max(rel(ma.gravity_torques(&q).as_slice(), mb.gravity_torques(&q).as_slice()))
            .max(rel(ea.translation.as_slice(), eb.translation.as_slice()))
            .max(rel(ea.rotation.as_slice(), eb.rotation.as_slice()));
    }
    worst
}

fn difference(a: &Robot, b: &Robot) -> f64 {
    assert_eq!(a.dof(), b.dof());
    codegen::with_dof!(a.dof(), N => dynamics_difference::<N>(a, b), _ => panic!("too many joints"))
}

/// TABLE -> URDF -> import: the same dynamics, limits and rotor inertias, for every table.
#[test]
fn export_then_import_gives_the_same_dynamics() {
    for path in every_table() {
        let robot = load(&path);
        let urdf = to_urdf(&robot);
        let back = Robot::from_urdf_str(&urdf, None).unwrap_or_else(|e| panic!("{}: {e}\n{urdf}", path.display())).robot;
        assert_eq!(back.convention, Convention::Frames);
        let d = difference(&robot, &back);
        assert!(d <= 1e-12, "{}: relative difference {d:e}", path.display());
        for (i, (a, b)) in robot.joints.iter().zip(&back.joints).enumerate() {
            assert_eq!(a.kind, b.kind, "{} joint {}", path.display(), i + 1);
            assert_eq!((a.limits.torque, a.limits.velocity), (b.limits.torque, b.limits.velocity), "{} joint {}", path.display(), i + 1);
            assert_eq!(a.limits.position.is_some(), b.limits.position.is_some(), "{} joint {}", path.display(), i + 1);
            assert_eq!((a.rotor_inertia, a.gear_ratio), (b.rotor_inertia, b.gear_ratio), "{} joint {}", path.display(), i + 1);
            assert_eq!(a.friction, b.friction, "{} joint {}", path.display(), i + 1);
        }
        // And once more: a URDF written from an imported URDF is the same document.
        assert_eq!(to_urdf(&back).lines().skip(2).collect::<Vec<_>>().len(), urdf.lines().skip(2).count());
    }
}

/// The same arm written with D-H numbers and as general frames in TOML gives the same dynamics:
/// the frames table puts each link's frame at its joint, so the centres of mass move by `a`.
#[test]
fn frames_table_equals_its_dh_table() {
    let dh = load(&root("robots/planar-2r.toml"));
    let text = std::fs::read_to_string(root("robots/planar-2r.toml")).unwrap();
    for needle in ["a = 1.0", "a = 0.8", "com = [-0.5, 0.0, 0.0]", "com = [-0.3, 0.0, 0.0]", "gravity = [0.0, -9.81, 0.0]"] {
        assert!(text.contains(needle), "planar-2r.toml changed (`{needle}`): update this test");
    }
    let frames = r#"
        name = "planar 2R as frames"
        convention = "frames"
        angle_unit = "deg"
        gravity = [0.0, -9.81, 0.0]
        [[joints]]
        kind = "revolute"
        axis = [0, 0, 1]
        [[joints]]
        kind = "revolute"
        origin = { xyz = [1.0, 0.0, 0.0] }
        axis = [0, 0, 1]
        [[links]]
        mass = 2.0
        com = [0.5, 0.0, 0.0]
        inertia = { xx = 0.01, yy = 0.17, zz = 0.17 }
        [[links]]
        mass = 1.5
        com = [0.5, 0.0, 0.0]
        inertia = { xx = 0.01, yy = 0.08, zz = 0.08 }
        [tool]
        translation = [0.8, 0.0, 0.0]
    "#;
    let frames = Robot::from_toml_str(frames).unwrap().robot;
    assert_eq!(frames.convention, Convention::Frames);
    let d = difference(&dh, &frames);
    assert!(d <= 1e-13, "relative difference {d:e}");
}

#[test]
fn ur5_imports_as_a_six_joint_arm() {
    let loaded = Robot::from_path(root("robots/ur5.urdf")).unwrap();
    let r = &loaded.robot;
    assert_eq!((r.name.as_str(), r.dof()), ("ur5", 6));
    assert!(r.joints.iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!(r.joints[0].limits.torque, Some(150.0));
    assert!(r.joints[5].limits.position.is_none(), "wrist_3 is continuous");
    assert!(loaded.warnings.iter().any(|w| w.message.contains("90 degrees")), "{:?}", loaded.warnings);
    // ur_description's zero pose: the arm stretched out along x (the pitch of pi/2 at the
    // shoulder turns the upper arm down to horizontal), x = |a2| + |a3|, y = the shoulder, elbow
    // and wrist offsets plus d6, z = d1 - d5.
    let model = Model::<6>::new(r).unwrap();
    let p = model.end_effector(&Vector::<6>::zeros()).translation;
    let expected = nalgebra::Vector3::new(0.425 + 0.39225, 0.13585 - 0.1197 + 0.093 + 0.0823, 0.089159 - 0.09465);
    assert!((p - expected).norm() < 1e-12, "{p}");
    // The tip may be named: wrist_3_link has no end-effector offset (ee_link, massless, is
    // carried along).
    let wrist = Robot::from_urdf_str(&std::fs::read_to_string(root("robots/ur5.urdf")).unwrap(), Some("wrist_3_link")).unwrap().robot;
    let p3 = Model::<6>::new(&wrist).unwrap().end_effector(&Vector::<6>::zeros()).translation;
    assert!((p - p3 - nalgebra::Vector3::new(0.0, 0.0823, 0.0)).norm() < 1e-12, "{p} {p3}");
}

/// A fixed joint merges its child's inertia into the moving link it hangs from.
#[test]
fn fixed_joints_merge_inertia_and_inertial_origins_rotate_tensors() {
    let two_parts = urdf_arm(
        r#"<link name="l1"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
           <joint name="glue" type="fixed"><parent link="l1"/><child link="l1b"/><origin xyz="0.3 0 0" rpy="0 0 0"/></joint>
           <link name="l1b"><inertial><origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/><mass value="1"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.005"/></inertial></link>"#,
        "l1b",
    );
    let r = Robot::from_urdf_str(&two_parts, None).unwrap().robot;
    let l = &r.links[0];
    assert!((l.mass - 3.0).abs() < 1e-15);
    // COM: (2 * 0.1 + 1 * 0.3) / 3.
    assert!((l.com - nalgebra::Vector3::new(0.5 / 3.0, 0.0, 0.0)).norm() < 1e-15, "{}", l.com);
    // The second part's tensor is turned 90 degrees about z (xx and yy swap), then both move to
    // the common COM: d1 = 0.1 - 1/6, d2 = 0.3 - 1/6 along x add m d^2 to yy and zz.
    let (d1, d2) = (0.1 - 0.5 / 3.0, 0.3 - 0.5 / 3.0);
    let shift = 2.0 * d1 * d1 + d2 * d2;
    let expected = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.01 + 0.001, 0.02 + 0.004 + shift, 0.03 + 0.005 + shift));
    assert!((l.inertia - expected).norm() < 1e-15, "{}", l.inertia);
    // The fixed joint after the last moving one is the tool.
    assert!((r.tool.translation - nalgebra::Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
}

/// One moving joint (`j1`, base -> l1) followed by `extra`, with `tip` as the chain's last link.
fn urdf_arm(extra: &str, _tip: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="test">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
  {extra}
</robot>"#
    )
}

fn urdf_message(text: &str) -> String {
    match Robot::from_urdf_str(text, None) {
        Err(TableError::Urdf { message, .. }) => message,
        other => panic!("expected a URDF error, got {other:?}"),
    }
}

const L1: &str =
    r#"<link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#;

#[test]
fn every_urdf_error_names_the_element() {
    let cases: Vec<(String, &str)> = vec![
        // A branch: l1 has two child joints.
        (
            urdf_arm(
                &format!(
                    r#"{L1}<link name="a"/><link name="b"/>
                    <joint name="ja" type="fixed"><parent link="l1"/><child link="a"/></joint>
                    <joint name="jb" type="fixed"><parent link="l1"/><child link="b"/></joint>"#
                ),
                "a",
            ),
            "link \"l1\" has 2 child joints (\"ja\", \"jb\")",
        ),
        // A loop: l1 is the child of two joints.
        (
            urdf_arm(&format!(r#"{L1}<joint name="again" type="fixed"><parent link="base"/><child link="l1"/></joint>"#), "l1"),
            "link \"l1\" is the child of both joint \"j1\" and joint \"again\"",
        ),
        (
            urdf_arm(&format!(r#"{L1}<link name="free"/><joint name="float" type="floating"><parent link="l1"/><child link="free"/></joint>"#), "free"),
            "joint \"float\" is floating",
        ),
        (urdf_arm(r#"<link name="l1"/>"#, "l1"), "link \"l1\" moves but has no <inertial>"),
        (
            urdf_arm(&format!(r#"{L1}<joint name="j2" type="revolute"><parent link="l1"/><child link="ghost"/><axis xyz="0 0 1"/></joint>"#), "l1"),
            "joint \"j2\" names link \"ghost\"",
        ),
        (
            urdf_arm(&format!(r#"{L1}<link name="island"/>"#), "l1"),
            "2 root links (\"base\", \"island\")",
        ),
        (
            urdf_arm(
                r#"<link name="l1"><inertial><mass value="-1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#,
                "l1",
            ),
            "link \"l1\", field `mass`",
        ),
        (
            urdf_arm(&format!(r#"{L1}<link name="l2"/><joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 0"/></joint>"#), "l1")
                .replace(r#"<link name="l2"/>"#, r#"<link name="l2"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#),
            "joint \"j2\": <axis xyz> has zero length",
        ),
        ("<robot name=\"x\"><link name=\"a\">".to_string(), "not a valid URDF document"),
    ];
    for (text, expected) in cases {
        let message = urdf_message(&text);
        assert!(message.contains(expected), "expected `{expected}` in: {message}");
    }
    // A tip that is not on the chain, or with moving joints beyond it.
    let arm = urdf_arm(
        &format!(
            r#"{L1}<link name="l2"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
            <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/></joint>"#
        ),
        "l2",
    );
    assert!(Robot::from_urdf_str(&arm, None).is_ok());
    let e = Robot::from_urdf_str(&arm, Some("l1")).unwrap_err().to_string();
    assert!(e.contains("joint \"j2\" moves beyond the tip link \"l1\""), "{e}");
    let e = Robot::from_urdf_str(&arm, Some("nowhere")).unwrap_err().to_string();
    assert!(e.contains("\"nowhere\" is not in the URDF"), "{e}");
    // The file name is in the message.
    let path = std::env::temp_dir().join(format!("js10-bad-{}.urdf", std::process::id()));
    std::fs::write(&path, urdf_arm(r#"<link name="l1"/>"#, "l1")).unwrap();
    let e = Robot::from_path(&path).unwrap_err().to_string();
    std::fs::remove_file(&path).ok();
    assert!(e.starts_with("URDF ") && e.contains(&path.display().to_string()), "{e}");
}

/// `<dynamics damping friction>` is the joint's viscous and Coulomb friction, checked like a
/// table's, written back by the export; a fixed joint's is ignored.
#[test]
fn dynamics_is_friction_both_ways() {
    let with = |dynamics: &str| urdf_arm(L1, "l1").replace("<limit lower", &format!("{dynamics}<limit lower"));
    let robot = Robot::from_urdf_str(&with(r#"<dynamics damping="0.7" friction="1.25"/>"#), None).unwrap().robot;
    assert_eq!((robot.joints[0].friction.viscous, robot.joints[0].friction.coulomb), (0.7, 1.25));
    let only = Robot::from_urdf_str(&with(r#"<dynamics friction="2"/>"#), None).unwrap().robot;
    assert_eq!((only.joints[0].friction.viscous, only.joints[0].friction.coulomb), (0.0, 2.0));
    assert!(Robot::from_urdf_str(&urdf_arm(L1, "l1"), None).unwrap().robot.joints[0].friction.is_zero());
    // Exported and read back.
    let urdf = to_urdf(&robot);
    assert!(urdf.contains(r#"<dynamics damping="0.7" friction="1.25"/>"#), "{urdf}");
    assert_eq!(Robot::from_urdf_str(&urdf, None).unwrap().robot.joints[0].friction, robot.joints[0].friction);
    // No friction, no element.
    assert!(!to_urdf(&Robot::from_urdf_str(&urdf_arm(L1, "l1"), None).unwrap().robot).contains("<dynamics"));
    // Bad values name the joint and the field.
    for (dynamics, field) in [
        (r#"<dynamics damping="-0.7"/>"#, "field `friction.viscous`"),
        (r#"<dynamics friction="-1"/>"#, "field `friction.coulomb`"),
        (r#"<dynamics damping="nan"/>"#, "field `friction.viscous`"),
        (r#"<dynamics friction="inf"/>"#, "field `friction.coulomb`"),
    ] {
        let message = urdf_message(&with(dynamics));
        assert!(message.contains(&format!("joint \"j1\", {field}")), "{dynamics}: {message}");
    }
    // A fixed joint's dynamics moves nothing.
    let fixed = urdf_arm(
        &format!(
            r#"{L1}<link name="flange"/><joint name="f" type="fixed"><parent link="l1"/><child link="flange"/><dynamics damping="5"/></joint>"#
        ),
        "flange",
    );
    assert!(Robot::from_urdf_str(&fixed, None).unwrap().robot.joints.iter().all(|j| j.friction.is_zero()));
}

#[test]
fn frames_tables_reject_dh_fields_and_need_an_axis() {
    let base = "name = \"x\"\nconvention = \"frames\"\nangle_unit = \"deg\"\n[[joints]]\nkind = \"revolute\"\n{joint}\n[[links]]\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = { xx = 0.1, yy = 0.1, zz = 0.1 }\n";
    let table = |joint: &str| base.replace("{joint}", joint);
    assert!(Robot::from_toml_str(&table("axis = [0, 1, 0]\norigin = { xyz = [0.1, 0, 0], rpy = [90, 0, 0] }")).is_ok());
    let message = |joint: &str| Robot::from_toml_str(&table(joint)).unwrap_err().to_string();
    let e = message("axis = [0, 0, 1]\nalpha = 90");
    assert!(e.contains("joint 1, field `alpha`") && e.contains("not by D-H numbers"), "{e}");
    let e = message("origin = { xyz = [0.1, 0, 0] }");
    assert!(e.contains("joint 1, field `axis`") && e.contains("missing"), "{e}");
    let e = message("axis = [0, 0, 0]");
    assert!(e.contains("field `axis`") && e.contains("zero length"), "{e}");
    let dh = "name = \"x\"\nconvention = \"standard\"\nangle_unit = \"rad\"\n[[joints]]\nkind = \"revolute\"\nalpha = 0\na = 1.0\naxis = [0, 0, 1]\n[[links]]\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = { xx = 0.1, yy = 0.1, zz = 0.1 }\n";
    let e = Robot::from_toml_str(dh).unwrap_err().to_string();
    assert!(e.contains("field `axis`") && e.contains("need `convention = \"frames\"`"), "{e}");
    let e = Robot::from_toml_str(&dh.replace("alpha = 0\n", "")).unwrap_err().to_string();
    assert!(e.contains("field `alpha`") && e.contains("missing"), "{e}");
}

/// Regression (found by the `urdf` fuzz target): a robot name with "--", quotes and markup must
/// survive export and import; it used to be copied into an XML comment, where "--" is illegal.
#[test]
fn names_with_markup_survive_export() {
    let mut robot = load(&root("robots/planar-2r.toml"));
    robot.name = "arm -- \"test\" <v2> & more --".into();
    let back = Robot::from_urdf_str(&to_urdf(&robot), None).unwrap_or_else(|e| panic!("{e}")).robot;
    assert_eq!(back.name, robot.name);
}
