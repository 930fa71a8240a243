//! Region growing from the flat primitives (Algorithm 3): a marker-controlled watershed
//! ("priority flood") over the triangle adjacency.
//!
//! Every unlabelled neighbour of a labelled triangle is pushed onto a min-heap keyed by
//! `(key(f), insertion counter)`; the popped triangle takes the label of the triangle that pushed
//! it. The key is `|κmax|` for stable triangles (`|κmax| − |κmin| ≥ t`) and `√|K| = √|κmax κmin|`
//! for unstable ones (the square root keeps the key in units of 1/length, comparable with
//! `|κmax|`). The counter breaks ties first-in first-out, so on a constant-curvature fillet the two
//! fronts advance in lock-step and meet in the middle; with the fixed seed order the result is
//! deterministic.

use crate::curvature::Principal;
use crate::primitives::{NONE, face_neighbours};
use mesh_core::Topology;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The growth key of one triangle (see the module documentation).
pub fn growth_key(p: &Principal, stability: f64) -> f64 {
    if p.kmax.abs() - p.kmin.abs() >= stability {
        p.kmax.abs()
    } else {
        p.gaussian().abs().sqrt()
    }
}

/// Grow the primitive labels `primitive` (per triangle, [`NONE`] outside) over the whole mesh.
/// Returns the region of every triangle; triangles in components without a primitive keep
/// [`NONE`].
pub fn grow_regions(
    topo: &Topology,
    faces: &[Principal],
    primitive: &[usize],
    stability: f64,
) -> Vec<usize> {
    let key: Vec<u64> = faces.iter().map(|p| ordered_bits(growth_key(p, stability))).collect();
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

/// Order-preserving map of a non-negative finite `f64` (NaN and negatives sort first) to `u64`.
fn ordered_bits(x: f64) -> u64 {
    if x.is_nan() || x <= 0.0 { 0 } else { x.to_bits() }
}
