//! Offset nodes (thesis §4.4.1): where the node curves of a node patch meet the face patches.
//!
//! For node point `N` and region `i` around it, the offset node is the vertex of primitive `P_i`
//! closest to `N` ([`crate::nearest`]). Where the two feature edges bounding region `i` at `N`
//! meet at more than 120° (nearly straight, as at a concave corner where the face's boundary goes
//! round the node), that single closest point lies beside the node patch rather than at its
//! corners, so the offset node is **split**: one per feature edge `e = (i, j)`, the vertex of
//! `P_i` closest to `e`'s other offset node in `P_j` (or, when that one is split too, to the point
//! of `e` at the same distance from `N`). The angle is measured between the chords from `N` to
//! the points of the two feature edges at twice the node's largest offset distance (at a box
//! corner these chords are about 90° apart, at a concave corner about 180°).
//!
//! A feature edge whose two end nodes get the same offset node on one of its sides is very short
//! (shorter than the primitives' spacing from the nodes): it is marked skipped and not offset
//! (§4.4.1), and the patch layout merges the node areas at its ends.

use crate::feature_graph::FeatureGraph;
use crate::nearest::{nearest_primitive_vertices, vertex_primitives};
use mesh_core::{Topology, TriMesh, Vec3};
use std::collections::HashMap;

/// Angle above which an offset node is split (thesis §4.4.1: 120°).
pub const SPLIT_ANGLE_DEG: f64 = 120.0;

/// One offset node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffsetNode {
    /// Index into [`FeatureGraph::nodes`].
    pub node: usize,
    /// The region (= primitive) id.
    pub region: usize,
    /// For a split offset node, the feature edge (index into [`FeatureGraph::edges`]) it belongs
    /// to; `None` for the unsplit closest point.
    pub feature_edge: Option<usize>,
    /// The mesh vertex.
    pub vertex: usize,
}

/// The offset nodes, and for every (node, incident feature edge) the pair of offset-node
/// vertices `(A ∈ P_i, B ∈ P_j)` for the feature edge's regions `[i, j]`.
pub struct OffsetNodes {
    /// All offset nodes (unsplit ones first for each node, then the split ones).
    pub nodes: Vec<OffsetNode>,
    /// `(node, feature edge) → (A, B)`.
    pub ends: HashMap<(usize, usize), (usize, usize)>,
    /// Per feature edge: skipped because it is very short, i.e. its two end nodes have the same
    /// offset node on one of its sides (thesis §4.4.1: such an edge is not offset).
    pub skipped: Vec<bool>,
}

/// The vertex chain of feature edge `e` starting at node `k` (reversed when it ends there).
fn chain_from(graph: &FeatureGraph, e: usize, k: usize) -> Vec<usize> {
    let fe = &graph.edges[e];
    let mut c = fe.vertices.clone();
    if fe.ends.is_some_and(|[s, _]| s != k) {
        c.reverse();
    }
    c
}

/// The chain vertex at arc length ≥ `length` (the last one if the chain is shorter).
fn vertex_at(p: &[Vec3], chain: &[usize], length: f64) -> usize {
    let mut s = 0.0;
    for w in chain.windows(2) {
        s += (p[w[1]] - p[w[0]]).norm();
        if s >= length {
            return w[1];
        }
    }
    *chain.last().unwrap_or(&chain[0])
}

/// Compute the offset nodes of every node point (see the module documentation).
pub fn offset_nodes(
    mesh: &TriMesh,
    topo: &Topology,
    primitive: &[usize],
    graph: &FeatureGraph,
) -> OffsetNodes {
    let p = mesh.positions();
    let vprims = vertex_primitives(topo, primitive);
    let mut nodes = Vec::new();
    let mut ends = HashMap::new();
    for (k, node) in graph.nodes.iter().enumerate() {
        let found = nearest_primitive_vertices(mesh, topo, &vprims, node.vertex, &node.regions);
        let mut closest = HashMap::new();
        let mut reach: f64 = 0.0;
        for (&region, hit) in node.regions.iter().zip(found) {
            if let Some((vertex, distance)) = hit {
                closest.insert(region, vertex);
                reach = reach.max(distance);
                nodes.push(OffsetNode { node: k, region, feature_edge: None, vertex });
            }
        }
        // Feature edges at this node (open ones with distinct ends only).
        let incident: Vec<usize> = (0..graph.edges.len())
            .filter(|&e| graph.edges[e].ends.is_some_and(|[s, t]| s != t && (s == k || t == k)))
            .collect();
        let chord = |e: usize| {
            let v = vertex_at(p, &chain_from(graph, e, k), 2.0 * reach);
            (p[v] - p[node.vertex]).normalize()
        };
        let mut split = HashMap::new();
        for &region in &node.regions {
            let sector: Vec<usize> = incident
                .iter()
                .copied()
                .filter(|&e| graph.edges[e].regions.contains(&region))
                .collect();
            if let [a, b] = sector[..] {
                let angle = chord(a).dot(&chord(b)).clamp(-1.0, 1.0).acos().to_degrees();
                split.insert(region, angle > SPLIT_ANGLE_DEG);
            }
        }
        let is_split = |r: usize| split.get(&r).copied().unwrap_or(false);
        for &e in &incident {
            let [i, j] = graph.edges[e].regions;
            let (Some(&ci), Some(&cj)) = (closest.get(&i), closest.get(&j)) else { continue };
            let along = |region: usize| {
                let d = (p[closest[&region]] - p[node.vertex]).norm();
                vertex_at(p, &chain_from(graph, e, k), d)
            };
            let pick = |region: usize, partner: usize| {
                let hit = nearest_primitive_vertices(mesh, topo, &vprims, partner, &[region]);
                hit[0].map_or(closest[&region], |(v, _)| v)
            };
            let a = if !is_split(i) {
                ci
            } else if !is_split(j) {
                pick(i, cj)
            } else {
                pick(i, along(i))
            };
            let b = if !is_split(j) {
                cj
            } else if !is_split(i) {
                pick(j, ci)
            } else {
                pick(j, along(j))
            };
            if is_split(i) {
                nodes.push(OffsetNode { node: k, region: i, feature_edge: Some(e), vertex: a });
            }
            if is_split(j) {
                nodes.push(OffsetNode { node: k, region: j, feature_edge: Some(e), vertex: b });
            }
            ends.insert((k, e), (a, b));
        }
    }
    let skipped = graph
        .edges
        .iter()
        .enumerate()
        .map(|(e, fe)| match fe.ends {
            Some([k1, k2]) if k1 != k2 => match (ends.get(&(k1, e)), ends.get(&(k2, e))) {
                (Some(&(a1, b1)), Some(&(a2, b2))) => a1 == a2 || b1 == b2,
                _ => false,
            },
            _ => false,
        })
        .collect();
    OffsetNodes { nodes, ends, skipped }
}
