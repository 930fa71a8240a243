//! The decoupled model of a small dense system (chains): `K φ = λ M φ` with `M` SPD, all pairs,
//! via the Cholesky reduction `C = L⁻¹ K L⁻ᵀ` (`M = L Lᵀ`), `φ = L⁻ᵀ y` (nalgebra). The
//! workspace solver (`spectral::eigen`) asks for `k < n` pairs; chains need the whole spectrum,
//! including the one-coordinate pendulum.

use crate::error::{Error, Result};
use crate::linear::{LinearModel, Timing};
use nalgebra::DMatrix;
use std::time::Instant;

/// All eigenpairs of `K φ = λ M φ`, ascending, M-orthonormal, sign normalised like
/// `spectral::eigen` (largest-magnitude entry positive, lowest index among ties), with
/// backward errors `‖Kφ − λMφ‖ / ((‖K‖_F + |λ| ‖M‖_F) ‖φ‖)`.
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
    let asym = (k - k.transpose()).abs().max();
    if asym > 1e-12 * k.abs().max().max(1e-300) {
        return Err(Error::InvalidParameter {
            name: "K",
            reason: format!("not symmetric ({asym:e})"),
        });
    }
    let Some(chol) = m.clone().cholesky() else {
        return Err(Error::InvalidParameter { name: "M", reason: "not positive definite".into() });
    };
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| Error::InvalidParameter { name: "M", reason: "singular".into() })?;
    let c = &linv * k * linv.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::new(c);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let values: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let mut phi = DMatrix::zeros(n, n);
    for (j, &i) in order.iter().enumerate() {
        let mut v = linv.transpose() * eig.eigenvectors.column(i);
        let mut best = 0;
        for r in 0..n {
            if v[r].abs() > v[best].abs() * (1.0 + 1e-12) {
                best = r;
            }
        }
        if v[best] < 0.0 {
            v = -v;
        }
        phi.set_column(j, &v);
    }
    let (kf, mf) = (k.norm(), m.norm());
    let res = (0..n)
        .map(|j| {
            let p = phi.column(j);
            (k * p - m * p * values[j]).norm() / ((kf + values[j].abs() * mf) * p.norm())
        })
        .collect();
    Ok((values, phi, res))
}

/// The [`LinearModel`] of a dense system at `base` with gradient `gradient`, all `n` modes;
/// eigenvalues with `|λ| ≤ kernel_tol · max_i |K_ii| / M_ii` count as kernel.
pub fn dense_linear_model(
    base: &[f64],
    gradient: Vec<f64>,
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    kernel_tol: f64,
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
        kernel_dim: values.iter().filter(|l| l.abs() <= kernel_tol * s).count(),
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

/// The linearised rod at `base`: `G = dV`, `K = d²V`, `M(x_b)` and all its modes.
pub fn rod_linear_model(
    rod: &crate::chain::Rod,
    base: &[f64],
    kernel_tol: f64,
) -> Result<LinearModel> {
    let start = Instant::now();
    rod.validate()?;
    let g = rod.gradient(base)?;
    let k = rod.hessian(base)?;
    let m = rod.mass_matrix(base)?;
    dense_linear_model(base, g, &k, &m, kernel_tol, start)
}
