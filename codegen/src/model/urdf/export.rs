//! Any robot as URDF, for viewers and simulators (see the module documentation of `urdf`).

use super::place;
use crate::model::{JointKind, Robot, Transform};
use nalgebra::Rotation3;
use std::fmt::Write as _;

/// The robot as URDF (see the module's documentation). Numbers are written with Rust's shortest
/// round-trip formatting, so nothing is lost to printing.
pub fn to_urdf(robot: &Robot) -> String {
    let mut out = String::new();
    let name = xml_escape(&robot.name);
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    // The name is not repeated in the comment: "--" is not allowed there (found by fuzzing).
    let _ = writeln!(out, "<!-- Written by js10 export-urdf. Link i's frame is joint i's (axis z). -->");
    let _ = writeln!(out, "<robot name=\"{name}\">");
    let _ = writeln!(out, "  <js10 gravity=\"{}\"/>", triple(robot.gravity.as_slice()));
    let _ = writeln!(out, "  <link name=\"base_link\"/>");
    let n = robot.joints.len();
    for (i, (joint, link)) in robot.joints.iter().zip(&robot.links).enumerate() {
        let tree = if i == 0 { joint.before } else { robot.joints[i - 1].after.compose(&joint.before) };
        let placed = place(link, &joint.after);
        let parent = if i == 0 { "base_link".to_string() } else { format!("link{i}") };
        let kind = match (joint.kind, joint.limits.position) {
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::Revolute, Some(_)) => "revolute",
            (JointKind::Revolute, None) => "continuous",
        };
        let _ = writeln!(out, "  <link name=\"link{}\">", i + 1);
        let _ = writeln!(out, "    <inertial>");
        let _ = writeln!(out, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", triple(placed.com.as_slice()));
        let _ = writeln!(out, "      <mass value=\"{}\"/>", placed.mass);
        let m = placed.inertia;
        let _ = writeln!(
            out,
            "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
            m[(0, 0)],
            m[(0, 1)],
            m[(0, 2)],
            m[(1, 1)],
            m[(1, 2)],
            m[(2, 2)]
        );
        let _ = writeln!(out, "    </inertial>");
        let _ = writeln!(out, "  </link>");
        let _ = writeln!(out, "  <joint name=\"joint{}\" type=\"{kind}\">", i + 1);
        let _ = writeln!(out, "    <parent link=\"{parent}\"/>");
        let _ = writeln!(out, "    <child link=\"link{}\"/>", i + 1);
        let _ = writeln!(out, "    {}", origin(&tree));
        let _ = writeln!(out, "    <axis xyz=\"0 0 1\"/>");
        let l = &joint.limits;
        if kind != "continuous" || l.torque.is_some() || l.velocity.is_some() {
            // URDF needs `effort` and `velocity`; 0 means unknown (and reads back as no limit).
            let [lower, upper] = l.position.unwrap_or([0.0, 0.0]);
            let bounds = if kind == "continuous" { String::new() } else { format!(" lower=\"{lower}\" upper=\"{upper}\"") };
            let _ = writeln!(out, "    <limit effort=\"{}\" velocity=\"{}\"{bounds}/>", l.torque.unwrap_or(0.0), l.velocity.unwrap_or(0.0));
        }
        if !joint.friction.is_zero() {
            let f = &joint.friction;
            let _ = writeln!(out, "    <dynamics damping=\"{}\" friction=\"{}\"/>", f.viscous, f.coulomb);
        }
        if joint.rotor_inertia.is_some() || joint.gear_ratio.is_some() {
            let mut attrs = String::new();
            if let Some(jm) = joint.rotor_inertia {
                let _ = write!(attrs, " rotor_inertia=\"{jm}\"");
            }
            if let Some(g) = joint.gear_ratio {
                let _ = write!(attrs, " gear_ratio=\"{g}\"");
            }
            let _ = writeln!(out, "    <js10{attrs}/>");
        }
        let _ = writeln!(out, "  </joint>");
    }
    let tool = robot.joints[n - 1].after.compose(&robot.tool);
    let _ = writeln!(out, "  <link name=\"tool0\"/>");
    let _ = writeln!(out, "  <joint name=\"tool0_joint\" type=\"fixed\">");
    let _ = writeln!(out, "    <parent link=\"link{n}\"/>");
    let _ = writeln!(out, "    <child link=\"tool0\"/>");
    let _ = writeln!(out, "    {}", origin(&tool));
    let _ = writeln!(out, "  </joint>");
    let _ = writeln!(out, "</robot>");
    out
}

fn origin(t: &Transform) -> String {
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(t.rotation).euler_angles();
    format!("<origin xyz=\"{}\" rpy=\"{}\"/>", triple(t.translation.as_slice()), triple(&[roll, pitch, yaw]))
}

/// Three numbers, shortest round-trip form, -0 written as 0.
fn triple(v: &[f64]) -> String {
    v.iter().map(|x| if *x == 0.0 { "0".to_string() } else { format!("{x}") }).collect::<Vec<_>>().join(" ")
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
