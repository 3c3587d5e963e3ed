//! What can be wrong with a mesh, and messages that say how to fix it.

use std::fmt;
use std::path::{Path, PathBuf};

/// An error with the file it concerns, if any. `Display` says what is wrong and how to fix it.
#[derive(Debug)]
pub struct MeshError {
    pub(super) file: Option<PathBuf>,
    pub(super) kind: MeshErrorKind,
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
        edge: Edge,
        triangle: usize,
        open_edges: usize,
    },
    NonManifoldEdge {
        edge: Edge,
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
    pub(super) fn new(kind: MeshErrorKind) -> Self {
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

/// An edge of the mesh: its vertices' indices and positions (file units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub a: u32,
    pub b: u32,
    pub pa: [f64; 3],
    pub pb: [f64; 3],
}

impl fmt::Display for Edge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "edge between vertices {} {} and {} {}", self.a, Pt(self.pa), self.b, Pt(self.pb))
    }
}

impl fmt::Display for Pt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {}, {})", self.0[0], self.0[1], self.0[2])
    }
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        use MeshErrorKind as K;
        // Exhaustive, so that a new kind must be given a message.
        match &self.kind {
            K::Io(_)
            | K::UnknownExtension(_)
            | K::Parse { .. }
            | K::Empty
            | K::IndexOutOfRange { .. }
            | K::TooManyVertices
            | K::NonFiniteVertex { .. } => fmt_input(&self.kind, f),
            K::DegenerateTriangle { .. }
            | K::OpenEdge { .. }
            | K::NonManifoldEdge { .. }
            | K::InconsistentOrientation { .. }
            | K::InsideOut { .. }
            | K::InsideOutPart { .. }
            | K::ZeroVolume { .. } => fmt_surface(&self.kind, f),
            K::InvalidAmount { .. } | K::InvalidScale(_) | K::InvalidPlacement(_) | K::NotRepresentable => fmt_amount(&self.kind, f),
        }
    }
}

/// Messages about reading the file and its vertex and triangle lists.
fn fmt_input(kind: &MeshErrorKind, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    use MeshErrorKind as K;
    match kind {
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
        // The other groups' kinds (dispatched in `MeshError::fmt`).
        _ => Ok(()),
    }
}

/// Messages about the surface: degenerate, open, non-manifold, misoriented or volumeless.
fn fmt_surface(kind: &MeshErrorKind, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    use MeshErrorKind as K;
    match kind {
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
        K::OpenEdge { edge, triangle, open_edges } => write!(
            f,
            "the mesh is not closed: {edge} belongs to 1 triangle (every edge must belong to exactly 2): triangle {triangle}; \
             {open_edges} edge{} in all; fill the hole in the CAD tool or export a solid",
            if *open_edges == 1 { " is open" } else { "s are open" }
        ),
        K::NonManifoldEdge { edge, count } => write!(
            f,
            "the mesh is not a simple closed surface: {edge} belongs to {count} triangles (every edge must belong to exactly 2); \
             separate the solids that touch along it, or remove duplicate or internal faces"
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
        // The other groups' kinds (dispatched in `MeshError::fmt`).
        _ => Ok(()),
    }
}

/// Messages about the amount of material, the scale and the placement.
fn fmt_amount(kind: &MeshErrorKind, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    use MeshErrorKind as K;
    match kind {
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
        // The other groups' kinds (dispatched in `MeshError::fmt`).
        _ => Ok(()),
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
