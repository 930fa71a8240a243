//! MatrixMarket (`.mtx`) coordinate format, read and write, so that our matrices can be compared
//! with scipy (`scipy.io.mmread`), MATLAB, Octave, Julia or any other tool.
//!
//! Written files use `%%MatrixMarket matrix coordinate real general` with every stored entry,
//! 1-based indices and shortest round-trip decimal values (reading back is bit-exact). Reading
//! accepts `real`, `integer` and `pattern` fields and `general`, `symmetric` and
//! `skew-symmetric` symmetry (the stored triangle is mirrored).

use crate::error::{Error, Location, Result};
use crate::sparse::{SparseMatrix, from_triplets, to_triplets};
use faer::sparse::Triplet;
use std::fmt::Write as _;
use std::path::Path;

/// Render a sparse matrix as MatrixMarket text.
pub fn to_mtx_string(m: &SparseMatrix) -> String {
    let t = to_triplets(m);
    let mut s = String::with_capacity(32 * t.len() + 64);
    s.push_str("%%MatrixMarket matrix coordinate real general\n% written by modal (mesh-core)\n");
    let _ = writeln!(s, "{} {} {}", m.nrows(), m.ncols(), t.len());
    for x in t {
        let _ = writeln!(s, "{} {} {:?}", x.row + 1, x.col + 1, x.val);
    }
    s
}

/// Write a sparse matrix to `path` atomically (temporary file, then rename).
pub fn write_mtx(path: &Path, m: &SparseMatrix) -> Result<()> {
    crate::io::write_atomic(path, to_mtx_string(m).as_bytes())
}

/// Read a MatrixMarket coordinate file.
pub fn read_mtx(path: &Path) -> Result<SparseMatrix> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io { path: path.into(), source })?;
    parse_mtx(&bytes, path)
}

#[derive(Clone, Copy, PartialEq)]
enum Field {
    Real,
    Pattern,
}

#[derive(Clone, Copy, PartialEq)]
enum Symmetry {
    General,
    Symmetric,
    Skew,
}

/// Parse MatrixMarket text; `path` is used in error messages only.
pub fn parse_mtx(bytes: &[u8], path: &Path) -> Result<SparseMatrix> {
    let err = |line: usize, reason: String| Error::parse(path, Location::Line(line), reason);
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        err(line, "not valid UTF-8 text".into())
    })?;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (_, header) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    let h: Vec<String> = header.split_whitespace().map(|w| w.to_ascii_lowercase()).collect();
    if h.len() != 5 || h[0] != "%%matrixmarket" || h[1] != "matrix" {
        return Err(err(
            1,
            format!(
                "expected `%%MatrixMarket matrix coordinate <field> <symmetry>`, found `{header}`"
            ),
        ));
    }
    if h[2] != "coordinate" {
        return Err(err(1, format!("only the coordinate format is supported, not `{}`", h[2])));
    }
    let field = match h[3].as_str() {
        "real" | "integer" | "double" => Field::Real,
        "pattern" => Field::Pattern,
        other => {
            return Err(err(
                1,
                format!("unsupported field `{other}` (complex matrices are not supported)"),
            ));
        }
    };
    let symmetry = match h[4].as_str() {
        "general" => Symmetry::General,
        "symmetric" => Symmetry::Symmetric,
        "skew-symmetric" => Symmetry::Skew,
        other => return Err(err(1, format!("unsupported symmetry `{other}`"))),
    };
    let mut data = lines.filter(|(_, l)| !l.trim_start().starts_with('%') && !l.trim().is_empty());
    let (sl, size) =
        data.next().ok_or_else(|| err(1, "missing the size line `rows cols entries`".into()))?;
    let dims: Vec<usize> = size
        .split_whitespace()
        .map(|w| w.parse::<usize>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            err(sl, format!("size line must be three non-negative integers, found `{size}`"))
        })?;
    if dims.len() != 3 {
        return Err(err(
            sl,
            format!("size line must be three non-negative integers, found `{size}`"),
        ));
    }
    let (nr, nc, nnz) = (dims[0], dims[1], dims[2]);
    // The compressed-column layout allocates one pointer per column: refuse a column count that
    // the file size cannot justify (a hostile header), while allowing many empty columns.
    let max_cols = 16 * bytes.len() + (1 << 20);
    if nc > max_cols {
        return Err(err(
            sl,
            format!("{nc} columns is implausible for a {}-byte file", bytes.len()),
        ));
    }
    // Never trust a declared count for allocation: every entry needs at least 4 bytes of text.
    let mut trips = Vec::with_capacity(nnz.min(bytes.len() / 4));
    for (ln, line) in data {
        let w: Vec<&str> = line.split_whitespace().collect();
        let want = if field == Field::Pattern { 2 } else { 3 };
        if w.len() != want {
            return Err(err(ln, format!("expected {want} fields, found {}", w.len())));
        }
        let idx = |s: &str, n: usize, what: &str| -> Result<usize> {
            let v: usize = s
                .parse()
                .map_err(|_| err(ln, format!("{what} index `{s}` is not a positive integer")))?;
            if v == 0 || v > n {
                return Err(err(ln, format!("{what} index {v} is outside 1..={n}")));
            }
            Ok(v - 1)
        };
        let i = idx(w[0], nr, "row")?;
        let j = idx(w[1], nc, "column")?;
        let v: f64 = if field == Field::Pattern {
            1.0
        } else {
            w[2].parse().map_err(|_| err(ln, format!("value `{}` is not a number", w[2])))?
        };
        if !v.is_finite() {
            return Err(err(ln, format!("value {v} is not finite")));
        }
        trips.push(Triplet::new(i, j, v));
        if i != j {
            match symmetry {
                Symmetry::General => {}
                Symmetry::Symmetric => trips.push(Triplet::new(j, i, v)),
                Symmetry::Skew => trips.push(Triplet::new(j, i, -v)),
            }
        }
    }
    let entries = match symmetry {
        Symmetry::General => trips.len(),
        _ => trips.iter().filter(|t| t.row >= t.col).count(),
    };
    if entries != nnz {
        return Err(Error::parse(
            path,
            Location::File,
            format!("the size line declares {nnz} entries but {entries} were found"),
        ));
    }
    from_triplets(nr, nc, &trips)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sparse::symmetry_error;

    #[test]
    fn round_trip_is_bit_exact() {
        let t = [
            Triplet::new(0, 0, 0.1 + 0.2),
            Triplet::new(2, 1, -1e-300),
            Triplet::new(1, 2, std::f64::consts::PI),
        ];
        let m = from_triplets(3, 3, &t).unwrap();
        let s = to_mtx_string(&m);
        let r = parse_mtx(s.as_bytes(), Path::new("x.mtx")).unwrap();
        let key = |m: &SparseMatrix| {
            to_triplets(m).into_iter().map(|t| (t.row, t.col, t.val.to_bits())).collect::<Vec<_>>()
        };
        assert_eq!(key(&m), key(&r));
    }

    #[test]
    fn symmetric_storage_is_mirrored() {
        let s = "%%MatrixMarket matrix coordinate real symmetric\n% c\n2 2 2\n1 1 4\n2 1 -1\n";
        let m = parse_mtx(s.as_bytes(), Path::new("s.mtx")).unwrap();
        assert_eq!(m.compute_nnz(), 3);
        assert_eq!(symmetry_error(&m), 0.0);
    }

    #[test]
    fn errors_name_the_line() {
        let s = "%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1.0\n";
        let e = parse_mtx(s.as_bytes(), Path::new("bad.mtx")).unwrap_err().to_string();
        assert!(e.contains("bad.mtx") && e.contains("line 3"), "{e}");
        let s = "%%MatrixMarket matrix coordinate real general\n2 2 5\n1 1 1.0\n";
        assert!(parse_mtx(s.as_bytes(), Path::new("c.mtx")).is_err());
        let s =
            "%%MatrixMarket matrix coordinate real general\n99999999999 99999999999 99999999999\n";
        assert!(parse_mtx(s.as_bytes(), Path::new("huge.mtx")).is_err());
        assert!(parse_mtx(&[0xff, 0xfe, 0x00], Path::new("bin.mtx")).is_err());
    }
}
