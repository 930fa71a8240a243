//! TetGen `.node` + `.ele` files.
//!
//! `.node`: a header `n_points 3 [n_attributes [n_markers]]`, then `index x y z [attributes…]
//! [marker]` lines. `.ele`: a header `n_tets nodes_per_tet(4|10) [n_region_attributes]`, then
//! `index v1 … v4 [v5 … v10] [region]` lines (for 10-node tetrahedra the four corners are kept).
//! `#` starts a comment. Numbering is 0- or 1-based, detected from the first point's index; point
//! indices must then be consecutive. Node attributes become scalar fields named `attribute_K`, or
//! by the names listed in a `# scalar fields: a b …` comment (which this writer emits). Boundary
//! markers and region attributes are not kept.
//!
//! Writing emits 1-based files (TetGen's default numbering) with shortest round-trip decimals and
//! every scalar field as a node attribute. Normals and colours are not written.

use super::text::{Lines, capacity, decode_utf8, fmt_f64};
use super::{AnyMesh, MeshFile, RawElements, RawMeshFile};
use crate::attributes::{ScalarField, VertexAttributes};
use crate::error::{Error, Result};
use crate::tetmesh::TetMesh;
use crate::trimesh::Vec3;
use std::fmt::Write;
use std::path::{Path, PathBuf};

const NAMES_COMMENT: &str = "# scalar fields:";

/// The `.node` and `.ele` paths of the pair `path` belongs to (the extension's case is kept:
/// `A.NODE` pairs with `A.ELE`).
pub fn pair_paths(path: &Path) -> (PathBuf, PathBuf) {
    let upper = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.chars().all(|c| c.is_ascii_uppercase()));
    let (node, ele) = if upper { ("NODE", "ELE") } else { ("node", "ele") };
    (path.with_extension(node), path.with_extension(ele))
}

/// Parse a TetGen pair from the texts of its `.node` and `.ele` files (the paths are used in
/// messages) and validate the mesh. See the module documentation for what is read. A validation
/// error about a coordinate names `node_path`, any other one `ele_path`.
pub fn parse(node: &[u8], ele: &[u8], node_path: &Path, ele_path: &Path) -> Result<MeshFile> {
    let (positions, scalars, mut tets) = parse_pair(node, ele, node_path, ele_path)?;
    let reoriented_tets = crate::tetmesh::orient_positive(&positions, &mut tets);
    let mesh = TetMesh::new(positions, tets).map_err(|e| match e {
        Error::NonFiniteCoordinate { .. } => e.in_file(node_path),
        e => e.in_file(ele_path),
    })?;
    Ok(MeshFile {
        mesh: AnyMesh::Tet(mesh),
        attributes: VertexAttributes { scalars, ..Default::default() },
        reoriented_tets,
    })
}

/// Parse a TetGen pair without validating the mesh (see [`RawMeshFile`]): syntax errors,
/// non-consecutive point indices and corners out of range are parse errors; flat tetrahedra and
/// non-finite coordinates are left for [`RawMeshFile::validate`] or [`RawMeshFile::repair`].
///
/// [`RawMeshFile::path`] is `node_path`; later validation errors about the tetrahedra name the
/// `.ele` file found by changing its extension (see [`pair_paths`]), which is `ele_path` when the
/// two paths are a pair, as they are for [`super::read_raw`].
pub fn parse_raw(
    node: &[u8],
    ele: &[u8],
    node_path: &Path,
    ele_path: &Path,
) -> Result<RawMeshFile> {
    let (positions, scalars, tets) = parse_pair(node, ele, node_path, ele_path)?;
    Ok(RawMeshFile {
        positions,
        elements: RawElements::Tetrahedra(tets),
        attributes: VertexAttributes { scalars, ..Default::default() },
        path: node_path.to_path_buf(),
    })
}

type Pair = (Vec<Vec3>, Vec<ScalarField>, Vec<[usize; 4]>);

fn parse_pair(node: &[u8], ele: &[u8], node_path: &Path, ele_path: &Path) -> Result<Pair> {
    let (positions, scalars, base) = parse_node(node, node_path)?;
    let tets = parse_ele(ele, ele_path, base, positions.len())?;
    Ok((positions, scalars, tets))
}

type Nodes = (Vec<Vec3>, Vec<ScalarField>, usize);

fn parse_node(bytes: &[u8], path: &Path) -> Result<Nodes> {
    let text = decode_utf8(bytes, path)?;
    let names: Option<Vec<String>> = text
        .lines()
        .find_map(|l| l.trim().strip_prefix(NAMES_COMMENT))
        .map(|rest| rest.split_whitespace().map(str::to_string).collect());
    let mut lines = Lines::new(text, path, Some('#'));
    let head = lines.expect_line("the .node header `n_points 3 n_attributes n_markers`")?;
    let mut tok = head.tokens();
    let n = head.usize(tok.next(), "number of points")?;
    let dim = head.usize(tok.next(), "dimension")?;
    if dim != 3 {
        return Err(head.err(format!("dimension {dim}: only 3-D .node files are supported")));
    }
    let n_attr = tok.next().map_or(Ok(0), |t| head.usize(Some(t), "number of attributes"))?;
    let n_markers =
        tok.next().map_or(Ok(0), |t| head.usize(Some(t), "number of boundary markers"))?;
    if n_markers > 1 {
        return Err(head.err("the number of boundary markers must be 0 or 1"));
    }
    if n_attr > text.len() {
        return Err(head.err(format!("{n_attr} attributes per point cannot fit in the file")));
    }
    // A point line holds at least 4 + n_attr tokens of 2 bytes: this bounds every reservation.
    let cap = capacity(n, text.len(), 2 * (4 + n_attr));
    let mut positions = Vec::with_capacity(cap);
    let mut fields: Vec<Vec<f64>> = (0..n_attr).map(|_| Vec::with_capacity(cap)).collect();
    let mut base = 0;
    for i in 0..n {
        let line = lines.next_line().ok_or_else(|| lines.eof(&format!("{n} points, found {i}")))?;
        let mut t = line.tokens();
        let index = line.usize(t.next(), "point index")?;
        if i == 0 {
            if index > 1 {
                return Err(
                    line.err(format!("the first point index must be 0 or 1, found {index}"))
                );
            }
            base = index;
        } else if index != base + i {
            return Err(line.err(format!(
                "point index {index}: expected {} (indices must be consecutive)",
                base + i
            )));
        }
        positions.push(Vec3::new(
            line.f64(t.next(), "x")?,
            line.f64(t.next(), "y")?,
            line.f64(t.next(), "z")?,
        ));
        for (k, f) in fields.iter_mut().enumerate() {
            f.push(line.f64(t.next(), &format!("attribute {k}"))?);
        }
    }
    let names = names.filter(|v| v.len() == n_attr);
    let scalars = fields
        .into_iter()
        .enumerate()
        .map(|(k, values)| ScalarField {
            name: names.as_ref().map_or_else(|| format!("attribute_{k}"), |v| v[k].clone()),
            values,
        })
        .collect();
    Ok((positions, scalars, base))
}

fn parse_ele(bytes: &[u8], path: &Path, base: usize, n_points: usize) -> Result<Vec<[usize; 4]>> {
    let text = decode_utf8(bytes, path)?;
    let mut lines = Lines::new(text, path, Some('#'));
    let head = lines.expect_line("the .ele header `n_tets nodes_per_tet n_attributes`")?;
    let mut tok = head.tokens();
    let n = head.usize(tok.next(), "number of tetrahedra")?;
    let per = tok.next().map_or(Ok(4), |t| head.usize(Some(t), "nodes per tetrahedron"))?;
    if per != 4 && per != 10 {
        return Err(head.err(format!("{per} nodes per tetrahedron: only 4 or 10 are supported")));
    }
    let mut tets = Vec::with_capacity(capacity(n, text.len(), 10));
    for e in 0..n {
        let line =
            lines.next_line().ok_or_else(|| lines.eof(&format!("{n} tetrahedra, found {e}")))?;
        let mut t = line.tokens();
        line.usize(t.next(), "tetrahedron index")?;
        let mut tet = [0usize; 4];
        for slot in &mut tet {
            let v = line.usize(t.next(), "tetrahedron corner")?;
            *slot = v.checked_sub(base).filter(|&i| i < n_points).ok_or_else(|| {
                line.err(format!("point {v} is out of range (points {base}..{})", base + n_points))
            })?;
        }
        tets.push(tet);
    }
    Ok(tets)
}

/// Serialise a tetrahedral mesh as the texts of its `.node` and `.ele` files (1-based; scalar
/// fields as node attributes).
pub fn to_bytes(mesh: &TetMesh, attributes: &VertexAttributes) -> Result<(Vec<u8>, Vec<u8>)> {
    attributes.check_len(mesh.n_vertices())?;
    let k = attributes.scalars.len();
    let mut node = String::with_capacity(mesh.n_vertices() * (64 + 24 * k));
    node.push_str("# written by mesh-core\n");
    let nameable = attributes
        .scalars
        .iter()
        .all(|s| !s.name.is_empty() && !s.name.contains(char::is_whitespace));
    if k > 0 && nameable {
        node.push_str(NAMES_COMMENT);
        for s in &attributes.scalars {
            let _ = write!(node, " {}", s.name);
        }
        node.push('\n');
    }
    let _ = writeln!(node, "{} 3 {k} 0", mesh.n_vertices());
    for (i, p) in mesh.positions().iter().enumerate() {
        let _ = write!(node, "{}", i + 1);
        for x in p.iter().copied().chain(attributes.scalars.iter().map(|s| s.values[i])) {
            node.push(' ');
            fmt_f64(&mut node, x);
        }
        node.push('\n');
    }
    let mut ele = String::with_capacity(mesh.n_tets() * 40);
    let _ = writeln!(ele, "# written by mesh-core\n{} 4 0", mesh.n_tets());
    for (e, [a, b, c, d]) in mesh.tets().iter().enumerate() {
        let _ = writeln!(ele, "{} {} {} {} {}", e + 1, a + 1, b + 1, c + 1, d + 1);
    }
    Ok((node.into_bytes(), ele.into_bytes()))
}
