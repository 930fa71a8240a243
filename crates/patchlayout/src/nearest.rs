//! Offset-node search (thesis §4.4.1): the vertex of each primitive closest to a node point.
//!
//! Distances are shortest paths along mesh edges (Dijkstra, stopped as soon as every wanted
//! primitive has been reached). Edge paths overestimate geodesic distance by a few per cent, but
//! the *ranking* of nearby candidate vertices, which is all that is needed to pick the closest
//! one, is much less affected (see `docs/patchlayout.md`); fast marching is not used.

use crate::primitives::NONE;
use mesh_core::{Topology, TriMesh};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// For each wanted primitive id in `wanted`, the closest vertex (by edge-path length from
/// `source`) that belongs to a triangle of that primitive, with its distance; `None` when the
/// primitive is not reachable. `vertex_primitives[v]` lists the primitives of `v`'s triangles.
pub fn nearest_primitive_vertices(
    mesh: &TriMesh,
    topo: &Topology,
    vertex_primitives: &[Vec<usize>],
    source: usize,
    wanted: &[usize],
) -> Vec<Option<(usize, f64)>> {
    let p = mesh.positions();
    let mut found: Vec<Option<(usize, f64)>> = vec![None; wanted.len()];
    let mut remaining = wanted.len();
    let mut dist: std::collections::HashMap<usize, f64> = std::collections::HashMap::new();
    let mut done: std::collections::HashSet<usize> = std::collections::HashSet::new();
    let mut heap = BinaryHeap::new();
    dist.insert(source, 0.0);
    heap.push(Reverse((0u64, source)));
    while let Some(Reverse((bits, v))) = heap.pop() {
        if remaining == 0 {
            break;
        }
        if !done.insert(v) {
            continue;
        }
        let d = f64::from_bits(bits);
        for &q in &vertex_primitives[v] {
            if let Some(k) = wanted.iter().position(|&w| w == q)
                && found[k].is_none()
            {
                found[k] = Some((v, d));
                remaining -= 1;
            }
        }
        for &e in topo.vertex_edges(v) {
            let [a, b] = topo.edges()[e];
            let w = if a == v { b } else { a };
            let nd = d + (p[w] - p[v]).norm();
            if dist.get(&w).is_none_or(|&old| nd < old) {
                dist.insert(w, nd);
                heap.push(Reverse((nd.to_bits(), w)));
            }
        }
    }
    found
}

/// Per vertex: the distinct primitives (not [`NONE`]) of its incident triangles, ascending.
pub fn vertex_primitives(topo: &Topology, primitive: &[usize]) -> Vec<Vec<usize>> {
    (0..topo.n_vertices())
        .map(|v| {
            let mut ps: Vec<usize> =
                topo.vertex_faces(v).iter().map(|&f| primitive[f]).filter(|&q| q != NONE).collect();
            ps.sort_unstable();
            ps.dedup();
            ps
        })
        .collect()
}
