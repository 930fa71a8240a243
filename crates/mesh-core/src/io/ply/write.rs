//! Writing PLY in any encoding.

use crate::attributes::VertexAttributes;
use crate::error::{Error, Result};
use crate::io::PlyEncoding;
use crate::io::text::fmt_f64;
use crate::trimesh::TriMesh;
use std::fmt::Write;

/// Property names the reader interprets itself, so scalar fields may not use them.
const RESERVED: [&str; 12] = [
    "x",
    "y",
    "z",
    "nx",
    "ny",
    "nz",
    "red",
    "green",
    "blue",
    "alpha",
    "vertex_indices",
    "vertex_index",
];

/// Serialise a triangle mesh as PLY (see the [module documentation](super)).
///
/// A scalar field whose name is empty, contains whitespace or control characters, repeats another
/// field's name or is one of the names the reader interprets (`x`, `nx`, `red`, …) is an
/// [`Error::InvalidParameter`] error.
pub fn to_bytes(
    mesh: &TriMesh,
    attributes: &VertexAttributes,
    encoding: PlyEncoding,
) -> Result<Vec<u8>> {
    attributes.check_len(mesh.n_vertices())?;
    check_names(attributes)?;
    if u32::try_from(mesh.n_vertices()).is_err() {
        return Err(Error::InvalidParameter {
            name: "mesh",
            reason: "PLY vertex indices are 32-bit: the mesh has more than 2^32 vertices".into(),
        });
    }
    let index_type = if i32::try_from(mesh.n_vertices()).is_ok() { "int" } else { "uint" };
    let mut h = String::from("ply\n");
    let enc = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let _ = writeln!(h, "format {enc} 1.0\ncomment written by mesh-core");
    let _ = writeln!(h, "element vertex {}", mesh.n_vertices());
    for p in ["x", "y", "z"] {
        let _ = writeln!(h, "property double {p}");
    }
    if attributes.normals.is_some() {
        for p in ["nx", "ny", "nz"] {
            let _ = writeln!(h, "property double {p}");
        }
    }
    if attributes.colors.is_some() {
        for p in ["red", "green", "blue", "alpha"] {
            let _ = writeln!(h, "property uchar {p}");
        }
    }
    for s in &attributes.scalars {
        let _ = writeln!(h, "property double {}", s.name);
    }
    let _ = writeln!(h, "element face {}", mesh.n_triangles());
    let _ = writeln!(h, "property list uchar {index_type} vertex_indices\nend_header");

    match encoding {
        PlyEncoding::Ascii => Ok(ascii_body(h, mesh, attributes).into_bytes()),
        PlyEncoding::BinaryLittleEndian => Ok(binary_body(h.into_bytes(), mesh, attributes, false)),
        PlyEncoding::BinaryBigEndian => Ok(binary_body(h.into_bytes(), mesh, attributes, true)),
    }
}

fn check_names(attributes: &VertexAttributes) -> Result<()> {
    for (k, s) in attributes.scalars.iter().enumerate() {
        let bad = |why: &str| Error::InvalidParameter {
            name: "attributes",
            reason: format!("scalar field {:?} cannot be a PLY property name: {why}", s.name),
        };
        if s.name.is_empty() {
            return Err(bad("it is empty"));
        }
        if s.name.chars().any(|c| c.is_whitespace() || c.is_control()) {
            return Err(bad("it contains whitespace or control characters"));
        }
        if RESERVED.contains(&s.name.as_str()) {
            return Err(bad("the name is reserved for positions, normals, colours or faces"));
        }
        if attributes.scalars[..k].iter().any(|o| o.name == s.name) {
            return Err(bad("two scalar fields have this name"));
        }
    }
    Ok(())
}

fn ascii_body(mut s: String, mesh: &TriMesh, a: &VertexAttributes) -> String {
    s.reserve(mesh.n_vertices() * (72 + 24 * a.scalars.len()) + mesh.n_triangles() * 24);
    for (v, p) in mesh.positions().iter().enumerate() {
        let mut values: Vec<f64> = p.iter().copied().collect();
        if let Some(n) = &a.normals {
            values.extend(n[v].iter());
        }
        for (i, x) in values.iter().enumerate() {
            if i > 0 {
                s.push(' ');
            }
            fmt_f64(&mut s, *x);
        }
        if let Some(c) = &a.colors {
            let [r, g, b, al] = c[v];
            let _ = write!(s, " {r} {g} {b} {al}");
        }
        for f in &a.scalars {
            s.push(' ');
            fmt_f64(&mut s, f.values[v]);
        }
        s.push('\n');
    }
    for [x, y, z] in mesh.triangles() {
        let _ = writeln!(s, "3 {x} {y} {z}");
    }
    s
}

fn binary_body(mut out: Vec<u8>, mesh: &TriMesh, a: &VertexAttributes, big: bool) -> Vec<u8> {
    let per_vertex = 24
        + a.normals.as_ref().map_or(0, |_| 24)
        + a.colors.as_ref().map_or(0, |_| 4)
        + 8 * a.scalars.len();
    out.reserve(mesh.n_vertices() * per_vertex + mesh.n_triangles() * 13);
    let f64_bytes = |x: f64| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    for (v, p) in mesh.positions().iter().enumerate() {
        for x in p.iter() {
            out.extend_from_slice(&f64_bytes(*x));
        }
        if let Some(n) = &a.normals {
            for x in n[v].iter() {
                out.extend_from_slice(&f64_bytes(*x));
            }
        }
        if let Some(c) = &a.colors {
            out.extend_from_slice(&c[v]);
        }
        for f in &a.scalars {
            out.extend_from_slice(&f64_bytes(f.values[v]));
        }
    }
    for t in mesh.triangles() {
        out.push(3);
        for &i in t {
            // Checked in `to_bytes`: every index fits in u32 (the header says `uint` above
            // i32::MAX).
            let i = i as u32;
            out.extend_from_slice(&if big { i.to_be_bytes() } else { i.to_le_bytes() });
        }
    }
    out
}
