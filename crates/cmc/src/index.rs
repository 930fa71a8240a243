//! The stability index and nullity of `B φ = λ M φ` (thesis §3.5), counted three independent
//! ways.
//!
//! - **Inertia** ([`Method::Inertia`]): Sylvester's law of inertia. For SPD `M`, the number of
//!   generalized eigenvalues below τ equals the number of negative pivots of any congruence
//!   `B − τM = L D Lᵀ` with non-singular `L`. faer's sparse LDLᵀ is unpivoted (a fill-reducing
//!   AMD ordering, then plain Gaussian elimination, 1×1 pivots), so its pivot signs are exact only
//!   when no leading principal minor of the reordered matrix vanishes. We therefore never factor
//!   at τ = 0 (where a kernel makes `B` singular) but at `τ = ±ε` away from every eigenvalue the
//!   tolerance classifies, and we check every factor by a test solve (relative residual after one
//!   step of iterative refinement below [`FACTOR_CHECK`]): a tiny pivot that wrecks the inertia
//!   also wrecks the solve, and the count is then refused ([`Error::UnreliableFactor`]) instead of
//!   reported.
//! - **Eigen** ([`Method::Eigen`]): the lowest eigenpairs from the spectral crate's
//!   shift-and-invert block Lanczos (its shift lies just below the spectrum, the wanted pairs
//!   are the lowest ones), with `k` doubled until an eigenvalue above `+ε` is found; the solver
//!   returns whole clusters and certifies completeness itself.
//! - **Dense** ([`Method::Dense`]): the full spectrum (the thesis's method), `O(n³)`, limited to
//!   [`DENSE_LIMIT`] unknowns.
//!
//! **Zero tolerance.** An eigenvalue is zero when `|λ| ≤ ε` with `ε = zero_tol · 4π / area`.
//! Eigenvalues scale like 1/length² and the area like length², so `λ · area / 4π` is the scale
//! invariant measure (on the unit sphere ε = zero_tol). The index counts `λ < −ε`, the nullity
//! `|λ| ≤ ε`. The default `zero_tol` is [`DEFAULT_ZERO_TOL`].

use crate::error::{Error, Result};
use crate::jacobi::JacobiOperator;
use eigen::{
    Analysis, EigenOptions, Mass, Shift, count_below_on, full_spectrum, lowest_eigenpairs,
    ordering::Ordering, shifted,
};
use faer::{Mat, Par};
use mesh_core::sparse::SparseMatrix;
use std::time::Instant;

/// Default `zero_tol`: 0.05. Discrete kernels are not exactly zero: the unit sphere's
/// translations sit at 0.013–0.023 on an icosphere of level 3 and 0.001–0.006 on level 4
/// (averaged, area-weighted or exact normals), the hemisphere's kernel at −0.007…0.005 with 24
/// rings and up to 0.043 with 8 (where ε = 0.1, the area being 2π), while the smallest non-zero
/// `|λ| · area/4π` of every fixture is above 0.1 (`cargo run --release -p cmc --example
/// index_table`).
pub const DEFAULT_ZERO_TOL: f64 = 0.05;

/// Largest number of unknowns of the dense method (an n × n matrix of doubles and its
/// eigenvectors: about 1 GB at 8000).
pub const DENSE_LIMIT: usize = 8000;

/// Largest accepted relative residual of the test solve of an LDLᵀ factor
/// ([`eigen::Factor::test_solve_residual`], shared with `spectral`'s inertia certificate).
pub use eigen::FACTOR_CHECK;

/// How the index is counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Negative pivots of sparse LDLᵀ factors (Sylvester's law of inertia).
    Inertia,
    /// Shift-and-invert Lanczos eigenpairs.
    Eigen,
    /// The dense full spectrum.
    Dense,
}

impl Method {
    /// The name used in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Inertia => "inertia",
            Method::Eigen => "eigen",
            Method::Dense => "dense",
        }
    }
}

/// Options of [`stability_index`].
#[derive(Debug, Clone)]
pub struct IndexOptions {
    /// Relative zero tolerance (module docs); default [`DEFAULT_ZERO_TOL`].
    pub zero_tol: f64,
    /// Eigensolver options of the eigen method.
    pub eigen: EigenOptions,
    /// Keep the eigenvectors of the negative and near-zero eigenvalues (eigen and dense).
    pub vectors: bool,
}

impl Default for IndexOptions {
    fn default() -> Self {
        IndexOptions { zero_tol: DEFAULT_ZERO_TOL, eigen: EigenOptions::default(), vectors: true }
    }
}

/// The result of one count.
#[derive(Debug, Clone)]
pub struct StabilityIndex {
    /// Number of eigenvalues below `−ε` (with multiplicity).
    pub index: usize,
    /// Number of eigenvalues in `[−ε, ε]`.
    pub nullity: usize,
    /// How it was counted.
    pub method: Method,
    /// Unknowns (interior vertices).
    pub interior_vertices: usize,
    /// The absolute zero threshold ε.
    pub epsilon: f64,
    /// The eigenvalues below `−ε`, ascending (eigen and dense).
    pub negative_eigenvalues: Option<Vec<f64>>,
    /// The eigenvalues in `[−ε, ε]` (eigen and dense).
    pub zero_eigenvalues: Option<Vec<f64>>,
    /// The lowest eigenvalues, ascending: at least [`INDEX_EIGENVALUES`] (or all of them),
    /// every one in `[−∞, ε]` and the first above (eigen and dense).
    pub lowest_eigenvalues: Option<Vec<f64>>,
    /// The smallest eigenvalue above 0 (eigen and dense).
    pub smallest_positive: Option<f64>,
    /// The largest eigenvalue below 0 (eigen and dense).
    pub largest_negative: Option<f64>,
    /// M-orthonormal eigenvectors on the unknowns of the negative then zero eigenvalues
    /// (eigen and dense, when asked for).
    pub vectors: Option<Mat<f64>>,
    /// Worst backward error of the eigenpairs (eigen and dense).
    pub worst_residual: Option<f64>,
    /// Wall time of the count.
    pub seconds: f64,
}

/// The absolute zero threshold `ε = zero_tol · 4π / area`.
pub fn zero_threshold(op: &JacobiOperator, zero_tol: f64) -> Result<f64> {
    if !(zero_tol.is_finite() && zero_tol > 0.0) {
        return Err(Error::InvalidParameter {
            name: "zero_tol",
            reason: format!("{zero_tol} must be finite and > 0"),
        });
    }
    Ok(zero_tol * 4.0 * std::f64::consts::PI / op.area)
}

/// Count the index and nullity of `op` with `method`.
pub fn stability_index(
    op: &JacobiOperator,
    method: Method,
    opts: &IndexOptions,
) -> Result<StabilityIndex> {
    let start = Instant::now();
    let eps = zero_threshold(op, opts.zero_tol)?;
    let mut out = match method {
        Method::Inertia => by_inertia(op, eps)?,
        Method::Eigen => by_eigen(op, eps, opts)?,
        Method::Dense => by_dense(op, eps, opts)?,
    };
    out.seconds = start.elapsed().as_secs_f64();
    Ok(out)
}

/// Count with every method in `methods` and return the counts, or [`Error::Disagree`] when two
/// of them differ in index or nullity.
pub fn stability_index_checked(
    op: &JacobiOperator,
    methods: &[Method],
    opts: &IndexOptions,
) -> Result<Vec<StabilityIndex>> {
    let counts =
        methods.iter().map(|&m| stability_index(op, m, opts)).collect::<Result<Vec<_>>>()?;
    if counts.windows(2).any(|w| (w[0].index, w[0].nullity) != (w[1].index, w[1].nullity)) {
        return Err(Error::Disagree {
            counts: counts.iter().map(|c| (c.method, c.index, c.nullity)).collect(),
        });
    }
    Ok(counts)
}

/// Fill-reducing ordering for the inertia counts, which factor one pattern only twice: AMD. The
/// nested dissection that `spectral`'s default analysis also tries gives a smaller factor, but
/// on these surface meshes its ordering time is not repaid by two factorisations (measured on
/// the 250k-vertex catenoid: docs/cmc.md, Performance).
const ONE_SHOT_ORDERING: Ordering = Ordering::Amd;

/// Eigenvalues of `op` below τ from the negative pivots of `B − τM = LDLᵀ`, after the factor's
/// accuracy check.
pub fn count_below(op: &JacobiOperator, tau: f64) -> Result<usize> {
    let a = shifted(&op.b, &Mass::Diagonal(&op.mass), tau)?;
    checked_ldlt(
        &a,
        tau,
        &Analysis::with_ordering(&a, ONE_SHOT_ORDERING)?,
        faer::get_global_parallelism(),
    )
}

/// The negative-pivot count of the LDLᵀ factor of `a = B − τM` on the symbolic `analysis`
/// (`spectral`'s checked count), refused when a test solve is inaccurate ([`FACTOR_CHECK`]);
/// the refusal names τ.
fn checked_ldlt(a: &SparseMatrix, tau: f64, analysis: &Analysis, par: Par) -> Result<usize> {
    count_below_on(a, analysis, par).map_err(|e| match e {
        eigen::Error::UnreliableFactor { residual } => Error::UnreliableFactor { tau, residual },
        e => e.into(),
    })
}

fn by_inertia(op: &JacobiOperator, eps: f64) -> Result<StabilityIndex> {
    // One symbolic analysis; the two numeric factorisations run side by side, each on one thread
    // (each is sequential and deterministic, so the counts do not depend on the thread count).
    let m = Mass::Diagonal(&op.mass);
    let (lo, hi) = (shifted(&op.b, &m, -eps)?, shifted(&op.b, &m, eps)?);
    let analysis = Analysis::with_ordering(&lo, ONE_SHOT_ORDERING)?;
    let (below_minus, below_plus) = rayon::join(
        || checked_ldlt(&lo, -eps, &analysis, Par::Seq),
        || checked_ldlt(&hi, eps, &analysis, Par::Seq),
    );
    let (below_minus, below_plus) = (below_minus?, below_plus?);
    Ok(StabilityIndex {
        index: below_minus,
        nullity: below_plus.saturating_sub(below_minus),
        method: Method::Inertia,
        interior_vertices: op.n(),
        epsilon: eps,
        negative_eigenvalues: None,
        zero_eigenvalues: None,
        lowest_eigenvalues: None,
        smallest_positive: None,
        largest_negative: None,
        vectors: None,
        worst_residual: None,
        seconds: 0.0,
    })
}

/// Classify ascending eigenvalues that include every eigenvalue `≤ ε` and at least one above.
fn from_values(
    op: &JacobiOperator,
    eps: f64,
    method: Method,
    values: &[f64],
    vectors: Option<Mat<f64>>,
    worst_residual: f64,
) -> StabilityIndex {
    let index = values.iter().filter(|&&l| l < -eps).count();
    let nullity = values.iter().filter(|&&l| l.abs() <= eps).count();
    let vectors = vectors.map(|v| v.as_ref().subcols(0, index + nullity).to_owned());
    StabilityIndex {
        index,
        nullity,
        method,
        interior_vertices: op.n(),
        epsilon: eps,
        negative_eigenvalues: Some(values[..index].to_vec()),
        zero_eigenvalues: Some(values[index..index + nullity].to_vec()),
        lowest_eigenvalues: Some(
            values[..values.len().min(INDEX_EIGENVALUES.max(index + nullity + 1))].to_vec(),
        ),
        smallest_positive: values.iter().copied().find(|&l| l > 0.0),
        largest_negative: values.iter().copied().rev().find(|&l| l < 0.0),
        vectors,
        worst_residual: Some(worst_residual),
        seconds: 0.0,
    }
}

fn by_eigen(op: &JacobiOperator, eps: f64, opts: &IndexOptions) -> Result<StabilityIndex> {
    let n = op.n();
    if n < 2 {
        return by_dense(op, eps, opts);
    }
    let mut eigen = opts.eigen.clone();
    if eigen.shift == Shift::Auto {
        // A shift just below the spectrum, on the scale of the eigenvalues near zero (see
        // `EIGEN_SHIFT_START`).
        eigen.shift = Shift::Doubling(-EIGEN_SHIFT_START * 4.0 * std::f64::consts::PI / op.area);
    }
    if eigen.block.is_none() {
        eigen.block = Some(EIGEN_BLOCK);
    }
    if eigen.analysis_cache.is_none() {
        // One symbolic analysis for every run of the doubling loop below.
        eigen.analysis_cache = Some(std::sync::Arc::new(eigen::AnalysisCache::new()));
    }
    let mut k = INDEX_EIGENVALUES.min(n - 1);
    loop {
        let info = lowest_eigenpairs(&op.b, Mass::Diagonal(&op.mass), k, &eigen)?;
        if info.shift.is_finite() {
            // A further run (more pairs) keeps the shift the search found.
            eigen.shift = Shift::Below(info.shift);
        }
        let done = info.values.last().is_some_and(|&l| l > eps);
        if done || info.values.len() >= n - 1 {
            let worst = info.residuals.iter().copied().fold(0.0, f64::max);
            let vectors = opts.vectors.then_some(info.vectors);
            return Ok(from_values(op, eps, Method::Eigen, &info.values, vectors, worst));
        }
        k = (2 * k).min(n - 1);
    }
}

/// The eigen method's shift search starts at `σ₀ = −4π/area` and doubles it until `B − σM` is
/// positive definite (one symbolic analysis, one Cholesky attempt per σ, the successful factor
/// kept: [`Shift::Doubling`]). The solver's own search starts at `−10⁻⁴ tr B / tr M`, which is
/// right for Laplacians but, for the index, lies far below the few negative eigenvalues; the
/// wanted `θ = 1/(λ − σ)` are then nearly equal and Lanczos needs many restarts (measured on the
/// 250k-vertex catenoid: docs/cmc.md, Performance).
const EIGEN_SHIFT_START: f64 = 1.0;

/// Eigenvalues the eigen method computes at least (more when the negative and zero ones
/// need more): the index, the nullity and the lowest ten eigenvalues, as a user studying
/// stability wants them.
pub const INDEX_EIGENVALUES: usize = 10;

/// Block size of the eigen method's Lanczos when the options leave it open: for ten pairs,
/// block 4 took 96 solves in 24 block steps on the 250k catenoid, block 8 144 solves in 18
/// (each step a pass over the factor, each vector a pass over the basis), block 2 62 in 31 and
/// about the same time as 4 (docs/cmc.md, Performance). Block 4 also finds a fourfold
/// multiplicity directly.
const EIGEN_BLOCK: usize = 4;

fn by_dense(op: &JacobiOperator, eps: f64, opts: &IndexOptions) -> Result<StabilityIndex> {
    let n = op.n();
    if n > DENSE_LIMIT {
        return Err(Error::TooLargeForDense { n, limit: DENSE_LIMIT });
    }
    let m = Mass::Diagonal(&op.mass);
    let (values, vectors) = full_spectrum(&op.b, &m)?;
    let worst = eigen::relative_residuals(&op.b, &m, &values, vectors.as_ref())
        .into_iter()
        .fold(0.0, f64::max);
    let vectors = opts.vectors.then_some(vectors);
    Ok(from_values(op, eps, Method::Dense, &values, vectors, worst))
}
