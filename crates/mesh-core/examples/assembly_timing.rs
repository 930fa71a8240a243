//! Times the cotan stiffness assembly on a unit icosphere (default: 6 subdivisions, 40,962
//! vertices). Input: optional subdivision level; output: best-of-5 seconds and the matrix size.
//! Run: `cargo run --release -p mesh-core --example assembly_timing -- 6`.

use mesh_core::generate::{IcosphereParams, icosphere};
use mesh_core::stiffness::cotan_stiffness;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let s: usize = std::env::args().nth(1).map_or(Ok(6), |a| a.parse())?;
    let mesh = icosphere(&IcosphereParams { subdivisions: s, radius: 1.0 })?.mesh;
    let mut best = f64::INFINITY;
    let mut nnz = 0;
    for _ in 0..5 {
        let t = std::time::Instant::now();
        let k = cotan_stiffness(&mesh)?;
        best = best.min(t.elapsed().as_secs_f64());
        nnz = k.compute_nnz();
    }
    println!("vertices {} nnz {nnz}: cotan_stiffness best of 5 {best:.4} s", mesh.n_vertices());
    Ok(())
}
