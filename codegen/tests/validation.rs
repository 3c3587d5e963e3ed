//! Table validation: each rule is broken once in an otherwise valid table, and the message must
//! name the item, the field and the line that was broken (found in the test's own text, not
//! hard-coded).

use codegen::model::{Item, Robot, TableError};
use std::path::PathBuf;

/// A valid three-joint table (revolute, prismatic, revolute) using every optional field.
/// Every line that a test breaks is unique, so it can be found by its text.
const VALID: &str = r#"name = "test arm"
convention = "standard"
angle_unit = "deg"
gravity = [0.0, 0.0, -9.81]

[[joints]]
kind = "revolute"
alpha = -90
a = 0.1
d = 0.3
limits = { position = [-170, 170], velocity = 90, torque = 50 }
rotor_inertia = 2.0e-4
gear_ratio = 100
friction = { viscous = 0.8, coulomb = 1.5 }

[[joints]]
kind = "prismatic"
alpha = 0
a = 0.2
theta = 0
offset = 0.05
limits = { position = [0.0, 0.4], velocity = 0.5, torque = 300 }

[[joints]]
kind = "revolute"
alpha = 90
a = 0.0
d = 0.15

[[links]]
mass = 4.0
com = [-0.05, 0.0, 0.1]
inertia = { xx = 0.05, yy = 0.06, zz = 0.03 }

[[links]]
mass = 2.5
com = [0.0, 0.0, -0.2]
inertia = { xx = 0.04, yy = 0.04, zz = 0.002, xy = 0.001 }

[[links]]
mass = 0.8
com = [0.0, 0.0, 0.03]
inertia = { xx = 0.002, yy = 0.002, zz = 0.001 }

[tool]
translation = [0.0, 0.0, 0.1]
rpy = [0.0, 0.0, 30.0]
"#;

/// A table edit and the 1-based line it touched.
struct Edited {
    text: String,
    line: usize,
}

/// Replaces the one line of `VALID` that reads `old` by `new`.
fn replace(old: &str, new: &str) -> Edited {
    let lines: Vec<&str> = VALID.lines().collect();
    let at: Vec<usize> = (0..lines.len()).filter(|&i| lines[i] == old).collect();
    assert_eq!(at.len(), 1, "`{old}` must occur exactly once in the test table");
    let mut out: Vec<&str> = lines.clone();
    out[at[0]] = new;
    Edited { text: out.join("\n") + "\n", line: at[0] + 1 }
}

/// Inserts `new` after the one line of `VALID` that reads `anchor`.
fn insert_after(anchor: &str, new: &str) -> Edited {
    let mut e = replace(anchor, &format!("{anchor}\n{new}"));
    e.line += 1;
    e
}

/// The 1-based line of the `n`-th (from 0) line of `text` that starts with `prefix`.
fn nth_line_starting(text: &str, prefix: &str, n: usize) -> usize {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with(prefix))
        .nth(n)
        .unwrap_or_else(|| panic!("no line {n} starting with `{prefix}`"))
        .0
        + 1
}

/// Loads a table that must be refused by a validation rule; returns the error's message.
#[track_caller]
fn invalid(text: &str) -> String {
    match Robot::from_toml_str(text) {
        Err(e @ TableError::Invalid { .. }) => e.to_string(),
        Err(e) => panic!("expected a validation error, got {e:?}"),
        Ok(_) => panic!("the broken table was accepted:\n{text}"),
    }
}

/// Loads a table that must fail to parse; returns the error's message.
#[track_caller]
fn unparsable(text: &str) -> String {
    match Robot::from_toml_str(text) {
        Err(e @ TableError::Parse { .. }) => e.to_string(),
        Err(e) => panic!("expected a parse error, got {e:?}"),
        Ok(_) => panic!("the broken table was accepted:\n{text}"),
    }
}

/// Asserts that one line of `message` names `item`, `field` and `line`, and contains `detail`.
#[track_caller]
fn assert_names(message: &str, item: &str, field: &str, line: usize, detail: &str) {
    let wanted = format!("{item}, field `{field}` (line {line}, column");
    assert!(
        message.lines().any(|l| l.contains(&wanted) && l.contains(detail)),
        "expected a line with `{wanted}` and `{detail}` in:\n{message}"
    );
}

/// Asserts that a parse error's message gives `line` and contains `detail`.
#[track_caller]
fn assert_parse_at(message: &str, line: usize, detail: &str) {
    assert!(message.contains(&format!("(line {line}, column")), "expected line {line} in: {message}");
    assert!(message.contains(detail), "expected `{detail}` in: {message}");
}

#[test]
fn the_test_table_is_valid() {
    let loaded = Robot::from_toml_str(VALID).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.robot.dof(), 3);
    assert_eq!(loaded.robot.links.len(), 3);
    assert!(loaded.warnings.is_empty(), "unexpected warnings: {:?}", loaded.warnings);
}

#[test]
fn non_finite_numbers() {
    // (line to break, broken line, item, field)
    let cases = [
        ("mass = 2.5", "mass = nan", "link 2", "mass"),
        ("com = [0.0, 0.0, 0.03]", "com = [0.0, nan, 0.03]", "link 3", "com"),
        ("inertia = { xx = 0.05, yy = 0.06, zz = 0.03 }", "inertia = { xx = inf, yy = 0.06, zz = 0.03 }", "link 1", "inertia"),
        ("a = 0.1", "a = inf", "joint 1", "a"),
        ("alpha = 90", "alpha = -inf", "joint 3", "alpha"),
        ("d = 0.15", "d = nan", "joint 3", "d"),
        ("offset = 0.05", "offset = nan", "joint 2", "offset"),
        (
            "limits = { position = [-170, 170], velocity = 90, torque = 50 }",
            "limits = { position = [-170, 170], velocity = inf, torque = 50 }",
            "joint 1",
            "limits.velocity",
        ),
        (
            "limits = { position = [0.0, 0.4], velocity = 0.5, torque = 300 }",
            "limits = { position = [0.0, nan], velocity = 0.5, torque = 300 }",
            "joint 2",
            "limits.position",
        ),
        ("rotor_inertia = 2.0e-4", "rotor_inertia = inf", "joint 1", "rotor_inertia"),
        ("gear_ratio = 100", "gear_ratio = nan", "joint 1", "gear_ratio"),
        ("friction = { viscous = 0.8, coulomb = 1.5 }", "friction = { viscous = nan, coulomb = 1.5 }", "joint 1", "friction.viscous"),
        ("friction = { viscous = 0.8, coulomb = 1.5 }", "friction = { viscous = 0.8, coulomb = inf }", "joint 1", "friction.coulomb"),
        ("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -inf]", "robot", "gravity"),
    ];
    for (old, new, item, field) in cases {
        let e = replace(old, new);
        assert_names(&invalid(&e.text), item, field, e.line, "is not a finite number");
    }
}

/// The tool's fields, like every other field, are located on their own line (not on the
/// `[tool]` header).
#[test]
fn non_finite_tool_fields() {
    let cases = [
        ("translation = [0.0, 0.0, 0.1]", "translation = [inf, 0.0, 0.1]", "translation"),
        ("rpy = [0.0, 0.0, 30.0]", "rpy = [0.0, nan, 30.0]", "rpy"),
    ];
    for (old, new, field) in cases {
        let e = replace(old, new);
        assert_names(&invalid(&e.text), "tool", field, e.line, "is not a finite number");
    }
}

#[test]
fn negative_mass() {
    let e = replace("mass = 2.5", "mass = -2.5");
    assert_names(&invalid(&e.text), "link 2", "mass", e.line, "mass -2.5 kg is negative");
}

#[test]
fn inertia_not_positive_semidefinite() {
    // [[0.04, 0.05], [0.05, 0.04]] has the eigenvalue -0.01.
    let e =
        replace("inertia = { xx = 0.04, yy = 0.04, zz = 0.002, xy = 0.001 }", "inertia = { xx = 0.04, yy = 0.04, zz = 0.002, xy = 0.05 }");
    assert_names(&invalid(&e.text), "link 2", "inertia", e.line, "not positive semi-definite");
}

#[test]
fn inertia_triangle_inequality() {
    // Positive definite, but zz = 0.05 > xx + yy = 0.02.
    let e = replace("inertia = { xx = 0.002, yy = 0.002, zz = 0.001 }", "inertia = { xx = 0.01, yy = 0.01, zz = 0.05 }");
    assert_names(&invalid(&e.text), "link 3", "inertia", e.line, "triangle inequality");
}

#[test]
fn fewer_links_than_joints() {
    // Drop the last [[links]] entry (its header and three lines).
    let cut = nth_line_starting(VALID, "[[links]]", 2);
    let text: String =
        VALID.lines().enumerate().filter(|(i, _)| !(cut - 1..cut + 3).contains(i)).map(|(_, l)| l.to_owned() + "\n").collect();
    let message = invalid(&text);
    assert!(message.contains("robot, field `links`"), "{message}");
    assert!(message.contains("3 joints but 2 links"), "{message}");
    // The message points at the last link given (link 2), where the missing one belongs.
    let second = nth_line_starting(&text, "[[links]]", 1);
    assert!(message.contains(&format!("robot, field `links` (line {second}, column")), "{message}");
}

#[test]
fn more_links_than_joints() {
    let extra = "\n[[links]]\nmass = 0.1\ncom = [0.0, 0.0, 0.0]\ninertia = { xx = 0.001, yy = 0.001, zz = 0.001 }\n";
    let tool = VALID.find("[tool]").unwrap();
    let text = format!("{}{}\n{}", &VALID[..tool], extra.trim_start(), &VALID[tool..]);
    let message = invalid(&text);
    assert!(message.contains("robot, field `links`"), "{message}");
    assert!(message.contains("3 joints but 4 links"), "{message}");
    // The message points at the first unmatched entry, link 4.
    let fourth = nth_line_starting(&text, "[[links]]", 3);
    assert!(message.contains(&format!("robot, field `links` (line {fourth}, column")), "{message}");
}

#[test]
fn no_joints() {
    let text = "name = \"empty\"\nconvention = \"standard\"\nangle_unit = \"rad\"\njoints = []\nlinks = []\n";
    let line = nth_line_starting(text, "joints", 0);
    assert_names(&invalid(text), "robot", "joints", line, "no joints");
}

#[test]
fn theta_on_a_revolute_joint() {
    let e = insert_after("d = 0.15", "theta = 10");
    assert_names(&invalid(&e.text), "joint 3", "theta", e.line, "joint variable of a revolute joint");
}

#[test]
fn d_on_a_prismatic_joint() {
    let e = insert_after("offset = 0.05", "d = 0.1");
    assert_names(&invalid(&e.text), "joint 2", "d", e.line, "joint variable of a prismatic joint");
}

#[test]
fn position_limits_out_of_order() {
    let e = replace(
        "limits = { position = [0.0, 0.4], velocity = 0.5, torque = 300 }",
        "limits = { position = [0.4, 0.0], velocity = 0.5, torque = 300 }",
    );
    assert_names(&invalid(&e.text), "joint 2", "limits.position", e.line, "lower limit 0.4 is above upper limit 0");
    // Equal limits are a legal (locked) range.
    let e = replace(
        "limits = { position = [0.0, 0.4], velocity = 0.5, torque = 300 }",
        "limits = { position = [0.2, 0.2], velocity = 0.5, torque = 300 }",
    );
    Robot::from_toml_str(&e.text).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn non_positive_velocity_and_torque_limits() {
    let limits = "limits = { position = [-170, 170], velocity = 90, torque = 50 }";
    let e = replace(limits, "limits = { position = [-170, 170], velocity = 0, torque = 50 }");
    assert_names(&invalid(&e.text), "joint 1", "limits.velocity", e.line, "must be > 0");
    let e = replace(limits, "limits = { position = [-170, 170], velocity = 90, torque = -50 }");
    assert_names(&invalid(&e.text), "joint 1", "limits.torque", e.line, "limit -50 must be > 0");
}

#[test]
fn negative_rotor_inertia() {
    let e = replace("rotor_inertia = 2.0e-4", "rotor_inertia = -2.0e-4");
    assert_names(&invalid(&e.text), "joint 1", "rotor_inertia", e.line, "is negative");
    // The alias `Jm` is the same field.
    let e = replace("rotor_inertia = 2.0e-4", "Jm = -2.0e-4");
    assert_names(&invalid(&e.text), "joint 1", "rotor_inertia", e.line, "is negative");
}

#[test]
fn negative_friction() {
    let old = "friction = { viscous = 0.8, coulomb = 1.5 }";
    for (new, field) in [
        ("friction = { viscous = -0.8, coulomb = 1.5 }", "friction.viscous"),
        ("friction = { viscous = 0.8, coulomb = -1.5 }", "friction.coulomb"),
        ("friction = { coulomb = -inf }", "friction.coulomb"),
    ] {
        let e = replace(old, new);
        let detail = if new.contains("inf") { "is not a finite number" } else { "must be >= 0" };
        assert_names(&invalid(&e.text), "joint 1", field, e.line, detail);
    }
}

/// The table's friction reaches the joint, each key defaulting to 0; no friction is zero.
#[test]
fn friction_is_read_with_defaults() {
    let robot = Robot::from_toml_str(VALID).unwrap().robot;
    assert_eq!((robot.joints[0].friction.viscous, robot.joints[0].friction.coulomb), (0.8, 1.5));
    assert!(robot.joints[1].friction.is_zero() && robot.joints[2].friction.is_zero());
    let e = replace("friction = { viscous = 0.8, coulomb = 1.5 }", "friction = { coulomb = 2 }");
    let robot = Robot::from_toml_str(&e.text).unwrap().robot;
    assert_eq!((robot.joints[0].friction.viscous, robot.joints[0].friction.coulomb), (0.0, 2.0));
}

#[test]
fn zero_gear_ratio() {
    let e = replace("gear_ratio = 100", "gear_ratio = 0");
    assert_names(&invalid(&e.text), "joint 1", "gear_ratio", e.line, "disconnects the motor");
    let e = replace("gear_ratio = 100", "G = 0.0");
    assert_names(&invalid(&e.text), "joint 1", "gear_ratio", e.line, "disconnects the motor");
}

#[test]
fn unknown_convention() {
    let e = replace("convention = \"standard\"", "convention = \"craig\"");
    assert_parse_at(&unparsable(&e.text), e.line, "`craig`");
}

#[test]
fn unknown_joint_kind() {
    let e = replace("kind = \"prismatic\"", "kind = \"spherical\"");
    assert_parse_at(&unparsable(&e.text), e.line, "`spherical`");
}

#[test]
fn unknown_fields() {
    let cases = [
        insert_after("angle_unit = \"deg\"", "units = \"SI\""),
        insert_after("gear_ratio = 100", "ratio = 100"),
        insert_after("mass = 0.8", "colour = \"red\""),
        insert_after("rpy = [0.0, 0.0, 30.0]", "scale = 2.0"),
        replace("inertia = { xx = 0.05, yy = 0.06, zz = 0.03 }", "inertia = { xx = 0.05, yy = 0.06, zz = 0.03, ixx = 1.0 }"),
        replace(
            "limits = { position = [-170, 170], velocity = 90, torque = 50 }",
            "limits = { position = [-170, 170], velocity = 90, acceleration = 50 }",
        ),
        replace("friction = { viscous = 0.8, coulomb = 1.5 }", "friction = { viscous = 0.8, stiction = 1.5 }"),
    ];
    for (e, field) in cases.iter().zip(["units", "ratio", "colour", "scale", "ixx", "acceleration", "stiction"]) {
        assert_parse_at(&unparsable(&e.text), e.line, &format!("unknown field `{field}`"));
    }
}

#[test]
fn every_error_is_reported() {
    // Two broken fields in different items: both are listed, in table order.
    let e1 = replace("mass = 4.0", "mass = -4.0");
    let text = e1.text.replace("gear_ratio = 100", "gear_ratio = 0");
    let message = invalid(&text);
    let gear = nth_line_starting(&text, "gear_ratio", 0);
    assert_names(&message, "link 1", "mass", e1.line, "negative");
    assert_names(&message, "joint 1", "gear_ratio", gear, "disconnects");
    match Robot::from_toml_str(&text) {
        Err(TableError::Invalid { errors, .. }) => {
            let items: Vec<Item> = errors.0.iter().map(|e| e.item).collect();
            assert_eq!(items, [Item::Joint(0), Item::Link(0)]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn massless_link_with_zero_inertia_is_valid() {
    let e = replace("mass = 0.8", "mass = 0.0");
    let text = e.text.replace("inertia = { xx = 0.002, yy = 0.002, zz = 0.001 }", "inertia = { xx = 0.0, yy = 0.0, zz = 0.0 }");
    let loaded = Robot::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.robot.links[2].mass, 0.0);
    assert_eq!(loaded.robot.links[2].inertia, nalgebra::Matrix3::zeros());
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn gear_ratio_without_rotor_inertia_warns() {
    let e = replace("rotor_inertia = 2.0e-4", "");
    let loaded = Robot::from_toml_str(&e.text).unwrap_or_else(|e| panic!("{e}"));
    let gear = nth_line_starting(&e.text, "gear_ratio", 0);
    let messages: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(messages.len(), 1, "{messages:?}");
    assert!(messages[0].contains(&format!("joint 1, field `gear_ratio` (line {gear}, column")), "{messages:?}");
}

fn js10_path() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../js10-dynamics/js10.toml"))
}

/// The JS-10 table is legal but its link 3 is implausibly light for its inertia: the radius of
/// gyration sqrt(I_max / m) exceeds the reach (the sum of the D-H lengths).
#[test]
fn js10_warns_about_link_3_inertia() {
    let loaded = Robot::from_path(js10_path()).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(js10_path()).unwrap();
    let line = nth_line_starting(&text, "inertia", 2);
    let link3 = loaded.warnings.iter().find(|w| w.item == Item::Link(2) && w.field == "inertia");
    let link3 = link3.unwrap_or_else(|| panic!("no warning for link 3: {:?}", loaded.warnings));
    let message = link3.to_string();
    assert!(message.contains(&format!("link 3, field `inertia` (line {line}, column")), "{message}");
    assert!(message.contains("radius of gyration"), "{message}");

    // Exactly the links whose radius of gyration is beyond the reach are flagged (products of
    // inertia are zero in this table, so the principal moments are the diagonal).
    let robot = &loaded.robot;
    let reach: f64 = robot.joints.iter().map(|j| j.a.abs() + j.d.abs()).sum::<f64>() + robot.tool.translation.norm();
    let expected: Vec<Item> = (0..robot.links.len())
        .filter(|&i| {
            let l = &robot.links[i];
            let largest = l.inertia.diagonal().max();
            (largest / l.mass).sqrt() > reach
        })
        .map(Item::Link)
        .collect();
    let flagged: Vec<Item> = loaded.warnings.iter().filter(|w| w.field == "inertia").map(|w| w.item).collect();
    assert_eq!(flagged, expected);
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("no-such-dir/no-such-table.toml");
    match Robot::from_path(&path) {
        Err(e @ TableError::Io { .. }) => {
            let TableError::Io { path: named, .. } = &e else { unreachable!() };
            assert_eq!(named, &path.display().to_string());
            assert!(e.to_string().contains(&path.display().to_string()), "{e}");
        }
        other => panic!("expected TableError::Io, got {other:?}"),
    }
}

#[test]
fn every_table_in_the_repository_loads() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots"));
    let mut paths: Vec<PathBuf> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect();
    assert!(!paths.is_empty(), "no tables in {}", dir.display());
    paths.push(js10_path());
    for path in paths {
        let loaded = Robot::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
        // As many joints and links as the file has entries.
        let text = std::fs::read_to_string(&path).unwrap();
        let count = |header: &str| text.lines().filter(|l| l.trim() == header).count();
        assert_eq!(loaded.robot.dof(), count("[[joints]]"), "{}", path.display());
        assert_eq!(loaded.robot.links.len(), count("[[links]]"), "{}", path.display());
    }
}
