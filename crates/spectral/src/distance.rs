//! The feature distance (thesis eq. 3.19):
//! `δ_[t1,t2](p, q) = ( ∫_{t1}^{t2} ((SF_t(p) − SF_t(q)) / Σ_k e^{−λ_k t})² d log t )^{1/2}`,
//! and the "similar points" of a picked vertex (thesis §3.7).
//!
//! Quadrature: the midpoint rule on `n` cells of equal width `Δ = ln(t2/t1)/n` in log t, i.e.
//! samples `t_s = t1 e^{(s + ½)Δ}` with equal weights Δ, as the thesis describes (equidistant
//! samples on the logarithmic scale, equal weights). δ is a pseudo-metric: symmetric,
//! non-negative, satisfying the triangle inequality (it is a weighted ℓ² distance of signature
//! vectors).

use crate::error::{Error, Result};
use crate::signature::diffusion_signature;
use faer::MatRef;

/// Midpoint samples and the common weight of the log-uniform quadrature on `[t1, t2]`.
pub fn log_quadrature(t1: f64, t2: f64, n: usize) -> Result<(Vec<f64>, f64)> {
    if !(t1 > 0.0 && t2 > t1 && t2.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "t1, t2",
            reason: format!("need 0 < t1 < t2 < ∞, got [{t1}, {t2}]"),
        });
    }
    if n == 0 {
        return Err(Error::InvalidParameter {
            name: "samples",
            reason: "need at least one sample".into(),
        });
    }
    let d = (t2 / t1).ln() / n as f64;
    Ok(((0..n).map(|s| t1 * ((s as f64 + 0.5) * d).exp()).collect(), d))
}

/// `δ(from, q)` for every vertex q, from eigenpairs (`vectors` is `n × r`).
pub fn feature_distance(
    values: &[f64],
    vectors: MatRef<'_, f64>,
    from: usize,
    t1: f64,
    t2: f64,
    samples: usize,
) -> Result<Vec<f64>> {
    let n = vectors.nrows();
    if from >= n {
        return Err(Error::InvalidParameter {
            name: "from",
            reason: format!("vertex {from} does not exist (the mesh has {n} vertices)"),
        });
    }
    let (times, w) = log_quadrature(t1, t2, samples)?;
    let sig = diffusion_signature(values, vectors, &times, true)?;
    let mut d2 = vec![0.0; n];
    for s in &sig {
        let p = s[from];
        for (q, dq) in d2.iter_mut().enumerate() {
            let x = s[q] - p;
            *dq += w * x * x;
        }
    }
    Ok(d2.into_iter().map(f64::sqrt).collect())
}

/// The vertices whose distance is at most `threshold`, in increasing index order (the picked
/// vertex itself included, at distance 0).
pub fn similar_points(distances: &[f64], threshold: f64) -> Vec<usize> {
    distances.iter().enumerate().filter(|&(_, &d)| d <= threshold).map(|(i, _)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    #[test]
    fn distance_is_a_pseudometric_on_random_modes() {
        let n = 7;
        let vals = [0.0, 1.0, 2.5, 4.0];
        let v = Mat::<f64>::from_fn(n, 4, |i, j| ((i * 7 + j * 3) as f64).sin());
        let all: Vec<Vec<f64>> = (0..n)
            .map(|p| feature_distance(&vals, v.as_ref(), p, 0.1, 10.0, 32).unwrap())
            .collect();
        for p in 0..n {
            assert_eq!(all[p][p], 0.0);
            for q in 0..n {
                assert!((all[p][q] - all[q][p]).abs() < 1e-14);
                for r in 0..n {
                    assert!(all[p][r] <= all[p][q] + all[q][r] + 1e-14);
                }
            }
        }
        assert_eq!(similar_points(&all[0], 0.0), vec![0]);
    }
}
