//! glTF 2.0: `.gltf` (JSON, buffers as base64 `data:` URIs or relative files) and `.glb`.
//!
//! Buffers are read from the GLB binary chunk, base64 `data:` URIs, or files given by relative
//! paths inside the `.gltf` file's directory (no `..`, no absolute paths, no remote URLs).
//!
//! Reading merges every triangle primitive (modes `TRIANGLES`, `TRIANGLE_STRIP`,
//! `TRIANGLE_FAN`; point and line primitives are skipped) of every mesh reachable from the scene
//! (the default scene, else the first; without scenes, every root node; without nodes, every
//! mesh), with node transforms (matrix or translation/rotation/scale) composed down the hierarchy
//! in `f64`. Primitives do not share vertices; indices are optional. Normals are transformed by
//! the inverse transpose and renormalised; a transform with negative determinant flips the
//! winding back to counter-clockwise. `NORMAL`, `COLOR_0` (float, or normalised `u8`/`u16`, RGB or
//! RGBA) and custom scalar attributes `_NAME` are kept when every primitive has them; `_NAME`
//! becomes the scalar field `NAME`, or the original name (and order) recorded by this writer in
//! the mesh's `extras`. Sparse, zero-filled (no `bufferView`) and matrix accessors are refused;
//! every offset and length is checked against the buffers actually present. Skins and morph
//! targets are ignored (the bind pose is read). The `gltf` crate's validation refuses files that
//! require any extension (Draco, meshopt, `KHR_mesh_quantization`, …) and attributes with
//! semantics the specification does not define (custom ones need the `_` prefix).
//!
//! Writing: one mesh, one node, one primitive; `POSITION` (`f32`, with the `min`/`max` the
//! specification requires), `NORMAL` (`f32`), `COLOR_0` (normalised `u8` RGBA), each scalar field
//! as `_NAME` (`f32` SCALAR; the name upper-cased with non-alphanumerics replaced by `_`; the
//! original names and order are kept in `meshes[0].extras.scalar_fields`), `u32` indices. glTF
//! stores `f32`, so a round trip is exact only to `f32` precision.

mod accessor;
mod base64;
mod buffers;
mod write;

pub use write::{attribute_name, to_bytes};

use super::{MeshFile, RawElements, RawMeshFile};
use crate::attributes::{ScalarField, VertexAttributes};
use crate::error::{Error, Location, Result};
use crate::trimesh::Vec3;
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::scene::Transform;
use ::gltf::{Document, Node};
use buffers::Buffers;
use nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// Reading refuses scenes that instantiate more than this many vertices per byte of input (file
/// plus buffers): a small file must not make the reader allocate without bound by instancing one
/// mesh from many nodes.
const MAX_VERTICES_PER_INPUT_BYTE: usize = 64;

/// Parse a `.gltf` or `.glb` file (recognised by the `glTF` magic, whatever the extension) and
/// validate the mesh. `path` names the file in errors, and external buffers are looked up next
/// to it.
pub fn parse(bytes: &[u8], path: &Path) -> Result<MeshFile> {
    parse_raw(bytes, path)?.validate()
}

/// Parse a `.gltf` or `.glb` file without validating the mesh (see [`RawMeshFile`]): every
/// primitive's indices are checked against its vertex count, but degenerate triangles and
/// non-finite positions (a NaN in a buffer, or a transform that produces one) are left for
/// [`RawMeshFile::validate`] or [`RawMeshFile::repair`]. `path` becomes [`RawMeshFile::path`].
pub fn parse_raw(bytes: &[u8], path: &Path) -> Result<RawMeshFile> {
    let glb = bytes.starts_with(b"glTF");
    let (json, blob) = if glb { buffers::split_glb(bytes, path)? } else { (bytes, None) };
    let mut root: ::gltf::json::Root =
        ::gltf::json::deserialize::from_slice(json).map_err(|e| {
            if glb {
                Error::parse(
                    path,
                    Location::Byte(20),
                    format!("JSON chunk, line {} column {}: {e}", e.line(), e.column()),
                )
            } else {
                Error::parse(
                    path,
                    Location::Line(e.line().max(1)),
                    format!("invalid glTF JSON: {e}"),
                )
            }
        })?;
    prepare(&mut root, path)?;
    let doc = Document::from_json(root)
        .map_err(|e| Error::parse(path, Location::File, format!("invalid glTF document: {e}")))?;
    let mut buffers = Buffers::new(&doc, blob, path, bytes.len());
    let mut parts = Vec::new();
    let mut skipped = 0;
    let mut total_vertices = 0usize;
    for (mesh, world) in instances(&doc, path)? {
        let names = scalar_names(&mesh);
        for prim in mesh.primitives() {
            let label = format!("mesh {} primitive {}", mesh.index(), prim.index());
            match read_primitive(&prim, &names, &world, &mut buffers, &label)? {
                Some(part) => {
                    total_vertices = total_vertices.saturating_add(part.positions.len());
                    if total_vertices
                        > buffers.total_bytes.saturating_mul(MAX_VERTICES_PER_INPUT_BYTE)
                    {
                        return Err(Error::parse(
                            path,
                            Location::File,
                            format!(
                                "the scene instantiates more than {total_vertices} vertices from {} bytes of data; \
                                 refusing (limit {MAX_VERTICES_PER_INPUT_BYTE} vertices per byte)",
                                buffers.total_bytes
                            ),
                        ));
                    }
                    parts.push(part);
                }
                None => skipped += 1,
            }
        }
    }
    merge(parts, skipped, path)
}

/// Prepare the JSON for `gltf`'s validator: a `POSITION` accessor index out of range makes the
/// validator itself panic (gltf-json 1.4 indexes before checking), so it is an error here; and
/// the validator insists on `min`/`max` for `POSITION` accessors, which this reader does not use,
/// so they are filled in for files that omit them.
fn prepare(root: &mut ::gltf::json::Root, path: &Path) -> Result<()> {
    use ::gltf::json::validation::Checked;
    let mut position_accessors = Vec::new();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(i) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) {
                if i.value() >= root.accessors.len() {
                    return Err(Error::parse(
                        path,
                        Location::File,
                        format!(
                            "mesh {m} primitive {p}: POSITION refers to accessor {}, which does not exist",
                            i.value()
                        ),
                    ));
                }
                position_accessors.push(i.value());
            }
        }
    }
    for i in position_accessors {
        let acc = &mut root.accessors[i];
        let zero = || Some(serde_json::json!([0.0, 0.0, 0.0]));
        if acc.min.is_none() {
            acc.min = zero();
        }
        if acc.max.is_none() {
            acc.max = zero();
        }
    }
    Ok(())
}

/// Every mesh instance of the scene with its world transform, in depth-first node order.
fn instances<'a>(doc: &'a Document, path: &Path) -> Result<Vec<(::gltf::Mesh<'a>, Matrix4<f64>)>> {
    let n_nodes = doc.nodes().count();
    if n_nodes == 0 {
        return Ok(doc.meshes().map(|m| (m, Matrix4::identity())).collect());
    }
    let roots: Vec<Node<'a>> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; n_nodes];
            for node in doc.nodes() {
                for c in node.children() {
                    is_child[c.index()] = true;
                }
            }
            doc.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    let mut visited = vec![false; n_nodes];
    let mut out = Vec::new();
    let mut stack: Vec<(Node<'a>, Matrix4<f64>)> =
        roots.into_iter().rev().map(|n| (n, Matrix4::identity())).collect();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(Error::parse(
                path,
                Location::File,
                format!(
                    "node {} is reached twice: the node hierarchy must be a set of trees",
                    node.index()
                ),
            ));
        }
        let world = parent * local_transform(&node, path)?;
        if let Some(mesh) = node.mesh() {
            out.push((mesh, world));
        }
        let children: Vec<Node<'a>> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    Ok(out)
}

fn local_transform(node: &Node<'_>, path: &Path) -> Result<Matrix4<f64>> {
    match node.transform() {
        // `matrix[column][row]`: glTF matrices are column-major.
        Transform::Matrix { matrix } => Ok(Matrix4::from_fn(|r, c| f64::from(matrix[c][r]))),
        Transform::Decomposed { translation: t, rotation: q, scale: s } => {
            let q =
                Quaternion::new(f64::from(q[3]), f64::from(q[0]), f64::from(q[1]), f64::from(q[2]));
            if !(q.norm() > 0.0 && q.norm().is_finite()) {
                return Err(Error::parse(
                    path,
                    Location::File,
                    format!("node {}: the rotation quaternion is zero or not finite", node.index()),
                ));
            }
            let r = UnitQuaternion::from_quaternion(q).to_homogeneous();
            let t = Matrix4::new_translation(&Vector3::new(
                f64::from(t[0]),
                f64::from(t[1]),
                f64::from(t[2]),
            ));
            let s = Matrix4::new_nonuniform_scaling(&Vector3::new(
                f64::from(s[0]),
                f64::from(s[1]),
                f64::from(s[2]),
            ));
            Ok(t * r * s)
        }
    }
}

/// The original names and order of the scalar fields, as this writer records them in
/// `mesh.extras.scalar_fields = [{"attribute": "_MODE_1", "name": "mode 1"}, …]`.
fn scalar_names(mesh: &::gltf::Mesh<'_>) -> HashMap<String, (usize, String)> {
    let Some(raw) = mesh.extras() else { return HashMap::new() };
    let Ok(value) = serde_json::from_str::<serde_json::Value>(raw.get()) else {
        return HashMap::new();
    };
    let Some(list) = value.get("scalar_fields").and_then(|m| m.as_array()) else {
        return HashMap::new();
    };
    list.iter()
        .enumerate()
        .filter_map(|(k, e)| {
            let attr = e.get("attribute")?.as_str()?;
            let name = e.get("name")?.as_str()?;
            Some((attr.to_string(), (k, name.to_string())))
        })
        .collect()
}

/// One primitive's geometry in world space.
struct Part {
    positions: Vec<Vec3>,
    triangles: Vec<[usize; 3]>,
    normals: Option<Vec<Vec3>>,
    colors: Option<Vec<[u8; 4]>>,
    scalars: Vec<ScalarField>,
}

fn read_primitive(
    prim: &::gltf::Primitive<'_>,
    names: &HashMap<String, (usize, String)>,
    world: &Matrix4<f64>,
    buffers: &mut Buffers<'_>,
    label: &str,
) -> Result<Option<Part>> {
    let path = buffers.path();
    let err = |reason: String| Error::parse(path, Location::File, format!("{label}: {reason}"));
    let mode = prim.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        return Ok(None);
    }
    let vec3s = |acc: &::gltf::Accessor<'_>,
                 buffers: &mut Buffers<'_>,
                 what: &str|
     -> Result<Vec<Vector3<f64>>> {
        if accessor::components(acc.dimensions()) != Some(3) {
            return Err(err(format!("{what} must be a VEC3 accessor")));
        }
        let v = accessor::read(acc, buffers, what)?;
        Ok(v.chunks_exact(3).map(|c| Vector3::new(c[0], c[1], c[2])).collect())
    };
    let pos_acc =
        prim.get(&Semantic::Positions).ok_or_else(|| err("no POSITION attribute".into()))?;
    let linear: Matrix3<f64> = world.fixed_view::<3, 3>(0, 0).into_owned();
    let translation: Vector3<f64> = world.fixed_view::<3, 1>(0, 3).into_owned();
    let positions: Vec<Vec3> = vec3s(&pos_acc, buffers, "POSITION")?
        .into_iter()
        .map(|p| linear * p + translation)
        .collect();
    let n = positions.len();

    let indices = match prim.indices() {
        Some(acc) => accessor::read_indices(&acc, buffers, n)?,
        None => (0..n).collect(),
    };
    let mut triangles = Vec::with_capacity(indices.len() / 3);
    match mode {
        Mode::Triangles => {
            if indices.len() % 3 != 0 {
                return Err(err(format!("{} indices is not a multiple of 3", indices.len())));
            }
            triangles.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        }
        Mode::TriangleStrip => {
            for (k, w) in indices.windows(3).enumerate() {
                let t = if k % 2 == 0 { [w[0], w[1], w[2]] } else { [w[1], w[0], w[2]] };
                // Repeated indices stitch strips together: those triangles are not real.
                if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                    triangles.push(t);
                }
            }
        }
        _ => {
            for w in indices.get(1..).unwrap_or(&[]).windows(2) {
                triangles.push([indices[0], w[0], w[1]]);
            }
        }
    }
    if linear.determinant() < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }

    let normals = match prim.get(&Semantic::Normals) {
        Some(acc) => {
            let inv_t = linear.try_inverse().map(|m| m.transpose()).unwrap_or(linear);
            let normals: Vec<Vec3> = vec3s(&acc, buffers, "NORMAL")?
                .into_iter()
                .map(|v| {
                    let w = inv_t * v;
                    let len = w.norm();
                    if len > 0.0 { w / len } else { w }
                })
                .collect();
            Some(normals)
        }
        None => None,
    };
    let colors = match prim.get(&Semantic::Colors(0)) {
        Some(acc) => Some(read_colors(&acc, buffers, &err)?),
        None => None,
    };
    let mut scalars = Vec::new();
    for (semantic, acc) in prim.attributes() {
        if let Semantic::Extras(name) = semantic
            && acc.dimensions() == ::gltf::accessor::Dimensions::Scalar
        {
            let key = format!("_{name}");
            let values = accessor::read(&acc, buffers, &key)?;
            let (order, name) = names.get(&key).cloned().unwrap_or((usize::MAX, name));
            scalars.push((order, ScalarField { name, values }));
        }
    }
    // The writer's order when recorded; attribute-name order otherwise (the sort is stable).
    scalars.sort_by_key(|(order, _)| *order);
    let scalars: Vec<ScalarField> = scalars.into_iter().map(|(_, s)| s).collect();
    let lens = normals
        .iter()
        .map(Vec::len)
        .chain(colors.iter().map(Vec::len))
        .chain(scalars.iter().map(|s| s.values.len()));
    for len in lens {
        if len != n {
            return Err(err(format!("an attribute has {len} elements but POSITION has {n}")));
        }
    }
    Ok(Some(Part { positions, triangles, normals, colors, scalars }))
}

fn read_colors(
    acc: &::gltf::Accessor<'_>,
    buffers: &mut Buffers<'_>,
    err: &dyn Fn(String) -> Error,
) -> Result<Vec<[u8; 4]>> {
    use ::gltf::accessor::DataType;
    let dims = match accessor::components(acc.dimensions()) {
        Some(d @ (3 | 4)) => d,
        _ => return Err(err("COLOR_0 must be a VEC3 or VEC4 accessor".into())),
    };
    let ty = acc.data_type();
    // Non-normalised integer colours (invalid glTF, but seen) are read on their full range.
    let scale = if ty == DataType::F32 || acc.normalized() { 1.0 } else { accessor::int_max(ty) };
    let v = accessor::read(acc, buffers, "COLOR_0")?;
    Ok(v.chunks_exact(dims)
        .map(|c| {
            let mut rgba = [255u8; 4];
            for (slot, &x) in rgba.iter_mut().zip(c) {
                *slot = ((x / scale).clamp(0.0, 1.0) * 255.0).round() as u8;
            }
            rgba
        })
        .collect())
}

fn merge(parts: Vec<Part>, skipped: usize, path: &Path) -> Result<RawMeshFile> {
    if parts.is_empty() {
        return Err(Error::parse(
            path,
            Location::File,
            format!(
                "the scene has no triangle primitives ({skipped} point or line primitives skipped)"
            ),
        ));
    }
    let all_normals = parts.iter().all(|p| p.normals.is_some());
    let all_colors = parts.iter().all(|p| p.colors.is_some());
    let shared: Vec<String> = parts[0]
        .scalars
        .iter()
        .map(|s| s.name.clone())
        .filter(|name| parts.iter().all(|p| p.scalars.iter().any(|s| &s.name == name)))
        .collect();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut normals = Vec::new();
    let mut colors = Vec::new();
    let mut scalars: Vec<ScalarField> =
        shared.iter().map(|name| ScalarField { name: name.clone(), values: Vec::new() }).collect();
    for part in parts {
        let offset = positions.len();
        triangles.extend(part.triangles.iter().map(|t| t.map(|v| v + offset)));
        positions.extend(part.positions);
        if let (true, Some(n)) = (all_normals, part.normals) {
            normals.extend(n);
        }
        if let (true, Some(c)) = (all_colors, part.colors) {
            colors.extend(c);
        }
        for field in &mut scalars {
            if let Some(s) = part.scalars.iter().find(|s| s.name == field.name) {
                field.values.extend(&s.values);
            }
        }
    }
    let attributes = VertexAttributes {
        normals: all_normals.then_some(normals),
        colors: all_colors.then_some(colors),
        scalars,
    };
    Ok(RawMeshFile {
        positions,
        elements: RawElements::Triangles(triangles),
        attributes,
        path: path.to_path_buf(),
    })
}
