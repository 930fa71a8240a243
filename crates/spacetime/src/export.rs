//! Writing a [`Motion`] for other programs (formats in `docs/spacetime.md`, "Export"):
//!
//! * **glTF binary** (`.glb`): the body's surface with morph targets and one animation of their
//!   weights (`mesh_core::io::gltf_morph`). When every model is reduced and the
//!   [`MorphBasis`] has at most [`MAX_MODE_TARGETS`] targets, the targets are the modes
//!   themselves (the columns of `Φ = V C`, which span the same space as Algorithm 2's `V`; one
//!   block per space — the models of a multi-point piece share their piece's — plus a
//!   base-offset target for a base that differs from the first's) and the weights are the mode
//!   coordinates, so `x(t) = x_b + Φ ω(t)` exactly at the samples and linearly interpolated
//!   between them. Otherwise (a full space, a rod or lamp, or
//!   [`ExportOptions::bake`]) the frames are **baked**: one target per sample, holding that
//!   frame's displacement, with one-hot weights (linear interpolation between consecutive
//!   frames).
//! * **PC2** (`.pc2`, Blender's point cache): little-endian, `POINTCACHE2\0`, version 1, point
//!   count, start frame, sample rate, sample count, then `samples × points × 3` f32 — every
//!   drawn point in the model's order (a shell's vertices; a solid's boundary vertices, as
//!   `modal convert` writes its surface, so Blender's Mesh Cache modifier plays the cache on
//!   that mesh), samples on a uniform frame grid.
//! * **A frame sequence** (`DIR/frame_%04d.EXT`): one mesh file per sample, `%04d` the 0-based
//!   sample index (`%d` or `%0Nd`, `N` ≤ 9), `EXT` any mesh format of `mesh_core::io`; a
//!   tetrahedral model's `.msh` frames are Gmsh 2.2 ASCII with every vertex and tetrahedron in
//!   the model's order at full precision. Rods and the lamp are written as OBJ polylines.
//!
//! Every file is written atomically (`mesh_core::io::write_atomic`).

use crate::body::{Body, Elements};
use crate::error::{Error, Result};
use crate::motion::Motion;
use crate::preprocess::{DecoupledModel, SpaceInfo};
use mesh_core::Vec3;
use mesh_core::io::gltf_morph::{MorphAnimation, MorphInterpolation, MorphPrimitive};
use mesh_core::io::{AnyMesh, Format, WriteOptions};
use std::path::{Path, PathBuf};

/// Most mode columns written as morph targets; more are baked (viewers slow down with many
/// targets, and a baked file of a few dozen frames is smaller).
pub const MAX_MODE_TARGETS: usize = 128;

/// Most frames a baked glTF holds (its weights are a frames × frames matrix).
pub const MAX_BAKED_FRAMES: usize = 4096;

/// Most frame points (frames × drawn vertices) a baked glTF holds: 384 MiB of f32 targets.
pub const MAX_BAKED_POINTS: usize = 1 << 25;

/// Where and how to write.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// A `.glb` file.
    Glb(PathBuf),
    /// A `.pc2` point cache.
    Pc2(PathBuf),
    /// A numbered sequence of mesh files.
    Frames(FramePattern),
}

/// `DIR/PREFIX%0Nd SUFFIX.EXT`: the file of sample `k` is `PREFIX`, `k` zero-padded to `N`
/// digits, `SUFFIX`.
#[derive(Debug, Clone, PartialEq)]
pub struct FramePattern {
    /// Text before the number (folder included).
    pub prefix: String,
    /// Minimum digits (`%d`: 1).
    pub width: usize,
    /// Text after the number (ending in the extension).
    pub suffix: String,
    /// The mesh format of the extension.
    pub format: Format,
}

impl FramePattern {
    /// The file of sample `k`.
    pub fn path(&self, k: usize) -> PathBuf {
        PathBuf::from(format!("{}{:0w$}{}", self.prefix, k, self.suffix, w = self.width))
    }
}

fn bad_output(text: &str, reason: impl Into<String>) -> Error {
    Error::Scene { file: PathBuf::from(text), field: "output".into(), reason: reason.into() }
}

impl Output {
    /// Parse an output name: `*.glb`, `*.pc2`, or a pattern with one `%d` / `%0Nd`.
    pub fn parse(text: &str) -> Result<Output> {
        if let Some(i) = text.find('%') {
            let rest = &text[i + 1..];
            let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
            if !rest[digits.len()..].starts_with('d') {
                return Err(bad_output(
                    text,
                    "a frame pattern needs %d or %0Nd (e.g. frame_%04d.obj)",
                ));
            }
            let width = if digits.is_empty() {
                1
            } else if digits.starts_with('0') && digits.len() == 2 {
                (digits.as_bytes()[1] - b'0') as usize
            } else {
                return Err(bad_output(text, format!("%{digits}d: use %0Nd with one digit N")));
            };
            let suffix = rest[digits.len() + 1..].to_string();
            if suffix.contains('%') || text[..i].contains('%') {
                return Err(bad_output(text, "a frame pattern has exactly one %d"));
            }
            let format = Format::from_path(Path::new(&format!("frame{suffix}")))
                .map_err(|e| bad_output(text, e.to_string()))?;
            if format == Format::TetGen {
                return Err(bad_output(text, "TetGen frames are file pairs; use .msh"));
            }
            return Ok(Output::Frames(FramePattern {
                prefix: text[..i].to_string(),
                width: width.max(1),
                suffix,
                format,
            }));
        }
        match Path::new(text).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase) {
            Some(e) if e == "glb" => Ok(Output::Glb(text.into())),
            Some(e) if e == "pc2" => Ok(Output::Pc2(text.into())),
            _ => Err(bad_output(
                text,
                "expected OUT.glb, OUT.pc2 or a frame pattern such as DIR/frame_%04d.obj",
            )),
        }
    }

    /// Whether the output needs uniformly spaced samples (PC2 stores a start and a rate).
    pub fn needs_uniform_times(&self) -> bool {
        matches!(self, Output::Pc2(_))
    }

    /// Check, before anything is computed, that `body` can be written this way and that the
    /// folder of a `.glb` or `.pc2` exists (a frame sequence's folder is created).
    pub fn check(&self, body: &Body) -> Result<()> {
        if let Output::Glb(p) | Output::Pc2(p) = self {
            check_folder(p)?;
        }
        if let Output::Frames(p) = self
            && !body.is_linear()
            && p.format != Format::Obj
        {
            return Err(bad_output(
                &format!("{}%0{}d{}", p.prefix, p.width, p.suffix),
                "rod and lamp frames are polylines: use an .obj pattern",
            ));
        }
        Ok(())
    }
}

/// An error unless the folder `path` would be written in exists.
pub fn check_folder(path: &Path) -> Result<()> {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() && !d.is_dir() => Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "its folder does not exist"),
        }),
        _ => Ok(()),
    }
}

/// Options of [`write()`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExportOptions {
    /// Always bake glTF frames (for viewers that cap the number of active morph targets).
    pub bake: bool,
    /// The frame rate of uniform samples (PC2's rate; `None`: from the times).
    pub fps: Option<f64>,
}

/// What [`write()`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Morph targets of a glTF (0 otherwise).
    pub morph_targets: usize,
    /// Whether a glTF's frames were baked.
    pub baked: bool,
}

/// Uniform sample times `start + k / fps`, `k = 0, 1, …`, up to `end` (inclusive within
/// `10⁻⁹` of a frame).
pub fn uniform_times(start: f64, end: f64, fps: f64) -> Result<Vec<f64>> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(Error::InvalidParameter {
            name: "fps".into(),
            value: fps,
            reason: "must be finite and > 0",
        });
    }
    let frames = ((end - start) * fps + 1e-9).floor();
    if !(0.0..1e7).contains(&frames) {
        return Err(Error::InvalidParameter {
            name: "fps".into(),
            value: fps,
            reason: "gives no frame, or more than 10^7 frames, over the keyframe times",
        });
    }
    Ok((0..=frames as usize).map(|k| (start + k as f64 / fps).min(end)).collect())
}

/// Write `motion` of `body`, sampled at `times`, to `output`.
pub fn write(
    output: &Output,
    body: &Body,
    motion: &Motion,
    times: &[f64],
    opts: &ExportOptions,
) -> Result<Written> {
    output.check(body)?;
    if times.is_empty() {
        return Err(Error::InvalidParameter {
            name: "times".into(),
            value: 0.0,
            reason: "no sample time",
        });
    }
    match output {
        Output::Pc2(path) => {
            let points = frame_points(body, motion, times)?;
            let rate = pc2_rate(times, opts.fps)?;
            // The drawn vertices only (a solid's interior ones are invisible), so the cache
            // matches the surface `modal convert` writes and Blender's Mesh Cache plays it.
            let (kept, _) = drawn(body);
            let surface: Vec<Vec<Vec3>> =
                points.iter().map(|p| kept.iter().map(|&v| p[v]).collect()).collect();
            mesh_core::io::write_atomic(path, &pc2_bytes(&surface, times[0] * rate, 1.0)?)?;
            Ok(Written { files: vec![path.clone()], morph_targets: 0, baked: false })
        }
        Output::Frames(pattern) => {
            if let Some(dir) = pattern.path(0).parent()
                && !dir.as_os_str().is_empty()
            {
                std::fs::create_dir_all(dir)
                    .map_err(|e| Error::Io { path: dir.to_path_buf(), source: e })?;
            }
            let mut files = Vec::with_capacity(times.len());
            for (k, p) in frame_points(body, motion, times)?.iter().enumerate() {
                let path = pattern.path(k);
                let bytes = frame_bytes(body, p, pattern.format, k, times[k])?;
                mesh_core::io::write_atomic(&path, &bytes)?;
                files.push(path);
            }
            Ok(Written { files, morph_targets: 0, baked: false })
        }
        Output::Glb(path) => {
            let (bytes, targets, baked) = glb_bytes(body, motion, times, opts.bake)?;
            mesh_core::io::write_atomic(path, &bytes)?;
            Ok(Written { files: vec![path.clone()], morph_targets: targets, baked })
        }
    }
}

/// The drawn points of the motion at every time (one batched evaluation of the frames).
fn frame_points(body: &Body, motion: &Motion, times: &[f64]) -> Result<Vec<Vec<Vec3>>> {
    let n = motion.n();
    let mut frames = vec![0.0; n * times.len()];
    motion.frames_into(times, &mut frames)?;
    frames.chunks_exact(n).map(|x| body.points(x)).collect()
}

/// PC2's sample rate in frames per second: `fps`, or from uniform `times`.
fn pc2_rate(times: &[f64], fps: Option<f64>) -> Result<f64> {
    let rate = match fps {
        Some(f) => f,
        None if times.len() >= 2 => 1.0 / (times[1] - times[0]),
        None => 1.0,
    };
    for (k, w) in times.windows(2).enumerate() {
        // Uniform to 10⁻⁶ of a frame: times computed as start + k/fps are within a few ulps.
        if ((w[1] - w[0]) * rate - 1.0).abs() > 1e-6 {
            return Err(Error::InvalidParameter {
                name: format!("time {}", k + 1),
                value: w[1],
                reason: "PC2 stores uniformly spaced samples: use --fps, not uneven --times",
            });
        }
    }
    Ok(rate)
}

/// The bytes of a PC2 point cache of `frames` (each the same number of points).
pub fn pc2_bytes(frames: &[Vec<Vec3>], start_frame: f64, sample_rate: f64) -> Result<Vec<u8>> {
    let points = frames.first().map_or(0, Vec::len);
    let (p32, s32) = (i32::try_from(points), i32::try_from(frames.len()));
    let (Ok(p32), Ok(s32)) = (p32, s32) else {
        return Err(Error::InvalidParameter {
            name: "pc2 size".into(),
            value: points as f64,
            reason: "exceeds i32",
        });
    };
    let mut out = Vec::with_capacity(32 + frames.len() * points * 12);
    out.extend_from_slice(b"POINTCACHE2\0");
    out.extend_from_slice(&1i32.to_le_bytes());
    out.extend_from_slice(&p32.to_le_bytes());
    out.extend_from_slice(&(start_frame as f32).to_le_bytes());
    out.extend_from_slice(&(sample_rate as f32).to_le_bytes());
    out.extend_from_slice(&s32.to_le_bytes());
    for (k, f) in frames.iter().enumerate() {
        if f.len() != points {
            return Err(Error::Shape {
                what: format!("pc2 frame {k}"),
                expected: points,
                got: f.len(),
            });
        }
        for p in f {
            for c in [p.x, p.y, p.z] {
                let v = c as f32;
                if !v.is_finite() {
                    return Err(Error::NonFinite { what: format!("pc2 frame {k}"), index: 0 });
                }
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    Ok(out)
}

/// One frame file.
fn frame_bytes(body: &Body, p: &[Vec3], format: Format, k: usize, t: f64) -> Result<Vec<u8>> {
    let opts = WriteOptions::default();
    Ok(match body {
        Body::Shell { mesh, .. } => {
            mesh_core::io::frame_to_bytes(&AnyMesh::Tri(mesh.clone()), p, format, &opts)?
        }
        Body::Stvk { mesh, .. } => {
            mesh_core::io::frame_to_bytes(&AnyMesh::Tet(mesh.clone()), p, format, &opts)?
        }
        Body::Rod(_) | Body::Luxo(_) => {
            let Elements::Segments(segs) = body.elements() else {
                unreachable!("rods draw segments")
            };
            let pairs: Vec<[Vec3; 2]> = segs.iter().map(|s| [p[s[0]], p[s[1]]]).collect();
            let lines: Vec<mesh_core::io::obj::Polyline<'_>> = pairs
                .iter()
                .enumerate()
                .map(|(i, q)| mesh_core::io::obj::Polyline { group: format!("link{i}"), points: q })
                .collect();
            mesh_core::io::obj::polylines_to_bytes(
                &format!("modal animate: frame {k}, t = {t}"),
                &lines,
            )?
        }
    })
}

/// The vertices a glTF draws (those its elements reference), in order, and the elements
/// renumbered over them.
pub fn drawn(body: &Body) -> (Vec<usize>, Elements) {
    let elements = body.elements();
    let n = body.n_points();
    let mut index = vec![usize::MAX; n];
    let mut kept = Vec::new();
    let mut visit = |v: usize| {
        if index[v] == usize::MAX {
            index[v] = kept.len();
            kept.push(v);
        }
    };
    match &elements {
        Elements::Triangles(t) => t.iter().flatten().for_each(|&v| visit(v)),
        Elements::Segments(s) => s.iter().flatten().for_each(|&v| visit(v)),
    }
    // Keep the model's order among the drawn vertices.
    kept.sort_unstable();
    for (i, &v) in kept.iter().enumerate() {
        index[v] = i;
    }
    let renumbered = match elements {
        Elements::Triangles(t) => {
            Elements::Triangles(t.iter().map(|e| e.map(|v| index[v])).collect())
        }
        Elements::Segments(s) => {
            Elements::Segments(s.iter().map(|e| e.map(|v| index[v])).collect())
        }
    };
    (kept, renumbered)
}

/// The morph-target form of a motion: `x_i(t) = base_i + Σ_k w_k(t) targets[k]_i` over the
/// drawn vertices, exact at every time (not only at samples). Models that share a space (the
/// models of a multi-point piece, §2.8: `Φ_j = V C_j`) share one block of targets, the modes
/// `Φ_R` of the piece's first model `R`; another model's coordinates are mapped into it by the
/// change of basis `Φ_R (T ω + b) = Φ_j ω + x_b,j − x_b,R` (`DecoupledModel::change_of_basis`,
/// checked column by column, else the model gets a block of its own). A base that differs
/// from the first model's (or lies outside the block's span) adds one offset target. The
/// weights at `t` are `Σ h (T ω(t) + b)` over the pieces with weight `h` there
/// (`Motion::weighted_coordinates`; blending: two at once). Only bodies whose coordinates are
/// positions (shells and solids) have it. The editor sends it once and the weights per edit
/// (docs/editor.md); the glTF export writes it when every space is reduced.
#[derive(Debug, Clone)]
pub struct MorphBasis {
    /// The drawn vertices, in model order (`vertices[i]` is drawn vertex `i`).
    pub vertices: Vec<usize>,
    /// The elements over the drawn vertices.
    pub elements: Elements,
    /// `x_b` of the first model, drawn vertices.
    pub base: Vec<Vec3>,
    /// The targets, drawn vertices each.
    pub targets: Vec<Vec<Vec3>>,
    /// A name per target (`block0 mode3`, `model1 base`).
    pub names: Vec<String>,
    /// How each model's coordinates become weights.
    maps: Vec<ModelMap>,
}

/// Model `model`'s coordinates as weights: `w[start..start + dim] += h (T ω + b)` (`T = I`,
/// `b = 0` for a block's own model), `w[o] += h` for each offset target `o`.
#[derive(Debug, Clone)]
struct ModelMap {
    model: usize,
    start: usize,
    dim: usize,
    /// Row-major `dim × d_model`, or `None` for the identity.
    t: Option<Vec<f64>>,
    b: Vec<f64>,
    offsets: Vec<usize>,
}

/// Columns and bases agree to this relative size (max norm) when a model is mapped into
/// another's block: the change of basis of two equal spaces is exact to rounding of an
/// `n`-term product, far below it.
const SAME_SPACE_TOL: f64 = 1e-9;

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The targets of a [`MorphBasis`] as they are built.
struct Targets<'a> {
    vertices: &'a [usize],
    base0: &'a [f64],
    targets: Vec<Vec<Vec3>>,
    names: Vec<String>,
    blocks: usize,
}

impl Targets<'_> {
    fn pick(&self, x: &[f64]) -> Vec<Vec3> {
        self.vertices.iter().map(|&v| Vec3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2])).collect()
    }

    /// An offset target `d`, unless it is zero on the drawn vertices.
    fn offset(&mut self, d: &[f64], name: String) -> Option<usize> {
        let p = self.pick(d);
        p.iter().any(|v| v.norm() > 0.0).then(|| {
            self.targets.push(p);
            self.names.push(name);
            self.targets.len() - 1
        })
    }

    /// A block of model `model`'s own modes (and its base offset).
    fn own(&mut self, model: usize, m: &DecoupledModel) -> ModelMap {
        let start = self.targets.len();
        for j in 0..m.dim() {
            let col = self.pick(m.mode(j).unwrap_or(&[]));
            self.targets.push(col);
            self.names.push(format!("block{} mode{j}", self.blocks));
        }
        self.blocks += 1;
        let d: Vec<f64> = m.base().iter().zip(self.base0).map(|(a, c)| a - c).collect();
        let offsets = self.offset(&d, format!("model{model} base")).into_iter().collect();
        ModelMap { model, start, dim: m.dim(), t: None, b: vec![0.0; m.dim()], offsets }
    }

    /// Model `m` (index `mi`) mapped into the block `rm` of model `r`, when `Φ_r T`
    /// reproduces every column of `Φ_m` to [`SAME_SPACE_TOL`]; the part of its base outside
    /// the block's affine span becomes an offset target.
    fn same_space(
        &mut self,
        r: &DecoupledModel,
        rm: &ModelMap,
        m: &DecoupledModel,
        mi: usize,
    ) -> Result<Option<ModelMap>> {
        let (t, b) = r.change_of_basis(m)?;
        let (dr, dm) = (r.dim(), m.dim());
        let combine = |coef: &dyn Fn(usize) -> f64| -> Vec<f64> {
            let mut x = vec![0.0; m.n()];
            for i in 0..dr {
                let c = coef(i);
                let col = r.mode(i).unwrap_or(&[]);
                x.iter_mut().zip(col).for_each(|(a, v)| *a += c * v);
            }
            x
        };
        for j in 0..dm {
            let col = m.mode(j).unwrap_or(&[]);
            let fit = combine(&|i| t[i * dm + j]);
            let err = fit.iter().zip(col).fold(0.0_f64, |e, (a, c)| e.max((a - c).abs()));
            if err > SAME_SPACE_TOL * max_abs(col).max(f64::MIN_POSITIVE) {
                return Ok(None);
            }
        }
        let fit = combine(&|i| b[i]);
        let rest: Vec<f64> =
            m.base().iter().zip(r.base()).zip(&fit).map(|((a, c), f)| a - c - f).collect();
        let scale = max_abs(m.base()).max(max_abs(r.base())).max(f64::MIN_POSITIVE);
        let mut offsets = rm.offsets.clone();
        if max_abs(&rest) > SAME_SPACE_TOL * scale {
            offsets.extend(self.offset(&rest, format!("model{mi} base")));
        }
        Ok(Some(ModelMap { model: mi, start: rm.start, dim: dr, t: Some(t), b, offsets }))
    }
}

impl MorphBasis {
    /// The basis of `motion`, or `None` when `body` is a rod or the lamp (angles, not
    /// positions) or the basis would have more than `max_targets` targets.
    pub fn new(body: &Body, motion: &Motion, max_targets: usize) -> Result<Option<MorphBasis>> {
        let solved = motion.pieces();
        if !body.is_linear() || solved.is_empty() {
            return Ok(None);
        }
        let (vertices, elements) = drawn(body);
        let base0 = solved[0].model().base();
        let mut out = Targets {
            vertices: &vertices,
            base0,
            targets: Vec::new(),
            names: Vec::new(),
            blocks: 0,
        };
        let mut maps: Vec<ModelMap> = Vec::new();
        for (s, piece) in solved.iter().enumerate() {
            let (mi, m) = (piece.model_index(), piece.model());
            if maps.iter().any(|x| x.model == mi) {
                continue;
            }
            // The animation piece's first model: its block spans the others' modes (§2.8, one
            // space per piece).
            let first = motion.piece_of(s).and_then(|(g, _)| motion.members(g)).map(|r| r.start);
            let mut map = None;
            if let Some(f) = first.filter(|&f| solved[f].model_index() != mi) {
                let (ri, r) = (solved[f].model_index(), solved[f].model());
                if !maps.iter().any(|x| x.model == ri) {
                    if out.targets.len() + r.dim() + 1 > max_targets {
                        return Ok(None);
                    }
                    maps.push(out.own(ri, r));
                }
                if let Some(rm) = maps.iter().find(|x| x.model == ri && x.t.is_none()).cloned() {
                    map = out.same_space(r, &rm, m, mi)?;
                }
            }
            let map = match map {
                Some(map) => map,
                // A block and its offset: refused before it is built.
                None if out.targets.len() + m.dim() + 1 > max_targets => return Ok(None),
                None => out.own(mi, m),
            };
            maps.push(map);
            if out.targets.len() > max_targets {
                return Ok(None);
            }
        }
        let base = out.pick(base0);
        Ok(Some(MorphBasis {
            base,
            targets: out.targets,
            names: out.names,
            maps,
            vertices,
            elements,
        }))
    }

    /// The weights at every time of `times`, `times.len() × targets.len()` row by row.
    pub fn weights(&self, motion: &Motion, times: &[f64]) -> Result<Vec<f64>> {
        let k = self.targets.len();
        let mut weights = vec![0.0; times.len() * k];
        for (row, &t) in weights.chunks_exact_mut(k.max(1)).zip(times) {
            // x(t) = Σ h (x_b + Φ ω) − base over the models with weight (blending: two).
            for (p, h, w) in motion.weighted_coordinates(t)? {
                let mi = motion.pieces()[p].model_index();
                let Some(map) = self.maps.iter().find(|m| m.model == mi) else { continue };
                let slot = &mut row[map.start..map.start + map.dim];
                match &map.t {
                    None => slot.iter_mut().zip(&w).for_each(|(r, x)| *r += h * x),
                    Some(t) => {
                        for (i, r) in slot.iter_mut().enumerate() {
                            let c: f64 = t[i * w.len()..(i + 1) * w.len()]
                                .iter()
                                .zip(&w)
                                .map(|(a, b)| a * b)
                                .sum();
                            *r += h * (c + map.b[i]);
                        }
                    }
                }
                for &o in &map.offsets {
                    row[o] += h;
                }
            }
        }
        Ok(weights)
    }
}

/// The models a motion's pieces use, in index order.
fn used_models(motion: &Motion) -> Vec<usize> {
    let mut used: Vec<usize> = motion.pieces().iter().map(|p| p.model_index()).collect();
    used.sort_unstable();
    used.dedup();
    used
}

/// The drawn vertices' positions at every time, `times.len() × vertices × 3` (the drawn
/// vertices of [`drawn`]; a rod's or lamp's points by forward kinematics).
pub fn drawn_frames(body: &Body, motion: &Motion, times: &[f64]) -> Result<Vec<Vec3>> {
    let (kept, _) = drawn(body);
    Ok(frame_points(body, motion, times)?
        .iter()
        .flat_map(|p| kept.iter().map(|&v| p[v]).collect::<Vec<_>>())
        .collect())
}

/// The glTF binary of `motion` sampled at `times` (what [`write()`] writes for `Output::Glb`):
/// the bytes, the number of morph targets and whether the frames were baked.
pub fn glb_bytes(
    body: &Body,
    motion: &Motion,
    times: &[f64],
    bake: bool,
) -> Result<(Vec<u8>, usize, bool)> {
    if times.is_empty() {
        return Err(Error::InvalidParameter {
            name: "times".into(),
            value: 0.0,
            reason: "no sample time",
        });
    }
    let used = used_models(motion);
    let reduced = used.iter().all(|&i| {
        motion
            .pieces()
            .iter()
            .find(|p| p.model_index() == i)
            .map(|p| p.model().space())
            .is_some_and(|s| matches!(s, SpaceInfo::Reduced { .. }))
    });
    let basis =
        if reduced && !bake { MorphBasis::new(body, motion, MAX_MODE_TARGETS)? } else { None };
    let (elements, base, targets, names, weights, baked) = match basis {
        Some(b) => {
            let weights = b.weights(motion, times)?;
            (b.elements, b.base, b.targets, b.names, weights, false)
        }
        None => {
            let (kept, elements) = drawn(body);
            // One target per frame and a frames × frames weight matrix: bounded.
            if times.len() > MAX_BAKED_FRAMES
                || times.len().saturating_mul(kept.len()) > MAX_BAKED_POINTS
            {
                return Err(Error::InvalidParameter {
                    name: "glTF frames".into(),
                    value: times.len() as f64,
                    reason: "too many to bake (at most 4096 frames and 2^25 frame points): \
                             lower the frame rate or use PC2",
                });
            }
            let points = frame_points(body, motion, times)?;
            let pick = |p: &[Vec3]| -> Vec<Vec3> { kept.iter().map(|&v| p[v]).collect() };
            let base0 = pick(&points[0]);
            let targets: Vec<Vec<Vec3>> = points
                .iter()
                .map(|p| pick(p).iter().zip(&base0).map(|(a, b)| a - b).collect())
                .collect();
            let names = (0..targets.len()).map(|k| format!("frame{k}")).collect();
            let m = targets.len();
            let mut weights = vec![0.0; times.len() * m];
            for k in 0..times.len() {
                weights[k * m + k] = 1.0;
            }
            (elements, base0, targets, names, weights, true)
        }
    };
    let primitive = match &elements {
        Elements::Triangles(t) => MorphPrimitive::Triangles(t),
        Elements::Segments(s) => MorphPrimitive::Lines(s),
    };
    let count = targets.len();
    // glTF key times start at ≥ 0 (glTF 2.0 §3.11): a scene starting earlier is shifted.
    let shift = times[0].min(0.0);
    let key_times: Vec<f64> = times.iter().map(|t| t - shift).collect();
    let bytes = mesh_core::io::gltf_morph::morph_animation_glb(&MorphAnimation {
        positions: &base,
        primitive,
        targets: &targets,
        target_names: &names,
        times: &key_times,
        weights: &weights,
        interpolation: MorphInterpolation::Linear,
        name: "modal animate",
    })?;
    Ok((bytes, count, baked))
}

/// A contact sheet of `motion` (crate `render`): `panels` shaded snapshots at evenly spaced
/// times from the first to the last keyframe (a row; a rod or lamp seen from the front), the
/// panels at a keyframe time framed, and a timeline under each with every keyframe of
/// `keyframe_times` as a diamond. PNG bytes.
pub fn contact_sheet(
    body: &Body,
    motion: &Motion,
    keyframe_times: &[f64],
    panels: usize,
    panel_size: u32,
) -> Result<Vec<u8>> {
    if panels == 0 {
        return Err(Error::InvalidParameter {
            name: "preview panels".into(),
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    let (start, end) = (motion.start(), motion.end());
    let times: Vec<f64> = (0..panels)
        .map(|k| {
            if panels == 1 {
                start
            } else {
                (start + (end - start) * k as f64 / (panels - 1) as f64).min(end)
            }
        })
        .collect();
    let points: Vec<Vec<[f64; 3]>> = frame_points(body, motion, &times)?
        .iter()
        .map(|f| f.iter().map(|p| [p.x, p.y, p.z]).collect())
        .collect();
    // A panel is a keyframe's when its time is one to 10⁻⁹ of the time span (evenly spaced
    // times hit the first and last keyframe exactly, interior ones only when they fall there).
    let tol = 1e-9 * (end - start).abs().max(1e-300);
    let snapshots: Vec<render::Snapshot<'_>> = points
        .iter()
        .zip(&times)
        .map(|(p, &t)| {
            render::Snapshot::new(p, t, keyframe_times.iter().any(|k| (k - t).abs() <= tol))
        })
        .collect();
    let elements = body.elements();
    let geometry = match &elements {
        Elements::Triangles(t) => render::Geometry::Triangles(t),
        Elements::Segments(s) => render::Geometry::Segments(s),
    };
    let view = if body.is_linear() { render::View::default() } else { render::View::front() };
    let opts = render::SheetOptions::default()
        .with_panel_size(panel_size)
        .with_view(view)
        .with_keyframe_times(keyframe_times.to_vec())
        .with_time_range(start, end);
    render::contact_sheet(geometry, &snapshots, &opts).map_err(|e| Error::Preview(e.to_string()))
}
