//! The whole pipeline of Algorithm 3 and §4.4: curvature → primitives → region growing → feature
//! graph → patch layout, with mesh-scaled default thresholds.

use crate::curves::{Curve, CurveKind};
use crate::error::{Error, Result};
use crate::feature_graph::{FeatureGraph, feature_graph};
use crate::layout::{Patches, patch_layout_from_graph};
use crate::offset_curves::{OffsetCurve, offset_curves};
use crate::primitives::{NONE, flat_primitives};
use crate::region_growing::grow_regions;
use crate::smoothing::{Field, SmoothedCurve, SmoothingOptions, smooth_feature_curve};
use crate::thresholds::{default_stability, default_tau, reference_curvature};
use mesh_core::curvature::{Principal, face_curvature};
use mesh_core::{Progress, Topology, TriMesh};

/// Options of [`patch_layout`].
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutOptions {
    /// Flatness threshold τ on `|κmax|` (default: [`default_tau`] of the reference curvature).
    pub tau: Option<f64>,
    /// Stability threshold `t` on `|κmax| − |κmin|` (default: [`default_stability`]).
    pub stability: Option<f64>,
    /// Flat components with fewer triangles are not primitives (default 4: a component smaller
    /// than two grid quads is noise, not a CAD face).
    pub min_primitive_faces: usize,
    /// Feature-curve smoothing (eq. 4.2); `None` keeps the feature edges as mesh-edge chains.
    pub smoothing: Option<SmoothingOptions>,
}

impl Default for LayoutOptions {
    fn default() -> Self {
        LayoutOptions {
            tau: None,
            stability: None,
            min_primitive_faces: 4,
            smoothing: Some(SmoothingOptions::default()),
        }
    }
}

/// Everything the pipeline computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Per-triangle principal curvatures.
    pub curvature: Vec<Principal>,
    /// The reference curvature `κ_ref` the defaults scale with.
    pub kappa_ref: f64,
    /// The flatness threshold used.
    pub tau: f64,
    /// The stability threshold used.
    pub stability: f64,
    /// Per triangle: its flat primitive, or [`NONE`].
    pub primitive: Vec<usize>,
    /// Regions, nodes and feature edges.
    pub graph: FeatureGraph,
    /// The labelled patches and curves (feature curves smoothed when asked for).
    pub patches: Patches,
    /// The smoothed feature edges, one per [`FeatureGraph::edges`] entry (empty without
    /// smoothing).
    pub smoothed: Vec<SmoothedCurve>,
    /// The offset curves `d̃(t)` on both sides of every feature edge (also in
    /// `patches.curves`, kind [`CurveKind::Offset`]).
    pub offset_curves: Vec<OffsetCurve>,
}

/// Check a threshold is finite and positive.
fn check_threshold(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter { name, value, reason: "must be finite and > 0" })
    }
}

/// The feature graph (Algorithm 3) from per-triangle curvatures: flat primitives at `tau`,
/// region growing with stability threshold `stability` (keys in octaves of `kappa_ref`), nodes
/// and feature edges. Returns the
/// primitive of every triangle, their number and the graph.
///
/// Errors: [`Error::NoFlatRegion`] (with the curvature range found),
/// [`Error::UnreachedComponent`], [`Error::LengthMismatch`] unless `curvature` has one entry per
/// triangle of `topo`.
pub fn build_feature_graph(
    topo: &Topology,
    curvature: &[Principal],
    tau: f64,
    stability: f64,
    kappa_ref: f64,
    min_primitive_faces: usize,
) -> Result<(Vec<usize>, usize, FeatureGraph)> {
    if curvature.len() != topo.n_faces() {
        return Err(Error::LengthMismatch {
            what: "per-triangle curvatures (one per triangle of the topology)",
            expected: topo.n_faces(),
            got: curvature.len(),
        });
    }
    let (primitive, n) = flat_primitives(topo, curvature, tau, min_primitive_faces);
    if n == 0 {
        let (min, max) = curvature
            .iter()
            .map(|p| p.kmax.abs())
            .fold((f64::INFINITY, 0.0f64), |(a, b), k| (a.min(k), b.max(k)));
        return Err(Error::NoFlatRegion { tau, min, max });
    }
    let region = grow_regions(topo, curvature, &primitive, stability, kappa_ref);
    if let Some(face) = region.iter().position(|&r| r == NONE) {
        return Err(Error::UnreachedComponent { face, tau });
    }
    Ok((primitive, n, feature_graph(topo, region, n)))
}

/// Run the whole pipeline on `mesh`. Progress stages: `"curvature"`, `"feature graph"`,
/// `"patches"`, `"offset curves"` (each reported as 1 of 1 when done) and `"smoothing"` (one unit
/// per feature edge).
///
/// Errors: those of [`face_curvature`] and [`build_feature_graph`], and
/// [`Error::InvalidParameter`] for a non-positive τ or stability.
pub fn patch_layout(
    mesh: &TriMesh,
    options: &LayoutOptions,
    progress: &dyn Progress,
) -> Result<Layout> {
    let topo = Topology::new(mesh);
    let curvature = face_curvature(mesh, &topo)?;
    progress.report("curvature", 1, 1);
    let kappa_ref = reference_curvature(mesh, &curvature);
    let tau = check_threshold("tau", options.tau.unwrap_or_else(|| default_tau(kappa_ref)))?;
    let stability = check_threshold(
        "stability",
        options.stability.unwrap_or_else(|| default_stability(kappa_ref)),
    )?;
    let (primitive, n, graph) = build_feature_graph(
        &topo,
        &curvature,
        tau,
        stability,
        kappa_ref,
        options.min_primitive_faces,
    )?;
    progress.report("feature graph", 1, 1);
    let mut patches = patch_layout_from_graph(mesh, &topo, &primitive, n, &graph);
    progress.report("patches", 1, 1);
    let smoothed = match &options.smoothing {
        Some(opts) => {
            smooth_feature_edges(mesh, &topo, &curvature, stability, &graph, opts, progress)?
        }
        None => Vec::new(),
    };
    // The feature curves come first in `patches.curves`, in graph order.
    for (c, s) in patches.curves.iter_mut().zip(&smoothed) {
        c.points.clone_from(&s.path);
    }
    // Offset curves from the smoothed feature curves (or the resampled raw chains). Rays are
    // capped at 4/κ_ref ≈ 4 r (the offset distance across a fillet is about r π/4); samples
    // within 1/κ_ref ≈ r of a node are not measured.
    let samples: Vec<(Vec<_>, Vec<usize>)> = if smoothed.is_empty() {
        let raw = SmoothingOptions { iterations: 0, ..Default::default() };
        smooth_feature_edges(
            mesh,
            &topo,
            &curvature,
            stability,
            &graph,
            &raw,
            &mesh_core::NoProgress,
        )?
        .into_iter()
        .map(|s| (s.points, s.faces))
        .collect()
    } else {
        smoothed.iter().map(|s| (s.points.clone(), s.faces.clone())).collect()
    };
    // Skipped (very short) feature edges are not offset.
    let samples: Vec<_> = samples
        .into_iter()
        .zip(&patches.skipped)
        .map(|(s, &skip)| if skip { (Vec::new(), Vec::new()) } else { s })
        .collect();
    let offsets =
        offset_curves(mesh, &topo, &primitive, &graph, &samples, 4.0 / kappa_ref, 1.0 / kappa_ref);
    progress.report("offset curves", 1, 1);
    for o in &offsets {
        patches.curves.push(Curve { kind: CurveKind::Offset, points: o.points.clone() });
    }
    Ok(Layout {
        curvature,
        kappa_ref,
        tau,
        stability,
        primitive,
        graph,
        patches,
        smoothed,
        offset_curves: offsets,
    })
}

/// Smooth every feature edge of `graph` ([`smooth_feature_curve`]), in parallel over the edges
/// (results independent of the thread count).
///
/// Errors: those of [`Field::new`] and [`smooth_feature_curve`] (the first failing edge in graph
/// order).
pub fn smooth_feature_edges(
    mesh: &TriMesh,
    topo: &Topology,
    curvature: &[Principal],
    stability: f64,
    graph: &FeatureGraph,
    options: &SmoothingOptions,
    progress: &dyn Progress,
) -> Result<Vec<SmoothedCurve>> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU64, Ordering};
    let field = Field::new(mesh, topo, curvature, stability)?;
    let total = graph.edges.len() as u64;
    let done = AtomicU64::new(0);
    // Each curve is smoothed on its own; `collect` keeps the order, so the result (and the
    // error reported, the first in graph order) does not depend on the thread count.
    let curves: Vec<Result<SmoothedCurve>> = graph
        .edges
        .par_iter()
        .map(|e| {
            let s = smooth_feature_curve(&field, &e.vertices, options);
            progress.report("smoothing", done.fetch_add(1, Ordering::Relaxed) + 1, total);
            s
        })
        .collect();
    curves.into_iter().collect()
}
