//! Decoding accessors with every offset and length checked against the actual buffer data (the
//! `gltf` crate's own readers trust the document and can panic on hostile input).

use super::buffers::Buffers;
use crate::error::{Error, Location, Result};
use ::gltf::accessor::{Accessor, DataType, Dimensions};

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// The number of components of a vector/scalar accessor; matrices are refused.
pub(super) fn components(d: Dimensions) -> Option<usize> {
    match d {
        Dimensions::Scalar => Some(1),
        Dimensions::Vec2 => Some(2),
        Dimensions::Vec3 => Some(3),
        Dimensions::Vec4 => Some(4),
        Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4 => None,
    }
}

/// The largest value of an integer component type (the divisor of normalised values).
pub(super) fn int_max(t: DataType) -> f64 {
    match t {
        DataType::I8 => 127.0,
        DataType::U8 => 255.0,
        DataType::I16 => 32767.0,
        DataType::U16 => 65535.0,
        DataType::U32 => 4294967295.0,
        DataType::F32 => 1.0,
    }
}

/// The components of every element of `acc`, flattened, as `f64`; normalised integer accessors
/// are mapped to `[0, 1]` / `[-1, 1]` as the glTF specification says. `what` names the accessor's
/// use in messages.
pub(super) fn read(acc: &Accessor<'_>, buffers: &mut Buffers<'_>, what: &str) -> Result<Vec<f64>> {
    let path = buffers.path();
    let err = |reason: String| {
        Error::parse(path, Location::File, format!("accessor {} ({what}): {reason}", acc.index()))
    };
    if acc.sparse().is_some() {
        return Err(err("sparse accessors are not supported".into()));
    }
    let view = acc
        .view()
        .ok_or_else(|| err("no bufferView (zero-filled accessors are not supported)".into()))?;
    let dims = components(acc.dimensions())
        .ok_or_else(|| err("matrix accessors are not supported here".into()))?;
    let ty = acc.data_type();
    let comp = component_size(ty);
    let elem = comp * dims;
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        return Err(err(format!("byteStride {stride} is smaller than one element ({elem} bytes)")));
    }
    let count = acc.count();
    if count == 0 {
        return Ok(Vec::new());
    }
    let buffer_index = view.buffer().index();
    let data = buffers.get(buffer_index)?;
    let view_end = view.offset().checked_add(view.length()).filter(|&e| e <= data.len());
    let Some(view_end) = view_end else {
        return Err(err(format!(
            "bufferView {} (offset {}, length {}) runs past the end of buffer {buffer_index} ({} \
             bytes)",
            view.index(),
            view.offset(),
            view.length(),
            data.len()
        )));
    };
    let start = view.offset().checked_add(acc.offset());
    let end = (count - 1)
        .checked_mul(stride)
        .and_then(|s| s.checked_add(elem))
        .and_then(|s| start?.checked_add(s));
    let (Some(start), Some(end)) = (start, end) else {
        return Err(err(format!(
            "{count} elements at offset {} overflow the address space",
            acc.offset()
        )));
    };
    if end > view_end {
        return Err(err(format!(
            "{count} elements need bytes {start}..{end}, past the end of bufferView {} (which ends at byte {view_end})",
            view.index()
        )));
    }
    let norm = acc.normalized() && ty != DataType::F32;
    let mut out = Vec::with_capacity(count * dims);
    for k in 0..count {
        let base = start + k * stride;
        for c in 0..dims {
            let o = base + c * comp;
            let v = match ty {
                DataType::I8 => f64::from(data[o] as i8),
                DataType::U8 => f64::from(data[o]),
                DataType::I16 => f64::from(i16::from_le_bytes([data[o], data[o + 1]])),
                DataType::U16 => f64::from(u16::from_le_bytes([data[o], data[o + 1]])),
                DataType::U32 => {
                    f64::from(u32::from_le_bytes([data[o], data[o + 1], data[o + 2], data[o + 3]]))
                }
                DataType::F32 => {
                    f64::from(f32::from_le_bytes([data[o], data[o + 1], data[o + 2], data[o + 3]]))
                }
            };
            out.push(if norm { (v / int_max(ty)).max(-1.0) } else { v });
        }
    }
    Ok(out)
}

/// Vertex indices: a scalar accessor of unsigned integers, each below `n_vertices`.
pub(super) fn read_indices(
    acc: &Accessor<'_>,
    buffers: &mut Buffers<'_>,
    n_vertices: usize,
) -> Result<Vec<usize>> {
    let path = buffers.path();
    let err = |reason: String| {
        Error::parse(path, Location::File, format!("accessor {} (indices): {reason}", acc.index()))
    };
    if acc.dimensions() != Dimensions::Scalar
        || !matches!(acc.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
        || acc.normalized()
    {
        return Err(err("indices must be unsigned integer scalars".into()));
    }
    let values = read(acc, buffers, "indices")?;
    values
        .into_iter()
        .enumerate()
        .map(|(k, v)| {
            // Exact: the values are u8/u16/u32.
            let i = v as usize;
            if i < n_vertices {
                Ok(i)
            } else {
                Err(err(format!("index {k} is {i}, out of range ({n_vertices} vertices)")))
            }
        })
        .collect()
}
