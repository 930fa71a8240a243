//! Flat primitives (Algorithm 3, first step): the connected components of the triangles with
//! `|κmax| < τ`, two triangles being connected when they share a manifold edge.

use mesh_core::Topology;
use mesh_core::curvature::Principal;

/// Marker for "no primitive / no region".
pub const NONE: usize = usize::MAX;

/// Per triangle: the index of its flat primitive, or [`NONE`]. Primitives are numbered in order of
/// their smallest triangle; components with fewer than `min_faces` triangles are dropped (their
/// triangles get [`NONE`]), which keeps isolated near-flat triangles on noisy fillets from
/// becoming seeds.
///
/// # Panics
///
/// If `faces` does not have one entry per triangle of `topo` (a pipeline kernel:
/// [`crate::pipeline::build_feature_graph`] checks this and returns a typed error).
#[track_caller]
pub fn flat_primitives(
    topo: &Topology,
    faces: &[Principal],
    tau: f64,
    min_faces: usize,
) -> (Vec<usize>, usize) {
    let nf = faces.len();
    assert_eq!(nf, topo.n_faces(), "flat_primitives: one curvature per triangle of the topology");
    let flat: Vec<bool> = faces.iter().map(|p| p.kmax.abs() < tau).collect();
    let mut label = vec![NONE; nf];
    let mut count = 0;
    let mut stack = Vec::new();
    let mut members = Vec::new();
    for seed in 0..nf {
        if !flat[seed] || label[seed] != NONE {
            continue;
        }
        members.clear();
        label[seed] = count;
        stack.push(seed);
        while let Some(f) = stack.pop() {
            members.push(f);
            for g in face_neighbours(topo, f) {
                if flat[g] && label[g] == NONE {
                    label[g] = count;
                    stack.push(g);
                }
            }
        }
        if members.len() < min_faces {
            // Mark as visited-but-dropped: a sentinel below NONE that is reset afterwards.
            for &f in &members {
                label[f] = NONE - 1;
            }
        } else {
            count += 1;
        }
    }
    for l in &mut label {
        if *l == NONE - 1 {
            *l = NONE;
        }
    }
    (label, count)
}

/// The triangles sharing a manifold (two-triangle) edge with `f`, in local-edge order.
pub fn face_neighbours(topo: &Topology, f: usize) -> impl Iterator<Item = usize> + '_ {
    topo.face_edges()[f].into_iter().filter_map(move |e| {
        let fs = topo.edge_faces(e);
        if fs.len() == 2 { Some(if fs[0] == f { fs[1] } else { fs[0] }) } else { None }
    })
}
