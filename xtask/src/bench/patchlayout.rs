//! The `patchlayout` benchmark (issue 7): the whole pipeline on a rounded box of about 100k
//! triangles (regular, and jittered by 1 % of the fillet radius), stage by stage — topology,
//! curvature, feature graph (primitives + region growing + graph), patches (offset nodes, node
//! curves, labels), feature-curve smoothing, offset curves — and end to end; the curvature stage against
//! libigl's `principal_curvature` on the same mesh (`xtask/peers/principal_curvature_peer.py`).
//!
//! Seconds, best of 3, default options. Goal: end to end ≤ 3 s for 100k triangles.

use super::BenchRow;
use super::cpu::best_of;
use super::peer::{PeerEnv, run_json};
use crate::fixtures::BoxError;
use mesh_core::curvature::face_curvature;
use mesh_core::generate::{RoundedBoxParams, rounded_box};
use mesh_core::{NoProgress, Topology, TriMesh};
use patchlayout::layout::patch_layout_from_graph;
use patchlayout::offset_curves::offset_curves;
use patchlayout::pipeline::{build_feature_graph, smooth_feature_edges};
use patchlayout::smoothing::SmoothingOptions;
use patchlayout::thresholds::{default_stability, default_tau, reference_curvature};
use patchlayout::{LayoutOptions, patch_layout};
use std::path::Path;

/// Timed repetitions.
const REPEAT: usize = 3;
/// Resolution 48, 24 fillet segments: 107,136 triangles.
const PARAMS: RoundedBoxParams =
    RoundedBoxParams { size: [2.0, 1.0, 1.0], radius: 0.2, segments: 24, resolution: 48 };

fn seconds<T>(f: impl FnMut() -> T) -> (f64, T) {
    let (t, r) = best_of(REPEAT, f);
    (t.wall, r)
}

fn row(name: String, value: f64, notes: String) -> BenchRow {
    BenchRow { name, value, unit: "s".into(), peer: None, peer_value: None, ratio: None, notes }
}

/// Stage rows for one mesh.
fn stages(mesh: &TriMesh, tag: &str, what: &str) -> Result<Vec<BenchRow>, BoxError> {
    let nf = mesh.n_triangles();
    let common = format!("{what}, {nf} triangles; best of {REPEAT}");
    let (t_topo, topo) = seconds(|| Topology::new(mesh));
    let (t_curv, curv) = seconds(|| face_curvature(mesh, &topo));
    let curv = curv?;
    let kref = reference_curvature(mesh, &curv);
    let (tau, stab) = (default_tau(kref), default_stability(kref));
    let (t_graph, graph) = seconds(|| build_feature_graph(&topo, &curv, tau, stab, kref, 4));
    let (primitive, n, graph) = graph?;
    let (t_patch, patches) =
        seconds(|| patch_layout_from_graph(mesh, &topo, &primitive, n, &graph));
    let opts = SmoothingOptions::default();
    let (t_smooth, smoothed) =
        seconds(|| smooth_feature_edges(mesh, &topo, &curv, stab, &graph, &opts, &NoProgress));
    let samples: Vec<_> = smoothed?.into_iter().map(|s| (s.points, s.faces)).collect();
    let (t_offset, offsets) = seconds(|| {
        offset_curves(mesh, &topo, &primitive, &graph, &samples, 4.0 / kref, 1.0 / kref)
    });
    let (t_all, layout) = seconds(|| patch_layout(mesh, &LayoutOptions::default(), &NoProgress));
    let layout = layout?;
    let counts = patches.counts;
    if layout.patches.counts != counts {
        return Err("patchlayout bench: the staged and end-to-end layouts differ".into());
    }
    let goal = if t_all <= 3.0 { "meets the 3 s goal" } else { "MISSES the 3 s goal" };
    Ok(vec![
        row(format!("patchlayout_topology{tag}"), t_topo, format!("Topology::new; {common}")),
        row(
            format!("patchlayout_curvature{tag}"),
            t_curv,
            format!("face_curvature (HP shape operator, per-triangle average); {common}"),
        ),
        row(
            format!("patchlayout_feature_graph{tag}"),
            t_graph,
            format!(
                "build_feature_graph (primitives, region growing, nodes, feature edges); {common}"
            ),
        ),
        row(
            format!("patchlayout_patches{tag}"),
            t_patch,
            format!(
                "patch_layout_from_graph (offset nodes, node curves, labels, curves); counts {counts:?}; {common}"
            ),
        ),
        row(
            format!("patchlayout_smoothing{tag}"),
            t_smooth,
            format!(
                "smooth_feature_edges ({} edges, {} iterations max); {common}",
                graph.edges.len(),
                opts.iterations
            ),
        ),
        row(
            format!("patchlayout_offset_curves{tag}"),
            t_offset,
            format!(
                "offset_curves ({} curves: straightest-geodesic rays, hat-kernel d(t)); {common}",
                offsets.len()
            ),
        ),
        row(
            format!("patchlayout_end_to_end{tag}"),
            t_all,
            format!("patch_layout (all stages, default options); {common}; {goal}"),
        ),
    ])
}

/// Run the benchmark; `dir` is `target/bench`.
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let mesh = rounded_box(&PARAMS)?.mesh;
    let what = "rounded box 2×1×1, r 0.2, 24 segments, resolution 48";
    let mut rows = stages(&mesh, "", what)?;
    // The curvature noise of the `noisy_box` fixture: jitter δ gives |κ| ≈ δ/h², 0.002/0.075²
    // there; here h = 0.6/48 = 0.0125, so δ = 0.002 (h/0.075)² = 5.6e-5 (0.44 % of h). (The same
    // δ/h, 2.7 %, reads as |κ| ≈ 2.2 ≈ τ on this finer grid and breaks the faces apart.)
    let h = 0.6 / 48.0;
    let delta = 0.002 * (h / 0.075f64).powi(2);
    let noisy = mesh_core::generate::jittered(&mesh, delta, 1)?;
    let label = format!("{what}, jittered ≤ {delta:.2e} (δ/h² as in the noisy_box fixture)");
    rows.extend(stages(&noisy, "_jittered", &label)?);
    match PeerEnv::get(peer)? {
        Some(env) => {
            let file = dir.join("patchlayout_box.obj");
            mesh_core::io::write_tri(&file, &mesh, &Default::default())?;
            let v = run_json(&env, "principal_curvature_peer.py", &[file.as_os_str()])?;
            let peer_value = v["principal_curvature_seconds"]
                .as_f64()
                .ok_or("peer: no principal_curvature_seconds")?;
            let ours = &mut rows[1];
            ours.peer = Some("libigl principal_curvature (radius 5)".into());
            ours.peer_value = Some(peer_value);
            ours.ratio = Some(peer_value / ours.value);
        }
        None => {
            rows[1].notes.push_str("; peer: run with --peer for libigl principal_curvature");
        }
    }
    Ok(rows)
}
