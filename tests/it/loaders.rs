//! OBJ+MTL and glTF loading: counts, materials, hierarchy, instancing, cameras and lights.
use crate::common;

use glam::{Mat4, Vec3};
use rayme::load_scene;
use rayme::scene::LightKind;

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn obj_polygons_lines_and_materials() {
    let scene = load_scene(&common::scene_path("still-life.obj")).unwrap();
    let s = &scene.stats;
    // 1 floor quad + 6 cube quads + 1 pyramid quad are polygons; the one `l` element is skipped.
    assert_eq!(
        (s.polygons_triangulated, s.skipped_short_faces, s.skipped_degenerate),
        (8, 1, 0)
    );
    // 8 quads → 16 triangles, 4 pyramid sides, 12×24×2 − 2×24 sphere triangles.
    assert_eq!(scene.unique_triangle_count(), 16 + 4 + (12 * 24 * 2 - 2 * 24));
    assert_eq!(scene.instances.len(), 1);
    let m = |name: &str| scene.materials.iter().find(|m| m.name == name).unwrap();
    assert!(
        (m("shiny").shininess - 900.0 * 0.128).abs() < 1e-3,
        "Ns 0..1000 maps to 0..128"
    );
    assert_eq!(m("glass").opacity, 0.3);
    assert_eq!(m("glass").refractive_index, Some(1.5));
    assert_eq!(m("glass").illum, Some(6));
    assert_eq!(m("clay").diffuse, Vec3::new(0.7, 0.5, 0.3));
    assert_eq!(m("floor").refractive_index, None, "no Ni, no index");
    assert_eq!(
        scene.materials.last().unwrap().name,
        "default",
        "a fallback material is appended"
    );
}

#[test]
fn obj_extra_mtl_keys_and_degenerate_faces() {
    let dir = tempfile::tempdir().unwrap();
    common::write(
        dir.path(),
        "a.mtl",
        "newmtl m\nKd 1 0 0\nKe 0.5\nTr 0.25\nmap_Kd -s 2 2 1 tex/wood.png\nrayme_reflective 0.3 0.4 0.5\nrayme_cast_shadow 0\nrayme_texture_mode decal\n",
    );
    let obj = common::write(
        dir.path(),
        "a.obj",
        "mtllib a.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 3\nf 2\n",
    );
    let scene = load_scene(&obj).unwrap();
    // f 1 2 4 is collinear, f 1 1 3 repeats a vertex: both zero-area; `f 2` has one vertex.
    assert_eq!(
        (scene.stats.skipped_degenerate, scene.stats.skipped_short_faces),
        (2, 1)
    );
    assert_eq!(scene.unique_triangle_count(), 1);
    let m = &scene.materials[0];
    assert_eq!(m.emission, Vec3::splat(0.5), "a one-value colour is grey (MTL spec)");
    assert_eq!(m.opacity, 0.75, "Tr is 1 - d");
    assert_eq!(m.reflective_color, Some(Vec3::new(0.3, 0.4, 0.5)));
    assert!(!m.cast_shadow);
    assert_eq!(m.texture_mode, rayme::scene::TextureMode::Decal);
    // The texture file does not exist: a warning naming it, and the plain colour.
    assert_eq!(m.diffuse_texture, None);
    assert!(
        scene.warnings.iter().any(|w| w.contains("tex/wood.png")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn monastery_counts_match_its_readme() {
    let Some(obj) = common::monastery("monastery_counts_match_its_readme") else {
        return;
    };
    let scene = load_scene(&obj).unwrap();
    assert_eq!(scene.stats.skipped_short_faces, 201);
    assert_eq!(scene.stats.skipped_degenerate, 83);
    assert_eq!(scene.stats.faces_read, 124_990);
    assert_eq!(scene.unique_triangle_count(), 124_789 - 83);
    let b = scene.bounds();
    assert!(close(b.min, Vec3::new(-69.69, -0.02, -61.54), 0.01) && close(b.max, Vec3::new(54.84, 30.34, 59.46), 0.01));
    let raw = rayme::load::load_obj(&obj).unwrap();
    assert!(
        raw.meshes[0].primitives.iter().all(|p| p.normals.is_empty()),
        "the monastery has no normals"
    );
    assert!(
        scene.meshes[0]
            .primitives
            .iter()
            .all(|p| p.normals.len() == p.positions.len()),
        "load_scene generates them"
    );
}

#[test]
fn gltf_and_glb_give_the_same_scene() {
    let a = load_scene(&common::scene_path("cornell-box.gltf")).unwrap();
    let b = load_scene(&common::scene_path("cornell-box.glb")).unwrap();
    assert_eq!(a.meshes.len(), b.meshes.len());
    for (ma, mb) in a.meshes.iter().zip(&b.meshes) {
        for (pa, pb) in ma.primitives.iter().zip(&mb.primitives) {
            assert_eq!(pa.positions, pb.positions);
            assert_eq!(pa.triangles, pb.triangles);
            assert_eq!(pa.normals, pb.normals);
        }
    }
    let ta: Vec<Mat4> = a.instances.iter().map(|i| i.object_to_world).collect();
    let tb: Vec<Mat4> = b.instances.iter().map(|i| i.object_to_world).collect();
    assert_eq!(ta, tb);
    assert_eq!(a.materials, b.materials);
    assert_eq!(a.lights, b.lights);
    assert_eq!(a.cameras, b.cameras);
}

#[test]
fn gltf_instancing_transforms_camera_and_lights() {
    let scene = load_scene(&common::scene_path("cornell-box.gltf")).unwrap();
    let boxes: Vec<_> = scene.instances.iter().filter(|i| i.name.ends_with("-box")).collect();
    assert_eq!(boxes.len(), 2);
    assert_eq!(boxes[0].mesh, boxes[1].mesh, "both boxes place one mesh");
    assert_eq!(scene.meshes.len(), 3, "room, lamp panel, box: stored once each");
    // The tall box: unit cube scaled 3.3 in y, lifted 1.65: it stands on the floor.
    let tall = boxes.iter().find(|i| i.name == "tall-box").unwrap();
    let b = scene.meshes[tall.mesh as usize]
        .bounds()
        .transformed(&tall.object_to_world);
    assert!((b.min.y - 0.0).abs() < 1e-5 && (b.max.y - 3.3).abs() < 1e-5, "{b:?}");
    // The camera node: eye (0, 2.75, 10.5) looking down -z.
    let cam = scene.cameras[0];
    assert!(close(cam.eye, Vec3::new(0.0, 2.75, 10.5), 1e-5));
    assert!(close((cam.target - cam.eye).normalize(), -Vec3::Z, 1e-5));
    assert!((cam.vfov_deg - 39.3).abs() < 1e-3);
    // The lamp: emissiveFactor × KHR_materials_emissive_strength, and no punctual light.
    assert!(scene.lights.is_empty());
    let lamp = scene.materials.iter().find(|m| m.name == "lamp").unwrap();
    assert!(lamp.cast_shadow);
    assert!(close(lamp.emission, Vec3::new(1.0, 0.95, 0.85) * 40.0, 1e-4));
    // The mirror table's key light: colour × intensity, inverse-square falloff, its range.
    let table = load_scene(&common::scene_path("mirror-table.gltf")).unwrap();
    let light = table.lights.iter().find(|l| l.name == "key").unwrap();
    match light.kind {
        LightKind::Point { position } => assert!(close(position, Vec3::new(2.5, 4.2, 3.0), 1e-5)),
        other => panic!("expected a point light, got {other:?}"),
    }
    assert!(close(light.diffuse, Vec3::new(1.0, 0.97, 0.9) * 22.0, 1e-4));
    assert_eq!(light.attenuation, [0.0, 0.0, 1.0]);
    assert_eq!(light.range, Some(40.0));
}

#[test]
fn gltf_cast_shadow_comes_from_material_extras() {
    let text = std::fs::read_to_string(common::scene_path("cornell-box.gltf")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    doc["materials"][3]["extras"] = serde_json::json!({"castShadow": false});
    let dir = tempfile::tempdir().unwrap();
    let path = common::write(dir.path(), "cast.gltf", doc.to_string());
    let scene = load_scene(&path).unwrap();
    let cast = |name: &str| scene.materials.iter().find(|m| m.name == name).unwrap().cast_shadow;
    assert!(!cast("lamp") && cast("white"));
}

#[test]
fn gltf_hierarchy_external_buffer_materials_and_lights() {
    let scene = load_scene(&common::scene_path("mirror-table.gltf")).unwrap();
    let legs: Vec<_> = scene.instances.iter().filter(|i| i.name.starts_with("leg")).collect();
    assert_eq!(legs.len(), 4);
    assert!(legs.iter().all(|l| l.mesh == legs[0].mesh));
    // leg0 at (-1.4, 0.45, -0.8) under the table node at (0, 0, -0.5).
    let p = legs[0].object_to_world.transform_point3(Vec3::ZERO);
    assert!(close(p, Vec3::new(-1.4, 0.45, -1.3), 1e-6), "{p}");
    let m = |name: &str| scene.materials.iter().find(|m| m.name == name).unwrap();
    assert_eq!(m("glass").refractive_index, Some(1.5));
    assert_eq!(m("glass").opacity, 0.0, "full transmission");
    assert_eq!(m("mirror").reflective_color, Some(Vec3::splat(0.9)));
    let floor = m("floor").pbr.as_ref().expect("a glTF material is PBR");
    let floor_texture = floor.base_color_texture.expect("the checker texture loads");
    let tex = &scene.textures[floor_texture.texture as usize];
    assert_eq!((tex.width(), tex.height(), tex.level_count()), (64, 64, 7));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(
        m("chrome").shininess,
        rayme::scene::MAX_PBR_SHININESS,
        "roughness 0.05 is near-mirror, clamped"
    );
    let spot = scene.lights.iter().find(|l| l.name == "spot").unwrap();
    match spot.kind {
        LightKind::Spot {
            position,
            direction,
            cutoff_deg,
            exponent,
        } => {
            assert!(close(position, Vec3::new(-3.0, 5.0, 2.5), 1e-5));
            let expect_dir = (Vec3::new(-0.45, 1.0, -0.5) - position).normalize();
            assert!(close(direction, expect_dir, 1e-5), "{direction} vs {expect_dir}");
            assert!((cutoff_deg - 0.45f32.to_degrees()).abs() < 1e-3);
            // cos(mid)^e = 1/2 halfway between the inner (0.25) and outer (0.45) cone angles.
            assert!((0.35f32.cos().powf(exponent) - 0.5).abs() < 1e-4, "exponent {exponent}");
        }
        other => panic!("expected a spot light, got {other:?}"),
    }
    let sky = scene.lights.iter().find(|l| l.name == "sky").unwrap();
    match sky.kind {
        LightKind::Directional { direction } => {
            assert!(close(direction, Vec3::new(0.3, -1.0, -0.4).normalize(), 1e-5))
        }
        other => panic!("expected a directional light, got {other:?}"),
    }
    assert_eq!(scene.lights.iter().find(|l| l.name == "key").unwrap().range, Some(40.0));
}

#[test]
fn gltf_non_indexed_strips_and_fans() {
    let dir = tempfile::tempdir().unwrap();
    let quad = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    // Non-indexed triangles.
    let doc = common::gltf_doc(dir.path(), "plain", &common::TRIANGLE, None);
    let scene = rayme::load::load_gltf(&common::write_gltf(dir.path(), "plain", &doc)).unwrap();
    assert_eq!(scene.meshes[0].primitives[0].triangles, vec![[0, 1, 2]]);
    // A strip of 4 vertices is 2 triangles with consistent winding.
    let mut doc = common::gltf_doc(dir.path(), "strip", &quad, None);
    doc["meshes"][0]["primitives"][0]["mode"] = serde_json::json!(5);
    let scene = rayme::load::load_gltf(&common::write_gltf(dir.path(), "strip", &doc)).unwrap();
    assert_eq!(scene.meshes[0].primitives[0].triangles, vec![[0, 1, 2], [2, 1, 3]]);
    // A fan.
    let mut doc = common::gltf_doc(dir.path(), "fan", &quad, None);
    doc["meshes"][0]["primitives"][0]["mode"] = serde_json::json!(6);
    let scene = rayme::load::load_gltf(&common::write_gltf(dir.path(), "fan", &doc)).unwrap();
    assert_eq!(scene.meshes[0].primitives[0].triangles, vec![[0, 1, 2], [0, 2, 3]]);
    // Lines are skipped and counted.
    let mut doc = common::gltf_doc(dir.path(), "lines", &quad, None);
    doc["meshes"][0]["primitives"][0]["mode"] = serde_json::json!(1);
    let scene = rayme::load::load_gltf(&common::write_gltf(dir.path(), "lines", &doc)).unwrap();
    assert_eq!(scene.unique_triangle_count(), 0);
    assert_eq!(scene.stats.skipped_short_faces, 4);
}

#[test]
fn gltf_texture_transform_sampler_and_embedded_texture() {
    let dir = tempfile::tempdir().unwrap();
    // A 2×1 PNG: red, blue.
    let img = image::RgbaImage::from_raw(2, 1, vec![255, 0, 0, 255, 0, 0, 255, 255]).unwrap();
    img.save(dir.path().join("tex.png")).unwrap();
    let mut doc = common::gltf_doc(dir.path(), "t", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["images"] = serde_json::json!([{"uri": "tex.png"}, {"uri": "missing.png"}]);
    doc["samplers"] = serde_json::json!([{"wrapS": 33071, "wrapT": 33648}]);
    doc["textures"] = serde_json::json!([{"source": 0, "sampler": 0}, {"source": 1}]);
    doc["extensionsUsed"] = serde_json::json!(["KHR_texture_transform"]);
    doc["materials"] = serde_json::json!([
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0], "scale": [2.0, 2.0]}}}}},
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}}
    ]);
    doc["meshes"][0]["primitives"][0]["material"] = serde_json::json!(0);
    let scene = load_scene(&common::write_gltf(dir.path(), "t", &doc)).unwrap();
    let base = |k: usize| scene.materials[k].pbr.as_ref().unwrap().base_color_texture;
    let r = base(0).unwrap();
    let t = &scene.textures[r.texture as usize];
    assert_eq!((t.width(), t.height()), (2, 1));
    assert_eq!(t.wrap_s, rayme::texture::WrapMode::ClampToEdge);
    assert_eq!(t.wrap_t, rayme::texture::WrapMode::MirroredRepeat);
    assert_eq!(r.transform.apply(glam::Vec2::new(0.25, 0.5)), glam::Vec2::new(1.0, 1.0));
    // The texel at u = 0.25 is red, linear 1.0.
    let red = t.sample(glam::Vec2::new(0.25, 0.5), 0.0, rayme::texture::Filter::Nearest);
    assert_eq!(red, glam::Vec4::new(1.0, 0.0, 0.0, 1.0));
    // The missing image is a warning, not an error; its material falls back to its colour.
    assert_eq!(base(1), None);
    assert!(
        scene.warnings.iter().any(|w| w.contains("missing.png")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn gltf_meshes_without_normals_are_flat_and_obj_ones_smooth() {
    // Two triangles folded 20° along a shared edge (within the 40° crease angle).
    let dir = tempfile::tempdir().unwrap();
    let (s, c) = 20f32.to_radians().sin_cos();
    let positions = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.5, 0.0], [c, 0.5, s]];
    let doc = common::gltf_doc(dir.path(), "fold", &positions, Some(&[0, 1, 2, 0, 3, 1]));
    let gltf = common::write_gltf(dir.path(), "fold", &doc);
    let obj = common::write(
        dir.path(),
        "fold.obj",
        format!("v 0 0 0\nv 0 1 0\nv -1 0.5 0\nv {c} 0.5 {s}\nf 1 2 3\nf 1 4 2\n"),
    );
    let load = |path: &std::path::Path, smooth: bool| {
        let options = rayme::load::LoadOptions {
            gltf_smooth_normals: smooth,
            ..Default::default()
        };
        let scene = rayme::load::load_scene_with(path, &options).unwrap();
        scene.meshes[0].primitives[0].clone()
    };
    // glTF: the specification's flat normals, so no vertex normals at all (each face shades
    // with its own normal) and the vertices untouched.
    let flat = load(&gltf, false);
    assert!(flat.normals.is_empty() && flat.positions.len() == 4);
    // Asked for, or from an OBJ: smooth, the shared edge's vertices between both faces.
    for smooth in [load(&gltf, true), load(&obj, false)] {
        assert_eq!(smooth.normals.len(), smooth.positions.len());
        let faces = [Vec3::Z, Vec3::new(-s, 0.0, c)];
        for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
            let on_edge = p.x == 0.0;
            let between = n.dot(faces[0]) > 0.98 && n.dot(faces[1]) > 0.98;
            assert_eq!(on_edge, between, "vertex {p}: normal {n}");
        }
    }
}

#[test]
fn gltf_scene_choice() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = common::gltf_doc(dir.path(), "t", &common::TRIANGLE, Some(&[0, 1, 2]));
    // Scene 0 (the default) places the mesh once, scene 1 twice.
    doc["nodes"] = serde_json::json!([{"mesh": 0}, {"mesh": 0, "translation": [5, 0, 0]}]);
    doc["scenes"] = serde_json::json!([{"nodes": [0]}, {"nodes": [0, 1]}]);
    let path = common::write_gltf(dir.path(), "t", &doc);
    let with = |scene: Option<usize>| {
        let options = rayme::load::LoadOptions {
            gltf_scene: scene,
            ..Default::default()
        };
        rayme::load::load_scene_with(&path, &options).map(|s| s.instances.len())
    };
    assert_eq!(with(None).unwrap(), 1, "the default scene");
    assert_eq!(with(Some(1)).unwrap(), 2);
    assert!(with(Some(2)).unwrap_err().to_string().contains("has no scene 2"));
}

#[test]
fn mtl_maps_with_options_windows_paths_and_other_case() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("Maps")).unwrap();
    let img = image::RgbaImage::from_raw(2, 1, vec![255, 0, 0, 255, 0, 0, 255, 255]).unwrap();
    img.save(dir.path().join("Maps").join("Red Blue.png")).unwrap();
    common::write(
        dir.path(),
        "m.mtl",
        "newmtl a\nmap_Kd -s 2 1 -o 0.5 0 maps\\red blue.PNG\nnewmtl b\nmap_Kd C:\\Users\\artist\\Maps\\RED BLUE.png\n",
    );
    let obj = common::write(
        dir.path(),
        "m.obj",
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl a\nf 1/1 2/1 3/1\nusemtl b\nf 1/1 2/1 3/1\n",
    );
    let scene = load_scene(&obj).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(scene.textures.len(), 1, "both maps name the one file");
    let a = &scene.materials[0];
    assert_eq!(a.diffuse_texture, Some(0));
    assert_eq!(scene.materials[1].diffuse_texture, Some(0));
    // -s 2 1 -o 0.5 0 in OBJ's v-up space, in the loader's v-down coordinates.
    let uv = a.uv_transform.apply(glam::Vec2::new(0.25, 0.25));
    assert!((uv - glam::Vec2::new(1.0, 0.25)).length() < 1e-6, "{uv}");
}
