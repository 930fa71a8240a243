//! Plane–mesh intersection (thesis §4.4.2, node curves): the polylines where the plane
//! `n·(x − p₀) = 0` cuts a set of triangles.
//!
//! Signed distances `s_i = n·(x_i − p₀)` with `|s_i| < ε` replaced by `+ε` (symbolic
//! perturbation: no vertex lies on the plane, so every cut triangle has exactly two crossing
//! edges); crossing points `x_a + s_a/(s_a − s_b) (x_b − x_a)` keyed by their undirected edge; one
//! segment per cut triangle; segments chained through shared edges into open or closed polylines.

use mesh_core::{Topology, TriMesh, Vec3};
use std::collections::BTreeMap;

/// The intersection of the plane through `point` with normal `normal` and the triangles `faces`,
/// as polylines of points (a closed polyline repeats its first point at the end). Polylines are
/// ordered by their smallest crossing edge; deterministic.
pub fn plane_slice(
    mesh: &TriMesh,
    topo: &Topology,
    faces: &[usize],
    point: &Vec3,
    normal: &Vec3,
) -> Vec<Vec<Vec3>> {
    let p = mesh.positions();
    let scale = faces
        .iter()
        .flat_map(|&f| mesh.triangles()[f])
        .map(|v| (p[v] - point).norm())
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let eps = 1e-12 * scale;
    let side = |v: usize| {
        let s = normal.dot(&(p[v] - point));
        if s.abs() < eps { eps } else { s }
    };
    let crossing = |e: usize| {
        let [a, b] = topo.edges()[e];
        let (sa, sb) = (side(a), side(b));
        (sa * sb < 0.0).then(|| p[a] + (p[b] - p[a]) * (sa / (sa - sb)))
    };
    // Segments: cut triangle → its two crossing edges.
    let mut point_of: BTreeMap<usize, Vec3> = BTreeMap::new();
    let mut adjacent: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &f in faces {
        let cut: Vec<usize> = topo.face_edges()[f]
            .into_iter()
            .filter(|&e| crossing(e).map(|x| point_of.insert(e, x)).is_some())
            .collect();
        if let [e1, e2] = cut[..] {
            adjacent.entry(e1).or_default().push(e2);
            adjacent.entry(e2).or_default().push(e1);
        }
    }
    let mut used: BTreeMap<usize, bool> = adjacent.keys().map(|&e| (e, false)).collect();
    let mut lines = Vec::new();
    // Open chains start at crossing edges with one segment, closed ones anywhere.
    let starts: Vec<usize> = adjacent
        .iter()
        .filter(|(_, n)| n.len() == 1)
        .map(|(&e, _)| e)
        .chain(adjacent.keys().copied())
        .collect();
    for start in starts {
        if used[&start] {
            continue;
        }
        let mut line = vec![point_of[&start]];
        used.insert(start, true);
        let mut prev = usize::MAX;
        let mut cur = start;
        loop {
            let next = adjacent[&cur].iter().copied().find(|&g| g != prev && !used[&g]);
            match next {
                Some(g) => {
                    used.insert(g, true);
                    line.push(point_of[&g]);
                    prev = cur;
                    cur = g;
                }
                None => {
                    if adjacent[&cur].contains(&start) && line.len() > 2 {
                        line.push(point_of[&start]);
                    }
                    break;
                }
            }
        }
        lines.push(line);
    }
    lines
}
