//! The glTF container (GLB chunks) and buffer resolution: the GLB binary chunk, base64 `data:`
//! URIs, and relative `.bin` files next to the `.gltf` file. Buffers are loaded on first use.

use super::base64;
use crate::error::{Error, Location, Result};
use ::gltf::Document;
use ::gltf::buffer::Source;
use std::borrow::Cow;
use std::path::{Component, Path};

const JSON_CHUNK: u32 = 0x4E4F_534A;
const BIN_CHUNK: u32 = 0x004E_4942;

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Split a GLB file into its JSON chunk and optional binary chunk, checking every length.
pub(super) fn split_glb<'a>(bytes: &'a [u8], path: &Path) -> Result<(&'a [u8], Option<&'a [u8]>)> {
    let err = |at: usize, reason: String| Error::parse(path, Location::Byte(at as u64), reason);
    let (Some(version), Some(length)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(err(0, "truncated GLB header (12 bytes needed)".into()));
    };
    if version != 2 {
        return Err(err(4, format!("GLB version {version} is not supported (only 2)")));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(err(
            8,
            format!(
                "the header declares {length} bytes but the file has {} (truncated?)",
                bytes.len()
            ),
        ));
    }
    if length < 20 {
        return Err(err(
            8,
            format!("the header declares {length} bytes, too few for a JSON chunk"),
        ));
    }
    let bytes = &bytes[..length];
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at < length {
        let (Some(chunk_len), Some(kind)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(err(at, "truncated chunk header".into()));
        };
        let data_start = at + 8;
        let data_end = data_start
            .checked_add(chunk_len as usize)
            .filter(|&e| e <= length)
            .ok_or_else(|| {
                err(
                    at,
                    format!(
                        "chunk of {chunk_len} bytes runs past the end of the file ({length} bytes)"
                    ),
                )
            })?;
        let data = &bytes[data_start..data_end];
        match kind {
            JSON_CHUNK if json.is_none() && at == 12 => json = Some(data),
            _ if at == 12 => return Err(err(16, "the first GLB chunk must be JSON".into())),
            BIN_CHUNK if bin.is_none() => bin = Some(data),
            _ => {} // Unknown chunk types are ignored, as the specification says.
        }
        // Chunks start on 4-byte boundaries.
        at = data_end.next_multiple_of(4);
    }
    let json = json.ok_or_else(|| err(12, "no JSON chunk".into()))?;
    Ok((json, bin))
}

/// Lazily loaded buffer data of one document.
pub(super) struct Buffers<'a> {
    doc: &'a Document,
    blob: Option<&'a [u8]>,
    path: &'a Path,
    loaded: Vec<Option<Cow<'a, [u8]>>>,
    /// Total bytes of the file and every buffer loaded so far.
    pub total_bytes: usize,
}

impl<'a> Buffers<'a> {
    pub fn new(doc: &'a Document, blob: Option<&'a [u8]>, path: &'a Path, file_len: usize) -> Self {
        Buffers { doc, blob, path, loaded: vec![None; doc.buffers().len()], total_bytes: file_len }
    }

    /// The file being read (for messages).
    pub fn path(&self) -> &'a Path {
        self.path
    }

    /// The data of buffer `index`, truncated to its declared `byteLength`.
    pub fn get(&mut self, index: usize) -> Result<&[u8]> {
        if index >= self.loaded.len() {
            return Err(self.err(format!("buffer {index} does not exist")));
        }
        if self.loaded[index].is_none() {
            let data = self.load(index)?;
            self.total_bytes = self.total_bytes.saturating_add(data.len());
            self.loaded[index] = Some(data);
        }
        Ok(self.loaded[index].as_deref().unwrap_or(&[]))
    }

    fn err(&self, reason: String) -> Error {
        Error::parse(self.path, Location::File, reason)
    }

    fn load(&self, index: usize) -> Result<Cow<'a, [u8]>> {
        let Some(buffer) = self.doc.buffers().nth(index) else {
            return Err(self.err(format!("buffer {index} does not exist")));
        };
        let data: Cow<'a, [u8]> = match buffer.source() {
            Source::Bin => match self.blob {
                Some(b) => Cow::Borrowed(b),
                None => {
                    return Err(self.err(format!(
                        "buffer {index} has no uri and the file has no GLB binary chunk"
                    )));
                }
            },
            Source::Uri(uri) if uri.starts_with("data:") => {
                let Some((_, payload)) = uri.split_once(";base64,") else {
                    return Err(
                        self.err(format!("buffer {index}: only base64 data URIs are supported"))
                    );
                };
                let bytes = base64::decode(payload).ok_or_else(|| {
                    self.err(format!("buffer {index}: the data URI is not valid base64"))
                })?;
                Cow::Owned(bytes)
            }
            Source::Uri(uri) => Cow::Owned(self.load_file(index, uri)?),
        };
        let declared = buffer.length();
        if data.len() < declared {
            return Err(self.err(format!(
                "buffer {index} declares byteLength {declared} but holds only {} bytes",
                data.len()
            )));
        }
        Ok(match data {
            Cow::Borrowed(b) => Cow::Borrowed(&b[..declared]),
            Cow::Owned(mut v) => {
                v.truncate(declared);
                Cow::Owned(v)
            }
        })
    }

    /// A buffer in a file given by a relative URI (percent-decoded), next to the glTF file.
    fn load_file(&self, index: usize, uri: &str) -> Result<Vec<u8>> {
        let decoded = percent_decode(uri).ok_or_else(|| {
            self.err(format!("buffer {index}: malformed percent-encoding in uri {uri:?}"))
        })?;
        let rel = Path::new(&decoded);
        let has_scheme = uri.split_once(':').is_some_and(|(s, _)| !s.contains('/'));
        let escapes = decoded.starts_with(['/', '\\'])
            || rel.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir));
        if has_scheme || escapes {
            return Err(self.err(format!(
                "buffer {index}: uri {uri:?} is not a relative path inside the file's directory \
                 (only such paths and data: URIs are read)"
            )));
        }
        let dir = self.path.parent().unwrap_or(Path::new(""));
        crate::io::read_file(&dir.join(rel), self.path)
    }
}

/// Decode `%XX` escapes; `None` on a malformed escape or non-UTF-8 result.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b%2Fc.bin").unwrap(), "a b/c.bin");
        assert!(percent_decode("bad%2").is_none());
        assert!(percent_decode("bad%zz").is_none());
    }

    #[test]
    fn glb_chunks_are_checked() {
        let p = Path::new("t.glb");
        let mut b = b"glTF".to_vec();
        b.extend(2u32.to_le_bytes());
        b.extend(24u32.to_le_bytes());
        b.extend(4u32.to_le_bytes());
        b.extend(b"JSON{}  ");
        let (json, bin) = split_glb(&b, p).unwrap();
        assert_eq!(json, b"{}  ");
        assert!(bin.is_none());
        b[12] = 40; // JSON chunk longer than the file
        assert!(split_glb(&b, p).is_err());
    }
}
