//! `cargo xtask bench spacetime`: the shapes of work of thesis Table 2.1 (Xeon 3.33 GHz, one
//! thread), on one thread here too (faer `Par::Seq`, a one-thread rayon pool), with the
//! thesis' figure as the peer (`ratio` = thesis / ours).
//!
//! * **Dinosaur-size** (thesis: 28k vertices, 5 splines of dimension 18, 11 keyframes,
//!   tp 505 s, tu 0.6 s): a generated creature-shaped closed shell of 27 338 vertices (an
//!   elongated rounded box, jittered, its cross-sections scaled along the body and the tail
//!   raised: triangle areas span 600×, no symmetry left), standing on a fixed patch of its belly;
//!   11 distinct poses (head and tail bends, a tail twist and a head sway of increasing
//!   amplitude), 5 compound pieces of 3 poses each (consecutive pieces share their joint
//!   keyframe), each piece its own Algorithm 2 space with 5 modes per keyframe:
//!   3 keyframe differences + 15 modes = dimension 18. Rows: the preprocess (rest Hessian and
//!   5 `spacetime::preprocess` calls with `ShellPoseModes`; goal ≤ 30 s), the update
//!   (`Animation::solve`, goal ≤ 1 ms) and 60 frames of positions (`Motion::frames_into` into a
//!   preallocated buffer, goal ≤ 50 ms).
//! * **Dinosaur-size, multi-point** (thesis §2.8, linearised at every keyframe; the thesis' tp
//!   505 s "with blending" and tu 0.6 s as the peers): the same shell, poses and pieces; the
//!   shell's gradient and Hessian at each of the 11 poses, then per piece one
//!   `spacetime::preprocess_many` of its 3 linearisations in one Algorithm 2 space (goal
//!   ≤ 40 s); the update `Animation::solve_cached` with method Blend (goal ≤ 2 ms) and Couple
//!   (goal ≤ 5 ms), with the smallest λ of every piece's models in the notes.
//! * **Block, full space** (thesis: 450 vertices, tp 83 s, tu 0.54 s): the closed shell of a
//!   1 × 1 × 1.25 box (8 × 8 × 10 cells, 450 vertices, 1350 coordinates), the jumping block's
//!   3 pieces and 6 keyframes (base fixed in the first and last piece, free in between).
//!   Rows: the preprocess (two `Space::Full` models; goal ≤ 5 s) and the update (goal ≤ 5 ms).

use super::BenchRow;
use super::cpu::{best_of, process_cpu_seconds};
use super::spectral::{breakdown, peak_rss_mib};
use crate::fixtures::BoxError;
use dynamics::constraints::{Constraints, Subspace};
use dynamics::linear::LinearOptions;
use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use eigen::{EigenOptions, Mass, NoProgress, Progress, Shift, lowest_eigenpairs};
use mesh_core::generate::{self, BlockParams, RoundedBoxParams};
use mesh_core::{TriMesh, Vec3};
use spacetime::{
    Animation, Damping, Joint, Keyframe, LinearisedModel, Piece, PoseModes, PreprocessOptions,
    ReducedSpec, ShellPoseModes, Space, Velocity, preprocess, preprocess_many,
};
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;
use wiggly::{BatchSolver, EndCondition, Ends, SplineBatch};

/// Timed repetitions of the update and frame rows (best is reported).
const REPEAT: usize = 20;
/// Dinosaur: keyframes, pieces, modes per keyframe, frames.
pub(super) const DINO_KEYFRAMES: usize = 11;
pub(super) const DINO_PIECES: usize = 5;
pub(super) const DINO_K: usize = 5;
const FRAMES: usize = 60;
/// Keyframe spacing of the dinosaur (s).
pub(super) const DINO_DT: f64 = 0.4;
/// The fixed slab of the dinosaur: poses leave every point with `X0 ≤ x ≤ X1` in place.
const X0: f64 = 1.4;
const X1: f64 = 2.2;
/// The thesis' machine, as the peers are named.
pub(super) const THESIS: &str = "thesis Table 2.1 (Xeon 3.33 GHz, one thread)";

/// Reset the peak to the current resident size (Linux ≥ 4.0: `5` to `/proc/self/clear_refs`);
/// whether it worked.
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// The smallest of `REPEAT` values of `f` (a closure that times its own work).
fn min_seconds(mut f: impl FnMut() -> Result<f64, BoxError>) -> Result<f64, BoxError> {
    let mut best = f64::INFINITY;
    for _ in 0..REPEAT {
        best = best.min(f()?);
    }
    Ok(best)
}

/// The process CPU seconds since `c0` beside the wall time (on a shared machine the wall time
/// of one thread exceeds its CPU time when other work runs).
fn cpu_note(c0: Option<f64>, wall: f64) -> String {
    match c0.zip(process_cpu_seconds()) {
        Some((a, b)) => format!("CPU {:.1} s for {wall:.1} s wall", b - a),
        None => "CPU time not readable".into(),
    }
}

fn goal(value: f64, goal: f64, unit: &str) -> String {
    let verdict = if value <= goal { "met" } else { "MISSED" };
    format!("goal ≤ {goal} {unit}: {verdict}")
}

fn thesis_row(name: &str, value: f64, unit: &str, thesis: f64, notes: String) -> BenchRow {
    BenchRow {
        name: name.into(),
        value,
        unit: unit.into(),
        peer: Some(THESIS.into()),
        peer_value: Some(thesis),
        ratio: Some(thesis / value),
        notes,
    }
}

/// The creature: an elongated rounded box (4 × 1 × 1, fillet 0.2, resolution 30: 27 338
/// vertices), every vertex jittered by up to 0.005 (a quarter of the smallest cell), then its
/// cross-sections scaled about the body axis by `r(x)` (tail 0.3, belly 1.3, neck 0.4, head
/// 0.75) and the tail raised. Returns the mesh and its fixed vertices (the belly patch
/// `y < 0.05`, `1.5 ≤ x ≤ 2.1` of the box, inside the fixed slab).
pub(super) fn dino_mesh() -> Result<(TriMesh, Vec<bool>), BoxError> {
    let g = generate::rounded_box(&RoundedBoxParams {
        size: [4.0, 1.0, 1.0],
        radius: 0.2,
        segments: 4,
        resolution: 30,
    })?;
    let fixed: Vec<bool> =
        g.mesh.positions().iter().map(|p| p.y < 0.05 && (1.5..=2.1).contains(&p.x)).collect();
    let jittered = generate::jittered(&g.mesh, 0.005, 17)?;
    let bump = |x: f64, c: f64, w: f64| (-((x - c) / w).powi(2)).exp();
    let warped = jittered
        .positions()
        .iter()
        .map(|p| {
            let r = 0.3 + 1.0 * bump(p.x, 1.8, 0.8) + 0.45 * bump(p.x, 3.7, 0.25);
            let tail = (1.0 - p.x).max(0.0);
            Vec3::new(p.x, 0.5 + r * (p.y - 0.5) + 0.25 * tail * tail, 0.5 + r * (p.z - 0.5))
        })
        .collect();
    Ok((jittered.with_positions(warped)?, fixed))
}

/// Rotate `(a, b)` by `angle` about `(ca, cb)`.
fn rotate(a: f64, b: f64, ca: f64, cb: f64, angle: f64) -> (f64, f64) {
    let (s, c) = angle.sin_cos();
    let (u, v) = (a - ca, b - cb);
    (ca + c * u - s * v, cb + s * u + c * v)
}

/// Pose `k` of the dinosaur: beyond the fixed slab, the head bends up or down (about z through
/// `(X1, 0.5)`) and sways (about y), the tail bends (about z through `(X0, 0.5)`) and twists
/// (about the body axis), each by an angle growing as the square of the distance into the
/// head or tail (C¹ at the slab); the amplitudes grow with `k`. Points in the slab keep their
/// coordinates bit for bit.
pub(super) fn dino_pose(rest: &[Vec3], k: usize) -> Vec<f64> {
    let grow = (k + 1) as f64 / DINO_KEYFRAMES as f64;
    let kf = k as f64;
    let head_bend = 0.6 * grow * (0.9 * kf).cos();
    let head_sway = 0.4 * grow * (1.1 * kf + 0.2).sin();
    let tail_bend = 0.5 * grow * (0.7 * kf + 0.5).sin();
    let tail_twist = 0.4 * grow * (1.3 * kf + 1.0).cos();
    let mut out = Vec::with_capacity(3 * rest.len());
    for p in rest {
        let (mut x, mut y, mut z) = (p.x, p.y, p.z);
        if x > X1 {
            let t = ((x - X1) / (4.0 - X1)).powi(2);
            (x, z) = rotate(x, z, X1, 0.5, head_sway * t);
            (x, y) = rotate(x, y, X1, 0.5, head_bend * t);
        } else if x < X0 {
            let t = ((X0 - x) / X0).powi(2);
            (y, z) = rotate(y, z, 0.5, 0.5, tail_twist * t);
            (x, y) = rotate(x, y, X0, 0.5, tail_bend * t);
        }
        out.extend_from_slice(&[x, y, z]);
    }
    out
}

/// Per-pose modes shared between pieces: a joint keyframe is a pose of two pieces, and its
/// modes are computed once (11 eigensolves for 15 pose slots, as the thesis' 11 keyframes).
struct SharedModes<'a> {
    inner: ShellPoseModes<'a>,
    cache: RefCell<HashMap<usize, Vec<Vec<f64>>>>,
    /// Eigensolves done and their seconds (pose Hessian + Lanczos).
    solves: Cell<usize>,
    seconds: Cell<f64>,
}

/// The [`PoseModes`] of one piece: local pose `i` is keyframe `keyframes[i]`.
struct PieceModes<'a, 'b> {
    shared: &'b SharedModes<'a>,
    keyframes: Vec<usize>,
}

impl PoseModes for PieceModes<'_, '_> {
    fn modes(
        &self,
        index: usize,
        pose: &[f64],
        subspace: &Subspace,
        k: usize,
        progress: &dyn Progress,
    ) -> spacetime::Result<Vec<Vec<f64>>> {
        let key = self.keyframes[index];
        if let Some(m) = self.shared.cache.borrow().get(&key) {
            return Ok(m.clone());
        }
        let t0 = Instant::now();
        let m = self.shared.inner.modes(index, pose, subspace, k, progress)?;
        self.shared.seconds.set(self.shared.seconds.get() + t0.elapsed().as_secs_f64());
        self.shared.solves.set(self.shared.solves.get() + 1);
        self.shared.cache.borrow_mut().insert(key, m.clone());
        Ok(m)
    }
}

fn fixed_subspace(fixed: &[bool]) -> Result<Subspace, BoxError> {
    let mut c = Constraints::new(fixed.len(), 3);
    for (v, _) in fixed.iter().enumerate().filter(|f| *f.1) {
        c.fix_point(v)?;
    }
    Ok(c.subspace()?)
}

/// Seconds of the keyframe and velocity projections that `Animation::solve` does for `anim`
/// (`ω = ΦᵀM(x − x_b)` per knot pose, `ψ = ΦᵀMv` per end velocity, zero fields included), by
/// the public `DecoupledModel::coordinates` / `velocity_coordinates`: the part of the update
/// that is not wiggly.
fn projection_seconds(anim: &Animation) -> Result<f64, BoxError> {
    let n = anim.models[0].n();
    let zero = vec![0.0; n];
    let t0 = Instant::now();
    let mut joint: Option<&Vec<f64>> = None;
    for piece in &anim.pieces {
        let m = &anim.models[piece.model];
        let mut knots = 0;
        if let Some(x) = joint {
            std::hint::black_box(m.coordinates(x)?);
            std::hint::black_box(m.velocity_coordinates(&zero)?);
            knots += 1;
        }
        for (i, kf) in piece.keyframes.iter().enumerate() {
            if let spacetime::Pose::Full(x) = &kf.pose {
                std::hint::black_box(m.coordinates(x)?);
                let end = i + 1 == piece.keyframes.len() || (knots == 0 && i == 0);
                if end || kf.velocity.is_some() {
                    std::hint::black_box(m.velocity_coordinates(&zero)?);
                }
                if i + 1 == piece.keyframes.len() {
                    joint = Some(x);
                }
            }
        }
    }
    Ok(t0.elapsed().as_secs_f64())
}

/// Seconds of the same knot-pose projections as [`projection_seconds`] done as one dense
/// product per piece, `Ω = Φᵀ [M(x_k − x_b)]_k` (faer `matmul`, sequential), zero velocities
/// skipped: what the update's projections could cost (a measurement for the notes only).
fn projection_by_product_seconds(anim: &Animation) -> Result<f64, BoxError> {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, Mat, MatRef, Par};
    let t0 = Instant::now();
    let mut joint: Option<&Vec<f64>> = None;
    for piece in &anim.pieces {
        let m = &anim.models[piece.model];
        let spacetime::MassMatrix::Lumped(mass) = m.mass() else {
            return Err("lumped mass expected".into());
        };
        let mut xs: Vec<&Vec<f64>> = joint.into_iter().collect();
        for kf in &piece.keyframes {
            if let spacetime::Pose::Full(x) = &kf.pose {
                xs.push(x);
            }
        }
        joint = xs.last().copied();
        let (n, d, base) = (m.n(), m.dim(), m.base());
        let y = Mat::<f64>::from_fn(n, xs.len(), |i, j| mass[i] * (xs[j][i] - base[i]));
        let phi = MatRef::from_column_major_slice(m.modes(), n, d);
        let mut omega = Mat::<f64>::zeros(d, xs.len());
        matmul(omega.as_mut(), Accum::Replace, phi.transpose(), y.as_ref(), 1.0, Par::Seq);
        std::hint::black_box(omega);
    }
    Ok(t0.elapsed().as_secs_f64())
}

/// The update rows' timings of `anim` (best of [`REPEAT`] each): the first solve, which
/// projects every keyframe (`Φ` read once per piece), and the update after an edit of times,
/// weights, damping or stiffness, which reuses those projections (`Projection`); with the
/// replayed parts of [`update_split`].
struct Updates {
    first: f64,
    update: f64,
    motion: spacetime::Motion,
    proj: f64,
    wiggly: f64,
    product: f64,
}

fn updates(anim: &Animation) -> Result<Updates, BoxError> {
    let (first, r) = best_of(REPEAT, || anim.solve());
    r?;
    let mut cache = spacetime::Projection::new();
    anim.solve_cached(&mut cache)?;
    let (update, motion) = best_of(REPEAT, || anim.solve_cached(&mut cache));
    let motion = motion?;
    Ok(Updates {
        first: first.wall,
        update: update.wall,
        proj: min_seconds(|| projection_seconds(anim))?,
        wiggly: min_seconds(|| wiggly_seconds(&motion))?,
        product: min_seconds(|| projection_by_product_seconds(anim))?,
        motion,
    })
}

/// Where an update goes: the projections, the wiggly solves (each timed alone, best of
/// [`REPEAT`]) and the rest of `Animation::solve` (validation, allocation, copies).
fn update_split(total: f64, proj: f64, product: f64, wig: f64, knots: usize) -> String {
    format!(
        "of it (each part replayed alone, best of {REPEAT}): projecting the {knots} knot poses and their end velocities (ΦᵀM(x − x_b) and ΦᵀMv by DecoupledModel::coordinates / velocity_coordinates, zero velocities included) {:.2} ms (the pose projections as one faer product per piece, zero velocities skipped: {:.2} ms), the wiggly solves (BatchSolver::new + solve_bc per run) {:.3} ms, the rest ≈ {:.2} ms",
        proj * 1e3,
        product * 1e3,
        wig * 1e3,
        (total - proj - wig).max(0.0) * 1e3
    )
}

/// Seconds of the wiggly part of `Animation::solve` alone: per piece and run, the
/// `wiggly::BatchSolver` over all modes with the solved knot values and zero end velocities
/// (the same work as the solve's, which has the prescribed ones).
fn wiggly_seconds(motion: &spacetime::Motion) -> Result<f64, BoxError> {
    let mut batch = SplineBatch::new();
    let t0 = Instant::now();
    for piece in motion.pieces() {
        let (knots, params, values) = (piece.knots(), piece.params(), piece.knot_values());
        let (m, d) = (knots.len(), params.len());
        for run in piece.runs() {
            let (a, b) = run.knot_range();
            let mr = b - a + 1;
            let mut y = vec![0.0; d * mr];
            for i in 0..d {
                y[i * mr..(i + 1) * mr].copy_from_slice(&values[i * m + a..=i * m + b]);
            }
            let solver = BatchSolver::new(&knots[a..=b])?;
            let zero = Ends::All(EndCondition::Velocity(0.0));
            solver.solve_bc(
                params,
                &y,
                zero,
                Ends::All(EndCondition::Velocity(0.0)),
                &mut batch,
            )?;
        }
    }
    Ok(t0.elapsed().as_secs_f64())
}

/// Where one pose eigensolve of the dinosaur goes (the work of `ShellPoseModes::modes`,
/// replayed outside the timed preprocess): shell on the pose, rest gradient and Hessian,
/// projection to the fixed subspace, then `eigen::lowest_eigenpairs` with `dynamics`' rest
/// shift — once as `linearise` runs it (certified), once without the inertia certificate.
fn pose_eigensolve_breakdown(
    mesh: &TriMesh,
    pose: &[f64],
    sub: &Subspace,
    params: &ShellParams,
) -> Result<String, BoxError> {
    let t0 = Instant::now();
    let points = pose.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let model = MeshModel::shell(&mesh.with_positions(points)?, params, 0.0)?;
    let (_, k) = model.potential.rest_gradient_and_hessian(&model.rest)?;
    let t_hess = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let kc = sub.project(&k)?;
    let mc = sub.project_diagonal(&model.mass)?;
    let t_proj = t1.elapsed().as_secs_f64();
    // dynamics::linear's rest shift: σ = −1e-8 tr K / tr M.
    let tr = eigen::diagonal_of(&kc).iter().sum::<f64>() / mc.iter().sum::<f64>();
    let opts = EigenOptions::default().with_shift(Shift::Below(-1e-8 * tr));
    let variants = [
        ("as linearise runs it (tol 3e-13, certified)", opts.clone()),
        ("without the inertia certificate", opts.clone().with_certify(false)),
        ("without the certificate, tol 1e-9", opts.clone().with_certify(false).with_tol(1e-9)),
    ];
    let mut parts = Vec::new();
    for (label, o) in &variants {
        let reset = reset_peak_rss();
        let (t, info) = best_of(1, || lowest_eigenpairs(&kc, Mass::Diagonal(&mc), DINO_K, o));
        let info = info?;
        let peak = peak_rss_mib()
            .filter(|_| reset)
            .map_or(String::new(), |p| format!(", VmHWM {p:.0} MiB"));
        let worst = info.residuals.iter().take(DINO_K).fold(0.0f64, |a, &b| a.max(b));
        parts.push(format!(
            "{label}: {:.2} s [{}; backward error ≤ {worst:.0e}{peak}]",
            t.wall,
            breakdown(&info)
        ));
    }
    Ok(format!(
        "one pose eigensolve replayed (pose 5, {} free coordinates): shell + rest gradient and Hessian {t_hess:.2} s, projection {t_proj:.2} s, then eigen::lowest_eigenpairs (k = {DINO_K}, rest shift) {}",
        kc.nrows(),
        parts.join("; ")
    ))
}

/// The outputs of [`dino_preprocess`].
struct DinoPre {
    models: Vec<Arc<spacetime::DecoupledModel>>,
    /// Seconds of the rest gradient and Hessian (`LinearisedModel`).
    t_lin: f64,
    /// `preprocess_seconds` of each piece.
    per_piece: Vec<f64>,
    /// Pose eigensolves done, and their seconds.
    solves: usize,
    solve_seconds: f64,
}

/// The dinosaur's preprocess: the shell linearised at rest, then one Algorithm 2 model per
/// piece from its 3 poses (`ShellPoseModes` with `options`, joint poses' modes shared).
fn dino_preprocess(
    mesh: &TriMesh,
    params: &ShellParams,
    poses: &[Vec<f64>],
    sub: &Subspace,
    options: LinearOptions,
) -> Result<DinoPre, BoxError> {
    let t0 = Instant::now();
    let model = MeshModel::shell_with_gravity(mesh, params, [0.0, -9.81, 0.0])?;
    let lin = LinearisedModel::from_mesh_model(&model, None)?;
    let t_lin = t0.elapsed().as_secs_f64();
    let shared = SharedModes {
        inner: ShellPoseModes { mesh, params: *params, options },
        cache: RefCell::new(HashMap::new()),
        solves: Cell::new(0),
        seconds: Cell::new(0.0),
    };
    let mut models = Vec::with_capacity(DINO_PIECES);
    let mut per_piece = Vec::with_capacity(DINO_PIECES);
    for p in 0..DINO_PIECES {
        let ks: Vec<usize> = (2 * p..=2 * p + 2).collect();
        let spec = ReducedSpec::new(ks.iter().map(|&k| poses[k].clone()).collect(), DINO_K);
        let pm = PieceModes { shared: &shared, keyframes: ks };
        let dec = preprocess(
            &lin,
            sub,
            &Space::Reduced(spec),
            Some(&pm),
            &PreprocessOptions::default(),
            &NoProgress,
        )?;
        per_piece.push(dec.preprocess_seconds());
        models.push(Arc::new(dec));
    }
    Ok(DinoPre {
        models,
        t_lin,
        per_piece,
        solves: shared.solves.get(),
        solve_seconds: shared.seconds.get(),
    })
}

fn dino(rows: &mut Vec<BenchRow>) -> Result<(), BoxError> {
    eprintln!("bench spacetime: dinosaur-size shell (mesh and 11 poses)");
    let (mesh, fixed) = dino_mesh()?;
    let nv = mesh.n_vertices();
    let areas = mesh_core::geometry::triangle_areas(&mesh);
    let (amin, amax) = areas.iter().fold((f64::MAX, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let n_fixed = fixed.iter().filter(|f| **f).count();
    let params = ShellParams::default();
    let poses: Vec<Vec<f64>> =
        (0..DINO_KEYFRAMES).map(|k| dino_pose(mesh.positions(), k)).collect();
    let times: Vec<f64> = (0..DINO_KEYFRAMES).map(|k| DINO_DT * k as f64).collect();
    let sub = fixed_subspace(&fixed)?;
    let reset = reset_peak_rss();
    let rss_before = peak_rss_mib();
    eprintln!(
        "bench spacetime: dinosaur preprocess ({nv} vertices, {DINO_PIECES} pieces, one thread)"
    );
    let c0 = process_cpu_seconds();
    let t0 = Instant::now();
    let pre = dino_preprocess(&mesh, &params, &poses, &sub, spacetime::pose_mode_options())?;
    let t_pre = t0.elapsed().as_secs_f64();
    let cpu = cpu_note(c0, t_pre);
    let peak = peak_rss_mib();
    let DinoPre { models, t_lin, per_piece, solves, solve_seconds } = pre;
    let dims: Vec<usize> = models.iter().map(|m| m.dim()).collect();
    let kernels: Vec<usize> = models.iter().map(|m| m.kernel().dim).collect();
    eprintln!("bench spacetime: dinosaur, one pose eigensolve replayed for its breakdown");
    let probe = pose_eigensolve_breakdown(&mesh, &poses[5], &sub, &params)?;
    let worst_ritz =
        models.iter().flat_map(|m| m.residuals().iter().copied()).fold(0.0f64, f64::max);

    // The animation: piece 0 = keyframes 0, 1, 2; piece p > 0 starts at the previous piece's
    // last keyframe (the joint) and adds keyframes 2p + 1, 2p + 2.
    let pieces = (0..DINO_PIECES)
        .map(|p| {
            let ks = if p == 0 { vec![0, 1, 2] } else { vec![2 * p + 1, 2 * p + 2] };
            Piece {
                model: p,
                models: Vec::new(),
                keyframes: ks.iter().map(|&k| Keyframe::hard(times[k], poses[k].clone())).collect(),
                joint: Joint::Smooth,
            }
        })
        .collect();
    let anim = Animation {
        models,
        pieces,
        damping: Damping { alpha: 0.1, beta: 0.001 },
        stiffness_scale: 1.0,
        method: spacetime::Method::OnePoint,
    };
    eprintln!("bench spacetime: dinosaur update and frames");
    let Updates { first, update, motion, proj: t_proj, wiggly: t_wig, product: t_prod } =
        updates(&anim)?;
    let report = motion.report(&anim)?;
    let end = times[DINO_KEYFRAMES - 1];
    let frame_times: Vec<f64> = (0..FRAMES).map(|j| end * j as f64 / (FRAMES - 1) as f64).collect();
    let mut buf = vec![0.0; 3 * nv * FRAMES];
    let (tf, r) = best_of(REPEAT, || motion.frames_into(&frame_times, &mut buf));
    r?;
    if buf.iter().any(|v| !v.is_finite()) {
        return Err("bench spacetime: non-finite frame".into());
    }

    let mem = match (peak, rss_before) {
        (Some(p), Some(b)) if reset => {
            format!(
                "peak memory (VmHWM, reset before the preprocess) {p:.0} MiB ({b:.0} MiB resident before)"
            )
        }
        (Some(p), _) => {
            format!("peak memory (VmHWM of the whole process; reset unavailable) {p:.0} MiB")
        }
        _ => "peak memory not readable".into(),
    };
    let shape = format!(
        "{nv} vertices ({n_fixed} fixed), triangle areas {amin:.1e} to {amax:.1e} ({:.0}×); shell bending 1, stretch 100, density 1, gravity (0, −9.81, 0); {DINO_KEYFRAMES} keyframes every {DINO_DT} s, {DINO_PIECES} pieces of 3, dims {dims:?}, kernels {kernels:?}",
        amax / amin
    );
    let pieces_s: Vec<String> = per_piece.iter().map(|s| format!("{s:.2}")).collect();
    rows.push(thesis_row(
        "spacetime_dino_preprocess",
        t_pre,
        "s",
        505.0,
        format!(
            "{shape}; rest gradient + Hessian (LinearisedModel) {t_lin:.2} s, then 5 × spacetime::preprocess (Algorithm 2, k = {DINO_K}, ShellPoseModes in the fixed subspace, spacetime::pose_mode_options: no inertia certificate) {} s each; inside them {} pose eigensolves (pose Hessian + Lanczos, joint poses shared between their two pieces) {:.2} s ({:.2} s each), the rest (SVD of 18 columns, V^T K V, Ritz residuals) {:.2} s; worst Ritz residual {worst_ritz:.1e} (reduced modes against the full model: the keyframe differences are not eigenvectors); {probe}; {mem}; one thread (faer Par::Seq, one-thread rayon pool), one run, {cpu}; {}",
            pieces_s.join(", "),
            solves,
            solve_seconds,
            solve_seconds / solves.max(1) as f64,
            t_pre - t_lin - solve_seconds,
            goal(t_pre, 30.0, "s")
        ),
    ));
    let tu_ms = update * 1e3;
    rows.push(thesis_row(
        "spacetime_dino_update",
        tu_ms,
        "ms",
        600.0,
        format!(
            "Animation::solve_cached with the keyframes' projections kept (spacetime::Projection): every wiggly coefficient of the 5 pieces (d = 18 each, 11 hard keyframes, rest at the ends and joints), α = 0.1, β = 0.001; the first solve, projecting every pose too, {:.2} ms; {}; keyframe error {:.1e}, E_f2 {:.3e}; one thread, best of {REPEAT}; {}",
            first * 1e3,
            update_split(first, t_proj, t_prod, t_wig, DINO_KEYFRAMES + DINO_PIECES - 1),
            report.keyframe_error,
            report.energy_f2,
            goal(tu_ms, 1.0, "ms")
        ),
    ));
    let tf_ms = tf.wall * 1e3;
    rows.push(BenchRow {
        name: "spacetime_dino_frames60".into(),
        value: tf_ms,
        unit: "ms".into(),
        peer: None,
        peer_value: None,
        ratio: None,
        notes: format!(
            "Motion::frames_into: {FRAMES} uniform times on [0, {end}] s, all {} coordinates each, into a preallocated {:.0} MB buffer (x_b 1ᵀ + Φ Ω per piece); no thesis figure; one thread, best of {REPEAT}; {}",
            3 * nv,
            (buf.len() * 8) as f64 / 1e6,
            goal(tf_ms, 50.0, "ms")
        ),
    });
    Ok(())
}

/// The outputs of [`dino_multipoint_preprocess`].
struct DinoMultiPre {
    /// 3 models per piece (knot order), 15 in all.
    models: Vec<Arc<spacetime::DecoupledModel>>,
    /// Seconds of the 11 pose Hessians (`LinearisedModel::from_mesh_model` at each pose).
    t_hessians: f64,
    /// Pose eigensolves done, and their seconds (inside `preprocess_many`).
    solves: usize,
    solve_seconds: f64,
    /// Seconds of each piece's `preprocess_many` (its Algorithm 2 space and 3 decouplings).
    per_piece: Vec<f64>,
}

/// Multi-point preprocess of the dinosaur (thesis §2.8, linearised at every keyframe): the
/// shell's gradient and Hessian at each of the 11 poses (`LinearisedModel::from_mesh_model`
/// with `Some(pose)`; a joint pose's once), then per piece one `preprocess_many` of its 3
/// linearisations in one Algorithm 2 space of its 3 poses (base the first, k = 5, joint poses'
/// modes shared between pieces). A Hessian is dropped once no later piece needs it.
fn dino_multipoint_preprocess(
    mesh: &TriMesh,
    params: &ShellParams,
    poses: &[Vec<f64>],
    sub: &Subspace,
) -> Result<DinoMultiPre, BoxError> {
    let model = MeshModel::shell_with_gravity(mesh, params, [0.0, -9.81, 0.0])?;
    let shared = SharedModes {
        inner: ShellPoseModes { mesh, params: *params, options: spacetime::pose_mode_options() },
        cache: RefCell::new(HashMap::new()),
        solves: Cell::new(0),
        seconds: Cell::new(0.0),
    };
    let mut lin: HashMap<usize, LinearisedModel> = HashMap::new();
    let mut t_hessians = 0.0;
    let mut models = Vec::with_capacity(3 * DINO_PIECES);
    let mut per_piece = Vec::with_capacity(DINO_PIECES);
    for p in 0..DINO_PIECES {
        let ks: Vec<usize> = (2 * p..=2 * p + 2).collect();
        lin.retain(|&k, _| k >= 2 * p);
        for &k in &ks {
            if let std::collections::hash_map::Entry::Vacant(e) = lin.entry(k) {
                let t0 = Instant::now();
                e.insert(LinearisedModel::from_mesh_model(&model, Some(&poses[k]))?);
                t_hessians += t0.elapsed().as_secs_f64();
            }
        }
        let refs: Vec<&LinearisedModel> = ks.iter().map(|k| &lin[k]).collect();
        let spec = ReducedSpec::new(ks.iter().map(|&k| poses[k].clone()).collect(), DINO_K);
        let pm = PieceModes { shared: &shared, keyframes: ks.clone() };
        let t0 = Instant::now();
        let decs = preprocess_many(
            &refs,
            sub,
            &Space::Reduced(spec),
            Some(&pm),
            &PreprocessOptions::default(),
            &NoProgress,
        )?;
        per_piece.push(t0.elapsed().as_secs_f64());
        models.extend(decs.into_iter().map(Arc::new));
    }
    Ok(DinoMultiPre {
        models,
        t_hessians,
        solves: shared.solves.get(),
        solve_seconds: shared.seconds.get(),
        per_piece,
    })
}

/// Seconds of the coupled solves alone that `Animation::solve` does for a `Method::Couple`
/// animation with velocity-0 ends and joints (per piece: `wiggly::CoupledProblem::solve` with
/// the models' mode parameters, the knot poses' coordinates and the changes of basis
/// precomputed), for the breakdown of the couple update.
fn coupled_solve_seconds(anim: &Animation, motion: &spacetime::Motion) -> Result<f64, BoxError> {
    use wiggly::{CoupledProblem, EndCondition, Transition};
    let mut problems = Vec::with_capacity(anim.pieces.len());
    let mut joint: Option<&Vec<f64>> = None;
    for (p, piece) in anim.pieces.iter().enumerate() {
        let members = motion.members(p).ok_or("couple: a piece has no members")?;
        // The knot poses: the joint pose of a later piece, then the keyframes by time.
        let mut kfs: Vec<&Keyframe> = piece.keyframes.iter().collect();
        kfs.sort_by(|a, b| a.time.total_cmp(&b.time));
        let mut knots: Vec<(f64, &Vec<f64>)> = joint.map(|x| (f64::NAN, x)).into_iter().collect();
        for kf in kfs {
            let spacetime::Pose::Full(x) = &kf.pose else {
                return Err("couple: full keyframes expected".into());
            };
            knots.push((kf.time, x));
        }
        joint = knots.last().map(|k| k.1);
        let (mut times, mut params, mut values) = (Vec::new(), Vec::new(), Vec::new());
        let last = members.len() - 1;
        for (j, sp) in members.map(|q| &motion.pieces()[q]).enumerate() {
            // Member j's knots: [t_0, s_0], [s_{j−1}, t_j, s_j], [s_{n−2}, t_{n−1}].
            let kn = sp.knots();
            times.push(if j == 0 {
                kn[0]
            } else if j == last {
                kn[kn.len() - 1]
            } else {
                kn[1]
            });
            params.push(sp.params().to_vec());
            values.push(sp.model().coordinates(knots[j].1)?);
        }
        let mut transitions = Vec::new();
        for w in piece.models.windows(2) {
            let (matrix, offset) = anim.models[w[1]].change_of_basis(&anim.models[w[0]])?;
            transitions.push(Transition { matrix, offset });
        }
        let zero = vec![EndCondition::Velocity(0.0); params[0].len()];
        problems.push(CoupledProblem::new(
            &times,
            params,
            values,
            transitions,
            zero.clone(),
            zero,
        )?);
    }
    let t0 = Instant::now();
    for q in &problems {
        std::hint::black_box(q.solve()?);
    }
    Ok(t0.elapsed().as_secs_f64())
}

fn dino_multipoint(rows: &mut Vec<BenchRow>) -> Result<(), BoxError> {
    eprintln!("bench spacetime: dinosaur multi-point (mesh and 11 poses)");
    let (mesh, fixed) = dino_mesh()?;
    let nv = mesh.n_vertices();
    let params = ShellParams::default();
    let poses: Vec<Vec<f64>> =
        (0..DINO_KEYFRAMES).map(|k| dino_pose(mesh.positions(), k)).collect();
    let times: Vec<f64> = (0..DINO_KEYFRAMES).map(|k| DINO_DT * k as f64).collect();
    let sub = fixed_subspace(&fixed)?;
    let reset = reset_peak_rss();
    eprintln!(
        "bench spacetime: dinosaur multi-point preprocess ({nv} vertices, 11 Hessians, {DINO_PIECES} × preprocess_many, one thread)"
    );
    let c0 = process_cpu_seconds();
    let t0 = Instant::now();
    let pre = dino_multipoint_preprocess(&mesh, &params, &poses, &sub)?;
    let t_pre = t0.elapsed().as_secs_f64();
    let cpu = cpu_note(c0, t_pre);
    let peak = peak_rss_mib().filter(|_| reset);
    let DinoMultiPre { models, t_hessians, solves, solve_seconds, per_piece } = pre;
    let dims: Vec<usize> = models.chunks(3).map(|m| m[0].dim()).collect();
    // Smallest λ of each piece's three models (knot order).
    let smallest: Vec<String> = models
        .chunks(3)
        .map(|m| {
            let l: Vec<String> = m
                .iter()
                .map(|x| {
                    format!("{:.3e}", x.eigenvalues().iter().copied().fold(f64::INFINITY, f64::min))
                })
                .collect();
            format!("[{}]", l.join(", "))
        })
        .collect();
    let negative = models.iter().filter(|m| m.eigenvalues().iter().any(|&l| l < 0.0)).count();
    let pieces: Vec<Piece> = (0..DINO_PIECES)
        .map(|p| {
            let ks = if p == 0 { vec![0, 1, 2] } else { vec![2 * p + 1, 2 * p + 2] };
            Piece {
                model: 3 * p,
                models: vec![3 * p, 3 * p + 1, 3 * p + 2],
                keyframes: ks.iter().map(|&k| Keyframe::hard(times[k], poses[k].clone())).collect(),
                joint: Joint::Smooth,
            }
        })
        .collect();
    let mut anim = Animation {
        models,
        pieces,
        damping: Damping { alpha: 0.1, beta: 0.001 },
        stiffness_scale: 1.0,
        method: spacetime::Method::Blend,
    };
    let t_decouple = per_piece.iter().sum::<f64>() - solve_seconds;
    let pieces_s: Vec<String> = per_piece.iter().map(|s| format!("{s:.2}")).collect();
    let mem = peak.map_or("peak memory not readable".into(), |p| {
        format!("peak memory (VmHWM, reset before the preprocess) {p:.0} MiB")
    });
    rows.push(thesis_row(
        "spacetime_dino_multipoint_preprocess",
        t_pre,
        "s",
        505.0,
        format!(
            "the dinosaur of spacetime_dino_preprocess ({nv} vertices, {DINO_KEYFRAMES} keyframes, {DINO_PIECES} pieces of 3) linearised at every keyframe; the thesis' tp (505 s, with blending) as the peer: {DINO_KEYFRAMES} shell gradients + Hessians at the deformed poses (LinearisedModel::from_mesh_model, one per distinct pose) {t_hessians:.2} s, then {DINO_PIECES} × spacetime::preprocess_many (3 linearisations each in one Algorithm 2 space, k = {DINO_K}, base the piece's first pose) {} s each; inside them {solves} pose eigensolves (ShellPoseModes, pose_mode_options, joint poses shared) {solve_seconds:.2} s ({:.2} s each), the rest (space: SVD of 18 columns; per model V^T K(z_j) V, the decoupling, Ritz residuals) {t_decouple:.2} s; dims {dims:?}; smallest λ per piece (its 3 models) {}; {negative} of {} models have λ < 0; {mem}; one thread, one run, {cpu}; {}",
            pieces_s.join(", "),
            solve_seconds / solves.max(1) as f64,
            smallest.join(", "),
            3 * DINO_PIECES,
            goal(t_pre, 40.0, "s")
        ),
    ));

    for (method, name, goal_ms) in [
        (spacetime::Method::Blend, "spacetime_dino_blend_update", 2.0),
        (spacetime::Method::Couple, "spacetime_dino_couple_update", 5.0),
    ] {
        anim.method = method;
        eprintln!("bench spacetime: dinosaur multi-point update ({})", method.name());
        let (first, r) = best_of(1, || anim.solve());
        r?;
        let mut cache = spacetime::Projection::new();
        anim.solve_cached(&mut cache)?;
        let (update, motion) = best_of(REPEAT, || anim.solve_cached(&mut cache));
        let motion = motion?;
        let report = motion.report(&anim)?;
        let part = match method {
            spacetime::Method::Couple => format!(
                "the 5 coupled KKT solves alone (wiggly::CoupledProblem::solve, changes of basis precomputed, best of {REPEAT}) {:.3} ms",
                min_seconds(|| coupled_solve_seconds(&anim, &motion))? * 1e3
            ),
            _ => format!(
                "the 15 member wiggly solves alone (BatchSolver::new + solve_bc per run, best of {REPEAT}) {:.3} ms",
                min_seconds(|| wiggly_seconds(&motion))? * 1e3
            ),
        };
        let tu_ms = update.wall * 1e3;
        rows.push(thesis_row(
            name,
            tu_ms,
            "ms",
            600.0,
            format!(
                "Animation::solve_cached, method {}, with the projections (and the changes of basis) cached: 5 pieces × 3 models of d = {dims:?} (one per knot, linearised there), 11 hard keyframes, rest at the ends and joints, α = 0.1, β = 0.001; {} solved pieces; the thesis' tu (0.6 s) as the peer; the first solve, projecting every pose in every model, {:.2} ms; {part}; keyframe error {:.1e}, E_f2 {:.3e}; one thread, best of {REPEAT}; {}",
                method.name(),
                motion.pieces().len(),
                first.wall * 1e3,
                report.keyframe_error,
                report.energy_f2,
                goal(tu_ms, goal_ms, "ms")
            ),
        ));
    }
    Ok(())
}

/// The jumping block's poses: squat (`z` scaled by `1 − s`, the sides bulging by `b` at mid
/// height) keeps the base `z = 0` in place bit for bit; `lift` translates up.
fn block_pose(rest: &[f64], height: f64, s: f64, b: f64, lift: f64) -> Vec<f64> {
    let mut x = rest.to_vec();
    for q in x.chunks_mut(3) {
        let bulge = 1.0 + b * (std::f64::consts::PI * q[2] / height).sin();
        q[0] = 0.5 + bulge * (q[0] - 0.5);
        q[1] = 0.5 + bulge * (q[1] - 0.5);
        q[2] = q[2] * (1.0 - s) + lift;
    }
    x
}

/// Seconds of the dense symmetric eigensolve alone that a `Space::Full` preprocess does
/// (replayed: `C = L⁻¹ K_c L⁻ᵀ` with `L = diag √m`, nalgebra's `symmetric_eigen`, as
/// `spacetime::preprocess` decouples), for the breakdown of the block's preprocess.
fn dense_eigensolve_seconds(lin: &LinearisedModel, sub: &Subspace) -> Result<f64, BoxError> {
    let k = sub.project(lin.stiffness())?;
    let spacetime::MassMatrix::Lumped(mass) = lin.mass() else {
        return Err("block: lumped mass expected".into());
    };
    let s: Vec<f64> = sub.project_diagonal(mass)?.iter().map(|m| 1.0 / m.sqrt()).collect();
    let r = s.len();
    let mut c = nalgebra::DMatrix::<f64>::zeros(r, r);
    for t in mesh_core::sparse::to_triplets(&k) {
        c[(t.row, t.col)] += s[t.row] * t.val * s[t.col];
    }
    let t0 = Instant::now();
    let e = c.symmetric_eigen();
    let secs = t0.elapsed().as_secs_f64();
    std::hint::black_box(e);
    Ok(secs)
}

fn block(rows: &mut Vec<BenchRow>) -> Result<(), BoxError> {
    let height = 1.25;
    let g = generate::block(&BlockParams { size: [1.0, 1.0, height], n: [8, 8, 10] })?;
    let nv = g.mesh.n_vertices();
    let base: Vec<bool> = g.mesh.positions().iter().map(|p| p.z == 0.0).collect();
    let clamped = fixed_subspace(&base)?;
    let free = Subspace::full(nv, 3)?;
    let params = ShellParams::default();
    eprintln!("bench spacetime: block, full space ({} coordinates, one thread)", 3 * nv);
    let opts = PreprocessOptions::default();
    let c0 = process_cpu_seconds();
    let t0 = Instant::now();
    let model = MeshModel::shell_with_gravity(&g.mesh, &params, [0.0, 0.0, -9.81])?;
    let lin = LinearisedModel::from_mesh_model(&model, None)?;
    let t_lin = t0.elapsed().as_secs_f64();
    let fixed_model = preprocess(&lin, &clamped, &Space::Full, None, &opts, &NoProgress)?;
    let free_model = preprocess(&lin, &free, &Space::Full, None, &opts, &NoProgress)?;
    let t_pre = t0.elapsed().as_secs_f64();
    let cpu = cpu_note(c0, t_pre);
    let (tp_fixed, tp_free) = (fixed_model.preprocess_seconds(), free_model.preprocess_seconds());
    let (d_fixed, d_free) = (fixed_model.dim(), free_model.dim());
    let kernel_free = free_model.kernel().dim;
    let worst_res =
        fixed_model.residuals().iter().chain(free_model.residuals()).fold(0.0f64, |a, &b| a.max(b));

    eprintln!("bench spacetime: block, the dense eigensolves replayed for the breakdown");
    let e_fixed = dense_eigensolve_seconds(&lin, &clamped)?;
    let e_free = dense_eigensolve_seconds(&lin, &free)?;
    let rest = model.rest.clone();
    let squat = block_pose(&rest, height, 0.2, 0.08, 0.0);
    let stretch = block_pose(&rest, height, -0.12, -0.04, 0.0);
    let air = block_pose(&rest, height, -0.05, -0.02, 0.35);
    let land = block_pose(&rest, height, 0.15, 0.06, 0.0);
    let unclamped: Vec<usize> = (0..nv).filter(|&v| !base[v]).collect();
    let up = Velocity::Uniform { vector: vec![0.0, 0.0, 1.5], vertices: unclamped };
    let down = Velocity::Uniform { vector: vec![0.0, 0.0, -1.5], vertices: (0..nv).collect() };
    let anim = Animation {
        models: vec![Arc::new(fixed_model), Arc::new(free_model)],
        pieces: vec![
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![
                    Keyframe::hard(0.0, rest.clone()),
                    Keyframe::hard(0.3, squat),
                    Keyframe::hard(0.6, stretch).with_velocity(up),
                ],
                joint: Joint::Smooth,
            },
            Piece {
                model: 1,
                models: Vec::new(),
                keyframes: vec![
                    Keyframe::hard(0.9, air),
                    Keyframe::hard(1.2, land).with_velocity(down),
                ],
                joint: Joint::Smooth,
            },
            Piece {
                model: 0,
                models: Vec::new(),
                keyframes: vec![Keyframe::hard(1.6, rest)],
                joint: Joint::Smooth,
            },
        ],
        damping: Damping { alpha: 0.2, beta: 0.001 },
        stiffness_scale: 1.0,
        method: spacetime::Method::OnePoint,
    };
    eprintln!("bench spacetime: block update");
    let Updates { first, update, motion, proj: t_proj, wiggly: t_wig, product: t_prod } =
        updates(&anim)?;
    let report = motion.report(&anim)?;
    rows.push(thesis_row(
        "spacetime_block_preprocess",
        t_pre,
        "s",
        83.0,
        format!(
            "block 1 × 1 × 1.25 (8 × 8 × 10 cells), {nv} vertices, shell bending 1, stretch 100, density 1, gravity (0, 0, −9.81); two Space::Full models (dense K_c y = λ M_c y): base fixed ({d_fixed} modes) {tp_fixed:.2} s, free ({d_free} modes, kernel {kernel_free}) {tp_free:.2} s, of which nalgebra's symmetric_eigen of C = L⁻¹K_cL⁻ᵀ alone (replayed for comparison; the preprocess uses faer's tridiagonal QR, checked) {e_fixed:.2} s and {e_free:.2} s, so the whole decoupling costs less than nalgebra's eigensolve alone by {:.2} s; rest gradient + Hessian {t_lin:.3} s; worst backward error {worst_res:.1e}; one thread, one run, {cpu}; {}",
            e_fixed + e_free - (tp_fixed + tp_free),
            goal(t_pre, 5.0, "s")
        ),
    ));
    let tu_ms = update * 1e3;
    rows.push(thesis_row(
        "spacetime_block_update",
        tu_ms,
        "ms",
        540.0,
        format!(
            "Animation::solve_cached of the jumping block (the keyframes' projections kept): 3 pieces (base fixed, free, base fixed; C¹ take-off with a prescribed upward velocity, landing with the base moving down), 6 hard keyframes, {d_fixed} / {d_free} / {d_fixed} modes, α = 0.2, β = 0.001; the first solve, projecting every pose too, {:.2} ms; {}; keyframe error {:.1e}; one thread, best of {REPEAT}; {}",
            first * 1e3,
            update_split(first, t_proj, t_prod, t_wig, 8),
            report.keyframe_error,
            goal(tu_ms, 5.0, "ms")
        ),
    ));
    Ok(())
}

/// Run the benchmark (one thread: faer `Par::Seq` and a one-thread rayon pool).
pub fn run(_dir: &Path, _peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let before = faer::get_global_parallelism();
    faer::set_global_parallelism(faer::Par::Seq);
    let out = pool.install(|| -> Result<Vec<BenchRow>, BoxError> {
        let mut rows = Vec::new();
        dino(&mut rows)?;
        dino_multipoint(&mut rows)?;
        block(&mut rows)?;
        Ok(rows)
    });
    faer::set_global_parallelism(before);
    out
}
