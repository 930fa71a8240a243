//! Times the eigensolver on the regular-plate Dirichlet Laplacian (5-point stencil, mass h²).
//! Input: `GRID K [SLICE] [seq]`; output: a summary line and the solver statistics.
use faer::sparse::Triplet;
use mesh_core::sparse::from_triplets;
use spectral::eigen::{EigenOptions, Mass, Method, lowest_eigenpairs_with_progress};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let nn: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(161);
    let k: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(100);
    let slice: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(80);
    if args.get(3).map(String::as_str) == Some("seq") {
        faer::set_global_parallelism(faer::Par::Seq);
    }
    let m = nn - 1;
    let id = |i: usize, j: usize| i + j * m;
    let mut t = Vec::new();
    for j in 0..m {
        for i in 0..m {
            t.push(Triplet::new(id(i, j), id(i, j), 4.0));
            if i + 1 < m {
                t.push(Triplet::new(id(i, j), id(i + 1, j), -1.0));
                t.push(Triplet::new(id(i + 1, j), id(i, j), -1.0));
            }
            if j + 1 < m {
                t.push(Triplet::new(id(i, j), id(i, j + 1), -1.0));
                t.push(Triplet::new(id(i, j + 1), id(i, j), -1.0));
            }
        }
    }
    let h = 1.0 / nn as f64;
    let kk = from_triplets(m * m, m * m, &t).unwrap();
    let mass = vec![h * h; m * m];
    let block = args.get(4).and_then(|a| a.parse().ok());
    let opts = EigenOptions { method: Method::Lanczos, slice, block, ..Default::default() };
    let t0 = std::time::Instant::now();
    let progress = |stage: &str, done: u64, total: u64| eprintln!("{:.2}s {stage} {done}/{total}", t0.elapsed().as_secs_f64());
    let info = lowest_eigenpairs_with_progress(&kk, Mass::Diagonal(&mass), k, &opts, &progress).unwrap();
    println!(
        "n={} k={} returned={} restarts={} max_backward_error={:e} orthogonality={:e}",
        m * m,
        k,
        info.values.len(),
        info.iterations,
        info.residuals.iter().cloned().fold(0.0, f64::max),
        info.orthogonality_error
    );
    println!("{:#?}", info.stats);
}
