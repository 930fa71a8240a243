//! Patch layout of mesh-core's rounded box, compared with the generator's ground truth.
//!
//! `cargo run -p patchlayout --example rounded_box_layout [resolution] [segments] [jitter] [sx,sy,sz]`

use mesh_core::generate::{RoundedBoxParams, rounded_box, rounded_box_labels};
use patchlayout::{LayoutOptions, patch_layout};
use test_support::rounded_box::kind_matches;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let resolution = args.first().map_or(Ok(8), |s| s.parse())?;
    let segments = args.get(1).map_or(Ok(4), |s| s.parse())?;
    let mut params = RoundedBoxParams { resolution, segments, ..Default::default() };
    if let Some(size) = args.get(3) {
        let v: Vec<f64> = size.split(',').map(str::parse).collect::<Result<_, _>>()?;
        params.size = [v[0], v[1], v[2]];
    }
    let jitter: f64 = args.get(2).map_or(Ok(0.0), |s| s.parse())?;
    let mesh = rounded_box(&params)?.mesh;
    // Every coordinate moved by up to `jitter` (a fixed-seed xorshift).
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        2.0 * ((x >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    };
    let moved = mesh
        .positions()
        .iter()
        .map(|p| p + jitter * mesh_core::Vec3::new(next(), next(), next()))
        .collect();
    let mesh = mesh.with_positions(moved)?;
    let truth = rounded_box_labels(&params)?;
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &mesh_core::NoProgress)?;
    let p = &layout.patches;
    let agree = p.kind.iter().zip(&truth).filter(|(k, t)| kind_matches(**k, t.kind)).count();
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
    let mut sizes = vec![0usize; p.patch_kind.len()];
    for &id in &p.patch {
        sizes[id] += 1;
    }
    println!("patch sizes {sizes:?}");
    let split = p.offset_nodes.iter().filter(|o| o.feature_edge.is_some()).count();
    println!("split offset nodes: {split}");
    if std::env::var_os("SHOW_NODES").is_some() {
        let pos = mesh.positions();
        for (k, n) in layout.graph.nodes.iter().enumerate() {
            println!("node {k} at {:?} regions {:?}", pos[n.vertex].as_slice(), n.regions);
            for o in p.offset_nodes.iter().filter(|o| o.node == k) {
                println!("   region {} vertex at {:?}", o.region, pos[o.vertex].as_slice());
            }
        }
    }
    println!(
        "labels matching the ground truth: {:.2} %",
        100.0 * agree as f64 / truth.len() as f64
    );
    Ok(())
}
