//! The binary messages of the editor (docs/editor.md, "The wire protocol"): the mesh with its
//! morph targets, sent once, and the frames, sent at every edit. Little-endian, f32 values
//! (what WebGL draws), u32 counts and indices, an 8-byte magic each.

use crate::session::Frames;
use mesh_core::Vec3;
use spacetime::Elements;

/// Magic of the mesh message.
pub const MESH_MAGIC: &[u8; 8] = b"MODALMS1";
/// Magic of the frames message.
pub const FRAMES_MAGIC: &[u8; 8] = b"MODALFR1";

fn u32s(out: &mut Vec<u8>, values: impl IntoIterator<Item = usize>) {
    for v in values {
        out.extend_from_slice(&(v as u32).to_le_bytes());
    }
}

fn points(out: &mut Vec<u8>, p: &[Vec3]) {
    for v in p {
        for c in [v.x, v.y, v.z] {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
}

/// `GET /api/mesh`: magic, `N`, `E`, `P`, `K`, base `N×3` f32, indices `E×P` u32, targets
/// `K×N×3` f32.
pub fn mesh(base: &[Vec3], elements: &Elements, targets: &[Vec<Vec3>]) -> Vec<u8> {
    let (count, per, flat): (usize, usize, Vec<usize>) = match elements {
        Elements::Triangles(t) => (t.len(), 3, t.iter().flatten().copied().collect()),
        Elements::Segments(s) => (s.len(), 2, s.iter().flatten().copied().collect()),
    };
    let mut out = Vec::with_capacity(24 + 12 * base.len() * (1 + targets.len()) + 4 * flat.len());
    out.extend_from_slice(MESH_MAGIC);
    u32s(&mut out, [base.len(), count, per, targets.len()]);
    points(&mut out, base);
    u32s(&mut out, flat);
    for t in targets {
        points(&mut out, t);
    }
    out
}

/// The frames message: magic, `F`, `W`, serial, 0, start and end (f64), times `F` f32, values
/// `F×W` f32.
pub fn frames(frames: &Frames, serial: u32, start: f64, end: f64) -> Vec<u8> {
    let mut out = Vec::with_capacity(40 + 4 * (frames.times.len() + frames.values.len()));
    out.extend_from_slice(FRAMES_MAGIC);
    u32s(&mut out, [frames.times.len(), frames.width]);
    out.extend_from_slice(&serial.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&start.to_le_bytes());
    out.extend_from_slice(&end.to_le_bytes());
    for &t in &frames.times {
        out.extend_from_slice(&(t as f32).to_le_bytes());
    }
    for &v in &frames.values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_have_the_documented_layout() {
        let base = [Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0), Vec3::new(0.0, 0.0, 1.0)];
        let targets = vec![vec![Vec3::new(0.5, 0.0, 0.0); 3]];
        let m = mesh(&base, &Elements::Triangles(vec![[0, 1, 2]]), &targets);
        assert_eq!(&m[..8], MESH_MAGIC);
        assert_eq!(m.len(), 8 + 16 + 36 + 12 + 36);
        assert_eq!(u32::from_le_bytes(m[8..12].try_into().unwrap()), 3);
        assert_eq!(u32::from_le_bytes(m[20..24].try_into().unwrap()), 1);
        assert_eq!(f32::from_le_bytes(m[24 + 12..24 + 16].try_into().unwrap()), 4.0);
        assert_eq!(u32::from_le_bytes(m[60 + 8..60 + 12].try_into().unwrap()), 2);
        assert_eq!(f32::from_le_bytes(m[72..76].try_into().unwrap()), 0.5);
        let f = Frames { times: vec![0.0, 0.5], values: vec![1.0, 2.0], width: 1 };
        let b = frames(&f, 7, 0.0, 0.5);
        assert_eq!(&b[..8], FRAMES_MAGIC);
        assert_eq!(b.len(), 40 + 8 + 8);
        assert_eq!(u32::from_le_bytes(b[16..20].try_into().unwrap()), 7);
        assert_eq!(f64::from_le_bytes(b[32..40].try_into().unwrap()), 0.5);
        assert_eq!(f32::from_le_bytes(b[52..56].try_into().unwrap()), 2.0);
    }
}
