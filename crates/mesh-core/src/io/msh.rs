//! Gmsh `.msh`, ASCII versions 2.2 and 4.1.
//!
//! Reading keeps the nodes (in file order; tags may be any distinct positive integers and are
//! mapped to 0-based indices) and the linear tetrahedra (element type 4). When there are no
//! tetrahedra, the triangles (type 2) make a triangle mesh instead. Every other element type
//! (points, lines, quadrangles, second-order elements, …) is ignored, and so is every other
//! section (`$PhysicalNames`, `$Entities`, `$NodeData`, `$Periodic`, …), each of which must be
//! closed by its `$End` line. In v4.1 parametric node coordinates are ignored. Binary `.msh` files
//! and version 4.0 are refused with a clear error. Physical and entity tags are not kept.
//!
//! Writing emits version 2.2 (elements tagged physical 1, elementary 1) or 4.1 (one entity, with a
//! minimal `$Entities` section), with shortest round-trip decimals. Vertex attributes are not
//! written.

use super::text::{Line, Lines, capacity, decode_utf8, fmt_f64};
use super::{AnyMesh, MeshFile, MeshRef, MshVersion, RawElements, RawMeshFile};
use crate::attributes::VertexAttributes;
use crate::error::{Error, Location, Result};
use crate::trimesh::Vec3;
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write;
use std::path::Path;

/// Nodes and elements as read, before tags are resolved.
#[derive(Default)]
struct Raw {
    positions: Vec<Vec3>,
    index_of_tag: HashMap<u64, usize>,
    /// Node tags of each tetrahedron, with the line it was read from.
    tets: Vec<([u64; 4], usize)>,
    tris: Vec<([u64; 3], usize)>,
    other_types: BTreeSet<u64>,
    seen_nodes: bool,
    seen_elements: bool,
}

/// Parse a Gmsh ASCII `.msh` file (see the module documentation) and validate the mesh. `path`
/// is used for messages.
pub fn parse(bytes: &[u8], path: &Path) -> Result<MeshFile> {
    parse_raw(bytes, path)?.validate()
}

/// Parse a Gmsh ASCII `.msh` file without validating the mesh (see [`RawMeshFile`]): a node tag
/// defined twice or an element referring to an undefined node is a parse error, and so is a file
/// with neither tetrahedra nor triangles; flat tetrahedra and non-finite coordinates are left for
/// [`RawMeshFile::validate`] or [`RawMeshFile::repair`]. `path` becomes [`RawMeshFile::path`].
pub fn parse_raw(bytes: &[u8], path: &Path) -> Result<RawMeshFile> {
    if is_binary_msh(bytes) {
        return Err(Error::parse(
            path,
            Location::Line(2),
            "binary .msh files are not supported; save the mesh as ASCII (Gmsh: -format msh22 or msh41, no -bin)",
        ));
    }
    let text = decode_utf8(bytes, path)?;
    let mut lines = Lines::new(text, path, None);
    let mut version: Option<MshVersion> = None;
    let mut raw = Raw::default();
    while let Some(line) = lines.next_line() {
        let Some(section) = line.text.strip_prefix('$') else {
            return Err(line
                .err(format!("expected a section such as $Nodes, found `{}`", short(line.text))));
        };
        match section {
            "MeshFormat" => {
                if version.is_some() {
                    return Err(line.err("a second $MeshFormat section"));
                }
                version = Some(read_format(&mut lines)?);
                end(&mut lines, "MeshFormat")?;
            }
            "Nodes" | "Elements" => {
                let Some(v) = version else {
                    return Err(line.err("the file must start with a $MeshFormat section"));
                };
                if section == "Nodes" {
                    if std::mem::replace(&mut raw.seen_nodes, true) {
                        return Err(line.err("a second $Nodes section"));
                    }
                    read_nodes(v, &mut lines, &mut raw, text.len())?;
                } else {
                    if std::mem::replace(&mut raw.seen_elements, true) {
                        return Err(line.err("a second $Elements section"));
                    }
                    read_elements(v, &mut lines, &mut raw)?;
                }
                end(&mut lines, section)?;
            }
            name => skip_section(name, &line, &mut lines)?,
        }
    }
    if version.is_none() {
        return Err(Error::parse(path, Location::File, "not a Gmsh file: no $MeshFormat section"));
    }
    build(raw, path)
}

/// A binary file starts with `$MeshFormat` and has `1` as its file-type.
fn is_binary_msh(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(64)];
    let text = String::from_utf8_lossy(head);
    let mut l = text.lines();
    l.next().map(str::trim) == Some("$MeshFormat")
        && l.next().and_then(|v| v.split_whitespace().nth(1)) == Some("1")
}

/// The next line of a section's data; a `$` line here means the declared count was too large.
fn data_line<'a>(lines: &mut Lines<'a>, what: impl Fn() -> String) -> Result<Line<'a>> {
    let line = lines.next_line().ok_or_else(|| lines.eof(&what()))?;
    if line.text.starts_with('$') {
        return Err(line.err(format!(
            "the section ends early at `{}`: expected {} (wrong counts in its header?)",
            short(line.text),
            what()
        )));
    }
    Ok(line)
}

fn short(s: &str) -> String {
    s.chars().take(40).collect()
}

fn read_format(lines: &mut Lines<'_>) -> Result<MshVersion> {
    let line = lines.expect_line("the version line of $MeshFormat")?;
    let mut tok = line.tokens();
    let v = tok.next().unwrap_or("");
    let version = match v {
        "2" | "2.0" | "2.1" | "2.2" => MshVersion::V22,
        "4.1" => MshVersion::V41,
        "4" | "4.0" => return Err(line.err("msh version 4.0 is not supported (use 2.2 or 4.1)")),
        _ => return Err(line.err(format!("unsupported msh version `{v}` (supported: 2.2, 4.1)"))),
    };
    match tok.next() {
        Some("0") => Ok(version),
        Some("1") => Err(line.err("binary .msh files are not supported; save the mesh as ASCII")),
        other => {
            Err(line.err(format!("expected file-type 0 (ASCII), found {:?}", other.unwrap_or(""))))
        }
    }
}

/// Expect the `$End<name>` line closing a section.
fn end(lines: &mut Lines<'_>, name: &str) -> Result<()> {
    let closing = format!("$End{name}");
    let line = lines
        .next_line()
        .ok_or_else(|| lines.eof(&format!("{closing} (the section is not closed)")))?;
    if line.text == closing {
        Ok(())
    } else {
        Err(line.err(format!("expected {closing}, found `{}` (wrong counts?)", short(line.text))))
    }
}

fn skip_section(name: &str, header: &Line<'_>, lines: &mut Lines<'_>) -> Result<()> {
    if name.starts_with("End") {
        return Err(header.err(format!("${name} without a matching opening section")));
    }
    let closing = format!("$End{name}");
    while let Some(line) = lines.next_line() {
        if line.text == closing {
            return Ok(());
        }
    }
    Err(header.err(format!("section ${name} is never closed (no {closing} line)")))
}

fn node_line(
    line: &Line<'_>,
    mut tok: std::str::SplitWhitespace<'_>,
    tag: u64,
    raw: &mut Raw,
) -> Result<()> {
    let p = Vec3::new(
        line.f64(tok.next(), "x")?,
        line.f64(tok.next(), "y")?,
        line.f64(tok.next(), "z")?,
    );
    if raw.index_of_tag.insert(tag, raw.positions.len()).is_some() {
        return Err(line.err(format!("node tag {tag} is defined twice")));
    }
    raw.positions.push(p);
    Ok(())
}

fn tag(line: &Line<'_>, tok: Option<&str>, what: &str) -> Result<u64> {
    let t = tok.ok_or_else(|| line.err(format!("missing {what}")))?;
    t.parse::<u64>().map_err(|_| line.err(format!("{what}: `{t}` is not a positive integer")))
}

fn read_nodes(v: MshVersion, lines: &mut Lines<'_>, raw: &mut Raw, text_len: usize) -> Result<()> {
    let head = lines.expect_line("the node count")?;
    let mut tok = head.tokens();
    match v {
        MshVersion::V22 => {
            let n = head.usize(tok.next(), "number of nodes")?;
            raw.positions.reserve(capacity(n, text_len, 8));
            for i in 0..n {
                let line = data_line(lines, || format!("{n} nodes, found {i}"))?;
                let mut t = line.tokens();
                let node_tag = tag(&line, t.next(), "node tag")?;
                node_line(&line, t, node_tag, raw)?;
            }
        }
        MshVersion::V41 => {
            let blocks = head.usize(tok.next(), "number of entity blocks")?;
            let n = head.usize(tok.next(), "number of nodes")?;
            raw.positions.reserve(capacity(n, text_len, 8));
            for _ in 0..blocks {
                let bh = data_line(lines, || "a node block header".to_string())?;
                let mut t = bh.tokens();
                let _dim = bh.usize(t.next(), "entity dimension")?;
                let _entity = bh.i64(t.next(), "entity tag")?;
                let _parametric = bh.usize(t.next(), "parametric flag")?;
                let m = bh.usize(t.next(), "number of nodes in block")?;
                let mut tags = Vec::with_capacity(capacity(m, text_len, 2));
                for i in 0..m {
                    let line = data_line(lines, || format!("{m} node tags, found {i}"))?;
                    tags.push(tag(&line, line.tokens().next(), "node tag")?);
                }
                for (i, &node_tag) in tags.iter().enumerate() {
                    let line = data_line(lines, || format!("{m} node coordinates, found {i}"))?;
                    node_line(&line, line.tokens(), node_tag, raw)?;
                }
            }
            if raw.positions.len() != n {
                return Err(head.err(format!(
                    "declares {n} nodes but its blocks hold {}",
                    raw.positions.len()
                )));
            }
        }
    }
    Ok(())
}

/// Store one element given its type and node-tag tokens.
fn element(
    ty: u64,
    mut nodes: std::str::SplitWhitespace<'_>,
    line: &Line<'_>,
    raw: &mut Raw,
) -> Result<()> {
    match ty {
        4 => {
            let mut t = [0u64; 4];
            for slot in &mut t {
                *slot = tag(line, nodes.next(), "tetrahedron node tag")?;
            }
            raw.tets.push((t, line.number));
        }
        2 => {
            let mut t = [0u64; 3];
            for slot in &mut t {
                *slot = tag(line, nodes.next(), "triangle node tag")?;
            }
            raw.tris.push((t, line.number));
        }
        other => {
            raw.other_types.insert(other);
        }
    }
    Ok(())
}

fn read_elements(v: MshVersion, lines: &mut Lines<'_>, raw: &mut Raw) -> Result<()> {
    let head = lines.expect_line("the element count")?;
    let mut tok = head.tokens();
    match v {
        MshVersion::V22 => {
            let n = head.usize(tok.next(), "number of elements")?;
            for i in 0..n {
                let line = data_line(lines, || format!("{n} elements, found {i}"))?;
                let mut t = line.tokens();
                let _tag = tag(&line, t.next(), "element tag")?;
                let ty = tag(&line, t.next(), "element type")?;
                let ntags = line.usize(t.next(), "number of tags")?;
                for _ in 0..ntags {
                    line.i64(t.next(), "element tag value")?;
                }
                element(ty, t, &line, raw)?;
            }
        }
        MshVersion::V41 => {
            let blocks = head.usize(tok.next(), "number of entity blocks")?;
            let _n = head.usize(tok.next(), "number of elements")?;
            for _ in 0..blocks {
                let bh = data_line(lines, || "an element block header".to_string())?;
                let mut t = bh.tokens();
                let _dim = bh.usize(t.next(), "entity dimension")?;
                let _entity = bh.i64(t.next(), "entity tag")?;
                let ty = tag(&bh, t.next(), "element type")?;
                let m = bh.usize(t.next(), "number of elements in block")?;
                for i in 0..m {
                    let line = data_line(lines, || format!("{m} elements, found {i}"))?;
                    let mut t = line.tokens();
                    let _tag = tag(&line, t.next(), "element tag")?;
                    element(ty, t, &line, raw)?;
                }
            }
        }
    }
    Ok(())
}

fn build(raw: Raw, path: &Path) -> Result<RawMeshFile> {
    let resolve = |tags: &[u64], line: usize| -> Result<Vec<usize>> {
        tags.iter()
            .map(|t| {
                raw.index_of_tag.get(t).copied().ok_or_else(|| {
                    Error::parse(
                        path,
                        Location::Line(line),
                        format!("the element refers to node {t}, which $Nodes does not define"),
                    )
                })
            })
            .collect()
    };
    let elements = if !raw.tets.is_empty() {
        let mut tets = Vec::with_capacity(raw.tets.len());
        for (t, line) in &raw.tets {
            let v = resolve(t, *line)?;
            tets.push([v[0], v[1], v[2], v[3]]);
        }
        RawElements::Tetrahedra(tets)
    } else if !raw.tris.is_empty() {
        let mut tris = Vec::with_capacity(raw.tris.len());
        for (t, line) in &raw.tris {
            let v = resolve(t, *line)?;
            tris.push([v[0], v[1], v[2]]);
        }
        RawElements::Triangles(tris)
    } else {
        return Err(no_elements(&raw, path));
    };
    Ok(RawMeshFile {
        positions: raw.positions,
        elements,
        attributes: VertexAttributes::default(),
        path: path.to_path_buf(),
    })
}

/// The error for a file with neither tetrahedra nor triangles.
fn no_elements(raw: &Raw, path: &Path) -> Error {
    Error::parse(
        path,
        Location::File,
        format!(
            "no tetrahedra (element type 4) or triangles (type 2){}",
            if raw.other_types.is_empty() {
                String::new()
            } else {
                format!("; element types present: {:?}", raw.other_types)
            }
        ),
    )
}

/// Serialise a tetrahedral mesh (element type 4) or a triangle mesh (type 2) as ASCII `.msh`.
pub fn to_bytes(mesh: &AnyMesh, version: MshVersion) -> Result<Vec<u8>> {
    elements_to_bytes(MeshRef::of(mesh), version)
}

pub(crate) fn elements_to_bytes(mesh: MeshRef<'_>, version: MshVersion) -> Result<Vec<u8>> {
    let (elements, ty, dim): (Vec<&[usize]>, u32, u32) = match mesh {
        MeshRef::Tet(m) => (m.tets().iter().map(|t| &t[..]).collect(), 4, 3),
        MeshRef::Tri(m) => (m.triangles().iter().map(|t| &t[..]).collect(), 2, 2),
    };
    let p = mesh.positions();
    let mut s = String::with_capacity(p.len() * 64 + elements.len() * 40);
    let coords = |s: &mut String, x: &Vec3| {
        for (k, c) in x.iter().enumerate() {
            if k > 0 {
                s.push(' ');
            }
            fmt_f64(s, *c);
        }
    };
    let (n, m) = (p.len(), elements.len());
    match version {
        MshVersion::V22 => {
            let _ = write!(s, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n{n}\n");
            for (i, x) in p.iter().enumerate() {
                let _ = write!(s, "{} ", i + 1);
                coords(&mut s, x);
                s.push('\n');
            }
            let _ = write!(s, "$EndNodes\n$Elements\n{m}\n");
            for (e, el) in elements.iter().enumerate() {
                let _ = write!(s, "{} {ty} 2 1 1", e + 1);
                for v in el.iter() {
                    let _ = write!(s, " {}", v + 1);
                }
                s.push('\n');
            }
            s.push_str("$EndElements\n");
        }
        MshVersion::V41 => {
            let (lo, hi) = crate::trimesh::bounding_box(p);
            let counts = if dim == 3 { "0 0 0 1" } else { "0 0 1 0" };
            let _ = write!(s, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n{counts}\n1 ");
            coords(&mut s, &lo);
            s.push(' ');
            coords(&mut s, &hi);
            let _ = write!(s, " 0 0\n$EndEntities\n$Nodes\n1 {n} 1 {n}\n{dim} 1 0 {n}\n");
            for i in 1..=n {
                let _ = writeln!(s, "{i}");
            }
            for x in p {
                coords(&mut s, x);
                s.push('\n');
            }
            let _ = write!(s, "$EndNodes\n$Elements\n1 {m} 1 {m}\n{dim} 1 {ty} {m}\n");
            for (e, el) in elements.iter().enumerate() {
                let _ = write!(s, "{}", e + 1);
                for v in el.iter() {
                    let _ = write!(s, " {}", v + 1);
                }
                s.push('\n');
            }
            s.push_str("$EndElements\n");
        }
    }
    Ok(s.into_bytes())
}
