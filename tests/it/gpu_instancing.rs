//! EXT_mesh_gpu_instancing: a node placing its mesh several times from TRANSLATION, ROTATION
//! (normalized shorts here, as exporters quantise them) and SCALE accessors becomes one scene
//! instance per entry, each at the node's transform × its own; it renders like the same
//! placements written as separate nodes; broken attributes are one-line errors.
use crate::common;

use glam::{Mat4, Quat, Vec3};
use rayme::{Accel, Backend, Renderer};
use serde_json::{json, Value};

/// The placements: translation, rotation (about +Y, degrees) and uniform scale.
const PLACEMENTS: [([f32; 3], f32, f32); 3] = [
    ([-1.5, 0.0, 0.0], 0.0, 1.0),
    ([0.0, 0.5, 0.0], 90.0, 0.5),
    ([1.5, 0.0, 0.0], 45.0, 0.8),
];

fn rotation(deg: f32) -> Quat {
    Quat::from_rotation_y(deg.to_radians())
}

/// A quad (two triangles) in a node moved by (0, 0, −2), instanced at [`PLACEMENTS`], with a
/// camera looking at them and a point light.
fn instanced(dir: &std::path::Path) -> Value {
    let quad = [[-0.5, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]];
    let mut doc = common::gltf_doc(dir, "inst", &quad, Some(&[0, 1, 2, 0, 2, 3]));
    let bin_path = dir.join("inst.bin");
    let mut bin = std::fs::read(&bin_path).unwrap();
    let mut add = |bytes: Vec<u8>, component: u32, kind: &str, normalized: bool| {
        let offset = bin.len();
        let length = bytes.len();
        bin.extend(bytes);
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let views = doc["bufferViews"].as_array_mut().unwrap();
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": length}));
        let view = views.len() - 1;
        let accessors = doc["accessors"].as_array_mut().unwrap();
        accessors.push(
            json!({"bufferView": view, "componentType": component, "count": PLACEMENTS.len(),
                              "type": kind, "normalized": normalized}),
        );
        accessors.len() - 1
    };
    let floats = |v: Vec<f32>| v.iter().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
    let t = add(
        floats(PLACEMENTS.iter().flat_map(|p| p.0).collect()),
        5126,
        "VEC3",
        false,
    );
    let shorts: Vec<u8> = PLACEMENTS
        .iter()
        .flat_map(|p| rotation(p.1).to_array())
        .flat_map(|c| ((c * 32767.0).round() as i16).to_le_bytes())
        .collect();
    let r = add(shorts, 5122, "VEC4", true);
    let s = add(
        floats(PLACEMENTS.iter().flat_map(|p| [p.2; 3]).collect()),
        5126,
        "VEC3",
        false,
    );
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    std::fs::write(&bin_path, &bin).unwrap();
    // Exporters mark it required when the instances are all the geometry there is.
    doc["extensionsUsed"] = json!(["EXT_mesh_gpu_instancing"]);
    doc["extensionsRequired"] = json!(["EXT_mesh_gpu_instancing"]);
    doc["nodes"] = json!([
        {"mesh": 0, "translation": [0.0, 0.0, -2.0],
         "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": t, "ROTATION": r, "SCALE": s}}}},
        {"camera": 0, "translation": [0.0, 0.0, 3.0]},
    ]);
    doc["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]);
    doc["scenes"] = json!([{"nodes": [0, 1]}]);
    doc
}

#[test]
fn instances_come_from_the_attributes_and_render_like_nodes() {
    let dir = tempfile::tempdir().unwrap();
    let doc = instanced(dir.path());
    let scene = rayme::load_scene(&common::write_gltf(dir.path(), "inst", &doc)).unwrap();
    assert_eq!(scene.instances.len(), PLACEMENTS.len());
    assert_eq!(scene.meshes.len(), 1, "one mesh, placed three times");
    let node = Mat4::from_translation(Vec3::new(0.0, 0.0, -2.0));
    for (inst, &(t, deg, s)) in scene.instances.iter().zip(&PLACEMENTS) {
        let expected = node * Mat4::from_scale_rotation_translation(Vec3::splat(s), rotation(deg), Vec3::from(t));
        assert!(
            inst.object_to_world.abs_diff_eq(expected, 1e-4),
            "{:?} against {expected:?}",
            inst.object_to_world
        );
    }
    // The same placements as three plain nodes render the same picture.
    let mut nodes = doc.clone();
    let mut list: Vec<Value> = PLACEMENTS
        .iter()
        .map(|&(t, deg, s)| json!({"mesh": 0, "translation": [t[0], t[1], t[2] - 2.0], "rotation": rotation(deg).to_array(), "scale": [s, s, s]}))
        .collect();
    list.push(json!({"camera": 0, "translation": [0.0, 0.0, 3.0]}));
    nodes["nodes"] = Value::Array(list);
    nodes["scenes"] = json!([{"nodes": [0, 1, 2, 3]}]);
    nodes.as_object_mut().unwrap().remove("extensionsUsed");
    nodes.as_object_mut().unwrap().remove("extensionsRequired");
    let plain = rayme::load_scene(&common::write_gltf(dir.path(), "nodes", &nodes)).unwrap();
    let render = |scene: &rayme::Scene| {
        let accel = Accel::build(scene, Backend::default_available()).unwrap();
        Renderer::new(scene, &accel).resolution(64, 48).render().unwrap()
    };
    let (a, b) = (render(&scene), render(&plain));
    let lit = a.pixels().iter().filter(|p| p.max_element() > 0.2).count();
    assert!(lit > 100, "the instances are seen: {lit} lit pixels");
    let differ = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| (**p - **q).abs().max_element() > 1e-3)
        .count();
    assert!(differ <= 10, "{differ} pixels differ from the plain nodes' render");
}

#[test]
fn broken_instancing_attributes_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let base = instanced(dir.path());
    let ext = "/nodes/0/extensions/EXT_mesh_gpu_instancing/attributes";
    let cases: [(&str, Value, &str); 4] = [
        ("SCALE", json!(99), "accessor 99, which does not exist"),
        ("SCALE", json!(0), "different counts"),
        ("ROTATION", json!(1), "not VEC4"),
        ("TRANSLATION", json!("x"), "not an accessor index"),
    ];
    for (i, (key, value, expected)) in cases.into_iter().enumerate() {
        let mut doc = base.clone();
        doc.pointer_mut(ext).unwrap()[key] = value;
        let name = format!("bad{i}");
        let err = rayme::load_scene(&common::write_gltf(dir.path(), &name, &doc))
            .err()
            .unwrap_or_else(|| panic!("{key}: accepted"))
            .to_string();
        assert!(
            err.contains(&format!("{name}.gltf")) && err.contains("EXT_mesh_gpu_instancing") && err.contains(expected),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
