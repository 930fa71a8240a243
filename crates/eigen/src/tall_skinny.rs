//! The two tall-skinny products of block Gram–Schmidt, `C = Vᵀ W` and `W −= V C`, for a basis
//! `V` of n × J (J in the hundreds, column-major) and a block `W` of n × b (b ≈ 8–24).
//!
//! Both are bound by reading `V` once (8nJ bytes for 2nJb flops), so the flop rate needed to
//! keep up with memory grows with `b`; faer's GEMM on these shapes read `V` below the streaming
//! rate at `b = 8` and ran out of flops at `b = 16`. Here the rows are taken in chunks of
//! [`CHUNK`], the block's chunk is copied into rows of `RW` consecutive values (`RW` = b rounded up
//! to 8, zero padded; 128–384 KB, resident in L2), and `P` basis columns at a time are streamed
//! against it with the `P × RW` accumulators (or the `P` coefficient rows of `C`) in registers:
//! `P = 8` with AVX-512 (pulp's `x86-v4` dispatch, 32 registers), fewer with AVX2
//! (measurements: docs/spectral.md).
//!
//! Rounding: every entry of `C` is a chain of fused multiply–adds over each fixed 2048-row
//! chunk's rows in ascending order, the chunks' sums added in order, and every entry of `W` one
//! chain over the basis columns in ascending order, whatever `P` or the SIMD level, so the
//! results depend on neither the CPU's vector width nor the thread count (the callers split
//! rows into fixed halves).
//!
//! [`fused_product`] does both in one read of `V` for deferred Gram–Schmidt
//! (`super::deferred`): a pending correction of one block and the projection of another.

use super::mass::{col, col_mut};
use faer::{MatMut, MatRef};

/// Rows per chunk: the chunk of the block (`CHUNK × RW` values, 128–384 KB) stays in L2 while
/// the basis columns stream past it (whole columns at once, without chunking, were markedly
/// slower).
const CHUNK: usize = 2048;

/// Widest row handled in one sweep of `V`; wider blocks are done in groups of columns.
const MAX_RW: usize = 24;

/// `C = Vᵀ D W` (`C`: J × b), `D = diag(scale)` when given (a diagonal mass applied while the
/// block's chunk is copied, with the rounding of `D W` formed first), else `D = I`.
pub(super) fn t_product(
    mut c: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    scale: Option<&[f64]>,
) {
    for (c0, g) in column_groups(w.ncols()) {
        let (cg, wg) = (c.as_mut().subcols_mut(c0, g), w.subcols(c0, g));
        match g {
            1..=8 => t_group::<8>(cg, v, wg, scale),
            9..=16 => t_group::<16>(cg, v, wg, scale),
            _ => t_group::<MAX_RW>(cg, v, wg, scale),
        }
    }
}

/// `(first column, width)` of the groups of at most [`MAX_RW`] block columns.
fn column_groups(b: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..b).step_by(MAX_RW).map(move |c0| (c0, (b - c0).min(MAX_RW)))
}

/// `W −= V C` (`C`: J × b).
pub(super) fn sub_product(mut w: MatMut<'_, f64>, v: MatRef<'_, f64>, c: MatRef<'_, f64>) {
    for (c0, g) in column_groups(w.ncols()) {
        let (wg, cg) = (w.as_mut().subcols_mut(c0, g), c.subcols(c0, g));
        match g {
            1..=8 => sub_group::<8>(wg, v, cg),
            9..=16 => sub_group::<16>(wg, v, cg),
            _ => sub_group::<MAX_RW>(wg, v, cg),
        }
    }
}

fn columns<'a>(v: MatRef<'a, f64>) -> Vec<&'a [f64]> {
    (0..v.ncols()).map(|j| col(v, j)).collect()
}

fn t_group<const RW: usize>(
    mut c: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    scale: Option<&[f64]>,
) {
    let (n, g) = (w.nrows(), w.ncols());
    let (vcols, wcols) = (columns(v), columns(w));
    let mut acc = vec![[0.0f64; RW]; vcols.len()];
    let mut rows = vec![[0.0f64; RW]; CHUNK.min(n)];
    for r0 in (0..n).step_by(CHUNK) {
        let len = CHUNK.min(n - r0);
        for (i, row) in rows[..len].iter_mut().enumerate() {
            let d = scale.map_or(1.0, |s| s[r0 + i]);
            for (x, wc) in row.iter_mut().zip(&wcols) {
                *x = d * wc[r0 + i];
            }
        }
        let op = Chunk { v: &vcols, r0, rows: &mut rows[..len], coef: &mut acc, sub: false };
        crate::simd::arch().dispatch(op);
    }
    for (j, a) in acc.iter().enumerate() {
        for (l, &x) in a[..g].iter().enumerate() {
            c[(j, l)] = x;
        }
    }
}

fn sub_group<const RW: usize>(w: MatMut<'_, f64>, v: MatRef<'_, f64>, c: MatRef<'_, f64>) {
    let (n, g) = (w.nrows(), w.ncols());
    let vcols = columns(v);
    let mut coef: Vec<[f64; RW]> = (0..c.nrows())
        .map(|j| std::array::from_fn(|l| if l < g { c[(j, l)] } else { 0.0 }))
        .collect();
    let mut wcols: Vec<&mut [f64]> = Vec::with_capacity(g);
    let mut rest = w;
    for _ in 0..g {
        let (head, tail) = rest.split_at_col_mut(1);
        rest = tail;
        wcols.push(col_mut(head, 0));
    }
    let mut rows = vec![[0.0f64; RW]; CHUNK.min(n)];
    for r0 in (0..n).step_by(CHUNK) {
        let len = CHUNK.min(n - r0);
        for (i, row) in rows[..len].iter_mut().enumerate() {
            for (x, wc) in row.iter_mut().zip(&wcols) {
                *x = wc[r0 + i];
            }
        }
        let op = Chunk { v: &vcols, r0, rows: &mut rows[..len], coef: &mut coef, sub: true };
        crate::simd::arch().dispatch(op);
        for (i, row) in rows[..len].iter().enumerate() {
            for (&x, wc) in row.iter().zip(wcols.iter_mut()) {
                wc[r0 + i] = x;
            }
        }
    }
}

/// The fused sweep of deferred Gram–Schmidt (`super::deferred`): with one read of `V`
/// (J columns), `Q −= V D` (the pending correction of the block `Q`, n × g) and
/// `C = [V Q]ᵀ S W` (`C`: (J + g) × g, `S = diag(scale)` or `I`), the projection of `W` onto
/// `V` and onto the corrected `Q`. Each entry has the rounding of [`sub_product`] followed by
/// [`t_product`] on `[V Q]` (tested bit for bit), so the result is that of the two passes.
/// `g` is at most [`MAX_RW`].
pub(super) fn fused_product(
    mut c: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    q: MatMut<'_, f64>,
    d: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    scale: Option<&[f64]>,
) {
    match w.ncols() {
        1..=8 => fused_group::<8>(c.as_mut(), v, q, d, w, scale),
        9..=16 => fused_group::<16>(c.as_mut(), v, q, d, w, scale),
        _ => fused_group::<MAX_RW>(c.as_mut(), v, q, d, w, scale),
    }
}

fn fused_group<const RW: usize>(
    mut c: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    q: MatMut<'_, f64>,
    d: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    scale: Option<&[f64]>,
) {
    let (n, g) = (w.nrows(), w.ncols());
    assert!(g <= RW && q.ncols() == g && d.ncols() == g && d.nrows() == v.ncols());
    let (vcols, wcols) = (columns(v), columns(w));
    let mut dcoef: Vec<[f64; RW]> = (0..d.nrows())
        .map(|j| std::array::from_fn(|l| if l < g { d[(j, l)] } else { 0.0 }))
        .collect();
    let mut qcols: Vec<&mut [f64]> = Vec::with_capacity(g);
    let mut rest = q;
    for _ in 0..g {
        let (head, tail) = rest.split_at_col_mut(1);
        rest = tail;
        qcols.push(col_mut(head, 0));
    }
    let jn = vcols.len();
    let mut acc = vec![[0.0f64; RW]; jn + g];
    let mut wrows = vec![[0.0f64; RW]; CHUNK.min(n)];
    let mut qrows = vec![[0.0f64; RW]; CHUNK.min(n)];
    for r0 in (0..n).step_by(CHUNK) {
        let len = CHUNK.min(n - r0);
        for i in 0..len {
            let s = scale.map_or(1.0, |s| s[r0 + i]);
            for l in 0..g {
                wrows[i][l] = s * wcols[l][r0 + i];
                qrows[i][l] = qcols[l][r0 + i];
            }
        }
        let (av, aq) = acc.split_at_mut(jn);
        let op = Fused {
            v: &vcols,
            r0,
            wrows: &wrows[..len],
            qrows: &mut qrows[..len],
            acc: av,
            dcoef: &mut dcoef,
        };
        crate::simd::arch().dispatch(op);
        for (i, row) in qrows[..len].iter().enumerate() {
            for (&x, qc) in row.iter().zip(qcols.iter_mut()) {
                qc[r0 + i] = x;
            }
        }
        // The projection onto the corrected chunk of `Q`, as `t_product` does it.
        let qref: Vec<&[f64]> = qcols.iter().map(|c| &c[..]).collect();
        let op = Chunk { v: &qref, r0, rows: &mut wrows[..len], coef: aq, sub: false };
        crate::simd::arch().dispatch(op);
    }
    for (j, a) in acc.iter().enumerate() {
        for (l, &x) in a[..g].iter().enumerate() {
            c[(j, l)] = x;
        }
    }
}

/// One chunk of the fused sweep, as one operation for [`pulp::Arch::dispatch`]:
/// `acc[j] += Σ_i v_j[r0 + i] wrows[i]` and `qrows[i] −= Σ_j v_j[r0 + i] dcoef[j]`.
struct Fused<'s, 'v, const RW: usize> {
    v: &'s [&'v [f64]],
    r0: usize,
    wrows: &'s [[f64; RW]],
    qrows: &'s mut [[f64; RW]],
    acc: &'s mut [[f64; RW]],
    dcoef: &'s mut [[f64; RW]],
}

impl<const RW: usize> pulp::WithSimd for Fused<'_, '_, RW> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        // P basis columns per sweep so that the P × NV accumulators, the P × NV coefficient
        // vectors and two rows fit in the registers.
        match (S::F64_LANES, RW) {
            (8, 8) => fused_sweep::<S, RW, 1, 8>(simd, self),
            (8, 16) => fused_sweep::<S, RW, 2, 4>(simd, self),
            (8, 24) => fused_sweep::<S, RW, 3, 2>(simd, self),
            (4, 8) => fused_sweep::<S, RW, 2, 2>(simd, self),
            (4, 16) => fused_sweep::<S, RW, 4, 1>(simd, self),
            (4, 24) => fused_sweep::<S, RW, 6, 1>(simd, self),
            _ => fused_sweep::<pulp::Scalar, RW, RW, 1>(pulp::Scalar::new(), self),
        }
    }
}

#[inline(always)]
fn fused_sweep<S: pulp::Simd, const RW: usize, const NV: usize, const P: usize>(
    simd: S,
    op: Fused<'_, '_, RW>,
) {
    struct Op<'s, S, const RW: usize, const NV: usize> {
        simd: S,
        wrows: &'s [[f64; RW]],
        qrows: &'s mut [[f64; RW]],
        acc: &'s mut [[f64; RW]],
        dcoef: &'s mut [[f64; RW]],
    }
    impl<S: pulp::Simd, const RW: usize, const NV: usize> Panels for Op<'_, S, RW, NV> {
        #[inline(always)]
        fn panel<const Q: usize>(&mut self, cols: &[&[f64]; Q], j: usize) {
            let a: &mut [[f64; RW]; Q] = (&mut self.acc[j..j + Q]).try_into().expect("Q rows");
            let dc: &mut [[f64; RW]; Q] = (&mut self.dcoef[j..j + Q]).try_into().expect("Q rows");
            panel_fused::<S, RW, NV, Q>(self.simd, cols, self.wrows, self.qrows, a, dc);
        }
    }
    let Fused { v, r0, wrows, qrows, acc, dcoef } = op;
    let len = wrows.len();
    by_panels::<P>(v, r0, len, &mut Op::<S, RW, NV> { simd, wrows, qrows, acc, dcoef });
}

/// One group of basis columns (their slices of the chunk's rows), starting at column `j`.
trait Panels {
    fn panel<const Q: usize>(&mut self, cols: &[&[f64]; Q], j: usize);
}

/// The basis columns in groups of `P`, the last `len mod P` one by one, each group's rows
/// `r0..r0 + len`, in ascending order (the order every entry's chain follows).
#[inline(always)]
fn by_panels<const P: usize>(v: &[&[f64]], r0: usize, len: usize, op: &mut impl Panels) {
    let mut j = 0;
    while j < v.len() {
        if j + P <= v.len() {
            let cols: [&[f64]; P] = std::array::from_fn(|p| &v[j + p][r0..r0 + len]);
            op.panel::<P>(&cols, j);
            j += P;
        } else {
            op.panel::<1>(&[&v[j][r0..r0 + len]], j);
            j += 1;
        }
    }
}

/// [`panel_t`] on `wrows` and [`panel_sub`] on `qrows` with one load of each basis value.
#[inline(always)]
fn panel_fused<S: pulp::Simd, const RW: usize, const NV: usize, const P: usize>(
    simd: S,
    cols: &[&[f64]; P],
    wrows: &[[f64; RW]],
    qrows: &mut [[f64; RW]],
    out: &mut [[f64; RW]; P],
    coef: &mut [[f64; RW]; P],
) {
    let len = wrows.len();
    let cols: [&[f64]; P] = std::array::from_fn(|p| &cols[p][..len]);
    let cs: [[S::f64s; NV]; P] = std::array::from_fn(|p| load::<S, NV>(&coef[p]));
    let zero = simd.splat_f64s(0.0);
    let mut acc: [[S::f64s; NV]; P] = [[zero; NV]; P];
    for (i, (z, row)) in wrows.iter().zip(qrows.iter_mut()).enumerate() {
        let z = load::<S, NV>(z);
        let mut x = load::<S, NV>(row);
        for p in 0..P {
            let a = cols[p][i];
            let (ap, an) = (simd.splat_f64s(a), simd.splat_f64s(-a));
            for q in 0..NV {
                acc[p][q] = simd.mul_add_f64s(ap, z[q], acc[p][q]);
                x[q] = simd.mul_add_f64s(an, cs[p][q], x[q]);
            }
        }
        store::<S, NV>(row, &x);
    }
    for p in 0..P {
        let prev = load::<S, NV>(&out[p]);
        let sum: [S::f64s; NV] = std::array::from_fn(|q| simd.add_f64s(prev[q], acc[p][q]));
        store::<S, NV>(&mut out[p], &sum);
    }
}

/// One chunk of rows against every basis column, as one operation for [`pulp::Arch::dispatch`]:
/// `coef[j] += Σ_i v_j[r0 + i] rows[i]` (accumulating `C`), or with `sub`,
/// `rows[i] −= Σ_j v_j[r0 + i] coef[j]`.
struct Chunk<'s, 'v, const RW: usize> {
    v: &'s [&'v [f64]],
    r0: usize,
    rows: &'s mut [[f64; RW]],
    coef: &'s mut [[f64; RW]],
    sub: bool,
}

impl<const RW: usize> pulp::WithSimd for Chunk<'_, '_, RW> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        // NV vectors per row and P basis columns per sweep, so that the P × NV accumulators
        // (or coefficient vectors) and one row fit in the registers: 32 with AVX-512, 16 with
        // AVX2. Other targets run the same arithmetic on scalars.
        match (S::F64_LANES, RW) {
            (8, 8) => sweep::<S, RW, 1, 8>(simd, self),
            (8, 16) => sweep::<S, RW, 2, 8>(simd, self),
            (8, 24) => sweep::<S, RW, 3, 8>(simd, self),
            (4, 8) => sweep::<S, RW, 2, 4>(simd, self),
            (4, 16) => sweep::<S, RW, 4, 2>(simd, self),
            (4, 24) => sweep::<S, RW, 6, 1>(simd, self),
            _ => sweep::<pulp::Scalar, RW, RW, 1>(pulp::Scalar::new(), self),
        }
    }
}

#[inline(always)]
fn sweep<S: pulp::Simd, const RW: usize, const NV: usize, const P: usize>(
    simd: S,
    op: Chunk<'_, '_, RW>,
) {
    struct Op<'s, S, const RW: usize, const NV: usize> {
        simd: S,
        rows: &'s mut [[f64; RW]],
        coef: &'s mut [[f64; RW]],
        sub: bool,
    }
    impl<S: pulp::Simd, const RW: usize, const NV: usize> Panels for Op<'_, S, RW, NV> {
        #[inline(always)]
        fn panel<const Q: usize>(&mut self, cols: &[&[f64]; Q], j: usize) {
            let block: &mut [[f64; RW]; Q] = (&mut self.coef[j..j + Q]).try_into().expect("Q rows");
            if self.sub {
                panel_sub::<S, RW, NV, Q>(self.simd, cols, self.rows, block)
            } else {
                panel_t::<S, RW, NV, Q>(self.simd, cols, self.rows, block)
            }
        }
    }
    let Chunk { v, r0, rows, coef, sub } = op;
    let len = rows.len();
    by_panels::<P>(v, r0, len, &mut Op::<S, RW, NV> { simd, rows, coef, sub });
}

/// A row as `NV` SIMD vectors (`RW = NV × lanes`).
#[inline(always)]
fn load<S: pulp::Simd, const NV: usize>(row: &[f64]) -> [S::f64s; NV] {
    let (v, _) = S::as_simd_f64s(row);
    std::array::from_fn(|q| v[q])
}

#[inline(always)]
fn store<S: pulp::Simd, const NV: usize>(row: &mut [f64], x: &[S::f64s; NV]) {
    let (v, _) = S::as_mut_simd_f64s(row);
    v[..NV].copy_from_slice(x);
}

/// `out[p] += Σ_i cols[p][i] rows[i]`: one fused chain per entry over the chunk's rows in
/// ascending `i`, added to `out` at the end (blocked summation: the rounding error grows with
/// the chunk length plus the number of chunks, not with n).
#[inline(always)]
fn panel_t<S: pulp::Simd, const RW: usize, const NV: usize, const P: usize>(
    simd: S,
    cols: &[&[f64]; P],
    rows: &[[f64; RW]],
    out: &mut [[f64; RW]; P],
) {
    let len = rows.len();
    let cols: [&[f64]; P] = std::array::from_fn(|p| &cols[p][..len]);
    let zero = simd.splat_f64s(0.0);
    let mut acc: [[S::f64s; NV]; P] = [[zero; NV]; P];
    for (i, z) in rows.iter().enumerate() {
        let z = load::<S, NV>(z);
        for p in 0..P {
            let a = simd.splat_f64s(cols[p][i]);
            for q in 0..NV {
                acc[p][q] = simd.mul_add_f64s(a, z[q], acc[p][q]);
            }
        }
    }
    for p in 0..P {
        let prev = load::<S, NV>(&out[p]);
        let sum: [S::f64s; NV] = std::array::from_fn(|q| simd.add_f64s(prev[q], acc[p][q]));
        store::<S, NV>(&mut out[p], &sum);
    }
}

/// `rows[i] −= Σ_p cols[p][i] coef[p]`, the columns in ascending order.
#[inline(always)]
fn panel_sub<S: pulp::Simd, const RW: usize, const NV: usize, const P: usize>(
    simd: S,
    cols: &[&[f64]; P],
    rows: &mut [[f64; RW]],
    coef: &mut [[f64; RW]; P],
) {
    let len = rows.len();
    let cols: [&[f64]; P] = std::array::from_fn(|p| &cols[p][..len]);
    let cs: [[S::f64s; NV]; P] = std::array::from_fn(|p| load::<S, NV>(&coef[p]));
    for (i, row) in rows.iter_mut().enumerate() {
        let mut x = load::<S, NV>(row);
        for p in 0..P {
            let a = simd.splat_f64s(-cols[p][i]);
            for q in 0..NV {
                x[q] = simd.mul_add_f64s(a, cs[p][q], x[q]);
            }
        }
        store::<S, NV>(row, &x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// Chunked sums: a fused chain over each chunk's rows, the chunks' sums added in order.
    fn reference_t(v: MatRef<'_, f64>, w: MatRef<'_, f64>) -> Mat<f64> {
        Mat::from_fn(v.ncols(), w.ncols(), |j, l| {
            (0..v.nrows()).step_by(CHUNK).fold(0.0, |total, r0| {
                let rows = r0..(r0 + CHUNK).min(v.nrows());
                total + rows.fold(0.0, |s, i| v[(i, j)].mul_add(w[(i, l)], s))
            })
        })
    }

    /// Both products against the textbook loops with the same summation order, for block widths
    /// that exercise every row width (8, 16, 24, and groups past 24), basis widths that leave a
    /// remainder panel, and row counts that leave a partial chunk: the results must agree bit
    /// for bit, because each entry is the same chain of fused multiply–adds.
    #[test]
    fn products_match_the_textbook_loops_bit_for_bit() {
        let mut rng = crate::rng::SplitMix64::new(7);
        for &(n, jn, b) in &[
            (5000, 21, 8),
            (4097, 19, 3),
            (2049, 13, 16),
            (3000, 9, 11),
            (2100, 10, 24),
            (1000, 7, 30),
        ] {
            let v = Mat::<f64>::from_fn(n, jn, |_, _| rng.next_signed());
            let w = Mat::<f64>::from_fn(n, b, |_, _| rng.next_signed());
            let mut c = Mat::<f64>::zeros(jn, b);
            t_product(c.as_mut(), v.as_ref(), w.as_ref(), None);
            let want = reference_t(v.as_ref(), w.as_ref());
            for j in 0..jn {
                for l in 0..b {
                    assert_eq!(
                        c[(j, l)].to_bits(),
                        want[(j, l)].to_bits(),
                        "C[{j},{l}] n={n} b={b}"
                    );
                }
            }
            // With a diagonal scale: the chunk copy forms `d w` (one rounding), then the same sums.
            let d: Vec<f64> = (0..n).map(|_| 0.5 + rng.next_signed().abs()).collect();
            let dw = Mat::<f64>::from_fn(n, b, |i, l| d[i] * w[(i, l)]);
            let mut cd = Mat::<f64>::zeros(jn, b);
            t_product(cd.as_mut(), v.as_ref(), w.as_ref(), Some(&d));
            let want_d = reference_t(v.as_ref(), dw.as_ref());
            for j in 0..jn {
                for l in 0..b {
                    assert_eq!(cd[(j, l)].to_bits(), want_d[(j, l)].to_bits(), "DC[{j},{l}] b={b}");
                }
            }
            let mut w2 = w.clone();
            sub_product(w2.as_mut(), v.as_ref(), c.as_ref());
            for i in 0..n {
                for l in 0..b {
                    let want = (0..jn).fold(w[(i, l)], |x, j| (-v[(i, j)]).mul_add(c[(j, l)], x));
                    assert_eq!(w2[(i, l)].to_bits(), want.to_bits(), "W[{i},{l}] n={n} b={b}");
                }
            }
        }
    }

    /// The fused sweep gives the bits of its two passes: `Q −= V D` by [`sub_product`], then
    /// `[V Q]ᵀ S W` by [`t_product`], for every row width and a partial chunk.
    #[test]
    fn fused_sweep_matches_its_two_passes_bit_for_bit() {
        let mut rng = crate::rng::SplitMix64::new(11);
        for &(n, jn, b) in &[(5000, 21, 8), (4097, 19, 3), (2049, 13, 16), (2100, 10, 24)] {
            let v = Mat::<f64>::from_fn(n, jn, |_, _| rng.next_signed());
            let q = Mat::<f64>::from_fn(n, b, |_, _| rng.next_signed());
            let d = Mat::<f64>::from_fn(jn, b, |_, _| 1e-3 * rng.next_signed());
            let w = Mat::<f64>::from_fn(n, b, |_, _| rng.next_signed());
            let s: Vec<f64> = (0..n).map(|_| 0.5 + rng.next_signed().abs()).collect();
            for scale in [None, Some(s.as_slice())] {
                let mut q2 = q.clone();
                sub_product(q2.as_mut(), v.as_ref(), d.as_ref());
                let vq = Mat::<f64>::from_fn(n, jn + b, |i, j| {
                    if j < jn { v[(i, j)] } else { q2[(i, j - jn)] }
                });
                let mut want = Mat::<f64>::zeros(jn + b, b);
                t_product(want.as_mut(), vq.as_ref(), w.as_ref(), scale);
                let mut q1 = q.clone();
                let mut got = Mat::<f64>::zeros(jn + b, b);
                fused_product(got.as_mut(), v.as_ref(), q1.as_mut(), d.as_ref(), w.as_ref(), scale);
                for l in 0..b {
                    for i in 0..n {
                        assert_eq!(q1[(i, l)].to_bits(), q2[(i, l)].to_bits(), "Q[{i},{l}] b={b}");
                    }
                    for j in 0..jn + b {
                        assert_eq!(
                            got[(j, l)].to_bits(),
                            want[(j, l)].to_bits(),
                            "C[{j},{l}] b={b}"
                        );
                    }
                }
            }
        }
    }

    /// One chunk of the fused sweep through every SIMD level this CPU offers gives the same bits.
    #[test]
    fn every_simd_level_gives_the_same_bits_in_the_fused_sweep() {
        fn run<S: pulp::Simd, const RW: usize>(
            simd: S,
            v: &[&[f64]],
            z: &[[f64; RW]],
        ) -> (Vec<[f64; RW]>, Vec<[f64; RW]>) {
            let mut qrows: Vec<[f64; RW]> = z.iter().map(|r| r.map(|x| 0.5 - x)).collect();
            let mut acc: Vec<[f64; RW]> = vec![[0.0; RW]; v.len()];
            let mut dcoef: Vec<[f64; RW]> = (0..v.len())
                .map(|j| std::array::from_fn(|l| 0.125 * (j + 2 * l) as f64 - 1.0))
                .collect();
            simd.vectorize(Fused {
                v,
                r0: 3,
                wrows: z,
                qrows: &mut qrows,
                acc: &mut acc,
                dcoef: &mut dcoef,
            });
            (qrows, acc)
        }
        fn check<const RW: usize>() {
            let mut rng = crate::rng::SplitMix64::new(RW as u64 + 1);
            let cols: Vec<Vec<f64>> =
                (0..11).map(|_| (0..503).map(|_| rng.next_signed()).collect()).collect();
            let v: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
            let z: Vec<[f64; RW]> =
                (0..500).map(|_| std::array::from_fn(|_| rng.next_signed())).collect();
            let want = run(pulp::Scalar::new(), &v, &z);
            #[cfg(target_arch = "x86_64")]
            {
                if let Some(s) = pulp::x86::V3::try_new() {
                    assert!(run(s, &v, &z) == want, "AVX2, RW = {RW}");
                }
                if let Some(s) = pulp::x86::V4::try_new() {
                    assert!(run(s, &v, &z) == want, "AVX-512, RW = {RW}");
                }
            }
        }
        check::<8>();
        check::<16>();
        check::<24>();
    }

    /// One chunk through every SIMD level this CPU offers (scalar, AVX2, AVX-512) gives the same
    /// bits: the accumulation order does not depend on the vector width.
    #[test]
    fn every_simd_level_gives_the_same_bits() {
        fn run<S: pulp::Simd, const RW: usize>(
            simd: S,
            v: &[&[f64]],
            z: &[[f64; RW]],
            sub: bool,
        ) -> Vec<[f64; RW]> {
            let mut rows = z.to_vec();
            let mut coef: Vec<[f64; RW]> = (0..v.len())
                .map(|j| std::array::from_fn(|l| 0.25 * (j + l) as f64 - 1.0))
                .collect();
            simd.vectorize(Chunk { v, r0: 3, rows: &mut rows, coef: &mut coef, sub });
            if sub { rows } else { coef }
        }
        fn check<const RW: usize>() {
            let mut rng = crate::rng::SplitMix64::new(RW as u64);
            let cols: Vec<Vec<f64>> =
                (0..11).map(|_| (0..503).map(|_| rng.next_signed()).collect()).collect();
            let v: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
            let z: Vec<[f64; RW]> =
                (0..500).map(|_| std::array::from_fn(|_| rng.next_signed())).collect();
            for sub in [false, true] {
                let want = run(pulp::Scalar::new(), &v, &z, sub);
                #[cfg(target_arch = "x86_64")]
                {
                    if let Some(s) = pulp::x86::V3::try_new() {
                        assert_eq!(run(s, &v, &z, sub), want, "AVX2, RW = {RW}, sub = {sub}");
                    }
                    if let Some(s) = pulp::x86::V4::try_new() {
                        assert_eq!(run(s, &v, &z, sub), want, "AVX-512, RW = {RW}, sub = {sub}");
                    }
                }
            }
        }
        check::<8>();
        check::<16>();
        check::<24>();
    }
}
