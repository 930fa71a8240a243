//! Reading the PLY body in any encoding through one [`Source`] interface.

use super::{Element, Header, Kind, Scalar, parse_header};
use crate::attributes::{ScalarField, VertexAttributes};
use crate::error::{Error, Location, Result};
use crate::io::text::line_of_offset;
use crate::io::{MeshFile, PlyEncoding, RawElements, RawMeshFile};
use crate::trimesh::Vec3;
use std::path::Path;

/// Parse a PLY file (see the [module documentation](super)) and validate the mesh. `path` is
/// used for error messages.
pub fn parse(bytes: &[u8], path: &Path) -> Result<MeshFile> {
    parse_raw(bytes, path)?.validate()
}

/// Parse a PLY file without validating the mesh (see [`RawMeshFile`]). `path` is used for error
/// messages and becomes [`RawMeshFile::path`].
pub fn parse_raw(bytes: &[u8], path: &Path) -> Result<RawMeshFile> {
    let header = parse_header(bytes, path)?;
    match header.encoding {
        PlyEncoding::Ascii => {
            let mut src = Ascii { bytes, pos: header.body_start, path };
            read_body(&header, &mut src, path)
        }
        enc => {
            let big = enc == PlyEncoding::BinaryBigEndian;
            let mut src = Binary { bytes, pos: header.body_start, big, path };
            read_body(&header, &mut src, path)
        }
    }
}

/// A stream of typed values: the ASCII tokens or the binary bytes of the body.
trait Source {
    /// A numeric value of type `ty` (exact: every PLY type fits in `f64`).
    fn value(&mut self, ty: Scalar) -> Result<f64>;
    /// An integer value of integer type `ty` (list counts and indices).
    fn integer(&mut self, ty: Scalar) -> Result<i64>;
    /// Skip `n` values of type `ty`.
    fn skip(&mut self, ty: Scalar, n: usize) -> Result<()>;
    /// The current position, for [`Source::err_at`].
    fn mark(&self) -> usize;
    /// An error at a position returned by [`Source::mark`].
    fn err_at(&self, mark: usize, reason: String) -> Error;
    /// Check that `count` items of element `el` can fit in the rest of the body.
    fn check_count(&self, el: &Element) -> Result<()>;
    /// Bytes left in the body (bounds what the remaining items can hold).
    fn remaining(&self) -> usize;
    /// Check that a list of `len` items of type `item` can fit in the rest of the body.
    fn check_list(&self, mark: usize, len: usize, item: Scalar) -> Result<()>;
}

/// Read a list length at the current position and check it against the remaining data.
fn list_len<S: Source>(src: &mut S, count: Scalar, item: Scalar, what: &str) -> Result<usize> {
    let m = src.mark();
    let len = src.integer(count)?;
    let len = usize::try_from(len)
        .map_err(|_| src.err_at(m, format!("{what}: negative list length {len}")))?;
    src.check_list(m, len, item)?;
    Ok(len)
}

/// The capacity to reserve for `el`'s items: its count, capped by what the rest of the file
/// could hold.
fn capacity(el: &Element, remaining: usize) -> usize {
    el.count.min(remaining / el.min_binary_size().max(1))
}

fn read_body<S: Source>(header: &Header, src: &mut S, path: &Path) -> Result<RawMeshFile> {
    let Some(n_vertices) = header.elements.iter().find(|e| e.name == "vertex").map(|e| e.count)
    else {
        return Err(Error::parse(
            path,
            Location::Line(header.lines),
            "the file has no `vertex` element",
        ));
    };
    if !header.elements.iter().any(|e| e.name == "face") {
        return Err(Error::parse(
            path,
            Location::Line(header.lines),
            "the file has no `face` element (point clouds are not supported)",
        ));
    }
    let mut vertices = None;
    let mut triangles = Vec::new();
    for el in &header.elements {
        src.check_count(el)?;
        match el.name.as_str() {
            "vertex" => vertices = Some(read_vertices(el, src, path)?),
            "face" => triangles = read_faces(el, src, n_vertices, path)?,
            _ => skip_element(el, src)?,
        }
    }
    let (positions, attributes) = vertices.unwrap_or_default();
    Ok(RawMeshFile {
        positions,
        elements: RawElements::Triangles(triangles),
        attributes,
        path: path.to_path_buf(),
    })
}

fn skip_element<S: Source>(el: &Element, src: &mut S) -> Result<()> {
    if el.props.is_empty() {
        return Ok(());
    }
    for _ in 0..el.count {
        for p in &el.props {
            match p.kind {
                Kind::Scalar(t) => src.skip(t, 1)?,
                Kind::List { count, item } => {
                    let n = list_len(src, count, item, &format!("element `{}`", el.name))?;
                    src.skip(item, n)?;
                }
            }
        }
    }
    Ok(())
}

/// What a vertex property is used for.
#[derive(Clone, Copy)]
enum Role {
    Position(usize),
    Normal(usize),
    Color(usize, Scalar),
    Field(usize),
    Skip,
}

type Vertices = (Vec<Vec3>, VertexAttributes);

fn read_vertices<S: Source>(el: &Element, src: &mut S, path: &Path) -> Result<Vertices> {
    let scalar = |name: &str| {
        el.props.iter().find(|p| p.name == name).and_then(|p| match p.kind {
            Kind::Scalar(t) => Some(t),
            Kind::List { .. } => None,
        })
    };
    for axis in ["x", "y", "z"] {
        if scalar(axis).is_none() {
            return Err(Error::parse(
                path,
                Location::Line(el.line),
                format!("element `vertex` has no scalar property `{axis}`"),
            ));
        }
    }
    let has_normals = ["nx", "ny", "nz"].iter().all(|n| scalar(n).is_some());
    let has_colors = ["red", "green", "blue"].iter().all(|n| scalar(n).is_some());
    let mut names = Vec::new();
    let roles: Vec<Role> = el
        .props
        .iter()
        .map(|p| match (p.kind.clone(), p.name.as_str()) {
            (Kind::List { .. }, _) => Role::Skip,
            (Kind::Scalar(_), "x") => Role::Position(0),
            (Kind::Scalar(_), "y") => Role::Position(1),
            (Kind::Scalar(_), "z") => Role::Position(2),
            (Kind::Scalar(_), "nx") if has_normals => Role::Normal(0),
            (Kind::Scalar(_), "ny") if has_normals => Role::Normal(1),
            (Kind::Scalar(_), "nz") if has_normals => Role::Normal(2),
            (Kind::Scalar(t), "red") if has_colors => Role::Color(0, t),
            (Kind::Scalar(t), "green") if has_colors => Role::Color(1, t),
            (Kind::Scalar(t), "blue") if has_colors => Role::Color(2, t),
            (Kind::Scalar(t), "alpha") if has_colors => Role::Color(3, t),
            (Kind::Scalar(_), name) => {
                names.push(name.to_string());
                Role::Field(names.len() - 1)
            }
        })
        .collect();
    let cap = capacity(el, src.remaining());
    let mut positions = Vec::with_capacity(cap);
    let mut normals = Vec::with_capacity(if has_normals { cap } else { 0 });
    let mut colors = Vec::with_capacity(if has_colors { cap } else { 0 });
    let mut fields: Vec<Vec<f64>> = names.iter().map(|_| Vec::with_capacity(cap)).collect();
    for _ in 0..el.count {
        let mut p = Vec3::zeros();
        let mut n = Vec3::zeros();
        let mut c = [0u8, 0, 0, 255];
        for (prop, role) in el.props.iter().zip(&roles) {
            match (*role, &prop.kind) {
                (Role::Skip, Kind::List { count, item }) => {
                    let len =
                        list_len(src, *count, *item, &format!("vertex property `{}`", prop.name))?;
                    src.skip(*item, len)?;
                }
                (Role::Skip, Kind::Scalar(t)) => src.skip(*t, 1)?,
                (role, Kind::Scalar(t)) => {
                    let v = src.value(*t)?;
                    match role {
                        Role::Position(k) => p[k] = v,
                        Role::Normal(k) => n[k] = v,
                        Role::Color(k, t) => c[k] = color_channel(v, t),
                        Role::Field(k) => fields[k].push(v),
                        Role::Skip => {}
                    }
                }
                (_, Kind::List { .. }) => unreachable!("list properties always have Role::Skip"),
            }
        }
        positions.push(p);
        if has_normals {
            normals.push(n);
        }
        if has_colors {
            colors.push(c);
        }
    }
    let attributes = VertexAttributes {
        normals: has_normals.then_some(normals),
        colors: has_colors.then_some(colors),
        scalars: names
            .into_iter()
            .zip(fields)
            .map(|(name, values)| ScalarField { name, values })
            .collect(),
    };
    Ok((positions, attributes))
}

/// An 8-bit colour channel from a value of type `t`.
fn color_channel(v: f64, t: Scalar) -> u8 {
    let scaled = match t {
        Scalar::F32 | Scalar::F64 => v * 255.0,
        Scalar::U16 | Scalar::I16 => v / 257.0,
        _ => v,
    };
    // Saturating float-to-int cast: NaN becomes 0.
    scaled.round().clamp(0.0, 255.0) as u8
}

fn read_faces<S: Source>(
    el: &Element,
    src: &mut S,
    n_vertices: usize,
    path: &Path,
) -> Result<Vec<[usize; 3]>> {
    let list = el.props.iter().position(|p| {
        (p.name == "vertex_indices" || p.name == "vertex_index")
            && matches!(p.kind, Kind::List { .. })
    });
    let Some(list) = list else {
        return Err(Error::parse(
            path,
            Location::Line(el.line),
            "element `face` has no list property `vertex_indices`",
        ));
    };
    if let Kind::List { item, .. } = el.props[list].kind
        && !item.is_integer()
    {
        return Err(Error::parse(
            path,
            Location::Line(el.line),
            "face vertex indices must have an integer type",
        ));
    }
    let mut triangles = Vec::with_capacity(capacity(el, src.remaining()));
    let mut poly = Vec::new();
    for f in 0..el.count {
        let start = src.mark();
        for (k, prop) in el.props.iter().enumerate() {
            match prop.kind {
                Kind::Scalar(t) => src.skip(t, 1)?,
                Kind::List { count, item } if k != list => {
                    let len = list_len(src, count, item, "a face list property")?;
                    src.skip(item, len)?;
                }
                Kind::List { count, item } => {
                    let m = src.mark();
                    let len = src.integer(count)?;
                    let len = usize::try_from(len).ok().filter(|&l| l >= 3).ok_or_else(|| {
                        src.err_at(
                            start,
                            format!("face {f} has {len} vertices; a face needs at least 3"),
                        )
                    })?;
                    src.check_list(m, len, item)?;
                    poly.clear();
                    for _ in 0..len {
                        let i = src.integer(item)?;
                        match usize::try_from(i) {
                            Ok(i) if i < n_vertices => poly.push(i),
                            _ => {
                                return Err(src.err_at(
                                    start,
                                    format!("face {f}: vertex index {i} is out of range ({n_vertices} vertices)"),
                                ));
                            }
                        }
                    }
                    for j in 1..poly.len() - 1 {
                        triangles.push([poly[0], poly[j], poly[j + 1]]);
                    }
                }
            }
        }
    }
    Ok(triangles)
}

/// Binary body: values read at increasing byte offsets.
struct Binary<'a> {
    bytes: &'a [u8],
    pos: usize,
    big: bool,
    path: &'a Path,
}

impl<'a> Binary<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let left = self.bytes.len() - self.pos;
        if n > left {
            return Err(self.err_at(
                self.pos,
                format!(
                    "unexpected end of data: {n} more bytes needed, {left} left (truncated file?)"
                ),
            ));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N]> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        if self.big {
            a.reverse();
        }
        Ok(a)
    }
}

impl Source for Binary<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64> {
        Ok(match ty {
            Scalar::I8 => f64::from(i8::from_le_bytes(self.array()?)),
            Scalar::U8 => f64::from(u8::from_le_bytes(self.array()?)),
            Scalar::I16 => f64::from(i16::from_le_bytes(self.array()?)),
            Scalar::U16 => f64::from(u16::from_le_bytes(self.array()?)),
            Scalar::I32 => f64::from(i32::from_le_bytes(self.array()?)),
            Scalar::U32 => f64::from(u32::from_le_bytes(self.array()?)),
            Scalar::F32 => f64::from(f32::from_le_bytes(self.array()?)),
            Scalar::F64 => f64::from_le_bytes(self.array()?),
        })
    }

    fn integer(&mut self, ty: Scalar) -> Result<i64> {
        let m = self.pos;
        if !ty.is_integer() {
            return Err(self.err_at(m, "a list count or index has a floating-point type".into()));
        }
        // Every integer type is exact in f64.
        Ok(self.value(ty)? as i64)
    }

    fn skip(&mut self, ty: Scalar, n: usize) -> Result<()> {
        let bytes = n.saturating_mul(ty.size());
        self.take(bytes).map(|_| ())
    }

    fn mark(&self) -> usize {
        self.pos
    }

    fn err_at(&self, mark: usize, reason: String) -> Error {
        Error::parse(self.path, Location::Byte(mark as u64), reason)
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn check_list(&self, mark: usize, len: usize, item: Scalar) -> Result<()> {
        let left = self.remaining();
        match len.checked_mul(item.size()) {
            Some(need) if need <= left => Ok(()),
            _ => Err(self.err_at(
                mark,
                format!("a list of {len} values does not fit in the {left} bytes left"),
            )),
        }
    }

    fn check_count(&self, el: &Element) -> Result<()> {
        let left = self.bytes.len() - self.pos;
        let min = el.min_binary_size();
        match el.count.checked_mul(min) {
            Some(need) if need <= left => Ok(()),
            _ => Err(self.err_at(
                self.pos,
                format!(
                    "element `{}` (header line {}) declares {} items of at least {min} bytes each, \
                     but only {left} bytes of data remain",
                    el.name, el.line, el.count
                ),
            )),
        }
    }
}

/// ASCII body: whitespace-separated tokens.
struct Ascii<'a> {
    bytes: &'a [u8],
    pos: usize,
    path: &'a Path,
}

impl<'a> Ascii<'a> {
    fn token(&mut self) -> Result<&'a str> {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(self
                .err_at(start, "unexpected end of data (truncated file or wrong counts?)".into()));
        }
        std::str::from_utf8(&self.bytes[start..self.pos])
            .map_err(|_| self.err_at(start, "the ASCII body contains non-text bytes".into()))
    }
}

impl Source for Ascii<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64> {
        let start = self.pos;
        let t = self.token()?;
        if ty.is_integer()
            && let Ok(i) = t.parse::<i64>()
        {
            return Ok(i as f64);
        }
        t.parse::<f64>().map_err(|_| self.err_at(start, format!("`{t}` is not a number")))
    }

    fn integer(&mut self, ty: Scalar) -> Result<i64> {
        let start = self.pos;
        if !ty.is_integer() {
            return Err(
                self.err_at(start, "a list count or index has a floating-point type".into())
            );
        }
        let t = self.token()?;
        t.parse::<i64>().map_err(|_| self.err_at(start, format!("`{t}` is not an integer")))
    }

    fn skip(&mut self, _ty: Scalar, n: usize) -> Result<()> {
        for _ in 0..n {
            self.token()?;
        }
        Ok(())
    }

    fn mark(&self) -> usize {
        self.pos
    }

    fn err_at(&self, mark: usize, reason: String) -> Error {
        // Skip the whitespace before the token so the line is the token's own.
        let mut m = mark;
        while m < self.bytes.len() && self.bytes[m].is_ascii_whitespace() {
            m += 1;
        }
        if m == self.bytes.len() {
            m = mark;
        }
        Error::parse(self.path, Location::Line(line_of_offset(self.bytes, m)), reason)
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn check_list(&self, mark: usize, len: usize, _item: Scalar) -> Result<()> {
        let left = self.remaining();
        if len <= left / 2 + 1 {
            Ok(())
        } else {
            Err(self.err_at(
                mark,
                format!("a list of {len} values does not fit in the {left} bytes left"),
            ))
        }
    }

    fn check_count(&self, el: &Element) -> Result<()> {
        // Every item with a property takes at least one token and one separator.
        let left = self.bytes.len() - self.pos;
        if el.props.is_empty() || el.count <= left / 2 + 1 {
            return Ok(());
        }
        Err(self.err_at(
            self.pos,
            format!(
                "element `{}` (header line {}) declares {} items, but only {left} bytes of data remain",
                el.name, el.line, el.count
            ),
        ))
    }
}
