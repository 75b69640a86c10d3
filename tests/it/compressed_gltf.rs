//! Compressed and quantised glTF: an EXT_meshopt_compression twin of the committed cornell box
//! (every view encoded by meshoptimizer, the original buffer left as an empty fallback) renders
//! byte-identical to the original; KHR_mesh_quantization's integer attributes load as the
//! floats they stand for.
use crate::common;

use glam::{Vec2, Vec3};
use rayme::accel::{Accel, Backend};
use rayme::render::AntiAliasing;
use rayme::Renderer;
use serde_json::{json, Value};

/// The bytes of a base64 data URI.
fn data_uri_bytes(uri: &str) -> Vec<u8> {
    base64::decode(uri.split_once(";base64,").unwrap().1).unwrap()
}

/// `doc` with every buffer view compressed into a second buffer.
fn meshopt_twin(doc: &Value) -> Value {
    let mut twin = doc.clone();
    let original = data_uri_bytes(doc["buffers"][0]["uri"].as_str().unwrap());
    let mut compressed: Vec<u8> = Vec::new();
    let accessors = doc["accessors"].as_array().unwrap();
    for (i, view) in twin["bufferViews"].as_array_mut().unwrap().iter_mut().enumerate() {
        let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        let length = view["byteLength"].as_u64().unwrap() as usize;
        let bytes = &original[offset..offset + length];
        let accessor = accessors.iter().find(|a| a["bufferView"] == json!(i)).unwrap();
        let index = view["target"] == json!(34963);
        let (encoded, stride, mode) = if index {
            let stride = if accessor["componentType"] == json!(5123) { 2 } else { 4 };
            let indices: Vec<u32> = bytes
                .chunks_exact(stride)
                .map(|c| {
                    if stride == 2 {
                        u16::from_le_bytes([c[0], c[1]]) as u32
                    } else {
                        u32::from_le_bytes(c.try_into().unwrap())
                    }
                })
                .collect();
            let vertices = indices.iter().max().unwrap() + 1;
            (
                meshopt::encode_index_buffer(&indices, vertices as usize).unwrap(),
                stride,
                "TRIANGLES",
            )
        } else {
            let stride = view["byteStride"].as_u64().map(|s| s as usize).unwrap_or_else(|| {
                match accessor["type"].as_str().unwrap() {
                    "VEC2" => 8,
                    "VEC3" => 12,
                    _ => 16,
                }
            });
            let encoded = match stride {
                12 => meshopt::encode_vertex_buffer(&bytemuck::pod_collect_to_vec::<u8, [u32; 3]>(bytes)).unwrap(),
                8 => meshopt::encode_vertex_buffer(&bytemuck::pod_collect_to_vec::<u8, [u32; 2]>(bytes)).unwrap(),
                16 => meshopt::encode_vertex_buffer(&bytemuck::pod_collect_to_vec::<u8, [u32; 4]>(bytes)).unwrap(),
                s => panic!("stride {s}"),
            };
            (encoded, stride, "ATTRIBUTES")
        };
        view["extensions"] = json!({"EXT_meshopt_compression": {
            "buffer": 1, "byteOffset": compressed.len(), "byteLength": encoded.len(),
            "byteStride": stride, "count": length / stride, "mode": mode}});
        compressed.extend(&encoded);
        while !compressed.len().is_multiple_of(4) {
            compressed.push(0);
        }
    }
    twin["buffers"] = json!([
        {"byteLength": original.len(), "extensions": {"EXT_meshopt_compression": {"fallback": true}}},
        {"byteLength": compressed.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::encode(&compressed))}
    ]);
    let mut used: Vec<Value> = twin["extensionsUsed"].as_array().cloned().unwrap_or_default();
    used.push(json!("EXT_meshopt_compression"));
    twin["extensionsUsed"] = json!(used);
    twin["extensionsRequired"] = json!(["EXT_meshopt_compression"]);
    twin
}

#[test]
fn a_meshopt_twin_renders_byte_identical() {
    let original_path = common::scene_path("cornell-box.gltf");
    let doc: Value = serde_json::from_slice(&std::fs::read(&original_path).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let twin_path = common::write_gltf(dir.path(), "cornell-meshopt", &meshopt_twin(&doc));
    // `RAYME_WRITE_FUZZ_SEEDS=DIR` keeps the twin as a fuzzing seed (fuzz/seeds/gltf).
    if let Some(seeds) = std::env::var_os("RAYME_WRITE_FUZZ_SEEDS") {
        std::fs::copy(&twin_path, std::path::Path::new(&seeds).join("cornell-meshopt.gltf")).unwrap();
    }
    let compressed_size = std::fs::metadata(&twin_path).unwrap().len();
    let render = |path: &std::path::Path| {
        let scene = rayme::load_scene(path).unwrap();
        let accel = Accel::build(&scene, Backend::default_available()).unwrap();
        Renderer::new(&scene, &accel)
            .resolution(96, 72)
            .anti_aliasing(AntiAliasing::X4)
            .render()
            .unwrap()
    };
    let (a, b) = (render(&original_path), render(&twin_path));
    assert_eq!(a.to_srgb8(), b.to_srgb8(), "the compressed twin renders the same bytes");
    assert_eq!(a.pixels(), b.pixels(), "and the same linear values");
    println!(
        "cornell-box.gltf {} bytes, meshopt twin {compressed_size} bytes",
        std::fs::metadata(&original_path).unwrap().len()
    );
    // A corrupt stream is a clear error, not a panic or garbage.
    let mut broken = meshopt_twin(&doc);
    broken["buffers"][1]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(vec![0xa0u8; 4096])
    ));
    let path = common::write_gltf(dir.path(), "broken", &broken);
    let err = rayme::load_scene(&path).unwrap_err().to_string();
    assert!(
        err.contains("EXT_meshopt_compression") && err.contains("broken.gltf"),
        "{err}"
    );
}

#[test]
fn quantized_attributes_load_as_their_floats() {
    // POSITION as unsigned shorts (not normalized), NORMAL as normalized bytes, TEXCOORD_0 as
    // normalized unsigned shorts, TANGENT as normalized shorts: each padded to 4-byte strides.
    let mut bin: Vec<u8> = Vec::new();
    let positions: [[u16; 3]; 3] = [[0, 0, 0], [300, 0, 0], [0, 200, 0]];
    for p in positions {
        for c in p {
            bin.extend(c.to_le_bytes());
        }
        bin.extend([0, 0]);
    }
    let normals: [[i8; 3]; 3] = [[0, 0, 127]; 3];
    for n in normals {
        bin.extend(n.map(|c| c as u8));
        bin.push(0);
    }
    let uvs: [[u16; 2]; 3] = [[0, 0], [65535, 0], [0, 32768]];
    for t in uvs {
        for c in t {
            bin.extend(c.to_le_bytes());
        }
    }
    let tangents: [[i16; 4]; 3] = [[32767, 0, 0, -32767]; 3];
    for t in tangents {
        for c in t {
            bin.extend(c.to_le_bytes());
        }
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "scale": [0.01, 0.01, 0.01]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TANGENT": 3}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5123, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [300, 200, 0]},
            {"bufferView": 1, "componentType": 5120, "normalized": true, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5122, "normalized": true, "count": 3, "type": "VEC4"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 24, "byteStride": 8},
            {"buffer": 0, "byteOffset": 24, "byteLength": 12, "byteStride": 4},
            {"buffer": 0, "byteOffset": 36, "byteLength": 12},
            {"buffer": 0, "byteOffset": 48, "byteLength": 24}
        ],
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::encode(&bin))}]
    });
    let dir = tempfile::tempdir().unwrap();
    let scene = rayme::load_scene(&common::write_gltf(dir.path(), "q", &doc)).unwrap();
    let p = &scene.meshes[0].primitives[0];
    assert_eq!(
        p.positions,
        vec![Vec3::ZERO, Vec3::new(300.0, 0.0, 0.0), Vec3::new(0.0, 200.0, 0.0)]
    );
    assert_eq!(p.normals, vec![Vec3::Z; 3]);
    assert_eq!(p.uvs[1], Vec2::new(1.0, 0.0));
    assert!((p.uvs[2].y - 32768.0 / 65535.0).abs() < 1e-7);
    assert_eq!(p.tangents[0].to_array(), [1.0, 0.0, 0.0, -1.0]);
    let world = scene.instances[0].object_to_world.transform_point3(p.positions[1]);
    assert!(
        (world - Vec3::new(3.0, 0.0, 0.0)).length() < 1e-5,
        "the node dequantizes"
    );
}

#[test]
fn webp_textures_and_unreadable_texture_extensions() {
    // A 1×1 lossless WebP, blue, as the only source of a texture (EXT_texture_webp required).
    let mut webp = Vec::new();
    image::codecs::webp::WebPEncoder::new_lossless(&mut webp)
        .encode(&[0, 0, 255, 255], 1, 1, image::ExtendedColorType::Rgba8)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut doc = common::gltf_doc(dir.path(), "w", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["extensionsUsed"] = json!(["EXT_texture_webp"]);
    doc["extensionsRequired"] = json!(["EXT_texture_webp"]);
    doc["images"] =
        json!([{"uri": format!("data:image/webp;base64,{}", base64::encode(&webp)), "mimeType": "image/webp"}]);
    doc["textures"] = json!([{"extensions": {"EXT_texture_webp": {"source": 0}}}]);
    doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    let scene = rayme::load_scene(&common::write_gltf(dir.path(), "webp", &doc)).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let r = scene.materials[0].pbr.as_ref().unwrap().base_color_texture.unwrap();
    assert_eq!(
        scene.textures[r.texture as usize].average(),
        glam::Vec4::new(0.0, 0.0, 1.0, 1.0)
    );
    // Basis Universal is named when required, a warning when only used.
    doc["extensionsUsed"] = json!(["KHR_texture_basisu"]);
    doc["extensionsRequired"] = json!(["KHR_texture_basisu"]);
    doc["textures"] = json!([{"extensions": {"KHR_texture_basisu": {"source": 0}}}]);
    let path = common::write_gltf(dir.path(), "basisu", &doc);
    let err = rayme::load_scene(&path).unwrap_err().to_string();
    assert!(err.contains("requires the glTF extension KHR_texture_basisu"), "{err}");
    doc["extensionsRequired"] = json!([]);
    let scene = rayme::load_scene(&common::write_gltf(dir.path(), "basisu-used", &doc)).unwrap();
    assert!(
        scene.warnings.iter().any(|w| w.contains("KHR_texture_basisu")),
        "{:?}",
        scene.warnings
    );
}
