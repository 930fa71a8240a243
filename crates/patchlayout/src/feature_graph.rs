//! The feature graph of a region partition (Algorithm 3, last steps): node points where three or
//! more regions meet, and the feature edges, the region boundaries between them as chains of mesh
//! edges.

use crate::primitives::NONE;
use mesh_core::Topology;

/// A node point of the feature graph.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Node {
    /// The mesh vertex.
    pub vertex: usize,
    /// The regions of its incident triangles, ascending.
    pub regions: Vec<usize>,
}

/// A feature edge: a maximal chain of region-boundary mesh edges between two nodes (or a closed
/// loop without nodes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FeatureEdge {
    /// The two regions it separates, ascending (taken at its first mesh edge).
    pub regions: [usize; 2],
    /// The vertex chain; for a closed loop the first vertex is repeated at the end.
    pub vertices: Vec<usize>,
    /// Indices into [`FeatureGraph::nodes`] of the two end nodes; `None` for a closed loop.
    pub ends: Option<[usize; 2]>,
}

/// Regions, nodes and feature edges.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FeatureGraph {
    /// Region of every triangle.
    pub region: Vec<usize>,
    /// Number of regions.
    pub n_regions: usize,
    /// Node points, in increasing vertex order.
    pub nodes: Vec<Node>,
    /// Feature edges, from the nodes in order, then the closed loops.
    pub edges: Vec<FeatureEdge>,
}

/// Build the feature graph of the partition `region` (one entry per triangle).
///
/// A region-boundary edge is a two-triangle edge whose triangles lie in different regions. A
/// vertex is a node when its triangles carry three or more regions, when it has a number of
/// region-boundary edges other than 0 or 2 (a pinch), or when it lies on the mesh boundary with
/// at least one region-boundary edge (where a feature curve runs into the boundary).
pub fn feature_graph(topo: &Topology, region: Vec<usize>, n_regions: usize) -> FeatureGraph {
    let ne = topo.n_edges();
    let is_feature: Vec<bool> = (0..ne)
        .map(|e| {
            let f = topo.edge_faces(e);
            f.len() == 2 && region[f[0]] != region[f[1]]
        })
        .collect();
    let on_boundary = topo.vertex_on_boundary();
    let nv = topo.n_vertices();
    let mut node_of = vec![NONE; nv];
    let mut nodes = Vec::new();
    for v in 0..nv {
        let degree = topo.vertex_edges(v).iter().filter(|&&e| is_feature[e]).count();
        if degree == 0 {
            continue;
        }
        let mut regions: Vec<usize> = topo.vertex_faces(v).iter().map(|&f| region[f]).collect();
        regions.sort_unstable();
        regions.dedup();
        if regions.len() >= 3 || degree != 2 || on_boundary[v] {
            node_of[v] = nodes.len();
            nodes.push(Node { vertex: v, regions });
        }
    }
    let mut used = vec![false; ne];
    let mut edges = Vec::new();
    let pair = |e: usize| {
        let f = topo.edge_faces(e);
        let (a, b) = (region[f[0]], region[f[1]]);
        [a.min(b), a.max(b)]
    };
    let other = |e: usize, v: usize| {
        let [a, b] = topo.edges()[e];
        if a == v { b } else { a }
    };
    // Walk from `start` along edge `e` until a node (or back to `start`).
    let walk = |start: usize, e0: usize, used: &mut Vec<bool>| {
        let mut chain = vec![start];
        let mut e = e0;
        let mut v = start;
        loop {
            used[e] = true;
            v = other(e, v);
            chain.push(v);
            if node_of[v] != NONE || v == start {
                break;
            }
            match topo.vertex_edges(v).iter().copied().find(|&g| is_feature[g] && !used[g]) {
                Some(g) => e = g,
                None => break,
            }
        }
        chain
    };
    for (k, node) in nodes.iter().enumerate() {
        for &e in topo.vertex_edges(node.vertex) {
            if !is_feature[e] || used[e] {
                continue;
            }
            let chain = walk(node.vertex, e, &mut used);
            let end = node_of[*chain.last().unwrap_or(&node.vertex)];
            let ends = if end == NONE { None } else { Some([k, end]) };
            edges.push(FeatureEdge { regions: pair(e), vertices: chain, ends });
        }
    }
    for e in 0..ne {
        if is_feature[e] && !used[e] {
            let start = topo.edges()[e][0];
            let chain = walk(start, e, &mut used);
            edges.push(FeatureEdge { regions: pair(e), vertices: chain, ends: None });
        }
    }
    FeatureGraph { region, n_regions, nodes, edges }
}
