//! Straightest geodesics (Polthier & Schmies 1998), used for the offset rays of §4.4.1.
//!
//! Inside a triangle the path is straight. Crossing an edge it keeps its angle to the edge (the
//! unfolding rotation about the edge: `d' = (d·ê) ê + (d·w₁) w₂`, `wᵢ = nᵢ × ê`). A path that hits
//! a vertex (edge parameter within 1e-9 of an end) is nudged onto the edge's interior and goes on
//! through the neighbouring triangle, as geometry-central does mid-trace; the exact vertex rule
//! (equal angles θ(v)/2 on both sides) is not implemented. A path stops at the mesh boundary, at
//! a triangle accepted by the stop predicate, or when its length is used up.

use mesh_core::{Topology, TriMesh, Vec3};

/// Where a trace ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceEnd {
    /// End point.
    pub point: Vec3,
    /// The triangle the end point lies in (for a stop, the accepted triangle, entered at its
    /// edge).
    pub face: usize,
    /// Length travelled.
    pub length: f64,
    /// True when the stop predicate accepted `face`.
    pub stopped: bool,
}

/// A mesh prepared for tracing: topology and unit face normals.
#[derive(Debug, Clone, Copy)]
pub struct Surface<'a> {
    /// The mesh.
    pub mesh: &'a TriMesh,
    /// Its topology.
    pub topo: &'a Topology,
    /// Unit face normals (`mesh_core::geometry::face_normals`).
    pub normals: &'a [Vec3],
}

/// Trace from `start` (a point of triangle `face`) in direction `dir` (projected into the
/// triangle's plane) for at most `max_length`, stopping on entering a triangle `g` with
/// `stop(g)`.
pub fn trace_straightest(
    surface: &Surface<'_>,
    face: usize,
    start: Vec3,
    dir: Vec3,
    max_length: f64,
    stop: &dyn Fn(usize) -> bool,
) -> TraceEnd {
    let Surface { mesh, topo, normals } = *surface;
    let tris = mesh.triangles();
    let mut f = face;
    let mut p = start;
    let n0 = normals[f];
    let mut d = dir - n0 * n0.dot(&dir);
    let dl = d.norm();
    if dl == 0.0 || max_length <= 0.0 {
        return TraceEnd { point: p, face: f, length: 0.0, stopped: false };
    }
    d /= dl;
    let mut travelled = 0.0;
    let mut entry: Option<usize> = None; // mesh edge we entered through
    // Each step crosses one triangle; a geodesic of length L crosses O(L / h) of them.
    for _ in 0..100_000 {
        let t = tris[f];
        let mut best: Option<(f64, f64, usize)> = None; // (s, u, local edge)
        for k in 0..3 {
            let e = topo.face_edges()[f][k];
            if Some(e) == entry {
                continue;
            }
            let (a, b) = (mesh.positions()[t[k]], mesh.positions()[t[(k + 1) % 3]]);
            let ab = b - a;
            let n = normals[f];
            // Solve p + s d = a + u ab in the plane: cross products along n.
            let denom = n.dot(&d.cross(&ab));
            if denom.abs() < 1e-300 {
                continue;
            }
            let ap = a - p;
            let s = n.dot(&ap.cross(&ab)) / denom;
            let u = n.dot(&ap.cross(&d)) / denom;
            if s > 1e-12
                && (-1e-9..=1.0 + 1e-9).contains(&u)
                && best.is_none_or(|(bs, _, _)| s < bs)
            {
                best = Some((s, u, k));
            }
        }
        let Some((s, u, k)) = best else {
            return TraceEnd { point: p, face: f, length: travelled, stopped: false };
        };
        let remaining = max_length - travelled;
        if s >= remaining {
            return TraceEnd {
                point: p + d * remaining,
                face: f,
                length: max_length,
                stopped: false,
            };
        }
        let (a, b) = (mesh.positions()[t[k]], mesh.positions()[t[(k + 1) % 3]]);
        let u = u.clamp(1e-9, 1.0 - 1e-9); // vertex hit: continue through the edge's interior
        p = a + (b - a) * u;
        travelled += s;
        let e = topo.face_edges()[f][k];
        let fs = topo.edge_faces(e);
        if fs.len() != 2 {
            return TraceEnd { point: p, face: f, length: travelled, stopped: false };
        }
        let g = if fs[0] == f { fs[1] } else { fs[0] };
        let eh = (b - a).normalize();
        let (w1, w2) = (normals[f].cross(&eh), normals[g].cross(&eh));
        d = eh * d.dot(&eh) + w2 * d.dot(&w1);
        let ng = normals[g];
        d -= ng * ng.dot(&d);
        let l = d.norm();
        if l == 0.0 {
            return TraceEnd { point: p, face: g, length: travelled, stopped: false };
        }
        d /= l;
        f = g;
        entry = Some(e);
        if stop(g) {
            return TraceEnd { point: p, face: g, length: travelled, stopped: true };
        }
    }
    TraceEnd { point: p, face: f, length: travelled, stopped: false }
}
