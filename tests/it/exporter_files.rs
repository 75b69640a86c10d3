//! Files as Blender's exporters write them (tests/data/exporters, made by
//! `scripts/exporter-assets/make` with Blender 5.0.1's glTF and OBJ exporters and glTF
//! Transform 4.5.1's meshopt compression): every material input the scene uses is read, the
//! lights come out as bright as Blender shows them, and the compressed copy renders like the
//! original.
use crate::common;

use glam::Vec3;
use rayme::accel::{Accel, Backend};
use rayme::render::{AntiAliasing, WhittedSettings};
use rayme::scene::{AlphaMode, Channel, Material, Scene};
use rayme::Renderer;

fn load(name: &str) -> Scene {
    let path = common::root().join("tests/data/exporters").join(name);
    let scene = rayme::load_scene(&path).unwrap();
    assert!(scene.warnings.is_empty(), "{name}: {:?}", scene.warnings);
    scene
}

fn material<'a>(scene: &'a Scene, name: &str) -> &'a Material {
    scene.materials.iter().find(|m| m.name == name).unwrap()
}

/// Renders 160 × 100 from the file's camera (or the default view) and returns the linear
/// pixels.
fn render(scene: &Scene) -> Vec<Vec3> {
    let accel = Accel::build(scene, Backend::default_available()).unwrap();
    let film = Renderer::new(scene, &accel)
        .resolution(160, 100)
        .with_settings(WhittedSettings::default())
        .anti_aliasing(AntiAliasing::None)
        .render()
        .unwrap();
    (0..100)
        .flat_map(|y| (0..160).map(move |x| (x, y)))
        .map(|(x, y)| film.get(x, y))
        .collect()
}

/// The mean absolute difference of two renders, per channel.
fn mean_difference(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().element_sum() / 3.0)
        .sum::<f32>()
        / a.len() as f32
}

fn mean(pixels: &[Vec3]) -> f32 {
    pixels.iter().map(|p| p.element_sum() / 3.0).sum::<f32>() / pixels.len() as f32
}

#[test]
fn blender_gltf_materials_lights_and_camera_are_read() {
    let scene = load("blender-scene.glb");
    assert_eq!(material(&scene, "Leaf").alpha_mode, AlphaMode::Mask { cutoff: 0.5 });
    assert_eq!(material(&scene, "TintedPane").alpha_mode, AlphaMode::Blend);
    let glass = material(&scene, "Glass");
    assert_eq!(glass.opacity, 0.0, "transmission 1");
    assert!((glass.index_of_refraction() - 1.45).abs() < 1e-6);
    let paint = material(&scene, "CarPaint").pbr.as_ref().unwrap();
    assert_eq!(paint.clearcoat, 1.0);
    let metal = material(&scene, "BumpyMetal");
    assert!(metal.normal_map.is_some(), "the Normal Map node");
    let pbr = metal.pbr.as_ref().unwrap();
    let (m, r) = (pbr.metallic_texture.unwrap(), pbr.roughness_texture.unwrap());
    assert_eq!((m.channel, r.channel), (Channel::Blue, Channel::Green));
    assert_eq!(m.texture, r.texture, "one packed texture");
    assert!(material(&scene, "Checker")
        .pbr
        .as_ref()
        .unwrap()
        .base_color_texture
        .is_some());
    assert!(material(&scene, "Glow").emission.x > 3.9, "emissive strength 4");
    assert_eq!(scene.cameras.len(), 1);
    // Blender's sun of 1.5 W/m² is exported as 1.5 × 683 lux; Blender shows it as the
    // irradiance 1.5, that is an OpenGL light of 1.5/π.
    let sun = scene.lights.iter().find(|l| l.name == "Sun").unwrap();
    let expected = 1.5 / std::f32::consts::PI;
    assert!(
        (sun.diffuse.x - expected).abs() < 1e-3,
        "{} vs {expected}",
        sun.diffuse.x
    );
    assert_eq!(scene.lights.len(), 3);
}

#[test]
fn blender_gltf_renders_lit_and_its_meshopt_copy_renders_alike() {
    let original = render(&load("blender-scene.glb"));
    let level = mean(&original);
    assert!(level > 0.1 && level < 0.9, "neither black nor blown out: mean {level}");
    let saturated = original.iter().filter(|p| p.min_element() >= 1.0).count();
    assert!(saturated < original.len() / 20, "{saturated} white pixels");
    // glTF Transform rewrites the generator, so the copy no longer says Blender wrote it: its
    // photometric lights are recognised by their size.
    let copy = load("blender-scene-meshopt.glb");
    let lights = |s: &Scene| s.lights.iter().map(|l| l.diffuse).collect::<Vec<_>>();
    assert_eq!(lights(&copy), lights(&load("blender-scene.glb")));
    let compressed = render(&copy);
    // Quantised positions move edges by a fraction of a pixel: compare the mean difference.
    let diff = mean_difference(&original, &compressed);
    assert!(diff < 0.01, "mean difference {diff}");
}

#[test]
fn blender_obj_pbr_keys_maps_and_normal_map_are_read() {
    let scene = load("blender-scene.obj");
    for name in ["Checker", "BumpyMetal", "CarPaint", "Glass", "Leaf"] {
        assert!(material(&scene, name).pbr.is_some(), "{name}: Blender writes Pr/Pm");
    }
    let checker = material(&scene, "Checker").pbr.as_ref().unwrap();
    assert!((checker.roughness - 0.8).abs() < 1e-6);
    assert!(checker.base_color_texture.is_some(), "map_Kd");
    assert!(
        material(&scene, "BumpyMetal").normal_map.is_some(),
        "Blender writes its normal map as map_Bump"
    );
    assert_eq!(material(&scene, "CarPaint").pbr.as_ref().unwrap().clearcoat, 1.0);
    // Blender writes its emission shader's colour × strength as `Ke`: the Glow object is a
    // lamp, the OBJ's only light (the file has no others), so there is no headlight. The
    // default view sees the model small in the middle, lit by it.
    assert!(material(&scene, "Glow").emission.max_element() > 1.0);
    let pixels = render(&scene);
    let middle: Vec<Vec3> = (40..60)
        .flat_map(|y| (60..100).map(move |x| (x, y)))
        .map(|(x, y)| pixels[y * 160 + x])
        .collect();
    let level = mean(&middle);
    assert!(level > 0.05, "not black: mean {level}");
}

#[test]
fn a_draco_copy_loads_and_renders_like_the_original() {
    // `gltf-transform draco` of the same file: KHR_draco_mesh_compression, required.
    let original = load("blender-scene.glb");
    let copy = load("blender-scene-draco.glb");
    assert_eq!(copy.unique_triangle_count(), original.unique_triangle_count());
    let (a, b) = (render(&original), render(&copy));
    let diff = mean_difference(&a, &b);
    assert!(diff < 0.01, "mean difference {diff}");
}
