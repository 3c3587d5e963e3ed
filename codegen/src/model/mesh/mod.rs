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

mod check;
mod error;
mod read;
#[cfg(test)]
mod tests;

pub use error::{Edge, MeshError, MeshErrorKind};

use check::is_degenerate;
use read::{Format, Welder, obj_index_error, read_obj, read_stl};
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
}
