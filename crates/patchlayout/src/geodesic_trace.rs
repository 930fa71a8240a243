//! Straightest geodesics (Polthier & Schmies 1998), used for the offset rays of §4.4.1.
//!
//! Inside a triangle the path is straight. Crossing an edge it keeps its angle to the edge (the
//! unfolding rotation about the edge: `d' = (d·ê) ê + (d·w₁) w₂`, `wᵢ = nᵢ × ê`). Through a
//! vertex `v` (edge parameter within 1e-9 of an end) it leaves so that the angles on both sides
//! are equal, `θ(v)/2` with `θ(v)` the vertex's total angle: starting from the reversed incoming
//! direction, corner angles are accumulated around the fan until `θ/2` is reached; in that
//! triangle the direction is `cos r û₁ + sin r û₂` (`r` the remaining angle, `û₁` the fan edge
//! entered, `û₂` its in-plane perpendicular into the triangle). A path stops at the mesh boundary
//! (boundary edge or vertex), at a triangle accepted by the stop predicate, or when its length is
//! used up.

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
    trace(surface, face, start, dir, max_length, stop, None)
}

/// [`trace_straightest`] that also appends every edge and vertex crossing to `path` (not the
/// start, not the end point), so that `start`, `path…`, end is a polyline on the surface.
pub fn trace_straightest_path(
    surface: &Surface<'_>,
    face: usize,
    start: Vec3,
    dir: Vec3,
    max_length: f64,
    path: &mut Vec<Vec3>,
) -> TraceEnd {
    trace(surface, face, start, dir, max_length, &|_| false, Some(path))
}

fn trace(
    surface: &Surface<'_>,
    face: usize,
    start: Vec3,
    dir: Vec3,
    max_length: f64,
    stop: &dyn Fn(usize) -> bool,
    mut path: Option<&mut Vec<Vec3>>,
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
    let mut from_vertex: Option<usize> = None; // vertex we left from (its edges are skipped)
    // Each step crosses one triangle; a geodesic of length L crosses O(L / h) of them.
    for _ in 0..100_000 {
        let t = tris[f];
        let mut best: Option<(f64, f64, usize)> = None; // (s, u, local edge)
        let mut on_edge: Option<(f64, f64, usize)> = None; // the start lies on this edge
        for k in 0..3 {
            let e = topo.face_edges()[f][k];
            if Some(e) == entry || from_vertex.is_some_and(|v| t[k] == v || t[(k + 1) % 3] == v) {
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
            } else if s.abs() <= 1e-12 && (-1e-9..=1.0 + 1e-9).contains(&u) {
                on_edge = Some((0.0, u, k));
            }
        }
        // A start on the triangle's boundary heading out of it: cross that edge first.
        if best.is_none() && travelled == 0.0 && entry.is_none() {
            best = on_edge;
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
        travelled += s;
        if !(1e-9..=1.0 - 1e-9).contains(&u) {
            let v = if u < 0.5 { t[k] } else { t[(k + 1) % 3] };
            p = mesh.positions()[v];
            if let Some(path) = path.as_deref_mut() {
                path.push(p);
            }
            let Some((g, dn)) = leave_vertex(surface, f, v, d) else {
                return TraceEnd { point: p, face: f, length: travelled, stopped: false };
            };
            f = g;
            d = dn;
            entry = None;
            from_vertex = Some(v);
            if stop(g) {
                return TraceEnd { point: p, face: g, length: travelled, stopped: true };
            }
            continue;
        }
        p = a + (b - a) * u;
        if let Some(path) = path.as_deref_mut() {
            path.push(p);
        }
        from_vertex = None;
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

/// The straightest continuation through vertex `v` of a path arriving in triangle `f` with
/// direction `d`: the triangle it leaves into and its direction; `None` at a boundary vertex.
fn leave_vertex(surface: &Surface<'_>, f: usize, v: usize, d: Vec3) -> Option<(usize, Vec3)> {
    let Surface { mesh, topo, normals } = *surface;
    let p = mesh.positions();
    let tris = mesh.triangles();
    if topo.vertex_edges(v).iter().any(|&e| topo.edge_faces(e).len() != 2) {
        return None;
    }
    let corner = |g: usize| {
        let t = tris[g];
        let i = t.iter().position(|&x| x == v).unwrap_or(0);
        let (x, y) = (t[(i + 1) % 3], t[(i + 2) % 3]);
        let (ux, uy) = ((p[x] - p[v]).normalize(), (p[y] - p[v]).normalize());
        (x, y, ux.cross(&uy).norm().atan2(ux.dot(&uy)))
    };
    let theta: f64 = topo.vertex_faces(v).iter().map(|&g| corner(g).2).sum();
    let half = 0.5 * theta;
    // Reversed incoming direction, in f's plane, and the angle from it to the edge v → x.
    let n = normals[f];
    let w = -(d - n * n.dot(&d)).normalize();
    let (x0, _, _) = corner(f);
    let e1 = (p[x0] - p[v]).normalize();
    let a0 = w.cross(&e1).norm().atan2(w.dot(&e1));
    if a0 >= half {
        // Turn from w by θ/2 towards e1, inside f.
        let perp = (e1 - w * w.dot(&e1)).normalize();
        return Some((f, w * half.cos() + perp * half.sin()));
    }
    let mut acc = a0;
    let (mut cur, mut x) = (f, x0);
    for _ in 0..=topo.vertex_faces(v).len() {
        let e = topo.find_edge(v, x)?;
        let fs = topo.edge_faces(e);
        let g = if fs[0] == cur { fs[1] } else { fs[0] };
        let t = tris[g];
        let y = *t.iter().find(|&&q| q != v && q != x)?;
        let (ux, uy) = ((p[x] - p[v]).normalize(), (p[y] - p[v]).normalize());
        let gamma = ux.cross(&uy).norm().atan2(ux.dot(&uy));
        if acc + gamma >= half {
            let r = half - acc;
            let u2 = (uy - ux * ux.dot(&uy)).normalize();
            return Some((g, ux * r.cos() + u2 * r.sin()));
        }
        acc += gamma;
        cur = g;
        x = y;
    }
    None
}
