//! Fillet patches (thesis §4.4): the triangles outside the face and node patches, one patch per
//! feature edge.
//!
//! A multi-source breadth-first flood over the remaining triangles starts from the triangles on
//! both sides of every feature edge, each carrying its edge's index (seeds in feature-edge order,
//! first-in first-out), so every fillet triangle joins the feature edge it is closest to in
//! triangle steps. This keeps two fillets apart even where a node patch leaves a gap between
//! them (noisy corners). Remaining triangles that no feature edge reaches are islands inside one
//! region, bordered only by face and node patches (a few noisy triangles inside a plane, a
//! sliver between a face and a corner): each joins the neighbouring patch it shares most edges
//! with.

use crate::feature_graph::FeatureGraph;
use crate::patch_kind::PatchKind;
use crate::primitives::{NONE, face_neighbours};
use mesh_core::Topology;
use std::collections::VecDeque;

/// Label the triangles with `patch[f] == NONE` (feature edges with `skipped[e]` seed no
/// fillet): returns the fillet index of every triangle
/// ([`NONE`] elsewhere) and the number of fillet patches. Absorbed islands get the id and kind of
/// the patch they join in `patch` and `kind`.
pub fn fillet_patches(
    topo: &Topology,
    graph: &FeatureGraph,
    skipped: &[bool],
    patch: &mut [usize],
    kind: &mut [PatchKind],
) -> (Vec<usize>, usize) {
    let nf = patch.len();
    let mut edge_of = vec![NONE; nf];
    let mut queue = VecDeque::new();
    for (e, fe) in graph.edges.iter().enumerate() {
        if skipped[e] {
            continue;
        }
        for w in fe.vertices.windows(2) {
            let Some(me) = topo.find_edge(w[0], w[1]) else { continue };
            for &f in topo.edge_faces(me) {
                if patch[f] == NONE && edge_of[f] == NONE {
                    edge_of[f] = e;
                    queue.push_back(f);
                }
            }
        }
    }
    while let Some(f) = queue.pop_front() {
        for g in face_neighbours(topo, f) {
            if patch[g] == NONE && edge_of[g] == NONE {
                edge_of[g] = edge_of[f];
                queue.push_back(g);
            }
        }
    }
    // Fillet ids in feature-edge order, for the edges that reached a triangle.
    let mut id_of_edge = vec![NONE; graph.edges.len()];
    let mut n_fillets = 0;
    let mut fillet_of = vec![NONE; nf];
    for &e in &edge_of {
        if e != NONE && id_of_edge[e] == NONE {
            id_of_edge[e] = 0; // mark used; numbered below in edge order
        }
    }
    for id in id_of_edge.iter_mut() {
        if *id != NONE {
            *id = n_fillets;
            n_fillets += 1;
        }
    }
    for (fillet, &e) in fillet_of.iter_mut().zip(&edge_of) {
        if e != NONE {
            *fillet = id_of_edge[e];
        }
    }
    // Islands: no feature edge reaches them, so they lie inside one region, bordered by face
    // and node patches only. Each joins the neighbouring patch it shares most edges with
    // (ties: the smaller patch id).
    let mut seen = vec![false; nf];
    let mut stack = Vec::new();
    for seed in 0..nf {
        if patch[seed] != NONE || edge_of[seed] != NONE || seen[seed] {
            continue;
        }
        let mut members = Vec::new();
        let mut around: Vec<(usize, PatchKind)> = Vec::new();
        seen[seed] = true;
        stack.push(seed);
        while let Some(f) = stack.pop() {
            members.push(f);
            for g in face_neighbours(topo, f) {
                if patch[g] != NONE {
                    around.push((patch[g], kind[g]));
                } else if !seen[g] && edge_of[g] == NONE {
                    seen[g] = true;
                    stack.push(g);
                }
            }
        }
        around.sort_unstable_by_key(|&(p, k)| (p, k as u8));
        let mut best: Option<((usize, PatchKind), usize)> = None;
        for run in around.chunk_by(|a, b| a == b) {
            if best.is_none_or(|(_, c)| run.len() > c) {
                best = Some((run[0], run.len()));
            }
        }
        match best {
            Some(((q, k), _)) => {
                for &f in &members {
                    patch[f] = q;
                    kind[f] = k;
                }
            }
            None => {
                // A whole component without primitive or feature edge cannot occur (region
                // growing reaches every component from a primitive); keep it as a fillet.
                for &f in &members {
                    fillet_of[f] = n_fillets;
                }
                n_fillets += 1;
            }
        }
    }
    (fillet_of, n_fillets)
}
