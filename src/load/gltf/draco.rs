//! KHR_draco_mesh_compression: a primitive whose attributes and indices are one Draco stream
//! in a buffer view, decoded by the pure-Rust `draco-core` crate. The primitive's accessors
//! still describe each attribute (its type, and whether integers are normalized); the stream
//! holds the values, looked up by the unique id the extension maps each attribute name to.

use crate::error::{Error, Result};
use gltf::accessor::DataType;
use std::collections::HashMap;
use std::path::Path;

/// The extension's name.
pub(super) const EXTENSION: &str = "KHR_draco_mesh_compression";

/// A decoded primitive: attribute values by glTF name (`POSITION`, `TEXCOORD_0`...), each
/// `components` floats per vertex (normalized integers already scaled to 0–1 or −1–1), and the
/// triangles' vertex indices.
pub(super) struct DracoGeometry {
    pub(super) attributes: HashMap<String, Vec<f32>>,
    pub(super) indices: Vec<u32>,
}

impl DracoGeometry {
    /// `name`'s values as `N`-component vertices, or none when the stream does not have it.
    pub(super) fn vertices<const N: usize>(&self, name: &str) -> Vec<[f32; N]> {
        self.attributes
            .get(name)
            .map(|v| v.chunks_exact(N).map(|c| std::array::from_fn(|i| c[i])).collect())
            .unwrap_or_default()
    }
}

/// The scale that turns a normalized integer's value into 0–1 (unsigned) or −1–1 (signed).
fn normalization(data_type: DataType) -> Option<(f32, f32)> {
    Some(match data_type {
        DataType::U8 => (1.0 / 255.0, 0.0),
        DataType::U16 => (1.0 / 65535.0, 0.0),
        DataType::I8 => (1.0 / 127.0, -1.0),
        DataType::I16 => (1.0 / 32767.0, -1.0),
        _ => return None,
    })
}

/// Decodes `prim`'s Draco stream, or `None` when it has no KHR_draco_mesh_compression. At most
/// `max_vertices` points and faces are accepted (the same bound as an accessor's count).
pub(super) fn decode(
    path: &Path,
    document: &gltf::Document,
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    max_vertices: usize,
) -> Result<Option<DracoGeometry>> {
    let Some(ext) = prim.extension_value(EXTENSION) else {
        return Ok(None);
    };
    let fail = |why: String| Error::parse(path, format!("mesh primitive's {EXTENSION} data: {why}"));
    let view = ext
        .get("bufferView")
        .and_then(|v| v.as_u64())
        .and_then(|i| document.views().nth(i as usize))
        .ok_or_else(|| fail("no valid bufferView".into()))?;
    let bytes = buffers
        .get(view.buffer().index())
        .and_then(|b| b.0.get(view.offset()..view.offset().checked_add(view.length())?))
        .ok_or_else(|| fail(format!("buffer view {} is out of range", view.index())))?;
    let limits = draco_core::DecodeLimits::default()
        .with_max_points(max_vertices as u64)
        .with_max_faces(max_vertices as u64);
    let mut mesh = draco_core::Mesh::new();
    let decoded = super::super::catching_parser_panics(|| {
        draco_core::MeshDecoder::new().decode(
            &mut draco_core::DecoderBuffer::new(bytes).with_limits(limits),
            &mut mesh,
        )
    })
    .ok_or_else(|| fail("the decoder gave up".into()))?;
    decoded.map_err(|e| fail(format!("cannot decode: {e}")))?;
    let vertex_count = mesh.num_points();
    let ids = ext
        .get("attributes")
        .and_then(|a| a.as_object())
        .ok_or_else(|| fail("no attributes".into()))?;
    let mut attributes = HashMap::new();
    for (name, id) in ids {
        let id = id
            .as_u64()
            .ok_or_else(|| fail(format!("{name}'s id is not a number")))? as u32;
        let attribute = mesh
            .attribute_by_unique_id(id)
            .ok_or_else(|| fail(format!("{name}: no attribute with id {id} in the stream")))?;
        // The accessor says how many components and whether integers are normalized.
        let accessor = prim.attributes().find(|(s, _)| s.to_string() == *name).map(|(_, a)| a);
        let components = accessor
            .as_ref()
            .map_or(attribute.num_components() as usize, |a| a.dimensions().multiplicity());
        if let Some(a) = &accessor {
            if a.count() != vertex_count {
                return Err(fail(format!(
                    "{name}'s accessor has {} elements, the stream {vertex_count} vertices",
                    a.count()
                )));
            }
        }
        let mut values = attribute.read_f32s(vertex_count, components);
        let normalized = accessor.as_ref().is_some_and(|a| a.normalized());
        if let Some((scale, floor)) = normalization(attribute_data_type(attribute.data_type())).filter(|_| normalized) {
            for v in &mut values {
                *v = (*v * scale).max(floor);
            }
        }
        attributes.insert(name.clone(), values);
    }
    let indices: Vec<u32> = mesh.faces().as_flattened().iter().map(|p| p.0).collect();
    Ok(Some(DracoGeometry { attributes, indices }))
}

/// The glTF component type of a Draco data type (the integer types normalization applies to).
fn attribute_data_type(t: draco_core::DataType) -> DataType {
    match t {
        draco_core::DataType::Int8 => DataType::I8,
        draco_core::DataType::Uint8 => DataType::U8,
        draco_core::DataType::Int16 => DataType::I16,
        draco_core::DataType::Uint16 => DataType::U16,
        draco_core::DataType::Uint32 => DataType::U32,
        _ => DataType::F32,
    }
}

/// The gltf crate's validator requires every accessor without sparse data to have a buffer
/// view, but a Draco primitive's accessors have none (the stream holds their values). Such
/// accessors are pointed at their primitive's stream view, only so that the document
/// validates: they are never read.
pub(super) fn point_accessors_at_streams(json: &mut gltf::json::Root) {
    use gltf::json::Index;
    let mut assignments = Vec::new();
    for mesh in &json.meshes {
        for prim in &mesh.primitives {
            let view = prim
                .extensions
                .as_ref()
                .and_then(|e| e.others.get(EXTENSION))
                .and_then(|d| d.get("bufferView"))
                .and_then(|v| v.as_u64());
            let Some(view) = view else {
                continue;
            };
            let accessors = prim.attributes.values().chain(prim.indices.as_ref());
            assignments.extend(accessors.map(|a| (a.value(), view as u32)));
        }
    }
    for (accessor, view) in assignments {
        if let Some(a) = json.accessors.get_mut(accessor) {
            if a.buffer_view.is_none() && a.sparse.is_none() {
                a.buffer_view = Some(Index::new(view));
            }
        }
    }
}
