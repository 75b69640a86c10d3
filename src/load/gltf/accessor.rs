//! Vertex attributes as floats, whatever their component type: 32-bit floats, or the integer
//! types of KHR_mesh_quantization (normalized: unsigned to 0–1, signed to −1–1 as the
//! specification's `max(c / (2^(n−1) − 1), −1)`; or not normalized: the integer's value).

use gltf::accessor::DataType;

/// One component at `bytes[at..]` of `kind`, as a float.
#[inline]
fn component(bytes: &[u8], at: usize, kind: DataType, normalized: bool) -> f32 {
    let b = |n: usize| &bytes[at..at + n];
    match (kind, normalized) {
        (DataType::F32, _) => f32::from_le_bytes(b(4).try_into().expect("4 bytes")),
        (DataType::I8, false) => f32::from(b(1)[0] as i8),
        (DataType::I8, true) => (f32::from(b(1)[0] as i8) / 127.0).max(-1.0),
        (DataType::U8, false) => f32::from(b(1)[0]),
        (DataType::U8, true) => f32::from(b(1)[0]) / 255.0,
        (DataType::I16, false) => f32::from(i16::from_le_bytes(b(2).try_into().expect("2 bytes"))),
        (DataType::I16, true) => (f32::from(i16::from_le_bytes(b(2).try_into().expect("2 bytes"))) / 32767.0).max(-1.0),
        (DataType::U16, false) => f32::from(u16::from_le_bytes(b(2).try_into().expect("2 bytes"))),
        (DataType::U16, true) => f32::from(u16::from_le_bytes(b(2).try_into().expect("2 bytes"))) / 65535.0,
        (DataType::U32, _) => u32::from_le_bytes(b(4).try_into().expect("4 bytes")) as f32,
    }
}

/// The elements of `accessor` (N = 2, 3 or 4 components each) as floats; `None` for a sparse
/// accessor of integer components (not read). Sparse float accessors go through the gltf
/// crate's reader. The accessor's bounds have been checked against its view and buffer.
pub(super) fn read_floats<const N: usize>(
    accessor: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
) -> Option<Vec<[f32; N]>>
where
    [f32; N]: gltf::accessor::Item,
{
    if accessor.sparse().is_some() || accessor.view().is_none() {
        if accessor.data_type() != DataType::F32 {
            return None;
        }
        let get = |b: gltf::Buffer| buffers.get(b.index()).map(|d| &d.0[..]);
        return Some(gltf::accessor::Iter::<[f32; N]>::new(accessor.clone(), get)?.collect());
    }
    let view = accessor.view()?;
    let bytes = &buffers.get(view.buffer().index())?.0[..];
    let size = accessor.data_type().size();
    let stride = view.stride().unwrap_or(accessor.size());
    let base = view.offset() + accessor.offset();
    let normalized = accessor.normalized();
    Some(
        (0..accessor.count())
            .map(|i| {
                std::array::from_fn(|k| {
                    component(bytes, base + i * stride + k * size, accessor.data_type(), normalized)
                })
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalized_integers_follow_the_specification() {
        let bytes = [0x81u8, 0x7f, 0xff, 0x00];
        assert_eq!(component(&bytes, 0, DataType::I8, true), -1.0, "−127/127");
        assert_eq!(component(&bytes, 1, DataType::I8, true), 1.0);
        assert_eq!(component(&bytes, 2, DataType::U8, true), 1.0);
        assert_eq!(component(&bytes, 2, DataType::I8, false), -1.0);
        let min = i16::MIN.to_le_bytes();
        assert_eq!(component(&min, 0, DataType::I16, true), -1.0, "−32768 clamps to −1");
        assert_eq!(component(&u16::MAX.to_le_bytes(), 0, DataType::U16, true), 1.0);
        assert_eq!(component(&300u16.to_le_bytes(), 0, DataType::U16, false), 300.0);
    }
}
