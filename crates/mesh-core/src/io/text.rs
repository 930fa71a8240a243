//! Helpers shared by the line-oriented text formats (OBJ, OFF, MSH, TetGen): UTF-8 decoding that
//! names the offending line, numbered lines with comments removed, and number parsing whose
//! errors name the line.

use crate::error::{Error, Location, Result};
use std::path::Path;
use std::str::SplitWhitespace;

/// Decode `bytes` as UTF-8 (dropping a leading byte-order mark); the error names the line of the
/// first invalid byte.
pub(crate) fn decode_utf8<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a str> {
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(s.strip_prefix('\u{feff}').unwrap_or(s)),
        Err(e) => {
            let offset = e.valid_up_to();
            let line = line_of_offset(bytes, offset);
            Err(Error::parse(
                path,
                Location::Line(line),
                format!(
                    "the file is not UTF-8 text (invalid byte at offset {offset}); is it a binary file?"
                ),
            ))
        }
    }
}

/// The 1-based line number of byte `offset`.
pub(crate) fn line_of_offset(bytes: &[u8], offset: usize) -> usize {
    bytes[..offset.min(bytes.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

/// One line of a text file: its 1-based number and its content (comment removed, trimmed).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line<'a> {
    /// 1-based line number.
    pub number: usize,
    /// Content without comment, trimmed.
    pub text: &'a str,
    path: &'a Path,
}

impl<'a> Line<'a> {
    /// A parse error at this line.
    pub fn err(&self, reason: impl Into<String>) -> Error {
        Error::parse(self.path, Location::Line(self.number), reason)
    }

    /// Whitespace-separated tokens.
    pub fn tokens(&self) -> SplitWhitespace<'a> {
        self.text.split_whitespace()
    }

    /// Parse a required floating-point token.
    pub fn f64(&self, tok: Option<&str>, what: &str) -> Result<f64> {
        let tok = tok.ok_or_else(|| self.err(format!("missing {what}")))?;
        tok.parse::<f64>().map_err(|_| self.err(format!("{what}: `{tok}` is not a number")))
    }

    /// Parse a required non-negative integer token.
    pub fn usize(&self, tok: Option<&str>, what: &str) -> Result<usize> {
        let tok = tok.ok_or_else(|| self.err(format!("missing {what}")))?;
        tok.parse::<usize>()
            .map_err(|_| self.err(format!("{what}: `{tok}` is not a non-negative integer")))
    }

    /// Parse a required integer token (any sign).
    pub fn i64(&self, tok: Option<&str>, what: &str) -> Result<i64> {
        let tok = tok.ok_or_else(|| self.err(format!("missing {what}")))?;
        tok.parse::<i64>().map_err(|_| self.err(format!("{what}: `{tok}` is not an integer")))
    }
}

/// Iterator over the non-blank lines of a text, with comments (from `comment` to the end of the
/// line) removed.
pub(crate) struct Lines<'a> {
    path: &'a Path,
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
    comment: Option<char>,
    last: usize,
}

impl<'a> Lines<'a> {
    /// Lines of `text`; `comment` starts a comment running to the end of the line.
    pub fn new(text: &'a str, path: &'a Path, comment: Option<char>) -> Self {
        Lines { path, inner: text.lines().enumerate(), comment, last: 0 }
    }

    /// The next non-blank line, or `None` at the end of the text.
    pub fn next_line(&mut self) -> Option<Line<'a>> {
        for (i, raw) in self.inner.by_ref() {
            self.last = i + 1;
            let content = match self.comment {
                Some(c) => raw.split(c).next().unwrap_or(""),
                None => raw,
            };
            let text = content.trim();
            if !text.is_empty() {
                return Some(Line { number: i + 1, text, path: self.path });
            }
        }
        None
    }

    /// The next non-blank line; at the end of the text, an error saying `what` was expected.
    pub fn expect_line(&mut self, what: &str) -> Result<Line<'a>> {
        match self.next_line() {
            Some(l) => Ok(l),
            None => Err(self.eof(what)),
        }
    }

    /// An "unexpected end of file" error naming the last line read.
    pub fn eof(&self, what: &str) -> Error {
        Error::parse(
            self.path,
            Location::Line(self.last.max(1)),
            format!("unexpected end of file: expected {what}"),
        )
    }
}

/// A capacity hint that never exceeds what `bytes` bytes could hold when each item takes at least
/// `min_item_bytes` bytes: declared counts are not trusted for allocation.
pub(crate) fn capacity(declared: usize, bytes: usize, min_item_bytes: usize) -> usize {
    declared.min(bytes / min_item_bytes.max(1))
}

/// Shortest decimal representation of `x` that parses back to exactly `x` (Rust's `{:?}`).
pub(crate) fn fmt_f64(out: &mut String, x: f64) {
    use std::fmt::Write;
    let _ = write!(out, "{x:?}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_skip_comments_and_blanks() {
        let p = Path::new("t.txt");
        let mut l = Lines::new("# c\n\n a b # x\r\nc\n", p, Some('#'));
        let a = l.next_line().unwrap();
        assert_eq!((a.number, a.text), (3, "a b"));
        let c = l.next_line().unwrap();
        assert_eq!((c.number, c.text), (4, "c"));
        assert!(l.next_line().is_none());
        assert!(l.expect_line("more").unwrap_err().to_string().contains("line 4"));
    }

    #[test]
    fn utf8_error_names_line() {
        let e = decode_utf8(b"ok\nok\n\xff\n", Path::new("x.obj")).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
    }

    #[test]
    fn f64_repr_round_trips() {
        for x in [0.1, -0.0, 1e-300, 1e300, 123_456_789.123_456_79, f64::MIN_POSITIVE, 5e-324] {
            let mut s = String::new();
            fmt_f64(&mut s, x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
    }
}
