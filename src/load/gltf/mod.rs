//! glTF 2.0 (`.gltf` with external or embedded buffers, `.glb`) through the gltf crate.
//!
//! Each glTF mesh becomes one rayme [`Mesh`] (its primitives in order); each node with a mesh
//! becomes an [`Instance`] with the node's world transform, so a mesh used by several nodes is
//! stored once. Cameras (perspective) and KHR_lights_punctual lights are converted to world space.
//!
//! Annotations are read from `extras`: on materials `castShadow` (bool), `reflectiveColor`
//! (`[r,g,b]` or a number) and `refractiveIndex` (number); on nodes `castShadow`.

mod accessor;
mod draco;
mod instancing;
mod material;
mod meshopt;

use super::primitive::{PrimitiveBuilder, VertexStreams};
use super::{LoadBudget, LoadOptions};
use crate::camera::CameraSpec;
use crate::error::{Error, Result};
use crate::files::{self, FileRole};
use crate::scene::{Instance, Light, LightKind, LoadStats, Material, Mesh, Primitive, Scene};
use glam::{Mat4, Vec2, Vec3, Vec4};
use gltf::mesh::Mode;
use std::path::Path;

/// Most elements accepted in one accessor (checked before anything is read or allocated).
const MAX_ACCESSOR_COUNT: usize = 1 << 28;

/// Deepest node hierarchy accepted; deeper (or cyclic) graphs are rejected as malformed.
const MAX_NODE_DEPTH: usize = 256;

/// Loads a `.gltf` or `.glb` file with default options.
pub fn load_gltf(path: &Path) -> Result<Scene> {
    load_gltf_with(path, &LoadOptions::default())
}

/// Loads a `.gltf` or `.glb` file: its buffers read to their declared lengths, its files
/// checked against the asset roots, buffers and textures claimed against the memory limit.
pub fn load_gltf_with(path: &Path, options: &LoadOptions) -> Result<Scene> {
    let mut budget = LoadBudget::new(path, options.max_memory);
    budget.claim("the scene file", files::check_regular(path, FileRole::Scene)?)?;
    let bytes = files::read(path, FileRole::Scene)?;
    let gltf = parse(path, &bytes)?;
    drop(bytes);
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    let document = gltf.document;
    let mut warnings = Vec::new();
    let mut buffers = read_buffers(path, &document, gltf.blob, base, options, &mut budget, &mut warnings)?;
    if document.extensions_used().any(|e| e == meshopt::EXTENSION) {
        meshopt::decode_views(path, &document, &mut buffers)?;
    }

    let mut stats = LoadStats::default();
    let textures = material::load_textures(&document, &buffers, base, options, &mut budget, &mut warnings)?;
    let mut materials: Vec<Material> = document
        .materials()
        .map(|m| material::convert_material(path, &m, &textures))
        .collect::<Result<_>>()?;
    let default_material = materials.len() as u32;
    materials.push(Material::default());

    // Primitives convert in parallel (each is independent); errors and counts are taken in
    // file order, so the first bad primitive is the one reported.
    let primitives: Vec<(usize, gltf::Primitive)> = document
        .meshes()
        .flat_map(|mesh| mesh.primitives().map(move |prim| (mesh.index(), prim)))
        .collect();
    let converted: Vec<Result<(Option<Primitive>, LoadStats)>> = {
        use rayon::prelude::*;
        primitives
            .par_iter()
            .map(|(_, prim)| {
                let mut counts = LoadStats::default();
                let p = convert_primitive(path, &document, prim, &buffers, default_material, &mut counts)?;
                Ok((p, counts))
            })
            .collect()
    };
    let mut meshes: Vec<Mesh> = document
        .meshes()
        .map(|mesh| Mesh {
            name: mesh.name().unwrap_or_default().to_string(),
            primitives: Vec::new(),
        })
        .collect();
    for ((mesh, _), result) in primitives.iter().zip(converted) {
        let (prim, counts) = result?;
        stats.add(&counts);
        meshes[*mesh].primitives.extend(prim);
    }

    let mut scene = Scene {
        source: path.to_path_buf(),
        meshes,
        materials,
        textures: textures.textures,
        stats,
        warnings,
        ..Scene::default()
    };
    let root = match options.gltf_scene {
        Some(i) => Some(document.scenes().nth(i).ok_or_else(|| {
            Error::parse(
                path,
                format!("has no scene {i} (it has {}, numbered from 0)", document.scenes().len()),
            )
        })?),
        None => document.default_scene().or_else(|| document.scenes().next()),
    };
    if let Some(root) = root {
        let mut walk = NodeWalk {
            path,
            document: &document,
            buffers: &buffers,
            budget: &mut budget,
            stack: Vec::new(),
        };
        for node in root.nodes() {
            visit_node(&mut walk, &node, Mat4::IDENTITY, &mut scene)?;
        }
    }
    if written_by_blender(&document) || photometric_by_magnitude(&scene) {
        for light in &mut scene.lights {
            light.diffuse *= BLENDER_PHOTOMETRIC_SCALE;
            light.specular *= BLENDER_PHOTOMETRIC_SCALE;
        }
    }
    Ok(scene)
}

/// Extensions rayme reads itself (the gltf crate's validation refuses files that require them).
const OWN_EXTENSIONS: &[&str] = &[
    meshopt::EXTENSION,
    instancing::EXTENSION,
    draco::EXTENSION,
    "KHR_mesh_quantization",
    "KHR_materials_clearcoat",
];

/// Extensions the gltf crate lets through (texture sources it leaves to the reader) that
/// rayme cannot decode.
const UNREADABLE_EXTENSIONS: &[&str] = &["KHR_texture_basisu", "MSFT_texture_dds"];

/// The error for a file that requires an extension rayme cannot read, naming them.
fn check_required(path: &Path, document: &gltf::Document) -> Result<()> {
    let unsupported: Vec<&str> = document
        .extensions_required()
        .filter(|e| {
            UNREADABLE_EXTENSIONS.contains(e)
                || !(gltf::json::extensions::ENABLED_EXTENSIONS.contains(e) || OWN_EXTENSIONS.contains(e))
        })
        .collect();
    if unsupported.is_empty() {
        return Ok(());
    }
    Err(Error::parse(
        path,
        format!(
            "requires the glTF extension{} {}, which rayme cannot read",
            if unsupported.len() > 1 { "s" } else { "" },
            unsupported.join(", ")
        ),
    ))
}

/// Parses and validates a glTF document. A file that requires extensions neither the gltf crate
/// nor rayme reads is an error naming them; one that requires only extensions rayme reads itself
/// is validated without those requirements.
fn parse(path: &Path, bytes: &[u8]) -> Result<gltf::Gltf> {
    // The gltf crate's validator can panic on some malformed documents: that is an error too.
    let validated = super::catching_parser_panics(|| gltf::Gltf::from_slice(bytes))
        .ok_or_else(|| Error::parse(path, "malformed glTF (the parser gave up)"))?;
    let error = match validated {
        Ok(g) => {
            check_required(path, &g.document)?;
            return Ok(g);
        }
        Err(e) => Error::parse(path, format!("malformed glTF: {e}")),
    };
    let Some(raw) =
        super::catching_parser_panics(|| gltf::Gltf::from_slice_without_validation(bytes)).and_then(|r| r.ok())
    else {
        return Err(error);
    };
    check_required(path, &raw.document)?;
    let required: Vec<String> = raw.document.extensions_required().map(str::to_string).collect();
    if !required.iter().any(|e| OWN_EXTENSIONS.contains(&e.as_str())) {
        return Err(error);
    }
    let mut json = raw.document.into_json();
    json.extensions_required
        .retain(|e| !OWN_EXTENSIONS.contains(&e.as_str()));
    draco::point_accessors_at_streams(&mut json);
    let document = super::catching_parser_panics(|| gltf::Document::from_json(json))
        .ok_or_else(|| Error::parse(path, "malformed glTF (the parser gave up)"))?
        .map_err(|e| Error::parse(path, format!("malformed glTF: {e}")))?;
    Ok(gltf::Gltf {
        document,
        blob: raw.blob,
    })
}

/// What the walk over the node graph reads from and keeps.
struct NodeWalk<'a> {
    path: &'a Path,
    document: &'a gltf::Document,
    buffers: &'a [gltf::buffer::Data],
    budget: &'a mut LoadBudget,
    /// The nodes from the root to the current one (to refuse cycles).
    stack: Vec<usize>,
}

fn visit_node(walk: &mut NodeWalk, node: &gltf::Node, parent: Mat4, scene: &mut Scene) -> Result<()> {
    let path = walk.path;
    if walk.stack.contains(&node.index()) || walk.stack.len() >= MAX_NODE_DEPTH {
        return Err(Error::parse(
            path,
            format!(
                "node graph is cyclic or deeper than {MAX_NODE_DEPTH} at node {}",
                node.index()
            ),
        ));
    }
    let local = Mat4::from_cols_array_2d(&node.transform().matrix());
    let world = parent * local;
    if !world.is_finite() {
        return Err(Error::parse(
            path,
            format!("node {} has a non-finite transform", node.index()),
        ));
    }
    let name = node.name().unwrap_or_default().to_string();
    if let Some(mesh) = node.mesh() {
        let mut instance = Instance::new(name.clone(), mesh.index() as u32, world);
        instance.cast_shadow = material::extras_bool(node.extras(), "castShadow");
        match instancing::instance_transforms(path, walk.document, node, walk.buffers)? {
            None => scene.instances.push(instance),
            Some(locals) => {
                let bytes = (locals.len() * std::mem::size_of::<Instance>()) as u64;
                walk.budget.claim("its EXT_mesh_gpu_instancing instances", bytes)?;
                scene.instances.reserve(locals.len());
                for local in locals {
                    scene.instances.push(Instance {
                        object_to_world: world * local,
                        ..instance.clone()
                    });
                }
            }
        }
    }
    if let Some(camera) = node.camera() {
        if let gltf::camera::Projection::Perspective(p) = camera.projection() {
            let eye = world.transform_point3(Vec3::ZERO);
            let forward = world.transform_vector3(-Vec3::Z).normalize_or_zero();
            let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
            let spec = CameraSpec {
                eye,
                target: eye + forward,
                up,
                vfov_deg: p.yfov().to_degrees(),
                aperture_radius: 0.0,
                focus_distance: None,
            };
            if spec.validate().is_ok() {
                scene.cameras.push(spec);
            }
        }
    }
    if let Some(light) = node.light() {
        let light = convert_light(&light, &world, &name);
        super::settings::validate_light_size(&light)
            .map_err(|why| Error::parse(path, format!("light of node {}: {why}", node.index())))?;
        scene.lights.push(light);
    }
    walk.stack.push(node.index());
    for child in node.children() {
        visit_node(walk, &child, world, scene)?;
    }
    walk.stack.pop();
    Ok(())
}

/// Reads every buffer to exactly its `byteLength`: the `.glb` binary chunk, a data URI, or a
/// file next to the glTF (checked against the asset roots, never read past its length). The
/// declared lengths are claimed against the memory limit before anything is read.
fn read_buffers(
    path: &Path,
    document: &gltf::Document,
    mut blob: Option<Vec<u8>>,
    base: &Path,
    options: &LoadOptions,
    budget: &mut LoadBudget,
    warnings: &mut Vec<String>,
) -> Result<Vec<gltf::buffer::Data>> {
    let declared: u64 = document.buffers().map(|b| b.length() as u64).sum();
    budget.claim("its buffers' byteLengths", declared)?;
    let mut buffers = Vec::with_capacity(document.buffers().len());
    for buffer in document.buffers() {
        let length = buffer.length();
        let mut bytes = match buffer.source() {
            // Stands for decoded EXT_meshopt_compression data: filled in below.
            _ if meshopt::is_fallback(&buffer) => vec![0u8; length],
            gltf::buffer::Source::Bin => {
                let data = blob.take().ok_or_else(|| {
                    Error::parse(
                        path,
                        format!("buffer {} refers to a binary chunk the file lacks", buffer.index()),
                    )
                })?;
                if data.len() < length {
                    return Err(Error::parse(
                        path,
                        format!(
                            "the binary chunk holds {} bytes, fewer than buffer {}'s byteLength of {length}",
                            data.len(),
                            buffer.index()
                        ),
                    ));
                }
                data
            }
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let data =
                    decode_data_uri(uri).map_err(|m| Error::parse(path, format!("buffer {}: {m}", buffer.index())))?;
                if data.len() < length {
                    return Err(Error::parse(
                        path,
                        format!(
                            "buffer {}'s data URI holds {} bytes, fewer than its byteLength of {length}",
                            buffer.index(),
                            data.len()
                        ),
                    ));
                }
                data
            }
            gltf::buffer::Source::Uri(uri) => {
                let file = base.join(files::percent_decode(uri));
                options.asset_roots.check(&file)?;
                let read = files::read_buffer(&file, length as u64).map_err(|e| match e {
                    // A missing buffer: name the glTF that needs it too.
                    Error::Io { .. } => Error::parse(path, format!("buffer {}: {e}", buffer.index())),
                    refused => refused,
                })?;
                if read.extra_bytes > 0 {
                    warnings.push(format!(
                        "{}: {} bytes past buffer {}'s byteLength of {length} are ignored",
                        file.display(),
                        read.extra_bytes,
                        buffer.index()
                    ));
                }
                read.bytes
            }
        };
        bytes.truncate(length);
        // The gltf crate's readers expect buffers padded to a multiple of four.
        bytes.resize(length.next_multiple_of(4), 0);
        buffers.push(gltf::buffer::Data(bytes));
    }
    Ok(buffers)
}

/// The bytes of a base64 `data:` URI.
fn decode_data_uri(uri: &str) -> std::result::Result<Vec<u8>, String> {
    let data = uri
        .strip_prefix("data:")
        .and_then(|rest| rest.split_once(";base64,"))
        .map(|(_, d)| d)
        .ok_or("data URI is not base64")?;
    base64::decode(data).map_err(|e| format!("bad base64 data: {e}"))
}

/// Checks that every element of an accessor lies inside its buffer view and buffer, so reading it
/// cannot go out of bounds.
fn check_accessor(path: &Path, accessor: &gltf::Accessor, buffers: &[gltf::buffer::Data]) -> Result<()> {
    // Sparse accessors (no buffer view) are materialised element by element: bound them too.
    if accessor.count() > MAX_ACCESSOR_COUNT {
        return Err(Error::parse(
            path,
            format!(
                "accessor {} has {} elements, more than the {MAX_ACCESSOR_COUNT} accepted",
                accessor.index(),
                accessor.count()
            ),
        ));
    }
    // glTF requires at least one element; the gltf crate's reader computes `count - 1`.
    if accessor.count() == 0 {
        return Err(Error::parse(
            path,
            format!(
                "accessor {} has no elements (glTF requires a count of at least 1)",
                accessor.index()
            ),
        ));
    }
    let Some(view) = accessor.view() else {
        return Ok(());
    };
    let elem = accessor.size();
    let stride = view.stride().unwrap_or(elem);
    let count = accessor.count();
    // Checked: an absurd count must fail here, before anything is allocated for it.
    let needed = stride
        .checked_mul(count - 1)
        .and_then(|n| n.checked_add(accessor.offset() + elem));
    let Some(needed) = needed else {
        return Err(Error::parse(
            path,
            format!("accessor {} has an absurd element count {count}", accessor.index()),
        ));
    };
    let buffer_len = buffers.get(view.buffer().index()).map_or(0, |b| b.len());
    if needed > view.length() || view.offset() + view.length() > buffer_len {
        return Err(Error::parse(
            path,
            format!(
                "accessor {} reaches past the end of its buffer view or buffer",
                accessor.index()
            ),
        ));
    }
    Ok(())
}

/// An attribute's elements as floats (none when the primitive lacks it); a sparse accessor
/// of integer components is an error naming `name`.
fn read_attribute<const N: usize>(
    path: &Path,
    accessor: Option<gltf::Accessor>,
    buffers: &[gltf::buffer::Data],
    name: &str,
) -> Result<Vec<[f32; N]>>
where
    [f32; N]: gltf::accessor::Item,
{
    let Some(a) = accessor else {
        return Ok(Vec::new());
    };
    accessor::read_floats::<N>(&a, buffers).ok_or_else(|| {
        Error::parse(
            path,
            format!(
                "the {name} accessor {} is sparse with integer components (not read)",
                a.index()
            ),
        )
    })
}

/// The vertex attributes and indices (`None`: not indexed) of a primitive stored in accessors.
fn read_streams(
    path: &Path,
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
) -> Result<(VertexStreams, Option<Vec<u32>>)> {
    use gltf::mesh::Semantic;
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let position_accessor = prim
        .get(&Semantic::Positions)
        .ok_or_else(|| Error::parse(path, "a mesh primitive has no POSITION attribute"))?;
    let read3 = |a, name| -> Result<Vec<Vec3>> {
        Ok(read_attribute::<3>(path, a, buffers, name)?
            .into_iter()
            .map(Vec3::from_array)
            .collect())
    };
    let read2 = |a, name| -> Result<Vec<Vec2>> {
        Ok(read_attribute::<2>(path, a, buffers, name)?
            .into_iter()
            .map(Vec2::from_array)
            .collect())
    };
    let streams = VertexStreams {
        positions: read3(Some(position_accessor), "POSITION")?,
        normals: read3(prim.get(&Semantic::Normals), "NORMAL")?,
        uvs: read2(prim.get(&Semantic::TexCoords(0)), "TEXCOORD")?,
        uvs1: read2(prim.get(&Semantic::TexCoords(1)), "TEXCOORD")?,
        colors: reader
            .read_colors(0)
            .map(|c| c.into_rgba_f32().map(Vec4::from_array).collect())
            .unwrap_or_default(),
        tangents: read_attribute::<4>(path, prim.get(&Semantic::Tangents), buffers, "TANGENT")?
            .into_iter()
            .map(Vec4::from_array)
            .collect(),
    };
    Ok((streams, reader.read_indices().map(|i| i.into_u32().collect())))
}

/// The vertex attributes and indices of a Draco-compressed primitive.
fn draco_streams(prim: &gltf::Primitive, d: &draco::DracoGeometry) -> (VertexStreams, Option<Vec<u32>>) {
    use gltf::accessor::Dimensions;
    use gltf::mesh::Semantic;
    let colors = match prim.get(&Semantic::Colors(0)).map(|a| a.dimensions()) {
        Some(Dimensions::Vec3) => d
            .vertices::<3>("COLOR_0")
            .into_iter()
            .map(|c| Vec4::new(c[0], c[1], c[2], 1.0))
            .collect(),
        _ => d.vertices::<4>("COLOR_0").into_iter().map(Vec4::from_array).collect(),
    };
    let streams = VertexStreams {
        positions: d.vertices::<3>("POSITION").into_iter().map(Vec3::from_array).collect(),
        normals: d.vertices::<3>("NORMAL").into_iter().map(Vec3::from_array).collect(),
        uvs: d
            .vertices::<2>("TEXCOORD_0")
            .into_iter()
            .map(Vec2::from_array)
            .collect(),
        uvs1: d
            .vertices::<2>("TEXCOORD_1")
            .into_iter()
            .map(Vec2::from_array)
            .collect(),
        colors,
        tangents: d.vertices::<4>("TANGENT").into_iter().map(Vec4::from_array).collect(),
    };
    (streams, Some(d.indices.clone()))
}

/// Checks that every attribute accessor has a type rayme reads for its semantic, and the index
/// accessor unsigned integers. A Draco primitive's accessors hold no data of their own (the
/// stream does), so only their types are checked.
fn check_primitive_accessors(path: &Path, prim: &gltf::Primitive, buffers: &[gltf::buffer::Data]) -> Result<()> {
    use gltf::accessor::{DataType, Dimensions};
    use gltf::mesh::Semantic;
    let kind = |a: &gltf::Accessor| (a.dimensions(), a.data_type());
    let is_draco = prim.extension_value(draco::EXTENSION).is_some();
    for (semantic, accessor) in prim.attributes() {
        if !is_draco {
            check_accessor(path, &accessor, buffers)?;
        }
        let ok = match semantic {
            // KHR_mesh_quantization's integer types besides floats.
            Semantic::Positions => matches!(
                kind(&accessor),
                (
                    Dimensions::Vec3,
                    DataType::F32 | DataType::I8 | DataType::U8 | DataType::I16 | DataType::U16
                )
            ),
            Semantic::Normals => matches!(
                (kind(&accessor), accessor.normalized()),
                ((Dimensions::Vec3, DataType::F32), _) | ((Dimensions::Vec3, DataType::I8 | DataType::I16), true)
            ),
            Semantic::TexCoords(_) => {
                matches!(
                    kind(&accessor),
                    (
                        Dimensions::Vec2,
                        DataType::F32 | DataType::I8 | DataType::U8 | DataType::I16 | DataType::U16
                    )
                )
            }
            Semantic::Colors(_) => matches!(
                kind(&accessor),
                (
                    Dimensions::Vec3 | Dimensions::Vec4,
                    DataType::F32 | DataType::U8 | DataType::U16
                )
            ),
            Semantic::Tangents => matches!(
                (kind(&accessor), accessor.normalized()),
                ((Dimensions::Vec4, DataType::F32), _) | ((Dimensions::Vec4, DataType::I8 | DataType::I16), true)
            ),
            _ => true, // not read
        };
        if !ok {
            return Err(Error::parse(
                path,
                format!("accessor {} has the wrong type for {semantic:?}", accessor.index()),
            ));
        }
    }
    if let Some(indices) = prim.indices() {
        if !is_draco {
            check_accessor(path, &indices, buffers)?;
        }
        if !matches!(
            kind(&indices),
            (Dimensions::Scalar, DataType::U8 | DataType::U16 | DataType::U32)
        ) {
            return Err(Error::parse(
                path,
                format!("index accessor {} is not unsigned integers", indices.index()),
            ));
        }
    }
    Ok(())
}

fn convert_primitive(
    path: &Path,
    document: &gltf::Document,
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    default_material: u32,
    stats: &mut LoadStats,
) -> Result<Option<Primitive>> {
    check_primitive_accessors(path, prim, buffers)?;
    let (streams, indices) = match draco::decode(path, document, prim, buffers, MAX_ACCESSOR_COUNT)? {
        Some(d) => draco_streams(prim, &d),
        None => read_streams(path, prim, buffers)?,
    };
    if streams.positions.is_empty() {
        return Err(Error::parse(path, "a mesh primitive has no POSITION values"));
    }
    let mut builder = PrimitiveBuilder::new(path, streams)?;
    let indices: Vec<u32> = indices.unwrap_or_else(|| (0..builder.vertex_count() as u32).collect());
    let triangle = |i: usize| -> [u32; 3] {
        match prim.mode() {
            Mode::TriangleStrip if i % 2 == 1 => [indices[i - 1], indices[i - 2], indices[i]],
            Mode::TriangleStrip => [indices[i - 2], indices[i - 1], indices[i]],
            Mode::TriangleFan => [indices[0], indices[i - 1], indices[i]],
            _ => [indices[3 * i], indices[3 * i + 1], indices[3 * i + 2]],
        }
    };
    let corners: Box<dyn Iterator<Item = [u32; 3]>> = match prim.mode() {
        Mode::Triangles => Box::new((0..indices.len() / 3).map(triangle)),
        Mode::TriangleStrip | Mode::TriangleFan => Box::new((2..indices.len()).map(triangle)),
        _ => {
            // Points and lines have no area to hit.
            stats.skipped_short_faces += indices.len();
            return Ok(None);
        }
    };
    for tri in corners {
        builder.triangle(tri, stats)?;
    }
    Ok(builder.finish(prim.material().index().map_or(default_material, |i| i as u32)))
}

/// Blender's glTF exporter writes its lights in photometric units by default ("Standard"
/// lighting mode): a point light of P watts as P/(4π) × 683 candela, a sun of S W/m² as
/// S × 683 lux. Blender renders the diffuse radiance albedo/π × P/(4π d²), so the OpenGL light
/// that shows the file as its author saw it is candela / (683 π). Blender's own importer undoes
/// the same conversion.
const BLENDER_PHOTOMETRIC_SCALE: f32 = 1.0 / (683.0 * std::f32::consts::PI);

/// Irradiance (in display units, 1 = white) past which a light is taken to be in photometric
/// units: no light meant for direct display is a hundred times white across a whole scene.
const PHOTOMETRIC_IRRADIANCE: f32 = 100.0;

/// True when some light, read as a plain OpenGL intensity, would light the scene more than
/// [`PHOTOMETRIC_IRRADIANCE`] at the distance of the scene's bounding sphere (a point light)
/// or everywhere (a directional one): the file then gives candela and lux, as Blender writes
/// them, even when a later tool (glTF Transform, say) replaced the generator that says so.
fn photometric_by_magnitude(scene: &Scene) -> bool {
    let bounds = scene.bounds();
    if bounds.is_empty() {
        return false;
    }
    let centre = bounds.center();
    let radius = 0.5 * bounds.diagonal();
    scene.lights.iter().any(|light| {
        let intensity = light.diffuse.max_element();
        let irradiance = match light.position() {
            None => intensity,
            Some(p) => intensity / (p - centre).length().max(radius).max(f32::MIN_POSITIVE).powi(2),
        };
        irradiance > PHOTOMETRIC_IRRADIANCE
    })
}

/// True when the file says Blender's glTF exporter wrote it.
fn written_by_blender(document: &gltf::Document) -> bool {
    document
        .as_json()
        .asset
        .generator
        .as_deref()
        .is_some_and(|g| g.contains("Blender I/O"))
}

/// KHR_lights_punctual → OpenGL light: diffuse = specular = colour × intensity, no ambient;
/// point and spot lights fall off with the inverse square (quadratic = 1) as glTF defines;
/// the light's `extras` may give a point or spot light a `radius` and a directional light an
/// `angular_diameter_deg`;
/// spot cutoff = outer cone angle, exponent chosen so the OpenGL factor cos^e is ½ halfway
/// between the inner and outer cone angles.
fn convert_light(light: &gltf::khr_lights_punctual::Light, world: &Mat4, node_name: &str) -> Light {
    use gltf::khr_lights_punctual::Kind;
    let color = Vec3::from_array(light.color()) * light.intensity();
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world.transform_vector3(-Vec3::Z).normalize_or(-Vec3::Z);
    let (kind, attenuation) = match light.kind() {
        Kind::Directional => (LightKind::Directional { direction }, [1.0, 0.0, 0.0]),
        Kind::Point => (LightKind::Point { position }, [0.0, 0.0, 1.0]),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let mid = 0.5 * (inner_cone_angle + outer_cone_angle);
            let exponent = if outer_cone_angle - inner_cone_angle > 1e-4 && mid.cos() < 1.0 {
                (0.5f32.ln() / mid.cos().ln()).clamp(0.0, 128.0)
            } else {
                0.0
            };
            let kind = LightKind::Spot {
                position,
                direction,
                cutoff_deg: outer_cone_angle.to_degrees().clamp(0.0, 90.0),
                exponent,
            };
            (kind, [0.0, 0.0, 1.0])
        }
    };
    Light {
        name: light.name().unwrap_or(node_name).to_string(),
        kind,
        ambient: Vec3::ZERO,
        diffuse: color,
        specular: color,
        attenuation,
        range: light.range().filter(|r| *r > 0.0),
        radius: match light.kind() {
            Kind::Directional => 0.0,
            _ => material::extras_number(light.extras(), "radius").unwrap_or(0.0),
        },
        angular_diameter_deg: match light.kind() {
            Kind::Directional => material::extras_number(light.extras(), "angular_diameter_deg").unwrap_or(0.0),
            _ => 0.0,
        },
    }
}
