//! The patch layout (thesis §4.4): every triangle labelled as face, fillet or node patch.
//!
//! From the feature graph of [`crate::feature_graph`]:
//! 1. **Face patches** are the flat primitives.
//! 2. **Offset nodes**: for each node point `N` and each region `i` around it, the vertex of
//!    primitive `P_i` closest to `N`, split per feature edge where the region's two feature
//!    edges meet at more than 120° ([`crate::offset_nodes`]).
//! 3. **Node curves**: for each feature edge `(i, j)` ending at `N`, with offset nodes `A ∈ P_i`,
//!    `B ∈ P_j` and vertex normals `n_A, n_B`, the normal-section plane through `A` and `B` with
//!    normal `(B − A) × (n_A + n_B)`, oriented so that the middle of the feature edge lies on
//!    its negative side (the node side is positive).
//! 4. **Node patches** (nodes where three or more regions meet; a feature edge that runs into the
//!    mesh boundary ends without one): from the non-face triangles at `N`, a flood over non-face
//!    triangles of the regions around `N` whose centroids lie on the positive side of all of `N`'s node-curve
//!    planes (first node in vertex order wins where two patches would overlap).
//! 5. **Fillet patches**: the remaining triangles, each joined to its nearest feature edge
//!    ([`crate::fillets`]).
//!
//! Nodes joined by a very short feature edge (one whose two ends have coinciding offset nodes,
//! [`crate::offset_nodes`]) share one node area: the edge gets no node curves and no fillet.
//!
//! Patch ids: face patches `0..P` (the primitive ids), then fillet patches, then node patches.

use crate::curves::{Curve, CurveKind, chain_edges, chain_points};
use crate::feature_graph::FeatureGraph;
use crate::fillets::fillet_patches;
use crate::offset_nodes::{OffsetNode, offset_nodes};
use crate::plane_slice::plane_slice;
use crate::primitives::{NONE, face_neighbours};
use mesh_core::geometry::{NormalWeighting, vertex_normals};
use mesh_core::{Topology, TriMesh, Vec3};

/// The kind of a patch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatchKind {
    /// A flat face patch (a primitive).
    Face,
    /// A fillet patch along a feature edge.
    Fillet,
    /// A node patch around a node point.
    Node,
}

impl PatchKind {
    /// Lower-case name (`"face"`, `"fillet"`, `"node"`), the JSON spelling.
    pub fn name(self) -> &'static str {
        match self {
            PatchKind::Face => "face",
            PatchKind::Fillet => "fillet",
            PatchKind::Node => "node",
        }
    }
}

/// The labelled patches and the layout curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Patches {
    /// Kind of every triangle's patch.
    pub kind: Vec<PatchKind>,
    /// Patch id of every triangle.
    pub patch: Vec<usize>,
    /// Kind of every patch (indexed by patch id).
    pub patch_kind: Vec<PatchKind>,
    /// Number of face, fillet and node patches.
    pub counts: [usize; 3],
    /// The offset nodes, by node.
    pub offset_nodes: Vec<OffsetNode>,
    /// Per feature edge: skipped as very short (no node curves, no fillet, no offset curves).
    pub skipped: Vec<bool>,
    /// Feature edges, offset curves and node curves.
    pub curves: Vec<Curve>,
}

/// A node-curve plane: a point on it and its unit normal (positive side = the node).
struct CutPlane {
    point: Vec3,
    normal: Vec3,
}

/// The vertex of a chain at half its arc length.
fn chain_middle(p: &[Vec3], chain: &[usize]) -> usize {
    let total: f64 = chain.windows(2).map(|w| (p[w[1]] - p[w[0]]).norm()).sum();
    let mut s = 0.0;
    for w in chain.windows(2) {
        s += (p[w[1]] - p[w[0]]).norm();
        if s >= 0.5 * total {
            return w[1];
        }
    }
    chain[chain.len() - 1]
}

/// Build the patch layout from the primitives (per triangle, [`NONE`] outside) and the feature
/// graph whose regions grew from them (see the module documentation).
pub fn patch_layout_from_graph(
    mesh: &TriMesh,
    topo: &Topology,
    primitive: &[usize],
    n_primitives: usize,
    graph: &FeatureGraph,
) -> Patches {
    let nf = mesh.n_triangles();
    let p = mesh.positions();
    let tris = mesh.triangles();
    let centroid = |f: usize| (p[tris[f][0]] + p[tris[f][1]] + p[tris[f][2]]) / 3.0;
    let vnorm = vertex_normals(mesh, NormalWeighting::Area);
    let offsets = offset_nodes(mesh, topo, primitive, graph);

    let mut patch = primitive.to_vec();
    let mut kind: Vec<PatchKind> = primitive
        .iter()
        .map(|&q| if q == NONE { PatchKind::Fillet } else { PatchKind::Face })
        .collect();
    let mut patch_kind = vec![PatchKind::Face; n_primitives];
    let mut node_patches = Vec::new(); // (node, patch id, planes)
    let mut curves = Vec::new();

    // Node patches.
    let mut queue = Vec::new();
    let mut node_patch_faces: Vec<Vec<usize>> = Vec::new();
    // Node areas: nodes joined by a skipped (very short) feature edge share one (§4.4.1).
    let mut root: Vec<usize> = (0..graph.nodes.len()).collect();
    fn find(root: &mut [usize], mut k: usize) -> usize {
        while root[k] != k {
            root[k] = root[root[k]];
            k = root[k];
        }
        k
    }
    for (e, fe) in graph.edges.iter().enumerate() {
        if let (true, Some([a, b])) = (offsets.skipped[e], fe.ends) {
            let (ra, rb) = (find(&mut root, a), find(&mut root, b));
            root[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of = vec![NONE; graph.nodes.len()];
    for k in 0..graph.nodes.len() {
        let r = find(&mut root, k);
        if group_of[r] == NONE {
            group_of[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[group_of[r]].push(k);
    }
    for members_k in &groups {
        // A feature edge running into the mesh boundary, or a pinch: no corner to cap.
        let nodes: Vec<usize> =
            members_k.iter().copied().filter(|&k| graph.nodes[k].regions.len() >= 3).collect();
        if nodes.is_empty() {
            continue;
        }
        let k = nodes[0];
        let mut regions: Vec<usize> =
            nodes.iter().flat_map(|&k| graph.nodes[k].regions.iter().copied()).collect();
        regions.sort_unstable();
        regions.dedup();
        let mut planes = Vec::new();
        for (&k, e) in nodes.iter().flat_map(|k| std::iter::repeat(k).zip(0..graph.edges.len())) {
            if offsets.skipped[e] {
                continue;
            }
            let Some(&(a, b)) = offsets.ends.get(&(k, e)) else { continue };
            let ab = p[b] - p[a];
            let normal = ab.cross(&(vnorm[a] + vnorm[b]));
            let len = ab.norm();
            if a == b || normal.norm() <= 1e-9 * len {
                continue;
            }
            let mut normal = normal.normalize();
            // Orientation: the middle of the feature edge lies on the fillet side. (The node
            // point itself can sit almost on the plane on noisy meshes, so its side is not a
            // reliable sign.)
            let middle = chain_middle(p, &graph.edges[e].vertices);
            let side = normal.dot(&(p[middle] - p[a]));
            if side.abs() <= 1e-9 * len {
                continue;
            }
            if side > 0.0 {
                normal = -normal;
            }
            planes.push(CutPlane { point: p[a], normal });
        }
        let inside = |f: usize| {
            let c = centroid(f);
            planes.iter().all(|pl| pl.normal.dot(&(c - pl.point)) >= 0.0)
        };
        let id = patch_kind.len();
        let allowed = |f: usize, patch: &[usize]| {
            primitive[f] == NONE
                && patch[f] == NONE
                && regions.binary_search(&graph.region[f]).is_ok()
                && inside(f)
        };
        let mut members = Vec::new();
        for &f in nodes.iter().flat_map(|&k| topo.vertex_faces(graph.nodes[k].vertex)) {
            if allowed(f, &patch) {
                patch[f] = id;
                queue.push(f);
            }
        }
        while let Some(f) = queue.pop() {
            members.push(f);
            for g in face_neighbours(topo, f) {
                if allowed(g, &patch) {
                    patch[g] = id;
                    queue.push(g);
                }
            }
        }
        if !members.is_empty() {
            for &f in &members {
                kind[f] = PatchKind::Node;
            }
            patch_kind.push(PatchKind::Node);
            node_patches.push((k, id, planes));
            node_patch_faces.push(members);
        }
    }

    // Fillet patches: one per feature edge (ids after the node patches, renumbered below).
    let (fillet_of, n_fillets) =
        fillet_patches(topo, graph, &offsets.skipped, &mut patch, &mut kind);
    // Order the ids face, fillet, node.
    let n_nodes = node_patches.len();
    for f in 0..nf {
        if fillet_of[f] != NONE {
            patch[f] = n_primitives + fillet_of[f];
        } else if kind[f] == PatchKind::Node {
            patch[f] += n_fillets;
        }
    }
    patch_kind = [
        vec![PatchKind::Face; n_primitives],
        vec![PatchKind::Fillet; n_fillets],
        vec![PatchKind::Node; n_nodes],
    ]
    .concat();

    // Curves: feature edges, face-patch boundaries, node-curve cuts.
    for fe in &graph.edges {
        curves.push(Curve { kind: CurveKind::Feature, points: chain_points(mesh, &fe.vertices) });
    }
    let offset_edges: Vec<bool> = (0..topo.n_edges())
        .map(|e| {
            let fs = topo.edge_faces(e);
            fs.len() == 2
                && patch[fs[0]] != patch[fs[1]]
                && (kind[fs[0]] == PatchKind::Face || kind[fs[1]] == PatchKind::Face)
        })
        .collect();
    for chain in chain_edges(topo, &offset_edges) {
        curves.push(Curve { kind: CurveKind::Boundary, points: chain_points(mesh, &chain) });
    }
    for ((_, _, planes), members) in node_patches.iter().zip(&node_patch_faces) {
        let mut candidates: Vec<usize> = members.clone();
        for &f in members {
            candidates.extend(face_neighbours(topo, f).filter(|&g| kind[g] == PatchKind::Fillet));
        }
        candidates.sort_unstable();
        candidates.dedup();
        for pl in planes {
            let lines = plane_slice(mesh, topo, &candidates, &pl.point, &pl.normal);
            if let Some(longest) = lines.into_iter().max_by_key(|l| l.len()) {
                curves.push(Curve { kind: CurveKind::Node, points: longest });
            }
        }
    }

    Patches {
        kind,
        patch,
        patch_kind,
        counts: [n_primitives, n_fillets, n_nodes],
        offset_nodes: offsets.nodes,
        skipped: offsets.skipped,
        curves,
    }
}
