//! Lowest Dirichlet modes of the unit-square plate, timed, against the exact discrete spectrum.
//!
//! Input (arguments, all optional): `N K [SLICE] [seq]` — plate cells per side (default 160),
//! pairs wanted (100), pairs per slice (80; 0 = one Lanczos run), `seq` for one thread.
//! Output: one summary line (pairs, restarts, worst backward error, worst relative error against
//! `(4/h²)(sin²(mπh/2) + sin²(nπh/2))`, orthogonality) and the solver's time breakdown.
//! Run: `cargo run --release -p spectral --example plate_modes -- 160 300`.

use eigen::{EigenOptions, Method};
use mesh_core::generate::{PlateParams, plate};
use spectral::Boundary;
use spectral::operator::{OperatorKind, mesh_modes};
use std::f64::consts::PI;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(Ok(160), |a| a.parse())?;
    let k: usize = args.get(1).map_or(Ok(100), |a| a.parse())?;
    let slice: usize = args.get(2).map_or(Ok(80), |a| a.parse())?;
    if args.get(3).map(String::as_str) == Some("seq") {
        faer::set_global_parallelism(faer::Par::Seq);
    }
    let g = plate(&PlateParams { n, ..Default::default() })?;
    let opts = EigenOptions::default().with_method(Method::Lanczos).with_slice(slice);
    let m = mesh_modes(&g.mesh, OperatorKind::Laplace, Boundary::Dirichlet, k, &opts)?;
    let h = 1.0 / n as f64;
    let s = |q: usize| (q as f64 * PI * h / 2.0).sin().powi(2);
    let mut exact: Vec<f64> =
        (1..n).flat_map(|a| (1..n).map(move |b| 4.0 / (h * h) * (s(a) + s(b)))).collect();
    exact.sort_by(f64::total_cmp);
    let rel = m.values.iter().zip(&exact).map(|(a, b)| ((a - b) / b).abs()).fold(0.0, f64::max);
    println!(
        "unknowns={} pairs={} restarts={} max_backward_error={:.1e} max_rel_error={:.1e} orthogonality={:.1e}",
        m.index.len(),
        m.values.len(),
        m.info.iterations,
        m.info.residuals.iter().copied().fold(0.0, f64::max),
        rel,
        m.info.orthogonality_error
    );
    println!("{:#?}", m.info.stats);
    Ok(())
}
