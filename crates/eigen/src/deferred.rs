//! Block Gram–Schmidt for block Lanczos with the full pass's update deferred by one step, so
//! that the basis is read once per block step instead of twice.
//!
//! A block step of full reorthogonalisation (`super::gram_schmidt`) reads the basis `V` twice:
//! once for the projection `C = Vᵀ M W`, once for the update `W −= V C`. Both are bound by
//! memory bandwidth. Here the new block is M-orthonormalised (Cholesky QR) *before* its
//! update, stored as `Q″`, and used as it is for the next solve; the correction
//! `Q = Q″ − V D` is applied during the next step's projection, in the same sweep over `V`
//! (`super::tall_skinny::fused_product`). Everything the correction changes is kept exact in
//! the bookkeeping:
//!
//! - Cholesky QR gives `W_loc = Q′ R′`; with `G′ = Vᵀ M Q′` (the sweep) the corrected block
//!   `Q = (W_loc − V G′R′) R⁻¹` has `RᵀR = R′ᵀ(I − G′ᵀG′)R′`, so `R = L_zᵀ R′` with
//!   `I − G′ᵀG′ = L_z L_zᵀ`, and `Q = Q″ − V D` with `Q″ = Q′ L_z⁻ᵀ`, `D = G′ L_z⁻ᵀ`.
//! - The next solve sees `Q″ = Q + V D`, so `A Q″ = A Q + V T D` (the Lanczos relation
//!   `A V = V T + …` for the older columns), and the recorded column of `T` for `Q` is
//!   `G + H_loc + D H_b − T D` (`G = G′R′` the full projection, `H_loc` the local pass's
//!   coefficients, `H_b` those along `Q″`).
//! - `A` amplifies the components `V D` along low modes (large θ) by up to `θ_max/θ`, so `D`
//!   grows from step to step; when the predicted `‖T D‖` passes [`JUNK_MAX`] of the block's
//!   scale the correction is applied at once (one extra read) and the next block starts clean.
//!   A block that would lose more than half its norm to the projection (`I − G′ᵀG′` with a
//!   pivot below `1/√2`), or whose Cholesky QR fails, takes the immediate path instead: the
//!   update applied, two full passes, and the deflating orthonormalisation of
//!   `super::gram_schmidt`.

use super::gram_schmidt::{
    PAR_MIN_ROWS, chol_qr2, mass_split, orthogonalize_against, orthonormalize_block,
    tall_skinny_sub, tall_skinny_t, times_right,
};
use super::mass::Mass;
use super::side_by_side;
use super::tall_skinny::fused_product;
use crate::rng::SplitMix64;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, MatMut, MatRef, Par, Side};

/// Largest predicted `‖T D‖` (max norm), relative to the largest entry of the block's coupling
/// `R`, at which the next solve may run on the uncorrected block `Q″ = Q + V D`.
///
/// The pending components grow about 100× per step, so a larger bound gains little (bounds
/// from 10⁻⁸ to 10⁻¹ gave the same solves and residuals; measurements: docs/spectral.md). 10⁻²
/// keeps the uncorrected block within a part in a hundred of the corrected one, so the solve's
/// rounding, relative to the whole block, stays at the level of the corrected block's.
pub(crate) const JUNK_MAX: f64 = 1e-2;

/// The correction pending on the newest stored block: `Q = Q″ − V[:, ..d.nrows()] D`.
pub(crate) struct Pending {
    pub d: Mat<f64>,
}

/// One block step's orthogonalisation result: the new column block of `T` (rows `0..basis`),
/// the coupling `R` of the new block (`T[basis.., act..]`), and the correction left pending on
/// the new block, stored in `V[:, basis..basis + b]`.
pub(crate) struct Step {
    pub h: Mat<f64>,
    pub r: Mat<f64>,
    pub pending: Option<Pending>,
}

/// `T[0..act + b, 0..act] · D` for a pending `D` (rows `0..act`): `T` as the Lanczos relation of
/// the columns `0..act` sees it — the stored upper triangle, its mirror below it, and the stored
/// coupling block of the newest block (rows `act..`), whose mirror is not written yet — by
/// columns of the stored triangle (contiguous), with `D` and the result held by rows: the upper
/// part `t[i, c]` (i ≤ c) adds `t[i, c] D[c]` to row `i`, its mirror adds `Σ_{i<c} t[i, c] D[i]`
/// to row `c`, and the newest coupling block `t[act.., act − b..]` its products.
pub(crate) fn t_times(t: &Mat<f64>, act: usize, b: usize, d: MatRef<'_, f64>) -> Mat<f64> {
    let (rows, nd) = (act + b, d.ncols());
    // D and the result by rows (nd consecutive values), so the inner loops run over the
    // columns of D.
    let dr: Vec<f64> = (0..act * nd).map(|k| d[(k / nd, k % nd)]).collect();
    let mut o = vec![0.0f64; rows * nd];
    let mut acc = vec![0.0f64; nd];
    for c in 0..act {
        let tc = &super::mass::col(t.as_ref(), c)[..rows];
        let dc = &dr[c * nd..(c + 1) * nd];
        // Upper part of column c (rows 0..=c) times D[c].
        for (oi, &x) in o.chunks_exact_mut(nd).zip(&tc[..=c]) {
            for (y, &dl) in oi.iter_mut().zip(dc) {
                *y += x * dl;
            }
        }
        // Row c below the diagonal is the mirror of column c above it: o[c] += Σ_{i<c} t[i, c] D[i].
        acc.fill(0.0);
        for (di, &x) in dr.chunks_exact(nd).zip(&tc[..c]) {
            for (a, &dl) in acc.iter_mut().zip(di) {
                *a += x * dl;
            }
        }
        for (y, a) in o[c * nd..(c + 1) * nd].iter_mut().zip(&acc) {
            *y += a;
        }
        // The coupling block of the newest block.
        if c + b >= act {
            for i in act..rows {
                for (y, &dl) in o[i * nd..(i + 1) * nd].iter_mut().zip(dc) {
                    *y += tc[i] * dl;
                }
            }
        }
    }
    Mat::<f64>::from_fn(rows, nd, |i, l| o[i * nd + l])
}

fn max_abs(x: MatRef<'_, f64>) -> f64 {
    let mut m = 0.0f64;
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            m = m.max(x[(i, j)].abs());
        }
    }
    m
}

/// Whether the pending correction must be applied before the next solve: `‖T D‖` against the
/// newest coupling block `R = T[act.., act − b..act]`.
pub(crate) fn too_much_junk(td: &Mat<f64>, t: &Mat<f64>, act: usize, b: usize) -> bool {
    let r = t.as_ref().submatrix(act, act - b, b, b);
    max_abs(td.as_ref()) > JUNK_MAX * max_abs(r)
}

/// Apply a pending correction in place: `V[:, act..act + b] −= V[:, 0..act] D`.
pub(crate) fn correct(v: MatMut<'_, f64>, act: usize, b: usize, d: MatRef<'_, f64>, par: Par) {
    let (head, tail) = v.split_at_col_mut(act);
    tall_skinny_sub(tail.subcols_mut(0, b), head.as_ref(), d, par);
}

/// One read of `V[:, 0..act]` for both: the pending correction of the stored block
/// (`V[:, act..act + b] −= V[:, 0..act] D`) and the projection `C = V[:, 0..act + b]ᵀ M X` onto
/// the corrected basis. Over the two fixed halves of the rows, as the other products
/// (`super::gram_schmidt`), on two threads when `par` has two.
fn correct_and_project(
    v: MatMut<'_, f64>,
    act: usize,
    d: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
    m: &Mass<'_>,
    mx: &mut Mat<f64>,
    par: Par,
) -> Mat<f64> {
    let (n, b) = (x.nrows(), x.ncols());
    let (scale, x) = mass_split(x, m, mx);
    let h = n / 2;
    let (head, tail) = v.split_at_col_mut(act);
    let q = tail.subcols_mut(0, b);
    let (qt, qb) = q.split_at_row_mut(h);
    let (vt, vb) = (head.as_ref().subrows(0, h), head.as_ref().subrows(h, n - h));
    let (xt, xb) = (x.subrows(0, h), x.subrows(h, n - h));
    let (st, sb) = (scale.map(|s| &s[..h]), scale.map(|s| &s[h..]));
    let mut ct = Mat::<f64>::zeros(act + b, b);
    let mut cb = Mat::<f64>::zeros(act + b, b);
    side_by_side(
        par.degree() >= 2 && n >= PAR_MIN_ROWS,
        || fused_product(ct.as_mut(), vt, qt, d, xt, st),
        || fused_product(cb.as_mut(), vb, qb, d, xb, sb),
    );
    for j in 0..b {
        for i in 0..act + b {
            ct[(i, j)] += cb[(i, j)];
        }
    }
    ct
}

/// `C = Vᵀ M X` (`mx` receives `M X` for a sparse M).
fn project(
    vs: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
    m: &Mass<'_>,
    mx: &mut Mat<f64>,
    par: Par,
) -> Mat<f64> {
    let mut c = Mat::<f64>::zeros(vs.ncols(), x.ncols());
    let (scale, x) = mass_split(x, m, mx);
    tall_skinny_t(c.as_mut(), vs, x, scale, par);
    c
}

/// One block step after the first of a cycle. `v` holds the corrected columns `0..act`, the
/// previous block at `act..act + b` (as `Q″` when `pending`), and receives the new block at
/// `act + b..`; `w` holds `A Q″` (the solve of the stored previous block); `td = T D` for the
/// pending `D` ([`t_times`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn step(
    mut v: MatMut<'_, f64>,
    act: usize,
    w: &mut Mat<f64>,
    m: &Mass<'_>,
    mw: &mut Mat<f64>,
    pending: Option<(Pending, Mat<f64>)>,
    par: Par,
    rng: &mut SplitMix64,
) -> Step {
    let b = w.ncols();
    let basis = act + b;
    // Local pass against the previous block and the stored one (`Q″`).
    let vl = v.as_ref().subcols(act - b, 2 * b);
    let c_loc = project(vl, w.as_ref(), m, mw, par);
    tall_skinny_sub(w.as_mut(), vl, c_loc.as_ref(), par);
    let mut h = Mat::<f64>::zeros(basis, b);
    for j in 0..b {
        for i in 0..2 * b {
            h[(act - b + i, j)] = c_loc[(i, j)];
        }
    }
    // Bookkeeping of the pending correction: `A Q = A Q″ − T D`, and `Q″ H_b = Q H_b + V D H_b`.
    if let Some((p, td)) = &pending {
        for j in 0..b {
            for i in 0..basis {
                h[(i, j)] -= td[(i, j)];
            }
            for i in 0..act {
                let mut x = 0.0;
                for l in 0..b {
                    x += p.d[(i, l)] * c_loc[(b + l, j)];
                }
                h[(i, j)] += x;
            }
        }
    }
    // `W_loc` stays recoverable for the immediate path: a failed Cholesky QR leaves it as it
    // came, and after a successful one it is `Q′ R′`.
    let mut q1r1: Option<Mat<f64>> = None;
    let deferred = (|| {
        let r1 = chol_qr2(w, m)?;
        q1r1 = Some(r1.clone());
        let g1 = match &pending {
            Some((p, _)) => {
                correct_and_project(v.as_mut(), act, p.d.as_ref(), w.as_ref(), m, mw, par)
            }
            None => project(v.as_ref().subcols(0, basis), w.as_ref(), m, mw, par),
        };
        // I − G′ᵀG′ = L_z L_zᵀ.
        let mut z = Mat::<f64>::identity(b, b);
        for i in 0..b {
            for j in 0..b {
                let mut x = 0.0;
                for k in 0..basis {
                    x += g1[(k, i)] * g1[(k, j)];
                }
                z[(i, j)] -= x;
            }
        }
        let llt = z.llt(Side::Lower).ok()?;
        let lz = llt.L().to_owned();
        let lo = (0..b).map(|i| lz[(i, i)]).fold(f64::INFINITY, f64::min);
        if lo.is_nan() || lo * lo < 0.5 {
            return None;
        }
        Some((r1, g1, lz))
    })();
    match deferred {
        Some((r1, g1, lz)) => {
            // G = G′ R′ enters T; R = L_zᵀ R′; Q″ = Q′ L_z⁻ᵀ; D = G′ L_z⁻ᵀ.
            for j in 0..b {
                for i in 0..basis {
                    let mut x = 0.0;
                    for l in 0..=j {
                        x += g1[(i, l)] * r1[(l, j)];
                    }
                    h[(i, j)] += x;
                }
            }
            let mut r = Mat::<f64>::zeros(b, b);
            for i in 0..b {
                for j in i..b {
                    let mut x = 0.0;
                    for l in i..=j {
                        x += lz[(l, i)] * r1[(l, j)];
                    }
                    r[(i, j)] = x;
                }
            }
            solve_lower_triangular_in_place(lz.as_ref(), w.as_mut().transpose_mut(), Par::Seq);
            let mut dt = g1.transpose().to_owned();
            solve_lower_triangular_in_place(lz.as_ref(), dt.as_mut(), Par::Seq);
            Step { h, r, pending: Some(Pending { d: dt.transpose().to_owned() }) }
        }
        None => {
            // The immediate path: the stored previous block corrected, two full passes, then
            // the block's orthonormalisation with deflation.
            // The deferred path corrected the stored block right after a successful Cholesky QR.
            match &q1r1 {
                Some(r1) => times_right(w, r1.as_ref()),
                None => {
                    if let Some((p, _)) = &pending {
                        correct(v.as_mut(), act, b, p.d.as_ref(), par);
                    }
                }
            }
            let vs = v.as_ref().subcols(0, basis);
            let c = orthogonalize_against(vs, w, m, mw, par);
            for j in 0..b {
                for i in 0..basis {
                    h[(i, j)] += c[(i, j)];
                }
            }
            let r = orthonormalize_block(vs, w, m, rng);
            Step { h, r, pending: None }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both paths of [`step`] (without a pending correction on the stored block): the input
    /// block is `W = V h + Q R` with `Q = Q″ − V D` M-orthonormal and M-orthogonal to `V`. A
    /// random block takes the deferred path; one almost inside `span V` loses nearly all its
    /// norm to the projection and takes the immediate path.
    #[test]
    fn both_paths_keep_the_block_relation() {
        let mut rng = SplitMix64::new(5);
        let (n, act, b) = (3000, 16, 8);
        let mass: Vec<f64> = (0..n).map(|_| 0.5 + rng.next_signed().abs()).collect();
        let m = Mass::Diagonal(&mass);
        let mut v = Mat::<f64>::zeros(n, act + 2 * b);
        for c in (0..act + b).step_by(b) {
            let mut blk = Mat::<f64>::from_fn(n, b, |_, _| rng.next_signed());
            let mut mw = Mat::<f64>::zeros(n, b);
            orthogonalize_against(v.as_ref().subcols(0, c), &mut blk, &m, &mut mw, Par::Seq);
            orthonormalize_block(v.as_ref().subcols(0, c), &mut blk, &m, &mut rng);
            v.as_mut().subcols_mut(c, b).copy_from(&blk);
        }
        let basis = act + b;
        let mix = Mat::<f64>::from_fn(basis, b, |_, _| rng.next_signed());
        for (near, deferred_expected) in [(1.0, true), (1e-9, false)] {
            let mut w = Mat::<f64>::from_fn(n, b, |_, _| near * rng.next_signed());
            let vm = v.as_ref().subcols(0, basis) * &mix;
            w += &vm;
            let w_in = w.clone();
            let mut vv = v.clone();
            let mut mw = Mat::<f64>::zeros(n, b);
            let st = step(vv.as_mut(), act, &mut w, &m, &mut mw, None, Par::Seq, &mut rng);
            assert_eq!(st.pending.is_some(), deferred_expected, "path for near = {near}");
            if let Some(p) = &st.pending {
                let vd = v.as_ref().subcols(0, basis) * &p.d;
                w -= &vd;
            }
            // W_in = V h + Q R.
            let back = v.as_ref().subcols(0, basis) * &st.h + &w * &st.r;
            let err = (0..b)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| (back[(i, j)] - w_in[(i, j)]).abs())
                .fold(0.0, f64::max);
            // Entries are O(1) sums over 24 basis columns: rounding leaves about 1e-14.
            assert!(err < 1e-12, "relation error {err:e} (near = {near})");
            // Q is M-orthonormal and M-orthogonal to V.
            let all = Mat::<f64>::from_fn(n, basis + b, |i, j| {
                if j < basis { v[(i, j)] } else { w[(i, j - basis)] }
            });
            for i in 0..basis + b {
                for j in basis..basis + b {
                    let g: f64 = (0..n).map(|r| all[(r, i)] * mass[r] * all[(r, j)]).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    // A Gram entry is a sum of n = 3000 products: rounding leaves about 1e-14.
                    assert!((g - want).abs() < 1e-12, "Gram ({i}, {j}) = {g:e} (near = {near})");
                }
            }
        }
    }

    /// [`t_times`] against the entrywise definition of the matrix it multiplies.
    #[test]
    fn t_times_matches_the_entrywise_definition() {
        let mut rng = SplitMix64::new(3);
        let (act, b) = (37, 5);
        let size = act + 2 * b;
        let t = Mat::<f64>::from_fn(size, size, |_, _| rng.next_signed());
        let d = Mat::<f64>::from_fn(act, 3, |_, _| rng.next_signed());
        let entry = |i: usize, c: usize| {
            if i <= c {
                t[(i, c)]
            } else if i >= act {
                // Only the coupling block of the newest block is stored below the diagonal.
                if c + b >= act { t[(i, c)] } else { 0.0 }
            } else {
                t[(c, i)]
            }
        };
        let got = t_times(&t, act, b, d.as_ref());
        for l in 0..d.ncols() {
            for i in 0..act + b {
                let want: f64 = (0..act).map(|c| entry(i, c) * d[(c, l)]).sum();
                assert!((got[(i, l)] - want).abs() <= 1e-13 * (1.0 + want.abs()), "({i}, {l})");
            }
        }
    }
}
