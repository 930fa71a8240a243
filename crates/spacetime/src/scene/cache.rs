//! A scene's preprocess saved to a file and reused while nothing it depends on changes
//! (`modal animate --preprocessed FILE`): Algorithm 1 splits the work into a preprocess and an
//! interaction phase, and editing times, weights, velocities, damping or the stiffness scale of
//! a scene should not pay the eigensolves again.
//!
//! The file is JSON (`format`, `key`, the piece → model map, the decoupled models with every
//! float as the hex digits of its bits, as `DecoupledModel::to_json`), so a reload gives
//! bit-identical frames. `key` is a 64-bit FNV-1a digest of everything the preprocess reads:
//! the body (kind, parameters, rest positions and elements), gravity, the linearisation state,
//! and per piece its constraints, its space and — for a reduced space — the poses Algorithm 2
//! is built from and the velocity fields it adds (`ReducedSpec::directions`); multi-point
//! scenes add every keyframe's linearisation state. A file whose key differs is recomputed and replaced.

use super::{ConstraintSet, Prepared, Scene, SceneSpace};
use crate::animation::Pose;
use crate::body::Body;
use crate::error::{Error, Result};
use crate::preprocess::{DecoupledModel, PreprocessOptions};
use eigen::Progress;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// Version of the preprocess file.
pub const PREPROCESS_FILE_VERSION: u32 = 2;

#[derive(Serialize, Deserialize)]
struct PreprocessFile {
    format: u32,
    key: String,
    piece_models: Vec<usize>,
    /// Multi-point: the model of every knot, per piece (empty lists for one-point).
    knot_models: Vec<Vec<usize>>,
    model_states: Vec<String>,
    models: Vec<DecoupledModel>,
}

/// FNV-1a, 64 bits, over the pushed words.
struct Digest(u64);

impl Digest {
    fn new() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64s(&mut self, xs: &[f64]) {
        self.word(xs.len() as u64);
        xs.iter().for_each(|x| self.word(x.to_bits()));
    }
    fn usizes(&mut self, xs: impl IntoIterator<Item = usize>) {
        let mut n = 0u64;
        for x in xs {
            self.word(x as u64);
            n += 1;
        }
        self.word(n);
    }
}

fn body_digest(d: &mut Digest, body: &Body) {
    match body {
        Body::Shell { mesh, params } => {
            d.word(1);
            d.f64s(&[params.bending, params.stretch, params.density]);
            d.usizes(mesh.triangles().iter().flatten().copied());
        }
        Body::Stvk { mesh, params } => {
            d.word(2);
            let (tag, a, b) = match params.material {
                dynamics::stvk::Material::Lame { lambda, mu } => (0, lambda, mu),
                dynamics::stvk::Material::Young { young, poisson } => (1, young, poisson),
            };
            d.word(tag);
            d.f64s(&[a, b, params.density]);
            d.usizes(mesh.tets().iter().flatten().copied());
        }
        Body::Rod(rod) => {
            d.word(3);
            d.f64s(&rod.lengths);
            d.f64s(&rod.masses);
            d.f64s(&rod.rest_angles);
            d.f64s(&[rod.bending, rod.gravity]);
            d.word(u64::from(rod.free_root));
        }
        Body::Luxo(lamp) => {
            d.word(4);
            d.f64s(&lamp.lengths);
            d.f64s(&lamp.densities.iter().flat_map(|&(a, b)| [a, b]).collect::<Vec<_>>());
            d.f64s(&lamp.foot_angles);
            d.f64s(&lamp.rest_angles);
            d.f64s(&[lamp.bending, lamp.gravity]);
        }
    }
    d.f64s(&body.rest_state());
}

fn constraints_digest(d: &mut Digest, c: &ConstraintSet) {
    d.usizes(c.fixed.iter().copied());
    d.usizes(c.sliding.iter().flat_map(|&(v, a)| [v, a as usize]));
}

impl Scene {
    /// The digest of everything [`Scene::preprocess`] depends on (see `scene::cache`), as 16
    /// hex digits.
    pub fn preprocess_key(&self) -> String {
        let mut d = Digest::new();
        d.word(u64::from(PREPROCESS_FILE_VERSION));
        body_digest(&mut d, &self.body);
        d.f64s(&self.gravity);
        match &self.linearise_at {
            None => d.word(0),
            Some(x) => d.f64s(x),
        }
        // Multi-point: every keyframe's linearisation state (the method does not enter the
        // preprocess).
        match &self.keyframe_linearisations {
            None => d.word(0),
            Some(states) => {
                d.word(1);
                for z in states.iter().flatten() {
                    d.f64s(&z.state);
                }
            }
        }
        d.word(self.pieces.len() as u64);
        for (p, piece) in self.pieces.iter().enumerate() {
            constraints_digest(&mut d, &piece.constraints);
            match piece.space {
                SceneSpace::Full => d.word(10),
                SceneSpace::Reduced { modes_per_keyframe, rank_tol } => {
                    d.word(11);
                    d.word(modes_per_keyframe as u64);
                    d.f64s(&[rank_tol.unwrap_or(-1.0)]);
                    // Algorithm 2's poses: the full keyframe poses and the joint pose.
                    for kf in &piece.keyframes {
                        if let Pose::Full(x) = &kf.pose {
                            d.f64s(x);
                        }
                    }
                    // …and the velocity fields it adds to the space.
                    for v in self.boundary_fields(p) {
                        d.f64s(&v);
                    }
                    if p > 0
                        && let Some(k) = self.pieces[p - 1]
                            .keyframes
                            .iter()
                            .max_by(|a, b| a.time.total_cmp(&b.time))
                        && let Pose::Full(x) = &k.pose
                    {
                        d.f64s(x);
                    }
                }
            }
        }
        format!("{:016x}", d.0)
    }

    /// [`Scene::preprocess`] through the file `path`: when it holds this scene's key, the
    /// models are read from it (`Prepared::seconds` is then the time to read it); otherwise
    /// they are computed and the file is written (atomically). Returns whether the file was
    /// used. A file that exists but cannot be parsed is an error naming it (it is not
    /// overwritten).
    pub fn preprocess_cached(
        &self,
        path: &Path,
        opts: &PreprocessOptions,
        progress: &dyn Progress,
    ) -> Result<(Prepared, bool)> {
        let start = std::time::Instant::now();
        let key = self.preprocess_key();
        if path.exists() {
            let text = std::fs::read_to_string(path)
                .map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
            let file: PreprocessFile = serde_json::from_str(&text).map_err(|e| Error::Scene {
                file: path.to_path_buf(),
                field: format!("line {} column {}", e.line(), e.column()),
                reason: format!("not a preprocess file: {e}"),
            })?;
            if file.format == PREPROCESS_FILE_VERSION
                && file.key == key
                && file.piece_models.len() == self.pieces.len()
                && file.piece_models.iter().all(|&m| m < file.models.len())
                && file.knot_models.len() == self.pieces.len()
                && file.knot_models.iter().flatten().all(|&m| m < file.models.len())
                && file.model_states.len() == file.models.len()
            {
                let models: Vec<Arc<DecoupledModel>> =
                    file.models.into_iter().map(Arc::new).collect();
                let pieces = file.piece_models.into_iter().zip(file.knot_models).collect();
                let animation = self.animation(models, pieces, self.method);
                let prepared = Prepared {
                    animation,
                    seconds: start.elapsed().as_secs_f64(),
                    model_states: file.model_states,
                };
                return Ok((prepared, true));
            }
        }
        let prepared = self.preprocess(opts, progress)?;
        let file = PreprocessFile {
            format: PREPROCESS_FILE_VERSION,
            key,
            piece_models: prepared.animation.pieces.iter().map(|p| p.model).collect(),
            knot_models: prepared.animation.pieces.iter().map(|p| p.models.clone()).collect(),
            model_states: prepared.model_states.clone(),
            models: prepared.animation.models.iter().map(|m| (**m).clone()).collect(),
        };
        let text =
            serde_json::to_vec(&file).map_err(|e| Error::Format { reason: e.to_string() })?;
        mesh_core::io::write_atomic(path, &text)?;
        Ok((prepared, false))
    }
}
