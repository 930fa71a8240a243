//! The kernel of a linearised model — the rigid motions of a free body, the eigenvalues that are
//! zero up to rounding — decided from the computed spectrum by a **relative gap**, not by an
//! absolute threshold.
//!
//! Why not a threshold: the computed kernel eigenvalues of `K φ = λ M φ` are rounding noise of
//! size about `ε · λ_max`, and `λ_max` is set by the smallest elements (a membrane's stiffness
//! per unit mass grows like `1/area²`). On a mesh whose triangle areas span six orders of
//! magnitude the noise is far above any fixed fraction of a typical eigenvalue, and a threshold
//! `c · max_i K_ii/M_ii` that is safely above the noise swallows genuine low modes (a real
//! 9.8k-vertex scan: six values in `[−1.1e-3, 6.4e-3]`, then 735, and the threshold counted 12).
//! What separates the kernel is the *gap*: the first clearly non-zero eigenvalue is many orders
//! above the noise.
//!
//! **Rule** ([`kernel_dim`]). Given the lowest computed eigenvalues `λ_0 ≤ λ_1 ≤ …` (ascending)
//! and a spectral scale `s` (an upper estimate of `λ_max`, e.g. `max_i K_ii / M_ii`), order the
//! values by magnitude, `|λ|_(0) ≤ |λ|_(1) ≤ …` (at a rest state `K` is positive semi-definite
//! and this is the ascending order; away from an equilibrium — the Luxo lamp at its rest
//! angles under gravity — negative values can lie below the zero ones):
//!
//! 1. a *candidate* kernel of size `j` is the `j` values of smallest magnitude, all with
//!    `|λ| ≤ `[`KernelOptions::max_relative`]` · s` (a loose cap, six orders above the noise
//!    of a backward-stable solver, which only excludes values that cannot be rounding);
//! 2. its *gap* is `|λ|_(j) / max(|λ|_(j−1), ε s)` (the next value over the noise, which is
//!    never below rounding `ε s`, so an exact zero beside a `10⁻¹⁵` is no gap), so a kernel must be
//!    followed by at least one computed value — ask the eigensolver for more pairs than the
//!    kernel can have (a free 3-D body: 7 or more; [`crate::linear::decouple`] does so by
//!    itself when every value it computed is within the cap); the empty kernel has no gap;
//! 3. the kernel is the candidate with the largest gap, if that gap is at least
//!    [`KernelOptions::min_gap`]; otherwise there is no kernel.
//!
//! The kernel eigenvalues are then exactly those with `|λ| ≤ `[`KernelDecision::noise`] (the
//! first [`KernelDecision::dim`] when `K` is positive semi-definite). For a *complete* spectrum
//! (all eigenvalues, a dense solve) [`kernel_dim_complete`] also accepts the case where every
//! value is within the cap: the whole space is kernel (`K = 0`, e.g. a rod without bending and
//! gravity, or a stiffness scale of 0).
//!
//! [`confirm_by_inertia`] checks a decision independently: Sylvester's law of inertia counts the
//! eigenvalues in `(−τ, τ)` for a shift `τ` placed geometrically inside the gap (the negative
//! pivots of `LDLᵀ` factorisations of `K − τM` and `K + τM`), so a kernel value that the
//! eigensolver did not return is found too.

use crate::error::{Error, Result};
use eigen::Mass;
use mesh_core::sparse::SparseMatrix;

/// Options of [`kernel_dim`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelOptions {
    /// Smallest accepted gap ratio `λ_j / max_{i<j} |λ_i|` (default `100`: the rigid modes of
    /// the meshes in the tests are 10⁴–10¹² below the first elastic mode, while consecutive
    /// elastic eigenvalues differ by factors of a few).
    pub min_gap: f64,
    /// Cap on a kernel value relative to the spectral scale (default `10⁻⁶`: rounding noise of
    /// the dense and Lanczos paths is about `10⁻¹⁶ … 10⁻¹³ · s`).
    pub max_relative: f64,
}

impl Default for KernelOptions {
    fn default() -> Self {
        KernelOptions { min_gap: 100.0, max_relative: 1e-6 }
    }
}

/// The outcome of [`kernel_dim`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KernelDecision {
    /// Number of kernel eigenvalues: the `dim` given values of smallest magnitude (the first
    /// `dim` when `K` is positive semi-definite).
    pub dim: usize,
    /// The largest `|λ|` inside the kernel (0 when `dim = 0`); the kernel values are exactly
    /// those with `|λ| ≤ noise`.
    pub noise: f64,
    /// The magnitude `|λ|_(dim)` of the first value after the kernel (the smallest value when
    /// `dim = 0`; `None` when no value was given, or when a complete spectrum is all kernel).
    pub first_nonzero: Option<f64>,
    /// The gap ratio `|λ|_(dim) / noise` of the chosen split (`∞` for exact zeros, or for a
    /// complete spectrum that is all kernel; 0 when `dim = 0`). The split is chosen with the
    /// noise floored at `ε · scale`.
    pub gap: f64,
}

fn validate(values: &[f64], scale: f64) -> Result<()> {
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(Error::InvalidParameter {
            name: "kernel scale",
            reason: format!("must be finite and >= 0, got {scale}"),
        });
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite { what: "eigenvalues".into(), index: i });
    }
    if let Some(i) = (1..values.len()).find(|&i| values[i] < values[i - 1]) {
        return Err(Error::InvalidParameter {
            name: "eigenvalues",
            reason: format!("not ascending at index {i}"),
        });
    }
    Ok(())
}

/// Decide the kernel dimension from ascending eigenvalues `values` (the lowest computed ones,
/// possibly a part of the spectrum) and a spectral scale `scale ≥ 0` (module docs: the
/// candidates are the values of smallest magnitude below `max_relative · scale`, the kernel the
/// candidate with the largest gap ratio if it is at least `min_gap`). Errors on unsorted or
/// non-finite values and a negative or non-finite scale.
pub fn kernel_dim(values: &[f64], scale: f64, opts: &KernelOptions) -> Result<KernelDecision> {
    validate(values, scale)?;
    let cap = opts.max_relative * scale;
    let mut mags: Vec<f64> = values.iter().map(|v| v.abs()).collect();
    mags.sort_by(f64::total_cmp);
    let mut best =
        KernelDecision { dim: 0, noise: 0.0, first_nonzero: mags.first().copied(), gap: 0.0 };
    // Rounding noise is never below ε · s: an exact zero followed by a value at rounding level
    // (1e-15 beside a 0.0) is not a gap.
    let floor = f64::EPSILON * scale;
    let mut best_ratio = 0.0;
    for j in 1..mags.len() {
        // Ascending magnitudes: the noise of the first j is the j-th.
        let noise = mags[j - 1];
        if noise > cap {
            break;
        }
        let next = mags[j];
        let ratio = match (noise.max(floor) == 0.0, next > 0.0) {
            (true, true) => f64::INFINITY,
            (true, false) => 0.0,
            (false, _) => next / noise.max(floor),
        };
        if ratio >= opts.min_gap && ratio > best_ratio {
            best_ratio = ratio;
            let gap = if noise == 0.0 { f64::INFINITY } else { next / noise };
            best = KernelDecision { dim: j, noise, first_nonzero: Some(next), gap };
        }
    }
    Ok(best)
}

/// [`kernel_dim`] of a **complete** spectrum (every eigenvalue of the problem, e.g. a dense
/// solve): the same rule, and when every value lies within the cap `max_relative · scale`
/// (in particular `scale = 0`: a zero stiffness), all of them are kernel (`gap = ∞`, no
/// `first_nonzero`), which a partial spectrum could not tell from a cluster.
pub fn kernel_dim_complete(
    values: &[f64],
    scale: f64,
    opts: &KernelOptions,
) -> Result<KernelDecision> {
    let d = kernel_dim(values, scale, opts)?;
    let cap = opts.max_relative * scale;
    if !values.is_empty() && values.iter().all(|v| v.abs() <= cap) {
        let noise = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        return Ok(KernelDecision {
            dim: values.len(),
            noise,
            first_nonzero: None,
            gap: f64::INFINITY,
        });
    }
    Ok(d)
}

/// `max_i |K_ii| / M_ii`, the spectral scale of [`kernel_dim`] (an upper estimate of `λ_max`
/// within a factor of the largest vertex degree).
pub fn spectral_scale(k: &SparseMatrix, m: &Mass<'_>) -> f64 {
    let kd = eigen::diagonal_of(k);
    let md = match m {
        Mass::Diagonal(d) => d.to_vec(),
        Mass::Sparse(s) => eigen::diagonal_of(s),
    };
    kd.iter().zip(&md).map(|(a, b)| a.abs() / b).fold(0.0, f64::max)
}

/// The number of eigenvalues of `K φ = λ M φ` in `(−τ, τ)` with `τ = √(noise · |λ|_next)`
/// inside the gap of `decision` (Sylvester's law of inertia: [`eigen::count_below`] at `τ`
/// minus at `−τ`, so negative eigenvalues of an indefinite `K` are not counted); equal to
/// `decision.dim` when no kernel value was missed. For an exact-zero kernel `noise` is replaced
/// by `10⁻¹² |λ|_next`. `None` when there is no non-zero value after the kernel to place `τ`
/// below.
pub fn confirm_by_inertia(
    k: &SparseMatrix,
    m: &Mass<'_>,
    decision: &KernelDecision,
) -> Result<Option<usize>> {
    let Some(next) = decision.first_nonzero.filter(|v| *v > 0.0) else {
        return Ok(None);
    };
    let noise = decision.noise.max(1e-12 * next);
    let tau = (noise * next).sqrt();
    let below = eigen::count_below(k, m, tau)?;
    let negative = eigen::count_below(k, m, -tau)?;
    Ok(Some(below - negative.min(below)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_rule_on_synthetic_spectra() {
        let o = KernelOptions::default();
        // The scan of the issue: six noise values, then 735; the old threshold
        // 1e-9 · s with s = 1e12 would have counted everything below 1000.
        let v = [-1.1e-3, -2e-4, 1e-4, 3e-3, 5e-3, 6.4e-3, 735.0, 740.0, 900.0, 950.0, 999.0];
        let d = kernel_dim(&v, 1e12, &o).unwrap();
        assert_eq!(d.dim, 6);
        assert_eq!(d.first_nonzero, Some(735.0));
        // A clamped body: no kernel.
        let v = [10.0, 40.0, 90.0];
        assert_eq!(kernel_dim(&v, 1e4, &o).unwrap().dim, 0);
        // Exact zeros.
        let v = [0.0, 0.0, 2.0];
        let d = kernel_dim(&v, 10.0, &o).unwrap();
        assert_eq!((d.dim, d.gap), (2, f64::INFINITY));
        // Without a value after it a kernel cannot be told from a cluster: none.
        let v = [1e-14, 2e-14];
        assert_eq!(kernel_dim(&v, 1.0, &o).unwrap().dim, 0);
        // The largest gap wins over a smaller earlier one.
        let v = [1e-12, 1e-9, 1.0, 2.0];
        assert_eq!(kernel_dim(&v, 1e6, &o).unwrap().dim, 2);
        assert!(kernel_dim(&[2.0, 1.0], 1.0, &o).is_err());
        assert!(kernel_dim(&[1.0], -1.0, &o).is_err());
        assert!(kernel_dim(&[1.0], f64::INFINITY, &o).is_err());
        assert!(kernel_dim(&[f64::NAN], 1.0, &o).is_err());
        assert_eq!(kernel_dim(&[], 1.0, &o).unwrap().dim, 0);
        // An indefinite K (the Luxo lamp at its rest angles under gravity, measured): three
        // negative values below the two zero translations.
        let v = [-24.35, -11.33, -4.24, 0.0, 1e-15, 40.6];
        let d = kernel_dim(&v, 1e3, &o).unwrap();
        assert_eq!((d.dim, d.noise, d.first_nonzero), (2, 1e-15, Some(4.24)));
        // A partial spectrum entirely within the cap is undecided; a complete one is all kernel.
        assert_eq!(kernel_dim(&[0.0, 0.0], 0.0, &o).unwrap().dim, 0);
        let d = kernel_dim_complete(&[0.0, 0.0], 0.0, &o).unwrap();
        assert_eq!((d.dim, d.gap, d.first_nonzero), (2, f64::INFINITY, None));
        let d = kernel_dim_complete(&[1e-15, 2.0, 3.0], 10.0, &o).unwrap();
        assert_eq!((d.dim, d.first_nonzero), (1, Some(2.0)));
    }
}
