//! Hostile and oversized input: every limit is an error that names it, what was found and the
//! fix; a document just inside each limit loads; strict mode; the right-angle rule. Timing is
//! measured by hand (README), not asserted here.

mod common;

use codegen::model::{
    LoadOptions, MAX_JOINTS_GENERATED, MAX_JOINTS_NUMERIC, MAX_URDF_BYTES, MAX_XML_ATTRIBUTES, MAX_XML_DEPTH, MAX_XML_NODES, Purpose,
    Robot, TableError,
};
use std::f64::consts::FRAC_PI_2;

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// A serial chain of `n` revolute joints, each 0.1 m above the last, with `extra` before
/// `</robot>` and `rpy` on every joint origin. It loads without warnings.
fn chain_with(n: usize, rpy: &str, extra: &str) -> String {
    let mut out = String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n  <link name=\"l0\"/>\n");
    for i in 1..=n {
        out += &format!("  <link name=\"l{i}\">{INERTIAL}</link>\n");
        out += &format!(
            "  <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.1\" rpy=\"{rpy}\"/>\
             <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>\n",
            i - 1
        );
    }
    out + extra + "</robot>\n"
}

fn chain(n: usize) -> String {
    chain_with(n, "0 0 0", "")
}

fn load(text: &str) -> Result<codegen::model::Loaded, TableError> {
    Robot::from_urdf_str(text, None)
}

/// The limit error's fields and message; panics on anything else.
fn limit(text: &str) -> (&'static str, usize, usize, String) {
    match load(text) {
        Err(e @ TableError::Limit { .. }) => {
            let message = e.to_string();
            let TableError::Limit { what, found, limit, .. } = e else { unreachable!() };
            (what, found, limit, message)
        }
        other => panic!("expected a limit error, got {other:?}"),
    }
}

/// `n` nested elements.
fn nested(n: usize) -> String {
    format!("{}{}", "<a>".repeat(n), "</a>".repeat(n))
}

#[test]
fn deep_nesting_is_refused_before_parsing() {
    let doc = format!("<robot name=\"deep\">{}</robot>", nested(20_000));
    let (what, found, max, message) = limit(&doc);
    assert_eq!((what, found, max), ("element nesting depth", 20_001, MAX_XML_DEPTH));
    assert!(message.contains("20001") && message.contains("64") && message.contains("line 1, column"), "{message}");
    assert!(message.contains("robot > link > inertial > origin"), "the fix: {message}");
}

#[test]
fn a_document_just_inside_the_depth_limit_loads() {
    // robot is depth 1: MAX_XML_DEPTH - 1 more.
    let deepest = chain_with(2, "0 0 0", &nested(MAX_XML_DEPTH - 1));
    assert!(load(&deepest).is_ok(), "{:?}", load(&deepest).err());
    let (_, found, _, _) = limit(&chain_with(2, "0 0 0", &nested(MAX_XML_DEPTH)));
    assert_eq!(found, MAX_XML_DEPTH + 1);
}

#[test]
fn too_many_nodes_is_refused_and_the_limit_itself_loads() {
    let arm = chain(2);
    // Every node of this document starts with `<` (no `<` in its values); end tags are no nodes.
    let nodes = arm.matches('<').count() - arm.matches("</").count();
    let pad = |n: usize| chain_with(2, "0 0 0", &"<!---->".repeat(n));
    assert!(load(&pad(MAX_XML_NODES - nodes)).is_ok());
    let (what, found, max, message) = limit(&pad(MAX_XML_NODES - nodes + 1));
    assert_eq!((found, max), (MAX_XML_NODES + 1, MAX_XML_NODES), "{what}");
    assert!(message.contains("200000") && message.contains("split the file"), "{message}");
}

#[test]
fn too_many_attributes_on_one_element_is_refused() {
    let element = |n: usize| format!("<extra {}/>", (0..n).map(|k| format!("a{k}=\"{k} > {k}\"")).collect::<Vec<_>>().join(" "));
    assert!(load(&chain_with(2, "0 0 0", &element(MAX_XML_ATTRIBUTES))).is_ok());
    let (what, found, max, message) = limit(&chain_with(2, "0 0 0", &element(MAX_XML_ATTRIBUTES + 1)));
    assert_eq!((what, found, max), ("attributes on one element", MAX_XML_ATTRIBUTES + 1, MAX_XML_ATTRIBUTES));
    assert!(message.contains("<inertia>"), "{message}");
}

#[test]
fn oversized_documents_are_refused_from_their_length() {
    let arm = chain(2);
    let padded = |bytes: usize| {
        let comment = bytes - arm.len() - "<!---->".len();
        format!("{arm}<!--{}-->", " ".repeat(comment))
    };
    let at_limit = padded(MAX_URDF_BYTES);
    assert_eq!(at_limit.len(), MAX_URDF_BYTES);
    assert!(load(&at_limit).is_ok());
    let (what, found, max, message) = limit(&padded(MAX_URDF_BYTES + 1));
    assert_eq!((what, found, max), ("document size in bytes", MAX_URDF_BYTES + 1, MAX_URDF_BYTES));
    assert!(message.contains("meshes"), "{message}");
}

#[test]
fn an_oversized_file_is_refused_before_it_is_read() {
    let dir = std::env::temp_dir().join(format!("input-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.urdf");
    // A sparse file: its length is what is checked.
    std::fs::File::create(&path).unwrap().set_len(100 << 20).unwrap();
    let e = Robot::from_path(&path).unwrap_err();
    let message = e.to_string();
    assert!(matches!(e, TableError::Limit { found: 104_857_600, .. }), "{message}");
    assert!(message.contains("huge.urdf") && message.contains("16777216"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn any_dtd_is_refused_so_entities_never_expand() {
    let mut laughs = String::from("<?xml version=\"1.0\"?>\n<!DOCTYPE robot [\n  <!ENTITY lol \"lol\">\n");
    for k in 1..=9 {
        laughs += &format!(
            "  <!ENTITY lol{k} \"{}\">\n",
            format!("&lol{};", if k == 1 { String::new() } else { (k - 1).to_string() }).repeat(10)
        );
    }
    laughs += "]>\n<robot name=\"&lol9;\"><link name=\"l0\"/></robot>\n";
    let (what, found, max, message) = limit(&laughs);
    assert_eq!((found, max), (1, 0), "{what}");
    assert!(message.contains("DOCTYPE") && message.contains("not allowed") && message.contains("line 2, column 1"), "{message}");
    // A DOCTYPE without entities too: a robot description has no use for one.
    let plain = chain(2).replacen("<robot", "<!DOCTYPE robot>\n<robot", 1);
    assert_eq!(limit(&plain).2, 0);
}

#[test]
fn markup_inside_values_comments_and_cdata_is_not_counted() {
    // An attribute value may hold `>` but not `<` (the parsers refuse that themselves).
    let values = nested(100).replace('<', "&lt;");
    let hidden = format!("<!-- {} --><extra note=\"{values}\"><![CDATA[{}]]></extra><?pi {} ?>", nested(100), nested(100), nested(100));
    let text = chain_with(2, "0 0 0", &hidden);
    assert!(load(&text).is_ok(), "{:?}", load(&text).err());
}

#[test]
fn a_5000_joint_chain_loads_and_is_refused_for_each_purpose() {
    let robot = load(&chain(5000)).unwrap().robot;
    assert_eq!(robot.dof(), 5000);
    for purpose in [Purpose::Numeric, Purpose::Generate] {
        let e = robot.check_size(purpose).unwrap_err();
        assert!(matches!(e, TableError::TooManyJoints { joints: 5000, limit: 12, .. }), "{e:?}");
        let message = e.to_string();
        assert!(
            message.contains("5000 joints") && message.contains("at most 12") && message.contains("make the others fixed"),
            "{message}"
        );
    }
    assert!(robot.check_size(Purpose::Numeric).unwrap_err().to_string().contains("fixed-size stack arrays"));
}

#[test]
fn twelve_joints_is_the_limit_for_both() {
    assert_eq!((MAX_JOINTS_NUMERIC, MAX_JOINTS_GENERATED), (12, 12));
    let twelve = load(&chain(12)).unwrap().robot;
    assert!(twelve.check_size(Purpose::Numeric).is_ok() && twelve.check_size(Purpose::Generate).is_ok());
    assert!(load(&chain(13)).unwrap().robot.check_size(Purpose::Generate).is_err());
}

#[test]
fn the_builder_and_the_generator_refuse_a_large_robot_before_any_work() {
    let dir = std::env::temp_dir().join(format!("input-limits-builder-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("thirteen.urdf");
    std::fs::write(&table, chain(13)).unwrap();
    let e = codegen::Builder::new().table(&table).out_dir(&dir).cargo_metadata(false).generate().unwrap_err();
    let message = e.to_string();
    assert!(message.contains("thirteen.urdf") && message.contains("13 joints") && message.contains("the code generator"), "{message}");
    let robot = load(&chain(13)).unwrap().robot;
    let e = codegen::generate::generate(&robot, "thirteen.urdf").unwrap_err();
    assert!(matches!(e, codegen::error::GenerateError::TooLarge(_)), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn strict_mode_turns_warnings_into_errors() {
    let strict = LoadOptions { strict: true };
    // The UR5 writes pi/2 as 1.570796325: a warning, an error in strict mode.
    let ur5 = common::root("robots/ur5.urdf");
    assert!(Robot::from_path(&ur5).unwrap().warnings.iter().any(|w| w.message.contains("90 degrees")));
    let e = Robot::from_path_with(&ur5, &strict).unwrap_err();
    let message = e.to_string();
    assert!(matches!(e, TableError::Strict { .. }) && message.contains("ur5.urdf") && message.contains("strict"), "{message}");
    assert!(message.contains("90 degrees"), "{message}");
    // Nothing to warn about: strict changes nothing.
    assert!(Robot::from_urdf_str_with(&chain(3), None, &strict).is_ok());
    // TOML tables too: the JS-10's table has a plausibility warning.
    let js10 = common::root("js10-dynamics/js10.toml");
    assert!(matches!(Robot::from_path_with(&js10, &strict), Err(TableError::Strict { .. })));
    let text = std::fs::read_to_string(common::root("robots/planar-2r.toml")).unwrap();
    assert!(Robot::from_toml_str_with(&text, &strict).is_ok());
}

#[test]
fn impossible_inertias_are_warnings_that_strict_mode_refuses() {
    let bad = r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.5"/>"#;
    let good = r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#;
    // A moving link (like the classic PUMA 560 URDFs' link 1, izz alone): loads with a warning
    // naming the link, generates, and strict mode refuses it.
    let moving = chain(2).replacen(good, bad, 1);
    let loaded = load(&moving).unwrap();
    let warning = loaded.warnings.iter().map(ToString::to_string).find(|w| w.contains("triangle inequality")).expect("a warning");
    assert!(warning.contains("link \"l1\""), "{warning}");
    assert!(codegen::generate::generate(&loaded.robot, "moving.urdf").is_ok());
    let e = Robot::from_urdf_str_with(&moving, None, &LoadOptions { strict: true }).unwrap_err();
    assert!(e.to_string().contains("triangle inequality"), "{e}");
    // Indefinite tensors stay errors.
    let indefinite = chain(2).replacen(good, r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="-0.01"/>"#, 1);
    assert!(load(&indefinite).unwrap_err().to_string().contains("l1"));
    // A camera fixed to the last link: its own tensor is impossible, the merged one is not.
    let small = r#"<inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.001"/>"#;
    let camera = format!(
        r#"<link name="camera"><inertial><mass value="0.01"/>{small}</inertial></link>
        <joint name="mount" type="fixed"><parent link="l2"/><child link="camera"/></joint>"#
    );
    let text = chain_with(2, "0 0 0", &camera);
    let loaded = load(&text).unwrap();
    let warning = loaded.warnings.iter().map(ToString::to_string).find(|w| w.contains("camera")).expect("a warning");
    assert!(warning.contains("triangle inequality"), "{warning}");
    let e = Robot::from_urdf_str_with(&text, None, &LoadOptions { strict: true }).unwrap_err();
    assert!(e.to_string().contains("camera"), "{e}");
}

#[test]
fn right_angles_snap_only_when_written_with_few_digits() {
    let angle = |text: &str| {
        let loaded = load(&chain_with(1, &format!("{text} 0 0"), "")).unwrap();
        let origin = loaded.robot.joints[0].frame.unwrap().origin;
        let snapped = loaded.warnings.iter().any(|w| w.message.contains("90 degrees"));
        (origin.rotation[(2, 1)], snapped)
    };
    // Rotation about x by a: R[2][1] = sin(a), exactly 1 for a snapped pi/2.
    for few in ["1.5708", "1.570796327", "1.570796325", "1.5707963"] {
        assert_eq!(angle(few), (1.0, true), "{few}");
    }
    for deliberate in ["1.5707", "1.570800", "1.5707970", "1.5707963000"] {
        let (sin, snapped) = angle(deliberate);
        assert!(!snapped && sin != 1.0 && (sin - deliberate.parse::<f64>().unwrap().sin()).abs() < 1e-15, "{deliberate}");
    }
    assert_eq!(angle(&FRAC_PI_2.to_string()), (1.0, false), "exactly pi/2 is not a change");
}

#[test]
fn truncated_and_mangled_documents_never_panic() {
    let text = std::fs::read_to_string(common::root("robots/ur5.urdf")).unwrap();
    for end in (0..text.len()).step_by(37) {
        if text.is_char_boundary(end) {
            let _ = load(&text[..end]);
        }
    }
    for (from, to) in [("<", "<<"), (">", ">>"), ("\"", "'"), ("link", "!DOCTYPE"), ("<joint", "<!--"), ("0", "1e999")] {
        let _ = load(&text.replacen(from, to, 3));
    }
}
