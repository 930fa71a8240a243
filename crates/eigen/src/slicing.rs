//! Spectrum slicing: the lowest `k` pairs as a sequence of slices `(b_0, b_1], (b_1, b_2], …`,
//! each computed by block Lanczos around its own shift and certified by an LDLᵀ inertia count at
//! its upper bound.
//!
//! Why: one Lanczos run for `k` pairs needs a basis of about `2k` vectors, and full
//! reorthogonalisation costs `O(n k²)`; slices of `p` pairs cost `O(n k p)` plus one extra
//! factorisation per slice. For k = 300 that is several times less work.
//!
//! Slice 0 starts below the spectrum (Cholesky of `K − σM`). Slice `i ≥ 1` places σ in the middle
//! of the predicted interval `(b_i, b_i + p Δ]` (Δ = mean eigenvalue spacing of the previous
//! slice; Weyl's law makes it nearly constant on surfaces) and factors the indefinite `K − σM`
//! by LDLᵀ. Lanczos returns the eigenvalues nearest σ; all eigenvalues within the largest
//! computed distance ρ of σ are then known, so if `σ − ρ ≤ b_i` the slice is complete up to
//! `σ + ρ`. The next bound `b_{i+1}` is put in the widest relative gap among the top values, and
//! `ν(b_{i+1}) − ν(b_i)` (negative pivots of `K − b M`, Sylvester) must equal the number accepted.
//! A slice that fails either test is retried narrower with a new start block.

use super::lanczos::{self, LanczosParams};
use super::{EigenOptions, SolverStats, factor, find_shift, mass::Mass};
use crate::Progress;
use crate::error::{Error, Result};
use crate::sparse::SparseMatrix;
use faer::{Mat, MatMut, Par};
use std::time::Instant;

/// Accepted pairs of all slices so far.
pub(super) struct Sliced {
    pub values: Vec<f64>,
    pub vectors: Vec<Vec<f64>>,
    pub restarts: usize,
    pub sigma0: f64,
    /// Relative width of the gap at the last bound.
    pub last_gap: f64,
    pub stats: SolverStats,
}

#[allow(clippy::too_many_arguments)]
fn run_slice(
    solve: &dyn Fn(MatMut<'_, f64>, Par),
    m: &Mass<'_>,
    sigma: f64,
    wanted: usize,
    block: usize,
    opts: &EigenOptions,
    seed: u64,
    n: usize,
    stats: &mut SolverStats,
    progress: &dyn Progress,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, usize)> {
    let mut m_max = (2 * wanted).max(wanted + 3 * block).div_ceil(block) * block;
    m_max = m_max.min(n - block);
    if m_max < wanted + block {
        return Err(Error::InvalidParameter {
            name: "k",
            reason: "slice too large for the problem size".into(),
        });
    }
    let params = LanczosParams {
        wanted,
        block,
        m_max,
        tol: opts.tol,
        loose_tol: opts.tol,
        max_restarts: opts.max_restarts,
        seed,
    };
    let par = faer::get_global_parallelism();
    let idle = std::sync::atomic::AtomicBool::new(false);
    let out =
        lanczos::run(solve, m, &params, par, &idle, progress, &mut |_, _| wanted, &|t| t.len())?;
    stats.add(&out.stats);
    stats.max_dim = stats.max_dim.max(m_max);
    let mut pairs: Vec<(f64, Vec<f64>)> = out
        .theta
        .iter()
        .enumerate()
        .map(|(j, &t)| (sigma + 1.0 / t, (0..n).map(|i| out.vectors[(i, j)]).collect()))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (v, x) = pairs.into_iter().unzip();
    Ok((v, x, out.restarts))
}

/// Index `i` in `lo..=hi` maximising the relative gap `(λ_{i+1} − λ_i) / max(|λ_i|, floor)`.
fn widest_gap(values: &[f64], lo: usize, hi: usize, floor: f64) -> (usize, f64) {
    let mut best = (hi, f64::NEG_INFINITY);
    for i in lo..=hi {
        let g = (values[i + 1] - values[i]) / values[i].abs().max(values[i + 1].abs()).max(floor);
        if g > best.1 {
            best = (i, g);
        }
    }
    best
}

fn count_below(
    k_mat: &SparseMatrix,
    m: &Mass<'_>,
    tau: f64,
    analysis: &factor::Analysis,
    stats: &mut SolverStats,
) -> Result<usize> {
    let t = Instant::now();
    let neg = factor::count_below_analysed(&factor::shifted(k_mat, m, tau)?, analysis)?;
    stats.certify_seconds += t.elapsed().as_secs_f64();
    stats.inertia = Some((tau, neg));
    Ok(neg)
}

pub(super) fn solve_sliced(
    k_mat: &SparseMatrix,
    m: &Mass<'_>,
    k: usize,
    opts: &EigenOptions,
    scale: f64,
    progress: &dyn Progress,
) -> Result<Sliced> {
    let n = k_mat.nrows();
    let mut stats = SolverStats::default();
    let p = opts.slice.max(8);
    let b = opts.block.unwrap_or(8).clamp(1, (n / 4).max(1));
    stats.block = b;
    let guard = (p / 8).max(b / 2).max(4);
    let floor = 1e-10 * scale;

    // Slice 0, from below the spectrum.
    let (sigma0, llt) =
        find_shift(k_mat, m, opts.shift, scale, opts.analysis_cache.as_deref(), &mut stats)?;
    // Every shifted matrix of the slices has the pattern of the first factor.
    let analysis = llt.analysis();
    let solve = |x: MatMut<'_, f64>, par: Par| llt.solve_in_place_on(x, par);
    let (vals, vecs, mut restarts) =
        run_slice(&solve, m, sigma0, p + guard, b, opts, opts.seed, n, &mut stats, progress)?;
    drop(llt);
    let (j, mut last_gap) =
        widest_gap(&vals, p.saturating_sub(guard).max(1) - 1, vals.len() - 2, floor);
    let mut lo = 0.5 * (vals[j] + vals[j + 1]);
    let mut nu_lo = count_below(k_mat, m, lo, &analysis, &mut stats)?;
    if nu_lo != j + 1 {
        return Err(Error::Incomplete { tau: lo, inertia: nu_lo, found: j + 1 });
    }
    let mut values: Vec<f64> = vals[..=j].to_vec();
    let mut vectors: Vec<Vec<f64>> = vecs.into_iter().take(j + 1).collect();
    let mut spacing = (values[j] - values[0]).max(floor) / j.max(1) as f64;
    let mut seed = opts.seed;

    while values.len() < k {
        let want = p.min(k - values.len() + guard).max(guard);
        let mut width = want as f64 * spacing;
        let mut accepted = false;
        for attempt in 0..4 {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let sigma = lo + 0.5 * width;
            let t = Instant::now();
            let ldlt = factor::Factor::ldlt_analysed(
                &factor::shifted(k_mat, m, sigma)?,
                &analysis,
                faer::get_global_parallelism(),
            )?;
            stats.factorizations += 1;
            stats.factor_seconds += t.elapsed().as_secs_f64();
            let solve = |x: MatMut<'_, f64>, par: Par| ldlt.solve_in_place_on(x, par);
            let (vals, vecs, r) = run_slice(
                &solve,
                m,
                sigma,
                want + 2 * guard,
                b,
                opts,
                seed,
                n,
                &mut stats,
                progress,
            )?;
            restarts += r;
            let radius = vals.iter().map(|l| (l - sigma).abs()).fold(0.0, f64::max);
            if sigma - radius > lo {
                // The computed set does not reach down to the bound: too many eigenvalues near σ.
                width *= 0.5;
                continue;
            }
            let top = sigma + radius;
            let cand: Vec<usize> =
                (0..vals.len()).filter(|&i| vals[i] > lo && vals[i] < top).collect();
            if cand.len() < 2 {
                width *= 2.0;
                continue;
            }
            let cv: Vec<f64> = cand.iter().map(|&i| vals[i]).collect();
            let hi_i = cv.len() - 2;
            let lo_i = hi_i.saturating_sub(guard);
            let (i, gap) = widest_gap(&cv, lo_i, hi_i, floor);
            let bound = 0.5 * (cv[i] + cv[i + 1]);
            let nu = count_below(k_mat, m, bound, &analysis, &mut stats)?;
            if nu != nu_lo + i + 1 {
                if attempt == 3 {
                    return Err(Error::Incomplete {
                        tau: bound,
                        inertia: nu,
                        found: nu_lo + i + 1,
                    });
                }
                width *= 0.5;
                continue;
            }
            spacing = (cv[i] - cv[0]).max(floor) / i.max(1) as f64;
            let mut vecs = vecs;
            for &c in &cand[..=i] {
                values.push(vals[c]);
                vectors.push(std::mem::take(&mut vecs[c]));
            }
            lo = bound;
            nu_lo = nu;
            last_gap = gap;
            accepted = true;
            break;
        }
        if !accepted {
            return Err(Error::NotConverged {
                converged: values.len(),
                wanted: k,
                iterations: restarts,
                worst_residual: f64::NAN,
            });
        }
    }
    Ok(Sliced { values, vectors, restarts, sigma0, last_gap, stats })
}

/// Columns to a dense block.
pub(super) fn to_mat(vectors: &[Vec<f64>], n: usize) -> Mat<f64> {
    Mat::<f64>::from_fn(n, vectors.len(), |i, j| vectors[j][i])
}
