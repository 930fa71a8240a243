//! Block thick-restart Lanczos on the shift-and-invert operator `A = (K − σM)⁻¹ M`, which is
//! self-adjoint in the M-inner product and has eigenvalues `θ = 1/(λ − σ)`.
//!
//! With σ below the spectrum every θ is positive and the largest θ are the lowest λ; with σ
//! inside the spectrum (spectrum slicing) the largest |θ| are the eigenvalues nearest σ.
//! - Block expansion: `W = A X` for a block `X` of `b` vectors (one multi-right-hand-side solve),
//!   then full reorthogonalisation against the whole basis in the M-inner product by block
//!   classical Gram–Schmidt (BLAS-3: `C = Vᵀ(MW)`, `W −= VC`), then an M-orthonormalisation
//!   inside the block with deflation (a dependent column is replaced by a fresh random vector).
//!   The first step of a cycle takes two full passes (`super::gram_schmidt`); the others remove
//!   the local recurrence blocks and defer the full pass's update to the next step's sweep over
//!   the basis (`super::deferred`: one read of the basis per step instead of two, the Lanczos
//!   relation kept exact); the residual block is corrected before a restart.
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

use super::deferred;
use super::dense::symmetric_eigen;
use super::gram_schmidt::{orthogonalize_against, orthonormalize_block};
use super::mass::Mass;
use super::side_by_side;
use crate::Progress;
use crate::error::{Error, Result};
use crate::rng::SplitMix64;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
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

/// Output of one run: θ (descending) for the `wanted` largest θ, the Ritz vectors of the first
/// `vectors_for(θ)` of them (see [`run`]), plus costs.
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
/// relative Ritz residuals `‖r_i‖ / |θ_i|` (not floored, unlike the convergence test's), and
/// returns how many leading pairs must meet the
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
/// every block. Deterministic: it depends on sizes only. Checking only at full spaces costs
/// solves, checking more often costs Rayleigh–Ritz time (measurements: docs/spectral.md).
fn check_interval(act: usize, n: usize, b: usize) -> usize {
    let act = act as f64;
    (9.0 * act * act / (n as f64 * b as f64)).ceil().max(1.0) as usize
}

/// While fewer than half the wanted pairs met their tolerance at the last convergence check,
/// the checks inside a cycle are this many times further apart: such a check cannot end the
/// run, so it only costs Rayleigh–Ritz time (measurements: docs/spectral.md).
const FAR_CHECKS: usize = 3;

/// One block thick-restart Lanczos run (module docs) for `p.wanted` pairs: `observe` sees every
/// Rayleigh–Ritz step, and `vectors_for(θ)` of the converged θ says how many leading Ritz
/// vectors to form (the returned set; the guard pairs past it need values only).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run(
    solve: &dyn Fn(MatMut<'_, f64>, Par),
    m: &Mass<'_>,
    p: &LanczosParams,
    par: Par,
    busy: &AtomicBool,
    progress: &dyn Progress,
    observe: &mut Observer<'_>,
    vectors_for: &dyn Fn(&[f64]) -> usize,
) -> Result<LanczosOut> {
    // While `busy` (a concurrent inertia certificate holds the second core), the blocked
    // kernels and the solves (`solve(x, par)`: a split factor's halves side by side at two
    // threads) run on one thread: their second half would only time-share that core. They do
    // the same arithmetic on one thread or two, so this changes no result.
    let par_now = || if busy.load(AtomicOrdering::Relaxed) { Par::Seq } else { par };
    let n = m.n();
    let b = p.block;
    // Random start vectors and deflation replacements: uniform in [−1, 1).
    let mut rng = SplitMix64::new(p.seed);
    let mut v = Mat::<f64>::zeros(n, p.m_max + b);
    let mut t = Mat::<f64>::zeros(p.m_max + b, p.m_max + b);
    let mut costs = Costs::default();
    let mut mw = Mat::<f64>::zeros(n, b);
    let mut pending: Option<deferred::Pending> = None;

    // Start block: random, M-orthonormal.
    let mut w = Mat::<f64>::from_fn(n, b, |_, _| rng.next_signed());
    let t0 = Instant::now();
    orthonormalize_block(v.as_ref().subcols(0, 0), &mut w, m, &mut rng);
    costs.ortho_seconds += t0.elapsed().as_secs_f64();
    v.as_mut().subcols_mut(0, b).copy_from(&w);

    let mut act = 0usize;
    let mut restarts = 0usize;
    let mut last_converged = 0usize;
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
        // The observer gets `‖r_i‖ / |θ_i|` without the floor: with a rigid kernel and a shift
        // just below it, θ_max is huge and the floored measure says little about the rest.
        let raw: Vec<f64> =
            (0..act).map(|i| rr.res[i] / rr.theta[i].abs().max(f64::MIN_POSITIVE)).collect();
        let strict = observe(&rr.theta, &raw).min(p.wanted);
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
            let t0 = Instant::now();
            // A pending correction of the stored block is applied now when the solve would
            // amplify it too much (see `super::deferred`).
            let td = match pending.take() {
                Some(pd) => {
                    let td = deferred::t_times(&t, act, b, pd.d.as_ref());
                    if deferred::too_much_junk(&td, &t, act, b) {
                        deferred::correct(v.as_mut(), act, b, pd.d.as_ref(), par_now());
                        None
                    } else {
                        Some((pd, td))
                    }
                }
                None => None,
            };
            costs.ortho_seconds += t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            m.apply(v.as_ref().subcols(act, b), w.as_mut());
            solve(w.as_mut(), par_now());
            costs.solve_seconds += t1.elapsed().as_secs_f64();
            costs.solves += b;
            let t2 = Instant::now();
            let basis = act + b;
            let (h, r) = if fresh {
                let h = orthogonalize_against(
                    v.as_ref().subcols(0, basis),
                    &mut w,
                    m,
                    &mut mw,
                    par_now(),
                );
                let r = orthonormalize_block(v.as_ref().subcols(0, basis), &mut w, m, &mut rng);
                (h, r)
            } else {
                let st = deferred::step(
                    v.as_mut().subcols_mut(0, basis + b),
                    act,
                    &mut w,
                    m,
                    &mut mw,
                    td,
                    par_now(),
                    &mut rng,
                );
                pending = st.pending;
                (st.h, st.r)
            };
            fresh = false;
            for j in 0..b {
                for i in 0..basis {
                    t[(i, act + j)] = h[(i, j)];
                }
            }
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
            let spread = if 2 * last_converged < p.wanted { FAR_CHECKS } else { 1 };
            if !full && act >= p.wanted + b && since_check >= spread * check_interval(act, n, b) {
                since_check = 0;
                let (rr, converged) = test(&t, act, &mut costs)?;
                last_converged = converged;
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
        last_converged = converged;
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
            // The Ritz vectors the caller keeps (`vectors_for` of the wanted θ; the guard pairs
            // past them only place the certificate) replace the basis in its own memory.
            let keep = vectors_for(&rr.theta[..p.wanted]).clamp(1, p.wanted);
            ritz_in_place(v.as_mut(), act, rr.y.as_ref().subcols(0, keep), par_now());
            v.truncate(n, keep);
            return Ok(LanczosOut {
                theta: rr.theta[..p.wanted].to_vec(),
                vectors: v,
                restarts,
                stats: costs,
            });
        }

        // Thick restart: keep the best `keep` Ritz vectors plus the residual block.
        let t4 = Instant::now();
        let spare = p.m_max - p.wanted;
        let share = if spare >= p.wanted { KEEP_SPARE } else { KEEP_SPARE_SMALL };
        let keep = (p.wanted + spare / share).min(p.m_max - b).max(p.wanted);
        // The residual block's pending correction reads the basis before it is replaced.
        if let Some(pd) = pending.take() {
            deferred::correct(v.as_mut(), act, b, pd.d.as_ref(), par_now());
        }
        // The kept Ritz vectors replace the basis in place (a separate n × keep buffer cost
        // 14–45 ms of first-touch page faults at 41k unknowns, and up to about 0.35 s when this
        // virtual machine's memory had gone back to the host).
        ritz_in_place(v.as_mut(), act, rr.y.as_ref().subcols(0, keep), par_now());
        // The residual block moves down to follow the kept vectors (keep + b ≤ act: disjoint).
        let (mut head, tail) = v.as_mut().split_at_col_mut(act);
        head.as_mut().subcols_mut(keep, b).copy_from(tail.subcols(0, b));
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

/// Rows per chunk of [`ritz_in_place`] (a 2048 × 355 chunk of the kept vectors is 5.8 MB).
const RITZ_ROWS: usize = 2048;

/// `V[:, 0..c] = V[:, 0..act] Y` in place (`Y`: act × c, c ≤ act): row `i` of the product needs
/// only row `i` of `V`, so the rows are done by chunks of [`RITZ_ROWS`] through a small buffer.
/// Each chunk is one [`product`], so the rounding does not depend on the thread count.
fn ritz_in_place(mut v: MatMut<'_, f64>, act: usize, y: MatRef<'_, f64>, par: Par) {
    let (n, c) = (v.nrows(), y.ncols());
    let mut buf = Mat::<f64>::zeros(RITZ_ROWS.min(n), c);
    for r0 in (0..n).step_by(RITZ_ROWS) {
        let len = RITZ_ROWS.min(n - r0);
        product(
            buf.as_mut().subrows_mut(0, len),
            v.as_ref().subrows(r0, len).subcols(0, act),
            y,
            par,
        );
        v.as_mut().subrows_mut(r0, len).subcols_mut(0, c).copy_from(buf.as_ref().subrows(0, len));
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
    side_by_side(
        par.degree() >= 2 && c >= 2,
        || matmul(xl, Accum::Replace, v, y.subcols(0, h), 1.0, Par::Seq),
        || matmul(xr, Accum::Replace, v, y.subcols(h, c - h), 1.0, Par::Seq),
    );
}

/// A thick restart keeps the wanted Ritz vectors plus `1/KEEP_SPARE` of the spare space
/// (`m_max − wanted`) when the spare space is at least the wanted set, as the default spaces
/// are. Keeping more costs restart time, keeping only the wanted vectors costs solves
/// (measurements: docs/spectral.md).
const KEEP_SPARE: usize = 6;

/// The share kept when the spare space is smaller than the wanted set (a user-set
/// `max_dim` below `2k′`): 100 pairs in a space of 168 took 43 restarts and 2216 solves keeping
/// a sixth, 8 restarts and 464 solves keeping a third (half: 9 and 456).
const KEEP_SPARE_SMALL: usize = 3;
