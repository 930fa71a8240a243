//! `modal layout MESH [--tau T] [--stability S] [--json] [-o OUT.ply|OUT.glb]
//! [--curves OUT.obj]`: the feature graph and face/fillet/node patch layout
//! (`patchlayout::patch_layout`).

use crate::error::Result;
use crate::output::{Counts, FeatureEdgeOut, JsonStyle, LayoutOutput, NodeOut, print_report};
use crate::spectral_common::load_surface;
use mesh_core::io::obj::{Polyline, write_polylines};
use mesh_core::trimesh::per_corner;
use mesh_core::{ScalarField, VertexAttributes};
use patchlayout::curves::Curve;
use patchlayout::{LayoutOptions, PatchKind, patch_layout};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `modal layout`.
#[derive(Debug, clap::Args)]
pub struct LayoutArgs {
    /// The triangle mesh (closed or with boundary, manifold, consistently oriented).
    pub mesh: PathBuf,
    /// Repair the mesh first (see `modal convert --repair`; summary on stderr).
    #[arg(long)]
    pub repair: bool,
    /// Flatness threshold on |κmax| (default ½ κ_ref, κ_ref = median |κmax| of the curved
    /// triangles, see docs/patchlayout.md).
    #[arg(long)]
    pub tau: Option<f64>,
    /// Stability threshold on |κmax| − |κmin| (default ½ κ_ref).
    #[arg(long)]
    pub stability: Option<f64>,
    /// Flat components with fewer triangles are not primitives.
    #[arg(long, default_value_t = 4)]
    pub min_primitive_faces: usize,
    /// Keep the feature edges as mesh-edge chains (skip the eq. 4.2 smoothing).
    #[arg(long)]
    pub no_smoothing: bool,
    /// Print JSON (`counts`, `labels`, `patch`, `nodes`, `feature_edges`, `seconds`, …).
    #[arg(long)]
    pub json: bool,
    /// Write the mesh coloured by patch (.ply/.glb; every triangle gets its own vertices), with
    /// scalars `patch` and `kind` (0 face, 1 fillet, 2 node).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Write the feature edges, offset curves and node curves as OBJ polylines (`l` records,
    /// one group per curve kind).
    #[arg(long)]
    pub curves: Option<PathBuf>,
}

/// A colour per patch: hue by kind (face blue, fillet orange, node green), lightness varied by
/// patch id so that neighbouring patches of one kind differ.
fn patch_color(kind: PatchKind, id: usize) -> [u8; 4] {
    let base: [f64; 3] = match kind {
        PatchKind::Face => [66.0, 133.0, 244.0],
        PatchKind::Fillet => [244.0, 150.0, 40.0],
        PatchKind::Node => [60.0, 180.0, 75.0],
    };
    let t = [0.55, 0.8, 1.0, 0.7, 0.9, 0.62][id % 6];
    let c = |k: usize| (base[k] * t + 255.0 * (1.0 - t) * 0.25).round().clamp(0.0, 255.0) as u8;
    [c(0), c(1), c(2), 255]
}

/// Write the layout curves as OBJ polylines, one group `KIND_K` per curve.
fn write_curves(path: &Path, curves: &[Curve]) -> Result<()> {
    let lines: Vec<Polyline> = curves
        .iter()
        .enumerate()
        .map(|(k, c)| Polyline { group: format!("{}_{k}", c.kind.name()), points: &c.points })
        .collect();
    write_polylines(path, "modal layout: feature edges, offset curves, node curves", &lines)?;
    Ok(())
}

/// Run `modal layout`.
pub fn run(args: &LayoutArgs) -> Result<()> {
    let start = Instant::now();
    let mesh = load_surface(&args.mesh, args.repair)?;
    let options = LayoutOptions {
        tau: args.tau,
        stability: args.stability,
        min_primitive_faces: args.min_primitive_faces,
        smoothing: (!args.no_smoothing).then(patchlayout::smoothing::SmoothingOptions::default),
    };
    let layout = patch_layout(&mesh, &options, &mesh_core::NoProgress)?;
    let p = &layout.patches;
    if let Some(out) = &args.output {
        let colors: Vec<[u8; 4]> =
            p.kind.iter().zip(&p.patch).map(|(&k, &id)| patch_color(k, id)).collect();
        let kind: Vec<f64> = p.kind.iter().map(|&k| k as usize as f64).collect();
        let ids: Vec<f64> = p.patch.iter().map(|&id| id as f64).collect();
        let attrs = VertexAttributes {
            normals: None,
            colors: Some(per_corner(&colors)),
            scalars: vec![
                ScalarField { name: "patch".into(), values: per_corner(&ids) },
                ScalarField { name: "kind".into(), values: per_corner(&kind) },
            ],
        };
        mesh_core::io::write_tri(out, &mesh.unweld(), &attrs)?;
    }
    if let Some(path) = &args.curves {
        write_curves(path, &p.curves)?;
    }
    let pos = mesh.positions();
    let report = LayoutOutput {
        counts: Counts { face: p.counts[0], fillet: p.counts[1], node: p.counts[2] },
        labels: p.kind.iter().map(|k| k.name()).collect(),
        patch: p.patch.clone(),
        nodes: layout
            .graph
            .nodes
            .iter()
            .map(|n| NodeOut {
                vertex: n.vertex,
                position: [pos[n.vertex].x, pos[n.vertex].y, pos[n.vertex].z],
                regions: n.regions.clone(),
            })
            .collect(),
        feature_edges: layout
            .graph
            .edges
            .iter()
            .map(|e| FeatureEdgeOut {
                regions: e.regions,
                nodes: e.ends,
                vertices: e.vertices.clone(),
            })
            .collect(),
        tau: layout.tau,
        stability: layout.stability,
        kappa_ref: layout.kappa_ref,
        seconds: start.elapsed().as_secs_f64(),
    };
    let json = args.json.then_some(JsonStyle::Compact);
    print_report(&report, json, |out| {
        let c = report.counts;
        writeln!(out, "patches: {} face, {} fillet, {} node", c.face, c.fillet, c.node)?;
        writeln!(
            out,
            "feature graph: {} nodes, {} feature edges",
            report.nodes.len(),
            report.feature_edges.len()
        )?;
        writeln!(
            out,
            "tau {:.6e}, stability {:.6e} (kappa_ref {:.6e})",
            report.tau, report.stability, report.kappa_ref
        )?;
        Ok(())
    })
}
