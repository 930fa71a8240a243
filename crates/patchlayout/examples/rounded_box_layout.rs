//! Patch layout of mesh-core's rounded box, compared with the generator's ground truth.
//!
//! `cargo run -p patchlayout --example rounded_box_layout [resolution] [segments] [jitter]`

use mesh_core::generate::{BoxPatchKind, RoundedBoxParams, rounded_box, rounded_box_labels};
use patchlayout::{LayoutOptions, PatchKind, patch_layout};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let resolution = args.first().map_or(Ok(8), |s| s.parse())?;
    let segments = args.get(1).map_or(Ok(4), |s| s.parse())?;
    let params = RoundedBoxParams { resolution, segments, ..Default::default() };
    let mesh = rounded_box(&params)?.mesh;
    let truth = rounded_box_labels(&params)?;
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &mesh_core::NoProgress)?;
    let p = &layout.patches;
    let agree = p
        .kind
        .iter()
        .zip(&truth)
        .filter(|(k, t)| {
            matches!(
                (k, t.kind),
                (PatchKind::Face, BoxPatchKind::Face)
                    | (PatchKind::Fillet, BoxPatchKind::Fillet)
                    | (PatchKind::Node, BoxPatchKind::Corner)
            )
        })
        .count();
    println!(
        "{} triangles, kappa_ref {:.3}, tau {:.3}, stability {:.3}",
        mesh.n_triangles(),
        layout.kappa_ref,
        layout.tau,
        layout.stability
    );
    println!(
        "patches face/fillet/node {:?}, nodes {}, feature edges {}",
        p.counts,
        layout.graph.nodes.len(),
        layout.graph.edges.len()
    );
    println!(
        "labels matching the ground truth: {:.2} %",
        100.0 * agree as f64 / truth.len() as f64
    );
    Ok(())
}
