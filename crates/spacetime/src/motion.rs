//! A solved motion: per piece the wiggly splines of every mode, evaluated lazily as
//! `x(t) = x_b + Φ ω(t)` (thesis §2.6), at one time or in batch over a list of times with
//! `wiggly::EvalPlan` (shared segment lookup and one-step recurrences) and one dense product.

use crate::animation::{Animation, KnotKind, Pose};
use crate::error::{Error, Result};
use crate::multipoint::{
    Jet, Method, Side, blend_weights, fade_boundaries, free_continuation, join_weight, join_window,
};
use crate::preprocess::DecoupledModel;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use serde::Serialize;
use std::ops::Range;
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

/// How the solved pieces of one animation piece make its motion: `members` index
/// [`Motion::pieces`]; one-point has one member, blending one per model over the whole piece
/// (weighted by `crate::multipoint::blend_weights` on `knots`), coupling one per model
/// interval in time order.
#[derive(Debug, Clone)]
pub(crate) struct Group {
    pub(crate) method: Method,
    pub(crate) members: Range<usize>,
    pub(crate) knots: Vec<f64>,
    /// The piece's joint is cross-faded with the previous piece (`Joint::CrossFade`).
    pub(crate) fade_in: bool,
}

/// The result of [`Animation::solve`]: evaluate frames at any time in
/// `[first keyframe, last keyframe]`. At a joint the earlier piece is used (both agree on the
/// pose; the velocity may jump). A multi-point piece (§2.8) is several solved pieces: blended
/// (`x = Σ_j h_j(t) (z_j + Φ_j ω_j(t))`) or coupled (consecutive in time).
#[derive(Debug, Clone)]
pub struct Motion {
    pieces: Vec<SolvedPiece>,
    groups: Vec<Group>,
}

/// Residuals and energies of a motion ([`Motion::report`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// `E_f2` summed over pieces and modes (eq. 2.20).
    pub energy_f2: f64,
    /// `E_f2` per piece.
    pub energy_f2_per_piece: Vec<f64>,
    /// `E_f2` per piece, per mode (a multi-point piece: its models' modes one model after the
    /// other; blending weights each model's force by its `h_j`, `∫ h_j f_j²`, by Gauss–Legendre
    /// quadrature).
    pub energy_f2_per_mode: Vec<Vec<f64>>,
    /// The largest distance (per vertex, model units) of the motion from a hard full keyframe
    /// at its time — rounding in a space that contains the keyframes.
    pub keyframe_error: f64,
    /// Per piece, per keyframe (the piece's list order): the largest per-vertex distance from
    /// its pose (hard and soft: all vertices; partial: the listed vertices).
    pub keyframe_errors: Vec<Vec<f64>>,
    /// Per piece: relative residual of the soft/partial solve (the largest over its models).
    pub soft_residuals: Vec<f64>,
}

/// A solved piece and one of its runs, and the anchor of a cross-fade continuation.
type RunKey = (usize, usize, Option<f64>);

/// One solved piece's share of the motion at a time.
#[derive(Debug, Clone, Copy)]
struct Share {
    piece: usize,
    run: usize,
    /// `[h, ḣ, ḧ]`.
    h: [f64; 3],
    /// Inside a cross-fade window past the piece's own end: the piece's splines are evaluated
    /// at this time (the joint) and each mode runs on under the force it ends with
    /// ([`free_continuation`]) — not by the segment's own closed form, whose stiff modes grow
    /// like `e^{2δτ}` outside it.
    anchor: Option<f64>,
}

impl Share {
    fn new(piece: usize, run: usize, h: [f64; 3]) -> Share {
        Share { piece, run, h, anchor: None }
    }
}

impl Motion {
    /// One-point pieces, one each.
    #[allow(dead_code)]
    pub(crate) fn new(pieces: Vec<SolvedPiece>) -> Self {
        let groups = (0..pieces.len())
            .map(|p| Group {
                method: Method::OnePoint,
                members: p..p + 1,
                knots: pieces[p].knots.clone(),
                fade_in: false,
            })
            .collect();
        Motion { pieces, groups }
    }

    pub(crate) fn with_groups(pieces: Vec<SolvedPiece>, groups: Vec<Group>) -> Self {
        Motion { pieces, groups }
    }

    /// The solved pieces: one per one-point piece, one per model of a multi-point piece
    /// (blending: each over the whole piece; coupling: each over its model's interval).
    pub fn pieces(&self) -> &[SolvedPiece] {
        &self.pieces
    }

    /// The animation piece that solved piece `index` belongs to, and its method.
    pub fn piece_of(&self, index: usize) -> Option<(usize, Method)> {
        self.groups
            .iter()
            .position(|g| g.members.contains(&index))
            .map(|g| (g, self.groups[g].method))
    }

    /// The solved pieces (indices into [`Motion::pieces`]) of animation piece `piece`.
    pub fn members(&self, piece: usize) -> Option<Range<usize>> {
        self.groups.get(piece).map(|g| g.members.clone())
    }

    /// The knot times of animation piece `piece`: for a later piece its joint (the previous
    /// piece's last keyframe) first, then its keyframes by time (`None` if out of range).
    pub fn knots(&self, piece: usize) -> Option<&[f64]> {
        self.groups.get(piece).map(|g| g.knots.as_slice())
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

    fn check_time(&self, t: f64) -> Result<()> {
        if !(t >= self.start() && t <= self.end()) {
            return Err(Error::TimeOutOfRange { time: t, start: self.start(), end: self.end() });
        }
        Ok(())
    }

    /// The animation piece at `t` (at a joint: the earlier one, or the later one from the
    /// right).
    fn group_at(&self, t: f64, side: Side) -> Result<usize> {
        self.check_time(t)?;
        let end = |g: &Group| self.pieces[g.members.end - 1].end();
        let last = self.groups.len() - 1;
        Ok(match side {
            Side::Left => self.groups.iter().position(|g| t <= end(g)),
            Side::Right => self.groups[..last].iter().position(|g| t < end(g)),
        }
        .unwrap_or(last))
    }

    /// The solved pieces that make the motion of group `g` at `t`, with their weights.
    fn shares(&self, g: usize, t: f64, side: Side) -> Vec<Share> {
        let group = &self.groups[g];
        let run = |p: usize| self.pieces[p].run_of(t);
        match group.method {
            Method::OnePoint => {
                let p = group.members.start;
                vec![Share::new(p, run(p), [1.0, 0.0, 0.0])]
            }
            Method::Couple => {
                let last = group.members.end - 1;
                let p = group
                    .members
                    .clone()
                    .find(|&p| match side {
                        Side::Left => t <= self.pieces[p].end(),
                        Side::Right => p == last || t < self.pieces[p].end(),
                    })
                    .unwrap_or(last);
                vec![Share::new(p, run(p), [1.0, 0.0, 0.0])]
            }
            Method::Blend => blend_weights(&group.knots, t, side)
                .into_iter()
                .map(|(j, h)| {
                    let p = group.members.start + j;
                    Share::new(p, run(p), h)
                })
                .collect(),
        }
    }

    /// Every solved piece with weight at `t` (from `side`): the shares of the group at `t`, or
    /// inside the cross-fade window of the joint at the start of that group
    /// ([`crate::Joint::CrossFade`], [`join_window`]) its shares weighted by `H` and the previous
    /// group's shares at the joint, continued ([`Share::anchor`]), weighted by `1 − H`.
    fn shares_at(&self, t: f64, side: Side) -> Result<Vec<Share>> {
        let g = self.group_at(t, side)?;
        let fade = self.groups.get(g).filter(|b| b.fade_in && g > 0).and_then(|b| {
            join_weight(join_window(b.knots[0], b.knots[1]), t, side).map(|h| (b.knots[0], h))
        });
        let Some((tj, fade)) = fade else {
            return Ok(self.shares(g, t, side));
        };
        // The previous group at the joint: the weights there, frozen (constant 1 on the last
        // quarter of its last gap), times 1 − H; left out where H = 1 (the window's end from the
        // left), so a continuation that has grown is not evaluated at weight 0.
        let before = if fade[0] < 1.0 { self.shares(g - 1, tj, Side::Left) } else { Vec::new() };
        let before = before.into_iter().map(|s| Share {
            h: [s.h[0] * (1.0 - fade[0]), -s.h[0] * fade[1], -s.h[0] * fade[2]],
            anchor: Some(tj),
            ..s
        });
        // This group, times H (product rule with its own weights).
        let after = self.shares(g, t, side).into_iter().map(|s| {
            let (w, f) = (s.h, fade);
            let h = [
                w[0] * f[0],
                w[1] * f[0] + w[0] * f[1],
                w[2] * f[0] + 2.0 * w[1] * f[1] + w[0] * f[2],
            ];
            Share { h, ..s }
        });
        Ok(before.chain(after).collect())
    }

    fn locate(&self, t: f64) -> Result<Vec<Share>> {
        self.shares_at(t, Side::Left)
    }

    /// The samples of share `s`'s splines at `t` (its run; when anchored, every mode continued
    /// from the joint under its last force, [`free_continuation`]).
    fn samples(&self, s: &Share, t: f64) -> Result<Vec<Sample>> {
        let at = s.anchor.unwrap_or(t);
        let out = self.samples_at(s.piece, s.run, at)?;
        if s.anchor.is_none() {
            return Ok(out);
        }
        self.continued(s.piece, &out, t)
    }

    /// The samples of solved piece `p`'s run `r` at `t`.
    fn samples_at(&self, p: usize, r: usize, t: f64) -> Result<Vec<Sample>> {
        let b = &self.pieces[p].runs[r].batch;
        let plan = b.plan(&[t]).map_err(|source| Error::Spline { piece: p, source })?;
        let mut out = vec![Sample::default_at(t); b.len()];
        b.samples_into(&plan, &mut out, Parallelism::Sequential)
            .map_err(|source| Error::Spline { piece: p, source })?;
        Ok(out)
    }

    /// Solved piece `p`'s samples `at` its joint (`at[i].t` the same for all) continued to `t`,
    /// every mode under its last force ([`free_continuation`]).
    fn continued(&self, p: usize, at: &[Sample], t: f64) -> Result<Vec<Sample>> {
        at.iter()
            .zip(&self.pieces[p].params)
            .enumerate()
            .map(|(i, (q, mp))| {
                let tau = t - q.t;
                let [value, velocity, acceleration] = free_continuation(
                    mp.lambda,
                    mp.delta,
                    mp.g,
                    [q.value, q.velocity, q.acceleration],
                    q.force,
                    tau,
                );
                if !(value.is_finite() && velocity.is_finite() && acceleration.is_finite()) {
                    // An unstable mode (λ < 0) grown past f64 over the window.
                    return Err(Error::NonFinite {
                        what: format!(
                            "piece {p} mode {i} continued {tau} s past the cross-faded joint at {}",
                            q.t
                        ),
                        index: i,
                    });
                }
                Ok(Sample { t, value, velocity, acceleration, force: q.force })
            })
            .collect()
    }

    /// The solved piece with the largest weight at `t` and the mode coordinates `ω(t)` of its
    /// model (one-point and coupling: the only one).
    pub fn coordinates(&self, t: f64) -> Result<(usize, Vec<f64>)> {
        let shares = self.locate(t)?;
        let best = shares
            .iter()
            .max_by(|a, b| a.h[0].total_cmp(&b.h[0]))
            .copied()
            .ok_or(Error::TimeOutOfRange { time: t, start: self.start(), end: self.end() })?;
        Ok((best.piece, self.omega(&best, t)?))
    }

    /// Every solved piece with weight at `t`: `(piece, h(t), ω(t))`, so that
    /// `x(t) = Σ h (x_b + Φ ω)` over them (the morph-target export writes these weights).
    pub fn weighted_coordinates(&self, t: f64) -> Result<Vec<(usize, f64, Vec<f64>)>> {
        self.locate(t)?.into_iter().map(|s| Ok((s.piece, s.h[0], self.omega(&s, t)?))).collect()
    }

    fn omega(&self, s: &Share, t: f64) -> Result<Vec<f64>> {
        if s.anchor.is_some() {
            return Ok(self.samples(s, t)?.iter().map(|q| q.value).collect());
        }
        let p = s.piece;
        let b = &self.pieces[p].runs[s.run].batch;
        let plan = b.plan(&[t]).map_err(|source| Error::Spline { piece: p, source })?;
        let mut w = vec![0.0; b.len()];
        b.values_into(&plan, &mut w, Parallelism::Sequential)
            .map_err(|source| Error::Spline { piece: p, source })?;
        Ok(w)
    }

    /// The frame `x(t) = x_b + Φ ω(t)` (the path of [`Motion::frames`] for one time; a batch
    /// of uniform times uses wiggly's one-step recurrences, equal to rounding, ≤ 32 ε relative).
    pub fn frame(&self, t: f64) -> Result<Vec<f64>> {
        self.frames(&[t])
    }

    /// The velocity `ẋ(t)` (at a joint, the earlier piece's end velocity).
    pub fn velocity(&self, t: f64) -> Result<Vec<f64>> {
        Ok(self.jet(t, Side::Left)?.v)
    }

    /// `x, ẋ, ẍ` at `t` as the one-sided limit from `side` (at a joint between pieces, a
    /// switch of coupling or a fade boundary of blending the formula changes; elsewhere both
    /// sides agree). Blending: `ẋ = Σ ḣ_j x_j + h_j ẋ_j`, `ẍ = Σ ḧ_j x_j + 2ḣ_j ẋ_j + h_j ẍ_j`.
    pub fn jet(&self, t: f64, side: Side) -> Result<Jet> {
        let n = self.n();
        let mut jet = Jet { x: vec![0.0; n], v: vec![0.0; n], a: vec![0.0; n] };
        for mut share in self.shares_at(t, side)? {
            let piece = &self.pieces[share.piece];
            let h = share.h;
            // The run from the chosen side at an interior prescribed velocity (C¹ there).
            if side == Side::Right && share.anchor.is_none() {
                share.run = piece
                    .runs
                    .iter()
                    .position(|q| t < piece.knots[q.last])
                    .unwrap_or(piece.runs.len() - 1);
            }
            let s = self.samples(&share, t)?;
            let mut x = piece.model.base().to_vec();
            let mut v = vec![0.0; n];
            let mut a = vec![0.0; n];
            for (smp, c) in s.iter().zip(piece.model.modes().chunks_exact(n)) {
                for i in 0..n {
                    x[i] += smp.value * c[i];
                    v[i] += smp.velocity * c[i];
                    a[i] += smp.acceleration * c[i];
                }
            }
            for i in 0..n {
                jet.x[i] += h[0] * x[i];
                jet.v[i] += h[1] * x[i] + h[0] * v[i];
                jet.a[i] += h[2] * x[i] + 2.0 * h[1] * v[i] + h[0] * a[i];
            }
        }
        Ok(jet)
    }

    /// Frames at all `times` (any order), frame-major: frame `j` is
    /// `out[j·n .. (j+1)·n]`. Times are grouped by solved piece and run; each group is one
    /// `wiggly::EvalPlan` over all modes and one product `x_b 1ᵀ + Φ Ω` (sequential, so the
    /// result does not depend on the thread count), added to the frames with its weight.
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
        // (solved piece, run, anchor) → the frames it adds to, with their weights.
        let mut groups: Vec<(RunKey, Vec<(usize, f64)>)> = Vec::new();
        for (j, &t) in times.iter().enumerate() {
            for s in self.locate(t)? {
                let key = (s.piece, s.run, s.anchor);
                match groups.iter_mut().find(|g| g.0 == key) {
                    Some(g) => g.1.push((j, s.h[0])),
                    None => groups.push((key, vec![(j, s.h[0])])),
                }
            }
        }
        out.fill(0.0);
        let mut omega = Vec::new();
        let mut block = Vec::new();
        for ((p, r, anchor), idx) in groups {
            let piece = &self.pieces[p];
            let b = &piece.runs[r].batch;
            let d = b.len();
            let ts: Vec<f64> = idx.iter().map(|&(j, _)| times[j]).collect();
            let ng = ts.len();
            omega.clear();
            omega.resize(d * ng, 0.0);
            if let Some(tj) = anchor {
                // A cross-fade continuation: every mode running on from the joint, whose
                // samples are evaluated once for all the window's times.
                let at = self.samples_at(p, r, tj)?;
                for (q, &t) in ts.iter().enumerate() {
                    for (i, smp) in self.continued(p, &at, t)?.iter().enumerate() {
                        omega[i * ng + q] = smp.value;
                    }
                }
            } else {
                let plan = b.plan(&ts).map_err(|source| Error::Spline { piece: p, source })?;
                b.values_into(&plan, &mut omega, Parallelism::Rayon)
                    .map_err(|source| Error::Spline { piece: p, source })?;
            }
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
            for (q, &(j, h)) in idx.iter().enumerate() {
                let src = &block[q * n..(q + 1) * n];
                // One-point and coupling: h = 1 and 0 + 1·x = x exactly.
                out[j * n..(j + 1) * n].iter_mut().zip(src).for_each(|(o, x)| *o += h * x);
            }
        }
        Ok(())
    }

    /// `E_f2` per mode of animation piece `g`, its models one after the other (module docs of
    /// [`Report`]).
    fn energy_f2_of(&self, g: usize) -> Result<Vec<f64>> {
        let group = &self.groups[g];
        if group.method != Method::Blend {
            return Ok(group
                .members
                .clone()
                .flat_map(|p| self.pieces[p].energy_f2_per_mode())
                .collect());
        }
        // ∫ h_j f_j² over each window part (constant or smoothstep weights, smooth f_j): a
        // 4-panel 8-point Gauss–Legendre rule per part.
        let (nodes, weights) = gauss_legendre_8();
        let mut out = Vec::new();
        for (j, p) in group.members.clone().enumerate() {
            let piece = &self.pieces[p];
            let d = piece.model.dim();
            let mut e = vec![0.0; d];
            let mut cuts: Vec<f64> = group.knots.clone();
            cuts.extend(fade_boundaries(&group.knots));
            cuts.sort_by(f64::total_cmp);
            for w in cuts.windows(2) {
                let (a, b) = (w[0], w[1]);
                let mid = 0.5 * (a + b);
                let h_mid = blend_weights(&group.knots, mid, Side::Left)
                    .iter()
                    .find(|(k, _)| *k == j)
                    .map_or(0.0, |(_, h)| h[0]);
                let upper = blend_weights(&group.knots, b, Side::Left)
                    .iter()
                    .any(|(k, h)| *k == j && h[0] > 0.0);
                if h_mid == 0.0 && !upper {
                    continue;
                }
                const PANELS: usize = 4;
                let len = (b - a) / PANELS as f64;
                for q in 0..PANELS {
                    let c = a + (q as f64 + 0.5) * len;
                    for (x, wq) in nodes.iter().zip(&weights) {
                        let t = c + 0.5 * len * x;
                        let h = blend_weights(&group.knots, t, Side::Left)
                            .iter()
                            .find(|(k, _)| *k == j)
                            .map_or(0.0, |(_, h)| h[0]);
                        if h == 0.0 {
                            continue;
                        }
                        let s = self.samples_at(p, piece.run_of(t), t)?;
                        for (i, smp) in s.iter().enumerate() {
                            e[i] += 0.5 * len * wq * h * smp.force * smp.force;
                        }
                    }
                }
            }
            out.extend(e);
        }
        Ok(out)
    }

    /// Energies and keyframe residuals against the animation this motion was solved from.
    pub fn report(&self, anim: &Animation) -> Result<Report> {
        crate::error::check_len(
            || "pieces of the animation".into(),
            self.groups.len(),
            anim.pieces.len(),
        )?;
        let mut per_mode = Vec::with_capacity(self.groups.len());
        let mut errors = Vec::with_capacity(self.groups.len());
        let mut keyframe_error = 0.0f64;
        let mut soft = Vec::with_capacity(self.groups.len());
        for (g, piece) in anim.pieces.iter().enumerate() {
            per_mode.push(self.energy_f2_of(g)?);
            let group = &self.groups[g];
            let first = &self.pieces[group.members.start];
            soft.push(
                group.members.clone().map(|p| self.pieces[p].soft_residual).fold(0.0, f64::max),
            );
            let pd = first.model.point_dim();
            let mut e = vec![0.0; piece.keyframes.len()];
            // Every keyframe once (a coupled member holds only its own).
            let mut kinds: Vec<(usize, &KnotKind)> = Vec::new();
            for p in group.members.clone() {
                for (k, kind) in &self.pieces[p].kinds {
                    if let Some(k) = *k
                        && !kinds.iter().any(|(q, _)| *q == k)
                    {
                        kinds.push((k, kind));
                    }
                }
            }
            for (k, kind) in kinds {
                let kf = &piece.keyframes[k];
                // Evaluate in this piece's own splines (at a joint time the earlier piece of
                // `frame` would be used; both interpolate the joint).
                let mut x = vec![0.0; first.model.n()];
                for s in self.shares(g, kf.time, Side::Left) {
                    let sp = &self.pieces[s.piece];
                    let xp = sp.model.state(&self.omega(&s, kf.time)?)?;
                    x.iter_mut().zip(&xp).for_each(|(a, b)| *a += s.h[0] * b);
                }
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
        let per_piece: Vec<f64> = per_mode.iter().map(|v| v.iter().sum()).collect();
        Ok(Report {
            energy_f2: per_piece.iter().sum(),
            energy_f2_per_piece: per_piece,
            energy_f2_per_mode: per_mode,
            keyframe_error,
            keyframe_errors: errors,
            soft_residuals: soft,
        })
    }
}

/// Nodes and weights of the 8-point Gauss–Legendre rule on `[−1, 1]`.
fn gauss_legendre_8() -> ([f64; 8], [f64; 8]) {
    let x = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    let w = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    (
        [-x[3], -x[2], -x[1], -x[0], x[0], x[1], x[2], x[3]],
        [w[3], w[2], w[1], w[0], w[0], w[1], w[2], w[3]],
    )
}

trait DefaultAt {
    fn default_at(t: f64) -> Self;
}

impl DefaultAt for Sample {
    fn default_at(t: f64) -> Self {
        Sample { t, value: 0.0, velocity: 0.0, acceleration: 0.0, force: 0.0 }
    }
}
