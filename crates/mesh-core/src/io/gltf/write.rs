//! Writing glTF (`.gltf` with an embedded base64 buffer, or `.glb`). The JSON is built with
//! `serde_json`: the document is small and fixed, and the layout is easier to check against the
//! specification this way than through `gltf::json`'s builder types.

use super::base64;
use crate::attributes::VertexAttributes;
use crate::error::{Error, Result};
use crate::trimesh::TriMesh;
use serde_json::{Value, json};

const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// The glTF attribute name of a scalar field: `_` + the name upper-cased, with every character
/// that is not an ASCII letter or digit replaced by `_` (`"mode 1"` → `"_MODE_1"`).
pub fn attribute_name(field: &str) -> String {
    let mut s = String::with_capacity(field.len() + 1);
    s.push('_');
    s.extend(
        field.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_uppercase() } else { '_' }),
    );
    s
}

struct Layout {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Layout {
    /// Append `data` as a new buffer view (4-byte aligned) and an accessor over it.
    fn push(&mut self, data: &[u8], target: u32, mut accessor: Value) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(json!({
            "buffer": 0, "byteOffset": self.bin.len(), "byteLength": data.len(), "target": target
        }));
        self.bin.extend_from_slice(data);
        accessor["bufferView"] = json!(self.views.len() - 1);
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }
}

fn f32_bytes(values: impl Iterator<Item = f32>) -> Vec<u8> {
    values.flat_map(f32::to_le_bytes).collect()
}

/// Serialise a triangle mesh as glTF: a `.glb` container when `binary`, else `.gltf` JSON with the
/// buffer embedded as a base64 `data:` URI (see the [module documentation](super)).
///
/// Errors: positions outside the `f32` range, more than 2³² vertices, or two scalar fields with
/// the same attribute name ([`attribute_name`]) are [`Error::InvalidParameter`] errors.
pub fn to_bytes(mesh: &TriMesh, attributes: &VertexAttributes, binary: bool) -> Result<Vec<u8>> {
    attributes.check_len(mesh.n_vertices())?;
    let invalid = |reason: String| Error::InvalidParameter { name: "mesh", reason };
    let n = mesh.n_vertices();
    if u32::try_from(n).is_err() {
        return Err(invalid(
            "glTF indices are 32-bit: the mesh has more than 2^32 vertices".into(),
        ));
    }
    let mut layout = Layout { bin: Vec::new(), views: Vec::new(), accessors: Vec::new() };
    let mut attrs = serde_json::Map::new();

    let pos: Vec<[f32; 3]> =
        mesh.positions().iter().map(|p| [p.x as f32, p.y as f32, p.z as f32]).collect();
    if let Some(v) = pos.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
        return Err(invalid(format!("vertex {v} lies outside the f32 range glTF can store")));
    }
    let mut min = pos[0];
    let mut max = pos[0];
    for p in &pos {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    let bytes = f32_bytes(pos.iter().flatten().copied());
    let acc = json!({"componentType": FLOAT, "count": n, "type": "VEC3", "min": min, "max": max});
    attrs.insert("POSITION".into(), json!(layout.push(&bytes, ARRAY_BUFFER, acc)));

    if let Some(normals) = &attributes.normals {
        let bytes = f32_bytes(normals.iter().flat_map(|v| [v.x as f32, v.y as f32, v.z as f32]));
        let acc = json!({"componentType": FLOAT, "count": n, "type": "VEC3"});
        attrs.insert("NORMAL".into(), json!(layout.push(&bytes, ARRAY_BUFFER, acc)));
    }
    if let Some(colors) = &attributes.colors {
        let bytes: Vec<u8> = colors.iter().flatten().copied().collect();
        let acc =
            json!({"componentType": UNSIGNED_BYTE, "normalized": true, "count": n, "type": "VEC4"});
        attrs.insert("COLOR_0".into(), json!(layout.push(&bytes, ARRAY_BUFFER, acc)));
    }
    let mut names = Vec::new();
    for s in &attributes.scalars {
        let key = attribute_name(&s.name);
        if attrs.contains_key(&key) {
            return Err(Error::InvalidParameter {
                name: "attributes",
                reason: format!(
                    "two scalar fields map to the glTF attribute {key} (names are upper-cased)"
                ),
            });
        }
        let bytes = f32_bytes(s.values.iter().map(|&v| v as f32));
        let acc = json!({"componentType": FLOAT, "count": n, "type": "SCALAR"});
        attrs.insert(key.clone(), json!(layout.push(&bytes, ARRAY_BUFFER, acc)));
        names.push(json!({"attribute": key, "name": s.name}));
    }
    // Checked above: every index fits in u32.
    let idx: Vec<u8> =
        mesh.triangles().iter().flatten().flat_map(|&i| (i as u32).to_le_bytes()).collect();
    let acc =
        json!({"componentType": UNSIGNED_INT, "count": 3 * mesh.n_triangles(), "type": "SCALAR"});
    let indices = layout.push(&idx, ELEMENT_ARRAY_BUFFER, acc);

    let mut gltf_mesh =
        json!({"primitives": [{"attributes": attrs, "indices": indices, "mode": 4}]});
    if !names.is_empty() {
        gltf_mesh["extras"] = json!({ "scalar_fields": names });
    }
    let mut buffer = json!({"byteLength": layout.bin.len()});
    if !binary {
        buffer["uri"] =
            json!(format!("data:application/octet-stream;base64,{}", base64::encode(&layout.bin)));
    }
    let root = json!({
        "asset": {"version": "2.0", "generator": "mesh-core"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [gltf_mesh],
        "buffers": [buffer],
        "bufferViews": layout.views,
        "accessors": layout.accessors,
    });
    let mut text = serde_json::to_vec(&root)
        .map_err(|e| invalid(format!("JSON serialisation failed: {e}")))?;
    if !binary {
        text.push(b'\n');
        return Ok(text);
    }
    glb(text, layout.bin)
}

/// The GLB container: 12-byte header, JSON chunk padded with spaces, BIN chunk padded with zeros.
fn glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Result<Vec<u8>> {
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    if u32::try_from(total).is_err() {
        return Err(Error::InvalidParameter {
            name: "mesh",
            reason: "the mesh is too large for a GLB file (4 GiB)".into(),
        });
    }
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}
