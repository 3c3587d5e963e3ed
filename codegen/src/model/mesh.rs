//! Mass properties (mass, centre of mass, inertia tensor) of a robot link from a closed triangle mesh.
//!
//! The integration itself is parry's (`parry3d_f64::mass_properties::details`, the same functions
//! `parry3d_f64::MassProperties::from_trimesh` is built from). We sum them here instead of calling
//! `from_trimesh` because that returns a physics-engine representation (inverse square roots of the
//! principal moments): getting the tensor back needs an eigen-decomposition (nalgebra's, which iterates
//! without a bound), drops negative moments, and `from_trimesh` takes the absolute value of the volume,
//! so an inside-out mesh silently yields a plausible answer. We reject such meshes in [`Mesh::check`].
//!
//! Indices in error messages are 0-based. Triangles are numbered in file order; vertices in order of
//! first appearance after welding (see [`Mesh::from_path`]), so messages also give coordinates, in the
//! file's units, which is what one can look up in the CAD tool.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fmt;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Point3, Rotation3, Vector3};
use parry3d_f64::mass_properties::details::{tetrahedron_unit_inertia_tensor_wrt_point, trimesh_signed_volume_and_center_of_mass};
use parry3d_f64::shape::Tetrahedron;

/// How much material: a density (kg/m^3, with the mesh in metres) or the total mass (kg) from a datasheet or scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amount {
    Density(f64),
    Mass(f64),
}

/// The mesh's frame in the link frame: `p_link = rotation * p_mesh + translation` (URDF `<origin>`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub translation: Vector3<f64>,
    pub rotation: Matrix3<f64>,
}

impl Default for Placement {
    fn default() -> Self {
        Self::identity()
    }
}

impl Placement {
    pub fn identity() -> Self {
        Placement { translation: Vector3::zeros(), rotation: Matrix3::identity() }
    }

    /// URDF convention: roll about fixed x, then pitch about fixed y, then yaw about fixed z,
    /// i.e. `R = Rz(yaw) Ry(pitch) Rx(roll)`, radians.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        // nalgebra applies roll, then pitch, then yaw about the fixed axes: exactly URDF's order.
        let rotation = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
        Placement { translation: Vector3::from(xyz), rotation }
    }

    /// `rotation` is a public field, so it may be anything; `R I R^T` is only the inertia in the link frame for a proper rotation.
    fn validate(&self) -> Result<(), String> {
        if !self.translation.iter().chain(self.rotation.iter()).all(|x| x.is_finite()) {
            return Err("the placement has a non-finite translation or rotation entry".into());
        }
        let deviation = (self.rotation.transpose() * self.rotation - Matrix3::identity()).amax();
        if deviation > 1e-9 || self.rotation.determinant() <= 0.0 {
            return Err(format!(
                "the placement rotation is not a proper rotation matrix (|R^T R - I| = {deviation:e}, det R = {}); \
                 build it with Placement::from_xyz_rpy or from a unit quaternion",
                self.rotation.determinant()
            ));
        }
        Ok(())
    }
}

/// Mass properties expressed in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// kg
    pub mass: f64,
    /// m^3 (after [`Mesh::scaled`])
    pub volume: f64,
    /// Centre of mass in the link frame.
    pub com: Vector3<f64>,
    /// About the centre of mass, axes parallel to the link frame, kg m^2 (URDF `<inertia>`; products of inertia
    /// are the off-diagonal entries with their sign, e.g. `ixy = inertia[(0, 1)] = -∫ x y dm`).
    pub inertia: Matrix3<f64>,
}

/// A triangle mesh; the indices always refer to existing vertices (checked on construction).
#[derive(Debug, Clone)]
pub struct Mesh {
    /// In file units; [`Mesh::scaled`] only records the factor, so error messages can quote file coordinates.
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    scale: f64,
    source: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Stl,
    Obj,
}

impl Mesh {
    /// Reads `.stl` (binary or ASCII, detected from the content) or `.obj` (faces fan-triangulated), by
    /// case-insensitive extension.
    ///
    /// Vertices whose coordinates are bitwise equal (after turning -0.0 into 0.0) are welded into one, so
    /// that the triangles of an STL (which repeats every corner) or of an OBJ split into groups share
    /// edges. Welding is exact on purpose: CAD exporters write a shared corner identically each time,
    /// whereas welding within a tolerance can merge distinct vertices of small features and make a valid
    /// mesh non-manifold. STL coordinates are single precision (the format's, and stl_io's for ASCII).
    pub fn from_path(path: &Path) -> Result<Mesh, MeshError> {
        let with_file = |kind| MeshError { file: Some(path.to_path_buf()), kind };
        let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        let format = match extension.as_deref() {
            Some("stl") => Format::Stl,
            Some("obj") => Format::Obj,
            _ => return Err(with_file(MeshErrorKind::UnknownExtension(extension))),
        };
        let bytes = std::fs::read(path).map_err(|e| with_file(MeshErrorKind::Io(e)))?;
        let mut mesh = Mesh::from_bytes(bytes, format).map_err(with_file)?;
        mesh.source = Some(path.to_path_buf());
        Ok(mesh)
    }

    /// Takes the topology as given (no welding). Fails only for an index that has no vertex; everything else
    /// is reported by [`Mesh::check`], so that the error can point at the first problem.
    pub fn from_triangles(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Mesh, MeshError> {
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::new(MeshErrorKind::IndexOutOfRange { triangle: t, index, vertex_count: vertices.len() }));
            }
        }
        Ok(Mesh { vertices, triangles, scale: 1.0, source: None })
    }

    /// Unit conversion to metres, e.g. 0.001 for a CAD export in millimetres. Factors multiply.
    pub fn scaled(mut self, scale: f64) -> Result<Mesh, MeshError> {
        let total = self.scale * scale;
        // A negative factor would mirror the mesh (turning it inside-out), so only positive ones are units.
        if !(scale.is_finite() && scale > 0.0 && total.is_finite() && total > 0.0) {
            return Err(self.error(MeshErrorKind::InvalidScale(scale)));
        }
        self.scale = total;
        Ok(self)
    }

    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Checks that the mesh bounds a solid whose mass properties mean something: not empty, finite
    /// coordinates, no zero-area triangle, closed (every edge in exactly two triangles), consistently
    /// oriented (the two triangles of an edge traverse it in opposite directions), outward (positive
    /// volume; a separate part with negative volume must lie inside another part, as a cavity does) and
    /// non-zero volume. Self-intersections are not detected.
    pub fn check(&self) -> Result<(), MeshError> {
        self.validate().map(|_| ()).map_err(|kind| self.error(kind))
    }

    /// Calls [`Mesh::check`] first. With [`Amount::Mass`] the density is taken as uniform.
    pub fn mass_properties(&self, amount: Amount, placement: &Placement) -> Result<MassProperties, MeshError> {
        let (what, value) = match amount {
            Amount::Density(d) => ("density", d),
            Amount::Mass(m) => ("mass", m),
        };
        if !(value.is_finite() && value > 0.0) {
            return Err(self.error(MeshErrorKind::InvalidAmount { what, value }));
        }
        placement.validate().map_err(|m| self.error(MeshErrorKind::InvalidPlacement(m)))?;
        self.check()?;

        let s = self.scale;
        let points: Vec<Point3<f64>> = self.vertices.iter().map(|v| Point3::new(v[0] * s, v[1] * s, v[2] * s)).collect();
        // Same two passes as parry's `MassProperties::from_trimesh`: volume and centre of mass with the vertex mean
        // as apex, then the inertia with the centre of mass as apex (small lever arms, so little cancellation).
        let (volume, com) = trimesh_signed_volume_and_center_of_mass(&points, &self.triangles);
        if !(volume.is_finite() && volume > 0.0 && com.iter().all(|c| c.is_finite())) {
            return Err(self.error(MeshErrorKind::NotRepresentable));
        }
        let mut unit_inertia = Matrix3::zeros();
        for tri in &self.triangles {
            let [a, b, c] = tri.map(|i| points[i as usize]);
            let tet_volume = Tetrahedron::new(com, a, b, c).signed_volume();
            unit_inertia += tetrahedron_unit_inertia_tensor_wrt_point(&com, &com, &a, &b, &c) * tet_volume;
        }
        let (mass, density) = match amount {
            Amount::Density(d) => (d * volume, d),
            Amount::Mass(m) => (m, m / volume),
        };
        let r = placement.rotation;
        let inertia = r * (unit_inertia * density) * r.transpose();
        // Exactly symmetric, as URDF stores only six entries.
        let inertia = (inertia + inertia.transpose()) * 0.5;
        let com = r * com.coords + placement.translation;
        if !(mass.is_finite() && mass > 0.0 && com.iter().chain(inertia.iter()).all(|x| x.is_finite())) {
            return Err(self.error(MeshErrorKind::NotRepresentable));
        }
        Ok(MassProperties { mass, volume, com, inertia })
    }

    fn error(&self, kind: MeshErrorKind) -> MeshError {
        MeshError { file: self.source.clone(), kind }
    }

    fn from_bytes(bytes: Vec<u8>, format: Format) -> Result<Mesh, MeshErrorKind> {
        let mut welder = Welder::default();
        let mut triangles = Vec::new();
        match format {
            Format::Stl => {
                for corners in read_stl(bytes)? {
                    triangles.push([welder.index(corners[0])?, welder.index(corners[1])?, welder.index(corners[2])?]);
                }
            }
            Format::Obj => {
                for model in read_obj(&bytes)? {
                    let mesh = &model.mesh;
                    let remap =
                        mesh.positions.chunks_exact(3).map(|p| welder.index([p[0], p[1], p[2]])).collect::<Result<Vec<u32>, _>>()?;
                    for t in mesh.indices.chunks_exact(3) {
                        let corner = |i: u32| remap.get(i as usize).copied().ok_or_else(|| obj_index_error(i, remap.len()));
                        triangles.push([corner(t[0])?, corner(t[1])?, corner(t[2])?]);
                    }
                }
            }
        }
        Ok(Mesh { vertices: welder.vertices, triangles, scale: 1.0, source: None })
    }

    /// Returns the signed volume in file units (cubed).
    fn validate(&self) -> Result<f64, MeshErrorKind> {
        if self.triangles.is_empty() {
            return Err(MeshErrorKind::Empty);
        }
        if let Some((vertex, &coords)) = self.vertices.iter().enumerate().find(|(_, v)| !v.iter().all(|c| c.is_finite())) {
            return Err(MeshErrorKind::NonFiniteVertex { vertex, coords });
        }
        let p = |i: u32| Vector3::from(self.vertices[i as usize]);
        for (t, tri) in self.triangles.iter().enumerate() {
            if is_degenerate(p(tri[0]), p(tri[1]), p(tri[2])) {
                return Err(MeshErrorKind::DegenerateTriangle {
                    triangle: t,
                    vertices: *tri,
                    corners: tri.map(|i| self.vertices[i as usize]),
                });
            }
        }
        self.check_topology()?;
        self.check_volume()
    }

    fn check_topology(&self) -> Result<(), MeshErrorKind> {
        struct EdgeUse {
            count: usize,
            triangles: [usize; 2],
            forward: [bool; 2],
        }
        let edges_of = |tri: &[u32; 3]| [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])];
        let mut edges: HashMap<(u32, u32), EdgeUse> = HashMap::with_capacity(self.triangles.len() * 3 / 2);
        for (t, tri) in self.triangles.iter().enumerate() {
            for (a, b) in edges_of(tri) {
                let e = edges.entry((a.min(b), a.max(b))).or_insert(EdgeUse { count: 0, triangles: [0; 2], forward: [false; 2] });
                if e.count < 2 {
                    e.triangles[e.count] = t;
                    e.forward[e.count] = a < b;
                }
                e.count += 1;
            }
        }
        // Scanning in triangle order (not HashMap order) makes the reported edge deterministic.
        let first = |bad: &dyn Fn(&EdgeUse) -> bool| {
            self.triangles
                .iter()
                .enumerate()
                .flat_map(|(t, tri)| edges_of(tri).map(|e| (t, e)))
                .find(|(_, (a, b))| bad(&edges[&((*a).min(*b), (*a).max(*b))]))
        };
        let corner = |i: u32| self.vertices[i as usize];
        let (mut open_edges, mut non_manifold, mut inconsistent) = (0, 0, 0);
        for e in edges.values() {
            match e.count {
                1 => open_edges += 1,
                2 => inconsistent += usize::from(e.forward[0] == e.forward[1]),
                _ => non_manifold += 1,
            }
        }
        if open_edges > 0
            && let Some((triangle, (a, b))) = first(&|e| e.count == 1)
        {
            return Err(MeshErrorKind::OpenEdge { a, b, pa: corner(a), pb: corner(b), triangle, open_edges });
        }
        if non_manifold > 0
            && let Some((_, (a, b))) = first(&|e| e.count > 2)
        {
            let count = edges[&(a.min(b), a.max(b))].count;
            return Err(MeshErrorKind::NonManifoldEdge { a, b, pa: corner(a), pb: corner(b), count });
        }
        if inconsistent > 0
            && let Some((_, (a, b))) = first(&|e| e.forward[0] == e.forward[1])
        {
            let e = &edges[&(a.min(b), a.max(b))];
            return Err(MeshErrorKind::InconsistentOrientation { triangles: e.triangles, a, b });
        }
        Ok(())
    }

    /// Volumes per connected part, so that one inside-out body beside a correct one is caught even when
    /// the total is positive; a part with negative volume is accepted only where it can be a cavity.
    fn check_volume(&self) -> Result<f64, MeshErrorKind> {
        let n = self.vertices.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn find(parent: &mut [u32], mut i: u32) -> u32 {
            while parent[i as usize] != i {
                parent[i as usize] = parent[parent[i as usize] as usize];
                i = parent[i as usize];
            }
            i
        }
        for tri in &self.triangles {
            for &other in &tri[1..] {
                let (ra, rb) = (find(&mut parent, tri[0]), find(&mut parent, other));
                if ra != rb {
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
        // Reference point near the mesh: the volume of a closed part does not depend on it, its rounding does.
        let reference = self.vertices.iter().fold(Vector3::zeros(), |s, v| s + Vector3::from(*v)) / n as f64;
        struct Part {
            volume: f64,
            lo: Vector3<f64>,
            hi: Vector3<f64>,
            triangles: usize,
            first_triangle: usize,
        }
        let mut part_of_root = vec![usize::MAX; n];
        let mut parts: Vec<Part> = Vec::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            let root = find(&mut parent, tri[0]) as usize;
            if part_of_root[root] == usize::MAX {
                part_of_root[root] = parts.len();
                let inf = Vector3::repeat(f64::INFINITY);
                parts.push(Part { volume: 0.0, lo: inf, hi: -inf, triangles: 0, first_triangle: t });
            }
            let part = &mut parts[part_of_root[root]];
            let [a, b, c] = tri.map(|i| Vector3::from(self.vertices[i as usize]) - reference);
            part.volume += a.dot(&b.cross(&c)) / 6.0;
            part.triangles += 1;
            for v in tri.map(|i| Vector3::from(self.vertices[i as usize])) {
                part.lo = part.lo.inf(&v);
                part.hi = part.hi.sup(&v);
            }
        }
        let volume: f64 = parts.iter().map(|p| p.volume).sum();
        if !volume.is_finite() {
            return Err(MeshErrorKind::NotRepresentable);
        }
        let lo = parts.iter().fold(Vector3::repeat(f64::INFINITY), |l, p| l.inf(&p.lo));
        let hi = parts.iter().fold(Vector3::repeat(f64::NEG_INFINITY), |h, p| h.sup(&p.hi));
        // Rounding in the volume sum is ~1e-15 of the bounding box's diagonal cubed; a real solid is far above 1e-12 of it.
        let diagonal = (hi - lo).norm();
        if volume.abs() <= 1e-12 * diagonal * diagonal * diagonal {
            return Err(MeshErrorKind::ZeroVolume { volume });
        }
        if parts.iter().any(|p| p.volume > 0.0) {
            let contains = |outer: &Part, inner: &Part| (0..3).all(|k| outer.lo[k] <= inner.lo[k] && inner.hi[k] <= outer.hi[k]);
            if let Some(p) = parts.iter().find(|p| p.volume < 0.0 && !parts.iter().any(|q| q.volume > 0.0 && contains(q, p))) {
                return Err(MeshErrorKind::InsideOutPart {
                    volume: p.volume,
                    triangles: p.triangles,
                    first_triangle: p.first_triangle,
                    centre: ((p.lo + p.hi) * 0.5).into(),
                    parts: parts.len(),
                });
            }
        }
        if volume < 0.0 {
            return Err(MeshErrorKind::InsideOut { volume });
        }
        Ok(volume)
    }
}

/// Zero area up to rounding: the sine of the triangle's largest angle below 1e-12. Scale-free, so that
/// tiny (e.g. metre-scaled micro) features are not flagged and no square underflows.
fn is_degenerate(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> bool {
    let (u, v) = (b - a, c - a);
    let size = u.amax().max(v.amax());
    if size == 0.0 {
        return true;
    }
    let (u, v) = (u / size, v / size);
    let longest_squared = u.norm_squared().max(v.norm_squared()).max((u - v).norm_squared());
    u.cross(&v).norm() <= 1e-12 * longest_squared
}

#[derive(Default)]
struct Welder {
    vertices: Vec<[f64; 3]>,
    index_of: HashMap<[u64; 3], u32>,
}

impl Welder {
    fn index(&mut self, p: [f64; 3]) -> Result<u32, MeshErrorKind> {
        // -0.0 + 0.0 == +0.0, so both zeros get one key; NaNs stay distinct, and check() rejects them anyway.
        let key = p.map(|c| (c + 0.0).to_bits());
        if let Some(&i) = self.index_of.get(&key) {
            return Ok(i);
        }
        let i = u32::try_from(self.vertices.len()).map_err(|_| MeshErrorKind::TooManyVertices)?;
        self.vertices.push(p);
        self.index_of.insert(key, i);
        Ok(i)
    }
}

fn obj_index_error(index: u32, vertex_count: usize) -> MeshErrorKind {
    MeshErrorKind::Parse {
        format: "OBJ",
        message: format!("a face refers to vertex {index} of an object with {vertex_count} vertices"),
        location: None,
    }
}

fn parse_error(format: &'static str, message: impl Into<String>, location: Option<String>) -> MeshErrorKind {
    MeshErrorKind::Parse { format, message: message.into(), location }
}

type Corners = [[f64; 3]; 3];

fn read_stl(bytes: Vec<u8>) -> Result<Vec<Corners>, MeshErrorKind> {
    let len = bytes.len() as u64;
    let declared = bytes.get(80..84).map(|c| u64::from(u32::from_le_bytes([c[0], c[1], c[2], c[3]])));
    // Size first: SolidWorks and others start binary headers with "solid", so that word alone does not mean ASCII.
    if declared.is_some_and(|n| 84 + 50 * n == len) || !looks_ascii(&bytes) { read_binary_stl(bytes) } else { read_ascii_stl(&bytes) }
}

fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    let rest = &bytes[start..];
    rest.starts_with(b"solid") && rest.get(5).is_none_or(|b| b.is_ascii_whitespace())
}

fn read_binary_stl(mut bytes: Vec<u8>) -> Result<Vec<Corners>, MeshErrorKind> {
    const FORMAT: &str = "binary STL";
    let len = bytes.len() as u64;
    if len < 84 {
        return Err(parse_error(
            FORMAT,
            format!(
                "the file has {len} bytes, fewer than a binary STL's 84-byte header, and does not start with \"solid\" as an ASCII STL does"
            ),
            None,
        ));
    }
    let n = u64::from(u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]));
    let expected = 84 + 50 * n;
    if len < expected {
        return Err(parse_error(
            FORMAT,
            format!(
                "the file is truncated: its header declares {n} triangles, which take {expected} bytes, but it has {len} (it ends inside triangle {})",
                (len - 84) / 50
            ),
            Some(format!("byte offset {len}")),
        ));
    }
    if len > expected {
        return Err(parse_error(
            FORMAT,
            format!(
                "the file has {} bytes more than the {n} triangles declared in its header take ({expected} bytes): the count is wrong or this is not an STL",
                len - expected
            ),
            Some(format!("byte offset {expected}")),
        ));
    }
    // stl_io decides ASCII vs binary by reading the first line and looking for "solid ". The header is free text,
    // so a newline at byte 0 makes that probe read one byte and fail, whatever the exporter wrote there.
    bytes[0] = b'\n';
    let mut cursor = Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| parse_error(FORMAT, e.to_string(), None))?;
    // The count was checked against the file size, so this allocation is bounded by it.
    let mut triangles = Vec::with_capacity(n as usize);
    for (k, t) in reader.enumerate() {
        let t = t.map_err(|e| parse_error(FORMAT, e.to_string(), Some(format!("triangle {k}, byte offset {}", 84 + 50 * k as u64))))?;
        triangles.push(t.vertices.map(|v| v.0.map(f64::from)));
    }
    Ok(triangles)
}

/// Drives stl_io once per `solid ... endsolid` block (stl_io stops at the first `endsolid`, and some exporters
/// write one solid per body), and maps its errors to line numbers: stl_io reads exactly seven non-blank lines per
/// facet, so the facet it failed in is known.
fn read_ascii_stl(bytes: &[u8]) -> Result<Vec<Corners>, MeshErrorKind> {
    const FORMAT: &str = "ASCII STL";
    let mut lines = Vec::new();
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            lines.push(start..i + 1);
            start = i + 1;
        }
    }
    if start < bytes.len() {
        lines.push(start..bytes.len());
    }
    let blank = |l: usize| bytes[lines[l].clone()].iter().all(u8::is_ascii_whitespace);
    // Line index of the `count`-th (0-based) non-blank line after line `after`.
    let nonblank_after = |after: usize, count: usize| (after + 1..lines.len()).filter(|&l| !blank(l)).nth(count);
    let at_line = |l: Option<usize>| Some(l.map_or("at the end of the file".to_string(), |l| format!("line {}", l + 1)));
    let binary_hint =
        if bytes.contains(&0) { " (the file contains NUL bytes: it may be a binary STL whose size does not match its header)" } else { "" };

    let mut triangles = Vec::new();
    let mut line = 0;
    loop {
        while line < lines.len() && blank(line) {
            line += 1;
        }
        if line == lines.len() {
            return Ok(triangles);
        }
        let text = &bytes[lines[line].clone()];
        let indent = text.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(0);
        if !looks_ascii(&text[indent..]) {
            let shown = String::from_utf8_lossy(&text[indent..text.len().min(indent + 40)]).trim_end().to_string();
            return Err(parse_error(
                FORMAT,
                format!("expected \"solid\" or the end of the file, found \"{shown}\"{binary_hint}"),
                at_line(Some(line)),
            ));
        }
        // stl_io wants "solid " at byte 0; a bare "solid" line, or an indented one, is valid STL too. Lines stay aligned.
        // The block ends with the first "endsolid" line (stl_io stops there or fails earlier), which keeps the copy
        // below linear in the file size however many solids there are.
        let keyword_end = lines[line].start + indent + 5;
        let block_end = (line + 1..lines.len())
            .find(|&l| bytes[lines[l].clone()].split(u8::is_ascii_whitespace).find(|t| !t.is_empty()) == Some(b"endsolid"))
            .map_or(bytes.len(), |l| lines[l].end);
        let block: Cow<[u8]> = if indent == 0 && bytes.get(keyword_end) == Some(&b' ') {
            Cow::Borrowed(&bytes[lines[line].start..block_end])
        } else {
            Cow::Owned([b"solid ".as_slice(), &bytes[keyword_end..block_end]].concat())
        };
        let mut cursor = Cursor::new(block.as_ref());
        let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| parse_error(FORMAT, e.to_string(), at_line(Some(line))))?;
        let mut facets = 0;
        for t in reader {
            match t {
                Ok(t) => triangles.push(t.vertices.map(|v| v.0.map(f64::from))),
                Err(e) => {
                    let location = at_line(nonblank_after(line, 7 * facets)).map(|l| format!("{l}, in facet {} of this solid", facets));
                    return Err(parse_error(FORMAT, format!("{e}{binary_hint}"), location));
                }
            }
            facets += 1;
        }
        // Past this solid's "endsolid" line.
        match nonblank_after(line, 7 * facets) {
            Some(end) => line = end + 1,
            None => return Ok(triangles),
        }
    }
}

fn read_obj(bytes: &[u8]) -> Result<Vec<tobj::Model>, MeshErrorKind> {
    #[allow(clippy::needless_update)] // tobj has more fields when its "merging"/"reordering" features are on.
    let options = tobj::LoadOptions {
        triangulate: true,
        // Indices into positions (not per position/normal/uv combination), so shared corners stay shared.
        single_index: false,
        // `p` and `l` elements would otherwise become zero-area triangles.
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut cursor = Cursor::new(bytes);
    // Materials are irrelevant to mass, so referenced .mtl files are not opened.
    let loaded = tobj::load_obj_buf(&mut cursor, &options, |_| Ok(Default::default()));
    match loaded {
        Ok((models, _materials)) => Ok(models),
        Err(e) => {
            // tobj reads line by line through our cursor, so its position is the end of the line that failed.
            let consumed = &bytes[..(cursor.position() as usize).min(bytes.len())];
            let line = consumed.strip_suffix(b"\n").unwrap_or(consumed).iter().filter(|&&b| b == b'\n').count() + 1;
            use tobj::LoadError as E;
            let line_local = matches!(
                e,
                E::PositionParseError
                    | E::NormalParseError
                    | E::TexcoordParseError
                    | E::FaceParseError
                    | E::ColorParseError
                    | E::ScalingByZeroError
                    | E::UnrecognizedCharacter
                    | E::InvalidObjectName
                    | E::ReadError
            );
            // Index errors are found when tobj finishes an object (at the next `o`/`g` line or the end of the file).
            let location = if line_local { format!("line {line}") } else { format!("in the object ending at line {line}") };
            Err(parse_error("OBJ", e.to_string(), Some(location)))
        }
    }
}

/// An error with the file it concerns, if any. `Display` says what is wrong and how to fix it.
#[derive(Debug)]
pub struct MeshError {
    file: Option<PathBuf>,
    kind: MeshErrorKind,
}

/// What went wrong; coordinates are in the file's units.
#[derive(Debug)]
#[non_exhaustive]
pub enum MeshErrorKind {
    Io(std::io::Error),
    /// The lower-cased extension, if the name has one.
    UnknownExtension(Option<String>),
    Parse {
        format: &'static str,
        message: String,
        location: Option<String>,
    },
    Empty,
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        vertex_count: usize,
    },
    TooManyVertices,
    NonFiniteVertex {
        vertex: usize,
        coords: [f64; 3],
    },
    DegenerateTriangle {
        triangle: usize,
        vertices: [u32; 3],
        corners: [[f64; 3]; 3],
    },
    OpenEdge {
        a: u32,
        b: u32,
        pa: [f64; 3],
        pb: [f64; 3],
        triangle: usize,
        open_edges: usize,
    },
    NonManifoldEdge {
        a: u32,
        b: u32,
        pa: [f64; 3],
        pb: [f64; 3],
        count: usize,
    },
    InconsistentOrientation {
        triangles: [usize; 2],
        a: u32,
        b: u32,
    },
    InsideOut {
        volume: f64,
    },
    InsideOutPart {
        volume: f64,
        triangles: usize,
        first_triangle: usize,
        centre: [f64; 3],
        parts: usize,
    },
    ZeroVolume {
        volume: f64,
    },
    InvalidAmount {
        what: &'static str,
        value: f64,
    },
    InvalidScale(f64),
    InvalidPlacement(String),
    /// Coordinates (times the scale) so large or small that volume or inertia over- or underflows f64.
    NotRepresentable,
}

impl MeshError {
    fn new(kind: MeshErrorKind) -> Self {
        MeshError { file: None, kind }
    }

    pub fn kind(&self) -> &MeshErrorKind {
        &self.kind
    }

    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }
}

struct Pt([f64; 3]);

impl fmt::Display for Pt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {}, {})", self.0[0], self.0[1], self.0[2])
    }
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MeshErrorKind as K;
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        match &self.kind {
            K::Io(e) => write!(f, "cannot read the mesh file: {e}"),
            K::UnknownExtension(Some(ext)) => {
                write!(f, "unknown mesh file extension \".{ext}\": expected .stl or .obj (any case); export or convert the mesh to STL")
            }
            K::UnknownExtension(None) => write!(f, "the file name has no extension: expected .stl or .obj (any case)"),
            K::Parse { format, message, location } => {
                write!(f, "cannot parse the {format} file")?;
                if let Some(location) = location {
                    write!(f, " ({location})")?;
                }
                write!(f, ": {message}; re-export the mesh from the CAD tool")
            }
            K::Empty => write!(f, "the mesh has no triangles; export the solid body, not an empty selection"),
            K::IndexOutOfRange { triangle, index, vertex_count } => write!(
                f,
                "triangle {triangle} refers to vertex {index}, but there are only {vertex_count} vertices (indices are 0-based); fix the triangle list"
            ),
            K::TooManyVertices => write!(f, "the mesh has more distinct vertices than 32-bit indices can number; simplify it"),
            K::NonFiniteVertex { vertex, coords } => write!(
                f,
                "vertex {vertex} has a non-finite coordinate {}; the file is corrupt or the exporter overflowed: re-export it",
                Pt(*coords)
            ),
            K::DegenerateTriangle { triangle, vertices, corners } => write!(
                f,
                "triangle {triangle} (vertices {}, {}, {} at {}, {}, {}) is degenerate (zero area); remove it, or re-export with \
                 a cleaner tessellation",
                vertices[0],
                vertices[1],
                vertices[2],
                Pt(corners[0]),
                Pt(corners[1]),
                Pt(corners[2])
            ),
            K::OpenEdge { a, b, pa, pb, triangle, open_edges } => write!(
                f,
                "the mesh is not closed: edge between vertices {a} {} and {b} {} belongs to 1 triangle (every edge must belong to \
                 exactly 2): triangle {triangle}; {open_edges} edge{} in all; fill the hole in the CAD tool or export a solid",
                Pt(*pa),
                Pt(*pb),
                if *open_edges == 1 { " is open" } else { "s are open" }
            ),
            K::NonManifoldEdge { a, b, pa, pb, count } => write!(
                f,
                "the mesh is not a simple closed surface: edge between vertices {a} {} and {b} {} belongs to {count} triangles (every \
                 edge must belong to exactly 2); separate the solids that touch along it, or remove duplicate or internal faces",
                Pt(*pa),
                Pt(*pb)
            ),
            K::InconsistentOrientation { triangles, a, b } => write!(
                f,
                "the mesh is inconsistently oriented: triangles {} and {} traverse edge ({a}, {b}) in the same direction; flip one \
                 (recompute normals)",
                triangles[0], triangles[1]
            ),
            K::InsideOut { volume } => {
                write!(f, "the mesh is inside-out (negative volume {volume}, file units): flip all triangles (reverse their vertex order)")
            }
            K::InsideOutPart { volume, triangles, first_triangle, centre, parts } => write!(
                f,
                "one of the {parts} separate parts of the mesh is inside-out: the part with {triangles} triangles (the first is triangle \
                 {first_triangle}) centred near {} has negative volume {volume} and does not lie inside another part, so it is not a \
                 cavity; flip that part's triangles",
                Pt(*centre)
            ),
            K::ZeroVolume { volume } => write!(
                f,
                "the mesh encloses no volume ({volume}, file units): it is a flat or double-sided surface, not a solid; export a solid body"
            ),
            K::InvalidAmount { what, value } => {
                let unit = if *what == "density" { "kg/m^3" } else { "kg" };
                write!(f, "the {what} must be finite and greater than 0 {unit}, not {value}")
            }
            K::InvalidScale(s) => write!(f, "the scale must be finite and greater than 0, not {s} (0.001 converts millimetres to metres)"),
            K::InvalidPlacement(message) => write!(f, "{message}"),
            K::NotRepresentable => write!(
                f,
                "volume or inertia is not representable in f64: the coordinates times the scale are too large or too small; check the scale"
            ),
        }
    }
}

impl std::error::Error for MeshError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            MeshErrorKind::Io(e) => Some(e),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SymmetricEigen, Unit};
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
        let triangles: Vec<stl_io::Triangle> = corners(raw)
            .map(|c| stl_io::Triangle { normal: stl_io::Normal::new([0.0; 3]), vertices: c.map(stl_io::Vertex::new) })
            .collect();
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
        assert!(
            e.to_string().contains(&format!("(line {last}): expected \"solid\" or the end of the file, found \"garbage here\"")),
            "{e}"
        );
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
}
