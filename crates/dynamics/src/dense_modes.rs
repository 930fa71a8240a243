//! The decoupled model of a small dense system (chains, reduced systems): `K φ = λ M φ` with
//! `M` SPD, all pairs, by the dense path of the workspace solver (`eigen`,
//! `Method::Dense`: the Cholesky reduction `C = L⁻¹ K L⁻ᵀ` and a self-adjoint eigensolver).

use crate::error::{Error, Result};
use crate::kernel::{KernelOptions, kernel_dim_complete};
use crate::linear::{LinearModel, Timing};
use eigen::{EigenOptions, Mass, Method, lowest_eigenpairs};
use faer::sparse::Triplet;
use mesh_core::sparse::from_triplets;
use nalgebra::DMatrix;
use std::time::Instant;

/// All eigenpairs of `K φ = λ M φ`, ascending, M-orthonormal, sign normalised like
/// `eigen` (largest-magnitude entry positive, lowest index among ties), with
/// backward errors `‖Kφ − λMφ‖ / ((‖K‖_F + |λ| ‖M‖_F) ‖φ‖)` — `eigen`'s dense path on
/// the matrices converted once at this boundary.
pub fn dense_generalized(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>, Vec<f64>)> {
    let n = k.nrows();
    for (what, got) in [("K columns", k.ncols()), ("M rows", m.nrows()), ("M columns", m.ncols())] {
        if got != n {
            return Err(Error::Shape { what: what.into(), expected: n, got });
        }
    }
    let sparse = |a: &DMatrix<f64>| {
        let t: Vec<_> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .filter(|&(i, j)| a[(i, j)] != 0.0 || i == j)
            .map(|(i, j)| Triplet::new(i, j, a[(i, j)]))
            .collect();
        from_triplets(n, n, &t)
    };
    let (ks, ms) = (sparse(k)?, sparse(m)?);
    let opts = EigenOptions::default().with_method(Method::Dense);
    let info = lowest_eigenpairs(&ks, Mass::Sparse(&ms), n, &opts)?;
    let phi = DMatrix::from_fn(n, n, |i, j| info.vectors[(i, j)]);
    Ok((info.values, phi, info.residuals))
}

/// The [`LinearModel`] of a dense system at `base` with gradient `gradient`, all `n` modes;
/// the kernel is decided on this complete spectrum by the relative gap
/// ([`crate::kernel::kernel_dim_complete`] with the scale `max_i |K_ii| / M_ii`).
pub fn dense_linear_model(
    base: &[f64],
    gradient: Vec<f64>,
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    kernel: &KernelOptions,
    start: Instant,
) -> Result<LinearModel> {
    let assembly = start.elapsed().as_secs_f64();
    let n = base.len();
    if gradient.len() != n || k.nrows() != n {
        return Err(Error::Shape { what: "dense model".into(), expected: n, got: k.nrows() });
    }
    let te = Instant::now();
    let (values, phi, residuals) = dense_generalized(k, m)?;
    let s = (0..n).map(|i| k[(i, i)].abs() / m[(i, i)]).fold(0.0, f64::max);
    let modes: Vec<Vec<f64>> = (0..n).map(|j| phi.column(j).iter().copied().collect()).collect();
    let g = modes.iter().map(|p| p.iter().zip(&gradient).map(|(a, b)| a * b).sum()).collect();
    Ok(LinearModel {
        n_full: n,
        dofs: n,
        base: base.to_vec(),
        gradient,
        kernel_dim: kernel_dim_complete(&values, s, kernel)?.dim,
        eigenvalues: values,
        modes,
        modal_gradient: g,
        residuals,
        iterations: 0,
        timing: Timing {
            assembly,
            eigensolve: te.elapsed().as_secs_f64(),
            total: start.elapsed().as_secs_f64(),
        },
    })
}

/// The linearised rod at `base`: `G = dV`, `K = d²V`, `M(x_b)` and all its modes (kernel by
/// the relative gap, `kernel`).
pub fn rod_linear_model(
    rod: &crate::chain::Rod,
    base: &[f64],
    kernel: &KernelOptions,
) -> Result<LinearModel> {
    let start = Instant::now();
    rod.validate()?;
    let g = rod.gradient(base)?;
    let k = rod.hessian(base)?;
    let m = rod.mass_matrix(base)?;
    dense_linear_model(base, g, &k, &m, kernel, start)
}
