//! Block thick-restart Lanczos on the shift-and-invert operator `A = (K − σM)⁻¹ M`, which is
//! self-adjoint in the M-inner product and has eigenvalues `θ = 1/(λ − σ)`.
//!
//! With σ below the spectrum every θ is positive and the largest θ are the lowest λ; with σ
//! inside the spectrum (spectrum slicing) the largest |θ| are the eigenvalues nearest σ.
//! - Block expansion: `W = A X` for a block `X` of `b` vectors (one multi-right-hand-side solve),
//!   then full reorthogonalisation against the whole basis in the M-inner product, two passes of
//!   block classical Gram–Schmidt (BLAS-3: `C = Vᵀ(MW)`, `W −= VC`), then an M-orthonormalisation
//!   inside the block with deflation (a dependent column is replaced by a fresh random vector).
//! - Rayleigh–Ritz on the projected matrix `T = VᵀMAV` (dense, size ≤ `m_max`).
//! - Thick restart (Wu & Simon 2000; block form as in Zhou & Saad 2008): keep the `keep` best Ritz
//!   vectors and the residual block, so `T` restarts as `diag(θ)` plus the coupling.
//! - The Ritz residual of pair `i` is `‖R_last y_i(last block)‖`, exact in the M-norm.
//! - Convergence is tested inside a cycle too, at an interval that keeps the dense
//!   Rayleigh–Ritz cheap against the block steps (`check_interval`), so a run stops at the
//!   block where the last wanted pair converges instead of at the end of a cycle.
//!
//! A block of `b` vectors recovers eigenvalue multiplicities up to `b` directly; completeness is
//! certified afterwards by an LDLᵀ inertia count (see `super::lowest_eigenpairs`).

use super::dense::symmetric_eigen;
use super::mass::{Mass, col, col_mut};
use crate::error::{Error, Result};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};
use mesh_core::Progress;
use mesh_core::rng::SplitMix64;
use std::time::Instant;

/// Parameters of one Lanczos run.
#[derive(Debug, Clone)]
pub(crate) struct LanczosParams {
    pub wanted: usize,
    pub block: usize,
    pub m_max: usize,
    pub tol: f64,
    /// Tolerance for the pairs past the strict ones (see [`Observer`]).
    pub loose_tol: f64,
    pub max_restarts: usize,
    pub seed: u64,
}

/// Output of one run: θ (descending) and Ritz vectors for the `wanted` largest θ, plus costs.
pub(crate) struct LanczosOut {
    pub theta: Vec<f64>,
    pub vectors: Mat<f64>,
    pub restarts: usize,
    pub stats: Costs,
}

/// Where the time went, in seconds, and operation counts.
#[derive(Debug, Clone, Default)]
pub(crate) struct Costs {
    pub solve_seconds: f64,
    pub solves: usize,
    pub ortho_seconds: f64,
    pub rayleigh_ritz_seconds: f64,
    pub restart_seconds: f64,
}

/// What a caller learns at every Rayleigh–Ritz step, and what it decides.
///
/// `observe(theta, relres)` receives the Ritz values θ (ordered by decreasing |θ|) and their
/// relative Ritz residuals `‖r_i‖ / |θ_i|`, and returns how many leading pairs must meet the
/// strict tolerance [`LanczosParams::tol`]; the remaining pairs up to `wanted` need only
/// [`LanczosParams::loose_tol`] (guard pairs that only locate a gap). The caller may also start
/// work of its own from these estimates (the speculative inertia certificate does).
pub(crate) type Observer<'a> = dyn FnMut(&[f64], &[f64]) -> usize + 'a;

/// Ritz pairs of the current projected matrix.
struct Ritz {
    theta: Vec<f64>,
    y: Mat<f64>,
    res: Vec<f64>,
}

/// Rayleigh–Ritz on the upper triangle of `T[0..act, 0..act]`; residuals from the coupling
/// block `T[act..act+b, act−b..act]`.
fn rayleigh_ritz(t: &Mat<f64>, act: usize, b: usize) -> Result<Ritz> {
    let s = Mat::<f64>::from_fn(act, act, |i, j| if i <= j { t[(i, j)] } else { t[(j, i)] });
    let (ev, u) = symmetric_eigen(s.as_ref(), "Rayleigh–Ritz")?;
    // Order by decreasing |θ| (nearest to σ first; for σ below the spectrum, lowest λ first).
    let mut order: Vec<usize> = (0..act).collect();
    order.sort_by(|&a, &b| ev[b].abs().total_cmp(&ev[a].abs()).then(a.cmp(&b)));
    let theta: Vec<f64> = order.iter().map(|&i| ev[i]).collect();
    let y = Mat::<f64>::from_fn(act, act, |i, j| u[(i, order[j])]);
    let rl = t.as_ref().submatrix(act, act - b, b, b);
    let res: Vec<f64> = (0..act)
        .map(|j| {
            let mut s2 = 0.0;
            for i in 0..b {
                let mut x = 0.0;
                for l in 0..b {
                    x += rl[(i, l)] * y[(act - b + l, j)];
                }
                s2 += x * x;
            }
            s2.sqrt()
        })
        .collect();
    Ok(Ritz { theta, y, res })
}

/// Block steps between convergence checks inside a cycle: a check (dense Rayleigh–Ritz, about
/// `9·act³` flops) is done when it costs at most a quarter of the block steps since the last one
/// (each at least `4·n·act·b` flops of Gram–Schmidt), so small Ritz spaces are checked after
/// every block. Deterministic: it depends on sizes only. Measured on the 41k icosphere
/// (`examples`-style probe, one thread): checking only at full spaces took 496 solves for 100
/// pairs and 1088 for 300; this interval 424 and 1000; a twelfth-of-a-step budget 960 for 300
/// pairs but 0.9 s of Rayleigh–Ritz.
fn check_interval(act: usize, n: usize, b: usize) -> usize {
    let act = act as f64;
    (9.0 * act * act / (n as f64 * b as f64)).ceil().max(1.0) as usize
}

pub(crate) fn run(
    solve: &dyn Fn(MatMut<'_, f64>),
    m: &Mass<'_>,
    p: &LanczosParams,
    par: Par,
    progress: &dyn Progress,
    observe: &mut Observer<'_>,
) -> Result<LanczosOut> {
    let n = m.n();
    let b = p.block;
    // Random start vectors and deflation replacements: uniform in [−1, 1).
    let mut rng = SplitMix64::new(p.seed);
    let mut v = Mat::<f64>::zeros(n, p.m_max + b);
    let mut t = Mat::<f64>::zeros(p.m_max + b, p.m_max + b);
    let mut costs = Costs::default();
    let mut mw = Mat::<f64>::zeros(n, b);

    // Start block: random, M-orthonormal.
    let mut w = Mat::<f64>::from_fn(n, b, |_, _| rng.next_signed());
    let t0 = Instant::now();
    orthonormalize_block(v.as_ref().subcols(0, 0), &mut w, m, &mut rng);
    costs.ortho_seconds += t0.elapsed().as_secs_f64();
    v.as_mut().subcols_mut(0, b).copy_from(&w);

    let mut act = 0usize;
    let mut restarts = 0usize;
    // The first expansion after the start or a restart couples to every kept vector.
    let mut fresh = true;
    // Rayleigh–Ritz, convergence test and progress: the Ritz pairs and how many wanted pairs
    // meet their tolerance.
    let mut test = |t: &Mat<f64>, act: usize, costs: &mut Costs| -> Result<(Ritz, usize)> {
        let t3 = Instant::now();
        let rr = rayleigh_ritz(t, act, b)?;
        costs.rayleigh_ritz_seconds += t3.elapsed().as_secs_f64();
        let theta_max = rr.theta[0].abs().max(f64::MIN_POSITIVE);
        // Residual relative to |θ| (floored at 10⁻³ of the largest |θ|).
        let rel: Vec<f64> =
            (0..act).map(|i| rr.res[i] / rr.theta[i].abs().max(1e-3 * theta_max)).collect();
        let strict = observe(&rr.theta, &rel).min(p.wanted);
        let ok = |i: usize| rel[i] <= if i < strict { p.tol } else { p.loose_tol };
        let converged = (0..p.wanted).filter(|&i| ok(i)).count();
        progress.report("eigenpairs", converged as u64, p.wanted as u64);
        Ok((rr, converged))
    };
    loop {
        // Expand until the Ritz space is full, testing convergence on the way.
        let mut since_check = 0usize;
        let mut early: Option<Ritz> = None;
        while act + b <= p.m_max {
            let t1 = Instant::now();
            m.apply(v.as_ref().subcols(act, b), w.as_mut());
            solve(w.as_mut());
            costs.solve_seconds += t1.elapsed().as_secs_f64();
            costs.solves += b;
            let t2 = Instant::now();
            let basis = act + b;
            let local = if fresh { None } else { Some(act - b) };
            fresh = false;
            let h =
                orthogonalize_against(v.as_ref().subcols(0, basis), &mut w, m, &mut mw, local, par);
            for j in 0..b {
                for i in 0..basis {
                    t[(i, act + j)] = h[(i, j)];
                }
            }
            let r = orthonormalize_block(v.as_ref().subcols(0, basis), &mut w, m, &mut rng);
            for j in 0..b {
                for i in 0..b {
                    t[(basis + i, act + j)] = r[(i, j)];
                }
            }
            v.as_mut().subcols_mut(basis, b).copy_from(&w);
            costs.ortho_seconds += t2.elapsed().as_secs_f64();
            act += b;
            since_check += 1;
            let full = act + b > p.m_max;
            if !full && act >= p.wanted + b && since_check >= check_interval(act, n, b) {
                since_check = 0;
                let (rr, converged) = test(&t, act, &mut costs)?;
                if converged == p.wanted {
                    early = Some(rr);
                    break;
                }
            }
        }
        let (rr, converged) = match early {
            Some(rr) => (rr, p.wanted),
            None => test(&t, act, &mut costs)?,
        };
        if converged == p.wanted || restarts >= p.max_restarts {
            if converged < p.wanted {
                let worst =
                    (0..p.wanted).map(|i| rr.res[i] / rr.theta[i].abs()).fold(0.0, f64::max);
                return Err(Error::NotConverged {
                    converged,
                    wanted: p.wanted,
                    iterations: restarts,
                    worst_residual: worst,
                });
            }
            let mut x = Mat::<f64>::zeros(n, p.wanted);
            product(
                x.as_mut(),
                v.as_ref().subcols(0, act),
                rr.y.as_ref().subcols(0, p.wanted),
                par,
            );
            return Ok(LanczosOut {
                theta: rr.theta[..p.wanted].to_vec(),
                vectors: x,
                restarts,
                stats: costs,
            });
        }

        // Thick restart: keep the best `keep` Ritz vectors plus the residual block.
        let t4 = Instant::now();
        let spare = p.m_max - p.wanted;
        let share = if spare >= p.wanted { KEEP_SPARE } else { KEEP_SPARE_SMALL };
        let keep = (p.wanted + spare / share).min(p.m_max - b).max(p.wanted);
        let mut kept = Mat::<f64>::zeros(n, keep);
        product(kept.as_mut(), v.as_ref().subcols(0, act), rr.y.as_ref().subcols(0, keep), par);
        let resid = v.as_ref().subcols(act, b).to_owned();
        v.as_mut().subcols_mut(0, keep).copy_from(&kept);
        v.as_mut().subcols_mut(keep, b).copy_from(&resid);
        t.fill(0.0);
        for i in 0..keep {
            t[(i, i)] = rr.theta[i];
        }
        act = keep;
        fresh = true;
        restarts += 1;
        costs.restart_seconds += t4.elapsed().as_secs_f64();
    }
}

/// `X = V Y` (Ritz vectors) as two products over the halves of the columns of `X`, on two
/// threads when `par` has two, each on one thread: the same products whatever the thread count,
/// so the rounding does not depend on how faer would thread one large product (nothing in faer
/// promises that it does not).
fn product(x: MatMut<'_, f64>, v: MatRef<'_, f64>, y: MatRef<'_, f64>, par: Par) {
    let c = x.ncols();
    let h = c / 2;
    let (xl, xr) = x.split_at_col_mut(h);
    let right = || matmul(xr, Accum::Replace, v, y.subcols(h, c - h), 1.0, Par::Seq);
    if par.degree() >= 2 && c >= 2 {
        std::thread::scope(|s| {
            s.spawn(right);
            matmul(xl, Accum::Replace, v, y.subcols(0, h), 1.0, Par::Seq);
        });
    } else {
        matmul(xl, Accum::Replace, v, y.subcols(0, h), 1.0, Par::Seq);
        right();
    }
}

/// A thick restart keeps the wanted Ritz vectors plus `1/KEEP_SPARE` of the spare space
/// (`m_max − wanted`) when the spare space is at least the wanted set, as the default spaces
/// are. Measured on the 41k icosphere, one thread, 100 / 300 pairs: keeping half took
/// 2.34 / 8.97 s (restarts 0.36 / 1.46 s), a sixth 2.00 / 7.30 s (0.22 / 0.77 s), none (only
/// the wanted) 3.98 / 7.15 s (960 solves for 100 pairs instead of 432).
const KEEP_SPARE: usize = 6;

/// The share kept when the spare space is smaller than the wanted set (a user-set
/// `max_dim` below `2k′`): 100 pairs in a space of 168 took 43 restarts and 2216 solves keeping
/// a sixth, 8 restarts and 464 solves keeping a third (half: 9 and 456).
const KEEP_SPARE_SMALL: usize = 3;

/// Columns of `V` per product in the Gram–Schmidt kernels. faer's GEMM on the tall-skinny shapes
/// `VᵀW` and `W −= VC` (V: n × m with m in the hundreds, W: n × b with b = 8) ran at 4.5–5.5 GB/s
/// of V on the idle machine; split into panels of 16–32 columns, at 9.1–9.4 GB/s (`VᵀW`) and
/// 7.5–8.1 GB/s (`W −= VC`), 16 being best for `W −= VC` (n = 40k and 250k, m = 600, one thread).
/// The panels change the summation order of `VᵀW` only by their grouping, which is fixed.
/// Each panel product runs on one thread (faer's two-thread products gained nothing: 4.06 s
/// against 4.09 s for 300 pairs at 40k unknowns); two threads split the rows instead
/// ([`tall_skinny_t`]).
const PANEL: usize = 16;

/// `C = Vᵀ W`, by panels of [`PANEL`] columns of `V`.
fn panels_t(mut c: MatMut<'_, f64>, v: MatRef<'_, f64>, w: MatRef<'_, f64>) {
    let m = v.ncols();
    let mut p0 = 0;
    while p0 < m {
        let pw = PANEL.min(m - p0);
        let (vp, cp) = (v.subcols(p0, pw), c.as_mut().subrows_mut(p0, pw));
        matmul(cp, Accum::Replace, vp.transpose(), w, 1.0, Par::Seq);
        p0 += pw;
    }
}

/// `W −= V C`, by panels of [`PANEL`] columns of `V`.
fn panels_sub(mut w: MatMut<'_, f64>, v: MatRef<'_, f64>, c: MatRef<'_, f64>) {
    let m = v.ncols();
    let mut p0 = 0;
    while p0 < m {
        let pw = PANEL.min(m - p0);
        matmul(w.as_mut(), Accum::Add, v.subcols(p0, pw), c.subrows(p0, pw), -1.0, Par::Seq);
        p0 += pw;
    }
}

/// Rows below which the Gram–Schmidt products stay on one thread (a thread start costs about
/// as much as a product over this many rows of a 100-column basis).
const PAR_MIN_ROWS: usize = 8192;

/// `C = Vᵀ W` as the sum of the products over the top and the bottom half of the rows, in that
/// order, whatever the thread count (so the result does not depend on it); the halves run on
/// two threads when `par` has two and there are at least [`PAR_MIN_ROWS`] rows. The products are bound by reading `V` (about 10 GB/s on one
/// core here, 14.5 GB/s on two).
fn tall_skinny_t(mut c: MatMut<'_, f64>, v: MatRef<'_, f64>, w: MatRef<'_, f64>, par: Par) {
    let n = v.nrows();
    let h = n / 2;
    let (vt, vb) = (v.subrows(0, h), v.subrows(h, n - h));
    let (wt, wb) = (w.subrows(0, h), w.subrows(h, n - h));
    let mut cb = Mat::<f64>::zeros(c.nrows(), c.ncols());
    if par.degree() >= 2 && n >= PAR_MIN_ROWS {
        std::thread::scope(|s| {
            s.spawn(|| panels_t(cb.as_mut(), vb, wb));
            panels_t(c.as_mut(), vt, wt);
        });
    } else {
        panels_t(c.as_mut(), vt, wt);
        panels_t(cb.as_mut(), vb, wb);
    }
    for j in 0..c.ncols() {
        for i in 0..c.nrows() {
            c[(i, j)] += cb[(i, j)];
        }
    }
}

/// `W −= V C` over the two halves of the rows, as in [`tall_skinny_t`] (on two threads when
/// `par` has two and there are at least [`PAR_MIN_ROWS`] rows; the same products either way).
fn tall_skinny_sub(w: MatMut<'_, f64>, v: MatRef<'_, f64>, c: MatRef<'_, f64>, par: Par) {
    let n = v.nrows();
    let h = n / 2;
    let (wt, wb) = w.split_at_row_mut(h);
    let bottom = || panels_sub(wb, v.subrows(h, n - h), c);
    if par.degree() >= 2 && n >= PAR_MIN_ROWS {
        std::thread::scope(|s| {
            s.spawn(bottom);
            panels_sub(wt, v.subrows(0, h), c);
        });
    } else {
        panels_sub(wt, v.subrows(0, h), c);
        bottom();
    }
}

/// Block classical Gram–Schmidt in the M-inner product, `W −= V (Vᵀ M W)`, returning the
/// accumulated coefficients `Vᵀ M W` (the new column block of `T`).
///
/// With `local = Some(s)` (a block whose recurrence is known to involve only the columns
/// `s..` — the previous and current block of the Lanczos recurrence), those are removed first
/// (cheap), then one full pass removes what rounding left, and a second full pass runs only if
/// a column lost more than `1 − 1/√2` of its M-norm in the full pass (the DGKS criterion of
/// Daniel, Gragg, Kaufman & Stewart 1976). Without `local`, two full passes ("twice is enough").
fn orthogonalize_against(
    v: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    m: &Mass<'_>,
    mw: &mut Mat<f64>,
    local: Option<usize>,
    par: Par,
) -> Mat<f64> {
    let b = w.ncols();
    let nb = v.ncols();
    let mut h = Mat::<f64>::zeros(nb, b);
    let pass = |h: &mut Mat<f64>, w: &mut Mat<f64>, mw: &mut Mat<f64>, start: usize| {
        let vs = v.subcols(start, nb - start);
        let mut c = Mat::<f64>::zeros(nb - start, b);
        tall_skinny_t(c.as_mut(), vs, mw.as_ref(), par);
        tall_skinny_sub(w.as_mut(), vs, c.as_ref(), par);
        for j in 0..b {
            for i in 0..nb - start {
                h[(start + i, j)] += c[(i, j)];
            }
        }
    };
    let norms = |w: &Mat<f64>, mw: &Mat<f64>| -> Vec<f64> {
        (0..b).map(|j| dot(col(w.as_ref(), j), col(mw.as_ref(), j))).collect()
    };
    match local {
        Some(start) if start < nb => {
            m.apply(w.as_ref(), mw.as_mut());
            pass(&mut h, w, mw, start);
            m.apply(w.as_ref(), mw.as_mut());
            let before = norms(w, mw);
            pass(&mut h, w, mw, 0);
            m.apply(w.as_ref(), mw.as_mut());
            let after = norms(w, mw);
            if before.iter().zip(&after).any(|(b0, a)| *a < 0.5 * b0) {
                pass(&mut h, w, mw, 0);
            }
        }
        _ => {
            for _ in 0..2 {
                m.apply(w.as_ref(), mw.as_mut());
                pass(&mut h, w, mw, 0);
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
fn orthonormalize_block(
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

fn chol_qr2(w: &mut Mat<f64>, m: &Mass<'_>) -> Option<Mat<f64>> {
    // One thread, so the rounding does not depend on how faer threads the Gram product (it
    // gave the same bits on two threads when measured, but nothing in faer promises it); the
    // block is n × b with b ≈ 8, cheap.
    let par = Par::Seq;
    let b = w.ncols();
    let mut r_total = Mat::<f64>::identity(b, b);
    let mut mw = Mat::<f64>::zeros(w.nrows(), b);
    for _pass in 0..2 {
        m.apply(w.as_ref(), mw.as_mut());
        let mut g = Mat::<f64>::zeros(b, b);
        matmul(g.as_mut(), Accum::Replace, w.as_ref().transpose(), mw.as_ref(), 1.0, par);
        let g = Mat::<f64>::from_fn(b, b, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
        let llt = g.llt(Side::Lower).ok()?;
        let l = llt.L();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..b {
            lo = lo.min(l[(i, i)]);
            hi = hi.max(l[(i, i)]);
        }
        // NaN pivots also fail this test.
        if lo.is_nan() || lo <= 1e-6 * hi {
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
            orthogonalize_against(v, &mut fresh, m, &mut mcol, None, Par::Seq);
            w.as_mut().subcols_mut(j, 1).copy_from(&fresh);
        }
    }
    r
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
