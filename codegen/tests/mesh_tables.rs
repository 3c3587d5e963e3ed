//! Tables whose links give a mesh instead of numbers: the CAD tool's mass-properties step.

use codegen::model::Robot;
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("js10-mesh-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A binary STL of the box [0, a] x [0, b] x [0, c], outward normals (12 triangles); with
/// `open`, one triangle is left out.
fn write_box(path: &Path, [a, b, c]: [f32; 3], open: bool) {
    let v = |i: usize| [if i & 1 == 1 { a } else { 0.0 }, if i & 2 == 2 { b } else { 0.0 }, if i & 4 == 4 { c } else { 0.0 }];
    // Faces as corner indices (bit 0: x, bit 1: y, bit 2: z), counter-clockwise seen from outside.
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut triangles: Vec<[usize; 3]> = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    if open {
        triangles.pop();
    }
    let mut bytes = vec![0u8; 80];
    bytes.extend((triangles.len() as u32).to_le_bytes());
    for t in &triangles {
        bytes.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
        for &i in t {
            bytes.extend(v(i).iter().flat_map(|x| x.to_le_bytes()));
        }
        bytes.extend(0u16.to_le_bytes());
    }
    std::fs::write(path, bytes).unwrap();
}

fn table(mesh_line: &str) -> String {
    format!(
        "name = \"one link\"\nconvention = \"standard\"\nangle_unit = \"deg\"\n[[joints]]\nkind = \"revolute\"\nalpha = 0\na = 0.5\n\
         [[links]]\n{mesh_line}\n"
    )
}

/// A 0.2 x 0.1 x 0.05 m aluminium box, placed with its corner at (-0.5, 0, 0) in the link frame.
#[test]
fn a_link_mesh_gives_the_closed_form_mass_properties() {
    let dir = scratch("box");
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    // Written in millimetres, as CAD exports are.
    write_box(&dir.join("meshes/link1.stl"), [200.0, 100.0, 50.0], false);
    let path = dir.join("arm.toml");
    let line =
        "mesh = { file = \"meshes/link1.stl\", density = 2700.0, scale = 0.001, origin = { xyz = [-0.5, 0.0, 0.0], rpy = [0, 0, 0] } }";
    std::fs::write(&path, table(line)).unwrap();
    let loaded = Robot::from_path(&path).unwrap();
    let link = &loaded.robot.links[0];
    let (a, b, c) = (0.2, 0.1, 0.05);
    let m = 2700.0 * a * b * c;
    assert!((link.mass - m).abs() < 1e-9 * m, "{}", link.mass);
    assert!((link.com - Vector3::new(-0.5 + a / 2.0, b / 2.0, c / 2.0)).norm() < 1e-9, "{}", link.com);
    let expected = Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b)) * (m / 12.0);
    assert!((link.inertia - expected).norm() < 1e-9 * expected.norm(), "{}", link.inertia);
    // The mesh is an input of the table: a build script reruns when it changes.
    assert_eq!(loaded.sources, vec![dir.join("meshes/link1.stl")]);
    // A rotated placement turns the tensor: 90 degrees about z swaps xx and yy.
    let turned = line.replace("rpy = [0, 0, 0]", "rpy = [0, 0, 90]");
    std::fs::write(&path, table(&turned)).unwrap();
    let link = Robot::from_path(&path).unwrap().robot.links[0];
    assert!((link.inertia[(0, 0)] - expected[(1, 1)]).abs() < 1e-9 * expected.norm());
    // A total mass instead of a density.
    std::fs::write(&path, table("mesh = { file = \"meshes/link1.stl\", mass = 3.0, scale = 0.001 }")).unwrap();
    assert!((Robot::from_path(&path).unwrap().robot.links[0].mass - 3.0).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_meshes_and_mixed_links_are_errors_naming_the_link() {
    let dir = scratch("bad");
    write_box(&dir.join("open.stl"), [0.1, 0.1, 0.1], true);
    let cases = [
        ("mesh = { file = \"open.stl\", density = 1000.0 }", "not closed"),
        ("mesh = { file = \"missing.stl\", density = 1000.0 }", "missing.stl"),
        ("mesh = { file = \"open.stl\" }", "exactly one of `density`"),
        ("mesh = { file = \"open.stl\", density = 1.0 }\nmass = 1.0", "either `mesh` or `mass`"),
        ("mass = 1.0\ncom = [0.0, 0.0, 0.0]", "field `inertia`"),
    ];
    for (line, expected) in cases {
        let path = dir.join("t.toml");
        std::fs::write(&path, table(line)).unwrap();
        let e = Robot::from_path(&path).unwrap_err().to_string();
        assert!(e.contains("link 1") && e.contains(expected), "`{line}`: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
