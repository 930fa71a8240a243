//! Sparse factorisations of the shifted matrix `K − σM` (AMD or nested-dissection ordering,
//! [`Ordering`]; simplicial or supernodal as faer chooses): Cholesky `LLᵀ` for the shift-and-invert operator below the
//! spectrum, and `LDLᵀ` (no pivoting) inside it, whose negative pivots count the eigenvalues
//! below σ (Sylvester's law of inertia).
//!
//! Large `LLᵀ` factors with a balanced top separator are computed by the split of
//! [`super::split_cholesky`] (the two halves side by side). Solves run on one thread, except
//! a split factor's two halves: supernodal factors through [`super::supernodal_solve`]
//! (faster than faer's for the 8-column blocks Lanczos uses), simplicial ones through faer's,
//! sequentially (faer's parallel sparse triangular solves were several times slower than its
//! sequential ones for 8 columns; measurements: docs/spectral.md).

use super::mass::{Mass, sparse_apply};
use super::ordering::{Ordering, inverse, nested_dissection_split};
use super::split_cholesky::{SplitAnalysis, SplitFactor, SplitThresholds};
use super::supernodal_solve::{Supernodes, solve_in_place};
use crate::error::{Error, Result};
use crate::sparse::{SparseMatrix, from_triplets, to_triplets};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::perm::PermRef;
use faer::sparse::Triplet;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LdltRef, LltRef, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, Mat, MatMut, Par, Side};
use std::sync::{Arc, OnceLock};

/// `K − σM` assembled as a sparse matrix. With a diagonal `M` and a `K` that stores its whole
/// diagonal (every assembled stiffness does), the values are copied and the diagonal shifted in
/// place, `O(nnz)` without re-sorting; otherwise through triplets.
pub fn shifted(k: &SparseMatrix, m: &Mass<'_>, sigma: f64) -> Result<SparseMatrix> {
    if let Mass::Diagonal(d) = m {
        let mut diag_at = Vec::with_capacity(k.ncols());
        for j in 0..k.ncols() {
            let start = k.col_ptr()[j];
            match k.row_idx_of_col_raw(j).iter().position(|&i| i == j) {
                Some(p) => diag_at.push(start + p),
                None => break,
            }
        }
        if diag_at.len() == k.ncols() && d.len() == k.ncols() {
            let mut out = k.clone();
            let vals = out.val_mut();
            for (j, &p) in diag_at.iter().enumerate() {
                vals[p] -= sigma * d[j];
            }
            return Ok(out);
        }
    }
    let mut t = to_triplets(k);
    t.extend(m.triplets().into_iter().map(|x| Triplet::new(x.row, x.col, -sigma * x.val)));
    from_triplets(k.nrows(), k.ncols(), &t)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Llt,
    Ldlt,
}

/// The symbolic analysis (fill-reducing ordering, elimination tree, supernodes) of a symmetric
/// sparsity pattern, shared by every numeric factorisation of a matrix with that pattern.
///
/// [`Ordering::Auto`] (the default) analyses with both AMD and nested dissection
/// ([`nested_dissection`](super::ordering::nested_dissection)) and keeps the ordering with
/// fewer factor entries ([`Analysis::factor_entries`]); on the FEM and mesh-Laplacian patterns
/// measured that is nested dissection, with 0.61–0.78× AMD's entries (table and timings in
/// docs/spectral.md, "Fill-reducing ordering"; `cargo xtask bench ordering` reproduces them).
/// The second symbolic analysis (run on a second thread when faer has two) is repaid by the
/// first numeric factorisation on large FEM matrices; a caller that factors a surface-mesh
/// pattern only once or twice may prefer [`Ordering::Amd`] (as `cmc`'s inertia counts do).
#[derive(Clone)]
pub struct Analysis {
    n: usize,
    whole: Arc<Whole>,
    ordering: Ordering,
    /// The top nested-dissection split for `LLᵀ` factorisations
    /// ([`super::split_cholesky`]), when it pays.
    split: Option<Arc<SplitAnalysis>>,
}

impl Analysis {
    /// Analyse the pattern of `a` (its lower triangle is used) with [`Ordering::Auto`]: both
    /// AMD and nested dissection, keeping the smaller factor (nested dissection alone from
    /// 10⁶ (`LARGE_PATTERN`) entries on).
    pub fn new(a: &SparseMatrix) -> Result<Analysis> {
        Analysis::with_ordering(a, Ordering::Auto)
    }

    /// Analyse the pattern of `a` with the given fill-reducing ordering. [`Ordering::Auto`]
    /// keeps whichever of AMD and nested dissection stores fewer factor entries
    /// ([`Analysis::factor_entries`]; AMD on a tie), or takes nested dissection alone for
    /// patterns of at least 10⁶ (`LARGE_PATTERN`) entries.
    pub fn with_ordering(a: &SparseMatrix, ordering: Ordering) -> Result<Analysis> {
        symbolic_with(a, SupernodalThreshold::AUTO, ordering, Some(SplitThresholds::DEFAULT))
    }

    /// Number of stored entries of the whole-matrix factor (faer's `len_val`: the nonzeros of
    /// `L` for a simplicial factor, the dense supernode blocks for a supernodal one), as every
    /// `LDLᵀ` stores it; a split `LLᵀ` ([`Analysis::has_split`]) stores its halves' blocks and
    /// the dense separator instead (39.4M + 3.7M against 33.7M on the 84k-dof shell).
    ///
    /// Beside a split the whole-matrix analysis is deferred to the split factorisation (its
    /// thread that finishes first computes it, for later `LDLᵀ` counts); this computes it if
    /// no factorisation has yet.
    pub fn factor_entries(&self) -> Result<usize> {
        Ok(self.whole.get()?.len_val())
    }

    /// The ordering used: [`Ordering::Amd`] or [`Ordering::NestedDissection`] (for
    /// [`Ordering::Auto`], the one that won).
    pub fn ordering(&self) -> Ordering {
        self.ordering
    }

    /// Whether `LLᵀ` factorisations on this analysis go through the top split (the two
    /// halves below the top nested-dissection separator factored side by side; see
    /// `MIN_ENTRIES`, 8·10⁶).
    pub fn has_split(&self) -> bool {
        self.split.is_some()
    }

    /// [`Ordering::NestedDissection`] with the split taken at the given thresholds (tests on small
    /// matrices).
    #[cfg(test)]
    pub(crate) fn with_split(a: &SparseMatrix, at_least: SplitThresholds) -> Result<Analysis> {
        symbolic_with(a, SupernodalThreshold::AUTO, Ordering::NestedDissection, Some(at_least))
    }

    /// The same analysis with whole-matrix `LLᵀ` factorisations (no split), for comparing
    /// orderings or factorisations alone.
    pub fn without_split(&self) -> Analysis {
        Analysis { split: None, ..self.clone() }
    }

    /// Reject a matrix whose size differs from the analysed pattern's.
    fn check(&self, a: &SparseMatrix) -> Result<()> {
        if a.nrows() == self.n {
            return Ok(());
        }
        Err(Error::Shape {
            what: "matrix of a symbolic analysis",
            expected: self.n,
            got: a.nrows(),
        })
    }
}

/// The whole-matrix symbolic factorisation, which every `LDLᵀ` and every unsplit `LLᵀ` uses.
/// Beside a split it is deferred: the split factorisation computes it on the thread whose half
/// finishes first ([`SplitFactor::new`]; run beside the split's own analyses, it slowed them
/// down), or the first use does (one thread).
struct Whole {
    cell: OnceLock<std::result::Result<Arc<SymbolicCholesky<usize>>, String>>,
    /// The pattern, the elimination order and the supernodal threshold to analyse, when deferred.
    deferred: Option<(SymbolicSparseColMat<usize>, Vec<usize>, SupernodalThreshold)>,
}

impl Whole {
    fn ready(symbolic: SymbolicCholesky<usize>) -> Whole {
        let cell = OnceLock::new();
        let _ = cell.set(Ok(Arc::new(symbolic)));
        Whole { cell, deferred: None }
    }

    /// The analysis, computed on first use when deferred.
    fn get(&self) -> Result<Arc<SymbolicCholesky<usize>>> {
        let r = self.cell.get_or_init(|| match &self.deferred {
            Some((pattern, fwd, threshold)) => analyse_in_order(pattern.as_ref(), fwd, *threshold)
                .map(Arc::new)
                .map_err(|e| e.to_string()),
            None => Err("no pattern to analyse".into()),
        });
        r.clone()
            .map_err(|reason| Error::Factorization { what: "K − σM (symbolic)".into(), reason })
    }
}

/// faer's symbolic Cholesky of `pattern` (lower triangle) under the elimination order `fwd`.
fn analyse_in_order(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    fwd: &[usize],
    threshold: SupernodalThreshold,
) -> Result<SymbolicCholesky<usize>> {
    let inv = inverse(fwd);
    let perm = PermRef::new_checked(fwd, &inv, pattern.nrows());
    analyse(pattern, SymmetricOrdering::Custom(perm), threshold)
}

fn analyse(
    pattern: SymbolicSparseColMatRef<'_, usize>,
    ordering: SymmetricOrdering<'_, usize>,
    threshold: SupernodalThreshold,
) -> Result<SymbolicCholesky<usize>> {
    let params =
        CholeskySymbolicParams { supernodal_flop_ratio_threshold: threshold, ..Default::default() };
    factorize_symbolic_cholesky(pattern, Side::Lower, ordering, params)
        .map_err(|e| fail("K − σM (symbolic)", e))
}

impl std::fmt::Debug for Analysis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let entries = match self.whole.cell.get() {
            Some(Ok(s)) => s.len_val().to_string(),
            Some(Err(_)) => "failed".into(),
            None => "deferred".into(),
        };
        write!(
            f,
            "Analysis {{ n: {}, ordering: {:?}, factor_entries: {entries} }}",
            self.n, self.ordering
        )
    }
}

/// A numeric factorisation of a symmetric sparse matrix, owning its symbolic structure.
pub struct Factor {
    analysis: Analysis,
    storage: Storage,
    kind: Kind,
    /// The factored matrix, kept for iterative refinement of LDLᵀ solves.
    matrix: Option<SparseMatrix>,
}

/// Where a factor's values live.
enum Storage {
    /// faer's factor on the whole-matrix symbolic analysis.
    Whole { symbolic: Arc<SymbolicCholesky<usize>>, values: Vec<f64> },
    /// The top split's factor (`LLᵀ` on an analysis that has one).
    Split { analysis: Arc<SplitAnalysis>, factor: SplitFactor },
}

fn fail(what: &str, e: impl std::fmt::Debug) -> Error {
    Error::Factorization { what: what.into(), reason: format!("{e:?}") }
}

/// Patterns with at least this many stored entries are ordered by nested dissection alone under
/// [`Ordering::Auto`]: on every such matrix measured (the shell, the StVK box, the 252k torus
/// Laplacian) it stored 0.61–0.78× AMD's entries, and skipping AMD frees the second core for
/// the split analysis (measurements: docs/spectral.md).
pub(crate) const LARGE_PATTERN: usize = super::split_cholesky::MIN_NONZEROS;

fn symbolic_with(
    a: &SparseMatrix,
    threshold: SupernodalThreshold,
    ordering: Ordering,
    split: Option<SplitThresholds>,
) -> Result<Analysis> {
    let nd = |ordering| -> Result<Analysis> {
        let (fwd, top) = nested_dissection_split(a.symbolic())?;
        let split = match (top, split) {
            (Some(sizes), Some(at_least)) => SplitAnalysis::new(a, &fwd, sizes, at_least)?,
            _ => None,
        };
        let whole = match split {
            // Computed later by the split factorisation (see `Whole`).
            Some(_) => {
                let pattern = a.symbolic().to_owned().map_err(|e| fail("K − σM (pattern)", e))?;
                Whole { cell: OnceLock::new(), deferred: Some((pattern, fwd, threshold)) }
            }
            None => Whole::ready(analyse_in_order(a.symbolic(), &fwd, threshold)?),
        };
        Ok(Analysis { n: a.nrows(), whole: Arc::new(whole), ordering, split: split.map(Arc::new) })
    };
    let amd = || -> Result<Analysis> {
        let whole = Whole::ready(analyse(a.symbolic(), SymmetricOrdering::Amd, threshold)?);
        Ok(Analysis { n: a.nrows(), whole: Arc::new(whole), ordering: Ordering::Amd, split: None })
    };
    match ordering {
        Ordering::Amd => amd(),
        Ordering::NestedDissection => nd(Ordering::NestedDissection),
        // Large patterns: nested dissection alone (see `LARGE_PATTERN`).
        Ordering::Auto if a.col_ptr()[a.ncols()] >= LARGE_PATTERN => nd(Ordering::NestedDissection),
        Ordering::Auto => {
            // Both analyses are independent and deterministic: side by side when faer may use
            // two threads (the shell: 0.3 s of analyses, about half hidden).
            let (by_amd, by_nd) = if faer::get_global_parallelism().degree() >= 2 {
                std::thread::scope(|s| {
                    let h = s.spawn(amd);
                    let by_nd = nd(Ordering::NestedDissection);
                    let by_amd = h.join().map_err(|_| Error::Factorization {
                        what: "K − σM (symbolic)".into(),
                        reason: "the AMD analysis thread panicked".into(),
                    });
                    (by_amd, by_nd)
                })
            } else {
                (Ok(amd()), nd(Ordering::NestedDissection))
            };
            let (by_amd, by_nd) = (by_amd??, by_nd?);
            Ok(if by_nd.factor_entries()? < by_amd.factor_entries()? { by_nd } else { by_amd })
        }
    }
}

impl Factor {
    /// Cholesky `a = LLᵀ`; `Ok(None)` when `a` is not positive definite (σ is not below the
    /// spectrum).
    pub fn cholesky(a: &SparseMatrix) -> Result<Option<Factor>> {
        Factor::cholesky_analysed(a, &Analysis::new(a)?)
    }

    /// [`Factor::cholesky`] on a precomputed symbolic [`Analysis`] of `a`'s pattern (the shift
    /// search factors `K − σM` for several σ with one analysis).
    pub fn cholesky_analysed(a: &SparseMatrix, analysis: &Analysis) -> Result<Option<Factor>> {
        analysis.check(a)?;
        if let Some(sa) = &analysis.split {
            // The whole-matrix analysis (deferred, see `Whole`) on the thread whose half of the
            // split finishes first; an error is kept for its first real use.
            let whole = || {
                let _ = analysis.whole.get();
            };
            return Ok(SplitFactor::new(a, sa, &whole)?.map(|factor| Factor {
                analysis: analysis.clone(),
                storage: Storage::Split { analysis: sa.clone(), factor },
                kind: Kind::Llt,
                matrix: None,
            }));
        }
        let symbolic = analysis.whole.get()?;
        let mut values = vec![0.0f64; symbolic.len_val()];
        let par = faer::get_global_parallelism();
        let mut mem =
            MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
        let r = symbolic.factorize_numeric_llt(
            &mut values,
            a.as_ref(),
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        // The numeric factorisation fails only on a non-positive pivot.
        Ok(r.is_ok().then(|| Factor {
            analysis: analysis.clone(),
            storage: Storage::Whole { symbolic, values },
            kind: Kind::Llt,
            matrix: None,
        }))
    }

    /// `a = LDLᵀ` without pivoting (symmetric indefinite `a`).
    pub fn ldlt(a: &SparseMatrix) -> Result<Factor> {
        Factor::ldlt_analysed(a, &Analysis::new(a)?, faer::get_global_parallelism())
    }

    /// `a = LDLᵀ` on a precomputed symbolic [`Analysis`] of `a`'s sparsity pattern (for example
    /// one analysis for `K − σ₁M` and `K − σ₂M`), with the numeric factorisation run at `par`
    /// (several factorisations can then run side by side, each on one thread).
    pub fn ldlt_analysed(a: &SparseMatrix, analysis: &Analysis, par: Par) -> Result<Factor> {
        let mut f = Factor::ldlt_unrefined(a, analysis, par)?;
        f.matrix = Some(a.clone());
        Ok(f)
    }

    /// [`Factor::ldlt_analysed`] without the copy of `a` that refined solves use: for inertia
    /// counts, which read the pivots and make one unrefined test solve (the copy of the
    /// shell's `K − τM` is 54 MB of fresh memory).
    fn ldlt_unrefined(a: &SparseMatrix, analysis: &Analysis, par: Par) -> Result<Factor> {
        analysis.check(a)?;
        let symbolic = analysis.whole.get()?;
        let mut values = vec![0.0f64; symbolic.len_val()];
        let mut mem =
            MemBuffer::new(symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()));
        symbolic
            .factorize_numeric_ldlt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                LdltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| fail("K − σM (LDLᵀ)", e))?;
        Ok(Factor {
            analysis: analysis.clone(),
            storage: Storage::Whole { symbolic, values },
            kind: Kind::Ldlt,
            matrix: None,
        })
    }

    fn raw_solve(&self, rhs: MatMut<'_, f64>, par: Par) {
        let (symbolic, values) = match &self.storage {
            Storage::Split { analysis, factor } => {
                factor.solve_in_place(analysis, rhs, par.degree() >= 2);
                return;
            }
            Storage::Whole { symbolic, values } => (&**symbolic, values),
        };
        let par = Par::Seq;
        if let SymbolicCholeskyRaw::Supernodal(s) = symbolic.raw() {
            let nodes = Supernodes::new(s, values, self.kind == Kind::Ldlt);
            let fwd = symbolic.perm().map(|p| p.arrays().0);
            solve_in_place(&nodes, fwd, rhs);
            return;
        }
        let mut mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), par));
        let stack = MemStack::new(&mut mem);
        match self.kind {
            Kind::Llt => {
                LltRef::new(symbolic, values).solve_in_place_with_conj(Conj::No, rhs, par, stack)
            }
            Kind::Ldlt => {
                LdltRef::new(symbolic, values).solve_in_place_with_conj(Conj::No, rhs, par, stack)
            }
        }
    }

    /// Solve `a X = B` in place for a block of right-hand sides. LDLᵀ solves get one step of
    /// iterative refinement (`X += LDLᵀ⁻¹ (B − a X)`): without pivoting, the factor of an
    /// indefinite matrix can lose digits to element growth, and a Lanczos run on an inexact
    /// operator stagnates above its tolerance (measured: unrefined relative residuals 1e-12 to
    /// 8e-11 on a 122k-unknown grid Laplacian, and a slice that never converged). One step
    /// restores working accuracy for moderate growth at the cost of one more solve and one
    /// sparse product.
    ///
    /// # Panics
    /// If `rhs` does not have as many rows as the factored matrix (a caller's bug, not bad
    /// data: the dimension is the caller's own).
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        self.solve_in_place_on(rhs, faer::get_global_parallelism());
    }

    /// [`Factor::solve_in_place`] with at most the threads of `par`: a split factor
    /// ([`super::split_cholesky`]) runs its two halves side by side when `par` has two, with
    /// the same arithmetic either way; other factors always solve on one thread.
    pub(crate) fn solve_in_place_on(&self, rhs: MatMut<'_, f64>, par: Par) {
        let n = self.analysis.n;
        assert_eq!(rhs.nrows(), n, "right-hand sides of {} rows for a factor of {n}", rhs.nrows());
        let mut rhs = rhs;
        let Some(a) = &self.matrix else {
            self.raw_solve(rhs, par);
            return;
        };
        let b = rhs.to_owned();
        self.raw_solve(rhs.as_mut(), par);
        let mut r = Mat::<f64>::zeros(b.nrows(), b.ncols());
        sparse_apply(a, rhs.as_ref(), r.as_mut());
        for j in 0..b.ncols() {
            for i in 0..b.nrows() {
                r[(i, j)] = b[(i, j)] - r[(i, j)];
            }
        }
        self.raw_solve(r.as_mut(), par);
        for j in 0..b.ncols() {
            for i in 0..b.nrows() {
                rhs[(i, j)] += r[(i, j)];
            }
        }
    }

    /// The pivots `D` of an LDLᵀ factor (the diagonal of the simplicial factor, or of each
    /// supernode's diagonal block; faer stores `D` there with an implicit unit diagonal of L).
    fn pivots(&self) -> Vec<f64> {
        // Split factors are `LLᵀ`: no pivots to count.
        let Storage::Whole { symbolic, values } = &self.storage else { return Vec::new() };
        match symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                (0..s.nrows()).map(|j| values[s.col_ptr()[j]]).collect()
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let nodes = Supernodes::new(s, values, true);
                let mut d = Vec::with_capacity(s.nrows());
                for k in 0..nodes.len() {
                    let node = nodes.get(k);
                    d.extend((0..node.width).map(|j| node.diagonal(j)));
                }
                d
            }
        }
    }

    /// The symbolic analysis this factor was computed on (to factor other shifts of the same
    /// pattern without analysing it again).
    pub fn analysis(&self) -> Analysis {
        self.analysis.clone()
    }

    /// Relative residual `‖a x − b‖_∞ / (‖a‖₁ ‖x‖_∞ + ‖b‖_∞)` of a test solve `x = a⁻¹ b` with
    /// `b = a x₀` for a fixed vector `x₀` with entries of both signs and no structure; `a` must be
    /// the matrix this factor was computed from. A backward-stable factor gives about 10⁻¹⁶; an
    /// unpivoted LDLᵀ broken by a near-zero pivot (whose pivot signs, and so the inertia count,
    /// can then be wrong) gives a large value or NaN. See [`FACTOR_CHECK`].
    ///
    /// The solve is the factor's own, without the refinement step of
    /// [`Factor::solve_in_place`]: refinement would hide part of a factor's error (a factor
    /// with backward error ε solves to about ε² after one step), and it doubled the check's
    /// cost.
    pub fn test_solve_residual(&self, a: &SparseMatrix) -> f64 {
        let n = a.nrows();
        let x0 = Mat::<f64>::from_fn(n, 1, |i, _| ((i as f64 + 1.0) * 0.754_877_666).fract() - 0.5);
        let mut b = Mat::<f64>::zeros(n, 1);
        sparse_apply(a, x0.as_ref(), b.as_mut());
        let mut x = b.clone();
        self.raw_solve(x.as_mut(), Par::Seq);
        let mut r = Mat::<f64>::zeros(n, 1);
        sparse_apply(a, x.as_ref(), r.as_mut());
        let norm1 = (0..n)
            .map(|j| a.val_of_col(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0f64, f64::max);
        (&r - &b).norm_max() / (norm1 * x.norm_max() + b.norm_max())
    }

    /// Number of negative pivots of an LDLᵀ factor: for `a = K − τM` with SPD `M`, the number of
    /// eigenvalues of `K φ = λ M φ` below τ. `None` for a Cholesky factor.
    pub fn negative_pivots(&self) -> Option<usize> {
        (self.kind == Kind::Ldlt).then(|| self.pivots().iter().filter(|&&x| x < 0.0).count())
    }
}

/// Largest accepted [`Factor::test_solve_residual`] of an LDLᵀ factor whose pivots are counted.
/// Backward-stable factors give ~1e-16; 1e-9 leaves room for moderate element growth while
/// rejecting factors broken by a near-zero pivot.
pub const FACTOR_CHECK: f64 = 1e-9;

/// Number of eigenvalues of `K φ = λ M φ` below τ, from the negative pivots of `K − τM = LDLᵀ`.
pub fn count_below(k: &SparseMatrix, m: &Mass<'_>, tau: f64) -> Result<usize> {
    let a = shifted(k, m, tau)?;
    count_below_analysed(&a, &Analysis::new(&a)?)
}

/// [`count_below`] for an already shifted `a = K − τM`, on a precomputed [`Analysis`] of its
/// pattern.
pub fn count_below_analysed(a: &SparseMatrix, analysis: &Analysis) -> Result<usize> {
    count_below_on(a, analysis, faer::get_global_parallelism())
}

/// [`count_below_analysed`] with the numeric factorisation run at `par` (several counts can then
/// run side by side, each on one thread): the negative pivots of `a = LDLᵀ`, refused with
/// [`Error::UnreliableFactor`] when the factor fails its test solve ([`FACTOR_CHECK`]).
pub fn count_below_on(a: &SparseMatrix, analysis: &Analysis, par: Par) -> Result<usize> {
    let f = Factor::ldlt_unrefined(a, analysis, par)?;
    let residual = f.test_solve_residual(a);
    if residual.is_nan() || residual > FACTOR_CHECK {
        return Err(Error::UnreliableFactor { residual });
    }
    Ok(f.negative_pivots().unwrap_or(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1-D Dirichlet Laplacian of size n: eigenvalues 2 − 2cos(jπ/(n+1)).
    fn path(n: usize) -> SparseMatrix {
        let mut t = Vec::new();
        for i in 0..n {
            t.push(Triplet::new(i, i, 2.0));
            if i + 1 < n {
                t.push(Triplet::new(i, i + 1, -1.0));
                t.push(Triplet::new(i + 1, i, -1.0));
            }
        }
        from_triplets(n, n, &t).unwrap()
    }

    #[test]
    fn inertia_counts_eigenvalues_below_tau() {
        let n = 2000;
        let k = path(n);
        let ones = vec![1.0; n];
        let m = Mass::Diagonal(&ones);
        for tau in [0.001, 0.5, 1.7, 3.2] {
            let exact = (1..=n)
                .filter(|&j| {
                    2.0 - 2.0 * (j as f64 * std::f64::consts::PI / (n + 1) as f64).cos() < tau
                })
                .count();
            assert_eq!(count_below(&k, &m, tau).unwrap(), exact, "tau = {tau}");
            let a = shifted(&k, &m, tau).unwrap();
            for ordering in [Ordering::Amd, Ordering::NestedDissection] {
                let an = Analysis::with_ordering(&a, ordering).unwrap();
                assert_eq!(count_below_analysed(&a, &an).unwrap(), exact, "{ordering:?} {tau}");
            }
        }
        assert!(Factor::cholesky(&shifted(&k, &m, 0.5).unwrap()).unwrap().is_none());
        // The supernodal layout (forced on a 100² grid) gives the same counts.
        let g = 100;
        let mut t = Vec::new();
        for j in 0..g {
            for i in 0..g {
                let v = i + g * j;
                t.push(Triplet::new(v, v, 4.0));
                if i + 1 < g {
                    t.push(Triplet::new(v, v + 1, -1.0));
                    t.push(Triplet::new(v + 1, v, -1.0));
                }
                if j + 1 < g {
                    t.push(Triplet::new(v, v + g, -1.0));
                    t.push(Triplet::new(v + g, v, -1.0));
                }
            }
        }
        let k2 = from_triplets(g * g, g * g, &t).unwrap();
        let ones2 = vec![1.0; g * g];
        let a2 = shifted(&k2, &Mass::Diagonal(&ones2), 0.3).unwrap();
        let sym =
            symbolic_with(&a2, SupernodalThreshold::FORCE_SUPERNODAL, Ordering::Amd, None).unwrap();
        let f = Factor::ldlt_analysed(&a2, &sym, Par::Seq).unwrap();
        assert!(
            matches!(&f.storage, Storage::Whole { symbolic, .. } if matches!(symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)))
        );
        let e = |a: usize| 2.0 - 2.0 * (a as f64 * std::f64::consts::PI / (g + 1) as f64).cos();
        let exact =
            (1..=g).flat_map(|a| (1..=g).map(move |b| e(a) + e(b))).filter(|&l| l < 0.3).count();
        assert_eq!(f.negative_pivots(), Some(exact));
        // The same count on a nested-dissection analysis (the 100² grid is large enough to be
        // dissected: 10⁴ unknowns > LEAF_WEIGHT).
        let sym = symbolic_with(
            &a2,
            SupernodalThreshold::FORCE_SUPERNODAL,
            Ordering::NestedDissection,
            None,
        )
        .unwrap();
        assert_eq!(sym.ordering(), Ordering::NestedDissection);
        let f = Factor::ldlt_analysed(&a2, &sym, Par::Seq).unwrap();
        assert_eq!(f.negative_pivots(), Some(exact));
        assert_eq!(
            count_below_analysed(
                &a2,
                &Analysis::with_ordering(&a2, Ordering::NestedDissection).unwrap()
            )
            .unwrap(),
            exact
        );
        assert!(Factor::cholesky(&shifted(&k, &m, -0.5).unwrap()).unwrap().is_some());
    }

    /// faer's own supernodal solve, the reference for ours.
    fn faer_solve(f: &Factor, mut rhs: MatMut<'_, f64>) {
        let Storage::Whole { symbolic, values } = &f.storage else { panic!("a split factor") };
        let symbolic = &**symbolic;
        let mut mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), Par::Seq));
        let stack = MemStack::new(&mut mem);
        match f.kind {
            Kind::Llt => LltRef::new(symbolic, values).solve_in_place_with_conj(
                Conj::No,
                rhs.as_mut(),
                Par::Seq,
                stack,
            ),
            Kind::Ldlt => LdltRef::new(symbolic, values).solve_in_place_with_conj(
                Conj::No,
                rhs.as_mut(),
                Par::Seq,
                stack,
            ),
        }
    }

    #[test]
    fn supernodal_solves_match_faer_for_every_chunk_width() {
        // A 60 × 50 grid with diagonal couplings (wide supernodes) and a varying diagonal, shifted
        // to be positive definite (LLᵀ) and indefinite (LDLᵀ); both orderings; 1–19 right-hand
        // sides (every chunk width 8, 4, 2, 1 and their mixtures).
        let (gx, gy) = (60, 50);
        let n = gx * gy;
        let mut t = Vec::new();
        for j in 0..gy {
            for i in 0..gx {
                let v = i + gx * j;
                t.push(Triplet::new(v, v, 8.0 + (v % 7) as f64 * 0.1));
                let mut link = |u: usize, w: f64| {
                    t.push(Triplet::new(v, u, w));
                    t.push(Triplet::new(u, v, w));
                };
                if i + 1 < gx {
                    link(v + 1, -1.0);
                }
                if j + 1 < gy {
                    link(v + gx, -1.3);
                    if i + 1 < gx {
                        link(v + gx + 1, -0.4);
                    }
                }
            }
        }
        let k = from_triplets(n, n, &t).unwrap();
        let ones = vec![1.0; n];
        let m = Mass::Diagonal(&ones);
        for (sigma, definite) in [(-0.5, true), (6.1, false)] {
            let a = shifted(&k, &m, sigma).unwrap();
            for ordering in [Ordering::Amd, Ordering::NestedDissection] {
                let an = symbolic_with(&a, SupernodalThreshold::FORCE_SUPERNODAL, ordering, None)
                    .unwrap();
                let f = if definite {
                    Factor::cholesky_analysed(&a, &an).unwrap().unwrap()
                } else {
                    Factor::ldlt_analysed(&a, &an, Par::Seq).unwrap()
                };
                assert!(
                    matches!(&f.storage, Storage::Whole { symbolic, .. } if matches!(symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)))
                );
                for r in [1, 3, 8, 13, 19] {
                    let b =
                        Mat::<f64>::from_fn(n, r, |i, j| ((i * 37 + j * 101) % 89) as f64 - 44.0);
                    let (mut ours, mut theirs) = (b.clone(), b.clone());
                    f.raw_solve(ours.as_mut(), Par::Seq);
                    faer_solve(&f, theirs.as_mut());
                    let scale = theirs.norm_max();
                    let diff = (&ours - &theirs).norm_max();
                    // Both are backward-stable substitutions on the same factor in different
                    // summation orders, so they differ by rounding times the condition
                    // number: measured 9.4e-13 relative for the indefinite shift, 1e-15 for
                    // the definite one; 1e-11 leaves a 10× margin.
                    assert!(
                        diff <= 1e-11 * scale,
                        "{ordering:?} σ {sigma} r {r}: {diff:e} / {scale:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_factor_broken_by_a_tiny_pivot_is_refused() {
        // [[δ, 1, 1], [1, δ, 1], [1, 1, 1]] without pivoting: after the pivot δ the Schur
        // complement is −1/δ·[[1, 1], [1, 1]] in floating point (δ and 1 are lost), so the last
        // pivot, truly about −2, comes out as rounding noise: the factor is not the matrix, one
        // refinement step cannot repair the solve, and the count is refused.
        // (δ = 1e-12 still factors accurately enough; 1e-16 and below give an exact zero pivot,
        // a factorisation error.)
        let d = 1e-15;
        let mut t = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                t.push(Triplet::new(i, j, if i == j && i < 2 { d } else { 1.0 }));
            }
        }
        let a = from_triplets(3, 3, &t).unwrap();
        let r = count_below_analysed(&a, &Analysis::with_ordering(&a, Ordering::Amd).unwrap());
        assert!(matches!(r, Err(Error::UnreliableFactor { .. })), "{r:?}");
        // A well-conditioned indefinite matrix passes: [[2, 1], [1, −3]] has one negative
        // eigenvalue, and its test solve is at rounding level.
        let t = [
            Triplet::new(0, 0, 2.0),
            Triplet::new(0, 1, 1.0),
            Triplet::new(1, 0, 1.0),
            Triplet::new(1, 1, -3.0),
        ];
        let b = from_triplets(2, 2, &t).unwrap();
        let an = Analysis::with_ordering(&b, Ordering::Amd).unwrap();
        assert_eq!(count_below_analysed(&b, &an).unwrap(), 1);
        let f = Factor::ldlt_analysed(&b, &an, Par::Seq).unwrap();
        assert!(f.test_solve_residual(&b) < 1e-15);
    }

    #[test]
    fn diagonal_shift_fast_path_matches_triplets_and_symbolic_reuse_counts_the_same() {
        let n = 500;
        let k = path(n);
        let d: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64 * 0.1).collect();
        let fast = shifted(&k, &Mass::Diagonal(&d), 0.7).unwrap();
        let mut t = to_triplets(&k);
        t.extend(d.iter().enumerate().map(|(i, &v)| Triplet::new(i, i, -0.7 * v)));
        let slow = from_triplets(n, n, &t).unwrap();
        assert_eq!(fast.col_ptr(), slow.col_ptr());
        assert_eq!(fast.row_idx(), slow.row_idx());
        // Same sums in the same order: bit-identical.
        assert_eq!(fast.val(), slow.val());
        let analysis = Analysis::new(&fast).unwrap();
        for tau in [0.1, 1.3, 2.9] {
            let a = shifted(&k, &Mass::Diagonal(&d), tau).unwrap();
            let reused = Factor::ldlt_analysed(&a, &analysis, Par::Seq).unwrap().negative_pivots();
            assert_eq!(reused, Factor::ldlt(&a).unwrap().negative_pivots(), "tau = {tau}");
        }
        assert!(Factor::ldlt_analysed(&path(10), &analysis, Par::Seq).is_err());
    }
}
