//! Offset curves from the distance function `d(t)` along each feature edge (thesis §4.4.1).
//!
//! At every interior sample `q_k` of a feature curve (tangent `T_k` from its neighbours, triangle
//! normal `n`), two straightest-geodesic rays `±n × T_k` ([`crate::geodesic_trace`]) run until
//! they enter a flat primitive; the length travelled is the offset distance `d_i(s_k)` to the
//! primitive `i` reached. Rays that reach no primitive of the feature edge within the length cap,
//! or a third primitive, and rays from samples within `1/κ_ref` (about one fillet radius) of an
//! end node (where the curve bends into the unstable corner and `±n × T` points across it) are
//! missing; missing values are filled by linear interpolation, constant beyond the last value. Each `d_i` is smoothed
//! with the hat kernel `w(u) = max(0, 1 − |u|/σ)`, `σ = 4 h̄` (`h̄` the mean sample spacing):
//! `d̃(s) = Σ_m w(s − s_m) d_m Δs_m / Σ_m w(s − s_m) Δs_m` over the data extended past both ends
//! by point mirroring (`2 d(s₀) − d(2 s₀ − s)`, which keeps linear trends), and the end values
//! are kept. The offset curve on side `i` is the polyline of the ray end points at length
//! `d̃_i(s_k)`.

use crate::feature_graph::FeatureGraph;
use crate::geodesic_trace::{Surface, trace_straightest};
use crate::primitives::NONE;
use crate::smoothing::project_near;
use mesh_core::geometry::face_normals;
use mesh_core::{Topology, TriMesh, Vec3};

/// One offset curve.
#[derive(Debug, Clone, PartialEq)]
pub struct OffsetCurve {
    /// The feature edge (index into [`FeatureGraph::edges`]).
    pub feature_edge: usize,
    /// The region (= primitive) on this side.
    pub region: usize,
    /// Raw ray lengths per interior sample (`None`: the ray missed).
    pub raw: Vec<Option<f64>>,
    /// Smoothed distances `d̃` per interior sample.
    pub distances: Vec<f64>,
    /// The curve's points.
    pub points: Vec<Vec3>,
}

/// Hat-kernel smoothing of `values` at arc lengths `s` (see the module documentation), ends kept.
pub fn hat_smooth(s: &[f64], values: &[f64], sigma: f64) -> Vec<f64> {
    let m = values.len();
    if m < 3 || sigma <= 0.0 {
        return values.to_vec();
    }
    // Extended data: point mirroring at both ends.
    let (s0, s1) = (s[0], s[m - 1]);
    let (v0, v1) = (values[0], values[m - 1]);
    let mut ext: Vec<(f64, f64)> = Vec::with_capacity(3 * m);
    for k in (1..m).rev() {
        ext.push((2.0 * s0 - s[k], 2.0 * v0 - values[k]));
    }
    ext.extend(s.iter().copied().zip(values.iter().copied()));
    for k in (0..m - 1).rev() {
        ext.push((2.0 * s1 - s[k], 2.0 * v1 - values[k]));
    }
    let n = ext.len();
    let ds = |k: usize| {
        let lo = if k == 0 { ext[0].0 } else { 0.5 * (ext[k - 1].0 + ext[k].0) };
        let hi = if k + 1 == n { ext[n - 1].0 } else { 0.5 * (ext[k].0 + ext[k + 1].0) };
        (hi - lo).max(0.0)
    };
    let mut out: Vec<f64> = s
        .iter()
        .map(|&x| {
            let (mut num, mut den) = (0.0, 0.0);
            for (k, &(sk, vk)) in ext.iter().enumerate() {
                let w = (1.0 - (x - sk).abs() / sigma).max(0.0) * ds(k);
                num += w * vk;
                den += w;
            }
            if den > 0.0 { num / den } else { 0.0 }
        })
        .collect();
    out[0] = v0;
    out[m - 1] = v1;
    out
}

/// Fill `None` entries by linear interpolation in `s` (constant beyond the first/last value);
/// `None` when every entry is missing.
fn fill(s: &[f64], raw: &[Option<f64>]) -> Option<Vec<f64>> {
    let known: Vec<usize> = (0..raw.len()).filter(|&k| raw[k].is_some()).collect();
    let (&first, &last) = (known.first()?, known.last()?);
    Some(
        (0..raw.len())
            .map(|k| match raw[k] {
                Some(v) => v,
                None if k < first => raw[first].unwrap_or(0.0),
                None if k > last => raw[last].unwrap_or(0.0),
                None => {
                    let a = *known.iter().rev().find(|&&j| j < k).unwrap_or(&first);
                    let b = *known.iter().find(|&&j| j > k).unwrap_or(&last);
                    let (va, vb) = (raw[a].unwrap_or(0.0), raw[b].unwrap_or(0.0));
                    let t = if s[b] > s[a] { (s[k] - s[a]) / (s[b] - s[a]) } else { 0.0 };
                    va + (vb - va) * t
                }
            })
            .collect(),
    )
}

/// The offset curves of every feature edge, from its sample points and their triangles
/// (`curves[e] = (points, faces)`, e.g. the smoothed feature curves); rays are capped at
/// `max_length`, samples closer than `node_radius` (arc length) to an end node are not measured.
pub fn offset_curves(
    mesh: &TriMesh,
    topo: &Topology,
    primitive: &[usize],
    graph: &FeatureGraph,
    curves: &[(Vec<Vec3>, Vec<usize>)],
    max_length: f64,
    node_radius: f64,
) -> Vec<OffsetCurve> {
    let normals = face_normals(mesh);
    let surface = Surface { mesh, topo, normals: &normals };
    let stop = |g: usize| primitive[g] != NONE;
    let mut out = Vec::new();
    for (e, (pts, faces)) in curves.iter().enumerate() {
        let m = pts.len();
        if m < 3 {
            continue;
        }
        let regions = graph.edges[e].regions;
        let mut s = vec![0.0];
        for w in pts.windows(2) {
            s.push(s[s.len() - 1] + (w[1] - w[0]).norm());
        }
        let interior: Vec<usize> = (1..m - 1).collect();
        // Per interior sample: start point (just inside its triangle), and for each side the
        // direction and the raw distance.
        let mut starts = Vec::new();
        let mut dirs: Vec<[Option<Vec3>; 2]> = Vec::new();
        let mut raw: [Vec<Option<f64>>; 2] = [Vec::new(), Vec::new()];
        let has_end_nodes = graph.edges[e].ends.is_some();
        for &k in &interior {
            let near_node = has_end_nodes && (s[k] < node_radius || s[m - 1] - s[k] < node_radius);
            // The triangle that holds the sample (the sample's own may only touch it).
            let (q, f) = project_near(mesh, topo, &pts[k], faces[k]);
            let [a, b, c] = mesh.corners(f);
            let q = q + ((a + b + c) / 3.0 - q) * 1e-7;
            let t = (pts[k + 1] - pts[k - 1]).normalize();
            let across = normals[f].cross(&t);
            let mut side_dir = [None, None];
            let mut side_len = [None, None];
            for sign in [1.0, -1.0] {
                let d = across * sign;
                let end = trace_straightest(&surface, f, q, d, max_length, &stop);
                if end.stopped
                    && !near_node
                    && let Some(r) = regions.iter().position(|&r| r == primitive[end.face])
                    && side_len[r].is_none()
                {
                    side_len[r] = Some(end.length);
                    side_dir[r] = Some(d);
                }
            }
            // A side whose ray missed goes opposite to the other side's ray.
            for r in 0..2 {
                if side_dir[r].is_none()
                    && let Some(d) = side_dir[1 - r]
                {
                    side_dir[r] = Some(-d);
                }
            }
            starts.push((q, f));
            dirs.push(side_dir);
            raw[0].push(side_len[0]);
            raw[1].push(side_len[1]);
        }
        let si: Vec<f64> = interior.iter().map(|&k| s[k]).collect();
        let spacing = s[m - 1] / (m - 1) as f64;
        for r in 0..2 {
            let Some(filled) = fill(&si, &raw[r]) else { continue };
            let distances = hat_smooth(&si, &filled, 4.0 * spacing);
            let points: Vec<Vec3> = starts
                .iter()
                .zip(&dirs)
                .zip(&distances)
                .filter_map(|((&(q, f), d), &len)| {
                    let d = d[r]?;
                    Some(trace_straightest(&surface, f, q, d, len, &|_| false).point)
                })
                .collect();
            if points.len() >= 2 {
                out.push(OffsetCurve {
                    feature_edge: e,
                    region: regions[r],
                    raw: raw[r].clone(),
                    distances,
                    points,
                });
            }
        }
    }
    out
}
