//! Batch API for one-point dynamics (thesis §2.6, Algorithm 1): `d` splines that share the knots
//! and differ in `(λ, δ, g)`, keyframes and end data, solved and evaluated together.
//!
//! * No allocation per spline: outputs live in one [`SplineBatch`] (flat, spline-major arrays,
//!   resized only when the sizes change), and each worker reuses one workspace for all splines
//!   of its chunk.
//! * With the `parallel` feature and [`Parallelism::Rayon`] the splines are processed in chunks
//!   of [`CHUNK`] on rayon's pool. Each spline is computed independently by the same code, with
//!   no cross-thread reductions, so results are bit-identical for any thread count. When
//!   several splines fail, the error of the lowest spline index is returned (deterministic).

use crate::error::{Error, Result, check_finite, check_knots, check_len};
use crate::params::ModeParams;
use crate::periodic::solve_periodic;
use crate::segment::{RUN, SegEval};
use crate::solve_bc::{EndCondition, Workspace, finish, solve_velocities};
use crate::solve_energy::{
    Regularization, SoftConstraint, locate, solve_energy_velocities, validate_end, validate_soft,
};
use crate::spline::{Sample, Spline};

/// Splines per parallel work item.
pub const CHUNK: usize = 64;

/// How a batch is processed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parallelism {
    /// One thread, in order.
    Sequential,
    /// Chunks on rayon's current thread pool (falls back to sequential without the `parallel`
    /// feature). Use `rayon::ThreadPool::install` to choose the thread count.
    #[default]
    Rayon,
}

/// The solved splines of a batch (flat arrays, spline-major).
#[derive(Debug, Clone, Default)]
pub struct SplineBatch {
    knots: Vec<f64>,
    params: Vec<ModeParams>,
    values: Vec<f64>,
    velocities: Vec<f64>,
    accelerations: Vec<f64>,
    segs: Vec<SegEval>,
}

impl SplineBatch {
    /// An empty batch (outputs are sized by the first solve).
    pub fn new() -> SplineBatch {
        SplineBatch::default()
    }

    /// Number of splines `d`.
    pub fn len(&self) -> usize {
        self.params.len()
    }

    /// Whether the batch holds no spline.
    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    /// The shared knots.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Knot velocities of spline `i` (`None` if out of range).
    pub fn knot_velocities(&self, i: usize) -> Option<&[f64]> {
        let m = self.knots.len();
        self.velocities.get(i * m..(i + 1) * m)
    }

    /// Knot accelerations of spline `i`.
    pub fn knot_accelerations(&self, i: usize) -> Option<&[f64]> {
        let m = self.knots.len();
        self.accelerations.get(i * m..(i + 1) * m)
    }

    /// A standalone copy of spline `i` (allocates; for inspection, not for hot loops).
    pub fn spline(&self, i: usize) -> Option<Spline> {
        let m = self.knots.len();
        if i >= self.len() {
            return None;
        }
        Some(Spline::from_parts(
            self.params[i],
            self.knots.clone(),
            self.values[i * m..(i + 1) * m].to_vec(),
            self.velocities[i * m..(i + 1) * m].to_vec(),
            self.accelerations[i * m..(i + 1) * m].to_vec(),
            self.segs[i * (m - 1)..(i + 1) * (m - 1)].to_vec(),
        ))
    }

    /// `d` splines on shared knots from their Hermite data (the parametrisation of every solver,
    /// docs/wiggly.md §2): `values[i·m + k] = ω_i(t_k)` and `slopes[i·m + k] = ω_i'(t_k)`. Each
    /// segment is the unique solution of the Euler–Lagrange equation (Lemma 2, eq. 2.22) with
    /// these end values and slopes, evaluated by the same segment evaluators as
    /// [`BatchSolver::solve_bc`] (so a `solve_bc` result rebuilt from its own knot velocities is
    /// bit-identical). The result is C¹ and interpolating by construction; it is C² only if the
    /// slopes come from a solve that imposes it (e.g. [`crate::CoupledProblem::solve`]).
    ///
    /// Errors: invalid knots, `values`/`slopes` not of length `d·m`, non-finite data, parameters
    /// out of range, or a segment whose evaluator is not finite (each wrapped in
    /// [`Error::Batch`] with the spline index when it belongs to one spline).
    pub fn from_hermite(
        knots: &[f64],
        params: &[ModeParams],
        values: &[f64],
        slopes: &[f64],
    ) -> Result<SplineBatch> {
        check_knots(knots)?;
        let m = knots.len();
        check_len("values", params.len() * m, values.len())?;
        check_len("slopes", params.len() * m, slopes.len())?;
        for (i, p) in params.iter().enumerate() {
            p.validate().map_err(|e| e.in_spline(i))?;
        }
        check_finite("values", values)?;
        check_finite("slopes", slopes)?;
        let mut out = SplineBatch::new();
        out.resize(knots, params, values);
        out.velocities.copy_from_slice(slopes);
        let mut ws = Workspace::new();
        for i in 0..params.len() {
            ws.prepare(&params[i], knots).map_err(|e| e.in_spline(i))?;
            finish(
                &ws.setups,
                &values[i * m..(i + 1) * m],
                &slopes[i * m..(i + 1) * m],
                &mut out.segs[i * (m - 1)..(i + 1) * (m - 1)],
                &mut out.accelerations[i * m..(i + 1) * m],
            )
            .map_err(|e| e.in_spline(i))?;
        }
        Ok(out)
    }

    /// The mode parameters of the splines.
    pub fn params(&self) -> &[ModeParams] {
        &self.params
    }

    /// Keyframe values of spline `i` at the knots (`None` if out of range).
    pub fn knot_values(&self, i: usize) -> Option<&[f64]> {
        let m = self.knots.len();
        self.values.get(i * m..(i + 1) * m)
    }

    fn resize(&mut self, knots: &[f64], params: &[ModeParams], values: &[f64]) {
        let (d, m) = (params.len(), knots.len());
        self.knots.clear();
        self.knots.extend_from_slice(knots);
        self.params.clear();
        self.params.extend_from_slice(params);
        self.values.clear();
        self.values.extend_from_slice(values);
        self.velocities.resize(d * m, 0.0);
        self.accelerations.resize(d * m, 0.0);
        self.segs.resize(d * (m - 1), SegEval::default());
    }

    /// A reusable evaluation plan for `times` (each in `[t1, tm]`): segment and local time per
    /// time, shared by all splines.
    pub fn plan(&self, times: &[f64]) -> Result<EvalPlan> {
        EvalPlan::new(&self.knots, times)
    }

    /// `ω_i(t_j)` for all splines `i` and plan times `j` into `out[i·n + j]` (`n` = plan length).
    pub fn values_into(&self, plan: &EvalPlan, out: &mut [f64], par: Parallelism) -> Result<()> {
        let n = plan.loc.len();
        if plan.knots != self.knots {
            return Err(Error::PlanMismatch);
        }
        check_len("output", self.len() * n, out.len())?;
        let m1 = self.knots.len() - 1;
        let work = |i: usize, o: &mut [f64]| {
            let segs = &self.segs[i * m1..(i + 1) * m1];
            for r in &plan.runs {
                let out = &mut o[r.start as usize..(r.start + r.len) as usize];
                let seg = &segs[r.seg as usize];
                if r.len == 1 {
                    out[0] = seg.value(r.s0);
                } else {
                    seg.values_run(r.s0, r.ds, out);
                }
            }
        };
        for_each_row(out, n, par, work);
        Ok(())
    }

    /// Full samples (value, velocity, acceleration, force) into `out[i·n + j]`.
    pub fn samples_into(
        &self,
        plan: &EvalPlan,
        out: &mut [Sample],
        par: Parallelism,
    ) -> Result<()> {
        let n = plan.loc.len();
        if plan.knots != self.knots {
            return Err(Error::PlanMismatch);
        }
        check_len("output", self.len() * n, out.len())?;
        let m1 = self.knots.len() - 1;
        let work = |i: usize, o: &mut [Sample]| {
            let p = &self.params[i];
            let segs = &self.segs[i * m1..(i + 1) * m1];
            let mut buf = [[0.0; 3]; RUN];
            for r in &plan.runs {
                let seg = &segs[r.seg as usize];
                for k in (0..r.len as usize).step_by(RUN) {
                    let n = RUN.min(r.len as usize - k);
                    let b = &mut buf[..n];
                    if r.len == 1 {
                        b[0] = seg.eval3(r.s0);
                    } else {
                        seg.eval3_run(r.s0 + k as f64 * r.ds, r.ds, b);
                    }
                    let base = r.start as usize + k;
                    for (q, &[v, d1, d2]) in b.iter().enumerate() {
                        o[base + q] = Sample {
                            t: plan.times[base + q],
                            value: v,
                            velocity: d1,
                            acceleration: d2,
                            force: d2 + 2.0 * p.delta * d1 + p.lambda * v + p.g,
                        };
                    }
                }
            }
        };
        for_each_row(out, n, par, work);
        Ok(())
    }
}

/// Per-time segment index and local time, shared by every spline of a batch, grouped into
/// *runs*: maximal stretches of consecutive times in one segment with a constant positive step,
/// which are evaluated by exact one-step recurrences (no `exp`/`sin` per sample).
#[derive(Debug, Clone, Default)]
pub struct EvalPlan {
    knots: Vec<f64>,
    times: Vec<f64>,
    loc: Vec<(u32, f64)>,
    runs: Vec<Run>,
}

/// `len` times starting at index `start`, in segment `seg`, at local times `s0 + j·ds`.
#[derive(Debug, Clone, Copy)]
struct Run {
    seg: u32,
    start: u32,
    len: u32,
    s0: f64,
    ds: f64,
}

impl EvalPlan {
    fn build_runs(knots: &[f64], loc: &[(u32, f64)]) -> Vec<Run> {
        let mut runs: Vec<Run> = Vec::new();
        for (i, &(seg, s)) in loc.iter().enumerate() {
            if let Some(r) = runs.last_mut()
                && r.seg == seg
            {
                let j = (i - r.start as usize) as f64;
                let kappa = 0.5 * (knots[seg as usize + 1] - knots[seg as usize]);
                if r.len == 1 {
                    let ds = s - r.s0;
                    if ds > 1e-9 * kappa {
                        r.ds = ds;
                        r.len = 2;
                        continue;
                    }
                } else if (r.s0 + j * r.ds - s).abs() <= 1e-13 * kappa {
                    r.len += 1;
                    continue;
                }
            }
            runs.push(Run { seg, start: i as u32, len: 1, s0: s, ds: 0.0 });
        }
        runs
    }
}

impl EvalPlan {
    /// Plans `times` on `knots` (validated). Errors on times outside `[t1, tm]` or NaN.
    pub fn new(knots: &[f64], times: &[f64]) -> Result<EvalPlan> {
        check_knots(knots)?;
        let (a, b) = (knots[0], knots[knots.len() - 1]);
        let mut loc = Vec::with_capacity(times.len());
        for &t in times {
            if !(t >= a && t <= b) {
                return Err(Error::TimeOutOfRange { time: t, start: a, end: b });
            }
            let (j, s) = locate(knots, t);
            loc.push((j as u32, s));
        }
        let runs = Self::build_runs(knots, &loc);
        Ok(EvalPlan { knots: knots.to_vec(), times: times.to_vec(), loc, runs })
    }

    /// A uniform grid of `n` times on `[t1, tm]` (both ends included).
    pub fn uniform(knots: &[f64], n: usize) -> Result<EvalPlan> {
        check_knots(knots)?;
        let (a, b) = (knots[0], knots[knots.len() - 1]);
        let times: Vec<f64> = (0..n)
            .map(|i| {
                if n <= 1 {
                    a
                } else if i == n - 1 {
                    b
                } else {
                    a + (b - a) * i as f64 / (n - 1) as f64
                }
            })
            .collect();
        EvalPlan::new(knots, &times)
    }

    /// Number of times.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether the plan is empty.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The planned times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
}

/// Runs `work(i, row_i)` over the rows of `out` (row length `n`).
fn for_each_row<T: Send>(
    out: &mut [T],
    n: usize,
    par: Parallelism,
    work: impl Fn(usize, &mut [T]) + Sync,
) {
    if n == 0 {
        return;
    }
    #[cfg(feature = "parallel")]
    if par == Parallelism::Rayon {
        use rayon::prelude::*;
        out.par_chunks_mut(n * CHUNK).enumerate().for_each(|(c, block)| {
            for (k, row) in block.chunks_mut(n).enumerate() {
                work(c * CHUNK + k, row);
            }
        });
        return;
    }
    let _ = par;
    for (i, row) in out.chunks_mut(n).enumerate() {
        work(i, row);
    }
}

/// Hard end data of a batch: one condition per spline, or one for all.
#[derive(Debug, Clone, Copy)]
pub enum Ends<'a> {
    /// The same condition for every spline.
    All(EndCondition),
    /// One condition per spline (length `d`).
    Each(&'a [EndCondition]),
}

impl Ends<'_> {
    fn get(&self, i: usize) -> EndCondition {
        match self {
            Ends::All(c) => *c,
            Ends::Each(v) => v[i],
        }
    }

    fn validate(&self, d: usize, what: &'static str) -> Result<()> {
        match self {
            Ends::All(c) => validate_end(Some(*c), what),
            Ends::Each(v) => {
                check_len(what, d, v.len())?;
                for (i, c) in v.iter().enumerate() {
                    validate_end(Some(*c), what).map_err(|e| e.in_spline(i))?;
                }
                Ok(())
            }
        }
    }
}

/// The energy form of a batch: shared regularisation and soft constraint times, orders and
/// weights (as in one-point dynamics, where a soft keyframe is one pose projected onto every
/// mode), with per-spline targets `targets[i·n_soft + j]` (the `target` fields of `soft` are
/// ignored).
#[derive(Debug, Clone, Copy)]
pub struct BatchEnergy<'a> {
    /// Regularisation weights α, β, γ.
    pub regularization: Regularization,
    /// Soft constraints (time, weight, order).
    pub soft: &'a [SoftConstraint],
    /// Targets, `d × soft.len()`, spline-major.
    pub targets: &'a [f64],
    /// Optional hard start condition.
    pub start: Option<Ends<'a>>,
    /// Optional hard end condition.
    pub end: Option<Ends<'a>>,
}

/// Solves batches of splines on shared knots.
#[derive(Debug, Clone)]
pub struct BatchSolver {
    knots: Vec<f64>,
    parallelism: Parallelism,
}

impl BatchSolver {
    /// A solver for the given knots (validated: `m ≥ 2`, finite, strictly increasing).
    pub fn new(knots: &[f64]) -> Result<BatchSolver> {
        check_knots(knots)?;
        Ok(BatchSolver { knots: knots.to_vec(), parallelism: Parallelism::default() })
    }

    /// Sets the parallelism.
    pub fn with_parallelism(mut self, p: Parallelism) -> BatchSolver {
        self.parallelism = p;
        self
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    fn validate(&self, params: &[ModeParams], values: &[f64]) -> Result<()> {
        let m = self.knots.len();
        check_len("values", params.len() * m, values.len())?;
        for (i, p) in params.iter().enumerate() {
            p.validate().map_err(|e| e.in_spline(i))?;
        }
        check_finite("values", values)
    }

    /// Interpolation with end conditions for every spline (see [`crate::WigglyProblem::solve_bc`]).
    /// `values[i·m + k]` is keyframe `k` of spline `i`.
    pub fn solve_bc(
        &self,
        params: &[ModeParams],
        values: &[f64],
        start: Ends<'_>,
        end: Ends<'_>,
        out: &mut SplineBatch,
    ) -> Result<()> {
        self.validate(params, values)?;
        start.validate(params.len(), "start condition")?;
        end.validate(params.len(), "end condition")?;
        out.resize(&self.knots, params, values);
        let knots = &self.knots;
        self.run(out, |ws, i, y, vel| {
            ws.prepare(&params[i], knots)?;
            solve_velocities(ws, y, start.get(i), end.get(i), vel)
        })
    }

    /// Periodic splines for every spline (each needs equal first and last keyframes).
    pub fn solve_periodic(
        &self,
        params: &[ModeParams],
        values: &[f64],
        out: &mut SplineBatch,
    ) -> Result<()> {
        self.validate(params, values)?;
        let m = self.knots.len();
        for i in 0..params.len() {
            let (first, last) = (values[i * m], values[i * m + m - 1]);
            if first != last {
                return Err(Error::PeriodicMismatch { first, last }.in_spline(i));
            }
        }
        out.resize(&self.knots, params, values);
        let knots = &self.knots;
        self.run(out, |ws, i, y, vel| {
            ws.prepare(&params[i], knots)?;
            solve_periodic(ws, y, vel)
        })
    }

    /// Energy-minimising splines for every spline (see [`crate::WigglyProblem::solve_energy`]).
    pub fn solve_energy(
        &self,
        params: &[ModeParams],
        values: &[f64],
        spec: &BatchEnergy<'_>,
        out: &mut SplineBatch,
    ) -> Result<()> {
        self.validate(params, values)?;
        spec.regularization.validate()?;
        validate_soft(spec.soft, &self.knots)?;
        let ns = spec.soft.len();
        check_len("targets", params.len() * ns, spec.targets.len())?;
        check_finite("targets", spec.targets)?;
        if let Some(s) = &spec.start {
            s.validate(params.len(), "start condition")?;
        }
        if let Some(e) = &spec.end {
            e.validate(params.len(), "end condition")?;
        }
        out.resize(&self.knots, params, values);
        let knots = &self.knots;
        self.run(out, |ws, i, y, vel| {
            ws.prepare(&params[i], knots)?;
            let tg = &spec.targets[i * ns..(i + 1) * ns];
            solve_energy_velocities(
                ws,
                &params[i],
                knots,
                y,
                &spec.regularization,
                spec.soft,
                |j| tg[j],
                spec.start.map(|s| s.get(i)),
                spec.end.map(|e| e.get(i)),
                vel,
            )
        })
    }

    /// Runs `solve(ws, i, values_i, vel_i)` and the segment finish for every spline.
    fn run(
        &self,
        out: &mut SplineBatch,
        solve: impl Fn(&mut Workspace, usize, &[f64], &mut [f64]) -> Result<()> + Sync,
    ) -> Result<()> {
        let m = self.knots.len();
        let d = out.params.len();
        if d == 0 {
            return Ok(());
        }
        let values = &out.values;
        let one = |ws: &mut Workspace,
                   i: usize,
                   vel: &mut [f64],
                   acc: &mut [f64],
                   segs: &mut [SegEval]|
         -> Result<()> {
            let y = &values[i * m..(i + 1) * m];
            solve(ws, i, y, vel)?;
            finish(&ws.setups, y, vel, segs, acc)
        };
        let chunk = |ws: &mut Workspace,
                     c: usize,
                     vel: &mut [f64],
                     acc: &mut [f64],
                     segs: &mut [SegEval]|
         -> Option<Error> {
            let k = vel.len() / m;
            for r in 0..k {
                let i = c * CHUNK + r;
                if let Err(e) = one(
                    ws,
                    i,
                    &mut vel[r * m..(r + 1) * m],
                    &mut acc[r * m..(r + 1) * m],
                    &mut segs[r * (m - 1)..(r + 1) * (m - 1)],
                ) {
                    return Some(e.in_spline(i));
                }
            }
            None
        };
        let vel = &mut out.velocities;
        let acc = &mut out.accelerations;
        let segs = &mut out.segs;
        #[cfg(feature = "parallel")]
        if self.parallelism == Parallelism::Rayon {
            use rayon::prelude::*;
            let errs: Vec<Option<Error>> = vel
                .par_chunks_mut(CHUNK * m)
                .zip(acc.par_chunks_mut(CHUNK * m))
                .zip(segs.par_chunks_mut(CHUNK * (m - 1)))
                .enumerate()
                .map_init(Workspace::new, |ws, (c, ((v, a), s))| chunk(ws, c, v, a, s))
                .collect();
            return match errs.into_iter().flatten().next() {
                Some(e) => Err(e),
                None => Ok(()),
            };
        }
        let mut ws = Workspace::new();
        for (c, ((v, a), s)) in vel
            .chunks_mut(CHUNK * m)
            .zip(acc.chunks_mut(CHUNK * m))
            .zip(segs.chunks_mut(CHUNK * (m - 1)))
            .enumerate()
        {
            if let Some(e) = chunk(&mut ws, c, v, a, s) {
                return Err(e);
            }
        }
        Ok(())
    }
}
