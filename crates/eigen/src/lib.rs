//! # eigen
//!
//! The sparse symmetric(-definite) generalized eigensolver of the `modal` workspace: the lowest
//! `k` pairs of `K φ = λ M φ` for sparse symmetric `K` and SPD `M` (diagonal or sparse), with
//! their residuals, iteration counts and a completeness certificate. It knows nothing of meshes:
//! a user with their own stiffness and mass matrices takes this crate alone, as they would
//! scipy's `eigsh(K, k, M, sigma=…)`.
//!
//! ```
//! use eigen::{EigenOptions, Mass, lowest_eigenpairs, sparse::from_triplets};
//! use faer::sparse::Triplet;
//! // The 1-D Dirichlet Laplacian on n points, h = 1/(n+1): λ_j = (4/h²) sin²(jπh/2).
//! let n = 2000;
//! let h = 1.0 / (n + 1) as f64;
//! let mut t = Vec::new();
//! for i in 0..n {
//!     t.push(Triplet::new(i, i, 2.0 / (h * h)));
//!     if i + 1 < n {
//!         t.push(Triplet::new(i, i + 1, -1.0 / (h * h)));
//!         t.push(Triplet::new(i + 1, i, -1.0 / (h * h)));
//!     }
//! }
//! let k = from_triplets(n, n, &t)?;
//! let m = vec![1.0; n];
//! let info = lowest_eigenpairs(&k, Mass::Diagonal(&m), 6, &EigenOptions::default())?;
//! for (j, &lambda) in info.values.iter().enumerate() {
//!     let s = ((j + 1) as f64 * std::f64::consts::PI * h / 2.0).sin();
//!     assert!((lambda - 4.0 * s * s / (h * h)).abs() < 1e-8 * lambda);
//! }
//! assert!(info.residuals.iter().all(|&r| r < 1e-10));
//! # Ok::<(), eigen::Error>(())
//! ```
//!
//! The modules, laid out as faer's sparse module is:
//! - [`ordering`]: fill-reducing orderings (AMD with supervariable compression, nested
//!   dissection) and the symbolic analysis;
//! - factorisation (`factor`, `split_cholesky`): sparse Cholesky and LDLᵀ of `K − σM`, the
//!   split (two-thread) Cholesky across a nested-dissection separator, inertia counts
//!   ([`count_below`], [`Factor`], [`Analysis`]);
//! - solve (`supernodal_solve`): multi-right-hand-side triangular solves with the supernodes;
//! - Lanczos (`lanczos`, `deferred`, `gram_schmidt`, `tall_skinny`): shift-and-invert block
//!   thick-restart Lanczos with full M-orthogonalisation by blocked Gram–Schmidt;
//! - slicing (`slicing`): spectrum slicing for many pairs;
//! - certificate (`certificate`): the Sylvester-inertia completeness check;
//! - dense (`dense`): the full dense spectrum ([`full_spectrum`]) for small problems;
//! - [`Mass`]: diagonal or sparse mass matrices; [`sparse`]: the CSC type and its helpers;
//!   [`Progress`]: the progress callback the whole workspace shares; [`rng`]: the seeded
//!   generator of start blocks; [`simd_level`]: the SIMD level of the kernels and its cap
//!   ([`SIMD_VARIABLE`]).
//!
//! Method (see [`lowest_eigenpairs`]):
//! 1. **Shift.** σ below the whole spectrum, found by attempting a sparse Cholesky of `K − σM`
//!    (success ⇔ `K − σM` SPD ⇔ σ < λ_min): first `σ = −10⁻⁴·s` with `s = tr K / tr M` (a mean
//!    eigenvalue), moving down geometrically on failure and then bisecting toward λ_min. This
//!    copes with a kernel (closed surfaces, free bodies: λ_min = 0) and with indefinite `K`.
//! 2. **Block thick-restart Lanczos** on `(K − σM)⁻¹M` ([`lanczos`](self) module docs), BLAS-3
//!    full reorthogonalisation in the M-inner product, multi-right-hand-side solves.
//! 3. **Whole clusters.** The returned set is extended to the end of the cluster containing
//!    λ_k (relative gap [`EigenOptions::cluster_tol`]); if that runs past what was computed,
//!    [`EigenInfo::cluster_cut`] says so.
//! 4. **Certificate.** With [`EigenOptions::certify`], a sparse LDLᵀ of `K − τM` at τ inside the
//!    gap after the returned set counts the eigenvalues below τ (Sylvester's law of inertia); a
//!    mismatch means a missed pair, answered by one more run, then by [`Error::Incomplete`].
//!    With two or more faer threads the count starts on a second thread as soon as the Ritz
//!    values around the gap have settled, overlapping the last Lanczos steps (`certificate`
//!    module); the pairs past the returned set (the guard) need only a loose tolerance.
//! 5. **Output.** Ascending λ, M-orthonormal vectors with a deterministic sign (the entry of
//!    largest magnitude is positive; among entries within a relative 10⁻¹² of it, the lowest
//!    index decides), per-pair normwise backward errors
//!    `‖Kφ − λMφ‖ / ((‖K‖_F + |λ| ‖M‖_F) ‖φ‖)`.
//!
//! Below [`DENSE_MAX`] unknowns (or on request) the dense path computes the full spectrum.

mod certificate;
mod deferred;
mod dense;
pub mod error;
mod factor;
mod gram_schmidt;
mod lanczos;
mod mass;
pub mod ordering;
pub mod progress;
pub mod rng;
mod simd;
mod slicing;
pub mod sparse;
mod split_cholesky;
mod supernodal_solve;
mod tall_skinny;

pub use dense::full_spectrum;
pub use error::{Error, Result};
pub use factor::{
    Analysis, FACTOR_CHECK, Factor, count_below, count_below_analysed, count_below_on, shifted,
};
pub use mass::{Mass, diagonal_of, sparse_apply};
pub use progress::{NoProgress, Progress};
pub use simd::{SIMD_VARIABLE, SimdLevel, simd_level};

/// Run two independent halves of a block operation: `second` on a scoped thread beside `first`
/// when `threads`, otherwise `first` then `second`. Each half does the same arithmetic either
/// way, so the results do not depend on the thread count.
fn side_by_side(threads: bool, first: impl FnOnce() + Send, second: impl FnOnce() + Send) {
    side_by_side_with(threads, first, second);
}

/// [`side_by_side`] for two halves that return values. A panic in `second` propagates when
/// the scope joins it, as it would have on this thread.
fn side_by_side_with<A: Send, B: Send>(
    threads: bool,
    first: impl FnOnce() -> A + Send,
    second: impl FnOnce() -> B + Send,
) -> (A, B) {
    if threads {
        std::thread::scope(|s| {
            let h = s.spawn(second);
            let a = first();
            match h.join() {
                Ok(b) => (a, b),
                Err(e) => std::panic::resume_unwind(e),
            }
        })
    } else {
        let a = first();
        (a, second())
    }
}

use crate::sparse::{SparseMatrix, symmetry_error};
use faer::{Mat, Par};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Problems with at most this many unknowns use the dense path by default (`O(n³)` time,
/// `O(n²)` memory; measurements: docs/spectral.md).
pub const DENSE_MAX: usize = 1500;

/// Which algorithm to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Dense below [`DENSE_MAX`], block Lanczos above.
    #[default]
    Auto,
    /// Full dense spectrum.
    Dense,
    /// Shift-and-invert block thick-restart Lanczos.
    Lanczos,
}

/// How the shift σ is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Shift {
    /// Automatic, below the spectrum (module docs, step 1).
    #[default]
    Auto,
    /// A given σ, which must lie below the spectrum (`K − σM` SPD), else [`Error::NoShift`].
    Below(f64),
    /// The first of `σ₀, 2σ₀, 4σ₀, …` (σ₀ < 0, at most [`DOUBLINGS`] tries) below the spectrum,
    /// each tried by a Cholesky attempt on one symbolic analysis; the successful factor is the
    /// one Lanczos uses. For a caller who knows the scale of the lowest eigenvalues (the
    /// stability index: `σ₀ = −4π/area`), where [`Shift::Auto`]'s search, made for
    /// Laplacians, would start far above and bisect.
    Doubling(f64),
}

/// Most tries of [`Shift::Doubling`]: σ₀ down to 2⁷⁹ σ₀, some 24 decades below a start on the
/// scale of the wanted eigenvalues.
pub const DOUBLINGS: usize = 80;

/// Solver options. `Default` gives what a user should want: backward errors near 1e-14 and a
/// certified, complete set.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct EigenOptions {
    /// Convergence tolerance on the Ritz residual relative to θ = 1/(λ − σ). Default 3·10⁻¹³,
    /// which keeps the relative residuals `‖Kφ − λMφ‖/‖Kφ‖` at or below scipy/ARPACK's at its
    /// default tolerance (measurements: docs/spectral.md).
    pub tol: f64,
    /// Block size (default 8, the size that minimised the total time; measurements:
    /// docs/spectral.md). Multiplicities up to the block size are found directly.
    pub block: Option<usize>,
    /// Largest Ritz space (default `max(⌈9k′/4⌉, k′ + 10b)`, k′ = k plus a guard).
    pub max_dim: Option<usize>,
    /// Restarts before [`Error::NotConverged`].
    pub max_restarts: usize,
    /// The shift.
    pub shift: Shift,
    /// Certify completeness with an LDLᵀ inertia count.
    pub certify: bool,
    /// Algorithm.
    pub method: Method,
    /// Seed of the random start block.
    pub seed: u64,
    /// Two eigenvalues closer than `cluster_tol · max(|λ|, 10⁻¹⁰ s)` belong to one cluster.
    pub cluster_tol: f64,
    /// A remembered symbolic analysis for a caller that solves many problems of one sparsity
    /// pattern (Algorithm 2's per-pose modes: one mesh, several poses): the fill-reducing
    /// ordering and symbolic factorisation of `K − σM` are computed once per pattern and
    /// reused (the same analysis as without the cache, so the same bits). Default `None`.
    pub analysis_cache: Option<Arc<AnalysisCache>>,
    /// Pairs per slice for spectrum slicing ([`slicing`](self) docs); requests above
    /// `3/2 · slice` pairs are sliced. 0 disables slicing. Default 200: for fewer pairs one run
    /// is faster than slices, which over-compute at their edges and need refined LDLᵀ solves
    /// (measurements: docs/spectral.md).
    pub slice: usize,
}

impl Default for EigenOptions {
    fn default() -> Self {
        EigenOptions {
            tol: 3e-13,
            block: None,
            max_dim: None,
            max_restarts: 300,
            shift: Shift::Auto,
            certify: true,
            method: Method::Auto,
            seed: 0x5eed,
            cluster_tol: 1e-8,
            slice: 200,
            analysis_cache: None,
        }
    }
}

/// Builders: the options struct is `#[non_exhaustive]`, so code outside this crate starts from
/// `EigenOptions::default()` and sets what it needs, e.g.
/// `EigenOptions::default().with_method(Method::Lanczos).with_tol(1e-12)`.
impl EigenOptions {
    /// With the convergence tolerance [`EigenOptions::tol`] set.
    pub fn with_tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }
    /// With an [`AnalysisCache`] shared by the solves that get these options.
    pub fn with_analysis_cache(mut self, cache: Arc<AnalysisCache>) -> Self {
        self.analysis_cache = Some(cache);
        self
    }

    /// With the block size [`EigenOptions::block`] set.
    pub fn with_block(mut self, block: usize) -> Self {
        self.block = Some(block);
        self
    }
    /// With the largest Ritz space [`EigenOptions::max_dim`] set.
    pub fn with_max_dim(mut self, max_dim: usize) -> Self {
        self.max_dim = Some(max_dim);
        self
    }
    /// With the restart limit [`EigenOptions::max_restarts`] set.
    pub fn with_max_restarts(mut self, max_restarts: usize) -> Self {
        self.max_restarts = max_restarts;
        self
    }
    /// With the shift [`EigenOptions::shift`] set.
    pub fn with_shift(mut self, shift: Shift) -> Self {
        self.shift = shift;
        self
    }
    /// With whether to certify completeness [`EigenOptions::certify`] set.
    pub fn with_certify(mut self, certify: bool) -> Self {
        self.certify = certify;
        self
    }
    /// With the algorithm [`EigenOptions::method`] set.
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }
    /// With the start block's seed [`EigenOptions::seed`] set.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// With the cluster tolerance [`EigenOptions::cluster_tol`] set.
    pub fn with_cluster_tol(mut self, cluster_tol: f64) -> Self {
        self.cluster_tol = cluster_tol;
        self
    }
    /// With the pairs per slice [`EigenOptions::slice`] set.
    pub fn with_slice(mut self, slice: usize) -> Self {
        self.slice = slice;
        self
    }
}

/// Where the time went (seconds) and how much work was done.
#[derive(Debug, Clone, Default, serde::Serialize)]
#[non_exhaustive]
pub struct SolverStats {
    /// Cholesky factorisations of `K − σM` attempted (shift search included).
    pub factorizations: usize,
    /// Time in those factorisations.
    pub factor_seconds: f64,
    /// Right-hand sides solved.
    pub solves: usize,
    /// Time in the solves (including the products with M that precede them).
    pub solve_seconds: f64,
    /// Time in the block Gram–Schmidt.
    pub ortho_seconds: f64,
    /// Time in the dense Rayleigh–Ritz problems.
    pub rayleigh_ritz_seconds: f64,
    /// Time forming restarted bases.
    pub restart_seconds: f64,
    /// Time in the inertia certificate.
    pub certify_seconds: f64,
    /// Wall time of the whole call.
    pub total_seconds: f64,
    /// Time spent waiting for a concurrent certificate after Lanczos had finished (the part of
    /// [`SolverStats::certify_seconds`] that was not overlapped).
    pub certify_wait_seconds: f64,
    /// True when the certificate's LDLᵀ ran on a second thread while Lanczos converged
    /// (speculative τ; see the `certificate` module).
    pub certify_concurrent: bool,
    /// The certificate: (τ, number of eigenvalues below τ by inertia), when computed. A
    /// diagnostic: with two or more threads τ is the speculative one (placed while Lanczos still
    /// ran), with one thread the final midpoint, so τ and the count may differ between thread
    /// counts while the values and vectors do not.
    pub inertia: Option<(f64, usize)>,
    /// Block size used (0 on the dense path).
    pub block: usize,
    /// Ritz-space size used (n on the dense path).
    pub max_dim: usize,
}

impl SolverStats {
    /// Accumulate the costs of one Lanczos run.
    fn add(&mut self, c: &lanczos::Costs) {
        self.solves += c.solves;
        self.solve_seconds += c.solve_seconds;
        self.ortho_seconds += c.ortho_seconds;
        self.rayleigh_ritz_seconds += c.rayleigh_ritz_seconds;
        self.restart_seconds += c.restart_seconds;
    }
}

/// The result of [`lowest_eigenpairs`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct EigenInfo {
    /// Eigenvalues, ascending.
    pub values: Vec<f64>,
    /// Eigenvectors as columns, M-orthonormal, sign-normalised. On the Lanczos path they are
    /// formed in the Lanczos basis's own memory, so the matrix keeps that allocation (about
    /// `n × max_dim` values; copy the columns out to hold only `n × k`).
    pub vectors: Mat<f64>,
    /// Normwise backward error of each pair.
    pub residuals: Vec<f64>,
    /// Thick restarts performed (0 on the dense path).
    pub iterations: usize,
    /// The shift σ used (`NaN` on the dense path).
    pub shift: f64,
    /// The algorithm that ran.
    pub method: Method,
    /// True when the last returned cluster may be incomplete (it reached the computed edge).
    pub cluster_cut: bool,
    /// `max |ΦᵀMΦ − I|`, taken over the upper triangle (`ΦᵀMΦ` is symmetric up to rounding).
    pub orthogonality_error: f64,
    /// Costs.
    pub stats: SolverStats,
}

/// The lowest `k` eigenpairs of `K φ = λ M φ` (whole clusters: possibly more than `k`).
pub fn lowest_eigenpairs(
    k_mat: &SparseMatrix,
    m: Mass<'_>,
    k: usize,
    opts: &EigenOptions,
) -> Result<EigenInfo> {
    lowest_eigenpairs_with_progress(k_mat, m, k, opts, &NoProgress)
}

/// [`lowest_eigenpairs`], reporting the number of converged pairs after every restart as stage
/// `"eigenpairs"`.
pub fn lowest_eigenpairs_with_progress(
    k_mat: &SparseMatrix,
    m: Mass<'_>,
    k: usize,
    opts: &EigenOptions,
    progress: &dyn Progress,
) -> Result<EigenInfo> {
    let start = Instant::now();
    let n = k_mat.nrows();
    if k_mat.ncols() != n {
        return Err(Error::Shape { what: "stiffness columns", expected: n, got: k_mat.ncols() });
    }
    if m.n() != n {
        return Err(Error::Shape { what: "mass matrix size", expected: n, got: m.n() });
    }
    if k == 0 {
        return Err(Error::InvalidParameter { name: "k", reason: "must be at least 1".into() });
    }
    // The dense path returns the whole spectrum (k = n); Lanczos needs k < n.
    let dense = match opts.method {
        Method::Dense => true,
        Method::Lanczos => false,
        Method::Auto => n <= DENSE_MAX || 3 * k >= n,
    };
    if k > n || (k == n && !dense) {
        return Err(Error::TooManyPairs { k, n });
    }
    m.check()?;
    let kscale = k_mat.val().iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    let asym = symmetry_error(k_mat);
    if asym > 1e-12 * kscale {
        return Err(Error::InvalidParameter {
            name: "K",
            reason: format!("not symmetric (max |k_ij − k_ji| = {asym:e})"),
        });
    }
    let scale = spectral_scale(k_mat, &m);
    let sliced = opts.slice > 0 && 2 * k > 3 * opts.slice;
    let mut info = if dense {
        solve_dense(k_mat, &m, k, opts, scale)?
    } else if sliced {
        let s = slicing::solve_sliced(k_mat, &m, k, opts, scale, progress)?;
        let (r, _) = whole_clusters(&s.values, k, opts.cluster_tol, scale);
        let cut = r == s.values.len() && s.last_gap <= opts.cluster_tol;
        EigenInfo {
            values: s.values[..r].to_vec(),
            vectors: slicing::to_mat(&s.vectors[..r], n),
            residuals: Vec::new(),
            iterations: s.restarts,
            shift: s.sigma0,
            method: Method::Lanczos,
            cluster_cut: cut,
            orthogonality_error: 0.0,
            stats: s.stats,
        }
    } else {
        solve_lanczos(k_mat, &m, k, opts, scale, progress)?
    };
    finish(k_mat, &m, &mut info);
    info.stats.total_seconds = start.elapsed().as_secs_f64();
    Ok(info)
}

/// `|tr K| / tr M`, a mean eigenvalue, or the largest `|K_ii| / M_ii` when the trace vanishes.
fn spectral_scale(k: &SparseMatrix, m: &Mass<'_>) -> f64 {
    let kd = diagonal_of(k);
    let md: Vec<f64> = match m {
        Mass::Diagonal(d) => d.to_vec(),
        Mass::Sparse(s) => diagonal_of(s),
    };
    let tk: f64 = kd.iter().sum();
    let tm: f64 = md.iter().sum();
    let s = tk.abs() / tm;
    if s > 0.0 && s.is_finite() {
        s
    } else {
        kd.iter().zip(&md).map(|(a, b)| a.abs() / b).fold(1.0, f64::max)
    }
}

fn same_cluster(a: f64, b: f64, tol: f64, scale: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-10 * scale)
}

/// How many of the ascending `values` to return: `k` extended to the end of its cluster, and
/// whether the extension reached the end of what was computed.
fn whole_clusters(values: &[f64], k: usize, tol: f64, scale: f64) -> (usize, bool) {
    let mut r = k;
    while r < values.len() && same_cluster(values[r], values[r - 1], tol, scale) {
        r += 1;
    }
    (r, r == values.len() && r < usize::MAX)
}

fn solve_dense(
    k_mat: &SparseMatrix,
    m: &Mass<'_>,
    k: usize,
    opts: &EigenOptions,
    scale: f64,
) -> Result<EigenInfo> {
    let (vals, vecs) = dense::full_spectrum(k_mat, m)?;
    let (r, _) = whole_clusters(&vals, k, opts.cluster_tol, scale);
    let n = vals.len();
    Ok(EigenInfo {
        values: vals[..r].to_vec(),
        vectors: vecs.as_ref().subcols(0, r).to_owned(),
        residuals: Vec::new(),
        iterations: 0,
        shift: f64::NAN,
        method: Method::Dense,
        cluster_cut: false,
        orthogonality_error: 0.0,
        stats: SolverStats { max_dim: n, ..Default::default() },
    })
}

fn solve_lanczos(
    k_mat: &SparseMatrix,
    m: &Mass<'_>,
    k: usize,
    opts: &EigenOptions,
    scale: f64,
    progress: &dyn Progress,
) -> Result<EigenInfo> {
    let n = k_mat.nrows();
    let par = faer::get_global_parallelism();
    let mut stats = SolverStats::default();
    let (sigma, llt) =
        find_shift(k_mat, m, opts.shift, scale, opts.analysis_cache.as_deref(), &mut stats)?;

    let b = opts.block.unwrap_or(8).clamp(1, (n / 4).max(1));
    let mut guard = (k / 20).max(4).max(b / 2);
    let mut seed = opts.seed;
    for attempt in 0..3 {
        let wanted = (k + guard).min(n / 2);
        let mut m_max = opts.max_dim.unwrap_or(default_max_dim(wanted, b));
        m_max = m_max.div_ceil(b) * b;
        m_max = m_max.min(n - b).max(wanted + b);
        if m_max + b > n || wanted <= k {
            return Err(Error::InvalidParameter {
                name: "k",
                reason: format!(
                    "k = {k} is too large for the Lanczos path at n = {n}; use the dense method"
                ),
            });
        }
        let params = lanczos::LanczosParams {
            wanted,
            block: b,
            m_max,
            tol: opts.tol,
            loose_tol: opts.tol.max(GUARD_TOL),
            max_restarts: opts.max_restarts,
            seed,
        };
        let busy = AtomicBool::new(false);
        let solve = |x: faer::MatMut<'_, f64>, par: Par| llt.solve_in_place_on(x, par);
        let analysis = llt.analysis();
        let concurrent = opts.certify && par.degree() >= 2;
        let pencil = certificate::Pencil { k_mat, m, busy: &busy };
        let run = std::thread::scope(|scope| -> Result<_> {
            let mut early: Option<certificate::Speculative<'_>> = None;
            // The returned set (k extended to the end of its cluster) must meet the strict
            // tolerance; the guard pairs past it only locate the gap for the certificate.
            // λ = σ + 1/θ, and the returned set: k extended to the end of its cluster (its size,
            // and whether the cluster runs past the computed values).
            let returned_set = |theta: &[f64]| {
                let values: Vec<f64> = theta.iter().map(|&t| sigma + 1.0 / t).collect();
                let (r, cut) = whole_clusters(&values, k, opts.cluster_tol, scale);
                (values, r, cut)
            };
            let mut observe = |theta: &[f64], rel: &[f64]| -> usize {
                let (values, r, _) = returned_set(theta);
                if concurrent && early.is_none() {
                    early = certificate::speculate(scope, &pencil, &analysis, &values, rel, r);
                }
                r
            };
            // Only the returned set's vectors are formed.
            let returned = |theta: &[f64]| returned_set(theta).1;
            let out =
                lanczos::run(&solve, m, &params, par, &busy, progress, &mut observe, &returned)?;
            let (values, r, cut) = returned_set(&out.theta);
            let early = match early {
                Some(e) => e.finish(&values, r)?,
                None => None,
            };
            Ok((out, values, r, cut, early))
        })?;
        let (out, values, r, cut, early) = run;
        stats.add(&out.stats);
        stats.block = b;
        stats.max_dim = m_max;
        let mut certified = true;
        if opts.certify && !cut {
            let (tau, neg) = match early {
                Some(c) => {
                    stats.certify_seconds += c.seconds;
                    stats.certify_wait_seconds += c.waited;
                    stats.certify_concurrent = true;
                    (c.tau, c.count)
                }
                None => {
                    let tc = Instant::now();
                    let tau = 0.5 * (values[r - 1] + values[r]);
                    let neg = count_below_analysed(&shifted(k_mat, m, tau)?, &analysis)?;
                    stats.certify_seconds += tc.elapsed().as_secs_f64();
                    (tau, neg)
                }
            };
            stats.inertia = Some((tau, neg));
            let below = values.iter().filter(|&&l| l < tau).count();
            if neg != below {
                if neg > below && attempt < 2 {
                    certified = false;
                } else {
                    return Err(Error::Incomplete { tau, inertia: neg, found: below });
                }
            }
        }
        if certified {
            let mut vectors = out.vectors;
            // Column-major storage: dropping the trailing (guard) columns moves nothing.
            vectors.truncate(n, r);
            return Ok(EigenInfo {
                values: values[..r].to_vec(),
                vectors,
                residuals: Vec::new(),
                iterations: out.restarts,
                shift: sigma,
                method: Method::Lanczos,
                cluster_cut: cut,
                orthogonality_error: 0.0,
                stats,
            });
        }
        // A pair was missed: widen the guard and the block, change the start.
        guard *= 2;
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    }
    unreachable!("the loop returns on its last attempt")
}

/// Relative Ritz residual required of the guard pairs past the returned set: they only place
/// the certificate's τ and decide whether the k-th cluster continues. At 10⁻⁶ their Ritz values
/// are accurate to about 10⁻¹² relative for a relative gap of 10⁻³ (Ritz value error ≈
/// residual² / gap), far inside [`EigenOptions::cluster_tol`] = 10⁻⁸.
const GUARD_TOL: f64 = 1e-6;

/// Default Ritz-space size for `wanted` pairs in blocks of `b`: `max(⌈9·wanted/4⌉, wanted + 10b)`.
/// The `10b` term matters for few pairs, where a small space restarts often (convergence is
/// tested inside a cycle, so a larger space costs no extra solves); `9/4` rather than ARPACK's
/// `2` saves a restart for hundreds of pairs (measurements: docs/spectral.md).
fn default_max_dim(wanted: usize, b: usize) -> usize {
    (9 * wanted).div_ceil(4).max(wanted + 10 * b)
}

/// One remembered [`Analysis`] (see [`EigenOptions::analysis_cache`]): the pattern it was made
/// for (compared entry by entry, so a different pattern is never given a wrong analysis) and
/// the analysis. Thread-safe; a new pattern replaces the old one.
#[derive(Default)]
pub struct AnalysisCache {
    slot: std::sync::Mutex<Option<Remembered>>,
}

/// A pattern (CSC column pointers and row indices) and its analysis.
struct Remembered {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    analysis: Analysis,
}

impl std::fmt::Debug for AnalysisCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.slot.lock().ok().and_then(|s| s.as_ref().map(|r| r.col_ptr.len() - 1));
        f.debug_struct("AnalysisCache").field("pattern_columns", &n).finish()
    }
}

impl AnalysisCache {
    /// An empty cache.
    pub fn new() -> Self {
        AnalysisCache::default()
    }

    /// The analysis of `a`'s pattern: the remembered one when the pattern is the same, else a
    /// new one (then remembered).
    pub fn analysis(&self, a: &SparseMatrix) -> Result<Analysis> {
        let (cp, ri) = (a.symbolic().col_ptr(), a.symbolic().row_idx());
        if let Ok(slot) = self.slot.lock()
            && let Some(r) = slot.as_ref()
            && r.col_ptr.as_slice() == cp
            && r.row_idx.as_slice() == ri
        {
            return Ok(r.analysis.clone());
        }
        let an = Analysis::new(a)?;
        if let Ok(mut slot) = self.slot.lock() {
            *slot = Some(Remembered {
                col_ptr: cp.to_vec(),
                row_idx: ri.to_vec(),
                analysis: an.clone(),
            });
        }
        Ok(an)
    }
}

/// Find σ below the spectrum and the Cholesky factor of `K − σM`.
pub(crate) fn find_shift(
    k_mat: &SparseMatrix,
    m: &Mass<'_>,
    shift: Shift,
    scale: f64,
    cache: Option<&AnalysisCache>,
    stats: &mut SolverStats,
) -> Result<(f64, Factor)> {
    // Every K − σM has the same pattern: one symbolic analysis serves all attempts.
    let mut analysis: Option<Analysis> = None;
    let mut try_factor = |sigma: f64| -> Result<Option<Factor>> {
        let t = Instant::now();
        let a = shifted(k_mat, m, sigma)?;
        let an = match (analysis.take(), cache) {
            (Some(an), _) => an,
            (None, Some(c)) => c.analysis(&a)?,
            (None, None) => Analysis::new(&a)?,
        };
        let r = Factor::cholesky_analysed(&a, &an);
        analysis = Some(an);
        stats.factorizations += 1;
        stats.factor_seconds += t.elapsed().as_secs_f64();
        r
    };
    if let Shift::Below(sigma) = shift {
        return match try_factor(sigma)? {
            Some(l) => Ok((sigma, l)),
            None => Err(Error::NoShift { sigma }),
        };
    }
    if let Shift::Doubling(start) = shift {
        if !(start.is_finite() && start < 0.0) {
            return Err(Error::InvalidParameter {
                name: "shift",
                reason: format!(
                    "the doubling search starts at σ₀ = {start}; it must be finite and < 0"
                ),
            });
        }
        let mut sigma = start;
        let mut tried = start;
        for _ in 0..DOUBLINGS {
            if !sigma.is_finite() {
                break;
            }
            if let Some(l) = try_factor(sigma)? {
                return Ok((sigma, l));
            }
            tried = sigma;
            sigma *= 2.0;
        }
        return Err(Error::NoShift { sigma: tried });
    }
    let mut sigma = -1e-4 * scale;
    let mut failed: Option<f64> = None;
    let mut found = None;
    for j in 0..14 {
        match try_factor(sigma)? {
            Some(l) => {
                found = Some(l);
                break;
            }
            None => {
                failed = Some(sigma);
                sigma -= scale * 10f64.powi(j - 3);
            }
        }
    }
    let Some(mut llt) = found else { return Err(Error::NoShift { sigma }) };
    if let Some(mut hi) = failed {
        // λ_min lies in (sigma, hi]: bisect toward it, keeping a margin.
        let mut lo = sigma;
        for _ in 0..6 {
            let mid = 0.5 * (lo + hi);
            if try_factor(mid)?.is_some() { lo = mid } else { hi = mid }
        }
        sigma = lo - (hi - lo);
        llt = try_factor(sigma)?.ok_or(Error::NoShift { sigma })?;
    }
    Ok((sigma, llt))
}

/// Sign normalisation, residuals and M-orthogonality, shared by both paths.
fn finish(k_mat: &SparseMatrix, m: &Mass<'_>, info: &mut EigenInfo) {
    let n = info.vectors.nrows();
    let r = info.vectors.ncols();
    for j in 0..r {
        normalise_sign(mass::col_mut(info.vectors.as_mut(), j));
    }
    let kf = mass::frobenius(k_mat);
    let mf = m.frobenius();
    // By groups of columns: `KX` and `MX` for one group at a time (no n × r temporaries), and
    // the Gram matrix `ΦᵀMΦ` by its upper block columns `Φ[:, ..c0+w]ᵀ (MΦ_group)` (half the
    // flops of the full product; it is symmetric up to rounding).
    let group = FINISH_GROUP.min(r);
    let mut kx = Mat::<f64>::zeros(n, group);
    let mut mx = Mat::<f64>::zeros(n, group);
    let mut residuals = Vec::with_capacity(r);
    let mut err = 0.0f64;
    let x = info.vectors.as_ref();
    for c0 in (0..r).step_by(group.max(1)) {
        let w = group.min(r - c0);
        let xg = x.subcols(c0, w);
        sparse_apply(k_mat, xg, kx.as_mut().subcols_mut(0, w));
        m.apply(xg, mx.as_mut().subcols_mut(0, w));
        for j in 0..w {
            let lam = info.values[c0 + j];
            let (kc, mc) = (mass::col(kx.as_ref(), j), mass::col(mx.as_ref(), j));
            let num: f64 = kc.iter().zip(mc).map(|(a, b)| (a - lam * b) * (a - lam * b)).sum();
            let xx: f64 = mass::col(xg, j).iter().map(|a| a * a).sum();
            residuals.push(num.sqrt() / ((kf + lam.abs() * mf) * xx.sqrt()));
        }
        let mut g = Mat::<f64>::zeros(c0 + w, w);
        let (lhs, rhs) = (x.subcols(0, c0 + w).transpose(), mx.as_ref().subcols(0, w));
        faer::linalg::matmul::matmul(g.as_mut(), faer::Accum::Replace, lhs, rhs, 1.0, Par::Seq);
        for j in 0..w {
            for i in 0..=c0 + j {
                let target = if i == c0 + j { 1.0 } else { 0.0 };
                err = err.max((g[(i, j)] - target).abs());
            }
        }
    }
    info.residuals = residuals;
    info.orthogonality_error = err;
}

/// Columns per group in [`finish`] (64: the basis is read about r/128 times for the Gram
/// matrix, and the temporaries stay at n × 64).
const FINISH_GROUP: usize = 64;

/// Flip `v` so that its entry of largest magnitude is positive; among entries within a
/// relative 10⁻¹² of the largest magnitude, the lowest index decides (deterministic for the
/// symmetric ties of symmetric meshes).
fn normalise_sign(v: &mut [f64]) {
    let big = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let Some(&lead) = v.iter().find(|x| x.abs() * (1.0 + 1e-12) >= big) else { return };
    if lead < 0.0 {
        v.iter_mut().for_each(|x| *x = -*x);
    }
}

/// Per-pair relative residual `‖Kφ − λMφ‖₂ / ‖Kφ‖₂` of computed pairs (pairs with
/// `|λ| ≤ 10⁻⁸ max(1, |λ_max|)` get 0: the ratio is meaningless for a kernel vector). It is the
/// accuracy measure users of scipy's `eigsh` compute, so two solvers can be compared at the same
/// accuracy; [`EigenInfo::residuals`] holds the normwise backward errors instead.
pub fn relative_residuals(
    k_mat: &SparseMatrix,
    m: &Mass<'_>,
    values: &[f64],
    vectors: faer::MatRef<'_, f64>,
) -> Vec<f64> {
    let (n, r) = (vectors.nrows(), vectors.ncols());
    let mut kx = Mat::<f64>::zeros(n, r);
    let mut mx = Mat::<f64>::zeros(n, r);
    sparse_apply(k_mat, vectors, kx.as_mut());
    m.apply(vectors, mx.as_mut());
    let lmax = values.iter().fold(1.0f64, |a, l| a.max(l.abs()));
    (0..r)
        .map(|j| {
            if values[j].abs() <= 1e-8 * lmax {
                return 0.0;
            }
            let (mut num, mut den) = (0.0, 0.0);
            for i in 0..n {
                let d = kx[(i, j)] - values[j] * mx[(i, j)];
                num += d * d;
                den += kx[(i, j)] * kx[(i, j)];
            }
            (num / den).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::normalise_sign;

    /// The entry of largest magnitude decides the sign; among entries within 1e-12 (relative)
    /// of it, the lowest index does, even when a later entry is larger by less than that.
    #[test]
    fn sign_follows_the_lowest_index_among_near_ties() {
        let mut v = vec![0.5, -1.0, 1.0 + 1e-13, 0.25];
        normalise_sign(&mut v);
        assert_eq!(v, vec![-0.5, 1.0, -(1.0 + 1e-13), -0.25]);
        let mut v = vec![1.0 - 1e-13, -1.0, 0.0];
        normalise_sign(&mut v);
        assert_eq!(v, vec![1.0 - 1e-13, -1.0, 0.0]);
        // A clear maximum wins over an earlier entry outside the tolerance.
        let mut v = vec![1.0, -1.0 - 1e-9];
        normalise_sign(&mut v);
        assert_eq!(v, vec![-1.0, 1.0 + 1e-9]);
        let mut z = vec![0.0; 3];
        normalise_sign(&mut z);
        assert_eq!(z, vec![0.0; 3]);
    }
}
