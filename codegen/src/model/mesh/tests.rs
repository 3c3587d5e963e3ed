use super::*;
use nalgebra::{SymmetricEigen, Unit};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};

// ---- mesh builders -------------------------------------------------------------------------------

type Raw = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// Box [o, o + size], outward counter-clockwise triangles; vertex i has bit 0 = x, bit 1 = y, bit 2 = z.
fn box_mesh(size: [f64; 3], origin: [f64; 3]) -> Raw {
    let vertices = (0..8).map(|i| [0, 1, 2].map(|k| origin[k] + if i >> k & 1 == 1 { size[k] } else { 0.0 })).collect();
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    (vertices, triangles)
}

const BOX_QUADS: [[u32; 4]; 6] = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];

/// Prism on a regular n-gon inscribed in the circle of radius r, axis z, centred at the origin.
fn cylinder_mesh(r: f64, h: f64, n: u32) -> Raw {
    let mut vertices = Vec::new();
    for z in [-h / 2.0, h / 2.0] {
        for i in 0..n {
            let phi = 2.0 * PI * f64::from(i) / f64::from(n);
            vertices.push([r * phi.cos(), r * phi.sin(), z]);
        }
    }
    vertices.push([0.0, 0.0, -h / 2.0]);
    vertices.push([0.0, 0.0, h / 2.0]);
    let (cb, ct) = (2 * n, 2 * n + 1);
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.extend([[i, j, n + j], [i, n + j, n + i], [cb, j, i], [ct, n + i, n + j]]);
    }
    (vertices, triangles)
}

/// Icosahedron subdivided `level` times, vertices on the sphere of radius r.
fn icosphere(r: f64, level: u32) -> Raw {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut vertices: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::new();
        for tri in &triangles {
            let mut mid = |a: u32, b: u32| {
                *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (p, q) = (vertices[a as usize], vertices[b as usize]);
                    vertices.push([0, 1, 2].map(|k| (p[k] + q[k]) / 2.0));
                    vertices.len() as u32 - 1
                })
            };
            let [a, b, c] = *tri;
            let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    for v in &mut vertices {
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        *v = v.map(|c| c * r / norm);
    }
    (vertices, triangles)
}

fn mesh((vertices, triangles): Raw) -> Mesh {
    Mesh::from_triangles(vertices, triangles).unwrap()
}

fn flip(tri: [u32; 3]) -> [u32; 3] {
    [tri[0], tri[2], tri[1]]
}

// ---- assertions ----------------------------------------------------------------------------------

fn assert_close(actual: f64, expected: f64, rel: f64, what: &str) {
    let err = (actual - expected).abs();
    assert!(
        err <= rel * expected.abs().max(f64::MIN_POSITIVE),
        "{what}: {actual} vs {expected} (relative error {:e} > {rel:e})",
        err / expected.abs()
    );
}

/// Entry-wise, relative to the largest entry of `expected` (so near-zero entries are compared absolutely).
fn assert_matrix_close(actual: &Matrix3<f64>, expected: &Matrix3<f64>, rel: f64, what: &str) {
    let err = (actual - expected).amax();
    assert!(
        err <= rel * expected.amax(),
        "{what}: {actual} vs {expected} (error {:e} > {rel:e} of the largest entry)",
        err / expected.amax()
    );
}

fn assert_vector_close(actual: &Vector3<f64>, expected: &Vector3<f64>, tol: f64, what: &str) {
    assert!((actual - expected).amax() <= tol, "{what}: {actual} vs {expected}");
}

/// What any physical inertia tensor satisfies; checked on every valid result.
fn assert_physical(mp: &MassProperties) {
    let i = mp.inertia;
    assert!(mp.mass > 0.0 && mp.volume > 0.0, "{mp:?}");
    assert_eq!(i, i.transpose(), "inertia not symmetric");
    let eigen = SymmetricEigen::try_new(i, 1e-15, 10_000).expect("eigen-decomposition did not converge");
    let mut m: Vec<f64> = eigen.eigenvalues.iter().copied().collect();
    m.sort_by(f64::total_cmp);
    let tol = 1e-9 * m[2];
    assert!(m[0] > 0.0, "inertia not positive definite: principal moments {m:?}");
    assert!(m[0] + m[1] >= m[2] - tol, "triangle inequality violated: {m:?}");
    // Diagonal entries satisfy it in any frame too.
    let d = [i[(0, 0)], i[(1, 1)], i[(2, 2)]];
    for k in 0..3 {
        assert!(d[(k + 1) % 3] + d[(k + 2) % 3] >= d[k] - tol, "diagonal triangle inequality violated: {d:?}");
    }
}

fn props(m: &Mesh, amount: Amount, placement: &Placement) -> MassProperties {
    let mp = m.mass_properties(amount, placement).unwrap_or_else(|e| panic!("{e}"));
    assert_physical(&mp);
    mp
}

fn box_inertia(m: f64, [a, b, c]: [f64; 3]) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b)) * (m / 12.0)
}

// ---- files ---------------------------------------------------------------------------------------

/// A file in the temp directory, unique per process and call, removed on drop.
struct TempFile(PathBuf);

impl TempFile {
    fn new(name: &str, contents: &[u8]) -> TempFile {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("meshdev-{}-{n}-{name}", std::process::id()));
        std::fs::File::create(&path).and_then(|mut f| f.write_all(contents)).unwrap();
        TempFile(path)
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn corners(raw: &Raw) -> impl Iterator<Item = [[f32; 3]; 3]> + '_ {
    raw.1.iter().map(|t| t.map(|i| raw.0[i as usize].map(|c| c as f32)))
}

fn binary_stl(raw: &Raw, header: &[u8]) -> Vec<u8> {
    let triangles: Vec<stl_io::Triangle> =
        corners(raw).map(|c| stl_io::Triangle { normal: stl_io::Normal::new([0.0; 3]), vertices: c.map(stl_io::Vertex::new) }).collect();
    let mut bytes = Vec::new();
    stl_io::write_stl(&mut bytes, triangles.iter()).unwrap();
    bytes[..header.len()].copy_from_slice(header);
    bytes
}

fn ascii_stl(raw: &Raw, first_line: &str, newline: &str) -> String {
    let mut s = format!("{first_line}{newline}");
    for c in corners(raw) {
        s += &format!("  facet normal 0 0 0{newline}    outer loop{newline}");
        for v in c {
            s += &format!("      vertex {:e} {:e} {:e}{newline}", v[0], v[1], v[2]);
        }
        s += &format!("    endloop{newline}  endfacet{newline}");
    }
    s + "endsolid" + newline
}

/// The box as six quads, optionally one group per face with its own copies of the corners
/// (as some exporters write), using relative (negative) indices.
fn box_obj(size: [f64; 3], origin: [f64; 3], groups: bool) -> String {
    let (vertices, _) = box_mesh(size, origin);
    let v = |i: u32| format!("v {} {} {}\n", vertices[i as usize][0], vertices[i as usize][1], vertices[i as usize][2]);
    let mut s = String::from("# box\nmtllib missing.mtl\n");
    if groups {
        for (k, q) in BOX_QUADS.iter().enumerate() {
            s += &format!("g face{k}\n");
            q.iter().for_each(|&i| s += &v(i));
            s += "vn 0 0 1\nf -4//1 -3//1 -2//1 -1//1\n";
        }
    } else {
        (0..8).for_each(|i| s += &v(i));
        s += "o box\nl 1 2\n";
        for q in BOX_QUADS {
            s += &format!("f {} {} {} {}\n", q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1);
        }
    }
    s
}

fn load(name: &str, contents: &[u8]) -> Result<Mesh, MeshError> {
    let file = TempFile::new(name, contents);
    Mesh::from_path(&file.0)
}

/// Box with f32-exact dimensions, so every reader reproduces the closed form exactly.
const SIZE: [f64; 3] = [0.25, 0.5, 2.0];
const ORIGIN: [f64; 3] = [1.0, -3.0, 0.5];

fn assert_is_box(m: &Mesh) {
    assert_eq!((m.vertex_count(), m.triangle_count()), (8, 12));
    let mp = props(m, Amount::Density(1000.0), &Placement::identity());
    let mass = 1000.0 * SIZE.iter().product::<f64>();
    assert_close(mp.mass, mass, 1e-14, "mass");
    assert_vector_close(&mp.com, &Vector3::new(1.125, -2.75, 1.5), 1e-14, "com");
    assert_matrix_close(&mp.inertia, &box_inertia(mass, SIZE), 1e-13, "inertia");
}

// ---- mass properties -----------------------------------------------------------------------------

#[test]
fn box_with_density() {
    let (a, b, c) = (0.3, 0.5, 0.7);
    let m = mesh(box_mesh([a, b, c], [0.1, -0.2, 0.4]));
    let mp = props(&m, Amount::Density(2700.0), &Placement::identity());
    let mass = 2700.0 * a * b * c;
    assert_close(mp.mass, mass, 1e-14, "mass");
    assert_close(mp.volume, a * b * c, 1e-14, "volume");
    assert_vector_close(&mp.com, &Vector3::new(0.1 + a / 2.0, -0.2 + b / 2.0, 0.4 + c / 2.0), 1e-15, "com");
    assert_matrix_close(&mp.inertia, &box_inertia(mass, [a, b, c]), 1e-13, "inertia");
}

#[test]
fn rpy_is_urdf_convention() {
    let (roll, pitch, yaw) = (0.3, -1.1, 2.5);
    let axis = |v: Vector3<f64>, angle| Rotation3::from_axis_angle(&Unit::new_normalize(v), angle).into_inner();
    let expected = axis(Vector3::z(), yaw) * axis(Vector3::y(), pitch) * axis(Vector3::x(), roll);
    let p = Placement::from_xyz_rpy([1.0, 2.0, 3.0], [roll, pitch, yaw]);
    assert_matrix_close(&p.rotation, &expected, 1e-15, "R = Rz Ry Rx");
    assert_eq!(p.translation, Vector3::new(1.0, 2.0, 3.0));
    // Yaw of 90 degrees turns x into y.
    let yaw90 = Placement::from_xyz_rpy([0.0; 3], [0.0, 0.0, PI / 2.0]);
    assert_vector_close(&(yaw90.rotation * Vector3::x()), &Vector3::y(), 1e-15, "yaw");
}

#[test]
fn placed_box_transforms_com_and_inertia() {
    let size = [0.3, 0.5, 0.7];
    let m = mesh(box_mesh(size, [0.1, -0.2, 0.4]));
    let local = props(&m, Amount::Density(1200.0), &Placement::identity());
    let placement = Placement::from_xyz_rpy([0.5, -1.0, 2.0], [0.4, -0.7, 1.9]);
    let placed = props(&m, Amount::Density(1200.0), &placement);
    let r = placement.rotation;
    assert_eq!(placed.mass, local.mass);
    assert_vector_close(&placed.com, &(r * local.com + placement.translation), 1e-14, "com");
    assert_matrix_close(&placed.inertia, &(r * box_inertia(local.mass, size) * r.transpose()), 1e-13, "R I R^T");
    // The rotation genuinely produces products of inertia.
    assert!(placed.inertia[(0, 1)].abs() > 1e-3 * placed.inertia.amax());
    // Same as transforming the vertices themselves.
    let (vertices, triangles) = box_mesh(size, [0.1, -0.2, 0.4]);
    let moved = vertices.iter().map(|v| (r * Vector3::from(*v) + placement.translation).into()).collect();
    let direct = props(&mesh((moved, triangles)), Amount::Density(1200.0), &Placement::identity());
    assert_vector_close(&placed.com, &direct.com, 1e-14, "com vs moved vertices");
    assert_matrix_close(&placed.inertia, &direct.inertia, 1e-12, "inertia vs moved vertices");
}

#[test]
fn cylinder() {
    let (r, h, n) = (0.05, 0.3, 256);
    let m = mesh(cylinder_mesh(r, h, n));
    let mp = props(&m, Amount::Density(7850.0), &Placement::identity());
    // Exact for the inscribed prism: area (n/2) r^2 sin θ, and per unit mass Izz = r^2 (2 + cos θ)/6,
    // Ixx = Iyy = r^2 (2 + cos θ)/12 + h^2/12 (a regular polygon's second moments of area are isotropic).
    let theta = 2.0 * PI / f64::from(n);
    let mass = 7850.0 * f64::from(n) / 2.0 * r * r * theta.sin() * h;
    let radial = r * r * (2.0 + theta.cos());
    let prism = Matrix3::from_diagonal(&Vector3::new(radial / 12.0 + h * h / 12.0, radial / 12.0 + h * h / 12.0, radial / 6.0)) * mass;
    assert_close(mp.mass, mass, 1e-13, "prism mass");
    assert_vector_close(&mp.com, &Vector3::zeros(), 1e-15, "com");
    assert_matrix_close(&mp.inertia, &prism, 1e-13, "prism inertia");
    // Against the true cylinder: the polygon misses a fraction ~θ²/6 = 1e-4 of the area and ~θ²/4 of Izz.
    let cylinder_mass = 7850.0 * PI * r * r * h;
    assert_close(mp.mass, cylinder_mass, 1e-3, "cylinder mass");
    assert_close(mp.inertia[(0, 0)], cylinder_mass * (3.0 * r * r + h * h) / 12.0, 1e-3, "cylinder Ixx");
    assert_close(mp.inertia[(2, 2)], cylinder_mass * r * r / 2.0, 1e-3, "cylinder Izz");
}

#[test]
fn sphere() {
    let r = 0.1;
    let exact_mass = 1000.0 * 4.0 / 3.0 * PI * r * r * r;
    let relative_errors = |level| {
        let m = mesh(icosphere(r, level));
        let mp = props(&m, Amount::Density(1000.0), &Placement::identity());
        // Icosahedral symmetry makes the tensor exactly isotropic, whatever the tessellation error.
        let i = mp.inertia[(0, 0)];
        assert_matrix_close(&mp.inertia, &(Matrix3::identity() * i), 1e-13, "isotropy");
        assert_vector_close(&mp.com, &Vector3::zeros(), 1e-15, "com");
        (m.triangle_count(), mp.mass / exact_mass - 1.0, i / (mp.mass * r * r) / 0.4 - 1.0)
    };
    // The inscribed polyhedron has less material, short by O(h^2) for edge length h: -2.2e-3 in mass and
    // -1.4e-3 in I / (m r^2) with 5120 faces, a quarter of that with 20480.
    let (faces, mass4, gyration4) = relative_errors(4);
    assert_eq!(faces, 5120);
    assert!((-3e-3..0.0).contains(&mass4) && (-2e-3..0.0).contains(&gyration4), "{mass4:e} {gyration4:e}");
    // So Richardson extrapolation from levels 3 and 4 removes the h^2 term and lands on 4/3 π r^3 ρ and 2/5 m r^2.
    let (_, mass3, gyration3) = relative_errors(3);
    let extrapolate = |e3: f64, e4: f64| (4.0 * e4 - e3) / 3.0;
    assert!(extrapolate(mass3, mass4).abs() < 5e-5, "{:e}", extrapolate(mass3, mass4));
    assert!(extrapolate(gyration3, gyration4).abs() < 5e-5, "{:e}", extrapolate(gyration3, gyration4));
}

#[test]
fn mass_amount_sets_total_mass() {
    let m = mesh(cylinder_mesh(0.05, 0.3, 64));
    let placement = Placement::from_xyz_rpy([0.1, 0.2, 0.3], [0.1, 0.2, 0.3]);
    let by_density = props(&m, Amount::Density(1000.0), &placement);
    let by_mass = props(&m, Amount::Mass(2.5), &placement);
    assert_eq!(by_mass.mass, 2.5);
    assert_eq!(by_mass.volume, by_density.volume);
    assert_eq!(by_mass.com, by_density.com);
    assert_matrix_close(&by_mass.inertia, &(by_density.inertia * (2.5 / by_density.mass)), 1e-14, "same shape");
}

#[test]
fn far_from_origin_keeps_precision() {
    // A 10 mm cube 10 km away: the two-pass scheme keeps lever arms small.
    let m = mesh(box_mesh([0.01; 3], [1e4, -2e4, 5e3]));
    let mp = props(&m, Amount::Density(1000.0), &Placement::identity());
    assert_close(mp.mass, 1e-3, 1e-9, "mass");
    assert_vector_close(&mp.com, &Vector3::new(1e4 + 0.005, -2e4 + 0.005, 5e3 + 0.005), 1e-10, "com");
    assert_matrix_close(&mp.inertia, &box_inertia(1e-3, [0.01; 3]), 1e-8, "inertia");
}

#[test]
fn millimetre_mesh_scaled_to_metres() {
    let m = mesh(box_mesh([300.0, 500.0, 700.0], [100.0, -200.0, 400.0])).scaled(0.001).unwrap();
    let mp = props(&m, Amount::Density(1000.0), &Placement::identity());
    let mass = 1000.0 * 0.3 * 0.5 * 0.7;
    assert_close(mp.mass, mass, 1e-13, "mass");
    assert_vector_close(&mp.com, &Vector3::new(0.25, 0.05, 0.75), 1e-15, "com");
    assert_matrix_close(&mp.inertia, &box_inertia(mass, [0.3, 0.5, 0.7]), 1e-13, "inertia");
}

#[test]
fn cavity_is_subtracted() {
    // Hollow box: the inner shell faces inward (negative volume) and lies inside the outer one.
    let (mut vertices, mut triangles) = box_mesh([1.0, 2.0, 3.0], [0.0; 3]);
    let (inner_v, inner_t) = box_mesh([0.5, 1.0, 1.0], [0.25, 0.5, 1.0]);
    triangles.extend(inner_t.into_iter().map(|t| flip(t.map(|i| i + 8))));
    vertices.extend(inner_v);
    let mp = props(&mesh((vertices, triangles)), Amount::Density(1.0), &Placement::identity());
    assert_close(mp.mass, 6.0 - 0.5, 1e-14, "mass");
    assert_vector_close(&mp.com, &Vector3::new(0.5, 1.0, 1.5), 1e-14, "com (symmetric cavity)");
    let expected = box_inertia(6.0, [1.0, 2.0, 3.0]) - box_inertia(0.5, [0.5, 1.0, 1.0]);
    assert_matrix_close(&mp.inertia, &expected, 1e-13, "inertia");
}

#[test]
fn agrees_with_parry_from_trimesh() {
    use parry3d_f64::mass_properties::MassProperties as ParryMassProperties;
    let placement = Placement::identity();
    for raw in [box_mesh([0.3, 0.5, 0.7], [0.1, 0.2, 0.3]), cylinder_mesh(0.05, 0.3, 64), icosphere(0.1, 2)] {
        let ours = props(&mesh(raw.clone()), Amount::Density(1000.0), &placement);
        let points: Vec<Point3<f64>> = raw.0.iter().map(|v| Point3::from(*v)).collect();
        let parry = ParryMassProperties::from_trimesh(1000.0, &points, &raw.1);
        assert_close(ours.mass, parry.mass(), 1e-14, "mass");
        assert_vector_close(&ours.com, &parry.local_com.coords, 1e-15, "com");
        assert_matrix_close(&ours.inertia, &parry.reconstruct_inertia_matrix(), 1e-12, "inertia");
    }
    // Why check() runs first: parry takes |volume|, so an inside-out mesh looks fine to it.
    let (vertices, triangles) = box_mesh([1.0; 3], [0.0; 3]);
    let points: Vec<Point3<f64>> = vertices.iter().map(|v| Point3::from(*v)).collect();
    let flipped: Vec<[u32; 3]> = triangles.into_iter().map(flip).collect();
    assert_close(ParryMassProperties::from_trimesh(1.0, &points, &flipped).mass(), 1.0, 1e-14, "parry inside-out");
}

// ---- invalid meshes and arguments ----------------------------------------------------------------

fn check_error(raw: Raw) -> MeshError {
    let m = mesh(raw);
    let from_check = m.check().expect_err("check() accepted an invalid mesh");
    let from_props = m.mass_properties(Amount::Density(1000.0), &Placement::identity()).expect_err("mass_properties() accepted it");
    assert_eq!(from_check.to_string(), from_props.to_string());
    from_check
}

#[test]
fn open_mesh() {
    let (vertices, mut triangles) = box_mesh([1.0; 3], [0.0; 3]);
    triangles.remove(5);
    let e = check_error((vertices, triangles));
    assert!(matches!(e.kind(), MeshErrorKind::OpenEdge { open_edges: 3, .. }), "{e:?}");
    let s = e.to_string();
    let expected = "the mesh is not closed: edge between vertices 4 (0, 0, 1) and 5 (1, 0, 1) belongs to 1 triangle (every edge must \
                    belong to exactly 2): triangle 2; 3 edges are open in all; fill the hole in the CAD tool or export a solid";
    assert_eq!(s, expected);
}

#[test]
fn inconsistently_oriented() {
    let (vertices, mut triangles) = box_mesh([1.0; 3], [0.0; 3]);
    triangles[7] = flip(triangles[7]);
    let e = check_error((vertices, triangles));
    assert!(matches!(e.kind(), MeshErrorKind::InconsistentOrientation { .. }), "{e:?}");
    let s = e.to_string();
    assert!(s.contains("inconsistently oriented: triangles") && s.contains("7") && s.contains("flip one"), "{s}");
}

#[test]
fn inside_out() {
    let (vertices, triangles) = box_mesh([1.0; 3], [0.0; 3]);
    let e = check_error((vertices, triangles.into_iter().map(flip).collect()));
    assert!(matches!(e.kind(), MeshErrorKind::InsideOut { volume } if (*volume + 1.0).abs() < 1e-12), "{e:?}");
    assert!(e.to_string().contains("inside-out (negative volume -1") && e.to_string().contains("flip all triangles"), "{e}");
}

#[test]
fn inside_out_part_beside_a_correct_one() {
    // Total volume is positive (8 - 1), but the small box cannot be a cavity of the big one.
    let (mut vertices, mut triangles) = box_mesh([2.0; 3], [0.0; 3]);
    let (v2, t2) = box_mesh([1.0; 3], [5.0, 0.0, 0.0]);
    triangles.extend(t2.into_iter().map(|t| flip(t.map(|i| i + 8))));
    vertices.extend(v2);
    let e = check_error((vertices, triangles));
    assert!(matches!(e.kind(), MeshErrorKind::InsideOutPart { triangles: 12, first_triangle: 12, parts: 2, .. }), "{e:?}");
    assert!(e.to_string().contains("centred near (5.5, 0.5, 0.5)"), "{e}");
}

#[test]
fn degenerate_triangles() {
    let (vertices, mut triangles) = box_mesh([1.0; 3], [0.0; 3]);
    triangles[3] = [2, 2, 7];
    let e = check_error((vertices.clone(), triangles));
    assert!(matches!(e.kind(), MeshErrorKind::DegenerateTriangle { triangle: 3, .. }), "{e:?}");
    assert!(e.to_string().contains("degenerate (zero area)"), "{e}");
    // Collinear distinct corners: split the box's edge 0-1 at its midpoint (a T-junction "fixed" with a sliver).
    let (mut vertices, mut triangles) = (vertices, box_mesh([1.0; 3], [0.0; 3]).1);
    vertices.push([0.5, 0.0, 0.0]);
    triangles.push([0, 8, 1]);
    let e = check_error((vertices, triangles));
    assert!(matches!(e.kind(), MeshErrorKind::DegenerateTriangle { triangle: 12, vertices: [0, 8, 1], .. }), "{e:?}");
    // A long thin sliver is not degenerate.
    assert!(!is_degenerate(Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.5, 1e-9, 0.0)));
    assert!(!is_degenerate(Vector3::zeros(), Vector3::new(1e-200, 0.0, 0.0), Vector3::new(0.0, 1e-200, 0.0)));
}

#[test]
fn non_finite_vertex() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (mut vertices, triangles) = box_mesh([1.0; 3], [0.0; 3]);
        vertices[4][1] = bad;
        let e = check_error((vertices, triangles));
        assert!(matches!(e.kind(), MeshErrorKind::NonFiniteVertex { vertex: 4, .. }), "{e:?}");
        assert!(e.to_string().contains("vertex 4 has a non-finite coordinate"), "{e}");
    }
}

#[test]
fn empty_mesh() {
    for raw in [(vec![], vec![]), (vec![[0.0; 3]; 3], vec![])] {
        let e = check_error(raw);
        assert!(matches!(e.kind(), MeshErrorKind::Empty), "{e:?}");
        assert!(e.to_string().contains("no triangles"), "{e}");
    }
}

#[test]
fn non_manifold_edge() {
    // Two boxes sharing the edge x = 1, y = 1 (welded vertices): that edge has four triangles.
    let (mut vertices, mut triangles) = box_mesh([1.0; 3], [0.0; 3]);
    let (v2, t2) = box_mesh([1.0; 3], [1.0, 1.0, 0.0]);
    let mut remap = Vec::new();
    for v in v2 {
        remap.push(vertices.iter().position(|w| *w == v).unwrap_or_else(|| {
            vertices.push(v);
            vertices.len() - 1
        }) as u32);
    }
    triangles.extend(t2.into_iter().map(|t| t.map(|i| remap[i as usize])));
    let e = check_error((vertices, triangles));
    assert!(matches!(e.kind(), MeshErrorKind::NonManifoldEdge { count: 4, .. }), "{e:?}");
    assert!(e.to_string().contains("belongs to 4 triangles"), "{e}");
}

#[test]
fn zero_volume() {
    // A double-sided triangle is closed and consistently oriented, but encloses nothing.
    let e = check_error((vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2], [0, 2, 1]]));
    assert!(matches!(e.kind(), MeshErrorKind::ZeroVolume { .. }), "{e:?}");
    assert!(e.to_string().contains("encloses no volume"), "{e}");
}

#[test]
fn index_out_of_range() {
    let (vertices, mut triangles) = box_mesh([1.0; 3], [0.0; 3]);
    triangles[2][1] = u32::MAX;
    let e = Mesh::from_triangles(vertices, triangles).unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::IndexOutOfRange { triangle: 2, index: u32::MAX, vertex_count: 8 }), "{e:?}");
    assert!(e.to_string().contains("only 8 vertices"), "{e}");
}

#[test]
fn bad_amounts() {
    let m = mesh(box_mesh([1.0; 3], [0.0; 3]));
    for value in [0.0, -1.0, f64::NAN, f64::INFINITY, -0.0] {
        for (amount, text) in [(Amount::Density(value), "density"), (Amount::Mass(value), "mass")] {
            let e = m.mass_properties(amount, &Placement::identity()).unwrap_err();
            assert!(matches!(e.kind(), MeshErrorKind::InvalidAmount { .. }), "{e:?}");
            assert!(e.to_string().starts_with(&format!("the {text} must be finite and greater than 0")), "{e}");
        }
    }
}

#[test]
fn bad_scale_and_placement() {
    for s in [0.0, -0.001, f64::NAN, f64::INFINITY] {
        let e = mesh(box_mesh([1.0; 3], [0.0; 3])).scaled(s).unwrap_err();
        assert!(matches!(e.kind(), MeshErrorKind::InvalidScale(_)), "{e:?}");
    }
    let m = mesh(box_mesh([1.0; 3], [0.0; 3]));
    let mirror = Placement { rotation: Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)), ..Placement::identity() };
    let sheared = Placement { rotation: Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), ..Placement::identity() };
    let nan = Placement::from_xyz_rpy([f64::NAN, 0.0, 0.0], [0.0; 3]);
    for p in [mirror, sheared, nan] {
        let e = m.mass_properties(Amount::Density(1.0), &p).unwrap_err();
        assert!(matches!(e.kind(), MeshErrorKind::InvalidPlacement(_)), "{e:?}");
    }
}

#[test]
fn extreme_coordinates_are_errors_not_panics() {
    let huge = mesh(box_mesh([1.0; 3], [0.0; 3])).scaled(1e80).unwrap();
    let e = huge.mass_properties(Amount::Density(1.0), &Placement::identity()).unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::NotRepresentable), "{e:?}");
    let tiny = mesh(box_mesh([1.0; 3], [0.0; 3])).scaled(1e-120).unwrap();
    let e = tiny.mass_properties(Amount::Density(1.0), &Placement::identity()).unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::NotRepresentable), "{e:?}");
    let overflowing_file = mesh(box_mesh([1e120; 3], [0.0; 3]));
    assert!(matches!(overflowing_file.check().unwrap_err().kind(), MeshErrorKind::NotRepresentable));
}

// ---- readers -------------------------------------------------------------------------------------

#[test]
fn reads_binary_stl() {
    let raw = box_mesh(SIZE, ORIGIN);
    let m = load("box.stl", &binary_stl(&raw, b"")).unwrap();
    assert_is_box(&m);
    // SolidWorks-style header that starts with "solid": still binary, because the size matches.
    assert_is_box(&load("solidworks.STL", &binary_stl(&raw, b"solid part1 exported by SolidWorks")).unwrap());
    // -0.0 and 0.0 weld.
    let signed_zero = box_mesh([1.0; 3], [0.0; 3]);
    let mut negated = signed_zero.clone();
    negated.0.iter_mut().for_each(|v| v[0] = if v[0] == 0.0 { -0.0 } else { v[0] });
    let mut bytes = binary_stl(&signed_zero, b"");
    let half = 84 + 50 * 6;
    bytes[half..].copy_from_slice(&binary_stl(&negated, b"")[half..]);
    assert_eq!(load("zeros.stl", &bytes).unwrap().vertex_count(), 8);
}

#[test]
fn reads_ascii_stl() {
    let raw = box_mesh(SIZE, ORIGIN);
    assert_is_box(&load("box.stl", ascii_stl(&raw, "solid box", "\n").as_bytes()).unwrap());
    // Bare "solid", CRLF, indentation, blank lines.
    let text = ascii_stl(&raw, "\n  solid", "\r\n").replace("endloop", "endloop\r\n");
    assert_is_box(&load("crlf.Stl", text.as_bytes()).unwrap());
    // Two solids in one file (one per body): both are read.
    let second = box_mesh(SIZE, [ORIGIN[0] + 10.0, ORIGIN[1], ORIGIN[2]]);
    let text = ascii_stl(&raw, "solid a", "\n") + ascii_stl(&second, "solid", "\n").as_str();
    let m = load("two.stl", text.as_bytes()).unwrap();
    assert_eq!((m.vertex_count(), m.triangle_count()), (16, 24));
    let mp = props(&m, Amount::Density(1000.0), &Placement::identity());
    assert_close(mp.mass, 2000.0 * SIZE.iter().product::<f64>(), 1e-14, "two solids");
    assert_close(mp.com.x, 6.125, 1e-14, "com x");
}

#[test]
fn reads_obj() {
    let obj = box_obj(SIZE, ORIGIN, false);
    assert_is_box(&load("box.obj", obj.as_bytes()).unwrap());
    // One group per face with duplicated corners, relative indices and v//vn: welded back into a closed box.
    assert_is_box(&load("groups.OBJ", box_obj(SIZE, ORIGIN, true).as_bytes()).unwrap());
}

#[test]
fn obj_keeps_double_precision() {
    let origin = [0.1, 0.2, 0.3];
    let m = load("precise.obj", box_obj([0.3, 0.5, 0.7], origin, false).as_bytes()).unwrap();
    let direct = mesh(box_mesh([0.3, 0.5, 0.7], origin));
    let sorted = |mut v: Vec<[f64; 3]>| {
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v
    };
    assert_eq!(sorted(m.vertices), sorted(direct.vertices));
}

#[test]
fn file_errors_name_the_file() {
    let (vertices, mut triangles) = box_mesh(SIZE, ORIGIN);
    triangles.pop();
    let file = TempFile::new("link2.stl", &binary_stl(&(vertices, triangles), b""));
    let m = Mesh::from_path(&file.0).unwrap();
    let e = m.mass_properties(Amount::Density(1000.0), &Placement::identity()).unwrap_err();
    assert_eq!(e.file(), Some(file.0.as_path()));
    let s = e.to_string();
    assert!(s.starts_with(&format!("{}: the mesh is not closed: edge between vertices", file.0.display())), "{s}");
    // Coordinates are quoted in file units even after scaling.
    let e = m.scaled(0.001).unwrap().check().unwrap_err();
    assert!(e.to_string().contains("(1.25, -2.5, 2.5)"), "{e}");
}

#[test]
fn unknown_or_missing_extension_and_missing_file() {
    for name in ["part.ply", "part.stl.gz", "part"] {
        let e = load(name, b"solid x\nendsolid\n").unwrap_err();
        assert!(matches!(e.kind(), MeshErrorKind::UnknownExtension(_)), "{e:?}");
        assert!(e.to_string().contains("expected .stl or .obj"), "{e}");
    }
    let e = Mesh::from_path(Path::new("/nonexistent/dir/link.stl")).unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::Io(_)), "{e:?}");
    assert!(std::error::Error::source(&e).is_some());
    assert!(e.to_string().starts_with("/nonexistent/dir/link.stl: cannot read the mesh file"), "{e}");
}

#[test]
fn truncated_and_padded_binary_stl() {
    let bytes = binary_stl(&box_mesh(SIZE, ORIGIN), b"");
    let e = load("cut.stl", &bytes[..bytes.len() - 7]).unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::Parse { format: "binary STL", .. }), "{e:?}");
    let s = e.to_string();
    assert!(
        s.contains("truncated") && s.contains("12 triangles") && s.contains("byte offset 677") && s.contains("inside triangle 11"),
        "{s}"
    );
    let e = load("short.stl", &bytes[..40]).unwrap_err();
    assert!(e.to_string().contains("fewer than a binary STL's 84-byte header"), "{e}");
    let mut padded = bytes.clone();
    padded.extend([0; 10]);
    let e = load("padded.stl", &padded).unwrap_err();
    assert!(e.to_string().contains("10 bytes more than the 12 triangles"), "{e}");
    // Header says 0 triangles: parsed, then rejected as empty.
    let e = load("zero.stl", &bytes[..84].iter().enumerate().map(|(i, &b)| if i >= 80 { 0 } else { b }).collect::<Vec<_>>())
        .unwrap()
        .check()
        .unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::Empty), "{e:?}");
}

#[test]
fn ascii_stl_errors_give_lines() {
    let text = ascii_stl(&box_mesh(SIZE, ORIGIN), "solid box", "\n");
    // Facet 2 spans lines 16-22; break its second vertex (line 19).
    let mut lines: Vec<&str> = text.lines().collect();
    assert!(lines[18].trim_start().starts_with("vertex"));
    lines[18] = "      vertex 1.0 oops 2.0";
    let e = load("bad.stl", lines.join("\n").as_bytes()).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e.kind(), MeshErrorKind::Parse { format: "ASCII STL", .. }), "{e:?}");
    assert!(s.contains("(line 16, in facet 2 of this solid)") && s.contains("invalid float"), "{s}");
    // Cut off before "endsolid".
    let e = load("cut.stl", &text.as_bytes()[..text.len() - "endsolid\n".len()]).unwrap_err();
    assert!(e.to_string().contains("cannot parse the ASCII STL file (at the end of the file, in facet 12 of this solid)"), "{e}");
    // Cut inside the last facet.
    let e = load("cut.stl", &text.as_bytes()[..text.len() - "  endfacet\nendsolid\n".len()]).unwrap_err();
    assert!(e.to_string().contains("(line 79, in facet 11 of this solid): EOF while expecting"), "{e}");
    // Junk after the last solid.
    let e = load("junk.stl", (text.clone() + "garbage here\n").as_bytes()).unwrap_err();
    let last = text.lines().count() + 1;
    assert!(e.to_string().contains(&format!("(line {last}): expected \"solid\" or the end of the file, found \"garbage here\"")), "{e}");
}

#[test]
fn obj_errors_give_lines() {
    let obj = box_obj(SIZE, ORIGIN, false).replacen("v 1.25 -3 0.5", "v 1.25 x 0.5", 1);
    let e = load("bad.obj", obj.as_bytes()).unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::Parse { format: "OBJ", .. }), "{e:?}");
    let line = obj.lines().position(|l| l.contains(" x ")).unwrap() + 1;
    assert!(e.to_string().contains(&format!("(line {line})")), "{e}");
    let e = load("index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap_err();
    assert!(e.to_string().contains("out of bounds") && e.to_string().contains("in the object ending at line 4"), "{e}");
    let e = load("zero.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").unwrap_err();
    assert!(matches!(e.kind(), MeshErrorKind::Parse { .. }), "{e:?}");
    // No faces at all: parsed, then rejected as empty.
    assert!(matches!(load("empty.obj", b"# nothing\n").unwrap().check().unwrap_err().kind(), MeshErrorKind::Empty));
}

/// Deterministic xorshift, so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// Anything goes except a panic.
fn exercise(bytes: &[u8], format: Format) {
    if let Ok(m) = Mesh::from_bytes(bytes.to_vec(), format) {
        let _ = m.check();
        if let Ok(mp) = m.mass_properties(Amount::Density(1000.0), &Placement::from_xyz_rpy([1.0; 3], [0.5; 3])) {
            assert!(mp.mass > 0.0 && mp.inertia.iter().all(|x| x.is_finite()));
        }
    }
}

#[test]
fn malformed_input_never_panics() {
    let raw = box_mesh(SIZE, ORIGIN);
    let inputs = [
        (binary_stl(&raw, b""), Format::Stl),
        (binary_stl(&raw, b"solid x"), Format::Stl),
        (ascii_stl(&raw, "solid x", "\n").into_bytes(), Format::Stl),
        (box_obj(SIZE, ORIGIN, false).into_bytes(), Format::Obj),
        (box_obj(SIZE, ORIGIN, true).into_bytes(), Format::Obj),
    ];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for (bytes, format) in &inputs {
        for len in 0..bytes.len() {
            exercise(&bytes[..len], *format);
        }
        for _ in 0..300 {
            let mut mutated = bytes.clone();
            for _ in 0..1 + rng.next() % 4 {
                let i = (rng.next() % mutated.len() as u64) as usize;
                mutated[i] = match rng.next() % 4 {
                    0 => rng.next() as u8,
                    1 => b'-',
                    2 => b'9',
                    _ => 0xff,
                };
            }
            exercise(&mutated, *format);
        }
    }
    // Garbage, including a binary header that declares 4 billion triangles.
    for _ in 0..200 {
        let len = (rng.next() % 300) as usize;
        let garbage: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        exercise(&garbage, Format::Stl);
        exercise(&garbage, Format::Obj);
    }
    let mut huge_count = vec![0u8; 84 + 50];
    huge_count[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    exercise(&huge_count, Format::Stl);
    // NaN and infinity in a binary STL are read, then rejected by check().
    let mut nan = binary_stl(&raw, b"");
    nan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    let e = Mesh::from_bytes(nan, Format::Stl).unwrap().check().unwrap_err();
    assert!(matches!(e.kind, MeshErrorKind::NonFiniteVertex { .. }), "{e:?}");
}
