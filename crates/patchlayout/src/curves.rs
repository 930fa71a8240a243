//! The curves of a patch layout as polylines on the surface: feature edges, offset curves,
//! face-patch boundaries and node curves (plane cuts between offset nodes).

use mesh_core::{Topology, TriMesh, Vec3};

/// What a layout curve is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CurveKind {
    /// A feature edge of the feature graph (a region boundary).
    Feature,
    /// An offset curve: the distance-function curve `d̃(t)` beside a feature edge
    /// ([`crate::offset_curves`]).
    Offset,
    /// The boundary of a face patch (where a fillet or node patch starts), a mesh-edge chain.
    Boundary,
    /// A node curve: the plane cut between two offset nodes that closes a node patch.
    Node,
}

impl CurveKind {
    /// Lower-case name (`"feature"`, `"offset"`, `"boundary"`, `"node"`), used as OBJ group
    /// names.
    pub fn name(self) -> &'static str {
        match self {
            CurveKind::Feature => "feature",
            CurveKind::Offset => "offset",
            CurveKind::Boundary => "boundary",
            CurveKind::Node => "node",
        }
    }
}

/// One polyline of the layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Feature, offset or node curve.
    pub kind: CurveKind,
    /// The points (a closed curve repeats its first point at the end).
    pub points: Vec<Vec3>,
}

/// Chain the marked mesh edges into vertex polylines: open chains run between vertices whose
/// number of marked edges is not 2; what remains are closed loops (first vertex repeated).
/// Deterministic: chains start at the lowest such vertex and take the lowest edge first.
pub fn chain_edges(topo: &Topology, marked: &[bool]) -> Vec<Vec<usize>> {
    let degree = |v: usize| topo.vertex_edges(v).iter().filter(|&&e| marked[e]).count();
    let mut used = vec![false; marked.len()];
    let mut chains = Vec::new();
    let walk = |start: usize, used: &mut Vec<bool>| {
        let mut out = Vec::new();
        while let Some(&e0) = topo.vertex_edges(start).iter().find(|&&e| marked[e] && !used[e]) {
            let mut chain = vec![start];
            let (mut v, mut e) = (start, e0);
            loop {
                used[e] = true;
                let [a, b] = topo.edges()[e];
                v = if a == v { b } else { a };
                chain.push(v);
                if v == start || degree(v) != 2 {
                    break;
                }
                match topo.vertex_edges(v).iter().copied().find(|&g| marked[g] && !used[g]) {
                    Some(g) => e = g,
                    None => break,
                }
            }
            out.push(chain);
        }
        out
    };
    let ends: Vec<usize> = (0..topo.n_vertices())
        .filter(|&v| {
            let d = degree(v);
            d != 0 && d != 2
        })
        .collect();
    for v in ends {
        chains.extend(walk(v, &mut used));
    }
    for e in 0..marked.len() {
        if marked[e] && !used[e] {
            let start = topo.edges()[e][0];
            chains.extend(walk(start, &mut used));
        }
    }
    chains
}

/// The positions of a vertex chain.
pub fn chain_points(mesh: &TriMesh, chain: &[usize]) -> Vec<Vec3> {
    chain.iter().map(|&v| mesh.positions()[v]).collect()
}
