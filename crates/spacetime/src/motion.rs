//! A solved motion: per piece the wiggly splines of every mode, evaluated lazily as
//! `x(t) = x_b + Φ ω(t)` (thesis §2.6), at one time or in batch over a list of times with
//! `wiggly::EvalPlan` (shared segment lookup and one-step recurrences) and one dense product.

use crate::animation::{Animation, KnotKind, Pose};
use crate::error::{Error, Result};
use crate::preprocess::DecoupledModel;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use serde::Serialize;
use std::sync::Arc;
use wiggly::{ModeParams, Parallelism, Sample, SplineBatch};

/// The splines of one run of a piece (knots `first..=last` of the piece, between prescribed
/// velocities; an end of the piece may hold an acceleration instead), all modes in one
/// `wiggly::SplineBatch`.
#[derive(Debug, Clone)]
pub struct RunSplines {
    pub(crate) first: usize,
    pub(crate) last: usize,
    pub(crate) batch: SplineBatch,
}

impl RunSplines {
    /// The run's first and last knot index in the piece.
    pub fn knot_range(&self) -> (usize, usize) {
        (self.first, self.last)
    }

    /// The splines (spline `i` is mode `i`).
    pub fn splines(&self) -> &SplineBatch {
        &self.batch
    }
}

/// One solved piece: its model, knots, mode parameters and splines.
#[derive(Debug, Clone)]
pub struct SolvedPiece {
    model: Arc<DecoupledModel>,
    model_index: usize,
    knots: Vec<f64>,
    params: Vec<ModeParams>,
    values: Vec<f64>,
    runs: Vec<RunSplines>,
    kinds: Vec<(Option<usize>, KnotKind)>,
    soft_residual: f64,
}

impl SolvedPiece {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        model: Arc<DecoupledModel>,
        model_index: usize,
        knots: Vec<f64>,
        params: Vec<ModeParams>,
        values: Vec<f64>,
        runs: Vec<RunSplines>,
        kinds: Vec<(Option<usize>, KnotKind)>,
        soft_residual: f64,
    ) -> Self {
        SolvedPiece { model, model_index, knots, params, values, runs, kinds, soft_residual }
    }

    /// The decoupled model of the piece.
    pub fn model(&self) -> &DecoupledModel {
        &self.model
    }

    /// Its index in [`Animation::models`].
    pub fn model_index(&self) -> usize {
        self.model_index
    }

    /// The knot times (the joint first for a later piece, then the keyframes sorted by time).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The keyframe index (in the piece's list) of each knot; `None` for the joint knot.
    pub fn knot_keyframes(&self) -> Vec<Option<usize>> {
        self.kinds.iter().map(|k| k.0).collect()
    }

    /// The mode parameters `(sλ_i, δ_i, s g_i)` used.
    pub fn params(&self) -> &[ModeParams] {
        &self.params
    }

    /// Mode coordinates at the knots (solved values at soft knots), mode-major
    /// (`[i · m + k]` for mode `i`, knot `k`).
    pub fn knot_values(&self) -> &[f64] {
        &self.values
    }

    /// The runs (split at interior prescribed velocities).
    pub fn runs(&self) -> &[RunSplines] {
        &self.runs
    }

    /// Relative residual `‖Az − b‖/‖b‖` of the soft/partial linear solve (0 without one).
    pub fn soft_residual(&self) -> f64 {
        self.soft_residual
    }

    fn start(&self) -> f64 {
        self.knots[0]
    }

    fn end(&self) -> f64 {
        self.knots[self.knots.len() - 1]
    }

    fn run_of(&self, t: f64) -> usize {
        self.runs.iter().position(|r| t <= self.knots[r.last]).unwrap_or(self.runs.len() - 1)
    }

    /// The velocity field `Φ ω̇(t)` of this piece at `t` in its range (`piece`: its index, for
    /// errors).
    pub(crate) fn velocity_at(&self, piece: usize, t: f64) -> Result<Vec<f64>> {
        let b = &self.runs[self.run_of(t)].batch;
        let plan = b.plan(&[t]).map_err(|source| Error::Spline { piece, source })?;
        let mut s = vec![Sample::default_at(t); b.len()];
        b.samples_into(&plan, &mut s, Parallelism::Sequential)
            .map_err(|source| Error::Spline { piece, source })?;
        let n = self.model.n();
        let mut v = vec![0.0; n];
        for (smp, c) in s.iter().zip(self.model.modes().chunks_exact(n)) {
            v.iter_mut().zip(c).for_each(|(a, b)| *a += smp.velocity * b);
        }
        Ok(v)
    }

    /// `E_f2` of every mode (exact segment integrals of wiggly), summed over the runs.
    pub fn energy_f2_per_mode(&self) -> Vec<f64> {
        (0..self.model.dim())
            .map(|i| {
                self.runs.iter().filter_map(|r| r.batch.spline(i)).map(|s| s.energy().f2).sum()
            })
            .collect()
    }
}

/// The result of [`Animation::solve`]: evaluate frames at any time in
/// `[first keyframe, last keyframe]`. At a joint the earlier piece is used (both agree on the
/// pose; the velocity may jump).
#[derive(Debug, Clone)]
pub struct Motion {
    pieces: Vec<SolvedPiece>,
}

/// Residuals and energies of a motion ([`Motion::report`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// `E_f2` summed over pieces and modes (eq. 2.20).
    pub energy_f2: f64,
    /// `E_f2` per piece, per mode.
    pub energy_f2_per_mode: Vec<Vec<f64>>,
    /// The largest distance (per vertex, model units) of the motion from a hard full keyframe
    /// at its time — rounding in a space that contains the keyframes.
    pub keyframe_error: f64,
    /// Per piece, per keyframe (the piece's list order): the largest per-vertex distance from
    /// its pose (hard and soft: all vertices; partial: the listed vertices).
    pub keyframe_errors: Vec<Vec<f64>>,
    /// Per piece: relative residual of the soft/partial solve.
    pub soft_residuals: Vec<f64>,
}

impl Motion {
    pub(crate) fn new(pieces: Vec<SolvedPiece>) -> Self {
        Motion { pieces }
    }

    /// The solved pieces.
    pub fn pieces(&self) -> &[SolvedPiece] {
        &self.pieces
    }

    /// First keyframe time.
    pub fn start(&self) -> f64 {
        self.pieces[0].start()
    }

    /// Last keyframe time.
    pub fn end(&self) -> f64 {
        self.pieces[self.pieces.len() - 1].end()
    }

    /// Number of full coordinates of a frame.
    pub fn n(&self) -> usize {
        self.pieces[0].model.n()
    }

    fn locate(&self, t: f64) -> Result<(usize, usize)> {
        if !(t >= self.start() && t <= self.end()) {
            return Err(Error::TimeOutOfRange { time: t, start: self.start(), end: self.end() });
        }
        let p = self.pieces.iter().position(|q| t <= q.end()).unwrap_or(self.pieces.len() - 1);
        Ok((p, self.pieces[p].run_of(t)))
    }

    /// The piece used at time `t` and the mode coordinates `ω(t)` of its model.
    pub fn coordinates(&self, t: f64) -> Result<(usize, Vec<f64>)> {
        let (p, r) = self.locate(t)?;
        let b = &self.pieces[p].runs[r].batch;
        let plan = b.plan(&[t]).map_err(|source| Error::Spline { piece: p, source })?;
        let mut w = vec![0.0; b.len()];
        b.values_into(&plan, &mut w, Parallelism::Sequential)
            .map_err(|source| Error::Spline { piece: p, source })?;
        Ok((p, w))
    }

    /// The frame `x(t) = x_b + Φ ω(t)` (the path of [`Motion::frames`] for one time; a batch
    /// of uniform times uses wiggly's one-step recurrences, equal to rounding, ≤ 32 ε relative).
    pub fn frame(&self, t: f64) -> Result<Vec<f64>> {
        self.frames(&[t])
    }

    /// The velocity `ẋ(t) = Φ ω̇(t)` (at a joint, the earlier piece's end velocity).
    pub fn velocity(&self, t: f64) -> Result<Vec<f64>> {
        let (p, _) = self.locate(t)?;
        self.pieces[p].velocity_at(p, t)
    }

    /// Frames at all `times` (any order), frame-major: frame `j` is
    /// `out[j·n .. (j+1)·n]`. Times are grouped by piece and run; each group is one
    /// `wiggly::EvalPlan` over all modes and one product `x_b 1ᵀ + Φ Ω` (sequential, so the
    /// result does not depend on the thread count).
    pub fn frames(&self, times: &[f64]) -> Result<Vec<f64>> {
        let n = self.n();
        let mut out = vec![0.0; n * times.len()];
        self.frames_into(times, &mut out)?;
        Ok(out)
    }

    /// [`Motion::frames`] into a caller buffer of length `n · times.len()`.
    pub fn frames_into(&self, times: &[f64], out: &mut [f64]) -> Result<()> {
        let n = self.n();
        crate::error::check_len(|| "frame buffer".into(), n * times.len(), out.len())?;
        let mut groups: Vec<((usize, usize), Vec<usize>)> = Vec::new();
        for (j, &t) in times.iter().enumerate() {
            let key = self.locate(t)?;
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => g.1.push(j),
                None => groups.push((key, vec![j])),
            }
        }
        let mut omega = Vec::new();
        let mut block = Vec::new();
        for ((p, r), idx) in groups {
            let piece = &self.pieces[p];
            let b = &piece.runs[r].batch;
            let d = b.len();
            let ts: Vec<f64> = idx.iter().map(|&j| times[j]).collect();
            let plan = b.plan(&ts).map_err(|source| Error::Spline { piece: p, source })?;
            let ng = ts.len();
            omega.clear();
            omega.resize(d * ng, 0.0);
            b.values_into(&plan, &mut omega, Parallelism::Rayon)
                .map_err(|source| Error::Spline { piece: p, source })?;
            block.clear();
            block.resize(n * ng, 0.0);
            let base = piece.model.base();
            for c in block.chunks_exact_mut(n) {
                c.copy_from_slice(base);
            }
            if d > 0 {
                // omega is spline-major (d × ng row-major) = column-major ng × d.
                let w = MatRef::from_column_major_slice(&omega, ng, d).transpose();
                let u = MatRef::from_column_major_slice(piece.model.modes(), n, d);
                let dst = MatMut::from_column_major_slice_mut(&mut block, n, ng);
                matmul(dst, Accum::Add, u, w, 1.0, Par::Seq);
            }
            for (q, &j) in idx.iter().enumerate() {
                out[j * n..(j + 1) * n].copy_from_slice(&block[q * n..(q + 1) * n]);
            }
        }
        Ok(())
    }

    /// Energies and keyframe residuals against the animation this motion was solved from.
    pub fn report(&self, anim: &Animation) -> Result<Report> {
        crate::error::check_len(
            || "pieces of the animation".into(),
            self.pieces.len(),
            anim.pieces.len(),
        )?;
        let mut per_mode = Vec::with_capacity(self.pieces.len());
        let mut errors = Vec::with_capacity(self.pieces.len());
        let mut keyframe_error = 0.0f64;
        for (p, (sp, piece)) in self.pieces.iter().zip(&anim.pieces).enumerate() {
            per_mode.push(sp.energy_f2_per_mode());
            let pd = sp.model.point_dim();
            let mut e = vec![0.0; piece.keyframes.len()];
            for (k, kind) in &sp.kinds {
                let Some(k) = *k else { continue };
                let kf = &piece.keyframes[k];
                // Evaluate in this piece's own splines (at a joint time the earlier piece of
                // `frame` would be used; both interpolate the joint).
                let r = sp.run_of(kf.time);
                let b = &sp.runs[r].batch;
                let plan =
                    b.plan(&[kf.time]).map_err(|source| Error::Spline { piece: p, source })?;
                let mut w = vec![0.0; b.len()];
                b.values_into(&plan, &mut w, Parallelism::Sequential)
                    .map_err(|source| Error::Spline { piece: p, source })?;
                let x = sp.model.state(&w)?;
                let dist = |a: &[f64], b: &[f64]| {
                    a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum::<f64>().sqrt()
                };
                e[k] = match &kf.pose {
                    Pose::Full(target) => x
                        .chunks(pd)
                        .zip(target.chunks(pd))
                        .map(|(a, b)| dist(a, b))
                        .fold(0.0, f64::max),
                    Pose::Partial { vertices, positions } => vertices
                        .iter()
                        .enumerate()
                        .map(|(q, &v)| {
                            dist(&x[v * pd..(v + 1) * pd], &positions[q * pd..(q + 1) * pd])
                        })
                        .fold(0.0, f64::max),
                };
                if matches!(kind, KnotKind::Hard(_)) {
                    keyframe_error = keyframe_error.max(e[k]);
                }
            }
            errors.push(e);
        }
        Ok(Report {
            energy_f2: per_mode.iter().flatten().sum(),
            energy_f2_per_mode: per_mode,
            keyframe_error,
            keyframe_errors: errors,
            soft_residuals: self.pieces.iter().map(|p| p.soft_residual).collect(),
        })
    }
}

trait DefaultAt {
    fn default_at(t: f64) -> Self;
}

impl DefaultAt for Sample {
    fn default_at(t: f64) -> Self {
        Sample { t, value: 0.0, velocity: 0.0, acceleration: 0.0, force: 0.0 }
    }
}
