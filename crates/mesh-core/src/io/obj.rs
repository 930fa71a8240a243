//! Wavefront OBJ: `v`, `vn` and `f` statements.
//!
//! Reading keeps the vertices in file order (unreferenced ones included) and merges every object
//! and group into one mesh. Faces accept `v`, `v/vt`, `v//vn` and `v/vt/vn` corners with positive
//! (1-based) or negative (relative) indices; polygons are fan-triangulated from their first corner
//! (`(0,1,2), (0,2,3), …`), which is correct for convex polygons only. `v x y z w` divides by `w`;
//! `v x y z r g b` carries a colour in `[0, 1]`, kept when every vertex has one (alpha 255).
//! Normals are kept when every vertex is given exactly one normal by the faces using it. Texture
//! coordinates, lines (`l`), points (`p`), materials and free-form geometry are ignored.
//!
//! Errors name the line: a face with fewer than 3 corners, an index of 0 or out of range, a
//! non-numeric coordinate, a vertex weight `w` of 0, non-UTF-8 text. Coordinates `nan` and `inf`
//! parse; like degenerate faces, they are rejected only when the mesh is validated ([`parse`],
//! not [`parse_raw`]).
//!
//! This reader is written here rather than with `tobj`: `tobj` re-indexes every object and group
//! separately (splitting shared vertices between groups and dropping unreferenced ones), parses
//! `f32` unless a crate-wide feature is set, turns 2-corner faces into degenerate triangles, and
//! reports no line numbers; exact round trips and line-numbered errors need the text anyway.
//!
//! Writing emits shortest round-trip decimals (bit-exact on reading back), `vn` lines and
//! `f a//a …` corners when normals are present, and `v x y z r g b` when colours are present
//! (alpha is not written). Scalar fields cannot be stored in OBJ and are not written.

use super::text::{Lines, decode_utf8, fmt_f64};
use super::{MeshFile, RawElements, RawMeshFile};
use crate::attributes::VertexAttributes;
use crate::error::Result;
use crate::trimesh::{TriMesh, Vec3};
use std::fmt::Write;
use std::path::Path;

const NO_NORMAL: usize = usize::MAX;

/// Parse an OBJ file (see the module documentation) and validate the mesh. `path` is used for
/// error messages.
pub fn parse(bytes: &[u8], path: &Path) -> Result<MeshFile> {
    parse_raw(bytes, path)?.validate()
}

/// Parse an OBJ file without validating the mesh (see [`RawMeshFile`]). `path` is used for error
/// messages and becomes [`RawMeshFile::path`].
pub fn parse_raw(bytes: &[u8], path: &Path) -> Result<RawMeshFile> {
    let text = decode_utf8(bytes, path)?;
    let mut positions: Vec<Vec3> = Vec::new();
    let mut colors: Vec<[u8; 4]> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    let mut triangles: Vec<[usize; 3]> = Vec::new();
    // Normal index of each triangle corner (NO_NORMAL when absent), parallel to `triangles`.
    let mut corner_normals: Vec<[usize; 3]> = Vec::new();
    // Positive indices may refer to vertices defined later: checked at the end.
    let mut forward_refs: Vec<(usize, usize)> = Vec::new();
    let mut corners: Vec<(usize, usize)> = Vec::new();
    let mut lines = Lines::new(text, path, Some('#'));
    while let Some(line) = lines.next_line() {
        let mut tok = line.tokens();
        match tok.next() {
            Some("v") => {
                let vals: Vec<&str> = tok.collect();
                let coord = |i: usize, what: &str| line.f64(vals.get(i).copied(), what);
                let mut p = Vec3::new(
                    coord(0, "x coordinate")?,
                    coord(1, "y coordinate")?,
                    coord(2, "z coordinate")?,
                );
                match vals.len() {
                    3 => {}
                    4 => {
                        let w = coord(3, "w coordinate")?;
                        if w == 0.0 {
                            return Err(line.err("vertex weight w is 0"));
                        }
                        p /= w;
                    }
                    6 => {
                        let mut c = [0u8, 0, 0, 255];
                        for (k, slot) in c.iter_mut().take(3).enumerate() {
                            *slot = unit_to_u8(coord(3 + k, "colour component")?);
                        }
                        if colors.len() == positions.len() {
                            colors.push(c);
                        }
                    }
                    n => {
                        return Err(line.err(format!(
                            "a vertex has 3 coordinates, optionally followed by w or by r g b; found {n} values"
                        )));
                    }
                }
                positions.push(p);
            }
            Some("vn") => {
                let n = Vec3::new(
                    line.f64(tok.next(), "normal x")?,
                    line.f64(tok.next(), "normal y")?,
                    line.f64(tok.next(), "normal z")?,
                );
                normals.push(n);
            }
            Some("f") | Some("fo") => {
                corners.clear();
                for c in tok {
                    corners.push(parse_corner(c, positions.len(), normals.len(), &line)?);
                }
                if corners.len() < 3 {
                    return Err(line.err(format!(
                        "a face needs at least 3 vertices, this one has {}",
                        corners.len()
                    )));
                }
                for &(v, _) in &corners {
                    if v >= positions.len() {
                        forward_refs.push((line.number, v));
                    }
                }
                for k in 1..corners.len() - 1 {
                    let (a, b, c) = (corners[0], corners[k], corners[k + 1]);
                    triangles.push([a.0, b.0, c.0]);
                    corner_normals.push([a.1, b.1, c.1]);
                }
            }
            _ => {}
        }
    }
    let n = positions.len();
    if let Some(&(line, v)) = forward_refs.iter().find(|&&(_, v)| v >= n) {
        return Err(crate::Error::parse(
            path,
            crate::Location::Line(line),
            format!("vertex index {} is out of range: the file has {n} vertices", v + 1),
        ));
    }
    let attributes = VertexAttributes {
        normals: vertex_normals(n, &triangles, &corner_normals, &normals),
        colors: (colors.len() == n && n > 0).then_some(colors),
        scalars: Vec::new(),
    };
    Ok(RawMeshFile {
        positions,
        elements: RawElements::Triangles(triangles),
        attributes,
        path: path.to_path_buf(),
    })
}

/// Parse one face corner `v[/vt[/vn]]` into 0-based (position, normal) indices. Negative indices
/// count back from the last vertex (normal) defined so far.
fn parse_corner(
    c: &str,
    n_pos: usize,
    n_norm: usize,
    line: &super::text::Line<'_>,
) -> Result<(usize, usize)> {
    let mut parts = c.split('/');
    let v = resolve(parts.next().unwrap_or(""), n_pos, "vertex", line)?;
    let _texcoord = parts.next();
    let vn = match parts.next() {
        None | Some("") => NO_NORMAL,
        Some(s) => resolve(s, n_norm, "normal", line)?,
    };
    if parts.next().is_some() {
        return Err(line.err(format!("face corner `{c}` has more than 3 indices")));
    }
    Ok((v, vn))
}

fn resolve(s: &str, defined: usize, what: &str, line: &super::text::Line<'_>) -> Result<usize> {
    let i: i64 = s
        .parse()
        .map_err(|_| line.err(format!("{what} index `{s}` is not an integer in range")))?;
    if i > 0 {
        usize::try_from(i - 1).map_err(|_| line.err(format!("{what} index {i} is out of range")))
    } else if i < 0 {
        let back = usize::try_from(i.unsigned_abs()).unwrap_or(usize::MAX);
        defined.checked_sub(back).ok_or_else(|| {
            line.err(format!("relative {what} index {i} refers before the first {what} ({defined} defined so far)"))
        })
    } else {
        Err(line.err(format!("{what} index 0 is invalid (OBJ indices start at 1)")))
    }
}

/// Per-vertex normals when the faces give every vertex exactly one normal (or, as this module
/// writes them, normal `i` for vertex `i`, which also covers unreferenced vertices).
fn vertex_normals(
    n: usize,
    tris: &[[usize; 3]],
    corner_normals: &[[usize; 3]],
    normals: &[Vec3],
) -> Option<Vec<Vec3>> {
    if normals.is_empty() || n == 0 {
        return None;
    }
    let mut of_vertex = vec![NO_NORMAL; n];
    for (t, cn) in tris.iter().zip(corner_normals) {
        for k in 0..3 {
            let (v, vn) = (t[k], cn[k]);
            if vn == NO_NORMAL || vn >= normals.len() {
                return None;
            }
            match of_vertex[v] {
                NO_NORMAL => of_vertex[v] = vn,
                prev if prev == vn || normals[prev] == normals[vn] => {}
                _ => return None,
            }
        }
    }
    if normals.len() == n && of_vertex.iter().enumerate().all(|(v, &vn)| vn == NO_NORMAL || vn == v)
    {
        return Some(normals.to_vec());
    }
    of_vertex.iter().map(|&vn| (vn != NO_NORMAL).then(|| normals[vn])).collect()
}

fn unit_to_u8(c: f64) -> u8 {
    // NaN clamps to 0 through the saturating cast.
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Serialise a triangle mesh as OBJ text (see the module documentation for what is kept).
pub fn to_bytes(mesh: &TriMesh, attributes: &VertexAttributes) -> Result<Vec<u8>> {
    attributes.check_len(mesh.n_vertices())?;
    let mut s = String::with_capacity(mesh.n_vertices() * 64 + mesh.n_triangles() * 24);
    s.push_str("# written by mesh-core\n");
    let _ = writeln!(s, "# {} vertices, {} triangles", mesh.n_vertices(), mesh.n_triangles());
    for (v, p) in mesh.positions().iter().enumerate() {
        s.push('v');
        for x in p.iter() {
            s.push(' ');
            fmt_f64(&mut s, *x);
        }
        if let Some(c) = &attributes.colors {
            for &k in &c[v][..3] {
                s.push(' ');
                fmt_f64(&mut s, f64::from(k) / 255.0);
            }
        }
        s.push('\n');
    }
    if let Some(normals) = &attributes.normals {
        for n in normals {
            s.push_str("vn");
            for x in n.iter() {
                s.push(' ');
                fmt_f64(&mut s, *x);
            }
            s.push('\n');
        }
    }
    let with_normals = attributes.normals.is_some();
    for t in mesh.triangles() {
        s.push('f');
        for &v in t {
            if with_normals {
                let _ = write!(s, " {}//{}", v + 1, v + 1);
            } else {
                let _ = write!(s, " {}", v + 1);
            }
        }
        s.push('\n');
    }
    Ok(s.into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_relative_indices_and_groups() {
        let text =
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nf -4 -3 -2 -1\ng b\nv 0 0 1\nf 1 2 5\n";
        let f = parse(text.as_bytes(), Path::new("q.obj")).unwrap();
        let crate::io::AnyMesh::Tri(m) = f.mesh else { panic!() };
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", "line 3"),
            ("v 0 0 0\nv 1 0 x\n", "line 2"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4"),
            ("v 0 0 0\nf 0 1 2\n", "line 2"),
            ("v 0 0 0\nf -1 -2 -3\n", "line 2"),
        ];
        for (text, want) in cases {
            let e = parse(text.as_bytes(), Path::new("e.obj")).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("e.obj"), "{text:?}: {e}");
        }
    }
}
