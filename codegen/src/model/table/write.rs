//! A robot written as a table: the TOML that [`Robot::from_toml_str`] reads back to the same
//! robot (for `js10 identify`'s identified tables, and for turning a URDF into a table).

use crate::model::{Convention, Joint, JointKind, Link, Robot, Transform};
use nalgebra::Rotation3;
use std::fmt::Write as _;

/// The robot as a TOML table in SI units and radians (`angle_unit = "rad"`), which
/// [`Robot::from_toml_str`] reads back to the same robot.
///
/// - A D-H robot keeps its convention and its D-H numbers (`alpha`, `a`, `d` or `theta`,
///   `offset`), so the joints' transforms read back bit for bit; a `convention = "frames"` robot
///   (a URDF's) writes each joint's `origin = { xyz, rpy }` and `axis`, whose rotation reads back
///   to rounding (`rpy` from the matrix and back).
/// - Every link with its mass, centre of mass and all six entries of its inertia tensor; the
///   limits, `rotor_inertia`, `gear_ratio` and `friction` a joint has; the tool, unless it is the
///   identity; gravity and the name.
/// - Numbers in Rust's shortest round-trip form, always as TOML floats (`2.0`, `1e-5`).
/// - One comment line, `# Written by js10 ...`: a table's own header comment (who measured what)
///   is not part of the robot and is not carried over.
///
/// A frames robot's joint without a frame (a D-H joint built in code) is written as the origin
/// `before` with axis z and offset 0: the same motion, with the offset folded into the origin.
///
/// ```
/// use codegen::model::{Robot, to_table};
/// let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/scara.toml")).unwrap();
/// let robot = Robot::from_toml_str(&text).unwrap().robot;
/// let table = to_table(&robot);
/// assert!(table.starts_with("# Written by js10") && table.contains("angle_unit = \"rad\""));
/// assert_eq!(Robot::from_toml_str(&table).unwrap().robot, robot);
/// ```
pub fn to_table(robot: &Robot) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Written by js10 (codegen::model::to_table): SI units, angles in radians.");
    let _ = writeln!(out, "name = {}", string(&robot.name));
    let _ = writeln!(out, "convention = \"{}\"", robot.convention);
    let _ = writeln!(out, "angle_unit = \"rad\"");
    let _ = writeln!(out, "gravity = {}", array(robot.gravity.as_slice()));
    for joint in &robot.joints {
        let _ = writeln!(out);
        write_joint(&mut out, joint, robot.convention);
    }
    for link in &robot.links {
        let _ = writeln!(out);
        write_link(&mut out, link);
    }
    if !robot.tool.is_identity() {
        let _ = writeln!(out, "\n[tool]");
        let _ = writeln!(out, "translation = {}", array(robot.tool.translation.as_slice()));
        let _ = writeln!(out, "rpy = {}", array(&rpy(&robot.tool)));
    }
    out
}

fn write_joint(out: &mut String, j: &Joint, convention: Convention) {
    let _ = writeln!(out, "[[joints]]");
    let _ = writeln!(out, "kind = \"{}\"", j.kind);
    match (convention, &j.frame) {
        (Convention::Frames, Some(frame)) => {
            let _ =
                writeln!(out, "origin = {{ xyz = {}, rpy = {} }}", array(frame.origin.translation.as_slice()), array(&rpy(&frame.origin)));
            let _ = writeln!(out, "axis = {}", array(frame.axis.as_slice()));
            let _ = writeln!(out, "offset = {}", float(j.offset));
        }
        (Convention::Frames, None) => {
            // `before * joint(q) * after` with `after` the identity (the only frame-less joint
            // a frames robot has, `Joint::from_dh` with `Convention::Frames`).
            let _ = writeln!(out, "origin = {{ xyz = {}, rpy = {} }}", array(j.before.translation.as_slice()), array(&rpy(&j.before)));
            let _ = writeln!(out, "axis = [0.0, 0.0, 1.0]");
        }
        _ => {
            let _ = writeln!(out, "alpha = {}", float(j.alpha));
            let _ = writeln!(out, "a = {}", float(j.a));
            // The other of d and theta is the joint variable, which a table does not give.
            match j.kind {
                JointKind::Revolute => writeln!(out, "d = {}", float(j.d)),
                JointKind::Prismatic => writeln!(out, "theta = {}", float(j.theta)),
            }
            .ok();
            let _ = writeln!(out, "offset = {}", float(j.offset));
        }
    }
    let l = &j.limits;
    let mut limits = Vec::new();
    if let Some(p) = l.position {
        limits.push(format!("position = {}", array(&p)));
    }
    if let Some(v) = l.velocity {
        limits.push(format!("velocity = {}", float(v)));
    }
    if let Some(t) = l.torque {
        limits.push(format!("torque = {}", float(t)));
    }
    if !limits.is_empty() {
        let _ = writeln!(out, "limits = {{ {} }}", limits.join(", "));
    }
    if let Some(jm) = j.rotor_inertia {
        let _ = writeln!(out, "rotor_inertia = {}", float(jm));
    }
    if let Some(g) = j.gear_ratio {
        let _ = writeln!(out, "gear_ratio = {}", float(g));
    }
    if !j.friction.is_zero() {
        let f = &j.friction;
        let _ = writeln!(out, "friction = {{ viscous = {}, coulomb = {} }}", float(f.viscous), float(f.coulomb));
    }
}

fn write_link(out: &mut String, l: &Link) {
    let m = &l.inertia;
    let _ = writeln!(out, "[[links]]");
    let _ = writeln!(out, "mass = {}", float(l.mass));
    let _ = writeln!(out, "com = {}", array(l.com.as_slice()));
    let _ = writeln!(
        out,
        "inertia = {{ xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {} }}",
        float(m[(0, 0)]),
        float(m[(1, 1)]),
        float(m[(2, 2)]),
        float(m[(0, 1)]),
        float(m[(0, 2)]),
        float(m[(1, 2)])
    );
}

/// Roll, pitch, yaw (URDF's convention, as the table reads them) of a transform's rotation.
fn rpy(t: &Transform) -> [f64; 3] {
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(t.rotation).euler_angles();
    [roll, pitch, yaw]
}

/// A TOML float: Rust's shortest round-trip form (`{:?}` always has a `.` or an exponent, so
/// TOML does not read it as an integer), and TOML's words for the non-finite values a robot
/// built in code may hold.
fn float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:?}")
    }
}

fn array(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| float(*x)).collect::<Vec<_>>().join(", "))
}

/// A TOML basic string: quotes, backslashes and control characters escaped.
fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fleet;
    use crate::numeric::{Model, Vector};

    /// The largest difference of the two robots' inverse dynamics (friction included) and
    /// end-effector pose over a few states, relative to the torques' size.
    fn dynamics_difference<const N: usize>(a: &Robot, b: &Robot) -> f64 {
        let (ma, mb) = (Model::<N>::new(a).unwrap(), Model::<N>::new(b).unwrap());
        let mut worst: f64 = 0.0;
        for k in 0..5 {
            let x = k as f64;
            let q = Vector::<N>::from_fn(|i, _| (0.7 * x + 0.3 * i as f64).sin() * 2.0);
            let qd = Vector::<N>::from_fn(|i, _| (1.1 * x - 0.5 * i as f64).cos() * 1.5);
            let qdd = Vector::<N>::from_fn(|i, _| (0.4 * x + 0.9 * i as f64).sin() * 3.0);
            let (ta, tb) = (ma.joint_torques(&q, &qd, &qdd), mb.joint_torques(&q, &qd, &qdd));
            let scale = ta.amax().max(1.0);
            worst = worst.max((ta - tb).amax() / scale);
            let (ea, eb) = (ma.end_effector(&q), mb.end_effector(&q));
            worst = worst.max((ea.translation - eb.translation).amax()).max((ea.rotation - eb.rotation).amax());
        }
        worst
    }

    fn close(a: &Transform, b: &Transform) -> bool {
        (a.rotation - b.rotation).amax() <= 1e-15 && (a.translation - b.translation).amax() <= 1e-15
    }

    /// Every table of the fleet (the UR5's URDF included) reads back from its written table:
    /// D-H robots exactly, frames robots with the joints' transforms to 1e-15; the dynamics to
    /// 1e-13 either way.
    #[test]
    fn fleet_round_trips_through_a_written_table() {
        for (name, robot) in fleet::tables() {
            let text = to_table(&robot);
            let back = Robot::from_toml_str(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}")).robot;
            assert_eq!(text.lines().filter(|l| l.starts_with('#')).count(), 1, "{name}: one comment line");
            if robot.convention == Convention::Frames {
                assert_eq!((&back.name, back.convention, back.gravity), (&robot.name, robot.convention, robot.gravity), "{name}");
                assert_eq!(back.links, robot.links, "{name}");
                for (i, (a, b)) in robot.joints.iter().zip(&back.joints).enumerate() {
                    assert!(close(&a.before, &b.before) && close(&a.after, &b.after), "{name} joint {}", i + 1);
                    assert_eq!(
                        (a.kind, a.offset, a.limits, a.friction),
                        (b.kind, b.offset, b.limits, b.friction),
                        "{name} joint {}",
                        i + 1
                    );
                    assert_eq!((a.rotor_inertia, a.gear_ratio), (b.rotor_inertia, b.gear_ratio), "{name} joint {}", i + 1);
                }
                assert!(close(&robot.tool, &back.tool), "{name}: tool");
            } else {
                assert_eq!(back, robot, "{name}\n{text}");
            }
            let d = crate::with_dof!(robot.dof(), N => dynamics_difference::<N>(&robot, &back), _ => panic!("{name}: too many joints"));
            assert!(d <= 1e-13, "{name}: dynamics differ by {d:e}");
        }
    }

    /// Friction, rotor, limits of every kind, a prismatic joint, a tool rotation and a name that
    /// needs escaping survive; numbers that look like integers are written as floats.
    #[test]
    fn every_field_round_trips() {
        let mut robot = fleet::tables().into_iter().find(|(n, _)| n == "scara.toml").unwrap().1;
        robot.name = "quote \" backslash \\ tab\t".into();
        robot.joints[0].friction = crate::model::Friction { viscous: 0.8, coulomb: 2.0 };
        robot.joints[2].friction = crate::model::Friction { viscous: 1e-5, coulomb: 0.0 };
        robot.joints[1].rotor_inertia = Some(3e-5);
        robot.joints[1].gear_ratio = Some(-50.0);
        robot.tool = Transform::from_xyz_rpy([0.0, 0.01, 0.1], [0.0, 0.0, 0.5]);
        let text = to_table(&robot);
        assert!(text.contains("friction = { viscous = 0.8, coulomb = 2.0 }"), "{text}");
        assert!(text.contains("friction = { viscous = 1e-5, coulomb = 0.0 }"), "{text}");
        assert!(text.contains("gear_ratio = -50.0"), "{text}");
        let back = Robot::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}")).robot;
        assert_eq!(back.name, robot.name);
        assert_eq!(back.joints, robot.joints);
        assert_eq!(back.links, robot.links);
        assert!(close(&back.tool, &robot.tool));
    }

    #[test]
    fn floats_are_toml_floats() {
        for (x, text) in [(2.0, "2.0"), (-0.0, "-0.0"), (1e-5, "1e-5"), (1e20, "1e20"), (0.1, "0.1"), (f64::NEG_INFINITY, "-inf")] {
            assert_eq!(float(x), text);
            let parsed: toml::Table = toml::from_str(&format!("x = {text}")).unwrap();
            assert!(parsed["x"].is_float(), "{text}");
        }
    }
}
