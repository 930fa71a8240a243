//! Object File Format (Geomview OFF), ASCII.
//!
//! Header keyword `[C][N]OFF` (`NCOFF` is accepted too; `ST` texture prefixes are accepted and
//! their coordinates ignored; the keyword may be omitted; `4OFF`, `nOFF` and `OFF BINARY` are
//! rejected). The counts `n_vertices n_faces [n_edges]` may follow the keyword on its line. Vertex
//! lines are `x y z [nx ny nz] [r g b [a]] [s t]`; colours are integers in 0..=255 or, when any
//! component is not an integer, floats in `[0, 1]`. Face lines are `n i1 … in [colour]`; polygons
//! are fan-triangulated from their first corner (correct for convex polygons). `#` starts a
//! comment. Each vertex and each face is on its own line. Lines after the last face are ignored.
//! Out-of-range indices are parse errors; degenerate faces and `nan` / `inf` coordinates are
//! rejected only when the mesh is validated ([`parse`], not [`parse_raw`]).
//!
//! Writing emits `OFF`, `COFF`, `NOFF` or `CNOFF` as attributes require (colours as four
//! integers), with shortest round-trip decimals. Scalar fields cannot be stored and are not
//! written.

use super::text::{Line, Lines, capacity, decode_utf8, fmt_f64};
use super::{MeshFile, RawElements, RawMeshFile};
use crate::attributes::VertexAttributes;
use crate::error::Result;
use crate::trimesh::{TriMesh, Vec3};
use std::fmt::Write;
use std::path::Path;

#[derive(Default)]
struct Header {
    colors: bool,
    normals: bool,
    texcoords: bool,
}

/// Parse an OFF file (see the module documentation) and validate the mesh. `path` is used for
/// error messages.
pub fn parse(bytes: &[u8], path: &Path) -> Result<MeshFile> {
    parse_raw(bytes, path)?.validate()
}

/// Parse an OFF file without validating the mesh (see [`RawMeshFile`]). `path` is used for error
/// messages and becomes [`RawMeshFile::path`].
pub fn parse_raw(bytes: &[u8], path: &Path) -> Result<RawMeshFile> {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(64)]);
    if head.lines().next().is_some_and(|l| l.split_whitespace().nth(1) == Some("BINARY")) {
        return Err(crate::Error::parse(
            path,
            crate::Location::Line(1),
            "binary OFF is not supported",
        ));
    }
    let text = decode_utf8(bytes, path)?;
    let mut lines = Lines::new(text, path, Some('#'));
    let first = lines.expect_line("the OFF header")?;
    let mut tok = first.tokens();
    let mut header = Header::default();
    let mut counts: Vec<&str> = Vec::new();
    match tok.clone().next() {
        Some(kw) if kw.parse::<f64>().is_err() => {
            header = parse_keyword(kw, &first)?;
            tok.next();
            counts.extend(tok);
        }
        _ => counts.extend(tok),
    }
    let count_line = if counts.is_empty() {
        let l = lines.expect_line("the vertex and face counts")?;
        counts.extend(l.tokens());
        l
    } else {
        first
    };
    let mut ct = counts.into_iter();
    let nv = count_line.usize(ct.next(), "vertex count")?;
    let nf = count_line.usize(ct.next(), "face count")?;

    let mut positions = Vec::with_capacity(capacity(nv, text.len(), 6));
    let mut normals = Vec::with_capacity(if header.normals { positions.capacity() } else { 0 });
    let mut colors = Vec::with_capacity(if header.colors { positions.capacity() } else { 0 });
    for v in 0..nv {
        let line =
            lines.next_line().ok_or_else(|| lines.eof(&format!("{nv} vertices, found {v}")))?;
        let vals: Vec<&str> = line.tokens().collect();
        let num = |i: usize, what: &str| line.f64(vals.get(i).copied(), what);
        positions.push(Vec3::new(
            num(0, "x coordinate")?,
            num(1, "y coordinate")?,
            num(2, "z coordinate")?,
        ));
        let mut next = 3;
        if header.normals {
            normals.push(Vec3::new(num(3, "normal x")?, num(4, "normal y")?, num(5, "normal z")?));
            next = 6;
        }
        let mut end = vals.len();
        if header.texcoords {
            end = end.saturating_sub(2).max(next);
        }
        if header.colors {
            colors.push(parse_color(&vals[next..end], &line)?);
        } else if end > next {
            return Err(line.err(format!(
                "expected {next} values on a vertex line, found {} (is the vertex count in the header right?)",
                vals.len()
            )));
        }
    }

    let mut triangles = Vec::with_capacity(capacity(nf, text.len(), 8));
    for f in 0..nf {
        let line = lines.next_line().ok_or_else(|| lines.eof(&format!("{nf} faces, found {f}")))?;
        let mut tok = line.tokens();
        let k = line.usize(tok.next(), "face vertex count")?;
        if k < 3 {
            return Err(line.err(format!("face {f} has {k} vertices; a face needs at least 3")));
        }
        let mut idx = Vec::with_capacity(k.min(line.text.len()));
        for _ in 0..k {
            let i = line.usize(tok.next(), "face vertex index")?;
            if i >= nv {
                return Err(
                    line.err(format!("face {f}: vertex index {i} is out of range ({nv} vertices)"))
                );
            }
            idx.push(i);
        }
        for j in 1..k - 1 {
            triangles.push([idx[0], idx[j], idx[j + 1]]);
        }
    }
    let attributes = VertexAttributes {
        normals: header.normals.then_some(normals),
        colors: header.colors.then_some(colors),
        scalars: Vec::new(),
    };
    Ok(RawMeshFile {
        positions,
        elements: RawElements::Triangles(triangles),
        attributes,
        path: path.to_path_buf(),
    })
}

fn parse_keyword(kw: &str, line: &Line<'_>) -> Result<Header> {
    let Some(mut prefix) = kw.strip_suffix("OFF") else {
        return Err(line.err(format!("expected an OFF header keyword such as `OFF`, found `{kw}`")));
    };
    let mut h = Header::default();
    if let Some(rest) = prefix.strip_prefix("ST") {
        h.texcoords = true;
        prefix = rest;
    }
    match prefix {
        "" => {}
        "C" => h.colors = true,
        "N" => h.normals = true,
        "CN" | "NC" => (h.colors, h.normals) = (true, true),
        _ => {
            return Err(line.err(format!(
                "unsupported OFF variant `{kw}` (supported: OFF, COFF, NOFF, CNOFF, with an optional ST prefix)"
            )));
        }
    }
    Ok(h)
}

fn parse_color(vals: &[&str], line: &Line<'_>) -> Result<[u8; 4]> {
    if vals.len() != 3 && vals.len() != 4 {
        return Err(
            line.err(format!("a vertex colour has 3 or 4 components, found {}", vals.len()))
        );
    }
    let ints: Option<Vec<i64>> = vals.iter().map(|v| v.parse::<i64>().ok()).collect();
    let mut c = [0u8, 0, 0, 255];
    match ints {
        Some(ints) => {
            for (slot, &x) in c.iter_mut().zip(&ints) {
                *slot = u8::try_from(x.clamp(0, 255)).unwrap_or(255);
            }
        }
        None => {
            for (slot, v) in c.iter_mut().zip(vals) {
                let x = line.f64(Some(v), "colour component")?;
                *slot = (x.clamp(0.0, 1.0) * 255.0).round() as u8;
            }
        }
    }
    Ok(c)
}

/// Serialise a triangle mesh as OFF text (see the module documentation for what is kept).
pub fn to_bytes(mesh: &TriMesh, attributes: &VertexAttributes) -> Result<Vec<u8>> {
    attributes.check_len(mesh.n_vertices())?;
    let mut s = String::with_capacity(mesh.n_vertices() * 64 + mesh.n_triangles() * 24);
    let keyword = match (attributes.colors.is_some(), attributes.normals.is_some()) {
        (false, false) => "OFF",
        (true, false) => "COFF",
        (false, true) => "NOFF",
        (true, true) => "CNOFF",
    };
    let _ = writeln!(
        s,
        "{keyword}\n# written by mesh-core\n{} {} 0",
        mesh.n_vertices(),
        mesh.n_triangles()
    );
    for (v, p) in mesh.positions().iter().enumerate() {
        let mut first = true;
        let normal = attributes.normals.as_ref().map(|n| n[v]);
        for x in p.iter().chain(normal.iter().flat_map(|n| n.iter())) {
            if !first {
                s.push(' ');
            }
            first = false;
            fmt_f64(&mut s, *x);
        }
        if let Some(c) = &attributes.colors {
            let [r, g, b, a] = c[v];
            let _ = write!(s, " {r} {g} {b} {a}");
        }
        s.push('\n');
    }
    for [a, b, c] in mesh.triangles() {
        let _ = writeln!(s, "3 {a} {b} {c}");
    }
    Ok(s.into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_counts_on_header_line_and_quads() {
        let text = "OFF 4 1 0 # counts here\n# a comment\n0 0 0\n1 0 0\n1 1 0\n\n0 1 0\n4 0 1 2 3 255 0 0\n";
        let f = parse(text.as_bytes(), Path::new("q.off")).unwrap();
        let crate::io::AnyMesh::Tri(m) = f.mesh else { panic!() };
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn coff_colours_int_and_float() {
        let text =
            "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0.0 1.0 0.0 1.0\n0 1 0 0 0 255\n3 0 1 2\n";
        let f = parse(text.as_bytes(), Path::new("c.off")).unwrap();
        assert_eq!(
            f.attributes.colors.unwrap(),
            vec![[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255]]
        );
    }
}
