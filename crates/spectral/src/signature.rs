//! Diffusion signatures from eigenpairs (thesis §3.6, after Sun et al. 2009):
//! `sig_t(p) = Σ_j e^{−λ_j t} φ_j(p)²` with M-orthonormal φ_j.
//!
//! With the Laplacian's modes this is the heat kernel signature HKS; with the modes of the
//! modified Dirichlet energy A it is the feature signature SF_t (eq. 3.18); any member E(t) of
//! the extended family works the same way. The *scaled* variant divides by the heat trace
//! `Σ_j e^{−λ_j t}`, the normalisation used inside the feature distance (eq. 3.19).

use crate::error::{Error, Result};
use faer::MatRef;

/// `n` times log-uniformly spaced in `[t1, t2]`, endpoints included (`n = 1` gives `t1`).
pub fn log_times(t1: f64, t2: f64, n: usize) -> Result<Vec<f64>> {
    if !(t1 > 0.0 && t2 >= t1 && t2.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "times",
            reason: format!("need 0 < t1 <= t2 < ∞, got [{t1}, {t2}]"),
        });
    }
    if n == 0 {
        return Err(Error::InvalidParameter {
            name: "times",
            reason: "need at least one time sample".into(),
        });
    }
    if n == 1 {
        return Ok(vec![t1]);
    }
    let (a, b) = (t1.ln(), t2.ln());
    Ok((0..n).map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp()).collect())
}

/// Default time range after Sun et al. (2009): `t1 = 4 ln 10 / λ_max`, `t2 = 4 ln 10 / λ_min⁺`,
/// where λ_max is the largest computed eigenvalue and λ_min⁺ the smallest one above
/// `10⁻⁸ λ_max` (zero modes of free problems are skipped). At t1 the slowest-decaying computed
/// mode beyond the first has weight e^{−4 ln 10} = 10⁻⁴ relative to t = 0; at t2 every non-zero
/// mode has decayed to at most 10⁻⁴.
pub fn default_time_range(values: &[f64]) -> Result<(f64, f64)> {
    let lmax = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lmin = values.iter().copied().filter(|&l| l > 1e-8 * lmax).fold(f64::INFINITY, f64::min);
    if !(lmax > 0.0 && lmin.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "eigenvalues",
            reason: "need at least one positive eigenvalue".into(),
        });
    }
    let c = 4.0 * std::f64::consts::LN_10;
    Ok((c / lmax, c / lmin))
}

/// The signature at each time: `out[s][p] = Σ_j e^{−λ_j t_s} φ_j(p)²`, divided by
/// `Σ_j e^{−λ_j t_s}` when `scaled`. `vectors` is `n × r` with one mode per column.
pub fn diffusion_signature(
    values: &[f64],
    vectors: MatRef<'_, f64>,
    times: &[f64],
    scaled: bool,
) -> Result<Vec<Vec<f64>>> {
    if vectors.ncols() != values.len() {
        return Err(Error::Shape {
            what: "eigenvector columns",
            expected: values.len(),
            got: vectors.ncols(),
        });
    }
    let n = vectors.nrows();
    let mut out = Vec::with_capacity(times.len());
    for &t in times {
        if !(t > 0.0 && t.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "times",
                reason: format!("time {t} is not positive"),
            });
        }
        let w: Vec<f64> = values.iter().map(|&l| (-l * t).exp()).collect();
        let trace: f64 = w.iter().sum();
        let mut s = vec![0.0; n];
        for (j, &wj) in w.iter().enumerate() {
            let col = vectors.col(j);
            for (p, sp) in s.iter_mut().enumerate() {
                let x = col[p];
                *sp += wj * x * x;
            }
        }
        if scaled {
            s.iter_mut().for_each(|x| *x /= trace);
        }
        out.push(s);
    }
    Ok(out)
}

/// Heat kernel signature `HKS_t(p)` from Laplacian eigenpairs (alias of
/// [`diffusion_signature`], named for the concept).
pub fn heat_kernel_signature(
    values: &[f64],
    vectors: MatRef<'_, f64>,
    times: &[f64],
    scaled: bool,
) -> Result<Vec<Vec<f64>>> {
    diffusion_signature(values, vectors, times, scaled)
}

/// Feature signature `SF_t(p)` (eq. 3.18) from eigenpairs of the modified Dirichlet energy A
/// (alias of [`diffusion_signature`], named for the concept).
pub fn feature_signature(
    values: &[f64],
    vectors: MatRef<'_, f64>,
    times: &[f64],
    scaled: bool,
) -> Result<Vec<Vec<f64>>> {
    diffusion_signature(values, vectors, times, scaled)
}
