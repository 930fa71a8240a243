//! Stanford PLY, in all three encodings (`ascii`, `binary_little_endian`,
//! `binary_big_endian`).
//!
//! Reading: element `vertex` needs scalar properties `x`, `y`, `z` (any numeric type); `nx ny nz`
//! become normals; `red green blue [alpha]` become colours (8-bit integers as is, 16-bit integers
//! scaled, floats read as `[0, 1]`); every other scalar vertex property becomes a
//! [`ScalarField`](crate::ScalarField) of that name. Element `face` needs a list property
//! `vertex_indices` (or `vertex_index`) of integers; polygons are fan-triangulated from their first
//! corner (correct for convex polygons). Any other element and property, list properties included,
//! is skipped. Errors name the header line, the body line (ASCII) or the byte offset (binary), and
//! declared counts are checked against the data actually present before anything is allocated.
//! Negative and out-of-range face indices are parse errors; degenerate faces and non-finite
//! coordinates are rejected only when the mesh is validated ([`parse`], not [`parse_raw`]).
//!
//! Writing: positions, normals and scalar fields as `double` (so a round trip is bit-exact),
//! colours as `uchar red green blue alpha`, faces as `list uchar int vertex_indices` (`uint` above
//! 2³¹ vertices).

mod read;
mod write;

pub use read::{parse, parse_raw};
pub use write::to_bytes;

use super::PlyEncoding;
use crate::error::{Error, Location, Result};
use std::path::Path;

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// A property: a scalar, or a list with a count type and an item type.
#[derive(Clone, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
    /// Header line declaring the element.
    line: usize,
}

impl Element {
    /// The fewest bytes one item takes in a binary encoding (lists counted as empty).
    fn min_binary_size(&self) -> usize {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => s.size(),
                Kind::List { count, .. } => count.size(),
            })
            .sum()
    }
}

#[derive(Debug)]
struct Header {
    encoding: PlyEncoding,
    elements: Vec<Element>,
    /// Offset of the first body byte.
    body_start: usize,
    /// Number of header lines (the body starts on the next line).
    lines: usize,
}

/// Parse the header; the body starts right after the `end_header` line.
fn parse_header(bytes: &[u8], path: &Path) -> Result<Header> {
    let err = |line: usize, reason: String| Error::parse(path, Location::Line(line), reason);
    let mut pos = 0;
    let mut line_no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    if bytes.is_empty() {
        return Err(err(1, "the file is empty".into()));
    }
    loop {
        if pos >= bytes.len() {
            return Err(err(
                line_no.max(1),
                "the header has no `end_header` line (truncated file?)".into(),
            ));
        }
        let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| pos + i);
        line_no += 1;
        let raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        let Ok(line) = std::str::from_utf8(raw) else {
            return Err(err(
                line_no,
                "the PLY header is not text (binary data before `end_header`?)".into(),
            ));
        };
        let line = line.trim_end_matches('\r');
        let mut tok = line.split_whitespace();
        let keyword = tok.next();
        if line_no == 1 {
            if line.trim() != "ply" {
                return Err(err(1, "not a PLY file: the first line must be `ply`".into()));
            }
            continue;
        }
        match keyword {
            None | Some("comment") | Some("obj_info") => {}
            Some("format") => {
                let enc = match tok.next() {
                    Some("ascii") => PlyEncoding::Ascii,
                    Some("binary_little_endian") => PlyEncoding::BinaryLittleEndian,
                    Some("binary_big_endian") => PlyEncoding::BinaryBigEndian,
                    other => {
                        return Err(err(
                            line_no,
                            format!("unknown PLY format {:?}", other.unwrap_or("")),
                        ));
                    }
                };
                if tok.next() != Some("1.0") {
                    return Err(err(line_no, "unsupported PLY version (expected 1.0)".into()));
                }
                if encoding.replace(enc).is_some() {
                    return Err(err(line_no, "a second `format` line".into()));
                }
            }
            Some("element") => {
                let (Some(name), Some(count), None) = (tok.next(), tok.next(), tok.next()) else {
                    return Err(err(line_no, "expected `element NAME COUNT`".into()));
                };
                let count: usize = count.parse().map_err(|_| {
                    err(
                        line_no,
                        format!("element `{name}`: count `{count}` is not a non-negative integer"),
                    )
                })?;
                if elements.iter().any(|e| e.name == name) {
                    return Err(err(line_no, format!("element `{name}` is declared twice")));
                }
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                    line: line_no,
                });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(err(line_no, "a property before any element".into()));
                };
                let words: Vec<&str> = tok.collect();
                let ty = |s: &str| {
                    Scalar::parse(s)
                        .ok_or_else(|| err(line_no, format!("unknown property type `{s}`")))
                };
                let (kind, name) = match words.as_slice() {
                    ["list", c, i, name] => {
                        let (count, item) = (ty(c)?, ty(i)?);
                        if !count.is_integer() {
                            return Err(err(
                                line_no,
                                format!("list `{name}`: the count type must be an integer type"),
                            ));
                        }
                        (Kind::List { count, item }, *name)
                    }
                    [t, name] => (Kind::Scalar(ty(t)?), *name),
                    _ => {
                        return Err(err(
                            line_no,
                            "expected `property TYPE NAME` or `property list COUNT ITEM NAME`"
                                .into(),
                        ));
                    }
                };
                if el.props.iter().any(|p| p.name == name) {
                    return Err(err(
                        line_no,
                        format!("element `{}`: property `{name}` is declared twice", el.name),
                    ));
                }
                el.props.push(Property { name: name.to_string(), kind });
            }
            Some("end_header") => break,
            Some(other) => return Err(err(line_no, format!("unknown header keyword `{other}`"))),
        }
    }
    let Some(encoding) = encoding else {
        return Err(err(2, "the header has no `format` line".into()));
    };
    Ok(Header { encoding, elements, body_start: pos, lines: line_no })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_errors_name_lines() {
        let p = Path::new("h.ply");
        let e =
            parse_header(b"ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", p).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e =
            parse_header(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n", p).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = parse_header(b"ply\nformat ascii 1.0\nelement vertex 3\n", p).unwrap_err();
        assert!(e.to_string().contains("end_header"), "{e}");
        let h =
            parse_header(b"ply\r\nformat binary_big_endian 1.0\r\nend_header\r\nXYZ", p).unwrap();
        assert_eq!(h.body_start, 47);
        assert_eq!(h.encoding, PlyEncoding::BinaryBigEndian);
    }
}
