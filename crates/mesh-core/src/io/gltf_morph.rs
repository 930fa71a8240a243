//! glTF binary (`.glb`) export of a triangle mesh with **morph targets** (one displacement field
//! per target) and an animation of the morph weights that swings through the targets one after
//! another: target `j` runs the weights `0 → 1 → 0 → −1 → 0` over `[jT, (j+1)T]`, all other
//! weights 0 (linear interpolation). Any glTF viewer plays it. Used for vibration modes.

use crate::error::{Error, Result};
use crate::trimesh::{TriMesh, Vec3};
use serde_json::{Value, json};

const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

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

/// Serialise `mesh` with one morph target per entry of `displacements` (per-vertex offsets) and
/// the swing animation, `period` seconds per target, as GLB bytes.
pub fn morph_glb(mesh: &TriMesh, displacements: &[Vec<Vec3>], period: f64) -> Result<Vec<u8>> {
    let n = mesh.n_vertices();
    if u32::try_from(n).is_err() {
        return Err(Error::InvalidParameter {
            name: "mesh",
            reason: "more than 2^32 vertices".into(),
        });
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(Error::InvalidParameter { name: "period", reason: format!("{period}") });
    }
    let mut bin: Vec<u8> = Vec::new();
    let mut views: Vec<Value> = Vec::new();
    let mut accessors: Vec<Value> = Vec::new();
    let mut push = |bytes: Vec<u8>, target: Option<u32>, mut acc: Value| -> usize {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let mut view = json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        views.push(view);
        bin.extend_from_slice(&bytes);
        acc["bufferView"] = json!(views.len() - 1);
        accessors.push(acc);
        accessors.len() - 1
    };
    let vec3 =
        |v: &[[f32; 3]]| v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let pos = to_f32(mesh.positions(), "positions")?;
    let (lo, hi) = min_max(&pos);
    let p_acc = push(
        vec3(&pos),
        Some(34962),
        json!({
        "componentType": FLOAT, "count": n, "type": "VEC3", "min": lo, "max": hi }),
    );
    let idx: Vec<u8> =
        mesh.triangles().iter().flatten().flat_map(|&i| (i as u32).to_le_bytes()).collect();
    let i_acc = push(
        idx,
        Some(34963),
        json!({
        "componentType": UNSIGNED_INT, "count": 3 * mesh.n_triangles(), "type": "SCALAR" }),
    );
    let mut targets = Vec::new();
    for (j, d) in displacements.iter().enumerate() {
        if d.len() != n {
            return Err(Error::LengthMismatch { what: "morph target", expected: n, got: d.len() });
        }
        let d = to_f32(d, &format!("target {j}"))?;
        let (lo, hi) = min_max(&d);
        let a = push(
            vec3(&d),
            Some(34962),
            json!({
            "componentType": FLOAT, "count": n, "type": "VEC3", "min": lo, "max": hi }),
        );
        targets.push(json!({ "POSITION": a }));
    }
    let m = displacements.len();
    let mut primitive = json!({ "attributes": { "POSITION": p_acc }, "indices": i_acc, "mode": 4 });
    let mut doc = json!({
        "asset": { "version": "2.0", "generator": "modal (mesh-core gltf_morph)" },
        "scene": 0, "scenes": [{ "nodes": [0] }], "nodes": [{ "mesh": 0 }],
        "buffers": [{ "byteLength": 0 }],
    });
    if m > 0 {
        primitive["targets"] = json!(targets);
        let swing = [0.0f32, 1.0, 0.0, -1.0];
        let mut times = Vec::with_capacity(4 * m + 1);
        let mut weights = Vec::with_capacity((4 * m + 1) * m);
        for j in 0..m {
            for (s, &w) in swing.iter().enumerate() {
                times.push(((j as f64 + s as f64 / 4.0) * period) as f32);
                weights.extend((0..m).map(|t| if t == j { w } else { 0.0 }));
            }
        }
        times.push((m as f64 * period) as f32);
        weights.extend(std::iter::repeat_n(0.0f32, m));
        let t_acc = push(
            times.iter().flat_map(|t| t.to_le_bytes()).collect(),
            None,
            json!({
            "componentType": FLOAT, "count": times.len(), "type": "SCALAR",
            "min": [times[0]], "max": [times[times.len() - 1]] }),
        );
        let w_acc = push(
            weights.iter().flat_map(|t| t.to_le_bytes()).collect(),
            None,
            json!({
            "componentType": FLOAT, "count": weights.len(), "type": "SCALAR" }),
        );
        doc["animations"] = json!([{
            "name": "modes",
            "samplers": [{ "input": t_acc, "output": w_acc, "interpolation": "LINEAR" }],
            "channels": [{ "sampler": 0, "target": { "node": 0, "path": "weights" } }],
        }]);
    }
    let mut mesh_json = json!({ "primitives": [primitive] });
    if m > 0 {
        mesh_json["weights"] = json!(vec![0.0; m]);
    }
    doc["meshes"] = json!([mesh_json]);
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    doc["bufferViews"] = json!(views);
    doc["accessors"] = json!(accessors);
    let mut js = serde_json::to_vec(&doc)
        .map_err(|e| Error::InvalidParameter { name: "gltf", reason: e.to_string() })?;
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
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
}
