//! EXT_meshopt_compression: buffer views stored compressed by meshoptimizer, decoded (with
//! their filters) into the buffer they stand for, which the file leaves empty (a `fallback`
//! buffer without data) or fills with uncompressed data readers without the extension use.

use crate::error::{Error, Result};
use std::path::Path;

/// The extension's name.
pub(super) const EXTENSION: &str = "EXT_meshopt_compression";

/// Whether buffer `b` is a placeholder for decoded data (`"fallback": true`, no bytes of its own).
pub(super) fn is_fallback(b: &gltf::Buffer) -> bool {
    b.extension_value(EXTENSION)
        .and_then(|e| e.get("fallback"))
        .and_then(|f| f.as_bool())
        .unwrap_or(false)
}

/// One compressed view, as the extension describes it.
struct Compressed {
    buffer: usize,
    offset: usize,
    length: usize,
    stride: usize,
    count: usize,
    mode: String,
    filter: String,
}

fn describe(path: &Path, view: &gltf::buffer::View) -> Result<Option<Compressed>> {
    let Some(ext) = view.extension_value(EXTENSION) else {
        return Ok(None);
    };
    let bad = |what: &str| Error::parse(path, format!("bufferView {}: {EXTENSION} {what}", view.index()));
    let number = |key: &str| ext.get(key).and_then(|v| v.as_u64()).map(|v| v as usize);
    let text = |key: &str, default: &str| ext.get(key).and_then(|v| v.as_str()).unwrap_or(default).to_string();
    Ok(Some(Compressed {
        buffer: number("buffer").ok_or_else(|| bad("has no buffer"))?,
        offset: number("byteOffset").unwrap_or(0),
        length: number("byteLength").ok_or_else(|| bad("has no byteLength"))?,
        stride: number("byteStride").ok_or_else(|| bad("has no byteStride"))?,
        count: number("count").ok_or_else(|| bad("has no count"))?,
        mode: text("mode", "ATTRIBUTES"),
        filter: text("filter", "NONE"),
    }))
}

/// Decodes `count` vertices of `stride` bytes (a multiple of 4, at most 128).
fn decode_vertices(encoded: &[u8], count: usize, stride: usize) -> std::result::Result<Vec<u8>, String> {
    macro_rules! by_words {
        ($($n:literal)*) => {
            match stride / 4 {
                $($n if stride.is_multiple_of(4) => meshopt::decode_vertex_buffer::<[u32; $n]>(encoded, count)
                    .map(|v| bytemuck::cast_slice(&v).to_vec())
                    .map_err(|e| e.to_string()),)*
                _ => Err(format!("byteStride {stride} is not a multiple of 4 up to 128")),
            }
        };
    }
    by_words!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32)
}

/// Decodes a vertex stream and applies its filter, giving the view's bytes.
fn decode_attributes(encoded: &[u8], c: &Compressed) -> std::result::Result<Vec<u8>, String> {
    let (count, stride) = (c.count, c.stride);
    match (c.filter.as_str(), stride) {
        ("NONE", _) => decode_vertices(encoded, count, stride),
        ("OCTAHEDRAL", 4) => {
            let mut v = meshopt::decode_vertex_buffer::<[i8; 4]>(encoded, count).map_err(|e| e.to_string())?;
            meshopt::decode_filter_oct(&mut v);
            Ok(bytemuck::cast_slice(&v).to_vec())
        }
        ("OCTAHEDRAL", 8) => {
            let mut v = meshopt::decode_vertex_buffer::<[i16; 4]>(encoded, count).map_err(|e| e.to_string())?;
            meshopt::decode_filter_oct(&mut v);
            Ok(bytemuck::cast_slice(&v).to_vec())
        }
        ("QUATERNION", 8) => {
            let mut v = meshopt::decode_vertex_buffer::<[i16; 4]>(encoded, count).map_err(|e| e.to_string())?;
            meshopt::decode_filter_quat(&mut v);
            Ok(bytemuck::cast_slice(&v).to_vec())
        }
        ("EXPONENTIAL", s) if s.is_multiple_of(4) => {
            macro_rules! exp {
                ($($n:literal)*) => {
                    match s / 4 {
                        $($n => {
                            let mut v = meshopt::decode_vertex_buffer::<[u32; $n]>(encoded, count)
                                .map_err(|e| e.to_string())?;
                            meshopt::decode_filter_exp(&mut v);
                            Ok(bytemuck::cast_slice(&v).to_vec())
                        })*
                        _ => Err(format!("EXPONENTIAL filter with byteStride {s}")),
                    }
                };
            }
            exp!(1 2 3 4 5 6 7 8)
        }
        (filter, s) => Err(format!("filter {filter} with byteStride {s} is not defined")),
    }
}

/// Decodes an index stream (`TRIANGLES` or `INDICES`) of 2- or 4-byte indices.
fn decode_indices(encoded: &[u8], c: &Compressed) -> std::result::Result<Vec<u8>, String> {
    let triangles = c.mode == "TRIANGLES";
    if triangles && !c.count.is_multiple_of(3) {
        return Err(format!("TRIANGLES count {} is not a multiple of 3", c.count));
    }
    let e = |e: meshopt::Error| e.to_string();
    match (c.stride, triangles) {
        (2, true) => meshopt::decode_index_buffer::<u16>(encoded, c.count)
            .map(|v| bytemuck::cast_slice(&v).to_vec())
            .map_err(e),
        (4, true) => meshopt::decode_index_buffer::<u32>(encoded, c.count)
            .map(|v| bytemuck::cast_slice(&v).to_vec())
            .map_err(e),
        (2, false) => meshopt::decode_index_sequence::<u16>(encoded, c.count)
            .map(|v| bytemuck::cast_slice(&v).to_vec())
            .map_err(e),
        (4, false) => meshopt::decode_index_sequence::<u32>(encoded, c.count)
            .map(|v| bytemuck::cast_slice(&v).to_vec())
            .map_err(e),
        (s, _) => Err(format!("index byteStride {s} is not 2 or 4")),
    }
}

/// Decodes every compressed view of `document` into the buffer it stands for.
pub(super) fn decode_views(path: &Path, document: &gltf::Document, buffers: &mut [gltf::buffer::Data]) -> Result<()> {
    for view in document.views() {
        let Some(c) = describe(path, &view)? else {
            continue;
        };
        let bad = |m: String| Error::parse(path, format!("bufferView {}: {EXTENSION}: {m}", view.index()));
        let size = c.count.checked_mul(c.stride).filter(|&n| n == view.length());
        if size.is_none() {
            return Err(bad(format!(
                "count {} × byteStride {} is not the view's byteLength {}",
                c.count,
                c.stride,
                view.length()
            )));
        }
        let encoded = buffers
            .get(c.buffer)
            .and_then(|b| b.0.get(c.offset..c.offset.checked_add(c.length)?))
            .ok_or_else(|| bad("the compressed bytes lie outside their buffer".into()))?
            .to_vec();
        let decoded = match c.mode.as_str() {
            "ATTRIBUTES" => decode_attributes(&encoded, &c),
            "TRIANGLES" | "INDICES" => decode_indices(&encoded, &c),
            other => Err(format!("mode {other} is not defined")),
        }
        .map_err(bad)?;
        let target = buffers
            .get_mut(view.buffer().index())
            .and_then(|b| b.0.get_mut(view.offset()..view.offset() + view.length()))
            .ok_or_else(|| bad("the view lies outside its buffer".into()))?;
        target.copy_from_slice(&decoded);
    }
    Ok(())
}
