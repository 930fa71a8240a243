//! Patch layout of a mesh file: counts, thresholds and the size of every patch.
//!
//! `cargo run -p patchlayout --example layout_file -- MESH [LABELS]` (LABELS: one integer per
//! triangle, 0 face / 1 fillet / 2 corner, as in `fixtures/patchlayout/*.labels`).

use patchlayout::{LayoutOptions, PatchKind, patch_layout};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.first().ok_or("usage: layout_file MESH [LABELS]")?;
    let (mesh, _) = mesh_core::io::read_tri(std::path::Path::new(path))?;
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &mesh_core::NoProgress)?;
    let p = &layout.patches;
    println!(
        "{} triangles: patches face/fillet/node {:?}; tau {:.3} stability {:.3} kappa_ref {:.3}",
        mesh.n_triangles(),
        p.counts,
        layout.tau,
        layout.stability,
        layout.kappa_ref
    );
    println!("{} nodes, {} feature edges", layout.graph.nodes.len(), layout.graph.edges.len());
    for n in &layout.graph.nodes {
        println!("node at vertex {} regions {:?}", n.vertex, n.regions);
    }
    for o in &p.offset_nodes {
        println!(
            "offset node: node {} region {} edge {:?} vertex {}",
            o.node, o.region, o.feature_edge, o.vertex
        );
    }
    let mut sizes = vec![0usize; p.patch_kind.len()];
    for &id in &p.patch {
        sizes[id] += 1;
    }
    for (id, (k, n)) in p.patch_kind.iter().zip(&sizes).enumerate() {
        println!("patch {id:3} {:6} {n:6} triangles", k.name());
    }
    if let Some(labels) = args.get(1) {
        let truth: Vec<usize> = std::fs::read_to_string(labels)?
            .lines()
            .map(|l| l.trim().parse())
            .collect::<Result<_, _>>()?;
        let idx = |k: PatchKind| match k {
            PatchKind::Face => 0,
            PatchKind::Fillet => 1,
            PatchKind::Node => 2,
        };
        let mut confusion = [[0usize; 3]; 3];
        for (k, &t) in p.kind.iter().zip(&truth) {
            confusion[t][idx(*k)] += 1;
        }
        println!("confusion (rows truth face/fillet/corner, columns layout): {confusion:?}");
    }
    Ok(())
}
