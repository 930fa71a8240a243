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

/// The default parameters of the feature distance for a computed spectrum (what `modal
/// distance` uses when no option is given), chosen on CAD parts with sharp edges (boxes and
/// brackets without fillets meshed by gmsh, their B-rep edges as ground truth; `cargo xtask
/// bench distance --peer`, figures in docs/spectral.md):
///
/// - `t1 = T1 / 10` and `t2 = max(T2 / 100, 2 t1)`, with `[T1, T2]` the signature's range
///   ([`crate::signature::default_time_range`]: `T1 = 4 ln 10 / λ_max`, `T2 = 4 ln 10 /
///   λ_min⁺`). Sharp features are local: at times this short the signature of a crease vertex
///   is dominated by the normal jump across it, not by where on the part it lies. Both ends
///   scale like 1/λ, so like the area (length²): the defaults do not change when a mesh is
///   scaled, and `t1` shrinks as more modes are computed (λ_max grows with k).
/// - Similar points: within [`DEFAULT_THRESHOLD_FRACTION`] of the largest distance from the
///   picked vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceDefaults {
    /// Lower end of the time range.
    pub t1: f64,
    /// `T2 / 100`, the upper end before the floor `2 t1` ([`DistanceDefaults::t2`]).
    pub t2_base: f64,
    /// Similar points lie within this fraction of the largest distance from the picked vertex.
    pub threshold_fraction: f64,
}

/// The default similar-point threshold, as a fraction of the largest distance (see
/// [`DistanceDefaults`]). With the default times and k = 100, fractions 0.1–0.25 all gave
/// recall ≥ 0.83 and no crease vertex similar to a face vertex on the four benchmark parts; 0.15
/// keeps the precision at its best (0.89–1.00) and the recall ≥ 0.98. The earlier default 0.05
/// with the full signature range gave precision 0.57–0.79.
pub const DEFAULT_THRESHOLD_FRACTION: f64 = 0.15;

/// The default number of modes for a mesh of `n_vertices`: `⌈n/50⌉`, at least 100 and at most
/// 200. The shortest default time is about `1/λ_k` and the heat spreads over `√t` in that time;
/// with `λ_k ≈ 4πk/area` (Weyl) and `area/n` per vertex, `k ∝ n` keeps that spread at a few
/// rings of the mesh, which is what sharp features need: on the benchmark parts (5–10k vertices)
/// 100 modes gave precision 0.89–0.90 on the brackets, `⌈n/50⌉` 0.99–1.00 (docs/spectral.md).
/// The cap keeps large meshes affordable; there features are resolved to about
/// `√(area/(4π·200))`, the spread at `1/λ_200`.
pub fn default_modes(n_vertices: usize) -> usize {
    n_vertices.div_ceil(MODES_DIVISOR).clamp(MIN_DEFAULT_MODES, MAX_DEFAULT_MODES)
}

/// Vertices per default mode ([`default_modes`]).
pub const MODES_DIVISOR: usize = 50;
/// Fewest default modes ([`default_modes`]).
pub const MIN_DEFAULT_MODES: usize = 100;
/// Most default modes ([`default_modes`]).
pub const MAX_DEFAULT_MODES: usize = 200;

impl DistanceDefaults {
    /// The defaults for the eigenvalues `values` (ascending, at least one positive).
    pub fn for_values(values: &[f64]) -> Result<DistanceDefaults> {
        let (t1, t2) = crate::signature::default_time_range(values)?;
        let t1 = 0.1 * t1;
        let t2_base = 0.01 * t2;
        Ok(DistanceDefaults { t1, t2_base, threshold_fraction: DEFAULT_THRESHOLD_FRACTION })
    }

    /// Upper end of the default time range: [`DistanceDefaults::t2_for`] of `t1`.
    pub fn t2(&self) -> f64 {
        self.t2_for(self.t1)
    }

    /// The default upper end for a lower end `t1` (the default one or a user's):
    /// `max(T2 / 100, 2 t1)`.
    pub fn t2_for(&self, t1: f64) -> f64 {
        self.t2_base.max(2.0 * t1)
    }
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
    fn defaults_follow_the_signature_range() {
        // T1 = 4 ln 10 / 400, T2 = 4 ln 10 / 1 (the zero mode skipped).
        let c = 4.0 * std::f64::consts::LN_10;
        let d = DistanceDefaults::for_values(&[0.0, 1.0, 50.0, 400.0]).unwrap();
        // Equal up to the rounding of the products (a few ulps).
        assert!((d.t1 - 0.1 * c / 400.0).abs() < 1e-15 * d.t1);
        assert!((d.t2() - 0.01 * c).abs() < 1e-15 * d.t2());
        assert_eq!(d.threshold_fraction, DEFAULT_THRESHOLD_FRACTION);
        // A narrow spectrum: t2 is kept at twice t1.
        let d = DistanceDefaults::for_values(&[1.0, 2.0]).unwrap();
        assert_eq!(d.t2(), 2.0 * d.t1);
        // A user's t1 moves the default t2 with it.
        assert_eq!(d.t2_for(3.0 * d.t1), 6.0 * d.t1);
        assert!(DistanceDefaults::for_values(&[0.0]).is_err());
    }

    #[test]
    fn default_modes_grow_with_the_mesh_between_the_bounds() {
        assert_eq!(default_modes(10), MIN_DEFAULT_MODES);
        assert_eq!(default_modes(6995), 140);
        assert_eq!(default_modes(8324), 167);
        assert_eq!(default_modes(1_000_000), MAX_DEFAULT_MODES);
    }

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
