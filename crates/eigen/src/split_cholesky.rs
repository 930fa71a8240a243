//! Cholesky factorisation by the top nested-dissection split, the two halves factored side by
//! side (George & Liu 1981, ch. 8; the "subtree-to-subcube" mapping of parallel multifrontal
//! solvers restricted to two threads).
//!
//! In the nested-dissection order ([`super::ordering::nested_dissection_split`]) the matrix is
//! block-arrow shaped,
//!
//! ```text
//!     ⎡A₁₁  0   A₁₃⎤            ⎡L₁₁  0    0 ⎤
//! A = ⎢ 0  A₂₂  A₂₃⎥,       L =  ⎢ 0  L₂₂   0 ⎥,     S = A₃₃ − L₃₁L₃₁ᵀ − L₃₂L₃₂ᵀ = L₃₃L₃₃ᵀ,
//!     ⎣A₃₁ A₃₂  A₃₃⎦            ⎣L₃₁ L₃₂  L₃₃⎦
//! ```
//!
//! and `[L₁₁; L₃₁]` is the first block column of the Cholesky factor of the bordered matrix
//! `B₁ = [A₁₁ A₁₃; A₃₁ A₃₃]` (SPD: a principal submatrix of `A`), which faer factors on its own
//! (one thread), and so for part 2. The separator's Schur complement `S` is then dense (the top
//! separator of a mesh couples all its unknowns) and factored densely. faer's supernodal
//! factorisation is sequential over supernodes (it threads only the dense kernels inside large
//! ones), so on two threads this roughly halves the numeric factorisation.
//!
//! The arithmetic does not depend on the thread count: the halves are the same factorisations
//! whether they run side by side or one after the other, and `S` is summed in a fixed order.
//! Solves go through the same supernodal substitutions as whole factors
//! ([`super::supernodal_solve`]), stopped at the separator, with the dense `L₃₃` in between.

use super::side_by_side_with as side_by_side;
use super::supernodal_solve::{
    ChunkSolve, Rows, Supernodes, backward_upto, dense_solve, forward_upto, in_chunks,
};
use crate::error::{Error, Result};
use crate::sparse::SparseMatrix;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Accum, Mat, MatMut, Par, Side};
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};

/// The split `LLᵀ` factorisation (the two halves below the top nested-dissection separator
/// factored side by side, the separator's Schur complement densely; `docs/spectral.md`) is not
/// used for separators larger than this many unknowns, which would be factored densely (`n_s³/3` flops and
/// `8 n_s²` bytes: 2.4 GFlop and 30 MB at 1 926, the 84k-dof shell's).
pub(crate) const MAX_SEPARATOR: usize = 4000;

/// `LLᵀ` factors whose two halves store fewer entries than this are computed whole, not split
/// (see [`MAX_SEPARATOR`]): below about a tenth of
/// a second of numeric factorisation the halves' analyses, the dense Schur complement and the
/// extra separator pass of every solve do not repay. The four matrices of the
/// [`Analysis`](super::Analysis) docs: the 41k icosphere Laplacian (2.4M entries whole) stays
/// whole; the 252k torus Laplacian (18M), the shell (34M) and the StVK box (45M) split.
pub(crate) const MIN_ENTRIES: usize = 8_000_000;

/// Patterns with fewer stored entries are not even analysed for a split (see
/// [`MAX_SEPARATOR`]; a factor of the
/// sizes above needs more than a million nonzeros in `A`).
pub(crate) const MIN_NONZEROS: usize = 1_000_000;

/// When a split is used: at least `nonzeros` entries in `A` and `entries` in the halves'
/// factors ([`MIN_NONZEROS`], [`MIN_ENTRIES`] by default).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SplitThresholds {
    pub nonzeros: usize,
    pub entries: usize,
}

impl SplitThresholds {
    pub const DEFAULT: SplitThresholds =
        SplitThresholds { nonzeros: MIN_NONZEROS, entries: MIN_ENTRIES };
}

/// One half: its unknowns, then the separator's, as a bordered matrix `B = [A₁₁ A₁₃; A₃₁ A₃₃]`.
struct Part {
    /// Original index of each local unknown (the part's `own`, then the separator's).
    idx: Vec<usize>,
    /// Local index of each original unknown, `u32::MAX` outside `B`.
    local: Vec<u32>,
    /// Unknowns of the part itself (the separator's start in local numbering).
    own: usize,
    symbolic: SymbolicCholesky<usize>,
}

/// The symbolic side of a split factorisation: the permutation, the two bordered patterns and
/// their supernodal analyses (identity ordering: the nested-dissection order is kept).
pub(crate) struct SplitAnalysis {
    /// Original indices of the separator's unknowns, in elimination order.
    sep: Vec<usize>,
    parts: [Part; 2],
}

impl SplitAnalysis {
    /// Analyse `a` (symmetric; its lower triangle is read) under the nested-dissection order `fwd`
    /// with top-level split `sizes = [n₁, n₂, n_s]`; `Ok(None)` when the split does not pay
    /// (below `at_least`, a separator above [`MAX_SEPARATOR`], halves below a fifth of the
    /// unknowns) or a half is not supernodal.
    pub fn new(
        a: &SparseMatrix,
        fwd: &[usize],
        sizes: [usize; 3],
        at_least: SplitThresholds,
    ) -> Result<Option<Self>> {
        let [n1, n2, ns] = sizes;
        let n = a.nrows();
        let nnz = a.col_ptr()[a.ncols()];
        if nnz < at_least.nonzeros || ns > MAX_SEPARATOR || ns == 0 || n1.min(n2) < n / 5 {
            return Ok(None);
        }
        let sep = fwd[n1 + n2..].to_vec();
        let (one, two) = side_by_side(
            faer::get_global_parallelism().degree() >= 2,
            || Part::new(a, &fwd[..n1], &sep),
            || Part::new(a, &fwd[n1..n1 + n2], &sep),
        );
        let (one, two) = (one?, two?);
        let supernodal = |p: &Part| matches!(p.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_));
        let entries = one.symbolic.len_val() + two.symbolic.len_val();
        if !supernodal(&one) || !supernodal(&two) || entries < at_least.entries {
            return Ok(None);
        }
        Ok(Some(SplitAnalysis { sep, parts: [one, two] }))
    }
}

impl Part {
    fn new(a: &SparseMatrix, own: &[usize], sep: &[usize]) -> Result<Part> {
        let idx: Vec<usize> = own.iter().chain(sep).copied().collect();
        let mut local = vec![u32::MAX; a.nrows()];
        for (k, &i) in idx.iter().enumerate() {
            local[i] = k as u32;
        }
        let b = bordered(a, &idx, &local, true);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::AUTO,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(
            b.symbolic(),
            Side::Lower,
            SymmetricOrdering::Identity,
            params,
        )
        .map_err(|e| Error::Factorization {
            what: "split half (symbolic)".into(),
            reason: format!("{e:?}"),
        })?;
        Ok(Part { idx, local, own: own.len(), symbolic })
    }

    /// Factor `B` (one thread) and return its values with `A₃₃ − L₃₁L₃₁ᵀ` (lower triangle,
    /// dense `n_s × n_s` column-major; see [`Part::separator_product`]); `None` when `B` is not
    /// positive definite.
    fn factor(&self, a: &SparseMatrix) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
        let b = bordered(a, &self.idx, &self.local, false);
        let mut values = vec![0.0f64; self.symbolic.len_val()];
        let mut mem = MemBuffer::new(
            self.symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        let ok = self.symbolic.factorize_numeric_llt(
            &mut values,
            b.as_ref(),
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if ok.is_err() {
            return Ok(None);
        }
        let c = self.separator_product(&values);
        Ok(Some((values, c)))
    }

    fn supernodes<'a>(&'a self, values: &'a [f64]) -> Supernodes<'a> {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => Supernodes::new(s, values, false),
            // `SplitAnalysis::new` keeps supernodal halves only.
            SymbolicCholeskyRaw::Simplicial(_) => unreachable!("split halves are supernodal"),
        }
    }

    /// `L̃₃₃ L̃₃₃ᵀ = A₃₃ − L₃₁L₃₁ᵀ`, from the separator block `L̃₃₃` of `B`'s factor (its
    /// columns from `own` on, gathered densely; lower triangle). faer's left-looking
    /// factorisation has applied the part's updates to that block at dense-kernel speed, so one
    /// triangular product (`n_s³/3` flops) recovers them; multiplying out `L₃₁L₃₁ᵀ` from the
    /// part's supernodes instead cost three times as much on the shell (many medium panels
    /// against most of the separator's rows).
    fn separator_product(&self, values: &[f64]) -> Vec<f64> {
        let ns = self.idx.len() - self.own;
        let mut l = Mat::<f64>::zeros(ns, ns);
        let nodes = self.supernodes(values);
        for s in 0..nodes.len() {
            let node = nodes.get(s);
            if node.start + node.width <= self.own {
                continue;
            }
            let ld = node.width + node.pattern.len();
            for jj in self.own.saturating_sub(node.start)..node.width {
                let t = node.start + jj - self.own;
                let col = &node.block[jj * ld..(jj + 1) * ld];
                for ii in jj..node.width {
                    l[(node.start + ii - self.own, t)] = col[ii];
                }
                for (q, &p) in node.pattern.iter().enumerate() {
                    l[(p - self.own, t)] = col[node.width + q];
                }
            }
        }
        let mut g = vec![0.0f64; ns * ns];
        triangular::matmul(
            MatMut::from_column_major_slice_mut(&mut g, ns, ns),
            BlockStructure::TriangularLower,
            Accum::Replace,
            l.as_ref(),
            BlockStructure::TriangularLower,
            l.transpose(),
            BlockStructure::TriangularUpper,
            1.0,
            Par::Seq,
        );
        g
    }
}

/// The bordered matrix `a[idx, idx]` with both triangles stored, built from the lower
/// triangle of `a` (the triangle every factorisation here reads; `local` is the inverse map of
/// `idx`, `u32::MAX` outside it). Rows sorted when `sorted` (for the symbolic analysis), in
/// scatter order otherwise (faer's numeric factorisation sums a column's entries in any order).
fn bordered(a: &SparseMatrix, idx: &[usize], local: &[u32], sorted: bool) -> SparseMatrix {
    let m = idx.len();
    let (sym, val) = a.parts();
    // The lower-triangle entries of `a` inside `B`, as (local row, local column, value).
    let inside = |j: usize| {
        let range = sym.col_range(j);
        range.clone().zip(&sym.row_idx()[range]).filter_map(move |(p, &i)| {
            let (il, jl) = (local[i], local[j]);
            (i >= j && il != u32::MAX).then_some((il as usize, jl as usize, val[p]))
        })
    };
    let mut count = vec![0usize; m + 1];
    for &j in idx {
        for (il, jl, _) in inside(j) {
            count[jl + 1] += 1;
            if il != jl {
                count[il + 1] += 1;
            }
        }
    }
    for c in 0..m {
        count[c + 1] += count[c];
    }
    let col_ptr = count.clone();
    let mut next = count;
    let nnz = col_ptr[m];
    let (mut rows, mut vals) = (vec![0usize; nnz], vec![0.0f64; nnz]);
    let mut put = |col: usize, row: usize, v: f64| {
        rows[next[col]] = row;
        vals[next[col]] = v;
        next[col] += 1;
    };
    for &j in idx {
        for (il, jl, v) in inside(j) {
            put(jl, il, v);
            if il != jl {
                put(il, jl, v);
            }
        }
    }
    if sorted {
        for c in 0..m {
            let (lo, hi) = (col_ptr[c], col_ptr[c + 1]);
            let mut col: Vec<(usize, f64)> =
                rows[lo..hi].iter().copied().zip(vals[lo..hi].iter().copied()).collect();
            col.sort_unstable_by_key(|x| x.0);
            for (k, (r, v)) in col.into_iter().enumerate() {
                rows[lo + k] = r;
                vals[lo + k] = v;
            }
        }
    }
    // Rows are in range; `a` has no repeated entries, so neither has `B`.
    let symbolic = SymbolicSparseColMat::new_unsorted_checked(m, m, col_ptr, None, rows);
    SparseColMat::new(symbolic, vals)
}

/// The numeric split factorisation: both halves' supernodal values and the separator's dense
/// `L₃₃`.
pub(crate) struct SplitFactor {
    values: [Vec<f64>; 2],
    /// `L₃₃`, `n_s × n_s` column-major (lower triangle; the strict upper triangle is not
    /// referenced).
    l33: Vec<f64>,
}

impl SplitFactor {
    /// `a = LLᵀ` through the split `sa` (module docs), the halves side by side when faer may
    /// use two threads; `Ok(None)` when `a` is not positive definite. With two threads,
    /// `idle` runs on the thread whose half finishes first (other work that would otherwise
    /// wait: the halves are rarely equal).
    pub fn new(
        a: &SparseMatrix,
        sa: &SplitAnalysis,
        idle: &(dyn Fn() + Sync),
    ) -> Result<Option<SplitFactor>> {
        let [p1, p2] = &sa.parts;
        let threads = faer::get_global_parallelism().degree() >= 2;
        let claimed = AtomicBool::new(false);
        let then_idle = |r| {
            if threads && !claimed.swap(true, AtomicOrdering::Relaxed) {
                idle();
            }
            r
        };
        let (f1, f2) =
            side_by_side(threads, || then_idle(p1.factor(a)), || then_idle(p2.factor(a)));
        let (Some((v1, c1)), Some((v2, c2))) = (f1?, f2?) else {
            return Ok(None);
        };
        // S = A₃₃ − C₁ − C₂ = (G₁ + G₂) − A₃₃ with G_p = A₃₃ − C_p (lower triangle), in this
        // order.
        let ns = sa.sep.len();
        let mut s = c1;
        for j in 0..ns {
            for i in j..ns {
                s[i + j * ns] += c2[i + j * ns];
            }
        }
        // A₃₃ from the lower triangle of `a`.
        let (sym, val) = a.parts();
        let off = p1.own;
        for &j in &sa.sep {
            let tj = p1.local[j] as usize - off;
            let range = sym.col_range(j);
            for (p, &i) in range.clone().zip(&sym.row_idx()[range]) {
                let il = p1.local[i];
                if i >= j && il != u32::MAX && il as usize >= off {
                    let ti = il as usize - off;
                    s[ti.max(tj) + ti.min(tj) * ns] -= val[p];
                }
            }
        }
        let ok = dense_llt(MatMut::from_column_major_slice_mut(&mut s, ns, ns));
        Ok(ok.then_some(SplitFactor { values: [v1, v2], l33: s }))
    }

    /// Solve `a X = B` in place, in chunks of 8, 4, 2 and 1 columns, the halves side by side
    /// when `threads`.
    pub fn solve_in_place(&self, sa: &SplitAnalysis, rhs: MatMut<'_, f64>, threads: bool) {
        in_chunks(&Split { f: self, sa, threads }, rhs);
    }

    fn solve_chunk<const R: usize>(
        &self,
        sa: &SplitAnalysis,
        mut rhs: MatMut<'_, f64>,
        threads: bool,
    ) -> usize {
        let ns = sa.sep.len();
        let [p0, p1] = &sa.parts;
        let [v0, v1] = &self.values;
        let b = rhs.as_ref();
        let forward = |p: &Part, v: &[f64]| {
            let mut rows = Rows::<R>::zeros(p.idx.len());
            let w = rows.get_mut();
            for (k, &i) in p.idx[..p.own].iter().enumerate() {
                w[k] = std::array::from_fn(|l| b[(i, l)]);
            }
            forward_upto(&p.supernodes(v), w, p.own);
            rows
        };
        let (mut h0, mut h1) = side_by_side(threads, || forward(p0, v0), || forward(p1, v1));
        // The separator: b₃ plus both halves' updates, in this order, then L₃₃L₃₃ᵀ y₃ = ….
        let mut sep = Rows::<R>::zeros(ns);
        let y3 = sep.get_mut();
        for (t, y) in y3.iter_mut().enumerate() {
            *y = std::array::from_fn(|l| b[(sa.sep[t], l)]);
        }
        for (p, rows) in [(p0, &mut h0), (p1, &mut h1)] {
            let w = rows.get_mut();
            for (y, u) in y3.iter_mut().zip(&w[p.own..]) {
                for l in 0..R {
                    y[l] += u[l];
                }
            }
        }
        dense_solve(&self.l33, ns, y3);
        let y3: &[[f64; R]] = y3;
        let backward = |p: &Part, v: &[f64], rows: &mut Rows<R>| {
            let w = rows.get_mut();
            w[p.own..].copy_from_slice(y3);
            backward_upto(&p.supernodes(v), w, p.own);
        };
        side_by_side(threads, || backward(p0, v0, &mut h0), || backward(p1, v1, &mut h1));
        for (p, rows) in [(p0, &mut h0), (p1, &mut h1)] {
            let w = rows.get_mut();
            for (k, &i) in p.idx[..p.own].iter().enumerate() {
                for l in 0..R {
                    rhs[(i, l)] = w[k][l];
                }
            }
        }
        for (t, &i) in sa.sep.iter().enumerate() {
            for l in 0..R {
                rhs[(i, l)] = y3[t][l];
            }
        }
        R
    }
}

/// `S = LLᵀ` in place (lower triangle, one thread); false when `S` is not positive definite.
fn dense_llt(s: MatMut<'_, f64>) -> bool {
    let par = Par::Seq;
    let mut mem =
        MemBuffer::new(cholesky_in_place_scratch::<f64>(s.nrows(), par, Default::default()));
    cholesky_in_place(s, Default::default(), par, MemStack::new(&mut mem), Default::default())
        .is_ok()
}

/// A split factor with its analysis, as a [`ChunkSolve`].
struct Split<'s> {
    f: &'s SplitFactor,
    sa: &'s SplitAnalysis,
    threads: bool,
}

impl ChunkSolve for Split<'_> {
    fn chunk<const R: usize>(&self, rhs: MatMut<'_, f64>) -> usize {
        self.f.solve_chunk::<R>(self.sa, rhs, self.threads)
    }
}

#[cfg(test)]
mod tests {
    use super::super::factor::{Analysis, Factor, count_below_analysed, shifted};
    use super::super::mass::{Mass, sparse_apply};
    use super::SplitThresholds;
    use crate::sparse::{SparseMatrix, from_triplets};
    use faer::Mat;
    use faer::sparse::Triplet;

    /// 7-point Laplacian of a g³ grid (Dirichlet: diagonal 6), eigenvalues in (0, 12).
    fn grid3(g: usize) -> SparseMatrix {
        let id = |i: usize, j: usize, k: usize| i + g * (j + g * k);
        let mut t = Vec::new();
        for k in 0..g {
            for j in 0..g {
                for i in 0..g {
                    let v = id(i, j, k);
                    t.push(Triplet::new(v, v, 6.0));
                    for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                        let (a, b, c) = (i + di, j + dj, k + dk);
                        if a < g && b < g && c < g {
                            let u = id(a, b, c);
                            t.push(Triplet::new(v, u, -1.0));
                            t.push(Triplet::new(u, v, -1.0));
                        }
                    }
                }
            }
        }
        from_triplets(g * g * g, g * g * g, &t).unwrap()
    }

    #[test]
    fn split_factor_solves_like_the_whole_factor_and_refuses_an_indefinite_matrix() {
        let g = 28; // 21 952 unknowns; the top separator is a plane
        let k = grid3(g);
        let n = k.nrows();
        let ones = vec![1.0; n];
        let m = Mass::Diagonal(&ones);
        let a = shifted(&k, &m, -0.05).unwrap();
        // Below the default thresholds (a 7-point stencil): forced, to keep the test small.
        let an = Analysis::with_split(&a, SplitThresholds { nonzeros: 0, entries: 0 }).unwrap();
        assert!(an.has_split(), "the 3-D grid must take the split path");
        assert!(!Analysis::new(&a).unwrap().has_split(), "below the thresholds: whole");
        let split = Factor::cholesky_analysed(&a, &an).unwrap().unwrap();
        let whole = Factor::cholesky_analysed(&a, &an.without_split()).unwrap().unwrap();
        // Every chunk width of the solve: 8 + 4 + 2 + 1 columns. On this grid each half has one
        // supernode straddling the separator boundary (faer merged the part's last columns
        // with the separator's), so the partial-supernode passes are exercised too.
        let b = Mat::<f64>::from_fn(n, 15, |i, j| (((i * 7 + j * 13) % 17) as f64) - 8.0);
        let (mut xs, mut xw) = (b.clone(), b.clone());
        split.solve_in_place(xs.as_mut());
        whole.solve_in_place(xw.as_mut());
        let mut r = Mat::<f64>::zeros(n, 15);
        sparse_apply(&a, xs.as_ref(), r.as_mut());
        // Backward-stable solves of a matrix with condition number below (12.05)/(0.05) ≈ 240:
        // residuals near 1e-16 relative, solutions agreeing to about 240 × that; 1e-12 leaves
        // three orders of margin and still catches any wrong block (errors of order 1).
        let res = (&r - &b).norm_max() / b.norm_max();
        assert!(res < 1e-13, "split residual {res:e}");
        let diff = (&xs - &xw).norm_max() / xw.norm_max();
        assert!(diff < 1e-12, "split and whole solutions differ by {diff:e}");
        // The same bits on one thread and on two (the halves side by side or in turn).
        faer::set_global_parallelism(faer::Par::Seq);
        let one = Factor::cholesky_analysed(&a, &an).unwrap().unwrap();
        faer::set_global_parallelism(faer::Par::rayon(0));
        let mut x1 = b.clone();
        one.solve_in_place(x1.as_mut());
        assert!(x1 == xs, "the split factor depends on the thread count");
        // Only the lower triangle is read: a lower-triangle input gives the same factor.
        let lower: Vec<_> =
            crate::sparse::to_triplets(&a).into_iter().filter(|t| t.row >= t.col).collect();
        let a_lower = from_triplets(n, n, &lower).unwrap();
        let from_lower = Factor::cholesky_analysed(&a_lower, &an).unwrap().unwrap();
        let mut xl = b.clone();
        from_lower.solve_in_place(xl.as_mut());
        assert!(xl == xs, "a lower-triangle input changed the split factor");
        // Above the lowest eigenvalue (about 3 (2 − 2 cos(π/29)) ≈ 0.035) `a` is indefinite.
        let indefinite = shifted(&k, &m, 0.5).unwrap();
        assert!(Factor::cholesky_analysed(&indefinite, &an).unwrap().is_none());
        // The deferred whole-matrix analysis (see `factor::Whole`) serves LDLᵀ counts, on a
        // fresh split analysis too (computed at first use when no split factorisation ran),
        // with the count of an analysis that never split.
        let tau = 0.5;
        let plain = Analysis::new(&indefinite).unwrap();
        let want = count_below_analysed(&indefinite, &plain).unwrap();
        assert!(want > 0);
        assert_eq!(count_below_analysed(&indefinite, &an).unwrap(), want);
        let fresh = Analysis::with_split(&a, SplitThresholds { nonzeros: 0, entries: 0 }).unwrap();
        assert_eq!(count_below_analysed(&shifted(&k, &m, tau).unwrap(), &fresh).unwrap(), want);
        assert_eq!(fresh.factor_entries().unwrap(), an.factor_entries().unwrap());
    }
}
