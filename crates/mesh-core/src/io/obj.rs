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
//!
//! [`write_polylines`] writes curves instead of a mesh: one group (`g`) per polyline, its
//! vertices, and one `l` record joining them in order.

use super::text::{Lines, decode_utf8, fmt_f64};
use super::{MeshFile, RawElements, RawMeshFile};
use crate::attributes::VertexAttributes;
use crate::error::{Error, Result};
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

/// One polyline for [`polylines_to_bytes`]: an OBJ group name and the points, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline<'a> {
    /// The group name written as `g NAME` (no line breaks).
    pub group: String,
    /// The points joined by the `l` record (a closed curve repeats its first point).
    pub points: &'a [Vec3],
}

/// Serialise polylines as OBJ text: `comment` as `#` lines (one per line of it; none when
/// empty), then per polyline `g GROUP`, a `v x y z` line per point and one `l i j …` record
/// with the 1-based indices of those points (numbered through the file). Coordinates are
/// written in plain decimal notation (Rust's `{}`: the shortest digits that read back to the
/// same `f64`, never an exponent). A polyline with fewer than two points gives an `l` record
/// that OBJ readers may reject; it is written as given.
///
/// Errors: [`Error::InvalidParameter`] when a group name or the comment would break the line
/// structure (a group name with a line break; the comment may have line breaks, but no `\r`).
pub fn polylines_to_bytes(comment: &str, polylines: &[Polyline<'_>]) -> Result<Vec<u8>> {
    if comment.contains('\r') {
        return Err(Error::InvalidParameter {
            name: "comment",
            reason: "must not contain a carriage return".into(),
        });
    }
    if let Some(p) = polylines.iter().find(|p| p.group.contains(['\n', '\r'])) {
        return Err(Error::InvalidParameter {
            name: "group",
            reason: format!("{:?} contains a line break", p.group),
        });
    }
    let mut s = String::new();
    if !comment.is_empty() {
        for line in comment.split('\n') {
            let _ = writeln!(s, "# {line}");
        }
    }
    let mut next = 1usize;
    for p in polylines {
        let _ = writeln!(s, "g {}", p.group);
        for q in p.points {
            let _ = writeln!(s, "v {} {} {}", q.x, q.y, q.z);
        }
        s.push('l');
        for i in 0..p.points.len() {
            let _ = write!(s, " {}", next + i);
        }
        s.push('\n');
        next += p.points.len();
    }
    Ok(s.into_bytes())
}

/// Write polylines to `path` as OBJ ([`polylines_to_bytes`]), atomically
/// ([`super::write_atomic`]). The extension is not checked.
pub fn write_polylines(path: &Path, comment: &str, polylines: &[Polyline<'_>]) -> Result<()> {
    super::write_atomic(path, &polylines_to_bytes(comment, polylines)?)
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

    #[test]
    fn polylines_are_groups_of_vertices_and_one_line_record() {
        let a = [Vec3::new(0.0, 1.0, -2.5), Vec3::new(0.1 + 0.2, 1e-7, -0.0)];
        let b = [Vec3::new(3.0, 3.0, 3.0), Vec3::new(4.0, 4.0, 4.0), Vec3::new(3.0, 3.0, 3.0)];
        let lines = [
            Polyline { group: "feature_0".into(), points: &a },
            Polyline { group: "node_1".into(), points: &b },
        ];
        let text =
            String::from_utf8(polylines_to_bytes("two curves\nsecond line", &lines).unwrap())
                .unwrap();
        assert_eq!(
            text,
            "# two curves\n# second line\ng feature_0\nv 0 1 -2.5\nv 0.30000000000000004 0.0000001 -0\n\
             l 1 2\ng node_1\nv 3 3 3\nv 4 4 4\nv 3 3 3\nl 3 4 5\n"
        );
        // Reading the `v` lines back gives the points bit for bit, and the `l` records index them.
        let mut vs = Vec::new();
        let mut ls = Vec::new();
        for line in text.lines() {
            let mut w = line.split(' ');
            match w.next() {
                Some("v") => {
                    let c: Vec<f64> = w.map(|x| x.parse().unwrap()).collect();
                    vs.push(Vec3::new(c[0], c[1], c[2]));
                }
                Some("l") => {
                    ls.push(w.map(|i| i.parse::<usize>().unwrap() - 1).collect::<Vec<_>>())
                }
                _ => {}
            }
        }
        for (l, p) in ls.iter().zip([&a[..], &b[..]]) {
            let got: Vec<Vec3> = l.iter().map(|&i| vs[i]).collect();
            assert!(
                got.iter()
                    .zip(p)
                    .all(|(g, w)| g.iter().zip(w).all(|(x, y)| x.to_bits() == y.to_bits()))
            );
        }
        assert_eq!(ls.len(), 2);
        // No comment, no `#` line; no polylines, an empty file.
        assert!(polylines_to_bytes("", &[]).unwrap().is_empty());
    }

    #[test]
    fn polyline_names_with_line_breaks_are_rejected() {
        let p = [Vec3::zeros(), Vec3::x()];
        let bad = [Polyline { group: "a\nv 1 2 3".into(), points: &p }];
        assert!(matches!(
            polylines_to_bytes("", &bad),
            Err(Error::InvalidParameter { name: "group", .. })
        ));
        let ok = [Polyline { group: "a".into(), points: &p }];
        assert!(matches!(
            polylines_to_bytes("x\ry", &ok),
            Err(Error::InvalidParameter { name: "comment", .. })
        ));
    }

    #[test]
    fn write_polylines_writes_the_bytes_atomically() {
        let dir = std::env::temp_dir().join(format!("mesh-core-polylines-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.obj");
        let p = [Vec3::zeros(), Vec3::new(1.0, 2.0, 3.0)];
        let lines = [Polyline { group: "c".into(), points: &p }];
        write_polylines(&path, "curves", &lines).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), polylines_to_bytes("curves", &lines).unwrap());
        // Only the file itself is left (the temporary was renamed over it).
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
