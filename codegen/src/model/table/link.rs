//! A table's `[[links]]` entry: numbers, or a closed mesh whose mass properties are computed.

use super::{RawLink, RawMesh, S, Spans, error};
use crate::model::validate::{Item, ValidationError, ValidationErrorKind};
use crate::model::{AngleUnit, Link};
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// A placeholder for a link whose entry has an error (reported in `errors`).
const MISSING: Link =
    Link { mass: 0.0, com: Vector3::new(0.0, 0.0, 0.0), inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0) };

/// Link `i`; a mesh it reads goes to `sources`, what is wrong with it to `errors`.
pub(super) fn read(
    sl: &S<RawLink>,
    i: usize,
    base: Option<&Path>,
    unit: AngleUnit,
    spans: &mut Spans,
    errors: &mut Vec<ValidationError>,
    sources: &mut Vec<PathBuf>,
) -> Link {
    let (it, l) = (Item::Link(i), sl.get_ref());
    if let Some(m) = &l.mass {
        spans.put(it, "mass", m);
    }
    if let Some(c) = &l.com {
        spans.put(it, "com", c);
    }
    if let Some(t) = &l.inertia {
        spans.put(it, "inertia", t);
    }
    match (&l.mesh, &l.mass, &l.com, &l.inertia) {
        (None, Some(mass), Some(com), Some(inertia)) => {
            let t = inertia.get_ref();
            Link {
                mass: *mass.get_ref(),
                com: Vector3::from(*com.get_ref()),
                inertia: Matrix3::new(t.xx, t.xy, t.xz, t.xy, t.yy, t.yz, t.xz, t.yz, t.zz),
            }
        }
        (Some(mesh), None, None, None) => {
            spans.put(it, "mesh", mesh);
            match mesh_link(mesh.get_ref(), base, unit) {
                Ok((link, file)) => {
                    sources.push(file);
                    link
                }
                Err(message) => {
                    errors.push(error(spans, it, "mesh", ValidationErrorKind::Mesh { message }));
                    MISSING
                }
            }
        }
        (Some(mesh), ..) => {
            spans.put(it, "mesh", mesh);
            errors.push(error(spans, it, "mesh", ValidationErrorKind::MeshAndNumbers));
            MISSING
        }
        (None, mass, com, inertia) => {
            spans.put(it, "link", sl);
            let location = spans.locate(it, "link");
            for (field, absent) in [("mass", mass.is_none()), ("com", com.is_none()), ("inertia", inertia.is_none())] {
                if absent {
                    errors.push(ValidationError { item: it, field: field.into(), location, kind: ValidationErrorKind::MissingInertial });
                }
            }
            MISSING
        }
    }
}

/// A link's mass properties from its mesh entry, and the mesh file's path.
#[cfg(feature = "mesh")]
fn mesh_link(m: &RawMesh, base: Option<&Path>, unit: AngleUnit) -> Result<(Link, PathBuf), String> {
    use crate::model::mesh::{Amount, Mesh, Placement};
    let file = base.map_or_else(|| PathBuf::from(&m.file), |b| b.join(&m.file));
    let amount = match (m.density, m.mass) {
        (Some(rho), None) => Amount::Density(rho),
        (None, Some(mass)) => Amount::Mass(mass),
        _ => return Err("give exactly one of `density` (kg/m^3) and `mass` (kg)".into()),
    };
    let mesh = Mesh::from_path(&file).map_err(|e| e.to_string())?;
    let mesh = match m.scale {
        Some(s) => mesh.scaled(s).map_err(|e| e.to_string())?,
        None => mesh,
    };
    let origin = m.origin.as_ref().map_or(Placement::identity(), |o| Placement::from_xyz_rpy(o.xyz, o.rpy.map(|v| unit.to_rad(v))));
    let p = mesh.mass_properties(amount, &origin).map_err(|e| e.to_string())?;
    Ok((Link { mass: p.mass, com: p.com, inertia: p.inertia }, file))
}

#[cfg(not(feature = "mesh"))]
fn mesh_link(_: &RawMesh, _: Option<&Path>, _: AngleUnit) -> Result<(Link, PathBuf), String> {
    Err("this build has no mesh support: enable codegen's feature `mesh`".into())
}
