//! glTF binary (`.glb`) export of a mesh with **morph targets** (one displacement field per
//! target) and an animation of the morph weights (glTF 2.0 §3.7.2.1 morph targets, §3.11
//! animations: a channel whose target path is `weights`; the sampler's input is the key times in
//! seconds, its output is `keys × targets` weights). Any glTF viewer plays it, and Blender
//! imports each target as a shape key with an animated value.
//!
//! * [`morph_animation_glb`]: the general writer — base positions, triangles or line segments,
//!   targets, key times and weights (the spacetime export: `x(t) = x_b + Σ_j w_j(t) d_j`).
//! * [`morph_glb`]: the vibration-mode swing of `modal vib`: target `j` runs the weights
//!   `0 → 1 → 0 → −1 → 0` over `[jT, (j+1)T]`, all other weights 0 (linear interpolation).
//!
//! Positions, targets, times and weights are stored as f32 (the only float type glTF has); a
//! value that is not finite in f32, or key times that do not increase strictly after rounding to
//! f32, are errors.

use crate::error::{Error, Result};
use crate::trimesh::{TriMesh, Vec3};
use serde_json::{Value, json};

const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// The elements of the one primitive of a [`MorphAnimation`].
#[derive(Debug, Clone, Copy)]
pub enum MorphPrimitive<'a> {
    /// Triangles (glTF mode 4).
    Triangles(&'a [[usize; 3]]),
    /// Line segments (glTF mode 1): skeletons of rods and linkages.
    Lines(&'a [[usize; 2]]),
}

/// How the weights are interpolated between key times (glTF sampler `interpolation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MorphInterpolation {
    /// Linear between keys.
    Linear,
    /// Held constant from one key to the next.
    Step,
}

/// A mesh with morph targets and one animation of their weights: at key `k` the shape is
/// `positions + Σ_j weights[k·m + j] · targets[j]` (`m` targets).
#[derive(Debug, Clone, Copy)]
pub struct MorphAnimation<'a> {
    /// Base positions (the glTF `POSITION` attribute).
    pub positions: &'a [Vec3],
    /// The elements.
    pub primitive: MorphPrimitive<'a>,
    /// Displacement fields, each with one vector per position.
    pub targets: &'a [Vec<Vec3>],
    /// Names of the targets (glTF `mesh.extras.targetNames`, which Blender uses for the shape
    /// keys); empty for none, otherwise one per target.
    pub target_names: &'a [String],
    /// Key times in seconds, strictly increasing (may be empty when there are no targets).
    pub times: &'a [f64],
    /// `times.len() × targets.len()` weights, key-major.
    pub weights: &'a [f64],
    /// Interpolation of the weights.
    pub interpolation: MorphInterpolation,
    /// Name of the animation and the node.
    pub name: &'a str,
}

fn min_max(v: &[[f32; 3]]) -> (Vec<f32>, Vec<f32>) {
    let mut lo = vec![f32::INFINITY; 3];
    let mut hi = vec![f32::NEG_INFINITY; 3];
    for p in v {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn to_f32(points: &[Vec3], what: &str) -> Result<Vec<[f32; 3]>> {
    let out: Vec<[f32; 3]> = points.iter().map(|p| [p.x as f32, p.y as f32, p.z as f32]).collect();
    if let Some(v) = out.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
        return Err(Error::InvalidParameter {
            name: "morph targets",
            reason: format!("{what}: vertex {v} is not finite in f32"),
        });
    }
    Ok(out)
}

fn scalars_f32(xs: &[f64], what: &'static str) -> Result<Vec<f32>> {
    let out: Vec<f32> = xs.iter().map(|&x| x as f32).collect();
    if let Some(i) = out.iter().position(|x| !x.is_finite()) {
        return Err(Error::InvalidParameter {
            name: what,
            reason: format!("value {i} ({}) is not finite in f32", xs[i]),
        });
    }
    Ok(out)
}

/// The binary chunk and the buffer views and accessors that point into it.
#[derive(Default)]
struct Chunks {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Chunks {
    /// Append `bytes` (4-byte aligned) as a new buffer view with `accessor`; its index.
    fn push(&mut self, bytes: Vec<u8>, target: Option<u32>, mut accessor: Value) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut view =
            json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.views.push(view);
        self.bin.extend_from_slice(&bytes);
        accessor["bufferView"] = json!(self.views.len() - 1);
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// A `VEC3` float accessor with its bounds (required for `POSITION`, glTF §3.7.2.1).
    fn vec3(&mut self, v: &[[f32; 3]]) -> usize {
        let (lo, hi) = min_max(v);
        let bytes = v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        self.push(
            bytes,
            Some(ARRAY_BUFFER),
            json!({ "componentType": FLOAT, "count": v.len(), "type": "VEC3",
                    "min": lo, "max": hi }),
        )
    }

    /// A `SCALAR` float accessor, with bounds when `bounds` (animation inputs need them).
    fn scalars(&mut self, v: &[f32], bounds: bool) -> usize {
        let bytes = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let mut acc = json!({ "componentType": FLOAT, "count": v.len(), "type": "SCALAR" });
        if bounds && !v.is_empty() {
            let lo = v.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            acc["min"] = json!([lo]);
            acc["max"] = json!([hi]);
        }
        self.push(bytes, None, acc)
    }

    /// The GLB container (glTF §4.4): header, JSON chunk (space padded), BIN chunk.
    fn into_glb(mut self, mut doc: Value) -> Result<Vec<u8>> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        doc["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        doc["bufferViews"] = json!(self.views);
        doc["accessors"] = json!(self.accessors);
        let mut js = serde_json::to_vec(&doc)
            .map_err(|e| Error::InvalidParameter { name: "gltf", reason: e.to_string() })?;
        while !js.len().is_multiple_of(4) {
            js.push(b' ');
        }
        let total = 12 + 8 + js.len() + 8 + self.bin.len();
        let total32 = u32::try_from(total).map_err(|_| Error::InvalidParameter {
            name: "gltf",
            reason: format!("the file would have {total} bytes; GLB holds at most 2^32 − 1"),
        })?;
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&total32.to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&js);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        Ok(out)
    }
}

/// Serialise a [`MorphAnimation`] as GLB bytes (one scene, one node, one mesh with one
/// primitive, and, when there are targets and keys, one animation with one `weights` channel).
///
/// Errors name what is wrong: an element index out of range, a target or weight array of the
/// wrong length, a value not finite in f32, key times not strictly increasing in f32.
pub fn morph_animation_glb(a: &MorphAnimation<'_>) -> Result<Vec<u8>> {
    let n = a.positions.len();
    if u32::try_from(n).is_err() {
        return Err(Error::InvalidParameter {
            name: "mesh",
            reason: "more than 2^32 vertices".into(),
        });
    }
    let m = a.targets.len();
    if !a.target_names.is_empty() && a.target_names.len() != m {
        return Err(Error::LengthMismatch {
            what: "morph target names",
            expected: m,
            got: a.target_names.len(),
        });
    }
    if a.weights.len() != a.times.len() * m {
        return Err(Error::LengthMismatch {
            what: "morph weights (keys × targets)",
            expected: a.times.len() * m,
            got: a.weights.len(),
        });
    }
    let mut c = Chunks::default();
    let p_acc = c.vec3(&to_f32(a.positions, "positions")?);
    let (indices, per, mode): (Vec<usize>, usize, u32) = match a.primitive {
        MorphPrimitive::Triangles(t) => (t.iter().flatten().copied().collect(), 3, 4),
        MorphPrimitive::Lines(l) => (l.iter().flatten().copied().collect(), 2, 1),
    };
    if let Some(i) = indices.iter().position(|&v| v >= n) {
        return Err(Error::InvalidParameter {
            name: "elements",
            reason: format!("element {} names vertex {} of {n}", i / per, indices[i]),
        });
    }
    let idx = indices.iter().flat_map(|&i| (i as u32).to_le_bytes()).collect();
    let i_acc = c.push(
        idx,
        Some(ELEMENT_ARRAY_BUFFER),
        json!({ "componentType": UNSIGNED_INT, "count": indices.len(), "type": "SCALAR" }),
    );
    let mut targets = Vec::with_capacity(m);
    for (j, d) in a.targets.iter().enumerate() {
        if d.len() != n {
            return Err(Error::LengthMismatch { what: "morph target", expected: n, got: d.len() });
        }
        let acc = c.vec3(&to_f32(d, &format!("target {j}"))?);
        targets.push(json!({ "POSITION": acc }));
    }
    let mut primitive =
        json!({ "attributes": { "POSITION": p_acc }, "indices": i_acc, "mode": mode });
    let mut mesh = json!({ "primitives": [] });
    if m > 0 {
        primitive["targets"] = json!(targets);
        mesh["weights"] = json!(vec![0.0; m]);
        if !a.target_names.is_empty() {
            mesh["extras"] = json!({ "targetNames": a.target_names });
        }
    }
    mesh["primitives"] = json!([primitive]);
    let mut doc = json!({
        "asset": { "version": "2.0", "generator": "modal (mesh-core gltf_morph)" },
        "scene": 0, "scenes": [{ "nodes": [0] }], "nodes": [{ "mesh": 0, "name": a.name }],
        "meshes": [mesh],
    });
    if m > 0 && !a.times.is_empty() {
        let times = scalars_f32(a.times, "morph key times")?;
        if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(Error::InvalidParameter {
                name: "morph key times",
                reason: format!(
                    "key {} ({}) is not after key {k} ({}) in f32",
                    k + 1,
                    a.times[k + 1],
                    a.times[k]
                ),
            });
        }
        let weights = scalars_f32(a.weights, "morph weights")?;
        let t_acc = c.scalars(&times, true);
        let w_acc = c.scalars(&weights, false);
        let interpolation = match a.interpolation {
            MorphInterpolation::Linear => "LINEAR",
            MorphInterpolation::Step => "STEP",
        };
        doc["animations"] = json!([{
            "name": a.name,
            "samplers": [{ "input": t_acc, "output": w_acc, "interpolation": interpolation }],
            "channels": [{ "sampler": 0, "target": { "node": 0, "path": "weights" } }],
        }]);
    }
    c.into_glb(doc)
}

/// Serialise `mesh` with one morph target per entry of `displacements` (per-vertex offsets) and
/// the swing animation, `period` seconds per target, as GLB bytes.
pub fn morph_glb(mesh: &TriMesh, displacements: &[Vec<Vec3>], period: f64) -> Result<Vec<u8>> {
    if !(period.is_finite() && period > 0.0) {
        return Err(Error::InvalidParameter { name: "period", reason: format!("{period}") });
    }
    let m = displacements.len();
    let swing = [0.0, 1.0, 0.0, -1.0];
    let mut times = Vec::with_capacity(4 * m + 1);
    let mut weights = Vec::with_capacity((4 * m + 1) * m);
    for j in 0..m {
        for (s, &w) in swing.iter().enumerate() {
            times.push((j as f64 + s as f64 / 4.0) * period);
            weights.extend((0..m).map(|t| if t == j { w } else { 0.0 }));
        }
    }
    if m > 0 {
        times.push(m as f64 * period);
        weights.extend(std::iter::repeat_n(0.0, m));
    }
    morph_animation_glb(&MorphAnimation {
        positions: mesh.positions(),
        primitive: MorphPrimitive::Triangles(mesh.triangles()),
        targets: displacements,
        target_names: &[],
        times: &times,
        weights: &weights,
        interpolation: MorphInterpolation::Linear,
        name: "modes",
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morph_targets_and_animation_read_back() {
        let p = vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
        let mesh = TriMesh::new(p, vec![[0, 1, 2]]).unwrap();
        let d: Vec<Vec<Vec3>> =
            (0..3).map(|j| vec![Vec3::new(0.0, 0.0, j as f64 + 1.0); 3]).collect();
        let bytes = morph_glb(&mesh, &d, 2.0).unwrap();
        let g = ::gltf::Gltf::from_slice(&bytes).unwrap();
        let blob = g.blob.as_deref().unwrap();
        let prim = g.document.meshes().next().unwrap().primitives().next().unwrap();
        let r = prim.reader(|_| Some(blob));
        let targets: Vec<Vec<[f32; 3]>> =
            r.read_morph_targets().map(|(p, _, _)| p.unwrap().collect()).collect();
        assert_eq!(targets.len(), 3);
        assert_eq!(targets[2][1], [0.0, 0.0, 3.0]);
        let anim = g.document.animations().next().unwrap();
        let ch = anim.channels().next().unwrap();
        let times: Vec<f32> = match ch.reader(|_| Some(blob)).read_inputs() {
            Some(t) => t.collect(),
            None => panic!("no inputs"),
        };
        assert_eq!(times.len(), 13);
        assert_eq!(times[12], 6.0);
    }

    #[test]
    fn line_skeleton_with_baked_keys_reads_back() {
        let p = vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0)];
        let lines = [[0, 1], [1, 2]];
        let targets: Vec<Vec<Vec3>> =
            (0..2).map(|k| vec![Vec3::new(0.0, k as f64 + 1.0, 0.0); 3]).collect();
        let names = vec!["frame 0".to_string(), "frame 1".to_string()];
        let (times, weights) = ([0.0, 0.5], [1.0, 0.0, 0.0, 1.0]);
        let a = MorphAnimation {
            positions: &p,
            primitive: MorphPrimitive::Lines(&lines),
            targets: &targets,
            target_names: &names,
            times: &times,
            weights: &weights,
            interpolation: MorphInterpolation::Step,
            name: "baked",
        };
        let bytes = morph_animation_glb(&a).unwrap();
        let g = ::gltf::Gltf::from_slice(&bytes).unwrap();
        let blob = g.blob.as_deref().unwrap();
        let prim = g.document.meshes().next().unwrap().primitives().next().unwrap();
        assert_eq!(prim.mode(), ::gltf::mesh::Mode::Lines);
        let idx: Vec<u32> =
            prim.reader(|_| Some(blob)).read_indices().unwrap().into_u32().collect();
        assert_eq!(idx, [0, 1, 1, 2]);
        let anim = g.document.animations().next().unwrap();
        let s = anim.samplers().next().unwrap();
        assert_eq!(s.interpolation(), ::gltf::animation::Interpolation::Step);
        let ch = anim.channels().next().unwrap();
        let out = match ch.reader(|_| Some(blob)).read_outputs() {
            Some(::gltf::animation::util::ReadOutputs::MorphTargetWeights(w)) => {
                w.into_f32().collect::<Vec<f32>>()
            }
            _ => panic!("no weights"),
        };
        assert_eq!(out, [1.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn bad_morph_animations_are_errors() {
        let p = vec![Vec3::zeros(); 2];
        let lines = [[0, 1]];
        let targets = vec![vec![Vec3::zeros(); 2]];
        let ok = MorphAnimation {
            positions: &p,
            primitive: MorphPrimitive::Lines(&lines),
            targets: &targets,
            target_names: &[],
            times: &[0.0, 1.0],
            weights: &[0.0, 1.0],
            interpolation: MorphInterpolation::Linear,
            name: "x",
        };
        assert!(morph_animation_glb(&ok).is_ok());
        let bad_index = [[0, 2]];
        let e = morph_animation_glb(&MorphAnimation {
            primitive: MorphPrimitive::Lines(&bad_index),
            ..ok
        });
        assert!(e.unwrap_err().to_string().contains("element 0 names vertex 2"));
        assert!(morph_animation_glb(&MorphAnimation { weights: &[0.0], ..ok }).is_err());
        // 1 + 1e-9 rounds to 1 in f32: the keys would not increase.
        let same = morph_animation_glb(&MorphAnimation { times: &[1.0, 1.0 + 1e-9], ..ok });
        assert!(same.unwrap_err().to_string().contains("not after"));
        let huge = morph_animation_glb(&MorphAnimation { weights: &[0.0, 1e300], ..ok });
        assert!(huge.unwrap_err().to_string().contains("not finite in f32"));
    }
}
