//! Your own K and M in, eigenpairs out: the lowest 20 vibration modes of a membrane with a
//! non-uniform density, assembled here as plain triplets (no mesh types), solved with the
//! default options (shift-and-invert block Lanczos, certified complete by an LDLᵀ inertia count).
//!
//! `cargo run --release -p modal-eigen --example own_matrices [N]` (an N × N grid, default 150).
//! Compare with scipy: `eigsh(K, 20, M, sigma=-1e-3 * K.diagonal().mean(), which='LM')`.

use eigen::sparse::from_triplets;
use eigen::{EigenOptions, Mass, lowest_eigenpairs, relative_residuals};
use faer::sparse::Triplet;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(150);
    // A clamped N × N membrane on the unit square, h = 1/(N + 1): the 5-point stiffness K (SPD)
    // and a lumped mass M = h² ρ(x, y) whose density doubles from left to right.
    let h = 1.0 / (n + 1) as f64;
    let id = |i: usize, j: usize| i + j * n;
    let mut t = Vec::new();
    let mut m = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            t.push(Triplet::new(id(i, j), id(i, j), 4.0));
            if i + 1 < n {
                t.push(Triplet::new(id(i, j), id(i + 1, j), -1.0));
                t.push(Triplet::new(id(i + 1, j), id(i, j), -1.0));
            }
            if j + 1 < n {
                t.push(Triplet::new(id(i, j), id(i, j + 1), -1.0));
                t.push(Triplet::new(id(i, j + 1), id(i, j), -1.0));
            }
            m[id(i, j)] = h * h * (1.0 + (i + 1) as f64 * h);
        }
    }
    let k = from_triplets(n * n, n * n, &t)?;

    let info = lowest_eigenpairs(&k, Mass::Diagonal(&m), 20, &EigenOptions::default())?;
    let rel = relative_residuals(&k, &Mass::Diagonal(&m), &info.values, info.vectors.as_ref());
    println!("{} unknowns, {} pairs by {:?}", n * n, info.values.len(), info.method);
    println!(" j  λ_j               ‖Kφ−λMφ‖/‖Kφ‖   backward error");
    for (j, &lambda) in info.values.iter().enumerate() {
        println!("{j:2}  {lambda:<16.10e}  {:.2e}       {:.2e}", rel[j], info.residuals[j]);
    }
    println!(
        "{} restarts, {} solves, shift σ = {:.3e}, M-orthogonality error {:.1e}, {:.3} s",
        info.iterations,
        info.stats.solves,
        info.shift,
        info.orthogonality_error,
        info.stats.total_seconds
    );
    if let Some((tau, count)) = info.stats.inertia {
        println!("certificate: LDLᵀ inertia counts {count} eigenvalues below τ = {tau:.6e}");
    }
    Ok(())
}
