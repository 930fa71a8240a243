//! The animation problem and the interaction phase (thesis §2.5–2.6, Algorithm 1, second part).
//!
//! An [`Animation`] is a scene-independent value: decoupled models (the preprocess), a sequence
//! of [`Piece`]s that each interpolate keyframes with one model (a *compound spline* when there
//! are several, Fig. 2.12), Rayleigh damping and a stiffness scale. [`Animation::solve`] maps
//! every keyframe and velocity into the mode coordinates of its piece and computes the wiggly
//! coefficients of all modes at once with `wiggly::BatchSolver`; nothing of the preprocess is
//! recomputed, so times (and their order), poses, velocities, damping, stiffness scale and soft
//! weights can all change between solves.
//!
//! Per mode `i` of a piece's model, with stiffness scale `s`: `λ'_i = s λ_i`, `g'_i = s g_i`,
//! `δ_i = ½(α + β s λ_i)` (§2.6 "stiffness control": the scaled potential `s·V`, gravity
//! included), and the curve `ω_i(t)` minimises `E_f2 = ∫ (ω̈ + 2δω̇ + λ'ω + g')² dt`
//! (eq. 2.20–2.21) subject to
//!
//! * **hard keyframes** `ω(t_k) = κ_k = Φᵀ M (x_k − x_b)`;
//! * **velocities** `ω̇(t_k) = Φᵀ M v_k` where given; the first and last keyframe of a piece
//!   without a velocity have velocity 0 (the motion starts and ends at rest, §2.5.3);
//! * **accelerations** `ω̈(t_k) = Φᵀ M a_k` at an end instead (§2.5.3, "as an alternative …
//!   start and end acceleration"): on the first keyframe of the first piece or the last
//!   keyframe of a piece, replacing its velocity condition (a wiggly spline takes one condition
//!   per end, so an end with both is [`Error::EndCondition`]; an interior acceleration would
//!   have to split the piece and give up C¹, so it is [`Error::EndCondition`] too). The
//!   condition is on the motion's acceleration `ü = Φ ω̈`, not on a force: gravity and the
//!   static offset `−g_i/λ_i` of a mode do not enter it (a body released from rest at `x_k`
//!   accelerates by `−M⁻¹(K u_k + G)`, which is what to prescribe for a free release);
//! * **soft keyframes** (§2.5.2): the term `w ‖x(t_k) − x_k‖²_M = w Σ_i (ω_i(t_k) − κ_{k,i})² +
//!   const` (M-norm, so the modes stay decoupled);
//! * **partial keyframes** (beyond the thesis, §2.9): `w Σ_{v∈S} m_v |x_v(t_k) − p_v|²` on a
//!   vertex subset `S`: this couples the modes at `t_k`, and the coupled system is solved.
//!
//! A soft or partial keyframe is a knot whose value is an unknown, so the minimiser is C² there
//! with a jump of `ω'''` (the exact minimiser over C² curves; see `docs/spacetime.md` §4 for
//! the gradient formulas). Interior keyframes with a prescribed velocity split a piece into
//! *runs* solved separately (the velocity decouples the two sides).

use crate::error::{Error, Result, check_finite, check_len, check_non_negative};
use crate::motion::{Group, Motion, RunSplines, SolvedPiece};
use crate::multipoint::Method;
use crate::preprocess::DecoupledModel;
use crate::projection::{Projection, Slot};
use nalgebra::DMatrix;
use std::sync::Arc;
use wiggly::{BatchSolver, EndCondition, Ends, ModeParams, Spline, SplineBatch};

/// Rayleigh damping `D = αM + βK` (thesis eq. 2.8): per mode `δ = ½(α + β s λ)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Damping {
    /// Mass-proportional coefficient α ≥ 0 (1/s).
    pub alpha: f64,
    /// Stiffness-proportional coefficient β ≥ 0 (s).
    pub beta: f64,
}

/// A keyframe pose.
#[derive(Debug, Clone, PartialEq)]
pub enum Pose {
    /// Every coordinate (length `n`).
    Full(Vec<f64>),
    /// Positions of a vertex subset only (a partial keyframe: needs a weight and a lumped
    /// mass). `positions` holds `point_dim` coordinates per listed vertex, in list order.
    Partial {
        /// Vertex (point) indices, each at most once.
        vertices: Vec<usize>,
        /// Their target positions.
        positions: Vec<f64>,
    },
}

/// A prescribed velocity at a keyframe (mapped to `Φᵀ M v`, §2.5.3).
#[derive(Debug, Clone, PartialEq)]
pub enum Velocity {
    /// A full field (length `n`).
    Field(Vec<f64>),
    /// One vector (length `point_dim`) on the listed vertices, zero elsewhere (the jumping
    /// block's "all vertices except the base move up").
    Uniform {
        /// The velocity of every listed vertex.
        vector: Vec<f64>,
        /// The vertices that move.
        vertices: Vec<usize>,
    },
}

/// A prescribed acceleration at an end keyframe (mapped to `ω̈ = Φᵀ M a`, §2.5.3). It has the
/// shapes of a [`Velocity`] — a full field, or one vector on a vertex subset, zero elsewhere —
/// so it is the same type: `Acceleration::Field(a)`, `Acceleration::Uniform { vector,
/// vertices }`.
pub type Acceleration = Velocity;

/// A keyframe: a time, a pose, optionally a velocity or (at an end) an acceleration, and a soft
/// weight.
#[derive(Debug, Clone, PartialEq)]
pub struct Keyframe {
    /// Time (seconds).
    pub time: f64,
    /// The pose.
    pub pose: Pose,
    /// Prescribed velocity (`None`: free inside a piece, 0 at a piece's ends unless an
    /// acceleration is given there).
    pub velocity: Option<Velocity>,
    /// Prescribed acceleration, an end condition only (the first keyframe of the first piece
    /// or the last keyframe of a piece; not together with a velocity): `ω̈(t_k) = Φᵀ M a`
    /// replaces the end's default velocity 0 (module docs).
    pub acceleration: Option<Acceleration>,
    /// `None`: a hard keyframe (interpolated). `Some(w)`: a soft least-squares term of weight
    /// `w ≥ 0` in the M-norm (§2.5.2); required for partial poses.
    pub weight: Option<f64>,
}

impl Keyframe {
    /// A hard keyframe with a full pose.
    pub fn hard(time: f64, pose: Vec<f64>) -> Self {
        Keyframe { time, pose: Pose::Full(pose), velocity: None, acceleration: None, weight: None }
    }

    /// A soft keyframe: `weight · ‖x(time) − pose‖²_M`.
    pub fn soft(time: f64, pose: Vec<f64>, weight: f64) -> Self {
        Keyframe {
            time,
            pose: Pose::Full(pose),
            velocity: None,
            acceleration: None,
            weight: Some(weight),
        }
    }

    /// A partial keyframe: `weight · Σ_v m_v |x_v(time) − p_v|²` over `vertices`.
    pub fn partial(time: f64, vertices: Vec<usize>, positions: Vec<f64>, weight: f64) -> Self {
        Keyframe {
            time,
            pose: Pose::Partial { vertices, positions },
            velocity: None,
            acceleration: None,
            weight: Some(weight),
        }
    }

    /// The same keyframe with a prescribed velocity.
    pub fn with_velocity(mut self, v: Velocity) -> Self {
        self.velocity = Some(v);
        self
    }

    /// The same keyframe with a prescribed acceleration (an end condition: see
    /// [`Keyframe::acceleration`]).
    pub fn with_acceleration(mut self, a: Acceleration) -> Self {
        self.acceleration = Some(a);
        self
    }
}

/// How a piece starts from the previous piece's last keyframe (the joint).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Joint {
    /// The same velocity field on both sides: the previous last keyframe's velocity (0 when it
    /// has none; when it has an acceleration instead, the velocity the previous piece reaches
    /// there, `Φ ω̇`). C¹ in full coordinates when both models' spaces contain it; a constraint
    /// that only one side has removes its components there (the landing of Fig. 2.12).
    #[default]
    Smooth,
    /// A different start velocity: the motion is only C⁰ at the joint (a collision).
    Jump(Velocity),
    /// The velocity of [`Joint::Smooth`], and the two pieces' motions cross-faded after the
    /// joint (thesis §2.8.3, the cloth of Fig. 2.19 "assembled from three wiggly splines by
    /// blending"; docs/spacetime.md §8): over the first quarter of this piece's first gap
    /// (`multipoint::join_window`), `x = (1 − H) x̃_a + H x_b` with the quintic smoothstep `H`,
    /// the previous piece running on under the force it ends with
    /// (`multipoint::free_continuation`). The joint keyframe is still interpolated with its
    /// velocity, and the motion is C² across the joint (a smooth joint is only C¹: the two
    /// pieces' accelerations differ there).
    CrossFade,
}

/// One piece of a compound motion: keyframes interpolated with one decoupled model.
///
/// The first piece needs at least two keyframes. A later piece starts at the previous piece's
/// last keyframe (by time), which must be hard and full, and needs at least one keyframe after
/// it. Keyframes are sorted by time inside the piece (any order may be given).
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Index into [`Animation::models`] (the one-point model).
    pub model: usize,
    /// Multi-point dynamics (§2.8, [`Animation::method`] blend or couple): one model per knot
    /// of the piece in time order — for a later piece the joint knot first, then the
    /// keyframes sorted by time — each linearised at its own state and all in one space.
    /// Empty: one-point with [`Piece::model`].
    pub models: Vec<usize>,
    /// The keyframes.
    pub keyframes: Vec<Keyframe>,
    /// The joint with the previous piece (ignored for the first piece).
    pub joint: Joint,
}

/// The animation problem of the interaction phase (Algorithm 1).
///
/// Design: a motion is a list of pieces, each a one-point problem (one linear model and its
/// splines). Compound motions put pieces end to end; multi-point dynamics (§2.8) will weight
/// overlapping pieces, reusing [`Piece`] and [`SolvedPiece`] unchanged.
#[derive(Debug, Clone)]
pub struct Animation {
    /// The decoupled models (outputs of [`crate::preprocess()`]); all share `n` and the
    /// coordinates per point.
    pub models: Vec<Arc<DecoupledModel>>,
    /// The pieces, in time order.
    pub pieces: Vec<Piece>,
    /// Rayleigh damping.
    pub damping: Damping,
    /// Stiffness scale `s ≥ 0` (`K → sK`, `G → sG`).
    pub stiffness_scale: f64,
    /// How the models of a multi-point piece ([`Piece::models`]) are combined
    /// (`crate::multipoint`); pieces without them are one-point whatever this says.
    pub method: Method,
}

/// What a knot of a piece is.
#[derive(Debug, Clone)]
pub(crate) enum KnotKind {
    Hard(Vec<f64>),
    Soft { target: Vec<f64>, weight: f64 },
    Partial { keyframe: usize, weight: f64 },
}

#[derive(Debug, Clone)]
pub(crate) struct Knot {
    pub(crate) time: f64,
    pub(crate) kind: KnotKind,
    /// Mode coordinates of the prescribed velocity.
    pub(crate) velocity: Option<Vec<f64>>,
    /// Mode coordinates of the prescribed acceleration (end knots only; then `velocity` is
    /// `None`).
    pub(crate) acceleration: Option<Vec<f64>>,
    /// Keyframe index in the piece (`None` for the joint knot).
    pub(crate) keyframe: Option<usize>,
}

impl Animation {
    /// A one-piece animation with no damping and stiffness scale 1.
    pub fn new(model: Arc<DecoupledModel>, keyframes: Vec<Keyframe>) -> Self {
        Animation {
            models: vec![model],
            pieces: vec![Piece { model: 0, models: Vec::new(), keyframes, joint: Joint::Smooth }],
            damping: Damping::default(),
            stiffness_scale: 1.0,
            method: Method::OnePoint,
        }
    }

    /// The interaction phase: validate, project keyframes and velocities into every piece's
    /// mode coordinates, solve all wiggly splines (`wiggly::BatchSolver`, one batch of `d`
    /// splines per run; a small dense system for soft and partial keyframes) and return the
    /// [`Motion`]. Deterministic and independent of the thread count.
    /// [`Animation::solve_cached`] keeps the projections between solves.
    pub fn solve(&self) -> Result<Motion> {
        self.solve_cached(&mut Projection::new())
    }

    /// [`Animation::solve`] with the keyframes' mode coordinates looked up in `cache` and only
    /// the missing ones computed (`crate::projection`): what an editor calls after changing
    /// times, weights, damping or the stiffness scale, so an update costs the wiggly
    /// coefficients alone. The motion is the same, bit for bit, as with an empty cache.
    pub fn solve_cached(&self, cache: &mut Projection) -> Result<Motion> {
        check_non_negative(|| "alpha".into(), self.damping.alpha)?;
        check_non_negative(|| "beta".into(), self.damping.beta)?;
        check_non_negative(|| "stiffness scale".into(), self.stiffness_scale)?;
        let Some(m0) = self.models.first() else {
            return Err(Error::ModelIndex { piece: 0, model: 0, count: 0 });
        };
        for (j, m) in self.models.iter().enumerate() {
            if m.n() != m0.n() {
                return Err(Error::ModelMismatch {
                    model: j,
                    what: "coordinates",
                    expected: m0.n(),
                    got: m.n(),
                });
            }
            if m.point_dim() != m0.point_dim() {
                return Err(Error::ModelMismatch {
                    model: j,
                    what: "coordinates per point",
                    expected: m0.point_dim(),
                    got: m.point_dim(),
                });
            }
        }
        if self.pieces.is_empty() {
            return Err(Error::TooFewKeyframes { piece: 0, got: 0, needed: 2 });
        }
        let lanes: Vec<(usize, usize, usize)> = self
            .pieces
            .iter()
            .enumerate()
            .flat_map(|(p, piece)| {
                self.members(piece).into_iter().map(move |m| (p, m, piece.keyframes.len()))
            })
            .collect();
        cache.match_shape(lanes);
        let mut solved: Vec<SolvedPiece> = Vec::with_capacity(self.pieces.len());
        let mut groups: Vec<Group> = Vec::with_capacity(self.pieces.len());
        // The previous piece's last keyframe: (its index, time, pose, the velocity it ends with).
        let mut joint: Option<(usize, f64, &Vec<f64>, JointVelocity)> = None;
        let mut lane = 0;
        for (p, piece) in self.pieces.iter().enumerate() {
            let members = self.members(piece);
            let order = sorted(p, &piece.keyframes)?;
            let needed = if p == 0 { 2 } else { 1 };
            if order.len() < needed {
                return Err(Error::TooFewKeyframes { piece: p, got: order.len(), needed });
            }
            let method = if piece.models.is_empty() { Method::OnePoint } else { self.method };
            let knot_count = order.len() + usize::from(joint.is_some());
            if !piece.models.is_empty() && piece.models.len() != knot_count {
                return Err(Error::MultiPoint {
                    piece: p,
                    reason: format!(
                        "{} models given for {knot_count} knots (one per knot: the joint, then \
                         the keyframes by time)",
                        piece.models.len()
                    ),
                });
            }
            let mut member_knots: Vec<(usize, &Arc<DecoupledModel>, Vec<Knot>)> =
                Vec::with_capacity(members.len());
            for &mi in &members {
                let model = self.models.get(mi).ok_or(Error::ModelIndex {
                    piece: p,
                    model: mi,
                    count: self.models.len(),
                })?;
                let knots = piece_knots(p, lane, model, piece, &order, joint.as_ref(), cache)?;
                member_knots.push((mi, model, knots));
                lane += 1;
            }
            let last = *order.last().unwrap_or(&0);
            let joint_pose = if p + 1 < self.pieces.len() {
                let kf = &piece.keyframes[last];
                match (&kf.pose, kf.weight) {
                    (Pose::Full(x), None) => Some((last, kf.time, x)),
                    _ => return Err(Error::SoftJoint { piece: p, keyframe: last }),
                }
            } else {
                None
            };
            let first = solved.len();
            match method {
                Method::OnePoint | Method::Blend => {
                    for (mi, model, knots) in &member_knots {
                        solved.push(solve_piece(
                            p,
                            *mi,
                            model,
                            knots,
                            &piece.keyframes,
                            self.damping,
                            self.stiffness_scale,
                        )?);
                    }
                }
                Method::Couple => {
                    solved.extend(crate::coupling::solve_coupled(
                        p,
                        &member_knots,
                        self.damping,
                        self.stiffness_scale,
                        cache,
                    )?);
                }
            }
            let knots: Vec<f64> = member_knots[0].2.iter().map(|k| k.time).collect();
            let fade_in = p > 0 && piece.joint == Joint::CrossFade;
            groups.push(Group { method, members: first..solved.len(), knots, fade_in });
            if let Some((src, t, x)) = joint_pose {
                let kf = &piece.keyframes[last];
                let v = match kf.acceleration {
                    // The velocity this piece reaches at its acceleration end (the last
                    // member has full weight there, for every method).
                    Some(_) => JointVelocity::Reached(solved[solved.len() - 1].velocity_at(p, t)?),
                    None => JointVelocity::Given(kf.velocity.as_ref()),
                };
                joint = Some((src, t, x, v));
            }
        }
        Ok(Motion::with_groups(solved, groups))
    }

    /// The models of a piece: its multi-point models, or its one model.
    fn members(&self, piece: &Piece) -> Vec<usize> {
        if piece.models.is_empty() { vec![piece.model] } else { piece.models.clone() }
    }
}

/// The knots of piece `p` in the coordinates of `model` (cache lane `lane`): the joint knot of
/// a later piece (the previous piece's last keyframe), then the keyframes by time, with their
/// velocities and accelerations projected and validated.
fn piece_knots(
    p: usize,
    lane: usize,
    model: &Arc<DecoupledModel>,
    piece: &Piece,
    order: &[usize],
    joint: Option<&(usize, f64, &Vec<f64>, JointVelocity)>,
    cache: &mut Projection,
) -> Result<Vec<Knot>> {
    let mut knots = Vec::with_capacity(order.len() + 1);
    cache.fill_poses(model, lane, p, joint.map(|j| (j.0, j.2.as_slice())), &piece.keyframes)?;
    if let Some((src, t, pose, v)) = joint {
        let (src, t) = (*src, *t);
        let first = order[0];
        if piece.keyframes[first].time <= t {
            return Err(Error::PieceOrder {
                piece: p,
                keyframe: first,
                time: piece.keyframes[first].time,
                joint: t,
            });
        }
        let ctx = || format!("piece {p} joint");
        let slot = Slot::JointVelocity(src);
        let velocity = match (&piece.joint, v) {
            (Joint::Jump(v), _) => {
                cache.get(lane, slot, || project_velocity(model, Some(v), "velocity", ctx))?
            }
            (Joint::Smooth | Joint::CrossFade, JointVelocity::Given(v)) => {
                cache.get(lane, slot, || project_velocity(model, *v, "velocity", ctx))?
            }
            // Depends on the previous piece's solve: never cached.
            (Joint::Smooth | Joint::CrossFade, JointVelocity::Reached(field)) => {
                model.velocity_coordinates(field)?
            }
        };
        let coordinates =
            cache.get(lane, Slot::JointPose(src), || project_pose(model, pose, ctx))?;
        knots.push(Knot {
            time: t,
            kind: KnotKind::Hard(coordinates),
            velocity: Some(velocity),
            acceleration: None,
            keyframe: None,
        });
    }
    for (pos, &k) in order.iter().enumerate() {
        let kf = &piece.keyframes[k];
        let ctx = || format!("piece {p} keyframe {k}");
        let end = pos + 1 == order.len() || (knots.is_empty() && pos == 0);
        let kind = knot_kind(model, cache, lane, p, k, kf, ctx)?;
        if kf.acceleration.is_some() {
            let reason = if !end {
                Some(
                    "an acceleration is an end condition (the first keyframe of the \
                     first piece or the last keyframe of a piece)",
                )
            } else if kf.velocity.is_some() {
                Some(
                    "an end takes a velocity or an acceleration, not both (a wiggly \
                     spline has one condition per end)",
                )
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(Error::EndCondition { piece: p, keyframe: k, reason });
            }
        }
        let acceleration = match &kf.acceleration {
            Some(a) => Some(cache.get(lane, Slot::Acceleration(k), || {
                project_velocity(model, Some(a), "acceleration", ctx)
            })?),
            None => None,
        };
        let velocity = if kf.velocity.is_some() || (end && acceleration.is_none()) {
            Some(cache.get(lane, Slot::Velocity(k), || {
                project_velocity(model, kf.velocity.as_ref(), "velocity", ctx)
            })?)
        } else {
            None
        };
        knots.push(Knot { time: kf.time, kind, velocity, acceleration, keyframe: Some(k) });
    }
    Ok(knots)
}

/// The velocity a piece ends with at a joint: the last keyframe's prescribed one (`None`: 0),
/// or, after an acceleration end, the one the solved piece reaches (full coordinates).
enum JointVelocity<'a> {
    Given(Option<&'a Velocity>),
    Reached(Vec<f64>),
}

/// Keyframe indices of a piece sorted by time (validated: finite, distinct).
fn sorted(p: usize, kfs: &[Keyframe]) -> Result<Vec<usize>> {
    for (k, kf) in kfs.iter().enumerate() {
        check_finite(|| format!("piece {p} keyframe {k} time"), &[kf.time])?;
    }
    let mut order: Vec<usize> = (0..kfs.len()).collect();
    order.sort_by(|&a, &b| kfs[a].time.total_cmp(&kfs[b].time));
    for w in order.windows(2) {
        if kfs[w[0]].time == kfs[w[1]].time {
            let (first, second) = (w[0].min(w[1]), w[0].max(w[1]));
            return Err(Error::DuplicateTime { piece: p, first, second, time: kfs[w[0]].time });
        }
    }
    Ok(order)
}

fn project_pose(m: &DecoupledModel, x: &[f64], ctx: impl Fn() -> String) -> Result<Vec<f64>> {
    check_len(|| format!("{} pose", ctx()), m.n(), x.len())?;
    check_finite(|| format!("{} pose", ctx()), x)?;
    m.coordinates(x)
}

/// The full field of a [`Velocity`] or [`Acceleration`] (`None`: zero); `what` names it in
/// errors ("velocity", "acceleration").
pub(crate) fn velocity_field(
    m: &DecoupledModel,
    v: Option<&Velocity>,
    what: &str,
    ctx: impl Fn() -> String,
) -> Result<Vec<f64>> {
    let n = m.n();
    let pd = m.point_dim();
    match v {
        None => Ok(vec![0.0; n]),
        Some(Velocity::Field(f)) => {
            check_len(|| format!("{} {what}", ctx()), n, f.len())?;
            check_finite(|| format!("{} {what}", ctx()), f)?;
            Ok(f.clone())
        }
        Some(Velocity::Uniform { vector, vertices }) => {
            check_len(|| format!("{} uniform {what} vector", ctx()), pd, vector.len())?;
            check_finite(|| format!("{} uniform {what} vector", ctx()), vector)?;
            let mut f = vec![0.0; n];
            for &v in vertices {
                if v >= n / pd {
                    return Err(Error::VertexOutOfRange {
                        what: format!("{} uniform {what}", ctx()),
                        vertex: v,
                        count: n / pd,
                    });
                }
                f[v * pd..(v + 1) * pd].copy_from_slice(vector);
            }
            Ok(f)
        }
    }
}

/// `Φᵀ M v` of a velocity or acceleration field (`what`: its name in errors; `None` is the zero
/// field, whose coordinates are zero without a product).
fn project_velocity(
    m: &DecoupledModel,
    v: Option<&Velocity>,
    what: &str,
    ctx: impl Fn() -> String,
) -> Result<Vec<f64>> {
    match v {
        None => Ok(vec![0.0; m.dim()]),
        Some(_) => m.velocity_coordinates(&velocity_field(m, v, what, &ctx)?),
    }
}

fn knot_kind(
    m: &DecoupledModel,
    cache: &mut Projection,
    lane: usize,
    p: usize,
    k: usize,
    kf: &Keyframe,
    ctx: impl Fn() -> String,
) -> Result<KnotKind> {
    if let Some(w) = kf.weight {
        check_non_negative(|| format!("{} weight", ctx()), w)?;
    }
    match (&kf.pose, kf.weight) {
        (Pose::Full(x), None) => {
            Ok(KnotKind::Hard(cache.get(lane, Slot::Pose(k), || project_pose(m, x, &ctx))?))
        }
        (Pose::Full(x), Some(weight)) => Ok(KnotKind::Soft {
            target: cache.get(lane, Slot::Pose(k), || project_pose(m, x, &ctx))?,
            weight,
        }),
        (Pose::Partial { .. }, None) => Err(Error::PartialKeyframe {
            piece: p,
            keyframe: k,
            reason: "a partial keyframe needs a weight (it is a least-squares term)",
        }),
        (Pose::Partial { vertices, positions }, Some(weight)) => {
            if m.mass().lumped().is_none() {
                return Err(Error::PartialKeyframe {
                    piece: p,
                    keyframe: k,
                    reason: "a partial keyframe needs a lumped mass (per-vertex M-norm)",
                });
            }
            let pd = m.point_dim();
            let count = m.n() / pd;
            check_len(
                || format!("{} partial positions", ctx()),
                pd * vertices.len(),
                positions.len(),
            )?;
            check_finite(|| format!("{} partial positions", ctx()), positions)?;
            let mut seen = vec![false; count];
            for &v in vertices {
                if v >= count {
                    return Err(Error::VertexOutOfRange {
                        what: format!("{} partial pose", ctx()),
                        vertex: v,
                        count,
                    });
                }
                if std::mem::replace(&mut seen[v], true) {
                    return Err(Error::PartialKeyframe {
                        piece: p,
                        keyframe: k,
                        reason: "a vertex is listed twice",
                    });
                }
            }
            Ok(KnotKind::Partial { keyframe: k, weight })
        }
    }
}

/// Half the gradient of the run's `E_f2` with respect to the value at local knot `l`, for the
/// C² spline with its end conditions (`docs/spacetime.md` §4): the jump of `ω'''` at an
/// interior knot, `f' − 2δf` at the first knot and `−f' + 2δf` at the last, with
/// `f = ω'' + 2δω' + λω + g` and `f' = ω''' + 2δω'' + λω'`, plus `f(t_m) u'(t_m) − f(t_1) u'(t_1)`
/// where `unit_slopes = [u'(t_1), u'(t_m)]` are the end slopes of the variation `u` (the
/// homogeneous spline with value 1 at knot `l`): zero at velocity ends, free at acceleration
/// ends.
pub(crate) fn half_gradient(
    s: &Spline,
    l: usize,
    unit_slopes: [f64; 2],
) -> Result<f64, wiggly::Error> {
    let kn = s.knots();
    let m = kn.len();
    let mut v = if l > 0 && l + 1 < m {
        s.jumps3()[l - 1]
    } else {
        let t = kn[l];
        let p = s.params();
        let smp = s.eval(t)?;
        let w3 = s.derivative(t, 3)?;
        let fp = w3 + 2.0 * p.delta * smp.acceleration + p.lambda * smp.velocity;
        let v = fp - 2.0 * p.delta * smp.force;
        if l == 0 { v } else { -v }
    };
    if unit_slopes[0] != 0.0 {
        v -= s.eval(kn[0])?.force * unit_slopes[0];
    }
    if unit_slopes[1] != 0.0 {
        v += s.eval(kn[m - 1])?.force * unit_slopes[1];
    }
    Ok(v)
}

fn spline_err(piece: usize) -> impl Fn(wiggly::Error) -> Error {
    move |source| Error::Spline { piece, source }
}

/// Solve one piece.
#[allow(clippy::too_many_arguments)]
fn solve_piece(
    p: usize,
    model_index: usize,
    model: &Arc<DecoupledModel>,
    knots: &[Knot],
    keyframes: &[Keyframe],
    damping: Damping,
    s: f64,
) -> Result<SolvedPiece> {
    let d = model.dim();
    let m = knots.len();
    let werr = spline_err(p);
    let params: Vec<ModeParams> = crate::coupling::mode_params(p, model, damping, s)?;
    let times: Vec<f64> = knots.iter().map(|k| k.time).collect();
    // Knot values, mode-major: values[i·m + k].
    let mut values = vec![0.0; d * m];
    for (k, kn) in knots.iter().enumerate() {
        if let KnotKind::Hard(kappa) = &kn.kind {
            for i in 0..d {
                values[i * m + k] = kappa[i];
            }
        }
    }
    // Runs: split at interior knots with a prescribed velocity.
    let mut bounds = vec![0];
    bounds.extend((1..m - 1).filter(|&k| knots[k].velocity.is_some()));
    bounds.push(m - 1);
    let runs: Vec<(usize, usize)> = bounds.windows(2).map(|w| (w[0], w[1])).collect();
    let soft: Vec<usize> =
        (0..m).filter(|&k| !matches!(knots[k].kind, KnotKind::Hard(_))).collect();
    let mut soft_residual = 0.0;
    if !soft.is_empty() {
        let z = solve_soft(p, model, knots, keyframes, &params, &times, &values, &runs, &soft)?;
        soft_residual = z.1;
        for (a, &k) in soft.iter().enumerate() {
            for i in 0..d {
                values[i * m + k] = z.0[i * soft.len() + a];
            }
        }
    }
    let mut out = Vec::with_capacity(runs.len());
    for &(a, b) in &runs {
        let batch =
            solve_run(&params, &times, &values, m, a, b, knots, false, None).map_err(&werr)?;
        out.push(RunSplines { first: a, last: b, batch });
    }
    let kinds = knots.iter().map(|k| (k.keyframe, k.kind.clone())).collect();
    Ok(SolvedPiece::new(
        Arc::clone(model),
        model_index,
        times,
        params,
        values,
        out,
        kinds,
        soft_residual,
    ))
}

/// One run `[a, b]` for all modes: the real spline (`unit = None`) or the homogeneous spline
/// with value 1 at knot `unit` and zero data elsewhere (`g = 0`, zero end velocities or, at an
/// acceleration end, zero acceleration).
#[allow(clippy::too_many_arguments)]
fn solve_run(
    params: &[ModeParams],
    times: &[f64],
    values: &[f64],
    m: usize,
    a: usize,
    b: usize,
    knots: &[Knot],
    homogeneous: bool,
    unit: Option<usize>,
) -> Result<SplineBatch, wiggly::Error> {
    let d = params.len();
    let mr = b - a + 1;
    let solver = BatchSolver::new(&times[a..=b])?;
    let mut y = vec![0.0; d * mr];
    // An acceleration end keeps its kind in the homogeneous splines (value 0 there).
    let zero = |k: &Knot| match k.acceleration {
        Some(_) => EndCondition::Acceleration(0.0),
        None => EndCondition::Velocity(0.0),
    };
    let (mut start, mut end) = (vec![zero(&knots[a]); d], vec![zero(&knots[b]); d]);
    let hom: Vec<ModeParams>;
    let prm = if homogeneous {
        if let Some(u) = unit {
            for i in 0..d {
                y[i * mr + (u - a)] = 1.0;
            }
        }
        hom = params.iter().map(|q| ModeParams { g: 0.0, ..*q }).collect();
        &hom
    } else {
        for i in 0..d {
            y[i * mr..(i + 1) * mr].copy_from_slice(&values[i * m + a..i * m + b + 1]);
        }
        let cond = |k: &Knot, i: usize| match &k.acceleration {
            Some(acc) => EndCondition::Acceleration(acc[i]),
            None => EndCondition::Velocity(k.velocity.as_deref().map_or(0.0, |v| v[i])),
        };
        for i in 0..d {
            start[i] = cond(&knots[a], i);
            end[i] = cond(&knots[b], i);
        }
        params
    };
    let mut batch = SplineBatch::new();
    solver.solve_bc(prm, &y, Ends::Each(&start), Ends::Each(&end), &mut batch)?;
    Ok(batch)
}

/// The soft/partial system: unknown knot values `z[i·n_s + a]` of every mode `i` at every soft
/// knot `a`. Returns `(z, relative residual)`.
#[allow(clippy::too_many_arguments)]
fn solve_soft(
    p: usize,
    model: &DecoupledModel,
    knots: &[Knot],
    keyframes: &[Keyframe],
    params: &[ModeParams],
    times: &[f64],
    values: &[f64],
    runs: &[(usize, usize)],
    soft: &[usize],
) -> Result<(Vec<f64>, f64)> {
    let d = params.len();
    let m = knots.len();
    let ns = soft.len();
    let werr = spline_err(p);
    let slot = |k: usize| soft.iter().position(|&s| s == k);
    // E = Σ_i (y_iᵀ H_i y_i + 2 h_iᵀ y_i) + const over the soft values y_i of mode i.
    let mut hmat = vec![0.0; d * ns * ns];
    let mut hvec = vec![0.0; d * ns];
    for &(a, b) in runs {
        let in_run: Vec<(usize, usize)> = (a..=b).filter_map(|k| slot(k).map(|s| (k, s))).collect();
        if in_run.is_empty() {
            continue;
        }
        let part = solve_run(params, times, values, m, a, b, knots, false, None).map_err(&werr)?;
        // The variations: homogeneous splines with value 1 at each soft knot of the run.
        let units: Vec<SplineBatch> = in_run
            .iter()
            .map(|&(kb, _)| solve_run(params, times, values, m, a, b, knots, true, Some(kb)))
            .collect::<Result<_, _>>()
            .map_err(&werr)?;
        // Their end slopes [u'(t_a), u'(t_b)] per mode: free only at acceleration ends.
        let free = [knots[a].acceleration.is_some(), knots[b].acceleration.is_some()];
        let slopes = |u: &SplineBatch, i: usize| -> Result<[f64; 2]> {
            let mut out = [0.0; 2];
            if free[0] || free[1] {
                let sp = u.spline(i).ok_or(Error::Singular { piece: p })?;
                for (e, t) in [(0, times[a]), (1, times[b])] {
                    if free[e] {
                        out[e] = sp.eval(t).map_err(&werr)?.velocity;
                    }
                }
            }
            Ok(out)
        };
        for i in 0..d {
            let sp = part.spline(i).ok_or(Error::Singular { piece: p })?;
            for (&(k, s), u) in in_run.iter().zip(&units) {
                hvec[i * ns + s] += half_gradient(&sp, k - a, slopes(u, i)?).map_err(&werr)?;
            }
        }
        for (&(_, sb), hb) in in_run.iter().zip(&units) {
            for i in 0..d {
                let su = hb.spline(i).ok_or(Error::Singular { piece: p })?;
                for (&(k, s), u) in in_run.iter().zip(&units) {
                    hmat[(i * ns + s) * ns + sb] +=
                        half_gradient(&su, k - a, slopes(u, i)?).map_err(&werr)?;
                }
            }
        }
    }
    // Soft and partial terms.
    let mut diag_w = vec![0.0; d * ns];
    let mut rhs: Vec<f64> = hvec.iter().map(|h| -h).collect();
    let mut partial: Vec<(usize, f64, DMatrix<f64>, Vec<f64>)> = Vec::new();
    for (s, &k) in soft.iter().enumerate() {
        match &knots[k].kind {
            KnotKind::Soft { target, weight } => {
                for i in 0..d {
                    diag_w[i * ns + s] += weight;
                    rhs[i * ns + s] += weight * target[i];
                }
            }
            KnotKind::Partial { keyframe, weight } => {
                let Pose::Partial { vertices, positions } = &keyframes[*keyframe].pose else {
                    continue;
                };
                let (c, bvec) = partial_term(model, vertices, positions);
                for i in 0..d {
                    rhs[i * ns + s] += weight * bvec[i];
                }
                partial.push((s, *weight, c, bvec));
            }
            KnotKind::Hard(_) => {}
        }
    }
    let sym = |i: usize, a: usize, b: usize| {
        0.5 * (hmat[(i * ns + a) * ns + b] + hmat[(i * ns + b) * ns + a])
    };
    let solve = |a: DMatrix<f64>, r: &[f64]| -> Option<(Vec<f64>, f64)> {
        let rv = nalgebra::DVector::from_column_slice(r);
        let x = match a.clone().cholesky() {
            Some(c) => c.solve(&rv),
            None => a.clone().lu().solve(&rv)?,
        };
        let res = (&a * &x - &rv).norm() / rv.norm().max(f64::MIN_POSITIVE);
        x.iter().all(|v| v.is_finite()).then(|| (x.iter().copied().collect(), res))
    };
    if partial.is_empty() {
        // Decoupled: one n_s × n_s system per mode.
        let mut z = vec![0.0; d * ns];
        let mut worst = 0.0f64;
        for i in 0..d {
            let a = DMatrix::from_fn(ns, ns, |r, c| {
                sym(i, r, c) + if r == c { diag_w[i * ns + r] } else { 0.0 }
            });
            let (x, res) =
                solve(a, &rhs[i * ns..(i + 1) * ns]).ok_or(Error::Singular { piece: p })?;
            z[i * ns..(i + 1) * ns].copy_from_slice(&x);
            worst = worst.max(res);
        }
        return Ok((z, worst));
    }
    let nn = d * ns;
    let mut a = DMatrix::zeros(nn, nn);
    for i in 0..d {
        for r in 0..ns {
            for c in 0..ns {
                a[(i * ns + r, i * ns + c)] = sym(i, r, c);
            }
            a[(i * ns + r, i * ns + r)] += diag_w[i * ns + r];
        }
    }
    for (s, w, c, _) in &partial {
        for i in 0..d {
            for j in 0..d {
                a[(i * ns + s, j * ns + s)] += w * c[(i, j)];
            }
        }
    }
    solve(a, &rhs).ok_or(Error::Singular { piece: p })
}

/// `C = Φ_Sᵀ M_S Φ_S` and `b = Φ_Sᵀ M_S (p_S − x_b,S)` of a partial keyframe.
fn partial_term(
    model: &DecoupledModel,
    vertices: &[usize],
    positions: &[f64],
) -> (DMatrix<f64>, Vec<f64>) {
    let (n, d, pd) = (model.n(), model.dim(), model.point_dim());
    let mass = model.mass().lumped().unwrap_or(&[]);
    let modes = model.modes();
    let base = model.base();
    let mut c = DMatrix::zeros(d, d);
    let mut b = vec![0.0; d];
    for (q, &v) in vertices.iter().enumerate() {
        for e in 0..pd {
            let row = v * pd + e;
            let w = mass[row];
            let r = positions[q * pd + e] - base[row];
            for i in 0..d {
                let ui = modes[i * n + row];
                b[i] += w * ui * r;
                for j in 0..=i {
                    let x = w * ui * modes[j * n + row];
                    c[(i, j)] += x;
                    if j != i {
                        c[(j, i)] += x;
                    }
                }
            }
        }
    }
    (c, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wiggly::WigglyProblem;

    /// `half_gradient` is half the derivative of `E_f2` with respect to a knot value (central
    /// differences of wiggly's exact energies; the energy is quadratic, so the difference is
    /// exact up to rounding), at velocity ends, acceleration ends and mixed ends.
    #[test]
    fn half_gradient_matches_energy_differences() {
        let knots = [0.0, 0.4, 0.9, 1.3];
        let y = [0.1, -0.3, 0.25, 0.05];
        let (v, a) = (EndCondition::Velocity, EndCondition::Acceleration);
        for (l, d, g) in [(40.0, 0.7, -2.0), (0.0, 0.0, 1.5), (5.0, 3.0, 0.3), (-2.0, 0.1, 0.2)] {
            let p = ModeParams::new(l, d, g).unwrap();
            let hom = ModeParams::new(l, d, 0.0).unwrap();
            for (start, end) in
                [(v(0.4), v(-0.2)), (a(0.7), a(-1.1)), (a(0.3), v(0.5)), (v(-0.3), a(0.0))]
            {
                let solve = |q: ModeParams, y: &[f64], s: EndCondition, e: EndCondition| {
                    WigglyProblem::new(q, &knots, y).unwrap().solve_bc(s, e).unwrap()
                };
                let zero = |c: EndCondition| match c {
                    EndCondition::Velocity(_) => v(0.0),
                    EndCondition::Acceleration(_) => a(0.0),
                };
                let s = solve(p, &y, start, end);
                for k in 0..4 {
                    // The variation: value 1 at knot k, zero data and end conditions, g = 0.
                    let mut e = [0.0; 4];
                    e[k] = 1.0;
                    let u = solve(hom, &e, zero(start), zero(end));
                    let slope = |c: EndCondition, t: f64| match c {
                        EndCondition::Velocity(_) => 0.0,
                        EndCondition::Acceleration(_) => u.eval(t).unwrap().velocity,
                    };
                    let slopes = [slope(start, knots[0]), slope(end, knots[3])];
                    let h = 1e-3;
                    let (mut yp, mut ym) = (y, y);
                    yp[k] += h;
                    ym[k] -= h;
                    let fd = (solve(p, &yp, start, end).energy().f2
                        - solve(p, &ym, start, end).energy().f2)
                        / (2.0 * h);
                    let an = 2.0 * half_gradient(&s, k, slopes).unwrap();
                    let scale = fd.abs().max(an.abs()).max(1.0);
                    // Quadratic energy: the central difference is exact; rounding of energies
                    // of size ~λ²·h: 1e-7 relative.
                    assert!(
                        (fd - an).abs() <= 1e-7 * scale,
                        "λ {l} δ {d} ends {start:?} {end:?} knot {k}: {fd} vs {an}"
                    );
                }
            }
        }
    }
}
