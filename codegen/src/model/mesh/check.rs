//! A mesh's closedness, orientation and volume: what makes its integrals mass properties.

use super::{Edge, Mesh, MeshErrorKind};
use nalgebra::Vector3;
use std::collections::HashMap;

impl Mesh {
    pub(super) fn check_topology(&self) -> Result<(), MeshErrorKind> {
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
            return Err(MeshErrorKind::OpenEdge { edge: Edge { a, b, pa: corner(a), pb: corner(b) }, triangle, open_edges });
        }
        if non_manifold > 0
            && let Some((_, (a, b))) = first(&|e| e.count > 2)
        {
            let count = edges[&(a.min(b), a.max(b))].count;
            return Err(MeshErrorKind::NonManifoldEdge { edge: Edge { a, b, pa: corner(a), pb: corner(b) }, count });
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
    pub(super) fn check_volume(&self) -> Result<f64, MeshErrorKind> {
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
pub(super) fn is_degenerate(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> bool {
    let (u, v) = (b - a, c - a);
    let size = u.amax().max(v.amax());
    if size == 0.0 {
        return true;
    }
    let (u, v) = (u / size, v / size);
    let longest_squared = u.norm_squared().max(v.norm_squared()).max((u - v).norm_squared());
    u.cross(&v).norm() <= 1e-12 * longest_squared
}
