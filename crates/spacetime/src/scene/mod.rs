//! Scenes: an animation problem written as a JSON file (version 1, every field in
//! `docs/cli.md`, "modal animate"), loaded and validated as a whole before anything is computed.
//!
//! [`Scene::load`] reads the scene, the mesh and every pose and velocity file it names (paths
//! relative to the scene's folder), checks vertex counts, indices, times, weights and that every
//! pose keeps the fixed and sliding vertices in place, and returns a [`Scene`]: the [`Body`],
//! gravity, the pieces with their keyframes (`crate::Keyframe`) and constraints, damping and the
//! stiffness scale. Every error names the scene file and the field (`keyframes[2].pose`) or the
//! file and line. [`Scene::preprocess`] then runs Algorithm 1's preprocess once per distinct
//! (constraints, space) pair and returns the [`Animation`] of the interaction phase.

mod cache;
mod files;
mod schema;

pub use cache::PREPROCESS_FILE_VERSION;

use crate::animation::{Animation, Damping, Joint, Keyframe, Piece, Pose, Velocity};
use crate::body::{Body, flatten};
use crate::error::{Error, Result};
use crate::model::LinearisedModel;
use crate::multipoint::Method;
use crate::preprocess::{
    DecoupledModel, LuxoPoseModes, PoseModes, PreprocessOptions, ReducedSpec, RodPoseModes,
    ShellPoseModes, Space, StvkPoseModes, preprocess, preprocess_many,
};
use dynamics::chain::Rod;
use dynamics::constraints::{Axis, Constraints, Plane};
use dynamics::luxo::Luxo;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams};
use eigen::Progress;
use mesh_core::Vec3;
use schema::{
    Coordinates, FieldSpec, JointSpec, KeyframeSpec, LineariseSpec, ModelSpec, OneOrMany,
    SceneFile, Selection, SpaceSpec,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// The scene format version this crate reads.
pub const SCENE_VERSION: u32 = 1;

/// Fixed and sliding vertices of a piece, resolved to vertex lists (sorted, distinct).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConstraintSet {
    /// Fixed points (vertices of a mesh; coordinates of a rod or lamp).
    pub fixed: Vec<usize>,
    /// Vertices that slide in a plane normal to the axis.
    pub sliding: Vec<(usize, Axis)>,
}

impl ConstraintSet {
    /// The `dynamics` constraints for `n_points` points of `block` coordinates.
    pub fn constraints(&self, n_points: usize, block: usize) -> Result<Constraints> {
        let mut c = Constraints::new(n_points, block);
        for &v in &self.fixed {
            c.fix_point(v)?;
        }
        for &(v, axis) in &self.sliding {
            c.slide(v, &Plane { axis, value: 0.0 }.normal())?;
        }
        Ok(c)
    }
}

/// The space a piece is animated in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneSpace {
    /// All modes of the constrained coordinates (dense; at most `FULL_MAX_DIM` of them).
    Full,
    /// Algorithm 2 on the piece's keyframe poses (and its joint pose).
    Reduced {
        /// `k`, modes per pose.
        modes_per_keyframe: usize,
        /// Rank threshold of the orthonormalisation (`None`: the default).
        rank_tol: Option<f64>,
    },
}

/// One piece of a scene: keyframes, constraints, joint and space.
#[derive(Debug, Clone)]
pub struct ScenePiece {
    /// The keyframes, in file order.
    pub keyframes: Vec<Keyframe>,
    /// Fixed and sliding vertices.
    pub constraints: ConstraintSet,
    /// The joint with the previous piece.
    pub joint: Joint,
    /// The space.
    pub space: SceneSpace,
}

/// A loaded, validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The scene file (named in errors).
    pub path: PathBuf,
    /// The animated model.
    pub body: Body,
    /// Gravitational acceleration vector (mesh frame).
    pub gravity: [f64; 3],
    /// The linearisation state of a one-point scene (`None`: rest).
    pub linearise_at: Option<Vec<f64>>,
    /// How multi-point pieces combine their models (`"method"`, §2.8).
    pub method: Method,
    /// Multi-point dynamics: where each keyframe's model is linearised, per piece, per
    /// keyframe in file order (`None`: one-point). A later piece's joint knot takes the state
    /// of the previous piece's last keyframe.
    pub keyframe_linearisations: Option<Vec<Vec<Linearisation>>>,
    /// The pieces, in time order.
    pub pieces: Vec<ScenePiece>,
    /// Rayleigh damping.
    pub damping: Damping,
    /// Stiffness scale `s`.
    pub stiffness_scale: f64,
}

/// A linearisation state of multi-point dynamics and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearisation {
    /// The state `z_j` (full coordinates).
    pub state: Vec<f64>,
    /// `"rest"`, the keyframe's field (`pieces[1].keyframes[0]`), or the file it was read from.
    pub label: String,
}

/// The output of [`Scene::preprocess`].
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The interaction problem (its `models` are the preprocess).
    pub animation: Animation,
    /// Wall time of the preprocess (linearisation, every eigensolve and decoupling), seconds.
    pub seconds: f64,
    /// Where each of `animation.models` is linearised (`"rest"`, a keyframe's field, a file).
    pub model_states: Vec<String>,
}

/// A scene error at `field`.
fn bad(path: &Path, field: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::Scene { file: path.to_path_buf(), field: field.into(), reason: reason.into() }
}

impl Scene {
    /// Read and validate a scene file and everything it names.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
        Scene::from_json(&text, path)
    }

    /// Validate a scene given as text; `path` names it in errors, and relative file names are
    /// read from its folder.
    pub fn from_json(text: &str, path: &Path) -> Result<Scene> {
        let file: SceneFile = serde_json::from_str(text).map_err(|e| {
            bad(path, format!("line {} column {}", e.line(), e.column()), strip_position(&e))
        })?;
        Loader { path, dir: path.parent().unwrap_or(Path::new("")) }.scene(file)
    }

    /// All keyframe times (every piece), ascending.
    pub fn keyframe_times(&self) -> Vec<f64> {
        let mut t: Vec<f64> =
            self.pieces.iter().flat_map(|p| p.keyframes.iter().map(|k| k.time)).collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }

    /// `(first, last)` keyframe time.
    pub fn time_range(&self) -> (f64, f64) {
        let t = self.keyframe_times();
        (t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(0.0))
    }

    /// Algorithm 1's preprocess for every piece (pieces with the same constraints and a full
    /// space share one decoupled model), and the [`Animation`] over them. Progress stages:
    /// `"hessian"`, then per model `preprocess()`'s `"pose modes"`, `"eigenpairs"`,
    /// `"decouple"`.
    pub fn preprocess(
        &self,
        opts: &PreprocessOptions,
        progress: &dyn Progress,
    ) -> Result<Prepared> {
        if self.keyframe_linearisations.is_some() {
            return self.preprocess_multipoint(opts, progress);
        }
        let start = Instant::now();
        progress.report("hessian", 0, 1);
        let model = self.body.linearise(self.gravity, self.linearise_at.as_deref())?;
        progress.report("hessian", 1, 1);
        let block = self.body.point_dim();
        let n_points = model.dim() / block;
        let mut models: Vec<Arc<DecoupledModel>> = Vec::new();
        let mut shared: Vec<(ConstraintSet, usize)> = Vec::new();
        let mut pieces = Vec::with_capacity(self.pieces.len());
        // One per-pose solver for every piece, so its analysis cache serves them all.
        let modes = self.pose_modes();
        for (p, piece) in self.pieces.iter().enumerate() {
            let reuse = match piece.space {
                SceneSpace::Full => {
                    shared.iter().find(|(c, _)| *c == piece.constraints).map(|&(_, m)| m)
                }
                SceneSpace::Reduced { .. } => None,
            };
            let index = match reuse {
                Some(m) => m,
                None => {
                    let sub = piece.constraints.constraints(n_points, block)?.subspace()?;
                    let space = self.space_of(p, Vec::new())?;
                    let dec = preprocess(&model, &sub, &space, modes.as_deref(), opts, progress)?;
                    models.push(Arc::new(dec));
                    if piece.space == SceneSpace::Full {
                        shared.push((piece.constraints.clone(), models.len() - 1));
                    }
                    models.len() - 1
                }
            };
            pieces.push((index, Vec::new()));
        }
        let label = if self.linearise_at.is_some() { "linearise_at" } else { "rest" };
        let model_states = vec![label.to_string(); models.len()];
        let animation = self.animation(models, pieces, Method::OnePoint);
        Ok(Prepared { animation, seconds: start.elapsed().as_secs_f64(), model_states })
    }

    /// The space of piece `p`: full, or Algorithm 2 on its full keyframe poses, its joint pose
    /// and `extra` poses (multi-point linearisation states), each distinct pose once.
    fn space_of(&self, p: usize, extra: Vec<Vec<f64>>) -> Result<Space> {
        let piece = &self.pieces[p];
        Ok(match piece.space {
            SceneSpace::Full => Space::Full,
            SceneSpace::Reduced { modes_per_keyframe, rank_tol } => {
                let mut poses: Vec<Vec<f64>> = piece
                    .keyframes
                    .iter()
                    .filter_map(|k| match &k.pose {
                        Pose::Full(x) => Some(x.clone()),
                        Pose::Partial { .. } => None,
                    })
                    .collect();
                if p > 0 {
                    poses.insert(0, self.joint_pose(p)?);
                }
                poses.extend(extra);
                // A pose given twice (a motion from rest back to rest) adds nothing to
                // Algorithm 2's span but another eigensolve: keep the first.
                let mut distinct: Vec<Vec<f64>> = Vec::with_capacity(poses.len());
                for x in poses {
                    if !distinct.contains(&x) {
                        distinct.push(x);
                    }
                }
                let mut spec = ReducedSpec::new(distinct, modes_per_keyframe);
                if let Some(t) = rank_tol {
                    spec.rank_tol = t;
                }
                spec.directions = self.boundary_fields(p);
                Space::Reduced(spec)
            }
        })
    }

    /// The preprocess of multi-point dynamics (§2.8, `crate::preprocess_many`): per piece one
    /// model per knot (the joint, then the keyframes by time), linearised at its state (one
    /// Hessian per distinct state for the whole scene), all in the piece's space — a reduced
    /// one built once from its poses and states with the first knot's state as base point.
    /// Knots with the same state share a model. Progress: `"hessian"` (states done of all),
    /// then per piece `preprocess_many`'s stages.
    fn preprocess_multipoint(
        &self,
        opts: &PreprocessOptions,
        progress: &dyn Progress,
    ) -> Result<Prepared> {
        let start = Instant::now();
        let states = self.keyframe_linearisations.as_ref().ok_or(Error::ReducedSpace {
            reason: "a multi-point scene needs its linearisation states",
        })?;
        // The knot states of every piece: (state, label), the joint first.
        let mut knots: Vec<Vec<&Linearisation>> = Vec::with_capacity(self.pieces.len());
        for (p, piece) in self.pieces.iter().enumerate() {
            let mut order: Vec<usize> = (0..piece.keyframes.len()).collect();
            order.sort_by(|&a, &b| piece.keyframes[a].time.total_cmp(&piece.keyframes[b].time));
            let mut list = Vec::with_capacity(order.len() + 1);
            if p > 0 {
                let prev = &self.pieces[p - 1].keyframes;
                let last = (0..prev.len())
                    .max_by(|&a, &b| prev[a].time.total_cmp(&prev[b].time))
                    .unwrap_or(0);
                list.push(&states[p - 1][last]);
            }
            list.extend(order.iter().map(|&k| &states[p][k]));
            knots.push(list);
        }
        // One linearisation per distinct state.
        let mut distinct: Vec<&Linearisation> = Vec::new();
        for z in knots.iter().flatten() {
            if !distinct.iter().any(|d| d.state == z.state) {
                distinct.push(z);
            }
        }
        let count = distinct.len() as u64;
        progress.report("hessian", 0, count);
        let mut linear = Vec::with_capacity(distinct.len());
        for (i, z) in distinct.iter().enumerate() {
            linear.push(self.body.linearise(self.gravity, Some(&z.state))?);
            progress.report("hessian", i as u64 + 1, count);
        }
        let which =
            |z: &Linearisation| distinct.iter().position(|d| d.state == z.state).unwrap_or(0);
        let block = self.body.point_dim();
        let n_points = self.body.rest_state().len() / block;
        let modes = self.pose_modes();
        let mut models: Vec<Arc<DecoupledModel>> = Vec::new();
        let mut model_states = Vec::new();
        let mut pieces = Vec::with_capacity(self.pieces.len());
        for (p, piece) in self.pieces.iter().enumerate() {
            // The piece's distinct states, in knot order.
            let mut own: Vec<usize> = Vec::new();
            for z in &knots[p] {
                let i = which(z);
                if !own.contains(&i) {
                    own.push(i);
                }
            }
            let sub = piece.constraints.constraints(n_points, block)?.subspace()?;
            let extra: Vec<Vec<f64>> = own.iter().map(|&i| distinct[i].state.clone()).collect();
            let mut space = self.space_of(p, extra)?;
            if let Space::Reduced(spec) = &mut space {
                spec.base = Some(knots[p][0].state.clone());
            }
            let refs: Vec<&LinearisedModel> = own.iter().map(|&i| &linear[i]).collect();
            let decs = preprocess_many(&refs, &sub, &space, modes.as_deref(), opts, progress)?;
            let first = models.len();
            for (dec, &i) in decs.into_iter().zip(&own) {
                models.push(Arc::new(dec));
                model_states.push(distinct[i].label.clone());
            }
            let per_knot: Vec<usize> = knots[p]
                .iter()
                .map(|z| first + own.iter().position(|&i| i == which(z)).unwrap_or(0))
                .collect();
            pieces.push((per_knot[0], per_knot));
        }
        let animation = self.animation(models, pieces, self.method);
        Ok(Prepared { animation, seconds: start.elapsed().as_secs_f64(), model_states })
    }

    /// The animation of this scene with `models`: per scene piece, its one-point model and its
    /// per-knot models (empty for one-point), the keyframes and joint as parsed, the scene's
    /// damping and stiffness scale, and `method`.
    fn animation(
        &self,
        models: Vec<Arc<DecoupledModel>>,
        pieces: Vec<(usize, Vec<usize>)>,
        method: Method,
    ) -> Animation {
        let pieces = self
            .pieces
            .iter()
            .zip(pieces)
            .map(|(p, (model, knot_models))| Piece {
                model,
                models: knot_models,
                keyframes: p.keyframes.clone(),
                joint: p.joint.clone(),
            })
            .collect();
        Animation {
            models,
            pieces,
            damping: self.damping,
            stiffness_scale: self.stiffness_scale,
            method,
        }
    }

    /// The velocity and acceleration fields piece `p` prescribes (its keyframes', and its
    /// joint's: a jump, or the previous piece's last keyframe velocity), as full fields: the
    /// extra directions of its reduced space (`ReducedSpec::directions`).
    pub fn boundary_fields(&self, p: usize) -> Vec<Vec<f64>> {
        let n = self.body.rest_state().len();
        let pd = self.body.point_dim();
        let field = |v: &Velocity| -> Vec<f64> {
            match v {
                Velocity::Field(f) => f.clone(),
                Velocity::Uniform { vector, vertices } => {
                    let mut f = vec![0.0; n];
                    for &i in vertices {
                        if pd * (i + 1) <= n && vector.len() == pd {
                            f[pd * i..pd * (i + 1)].copy_from_slice(vector);
                        }
                    }
                    f
                }
            }
        };
        let piece = &self.pieces[p];
        let mut out: Vec<Vec<f64>> = piece
            .keyframes
            .iter()
            .flat_map(|k| k.velocity.iter().chain(&k.acceleration))
            .map(field)
            .collect();
        if p > 0 {
            match &piece.joint {
                Joint::Jump(v) => out.push(field(v)),
                Joint::Smooth | Joint::CrossFade => {
                    let prev = &self.pieces[p - 1].keyframes;
                    if let Some(k) = prev.iter().max_by(|a, b| a.time.total_cmp(&b.time))
                        && let Some(v) = &k.velocity
                    {
                        out.push(field(v));
                    }
                }
            }
        }
        out.retain(|f| f.len() == n && f.iter().any(|x| *x != 0.0));
        out
    }

    /// The pose the piece `p > 0` starts from: the previous piece's last keyframe (by time).
    fn joint_pose(&self, p: usize) -> Result<Vec<f64>> {
        let prev = &self.pieces[p - 1].keyframes;
        let last = prev.iter().max_by(|a, b| a.time.total_cmp(&b.time));
        match last.map(|k| &k.pose) {
            Some(Pose::Full(x)) => Ok(x.clone()),
            _ => Err(Error::SoftJoint { piece: p - 1, keyframe: prev.len().saturating_sub(1) }),
        }
    }

    /// Algorithm 2's per-pose modes for the body.
    fn pose_modes(&self) -> Option<Box<dyn PoseModes + '_>> {
        match &self.body {
            Body::Shell { mesh, params } => Some(Box::new(ShellPoseModes::new(mesh, *params))),
            Body::Stvk { mesh, params } => Some(Box::new(StvkPoseModes::new(mesh, *params))),
            Body::Rod(rod) => Some(Box::new(RodPoseModes { rod })),
            Body::Luxo(lamp) => Some(Box::new(LuxoPoseModes { lamp })),
        }
    }
}

/// serde_json's message without its " at line L column C" tail (the field says where).
fn strip_position(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// The `linearise_at` field, read.
enum Lin {
    Rest,
    One(Vec<f64>, String),
    Keyframes,
    Files(Vec<(Vec<f64>, String)>),
}

/// Reads the files a scene names and builds the validated [`Scene`].
struct Loader<'a> {
    path: &'a Path,
    dir: &'a Path,
}

impl Loader<'_> {
    fn err(&self, field: impl Into<String>, reason: impl Into<String>) -> Error {
        bad(self.path, field, reason)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    fn scene(&self, f: SceneFile) -> Result<Scene> {
        if f.version != SCENE_VERSION {
            return Err(self.err(
                "version",
                format!(
                    "version {} is not supported (this build reads {SCENE_VERSION})",
                    f.version
                ),
            ));
        }
        let gravity = f.gravity.unwrap_or([0.0; 3]);
        if gravity.iter().any(|g| !g.is_finite()) {
            return Err(self.err("gravity", "every component must be finite"));
        }
        let body = self.body(&f, gravity)?;
        let n = body.rest_state().len();
        let method = match f.method.as_deref() {
            None => Method::OnePoint,
            Some(m) => m.parse().map_err(|_| {
                self.err("method", format!("{m:?} is not \"one-point\", \"blend\" or \"couple\""))
            })?,
        };
        let lin = self.linearise(&body, f.linearise_at.as_ref())?;
        if method == Method::OnePoint && matches!(lin, Lin::Keyframes | Lin::Files(_)) {
            return Err(self.err(
                "linearise_at",
                "one linearisation per keyframe needs \"method\": \"blend\" or \"couple\"",
            ));
        }
        let linearise_at = match &lin {
            Lin::One(x, _) if method == Method::OnePoint => Some(x.clone()),
            _ => None,
        };
        let damping = match &f.damping {
            None => Damping::default(),
            Some(d) => Damping { alpha: d.alpha, beta: d.beta },
        };
        for (name, v) in [("damping.alpha", damping.alpha), ("damping.beta", damping.beta)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(self.err(name, format!("{v} must be finite and ≥ 0")));
            }
        }
        let stiffness_scale = f.stiffness_scale.unwrap_or(1.0);
        if !(stiffness_scale.is_finite() && stiffness_scale >= 0.0) {
            return Err(
                self.err("stiffness_scale", format!("{stiffness_scale} must be finite and ≥ 0"))
            );
        }
        let default_space = self.space(f.space.as_ref(), "space")?;
        let default_fixed = self.selection(&body, f.fixed.as_ref(), "fixed")?;
        let default_sliding = self.sliding(&body, f.sliding.as_ref(), "sliding")?;
        let specs: Vec<(String, &schema::PieceSpec)>;
        let single;
        let pieces_in: Vec<(String, &[KeyframeSpec], Option<&schema::PieceSpec>)> =
            match (&f.keyframes, &f.pieces) {
                (Some(k), None) => {
                    single = k;
                    vec![("keyframes".to_string(), single.as_slice(), None)]
                }
                (None, Some(p)) => {
                    specs =
                        p.iter().enumerate().map(|(i, s)| (format!("pieces[{i}]"), s)).collect();
                    specs
                        .iter()
                        .map(|(name, s)| {
                            (format!("{name}.keyframes"), s.keyframes.as_slice(), Some(*s))
                        })
                        .collect()
                }
                (Some(_), Some(_)) => {
                    return Err(self.err("keyframes", "give either keyframes or pieces, not both"));
                }
                (None, None) => return Err(self.err("keyframes", "missing (or give pieces)")),
            };
        if pieces_in.is_empty() {
            return Err(self.err("pieces", "at least one piece is needed"));
        }
        let rest = body.rest_state();
        let total: usize = pieces_in.iter().map(|x| x.1.len()).sum();
        if let Lin::Files(list) = &lin
            && list.len() != total
        {
            return Err(self.err(
                "linearise_at",
                format!("{} pose files given; the scene has {total} keyframes", list.len()),
            ));
        }
        let mut pieces = Vec::with_capacity(pieces_in.len());
        let mut states: Vec<Vec<Linearisation>> = Vec::new();
        let mut offset = 0;
        for (p, (field, kfs, spec)) in pieces_in.iter().enumerate() {
            let prefix = field.trim_end_matches(".keyframes");
            let fixed = match spec.and_then(|s| s.fixed.as_ref()) {
                Some(sel) => self.selection(&body, Some(sel), &format!("{prefix}.fixed"))?,
                None => default_fixed.clone(),
            };
            let sliding = match spec.and_then(|s| s.sliding.as_ref()) {
                Some(sel) => self.sliding(&body, Some(sel), &format!("{prefix}.sliding"))?,
                None => default_sliding.clone(),
            };
            let constraints = ConstraintSet { fixed, sliding };
            let space = match spec.and_then(|s| s.space.as_ref()) {
                Some(s) => self.space(Some(s), &format!("{prefix}.space"))?,
                None => default_space,
            };
            let joint = match spec.and_then(|s| s.joint.as_ref()) {
                None | Some(JointSpec::Smooth) => Joint::Smooth,
                Some(JointSpec::CrossFade) => Joint::CrossFade,
                Some(JointSpec::Jump(v)) => {
                    Joint::Jump(self.field(&body, v, &format!("{prefix}.joint.jump"))?)
                }
            };
            if p == 0
                && matches!(
                    spec.and_then(|s| s.joint.as_ref()),
                    Some(JointSpec::Jump(_) | JointSpec::CrossFade)
                )
            {
                return Err(self.err(format!("{prefix}.joint"), "the first piece has no joint"));
            }
            let needed = if p == 0 { 2 } else { 1 };
            if kfs.len() < needed {
                return Err(self.err(
                    field.clone(),
                    format!("{} keyframe(s); this piece needs at least {needed}", kfs.len()),
                ));
            }
            let mut keyframes = Vec::with_capacity(kfs.len());
            for (k, spec) in kfs.iter().enumerate() {
                let name = format!("{field}[{k}]");
                let kf = self.keyframe(&body, spec, &name)?;
                if method == Method::Couple && kf.weight.is_some() {
                    return Err(self.err(
                        format!("{name}.weight"),
                        "coupling interpolates hard full keyframes (no weight, no partial pose)",
                    ));
                }
                keyframes.push(kf);
            }
            // Where fixed vertices must stay: the one-point linearisation state; for
            // multi-point, the state of the piece's first knot (the joint, or its first
            // keyframe), which every keyframe and every state of the piece must agree with.
            let by_time = |ks: &[Keyframe], first: bool| -> usize {
                let mut order: Vec<usize> = (0..ks.len()).collect();
                order.sort_by(|&a, &b| ks[a].time.total_cmp(&ks[b].time));
                if first { order[0] } else { order[order.len() - 1] }
            };
            let reference = if method == Method::OnePoint {
                linearise_at.clone().unwrap_or_else(|| rest.clone())
            } else {
                let mut own = Vec::with_capacity(keyframes.len());
                for (k, kf) in keyframes.iter().enumerate() {
                    let name = format!("{field}[{k}]");
                    own.push(self.keyframe_state(&lin, kf, offset + k, &rest, &name)?);
                }
                let r = match states.last() {
                    Some(prev) => prev[by_time(
                        pieces.last().map_or(&[][..], |q: &ScenePiece| &q.keyframes),
                        false,
                    )]
                    .state
                    .clone(),
                    None => own[by_time(&keyframes, true)].state.clone(),
                };
                for (k, z) in own.iter().enumerate() {
                    let name = format!("linearise_at (state of {field}[{k}])");
                    self.check_constraints(
                        &body,
                        &r,
                        &constraints,
                        &Keyframe::hard(0.0, z.state.clone()),
                        &name,
                    )?;
                }
                states.push(own);
                r
            };
            for (k, kf) in keyframes.iter().enumerate() {
                let name = format!("{field}[{k}]");
                self.check_constraints(&body, &reference, &constraints, kf, &name)?;
            }
            offset += kfs.len();
            let _ = n;
            pieces.push(ScenePiece { keyframes, constraints, joint, space });
        }
        let keyframe_linearisations = (method != Method::OnePoint).then_some(states);
        Ok(Scene {
            path: self.path.to_path_buf(),
            body,
            gravity,
            linearise_at,
            method,
            keyframe_linearisations,
            pieces,
            damping,
            stiffness_scale,
        })
    }

    /// The `linearise_at` field.
    fn linearise(&self, body: &Body, spec: Option<&LineariseSpec>) -> Result<Lin> {
        Ok(match spec {
            None => Lin::Rest,
            Some(LineariseSpec::Word(w)) if w == "rest" => Lin::Rest,
            Some(LineariseSpec::Word(w)) if w == "keyframes" => Lin::Keyframes,
            Some(LineariseSpec::Word(name)) => Lin::One(
                self.state(body, &Coordinates::File(name.clone()), "linearise_at")?,
                name.clone(),
            ),
            Some(LineariseSpec::Inline(v)) => Lin::One(
                self.state(body, &Coordinates::Inline(v.clone()), "linearise_at")?,
                "linearise_at".into(),
            ),
            Some(LineariseSpec::Files(list)) => Lin::Files(
                list.iter()
                    .enumerate()
                    .map(|(i, name)| {
                        let x = self.state(
                            body,
                            &Coordinates::File(name.clone()),
                            &format!("linearise_at[{i}]"),
                        )?;
                        Ok((x, name.clone()))
                    })
                    .collect::<Result<_>>()?,
            ),
        })
    }

    /// The multi-point linearisation state of keyframe `kf` (number `index` in the scene).
    fn keyframe_state(
        &self,
        lin: &Lin,
        kf: &Keyframe,
        index: usize,
        rest: &[f64],
        field: &str,
    ) -> Result<Linearisation> {
        Ok(match lin {
            Lin::Rest => Linearisation { state: rest.to_vec(), label: "rest".into() },
            Lin::One(x, name) => Linearisation { state: x.clone(), label: name.clone() },
            Lin::Keyframes => match &kf.pose {
                Pose::Full(x) => Linearisation { state: x.clone(), label: field.to_string() },
                Pose::Partial { .. } => {
                    return Err(self.err(
                        format!("{field}.pose"),
                        "a partial keyframe has no full pose to linearise at: give \
                         linearise_at a list of pose files",
                    ));
                }
            },
            Lin::Files(list) => {
                let (x, name) = &list[index];
                Linearisation { state: x.clone(), label: name.clone() }
            }
        })
    }

    fn body(&self, f: &SceneFile, gravity: [f64; 3]) -> Result<Body> {
        let mesh_path = || -> Result<PathBuf> {
            f.mesh
                .as_deref()
                .map(|m| self.file(m))
                .ok_or_else(|| self.err("mesh", "missing: shell and stvk models need a mesh file"))
        };
        let positive = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(self.err(format!("model.{name}"), format!("{v} must be finite and > 0")))
            }
        };
        let planar_gravity = |kind: &str| -> Result<f64> {
            if f.mesh.is_some() {
                return Err(self.err("mesh", format!("a {kind} model takes no mesh")));
            }
            if gravity[0] != 0.0 || gravity[2] != 0.0 {
                return Err(self.err(
                    "gravity",
                    format!("a {kind} model is planar with gravity along −y: give [0, −g, 0]"),
                ));
            }
            Ok(-gravity[1])
        };
        Ok(match f.model {
            ModelSpec::Shell { bending, stretch, density } => {
                positive("density", density)?;
                let (mesh, _) = mesh_core::io::read_tri(&mesh_path()?)?;
                Body::Shell { mesh, params: ShellParams { bending, stretch, density } }
            }
            ModelSpec::Stvk { young, poisson, density } => {
                positive("young", young)?;
                positive("density", density)?;
                if !(poisson > -1.0 && poisson < 0.5) {
                    return Err(
                        self.err("model.poisson", format!("{poisson} must be in (−1, 0.5)"))
                    );
                }
                let mesh = mesh_core::io::read_tet(&mesh_path()?)?;
                let material = Material::Young { young, poisson };
                Body::Stvk { mesh, params: StvkParams { material, density } }
            }
            ModelSpec::Rod { links, length, mass, bending, fix_root } => {
                let g = planar_gravity("rod")?;
                let rod = Rod::uniform(links, length, mass, bending, g, !fix_root)
                    .map_err(|e| self.err("model", e.to_string()))?;
                Body::Rod(rod)
            }
            ModelSpec::Luxo { density, bending } => {
                let g = planar_gravity("luxo")?;
                let lamp = Luxo::standard(density, bending, g)
                    .map_err(|e| self.err("model", e.to_string()))?;
                Body::Luxo(lamp)
            }
        })
    }

    fn space(&self, s: Option<&SpaceSpec>, field: &str) -> Result<SceneSpace> {
        Ok(match s {
            None | Some(SpaceSpec::Full) => SceneSpace::Full,
            Some(SpaceSpec::Reduced { modes_per_keyframe, rank_tol }) => {
                if let Some(t) = rank_tol
                    && !(t.is_finite() && *t > 0.0 && *t < 1.0)
                {
                    return Err(
                        self.err(format!("{field}.rank_tol"), format!("{t} must be in (0, 1)"))
                    );
                }
                SceneSpace::Reduced { modes_per_keyframe: *modes_per_keyframe, rank_tol: *rank_tol }
            }
        })
    }

    /// Points of the rest mesh (planes select among them); rods and the lamp have none.
    fn rest_points(body: &Body) -> Option<Vec<Vec3>> {
        match body {
            Body::Shell { mesh, .. } => Some(mesh.positions().to_vec()),
            Body::Stvk { mesh, .. } => Some(mesh.positions().to_vec()),
            Body::Rod(_) | Body::Luxo(_) => None,
        }
    }

    fn plane(&self, text: &str, field: &str) -> Result<Plane> {
        text.parse().map_err(|e: dynamics::Error| self.err(field, e.to_string()))
    }

    fn indices(&self, body: &Body, list: &[usize], field: &str) -> Result<()> {
        let count = body.rest_state().len() / body.point_dim();
        match list.iter().position(|&v| v >= count) {
            Some(i) => Err(self.err(
                format!("{field}[{i}]"),
                format!("vertex {} is out of range (the model has {count})", list[i]),
            )),
            None => Ok(()),
        }
    }

    fn selection(
        &self,
        body: &Body,
        sel: Option<&OneOrMany<Selection>>,
        field: &str,
    ) -> Result<Vec<usize>> {
        let mut out = Vec::new();
        for (i, s) in sel.map(OneOrMany::as_slice).unwrap_or(&[]).iter().enumerate() {
            let f = if matches!(sel, Some(OneOrMany::Many(_))) {
                format!("{field}[{i}]")
            } else {
                field.to_string()
            };
            out.extend(self.selected(body, s, &f)?.0);
        }
        out.sort_unstable();
        out.dedup();
        Ok(out)
    }

    /// The vertices of one selection, and its plane's axis if it has one.
    fn selected(
        &self,
        body: &Body,
        s: &Selection,
        field: &str,
    ) -> Result<(Vec<usize>, Option<Axis>)> {
        if s.plane.is_none() && s.vertices.is_none() {
            return Err(self.err(field, "give a plane, vertices, or both"));
        }
        let mut out = Vec::new();
        let mut axis = None;
        if let Some(text) = &s.plane {
            let pf = format!("{field}.plane");
            let plane = self.plane(text, &pf)?;
            let Some(points) = Self::rest_points(body) else {
                return Err(self.err(pf, "planes select mesh vertices; this model has none"));
            };
            let on = plane.vertices_on(&points);
            if on.is_empty() {
                return Err(self.err(pf, format!("no vertex lies on the plane {text}")));
            }
            out.extend(on);
            axis = Some(plane.axis);
        }
        if let Some(v) = &s.vertices {
            let vf = format!("{field}.vertices");
            self.indices(body, v, &vf)?;
            out.extend(v.iter().copied());
        }
        Ok((out, axis))
    }

    fn sliding(
        &self,
        body: &Body,
        sel: Option<&OneOrMany<Selection>>,
        field: &str,
    ) -> Result<Vec<(usize, Axis)>> {
        let mut out = Vec::new();
        for (i, s) in sel.map(OneOrMany::as_slice).unwrap_or(&[]).iter().enumerate() {
            let f = if matches!(sel, Some(OneOrMany::Many(_))) {
                format!("{field}[{i}]")
            } else {
                field.to_string()
            };
            let (vs, axis) = self.selected(body, s, &f)?;
            let Some(axis) = axis else {
                return Err(self.err(f, "a sliding selection needs a plane (its normal)"));
            };
            out.extend(vs.into_iter().map(|v| (v, axis)));
        }
        out.sort_unstable_by_key(|&(v, a)| (v, a as usize));
        out.dedup();
        Ok(out)
    }

    /// The numbers of inline coordinates or of a file: a mesh or `x y z` text for mesh models
    /// (flattened), a list of numbers for rods and the lamp.
    fn numbers(&self, body: &Body, c: &Coordinates) -> Result<Vec<f64>> {
        Ok(match c {
            Coordinates::Inline(v) => v.clone(),
            Coordinates::File(name) if body.is_linear() => {
                flatten(&files::read_points(&self.file(name))?)
            }
            Coordinates::File(name) => files::read_numbers(&self.file(name))?,
        })
    }

    /// A full state from inline numbers or a file (a mesh or `x y z` text for mesh models; a
    /// whitespace-separated list of numbers for rods and the lamp).
    fn state(&self, body: &Body, c: &Coordinates, field: &str) -> Result<Vec<f64>> {
        let n = body.rest_state().len();
        let x = self.numbers(body, c)?;
        if x.len() != n {
            let unit =
                if body.point_dim() == 3 { "coordinates (3 per vertex)" } else { "coordinates" };
            return Err(self.err(field, format!("{} {unit} given; the model has {n}", x.len())));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(self.err(field, format!("coordinate {i} is not finite")));
        }
        Ok(x)
    }

    fn field(&self, body: &Body, v: &FieldSpec, field: &str) -> Result<Velocity> {
        let pd = body.point_dim();
        Ok(match v {
            FieldSpec::Inline(x) => {
                Velocity::Field(self.state(body, &Coordinates::Inline(x.clone()), field)?)
            }
            FieldSpec::File(name) => {
                Velocity::Field(self.state(body, &Coordinates::File(name.clone()), field)?)
            }
            FieldSpec::Uniform(u) => {
                if u.uniform.len() != pd {
                    return Err(self.err(
                        format!("{field}.uniform"),
                        format!("{} components; a point has {pd}", u.uniform.len()),
                    ));
                }
                if u.uniform.iter().any(|x| !x.is_finite()) {
                    return Err(
                        self.err(format!("{field}.uniform"), "every component must be finite")
                    );
                }
                let count = body.rest_state().len() / pd;
                let vertices = match &u.vertices {
                    Some(list) => {
                        self.indices(body, list, &format!("{field}.vertices"))?;
                        list.clone()
                    }
                    None => (0..count).collect(),
                };
                Velocity::Uniform { vector: u.uniform.clone(), vertices }
            }
        })
    }

    fn keyframe(&self, body: &Body, k: &KeyframeSpec, field: &str) -> Result<Keyframe> {
        if !k.time.is_finite() {
            return Err(self.err(format!("{field}.time"), "must be finite"));
        }
        if let Some(w) = k.weight
            && !(w.is_finite() && w >= 0.0)
        {
            return Err(self.err(format!("{field}.weight"), format!("{w} must be finite and ≥ 0")));
        }
        let mut kf = match &k.vertices {
            None => {
                let x = self.state(body, &k.pose, &format!("{field}.pose"))?;
                match k.weight {
                    None => Keyframe::hard(k.time, x),
                    Some(w) => Keyframe::soft(k.time, x, w),
                }
            }
            Some(list) => {
                let vf = format!("{field}.vertices");
                self.indices(body, list, &vf)?;
                let Some(w) = k.weight else {
                    return Err(self.err(
                        format!("{field}.weight"),
                        "a partial keyframe (with vertices) needs a weight",
                    ));
                };
                let mut seen = list.clone();
                seen.sort_unstable();
                if let Some(d) = seen.windows(2).find(|w| w[0] == w[1]) {
                    return Err(self.err(vf, format!("vertex {} is listed twice", d[0])));
                }
                let positions =
                    self.partial_positions(body, &k.pose, list, &format!("{field}.pose"))?;
                Keyframe::partial(k.time, list.clone(), positions, w)
            }
        };
        if let Some(v) = &k.velocity {
            kf = kf.with_velocity(self.field(body, v, &format!("{field}.velocity"))?);
        }
        if let Some(a) = &k.acceleration {
            kf = kf.with_acceleration(self.field(body, a, &format!("{field}.acceleration"))?);
        }
        Ok(kf)
    }

    /// Positions of a partial keyframe's vertices: a file with one point per listed vertex (in
    /// list order) or one per model vertex (the listed ones are taken); inline, `point_dim`
    /// numbers per listed vertex.
    fn partial_positions(
        &self,
        body: &Body,
        c: &Coordinates,
        list: &[usize],
        field: &str,
    ) -> Result<Vec<f64>> {
        let pd = body.point_dim();
        let all = self.numbers(body, c)?;
        let n = body.rest_state().len();
        let out = if all.len() == pd * list.len() {
            all
        } else if all.len() == n {
            list.iter().flat_map(|&v| all[pd * v..pd * (v + 1)].to_vec()).collect()
        } else {
            return Err(self.err(
                field,
                format!(
                    "{} coordinates given; expected {} (the listed vertices) or {n} (every vertex)",
                    all.len(),
                    pd * list.len()
                ),
            ));
        };
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return Err(self.err(field, format!("coordinate {i} is not finite")));
        }
        Ok(out)
    }

    /// A pose must keep fixed vertices where `rest` (the reference state: rest, the one-point
    /// linearisation state, or a multi-point piece's first state) has them and sliding
    /// vertices in their plane (to 10⁻⁹ of the model's size: poses written by generators keep
    /// them bit for bit).
    fn check_constraints(
        &self,
        body: &Body,
        rest: &[f64],
        c: &ConstraintSet,
        kf: &Keyframe,
        field: &str,
    ) -> Result<()> {
        let pd = body.point_dim();
        let scale = rest.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1.0);
        let tol = 1e-9 * scale;
        let at = |v: usize| -> Option<Vec<f64>> {
            match &kf.pose {
                Pose::Full(x) => Some(x[pd * v..pd * (v + 1)].to_vec()),
                Pose::Partial { vertices, positions } => vertices
                    .iter()
                    .position(|&u| u == v)
                    .map(|i| positions[pd * i..pd * (i + 1)].to_vec()),
            }
        };
        for &v in &c.fixed {
            if let Some(p) = at(v) {
                let d = p
                    .iter()
                    .zip(&rest[pd * v..])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt();
                if d > tol {
                    return Err(self.err(
                        format!("{field}.pose"),
                        format!("vertex {v} is fixed but the pose moves it by {d:e}"),
                    ));
                }
            }
        }
        for &(v, axis) in &c.sliding {
            if let Some(p) = at(v) {
                let a = axis as usize;
                let d = (p[a] - rest[pd * v + a]).abs();
                if d > tol {
                    return Err(self.err(
                        format!("{field}.pose"),
                        format!(
                            "vertex {v} slides in its plane but the pose moves it off by {d:e}"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}
