//! Region growing from the flat primitives (Algorithm 3): a marker-controlled watershed
//! ("priority flood") over the triangle adjacency.
//!
//! Every unlabelled neighbour of a labelled triangle is pushed onto a min-heap keyed by
//! `(octave(key(f)), insertion counter)`; the popped triangle takes the label of the triangle that
//! pushed it. The key is `|κmax|` for stable triangles (`|κmax| − |κmin| ≥ t`) and
//! `√|K| = √|κmax κmin|` for unstable ones (the square root keeps the key in units of 1/length,
//! comparable with `|κmax|`).
//!
//! Keys are compared in octaves centred on the reference curvature,
//! `octave(k) = round(log₂(k / κ_ref))`: triangles of one fillet (curvature noise of ±10 % on an
//! irregular mesh) share an octave, and the counter then breaks the tie first-in first-out, so the
//! two fronts on a fillet advance in lock-step and meet in the middle, and three fronts meet at
//! the centre of a corner. Comparing raw keys instead lets a front race along the
//! lowest-curvature triangles of a fillet and the regions meet far from the middle (observed on
//! the gmsh box: node points 0.5 away from their corner). Lower-curvature octaves are still
//! absorbed first. With the fixed seed order the result is deterministic.

use crate::primitives::{NONE, face_neighbours};
use mesh_core::Topology;
use mesh_core::curvature::Principal;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The growth key of one triangle (see the module documentation).
pub fn growth_key(p: &Principal, stability: f64) -> f64 {
    if p.kmax.abs() - p.kmin.abs() >= stability { p.kmax.abs() } else { p.gaussian().abs().sqrt() }
}

/// Grow the primitive labels `primitive` (per triangle, [`NONE`] outside) over the whole mesh.
/// Returns the region of every triangle; triangles in components without a primitive keep
/// [`NONE`].
///
/// # Panics
///
/// If `faces` and `primitive` do not have one entry per triangle of `topo` (a pipeline kernel:
/// [`crate::pipeline::build_feature_graph`] checks this and returns a typed error).
#[track_caller]
pub fn grow_regions(
    topo: &Topology,
    faces: &[Principal],
    primitive: &[usize],
    stability: f64,
    kappa_ref: f64,
) -> Vec<usize> {
    let nf = topo.n_faces();
    assert!(
        faces.len() == nf && primitive.len() == nf,
        "grow_regions: {} curvatures and {} primitive labels for {nf} triangles",
        faces.len(),
        primitive.len()
    );
    let key: Vec<i32> = faces.iter().map(|p| octave(growth_key(p, stability), kappa_ref)).collect();
    let mut region = primitive.to_vec();
    let mut heap = BinaryHeap::new();
    let mut counter = 0u64;
    for f in 0..region.len() {
        if region[f] == NONE {
            continue;
        }
        for g in face_neighbours(topo, f) {
            if region[g] == NONE {
                heap.push(Reverse((key[g], counter, g, region[f])));
                counter += 1;
            }
        }
    }
    while let Some(Reverse((_, _, f, label))) = heap.pop() {
        if region[f] != NONE {
            continue;
        }
        region[f] = label;
        for g in face_neighbours(topo, f) {
            if region[g] == NONE {
                heap.push(Reverse((key[g], counter, g, label)));
                counter += 1;
            }
        }
    }
    region
}

/// `round(log₂(key / κ_ref))`, clamped to `−64..=64` (zero, negative and NaN keys give −64).
pub fn octave(key: f64, kappa_ref: f64) -> i32 {
    let o = (key / kappa_ref).log2().round();
    if o.is_nan() { -64 } else { o.clamp(-64.0, 64.0) as i32 }
}
