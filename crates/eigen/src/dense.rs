//! The dense path: the full generalized spectrum of a small problem by reduction to a standard
//! symmetric eigenproblem (`C = L⁻¹ K L⁻ᵀ` with `M = LLᵀ`; for diagonal `M`, `L = M^½`) and
//! faer's self-adjoint eigensolver. Cost `O(n³)`, memory `O(n²)`: used below
//! [`super::DENSE_MAX`] vertices and on request.

use super::mass::Mass;
use crate::error::{Error, Result};
use crate::sparse::{SparseMatrix, to_triplets};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, MatRef, Par, Side};

fn to_dense(a: &SparseMatrix) -> Mat<f64> {
    let mut d = Mat::<f64>::zeros(a.nrows(), a.ncols());
    for t in to_triplets(a) {
        d[(t.row, t.col)] += t.val;
    }
    d
}

/// Eigenvalues (ascending) and orthonormal eigenvectors of the symmetric matrix `a` (its lower
/// triangle), by faer's self-adjoint eigensolver on one thread: its two-thread kernels split
/// inner dimensions and round differently, and results must not depend on the thread count.
/// `what` names the matrix in the error.
pub(crate) fn symmetric_eigen(a: MatRef<'_, f64>, what: &str) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = a.nrows();
    // Solved on a / max|a_ij| and scaled back: faer's dense solver lost about 7 of 16 digits on
    // a mesh Laplacian of 642 vertices scaled by 1e-6 (entries near 1e14; eigenvalues 2.3e-7
    // off, the kernel at 3e-7 of the largest instead of 1e-17), while the same matrix at unit
    // scale is exact to rounding. Dividing by a power of two keeps the scaling itself exact.
    let amax = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .fold(0.0f64, |m, (i, j)| m.max(a[(i, j)].abs()));
    if amax.is_finite() && amax > 0.0 {
        let p = 2f64.powi(amax.log2().round() as i32);
        if p != 1.0 {
            let scaled = Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)] / p);
            let (vals, u) = symmetric_eigen_unscaled(scaled.as_ref(), what)?;
            return Ok((vals.into_iter().map(|v| v * p).collect(), u));
        }
    }
    symmetric_eigen_unscaled(a, what)
}

fn symmetric_eigen_unscaled(a: MatRef<'_, f64>, what: &str) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = a.nrows();
    let mut d = faer::diag::Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    let scratch =
        self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, Par::Seq, Default::default());
    let mut mem = MemBuffer::new(scratch);
    self_adjoint_evd(
        a,
        d.as_mut(),
        Some(u.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| Error::Factorization { what: what.into(), reason: format!("{e:?}") })?;
    Ok(((0..n).map(|i| d.column_vector()[i]).collect(), u))
}

/// All eigenpairs `(λ ascending, M-orthonormal vectors as columns)` of `K φ = λ M φ`.
pub fn full_spectrum(k: &SparseMatrix, m: &Mass<'_>) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = k.nrows();
    let kd = to_dense(k);
    match m {
        Mass::Diagonal(d) => {
            let s: Vec<f64> = d.iter().map(|x| 1.0 / x.sqrt()).collect();
            let c = Mat::<f64>::from_fn(n, n, |i, j| s[i] * kd[(i, j)] * s[j]);
            let (vals, u) = symmetric_eigen(c.as_ref(), "dense eigen")?;
            let x = Mat::<f64>::from_fn(n, n, |i, j| s[i] * u[(i, j)]);
            Ok((vals, x))
        }
        Mass::Sparse(ms) => {
            let md = to_dense(ms);
            let l = md.llt(Side::Lower).map_err(|_| Error::SingularMass {
                row: 0,
                reason: "dense Cholesky of the mass matrix failed".into(),
            })?;
            let lm = l.L();
            let mut c = kd.clone();
            solve_lower_triangular_in_place(lm, c.as_mut(), Par::Seq);
            let mut ct = c.transpose().to_owned();
            solve_lower_triangular_in_place(lm, ct.as_mut(), Par::Seq);
            let (vals, mut x) = symmetric_eigen(ct.as_ref(), "dense eigen")?;
            solve_upper_triangular_in_place(lm.transpose(), x.as_mut(), Par::Seq);
            Ok((vals, x))
        }
    }
}
