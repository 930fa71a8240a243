//! Shared helpers of the dynamics tests.
#![allow(dead_code)]

use dynamics::potential::Potential;
use mesh_core::sparse::{SparseMatrix, to_triplets};

/// Dense copy of a sparse matrix.
pub fn dense(m: &SparseMatrix) -> Vec<Vec<f64>> {
    let mut d = vec![vec![0.0; m.ncols()]; m.nrows()];
    for t in to_triplets(m) {
        d[t.row][t.col] += t.val;
    }
    d
}

/// Max |a − b| over all entries.
pub fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter().flatten().zip(b.iter().flatten()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Max |entry|.
pub fn max_abs(a: &[Vec<f64>]) -> f64 {
    a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Central-difference gradient of `V` at `x` with step `h`.
pub fn fd_gradient(p: &Potential, x: &[f64], h: f64) -> Vec<f64> {
    (0..x.len())
        .map(|i| {
            let (mut a, mut b) = (x.to_vec(), x.to_vec());
            a[i] += h;
            b[i] -= h;
            (p.value(&a).unwrap() - p.value(&b).unwrap()) / (2.0 * h)
        })
        .collect()
}

/// Central-difference Hessian (columns = differences of the analytic gradient).
pub fn fd_hessian(p: &Potential, x: &[f64], h: f64) -> Vec<Vec<f64>> {
    let n = x.len();
    let mut out = vec![vec![0.0; n]; n];
    for j in 0..n {
        let (mut a, mut b) = (x.to_vec(), x.to_vec());
        a[j] += h;
        b[j] -= h;
        let ga = p.gradient(&a).unwrap();
        let gb = p.gradient(&b).unwrap();
        for i in 0..n {
            out[i][j] = (ga[i] - gb[i]) / (2.0 * h);
        }
    }
    out
}
