//! Triangular solves with faer's supernodal Cholesky factors, `P A Pᵀ = L Lᵀ` or `L D Lᵀ`:
//! `x = Pᵀ L⁻ᵀ (D⁻¹) L⁻¹ P b` for a block of right-hand sides.
//!
//! faer's own supernodal solve calls its general dense kernels once per supernode
//! (`triangular_solve` on the diagonal block, `matmul` below it) on column-major blocks, and
//! scatters the update one column of the right-hand side at a time. For the 8-column blocks
//! of block Lanczos most supernodes are small and those calls' fixed cost dominates. Here the
//! right-hand sides are gathered, in the permuted order, into rows of `R` consecutive values
//! (aligned to 64 bytes: one cache line for `R = 8`), so the scattered row updates of a
//! supernode touch one line per row; the factor is streamed once per pass, eight columns at a
//! time ([`GROUP`]), each row loaded, updated in registers and stored once, compiled for
//! AVX-512 or AVX2/FMA through pulp's runtime dispatch.
//!
//! On one factor the substitutions run on one thread. A factor split at the top
//! nested-dissection separator ([`super::split_cholesky`]) runs its two halves' passes
//! ([`forward_upto`], [`backward_upto`]) side by side, which pays when the halves are balanced
//! (the larger half sets the time).
//!
//! The solve is bound by reading the factor, so 512-bit rows gain nothing over AVX2; pulp's
//! `x86-v4` level is enabled in the workspace for the Gram–Schmidt kernels, so the solve
//! dispatches to it too, with the same per-entry arithmetic. The comparison with faer's solve
//! and the variants tried are in docs/spectral.md.
//!
//! The arithmetic is the textbook column-oriented forward and row-oriented backward
//! substitution in a fixed order, with fused multiply–adds (`f64::mul_add`, correctly rounded
//! with or without hardware FMA), so the results do not depend on the thread count or the CPU.

use faer::MatMut;
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;

/// A supernodal factor's structure and values, viewed for solving.
pub(crate) struct Supernodes<'a> {
    symbolic: &'a SymbolicSupernodalCholesky<usize>,
    values: &'a [f64],
    /// `LDLᵀ`: `L` has a unit diagonal and the diagonal of each supernode's block holds `D`.
    unit: bool,
}

/// One supernode: its first column, its width, the row indices below its diagonal block,
/// and its values (column-major, `width + pattern.len()` rows).
pub(crate) struct Supernode<'a> {
    pub start: usize,
    pub width: usize,
    pub pattern: &'a [usize],
    pub block: &'a [f64],
}

impl Supernode<'_> {
    #[inline(always)]
    fn ld(&self) -> usize {
        self.width + self.pattern.len()
    }

    /// Diagonal entry `j` of the diagonal block (`L_jj`, or `D_j` for an `LDLᵀ` factor).
    #[inline(always)]
    pub fn diagonal(&self, j: usize) -> f64 {
        self.block[j * self.ld() + j]
    }
}

impl<'a> Supernodes<'a> {
    /// View of an `LLᵀ` (`unit = false`) or `LDLᵀ` (`unit = true`) factor's values.
    pub fn new(
        symbolic: &'a SymbolicSupernodalCholesky<usize>,
        values: &'a [f64],
        unit: bool,
    ) -> Supernodes<'a> {
        debug_assert_eq!(values.len(), symbolic.len_val());
        Supernodes { symbolic, values, unit }
    }

    pub fn len(&self) -> usize {
        self.symbolic.n_supernodes()
    }

    #[inline(always)]
    pub fn get(&self, s: usize) -> Supernode<'a> {
        let sym = self.symbolic.supernode(s);
        let start = self.symbolic.supernode_begin()[s];
        let width = self.symbolic.supernode_end()[s] - start;
        let pattern = sym.pattern();
        let base = self.symbolic.col_ptr_for_val()[s];
        let block = &self.values[base..base + width * (width + pattern.len())];
        Supernode { start, width, pattern, block }
    }
}

/// A solve of `R` right-hand sides at a time (rows of `R` values in registers).
pub(crate) trait ChunkSolve {
    /// Solve the first `R` columns of `rhs` in place; returns `R`.
    fn chunk<const R: usize>(&self, rhs: MatMut<'_, f64>) -> usize;
}

/// Solve all the columns of `rhs` with `solver`, in chunks of 8, 4, 2 and 1 columns.
pub(crate) fn in_chunks(solver: &impl ChunkSolve, mut rhs: MatMut<'_, f64>) {
    let r = rhs.ncols();
    let mut c0 = 0;
    while c0 < r {
        let left = r - c0;
        let cols = rhs.as_mut().subcols_mut(c0, left.min(8));
        c0 += match left {
            8.. => solver.chunk::<8>(cols),
            4..8 => solver.chunk::<4>(cols),
            2..4 => solver.chunk::<2>(cols),
            _ => solver.chunk::<1>(cols),
        };
    }
}

/// A whole supernodal factor with its fill-reducing permutation.
struct Whole<'s, 'a> {
    sn: &'s Supernodes<'a>,
    fwd: Option<&'s [usize]>,
}

impl ChunkSolve for Whole<'_, '_> {
    fn chunk<const R: usize>(&self, rhs: MatMut<'_, f64>) -> usize {
        chunk::<R>(self.sn, self.fwd, rhs)
    }
}

/// Solve `A X = B` in place (`B` given in `rhs`), with `fwd` the fill-reducing permutation
/// (`(P b)_i = b_fwd[i]`; `None` for the identity). Chunks of 8, 4, 2 and 1 columns.
pub(crate) fn solve_in_place(sn: &Supernodes<'_>, fwd: Option<&[usize]>, rhs: MatMut<'_, f64>) {
    in_chunks(&Whole { sn, fwd }, rhs);
}

/// Solve for the first `R` columns of `rhs`; returns `R`.
fn chunk<const R: usize>(
    sn: &Supernodes<'_>,
    fwd: Option<&[usize]>,
    rhs: MatMut<'_, f64>,
) -> usize {
    let n = rhs.nrows();
    let src = |i: usize| fwd.map_or(i, |f| f[i]);
    let mut rows = Rows::<R>::zeros(n);
    let w = rows.get_mut();
    let r = rhs.as_ref();
    match std::array::from_fn::<_, R, _>(|l| r.col(l).try_as_col_major().map(|c| c.as_slice())) {
        cols if cols.iter().all(Option::is_some) => {
            let cols: [&[f64]; R] = std::array::from_fn(|l| cols[l].unwrap_or_default());
            for (i, row) in w.iter_mut().enumerate() {
                *row = std::array::from_fn(|l| cols[l][src(i)]);
            }
        }
        _ => {
            for (i, row) in w.iter_mut().enumerate() {
                *row = std::array::from_fn(|l| r[(src(i), l)]);
            }
        }
    }
    // The substitutions are plain loops over `[f64; R]` rows inlined into pulp's dispatch, so
    // they are compiled for AVX-512 or AVX2/FMA where the CPU has it.
    crate::simd::arch().dispatch(Substitute { sn, w: &mut *w });
    scatter(rhs, w, src);
    R
}

/// `n` rows of `R` values starting on a 64-byte boundary (a row of 8 is one cache line), zeroed.
pub(crate) struct Rows<const R: usize> {
    storage: Vec<f64>,
    off: usize,
    n: usize,
}

impl<const R: usize> Rows<R> {
    pub fn zeros(n: usize) -> Self {
        let storage = vec![0.0f64; n * R + 7];
        let off = (8 - (storage.as_ptr() as usize % 64) / 8) % 8;
        Rows { storage, off, n }
    }

    pub fn get_mut(&mut self) -> &mut [[f64; R]] {
        self.storage[self.off..self.off + self.n * R].as_chunks_mut::<R>().0
    }
}

/// One substitution pass over the columns `0..limit` of an `LLᵀ` factor, for
/// [`pulp::Arch::dispatch`]: forward (`L₁₁ y₁ = b₁`, and the rows from `limit` on receive
/// `b₂ − L₂₁ y₁`) or backward (`L₁₁ᵀ x₁ = y₁ − L₂₁ᵀ x₂`, with `x₂` already in the rows from
/// `limit` on).
struct Pass<'s, 'a, const R: usize> {
    sn: &'s Supernodes<'a>,
    w: &'s mut [[f64; R]],
    limit: usize,
    forward: bool,
}

impl<const R: usize> pulp::WithSimd for Pass<'_, '_, R> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        if self.forward {
            forward::<R>(self.sn, self.w, self.limit);
        } else {
            backward::<R>(self.sn, self.w, self.limit);
        }
    }
}

/// Forward substitution with the first `limit` columns of an `LLᵀ` factor (`w` in the
/// factor's own order; see [`Pass`]).
pub(crate) fn forward_upto<const R: usize>(sn: &Supernodes<'_>, w: &mut [[f64; R]], limit: usize) {
    debug_assert!(!sn.unit);
    crate::simd::arch().dispatch(Pass { sn, w, limit, forward: true });
}

/// Back substitution with the first `limit` columns of an `LLᵀ` factor (see [`Pass`]).
pub(crate) fn backward_upto<const R: usize>(sn: &Supernodes<'_>, w: &mut [[f64; R]], limit: usize) {
    debug_assert!(!sn.unit);
    crate::simd::arch().dispatch(Pass { sn, w, limit, forward: false });
}

/// `rhs[src(i), ·] = w[i]`, through column slices when the columns are contiguous.
fn scatter<const R: usize>(mut rhs: MatMut<'_, f64>, w: &[[f64; R]], src: impl Fn(usize) -> usize) {
    if rhs.row_stride() != 1 {
        for (i, row) in w.iter().enumerate() {
            let d = src(i);
            for (l, &x) in row.iter().enumerate() {
                rhs[(d, l)] = x;
            }
        }
        return;
    }
    let mut cols: Vec<&mut [f64]> = Vec::with_capacity(R);
    let mut rest = rhs;
    for _ in 0..R {
        let (head, tail) = rest.split_at_col_mut(1);
        rest = tail;
        cols.extend(head.col_mut(0).try_as_col_major_mut().map(|c| c.as_slice_mut()));
    }
    for (i, row) in w.iter().enumerate() {
        let d = src(i);
        for (c, &x) in cols.iter_mut().zip(row) {
            c[d] = x;
        }
    }
}

/// Forward substitution, the `D⁻¹` scaling of an `LDLᵀ` factor, and back substitution, as one
/// operation for [`pulp::Arch::dispatch`].
struct Substitute<'s, 'a, const R: usize> {
    sn: &'s Supernodes<'a>,
    w: &'s mut [[f64; R]],
}

impl<const R: usize> pulp::WithSimd for Substitute<'_, '_, R> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Substitute { sn, w } = self;
        forward::<R>(sn, w, usize::MAX);
        if sn.unit {
            for s in 0..sn.len() {
                let node = sn.get(s);
                for j in 0..node.width {
                    let inv = 1.0 / node.diagonal(j);
                    w[node.start + j].iter_mut().for_each(|x| *x *= inv);
                }
            }
        }
        backward::<R>(sn, w, usize::MAX);
    }
}

/// Width of the column groups: `GROUP` factor columns are streamed together, so each target
/// row is read and written once per `GROUP` columns; a supernode's last `width mod GROUP`
/// columns form one narrower group. 8 was the fastest width tried: narrower groups store each
/// row more often, groups of 12 spill their accumulators, and rows of 16 values (for blocks of
/// 16) are compute-bound (measurements: docs/spectral.md).
const GROUP: usize = 8;

/// Groups of columns of a supernode: `[0, G), [G, 2G), …`, then the remainder as one group.
#[inline(always)]
fn groups(width: usize) -> impl DoubleEndedIterator<Item = (usize, usize)> {
    let full = width / GROUP;
    let rem = width % GROUP;
    (0..full).map(|g| (g * GROUP, GROUP)).chain((rem > 0).then_some((full * GROUP, rem)))
}

#[inline(always)]
fn axpy<const R: usize>(y: &mut [f64; R], a: f64, x: &[f64; R]) {
    for l in 0..R {
        y[l] = (-a).mul_add(x[l], y[l]);
    }
}

/// Run `$body` with the const `$G` bound to the group width `$g` (1 ..= [`GROUP`]).
macro_rules! with_group {
    ($g:expr, $G:ident => $body:expr) => {
        with_group!(@arms $g, $G, $body, 8 7 6 5 4 3 2)
    };
    (@arms $g:expr, $G:ident, $body:expr, $($w:literal)*) => {
        match $g {
            $($w => {
                const $G: usize = $w;
                $body
            })*
            _ => {
                const $G: usize = 1;
                $body
            }
        }
    };
}

#[inline(always)]
/// `L y = b`, column-oriented: each solved row updates the rows below it. Only the columns
/// before `limit` are eliminated (all for `usize::MAX`).
fn forward<const R: usize>(sn: &Supernodes<'_>, w: &mut [[f64; R]], limit: usize) {
    for s in 0..sn.len() {
        let node = sn.get(s);
        if node.start >= limit {
            break;
        }
        forward_node(&node, sn.unit, w, node.width.min(limit - node.start));
    }
}

/// The forward step of the first `width` columns of `node`.
#[inline(always)]
fn forward_node<const R: usize>(
    node: &Supernode<'_>,
    unit: bool,
    w: &mut [[f64; R]],
    width: usize,
) {
    for (j, g) in groups(width) {
        with_group!(g, G => forward_group::<R, G>(node, unit, w, j));
    }
}

/// The forward step of columns `j..j + G` of `node`: the triangle of the group, then every
/// row below it (in the supernode, then its pattern) loaded once, updated by the `G` columns
/// in registers and stored once. (Updating a row through its reference stored it after every
/// column, and the pass was store-bound.)
#[inline(always)]
fn forward_group<const R: usize, const G: usize>(
    node: &Supernode<'_>,
    unit: bool,
    w: &mut [[f64; R]],
    j: usize,
) {
    let (b, c, ld) = (node.start, node.width, node.ld());
    let blk = node.block;
    for jj in j..j + G {
        let colv = &blk[jj * ld..(jj + 1) * ld];
        let mut x = w[b + jj];
        if !unit {
            let inv = 1.0 / colv[jj];
            x.iter_mut().for_each(|v| *v *= inv);
        }
        w[b + jj] = x;
        for ii in jj + 1..j + G {
            axpy(&mut w[b + ii], colv[ii], &x);
        }
    }
    let xs: [[f64; R]; G] = std::array::from_fn(|t| w[b + j + t]);
    let cs: [&[f64]; G] = std::array::from_fn(|t| &blk[(j + t) * ld..(j + t + 1) * ld]);
    for ii in j + G..c {
        let mut y = w[b + ii];
        for t in 0..G {
            axpy(&mut y, cs[t][ii], &xs[t]);
        }
        w[b + ii] = y;
    }
    let below: [&[f64]; G] = std::array::from_fn(|t| &cs[t][c..]);
    for (q, &p) in node.pattern.iter().enumerate() {
        let mut y = w[p];
        for t in 0..G {
            axpy(&mut y, below[t][q], &xs[t]);
        }
        w[p] = y;
    }
}

#[inline(always)]
/// `Lᵀ x = y`, row-oriented: each row of `Lᵀ` (column of `L`) is a dot product with the rows
/// already solved, the supernodes and their groups taken in reverse. Only the columns before
/// `limit` are solved for; the rows from `limit` on are read as known.
fn backward<const R: usize>(sn: &Supernodes<'_>, w: &mut [[f64; R]], limit: usize) {
    for s in (0..sn.len()).rev() {
        let node = sn.get(s);
        if node.start >= limit {
            continue;
        }
        backward_node(&node, sn.unit, w, node.width.min(limit - node.start));
    }
}

/// The backward step of the first `width` columns of `node`.
#[inline(always)]
fn backward_node<const R: usize>(
    node: &Supernode<'_>,
    unit: bool,
    w: &mut [[f64; R]],
    width: usize,
) {
    for (j, g) in groups(width).rev() {
        with_group!(g, G => backward_group::<R, G>(node, unit, w, j));
    }
}

/// `L Lᵀ x = b` in place for a dense lower-triangular `L` (`n × n`, column-major in `l`, its
/// strict upper triangle not read) and `n` rows of `R` right-hand sides: the substitutions of
/// one supernode without a pattern (the split factor's separator block).
pub(crate) fn dense_solve<const R: usize>(l: &[f64], n: usize, w: &mut [[f64; R]]) {
    debug_assert_eq!(l.len(), n * n);
    debug_assert_eq!(w.len(), n);
    crate::simd::arch().dispatch(Dense { l, n, w });
}

/// [`dense_solve`] for [`pulp::Arch::dispatch`].
struct Dense<'s, const R: usize> {
    l: &'s [f64],
    n: usize,
    w: &'s mut [[f64; R]],
}

impl<const R: usize> pulp::WithSimd for Dense<'_, R> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Dense { l, n, w } = self;
        let node = Supernode { start: 0, width: n, pattern: &[], block: l };
        forward_node(&node, false, w, n);
        backward_node(&node, false, w, n);
    }
}

/// The backward step of columns `j..j + G` of `node`: `G` dot products with the rows of
/// its pattern and of the supernode below the group (each row read once), then the triangle
/// of the group, last row first.
#[inline(always)]
fn backward_group<const R: usize, const G: usize>(
    node: &Supernode<'_>,
    unit: bool,
    w: &mut [[f64; R]],
    j: usize,
) {
    let (b, c, ld) = (node.start, node.width, node.ld());
    let blk = node.block;
    let mut acc: [[f64; R]; G] = std::array::from_fn(|t| w[b + j + t]);
    let cs: [&[f64]; G] = std::array::from_fn(|t| &blk[(j + t) * ld..(j + t + 1) * ld]);
    let below: [&[f64]; G] = std::array::from_fn(|t| &cs[t][c..]);
    for (q, &p) in node.pattern.iter().enumerate() {
        let y = &w[p];
        for t in 0..G {
            axpy(&mut acc[t], below[t][q], y);
        }
    }
    for ii in j + G..c {
        let y = &w[b + ii];
        for t in 0..G {
            axpy(&mut acc[t], cs[t][ii], y);
        }
    }
    for t in (0..G).rev() {
        let colv = cs[t];
        for u in t + 1..G {
            let x = w[b + j + u];
            axpy(&mut acc[t], colv[j + u], &x);
        }
        let mut x = acc[t];
        if !unit {
            let inv = 1.0 / colv[j + t];
            x.iter_mut().for_each(|v| *v *= inv);
        }
        w[b + j + t] = x;
    }
}
