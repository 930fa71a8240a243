//! An editing session (thesis Algorithm 1, the interaction phase): the preprocessed
//! [`Animation`] of a scene, its keyframe projections ([`Projection`]), the current
//! [`Motion`] and its frames. [`Session::apply`] validates an [`Edit`], changes the
//! parameters, re-solves only the wiggly splines and samples the frames; on any error the
//! session is exactly as before. [`Session::scene_json`] writes the scene file with the edits,
//! so `modal animate` reproduces what the editor shows.

use crate::edit::Edit;
use crate::error::{Error, Result, edit_error};
use crate::wire;
use serde::Serialize;
use spacetime::export::{MorphBasis, drawn, drawn_frames, glb_bytes, uniform_times};
use spacetime::{Animation, Motion, Pose, Prepared, Projection, Scene, SceneSpace, Velocity};

/// Most morph targets the page is sent; a basis with more columns is sent as positions per
/// frame (a full space of a big mesh; the vertex shader's loop is per target).
pub const MAX_TARGETS: usize = 128;

/// Most values (frames × values per frame) one frames message carries: 128 MiB of f32. A time
/// range stretched by an edit past it is refused rather than sent.
pub const MAX_FRAME_VALUES: usize = 1 << 25;

/// How frames are sent (docs/editor.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Representation {
    /// One weight per morph target and frame.
    Targets,
    /// Every drawn vertex's position per frame (rods, the lamp, wide bases).
    Positions,
}

/// How a keyframe's velocity may be edited.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityEdit {
    /// Any vector (full spaces).
    Any,
    /// Only along the scene's vector (a reduced space contains the scene's velocity fields,
    /// `Scene::boundary_fields`, and no other: a new direction needs a new preprocess).
    Scale,
}

/// A keyframe as the page sees it (`GET /api/scene`).
#[derive(Debug, Clone, Serialize)]
pub struct KeyframeInfo {
    /// Position in the time-sorted list; edits name it.
    pub id: usize,
    /// Piece of the scene.
    pub piece: usize,
    /// Index in the piece's keyframes (file order).
    pub index: usize,
    /// Time (s).
    pub time: f64,
    /// `"hard"`, `"soft"` or `"partial"`.
    pub kind: &'static str,
    /// Soft weight (`None` for hard keyframes).
    pub weight: Option<f64>,
    /// The velocity (`null`, `{"uniform", "vertices"}` or `"field"`).
    pub velocity: serde_json::Value,
    /// How the velocity may be edited (`None`: not at all — a field from a file, or an
    /// acceleration end condition).
    pub velocity_editable: Option<VelocityEdit>,
}

/// `GET /api/scene`.
#[derive(Debug, Clone, Serialize)]
pub struct SceneInfo {
    /// The scene file's name.
    pub name: String,
    /// `"shell"`, `"stvk"`, `"rod"` or `"luxo"`.
    pub body: &'static str,
    /// `"one-point"`, `"blend"` or `"couple"`.
    pub method: &'static str,
    /// `"triangles"` or `"segments"`.
    pub drawing: &'static str,
    /// How frames are sent.
    pub representation: Representation,
    /// Drawn vertices.
    pub vertices: usize,
    /// Drawn elements.
    pub elements: usize,
    /// Morph targets (0 for positions).
    pub targets: usize,
    /// Coordinates per point of a velocity vector.
    pub point_dim: usize,
    /// First keyframe time.
    pub start: f64,
    /// Last keyframe time.
    pub end: f64,
    /// Frames per second of the samples.
    pub fps: f64,
    /// Damping and stiffness scale.
    pub params: Params,
    /// Axis-aligned bounds of the drawn rest shape (`min`, `max`).
    pub bounds: Bounds,
    /// Every keyframe, sorted by time.
    pub keyframes: Vec<KeyframeInfo>,
    /// Decoupled models' dimensions.
    pub dims: Vec<usize>,
    /// Seconds of the preprocess.
    pub preprocess_seconds: f64,
}

/// The global parameters of the interaction phase.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Params {
    /// Rayleigh α.
    pub alpha: f64,
    /// Rayleigh β.
    pub beta: f64,
    /// Stiffness scale.
    pub stiffness_scale: f64,
}

/// Axis-aligned bounds.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Bounds {
    /// Smallest coordinates.
    pub min: [f64; 3],
    /// Largest coordinates.
    pub max: [f64; 3],
}

/// The sampled frames of the current motion.
#[derive(Debug, Clone)]
pub struct Frames {
    /// Sample times (uniform at the session's fps, the last clamped to the end).
    pub times: Vec<f64>,
    /// Values per frame (targets' weights, or positions), frame by frame.
    pub values: Vec<f32>,
    /// Values per frame.
    pub width: usize,
}

/// The values an edit may change, to put back when it fails.
struct Saved {
    damping: spacetime::Damping,
    stiffness_scale: f64,
    keyframes: Vec<SavedKeyframe>,
}

/// A keyframe's values before an edit.
struct SavedKeyframe {
    id: usize,
    time: f64,
    weight: Option<f64>,
    /// The velocity, when the edit changes it.
    velocity: Option<Option<Velocity>>,
}

/// An editing session (see the module docs).
pub struct Session {
    scene: Scene,
    file: serde_json::Value,
    animation: Animation,
    projection: Projection,
    motion: Motion,
    /// (piece, index) of each id.
    order: Vec<(usize, usize)>,
    basis: Option<MorphBasis>,
    /// Values per frame: the targets, or 3 per drawn vertex (fixed by the body and basis).
    width: usize,
    fps: f64,
    serial: u32,
    frames: Frames,
    preprocess_seconds: f64,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("scene", &self.scene.path)
            .field("keyframes", &self.order.len())
            .field("serial", &self.serial)
            .finish_non_exhaustive()
    }
}

impl Session {
    /// A session on `scene` (read from `text`, its file) with its preprocess, sampled at `fps`.
    pub fn new(scene: Scene, text: &str, prepared: Prepared, fps: f64) -> Result<Session> {
        if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
            return Err(Error::Option {
                name: "fps",
                reason: format!("{fps} is not in (0, 1000]"),
            });
        }
        let file: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            Error::Spacetime(spacetime::Error::Scene {
                file: scene.path.clone(),
                field: format!("line {}", e.line()),
                reason: e.to_string(),
            })
        })?;
        let animation = prepared.animation;
        let mut order: Vec<(usize, usize)> = animation
            .pieces
            .iter()
            .enumerate()
            .flat_map(|(p, piece)| (0..piece.keyframes.len()).map(move |i| (p, i)))
            .collect();
        let time = |&(p, i): &(usize, usize)| animation.pieces[p].keyframes[i].time;
        order.sort_by(|a, b| time(a).total_cmp(&time(b)).then(a.cmp(b)));
        let mut projection = Projection::new();
        let motion = animation.solve_cached(&mut projection)?;
        let basis = MorphBasis::new(&scene.body, &motion, MAX_TARGETS)?;
        let width = match &basis {
            Some(b) => b.targets.len(),
            None => 3 * drawn(&scene.body).0.len(),
        };
        let mut session = Session {
            scene,
            file,
            animation,
            projection,
            motion,
            order,
            basis,
            width,
            fps,
            serial: 0,
            frames: Frames { times: Vec::new(), values: Vec::new(), width: 0 },
            preprocess_seconds: prepared.seconds,
        };
        session.frames = session.sample()?;
        Ok(session)
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The current animation problem.
    pub fn animation(&self) -> &Animation {
        &self.animation
    }

    /// The current motion.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// The current frames.
    pub fn frames(&self) -> &Frames {
        &self.frames
    }

    /// Accepted updates so far.
    pub fn serial(&self) -> u32 {
        self.serial
    }

    /// How frames are sent.
    pub fn representation(&self) -> Representation {
        if self.basis.is_some() { Representation::Targets } else { Representation::Positions }
    }

    fn keyframe(&self, id: usize) -> &spacetime::Keyframe {
        let (p, i) = self.order[id];
        &self.animation.pieces[p].keyframes[i]
    }

    /// The velocity a keyframe had in the scene file.
    fn file_velocity(&self, id: usize) -> Option<&Velocity> {
        let (p, i) = self.order[id];
        self.scene.pieces[p].keyframes[i].velocity.as_ref()
    }

    /// Whether piece `p` is in a reduced space.
    fn reduced(&self, p: usize) -> bool {
        matches!(self.scene.pieces.get(p).map(|s| s.space), Some(SceneSpace::Reduced { .. }))
    }

    /// How keyframe `id`'s velocity may be edited.
    fn velocity_edit(&self, id: usize) -> Option<VelocityEdit> {
        let p = self.order[id].0;
        let k = self.keyframe(id);
        if k.acceleration.is_some() || matches!(self.file_velocity(id), Some(Velocity::Field(_))) {
            return None;
        }
        // The last keyframe of a piece is the next piece's joint: its space holds the field too.
        let last = self.animation.pieces[p].keyframes.iter().all(|other| other.time <= k.time);
        let reduced = self.reduced(p) || (last && self.reduced(p + 1));
        let scalable = matches!(
            self.file_velocity(id),
            Some(Velocity::Uniform { vector, .. }) if vector.iter().any(|&x| x != 0.0)
        );
        if !reduced {
            Some(VelocityEdit::Any)
        } else if scalable {
            Some(VelocityEdit::Scale)
        } else {
            None
        }
    }

    /// `GET /api/scene`.
    pub fn info(&self) -> SceneInfo {
        let body = &self.scene.body;
        let (vertices, elements) = drawn(body);
        let (drawing, n_elements) = match &elements {
            spacetime::Elements::Triangles(t) => ("triangles", t.len()),
            spacetime::Elements::Segments(s) => ("segments", s.len()),
        };
        let rest = body.points(&body.rest_state()).unwrap_or_default();
        let mut bounds = Bounds { min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] };
        for &v in &vertices {
            if let Some(p) = rest.get(v) {
                for (c, x) in [p.x, p.y, p.z].into_iter().enumerate() {
                    bounds.min[c] = bounds.min[c].min(x);
                    bounds.max[c] = bounds.max[c].max(x);
                }
            }
        }
        let n_points = body.n_points();
        let keyframes = (0..self.order.len())
            .map(|id| {
                let (piece, index) = self.order[id];
                let k = self.keyframe(id);
                let kind = match (&k.pose, k.weight) {
                    (Pose::Partial { .. }, _) => "partial",
                    (_, Some(_)) => "soft",
                    (_, None) => "hard",
                };
                let velocity = match &k.velocity {
                    None => serde_json::Value::Null,
                    Some(Velocity::Field(_)) => "field".into(),
                    Some(Velocity::Uniform { vector, vertices }) => serde_json::json!({
                        "uniform": vector,
                        "vertices": (vertices.len() != n_points).then_some(vertices.len()),
                    }),
                };
                KeyframeInfo {
                    id,
                    piece,
                    index,
                    time: k.time,
                    kind,
                    weight: k.weight,
                    velocity,
                    velocity_editable: self.velocity_edit(id),
                }
            })
            .collect();
        let (start, end) = self.time_range();
        SceneInfo {
            name: self
                .scene
                .path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            body: body_kind(body),
            method: self.animation.method.name(),
            drawing,
            representation: self.representation(),
            vertices: vertices.len(),
            elements: n_elements,
            targets: self.basis.as_ref().map_or(0, |b| b.targets.len()),
            point_dim: body.point_dim(),
            start,
            end,
            fps: self.fps,
            params: Params {
                alpha: self.animation.damping.alpha,
                beta: self.animation.damping.beta,
                stiffness_scale: self.animation.stiffness_scale,
            },
            bounds,
            keyframes,
            dims: self.animation.models.iter().map(|m| m.dim()).collect(),
            preprocess_seconds: self.preprocess_seconds,
        }
    }

    fn time_range(&self) -> (f64, f64) {
        let first = self.order.first().map_or(0.0, |&id| self.time_of(id));
        let last = self.order.last().map_or(0.0, |&id| self.time_of(id));
        (first, last)
    }

    fn time_of(&self, (p, i): (usize, usize)) -> f64 {
        self.animation.pieces[p].keyframes[i].time
    }

    /// `GET /api/mesh`: the drawn surface and the morph targets (docs/editor.md).
    pub fn mesh_bytes(&self) -> Result<Vec<u8>> {
        let body = &self.scene.body;
        match &self.basis {
            Some(b) => Ok(wire::mesh(&b.base, &b.elements, &b.targets)),
            None => {
                let rest = drawn_frames(body, &self.motion, &[self.time_range().0])?;
                Ok(wire::mesh(&rest, &drawn(body).1, &[]))
            }
        }
    }

    /// The current frames in the wire format.
    pub fn frames_bytes(&self) -> Vec<u8> {
        let (start, end) = self.time_range();
        wire::frames(&self.frames, self.serial, start, end)
    }

    /// Sample the current motion.
    fn sample(&self) -> Result<Frames> {
        let (start, end) = self.time_range();
        let times = uniform_times(start, end, self.fps)?;
        let width = self.width;
        if times.len().saturating_mul(width) > MAX_FRAME_VALUES {
            return Err(edit_error(
                "keyframes",
                format!(
                    "{} s at {} fps is {} frames of {width} values, more than the editor sends \
                     ({MAX_FRAME_VALUES} values): shorten the time range or serve with a lower --fps",
                    end - start,
                    self.fps,
                    times.len()
                ),
            ));
        }
        let values: Vec<f64> = match &self.basis {
            Some(b) => b.weights(&self.motion, &times)?,
            None => drawn_frames(&self.scene.body, &self.motion, &times)?
                .iter()
                .flat_map(|v| [v.x, v.y, v.z])
                .collect(),
        };
        if let Some(i) = values.iter().position(|v| !(v.is_finite() && v.abs() < f32::MAX as f64)) {
            return Err(Error::Spacetime(spacetime::Error::NonFinite {
                what: format!("frame {} of the motion", i / width.max(1)),
                index: i % width.max(1),
            }));
        }
        Ok(Frames { times, values: values.iter().map(|&v| v as f32).collect(), width })
    }

    /// Apply an edit: validate it against the current state, change the parameters, re-solve
    /// the splines (the keyframe projections are kept; a changed velocity is re-projected) and
    /// sample the frames. On error nothing changes.
    pub fn apply(&mut self, edit: &Edit) -> Result<()> {
        let saved = self.check(edit)?;
        self.set(edit);
        let result =
            self.animation.solve_cached(&mut self.projection).map_err(Error::from).and_then(
                |motion| {
                    let old = std::mem::replace(&mut self.motion, motion);
                    match self.sample() {
                        Ok(frames) => Ok(frames),
                        Err(e) => {
                            self.motion = old;
                            Err(e)
                        }
                    }
                },
            );
        match result {
            Ok(frames) => {
                self.frames = frames;
                self.serial += 1;
                Ok(())
            }
            Err(e) => {
                self.restore(saved);
                Err(e)
            }
        }
    }

    /// Validate `edit` and return the values it would overwrite.
    fn check(&self, edit: &Edit) -> Result<Saved> {
        let number = |field: &str, v: Option<f64>| -> Result<f64> {
            match v {
                Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
                Some(x) if x.is_finite() => Err(edit_error(field, format!("{x} is negative"))),
                _ => Err(edit_error(field, "not a finite number")),
            }
        };
        for (field, v) in
            [("alpha", edit.alpha), ("beta", edit.beta), ("stiffness_scale", edit.stiffness_scale)]
        {
            if let Some(x) = v {
                number(field, x)?;
            }
        }
        let mut times: Vec<f64> = (0..self.order.len()).map(|id| self.keyframe(id).time).collect();
        let mut keyframes = Vec::new();
        let point_dim = self.scene.body.point_dim();
        let mut seen = vec![false; self.order.len()];
        for (j, k) in edit.keyframes.iter().enumerate() {
            let field = |name: &str| format!("keyframes[{j}].{name}");
            if k.id >= self.order.len() {
                return Err(edit_error(
                    format!("keyframes[{j}].id"),
                    format!("no keyframe {} (the scene has {})", k.id, self.order.len()),
                ));
            }
            if std::mem::replace(&mut seen[k.id], true) {
                return Err(edit_error(
                    format!("keyframes[{j}].id"),
                    format!("keyframe {} appears twice in one edit", k.id),
                ));
            }
            let kf = self.keyframe(k.id);
            if let Some(t) = k.time {
                match t {
                    Some(t) if t.is_finite() => times[k.id] = t,
                    _ => return Err(edit_error(field("time"), "not a finite number")),
                }
            }
            if let Some(w) = k.weight {
                if kf.weight.is_none() {
                    return Err(edit_error(
                        field("weight"),
                        format!("keyframe {} is hard (interpolated): it has no weight", k.id),
                    ));
                }
                number(&field("weight"), w)?;
            }
            if let Some(v) = &k.velocity {
                self.check_velocity(k.id, v.as_deref(), point_dim, &field("velocity"))?;
            }
            let velocity = k.velocity.as_ref().map(|_| kf.velocity.clone());
            keyframes.push(SavedKeyframe { id: k.id, time: kf.time, weight: kf.weight, velocity });
        }
        for id in 1..times.len() {
            if times[id] <= times[id - 1] {
                return Err(edit_error(
                    "keyframes",
                    format!(
                        "times must increase: keyframe {id} at {} is not after keyframe {} at {}",
                        times[id],
                        id - 1,
                        times[id - 1]
                    ),
                ));
            }
        }
        Ok(Saved {
            damping: self.animation.damping,
            stiffness_scale: self.animation.stiffness_scale,
            keyframes,
        })
    }

    fn check_velocity(
        &self,
        id: usize,
        v: Option<&[f64]>,
        point_dim: usize,
        field: &str,
    ) -> Result<()> {
        let Some(v) = v else {
            return match self.velocity_edit(id) {
                Some(VelocityEdit::Any) => Ok(()),
                Some(VelocityEdit::Scale) => Err(edit_error(
                    field,
                    format!(
                        "piece {}'s reduced space was built with keyframe {id}'s velocity: \
                         scale it (a non-zero multiple), or change the scene and restart",
                        self.order[id].0
                    ),
                )),
                None => Err(edit_error(field, format!("keyframe {id}'s velocity is not editable"))),
            };
        };
        if v.len() != point_dim {
            return Err(edit_error(
                field,
                format!("{} components; a point has {point_dim}", v.len()),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(edit_error(field, "every component must be a finite number"));
        }
        match self.velocity_edit(id) {
            None => Err(edit_error(
                field,
                format!(
                    "keyframe {id}'s velocity cannot be edited here (a field from a file, an \
                     acceleration end condition, or a reduced space built without a velocity \
                     there: add one to the scene and restart)"
                ),
            )),
            Some(VelocityEdit::Any) => Ok(()),
            Some(VelocityEdit::Scale) => {
                let Some(Velocity::Uniform { vector: v0, .. }) = self.file_velocity(id) else {
                    return Err(edit_error(field, "no scene velocity to scale"));
                };
                // Parallel to the scene's vector to rounding: |v × v0|² ≤ (10⁻¹² |v||v0|)²
                // (Lagrange's identity |v|²|v0|² − (v·v0)², so a 1-D point is always parallel).
                let dot: f64 = v.iter().zip(v0).map(|(a, b)| a * b).sum();
                let (nv, n0) =
                    (v.iter().map(|a| a * a).sum::<f64>(), v0.iter().map(|a| a * a).sum::<f64>());
                if nv == 0.0 || nv * n0 - dot * dot > 1e-24 * nv * n0 {
                    return Err(edit_error(
                        field,
                        format!(
                            "piece {}'s reduced space contains the scene's velocity {v0:?} at \
                             keyframe {id}, not other directions: scale it, or change the scene \
                             and restart",
                            self.order[id].0
                        ),
                    ));
                }
                Ok(())
            }
        }
    }

    /// Write a checked edit into the animation.
    fn set(&mut self, edit: &Edit) {
        if let Some(Some(a)) = edit.alpha {
            self.animation.damping.alpha = a;
        }
        if let Some(Some(b)) = edit.beta {
            self.animation.damping.beta = b;
        }
        if let Some(Some(s)) = edit.stiffness_scale {
            self.animation.stiffness_scale = s;
        }
        let n_points = self.scene.body.n_points();
        for k in &edit.keyframes {
            let (p, i) = self.order[k.id];
            let vertices = k.velocity.as_ref().map(|_| match self.file_velocity(k.id) {
                Some(Velocity::Uniform { vertices, .. }) => vertices.clone(),
                _ => (0..n_points).collect(),
            });
            let kf = &mut self.animation.pieces[p].keyframes[i];
            if let Some(Some(t)) = k.time {
                kf.time = t;
            }
            if let Some(Some(w)) = k.weight {
                kf.weight = Some(w);
            }
            if let (Some(v), Some(vertices)) = (&k.velocity, vertices) {
                kf.velocity =
                    v.as_ref().map(|vector| Velocity::Uniform { vector: vector.clone(), vertices });
                self.projection.forget(p, i);
            }
        }
    }

    fn restore(&mut self, saved: Saved) {
        self.animation.damping = saved.damping;
        self.animation.stiffness_scale = saved.stiffness_scale;
        for SavedKeyframe { id, time, weight, velocity } in saved.keyframes.into_iter().rev() {
            let (p, i) = self.order[id];
            let kf = &mut self.animation.pieces[p].keyframes[i];
            kf.time = time;
            kf.weight = weight;
            if let Some(velocity) = velocity {
                kf.velocity = velocity;
                self.projection.forget(p, i);
            }
        }
    }

    /// `GET /api/animation.glb`: the current motion as `modal animate -o X.glb` writes it.
    pub fn glb(&self) -> Result<Vec<u8>> {
        Ok(glb_bytes(&self.scene.body, &self.motion, &self.frames.times, false)?.0)
    }

    /// `GET /api/scene.json`: the scene file with the current times, weights, velocities,
    /// damping and stiffness scale; every other field as the file has it (file names stay
    /// relative to the scene's folder).
    pub fn scene_json(&self) -> Result<String> {
        let mut file = self.file.clone();
        let n_points = self.scene.body.n_points();
        for (p, i) in self.order.iter().copied() {
            let kf = &self.animation.pieces[p].keyframes[i];
            let slot = if file.get("pieces").is_some_and(|p| !p.is_null()) {
                file.get_mut("pieces")
                    .and_then(|v| v.get_mut(p))
                    .and_then(|v| v.get_mut("keyframes"))
            } else {
                file.get_mut("keyframes")
            }
            .and_then(|v| v.get_mut(i))
            .and_then(|v| v.as_object_mut())
            .ok_or_else(|| edit_error(format!("pieces[{p}].keyframes[{i}]"), "not in the file"))?;
            slot.insert("time".into(), kf.time.into());
            if let Some(w) = kf.weight {
                slot.insert("weight".into(), w.into());
            }
            let file_velocity = &self.scene.pieces[p].keyframes[i].velocity;
            if kf.velocity != *file_velocity {
                match &kf.velocity {
                    None => {
                        slot.remove("velocity");
                    }
                    Some(Velocity::Uniform { vector, vertices }) => {
                        let mut v = serde_json::json!({ "uniform": vector });
                        if vertices.len() != n_points {
                            v["vertices"] = serde_json::json!(vertices);
                        }
                        slot.insert("velocity".into(), v);
                    }
                    Some(Velocity::Field(_)) => {} // not editable: as the file has it
                }
            }
        }
        let obj = file
            .as_object_mut()
            .ok_or_else(|| edit_error("scene", "the scene file is not a JSON object"))?;
        obj.insert(
            "damping".into(),
            serde_json::json!({
                "alpha": self.animation.damping.alpha,
                "beta": self.animation.damping.beta,
            }),
        );
        obj.insert("stiffness_scale".into(), self.animation.stiffness_scale.into());
        serde_json::to_string_pretty(&file)
            .map_err(|e| edit_error("scene", format!("cannot write the scene: {e}")))
    }
}

/// The body's name in the scene file (`model.kind`).
fn body_kind(body: &spacetime::Body) -> &'static str {
    match body {
        spacetime::Body::Shell { .. } => "shell",
        spacetime::Body::Stvk { .. } => "stvk",
        spacetime::Body::Rod(_) => "rod",
        spacetime::Body::Luxo(_) => "luxo",
    }
}
