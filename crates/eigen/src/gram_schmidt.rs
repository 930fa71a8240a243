//! Block classical Gram–Schmidt in the M-inner product for block Lanczos: `W −= V (Vᵀ M W)`
//! against the basis `V` (two full passes; the block steps of a Lanczos cycle remove their local
//! recurrence and defer the full pass's update instead, `super::deferred`), and the
//! M-orthonormalisation of a block (Cholesky QR twice, with a
//! deflating modified Gram–Schmidt fallback). The tall-skinny products (`super::tall_skinny`)
//! run over two fixed halves of the rows, so their rounding does not depend on the thread
//! count.

use super::mass::{Mass, col, col_mut};
use super::side_by_side;
use super::tall_skinny::{sub_product, t_product};
use crate::rng::SplitMix64;
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

/// Rows below which the Gram–Schmidt products stay on one thread (a thread start costs about
/// as much as a product over this many rows of a 100-column basis).
pub(super) const PAR_MIN_ROWS: usize = 8192;

/// `C = Vᵀ W` as the sum of the products over the top and the bottom half of the rows, in that
/// order, whatever the thread count (so the result does not depend on it); the halves run on
/// two threads when `par` has two and there are at least [`PAR_MIN_ROWS`] rows. The products are
/// bound by reading `V` (memory bandwidth; measurements: docs/spectral.md).
/// With `scale`, `C = Vᵀ diag(scale) W`.
pub(super) fn tall_skinny_t(
    mut c: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    scale: Option<&[f64]>,
    par: Par,
) {
    let n = v.nrows();
    let h = n / 2;
    let (vt, vb) = (v.subrows(0, h), v.subrows(h, n - h));
    let (wt, wb) = (w.subrows(0, h), w.subrows(h, n - h));
    let (st, sb) = (scale.map(|s| &s[..h]), scale.map(|s| &s[h..]));
    let mut cb = Mat::<f64>::zeros(c.nrows(), c.ncols());
    let threads = par.degree() >= 2 && n >= PAR_MIN_ROWS;
    side_by_side(
        threads,
        || t_product(c.as_mut(), vt, wt, st),
        || t_product(cb.as_mut(), vb, wb, sb),
    );
    for j in 0..c.ncols() {
        for i in 0..c.nrows() {
            c[(i, j)] += cb[(i, j)];
        }
    }
}

/// `W −= V C` over the two halves of the rows, as in [`tall_skinny_t`] (on two threads when
/// `par` has two and there are at least [`PAR_MIN_ROWS`] rows; the same products either way).
pub(super) fn tall_skinny_sub(
    w: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    par: Par,
) {
    let n = v.nrows();
    let h = n / 2;
    let (wt, wb) = w.split_at_row_mut(h);
    side_by_side(
        par.degree() >= 2 && n >= PAR_MIN_ROWS,
        || sub_product(wt, v.subrows(0, h), c),
        || sub_product(wb, v.subrows(h, n - h), c),
    );
}

/// How the products apply M to `X`: a diagonal M as the products' row scale (no `MX` pass over
/// the block), a sparse one by one product `M X` into `mx`.
pub(super) fn mass_split<'a>(
    x: MatRef<'a, f64>,
    m: &Mass<'a>,
    mx: &'a mut Mat<f64>,
) -> (Option<&'a [f64]>, MatRef<'a, f64>) {
    match m {
        Mass::Diagonal(d) => (Some(*d), x),
        Mass::Sparse(_) => {
            m.apply(x, mx.as_mut());
            (None, mx.as_ref())
        }
    }
}

/// `W ← W R` for a small `R` (b × b), on one thread.
pub(super) fn times_right(w: &mut Mat<f64>, r: MatRef<'_, f64>) {
    let mut x = Mat::<f64>::zeros(w.nrows(), r.ncols());
    matmul(x.as_mut(), Accum::Replace, w.as_ref(), r, 1.0, Par::Seq);
    w.copy_from(&x);
}

/// Block classical Gram–Schmidt in the M-inner product, `W −= V (Vᵀ M W)`, returning the
/// accumulated coefficients `Vᵀ M W` (the new column block of `T`): two full passes ("twice is
/// enough"). Used where the block has no known recurrence (the first step of a Lanczos cycle,
/// which couples to every kept vector; fresh random vectors) and on the immediate path of
/// `super::deferred`; the other block steps remove their local recurrence first and defer
/// the full pass's update (`super::deferred`).
pub(crate) fn orthogonalize_against(
    v: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    m: &Mass<'_>,
    mw: &mut Mat<f64>,
    par: Par,
) -> Mat<f64> {
    let b = w.ncols();
    let nb = v.ncols();
    let mut h = Mat::<f64>::zeros(nb, b);
    for _ in 0..2 {
        let mut c = Mat::<f64>::zeros(nb, b);
        let (scale, x) = mass_split(w.as_ref(), m, mw);
        tall_skinny_t(c.as_mut(), v, x, scale, par);
        tall_skinny_sub(w.as_mut(), v, c.as_ref(), par);
        for j in 0..b {
            for i in 0..nb {
                h[(i, j)] += c[(i, j)];
            }
        }
    }
    h
}

/// M-orthonormalise the columns of `W`, returning `R` with `W_in = W_out R`.
///
/// Fast path: Cholesky QR twice in the M-inner product (CholQR2: `G = Wᵀ M W = LLᵀ`,
/// `W ← W L⁻ᵀ`, twice; BLAS-3), accepted when `G` is well conditioned (smallest pivot above
/// `10⁻⁶` of the largest, so the first pass loses at most about half the digits, which the
/// second restores). Otherwise column-wise modified Gram–Schmidt with reorthogonalisation, where a
/// column that keeps less than `10⁻¹⁰` of its M-norm is dependent and is replaced by a random
/// vector orthogonal to `V` and the block, with a zero diagonal entry in `R` (deflation: the
/// Krylov space is exhausted).
pub(crate) fn orthonormalize_block(
    v: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    m: &Mass<'_>,
    rng: &mut SplitMix64,
) -> Mat<f64> {
    if let Some(r) = chol_qr2(w, m) {
        return r;
    }
    mgs_with_deflation(v, w, m, rng)
}

/// Cholesky QR twice (see [`orthonormalize_block`]): `W ← W R⁻¹`, returning `R`; `None`, with
/// `W` as it came (up to the rounding of undoing a first pass), when a Gram matrix is too badly
/// conditioned.
pub(super) fn chol_qr2(w: &mut Mat<f64>, m: &Mass<'_>) -> Option<Mat<f64>> {
    // One thread, so the rounding does not depend on how faer threads the Gram product (it
    // gave the same bits on two threads when measured, but nothing in faer promises it); the
    // block is n × b with b ≈ 8, cheap.
    let par = Par::Seq;
    let b = w.ncols();
    let mut r_total = Mat::<f64>::identity(b, b);
    let mut mw = match m {
        Mass::Diagonal(_) => Mat::<f64>::zeros(0, 0),
        Mass::Sparse(_) => Mat::<f64>::zeros(w.nrows(), b),
    };
    for pass in 0..2 {
        // A failed second pass gives `W` back as it came (`W_in = W R₁`).
        let restore = |w: &mut Mat<f64>, r: &Mat<f64>| {
            if pass == 1 {
                times_right(w, r.as_ref());
            }
        };
        let mut g = Mat::<f64>::zeros(b, b);
        match m {
            // A diagonal M inside the product (no `MW` pass over the block).
            Mass::Diagonal(d) => t_product(g.as_mut(), w.as_ref(), w.as_ref(), Some(d)),
            Mass::Sparse(_) => {
                m.apply(w.as_ref(), mw.as_mut());
                matmul(g.as_mut(), Accum::Replace, w.as_ref().transpose(), mw.as_ref(), 1.0, par);
            }
        }
        let g = Mat::<f64>::from_fn(b, b, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
        let Ok(llt) = g.llt(Side::Lower) else {
            restore(w, &r_total);
            return None;
        };
        let l = llt.L();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..b {
            lo = lo.min(l[(i, i)]);
            hi = hi.max(l[(i, i)]);
        }
        // NaN pivots also fail this test.
        if lo.is_nan() || lo <= 1e-6 * hi {
            restore(w, &r_total);
            return None;
        }
        // W ← W L⁻ᵀ  ⇔  Wᵀ ← L⁻¹ Wᵀ.
        solve_lower_triangular_in_place(l, w.as_mut().transpose_mut(), par);
        let rt = l.transpose().to_owned();
        let mut nr = Mat::<f64>::zeros(b, b);
        matmul(nr.as_mut(), Accum::Replace, rt.as_ref(), r_total.as_ref(), 1.0, par);
        r_total = nr;
    }
    Some(r_total)
}

fn mgs_with_deflation(
    v: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    m: &Mass<'_>,
    rng: &mut SplitMix64,
) -> Mat<f64> {
    let b = w.ncols();
    let n = w.nrows();
    let mut r = Mat::<f64>::zeros(b, b);
    let mut mq = Mat::<f64>::zeros(n, b);
    for j in 0..b {
        let mut dependent = false;
        for _attempt in 0..4 {
            m.apply(w.as_ref().subcols(j, 1), mq.as_mut().subcols_mut(j, 1));
            let norm0 = dot(col(w.as_ref(), j), col(mq.as_ref(), j)).max(0.0).sqrt();
            for _pass in 0..2 {
                for l in 0..j {
                    let c = dot(col(mq.as_ref(), l), col(w.as_ref(), j));
                    if !dependent {
                        r[(l, j)] += c;
                    }
                    let (ql, mut wj) = (w.as_ref().col(l).to_owned(), w.as_mut().col_mut(j));
                    for i in 0..n {
                        wj[i] -= c * ql[i];
                    }
                }
            }
            m.apply(w.as_ref().subcols(j, 1), mq.as_mut().subcols_mut(j, 1));
            let norm = dot(col(w.as_ref(), j), col(mq.as_ref(), j)).max(0.0).sqrt();
            if norm > 1e-10 * norm0 && norm > 0.0 {
                if !dependent {
                    r[(j, j)] = norm;
                }
                col_mut(w.as_mut(), j).iter_mut().for_each(|x| *x /= norm);
                col_mut(mq.as_mut(), j).iter_mut().for_each(|x| *x /= norm);
                break;
            }
            dependent = true;
            let mut fresh = Mat::<f64>::from_fn(n, 1, |_, _| rng.next_signed());
            let mut mcol = Mat::<f64>::zeros(n, 1);
            orthogonalize_against(v, &mut fresh, m, &mut mcol, Par::Seq);
            w.as_mut().subcols_mut(j, 1).copy_from(&fresh);
        }
    }
    r
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
