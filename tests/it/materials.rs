//! glTF materials against closed forms: a quad filling the view, lit head-on by a directional
//! light (so N·L = N·H = 1 without a normal map), rendered through the loader from glTF
//! documents built here, with textures as PNG data URIs and nearest filtering (texel-exact).
//!
//! The mapping under test (see `PbrMaterial::phong`): at roughness 1 the lobe's exponent is 0
//! and it is Lambert-shaped, so a rough surface's radiance is (diffuse + F0) × E; a rough
//! metal's F0 is its base colour, a rough dielectric's diffuse is 0.96 × base and its F0 0.04.
use crate::common;

use glam::{Vec3, Vec4};
use rayme::render::RenderStats;
use serde_json::{json, Value};

/// Encodes RGBA8 texels (`width` × `height`, row-major) as a PNG data URI.
fn png_uri(width: u32, height: u32, texels: &[[u8; 4]]) -> String {
    let mut bytes = Vec::new();
    let img = image::RgbaImage::from_raw(width, height, texels.concat()).unwrap();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .unwrap();
    format!("data:image/png;base64,{}", base64::encode(bytes))
}

/// A glTF document: one 2 × 2 quad in z = 0 facing +Z (UV 0 = (x+1)/2, (1−y)/2; UV 1 = the
/// same mirrored in u), vertex colours if given, material `material`, textures `images`
/// (one texture each, nearest sampler), a directional light shining along −Z (unless
/// `light` is false) and the ambient light of the settings left at its default.
fn quad_doc(material: Value, images: &[String], colors: Option<Value>, light: bool) -> Value {
    let positions: [[f32; 3]; 4] = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]];
    let uv0: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let uv1: [[f32; 2]; 4] = [[1.0, 1.0], [0.0, 1.0], [0.0, 0.0], [1.0, 0.0]];
    let normals = [[0.0f32, 0.0, 1.0]; 4];
    let indices: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut push = |bytes: Vec<u8>| {
        let offset = bin.len();
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}));
        bin.extend(bytes);
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        views.len() - 1
    };
    let f32s = |v: &[f32]| v.iter().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
    let p = push(f32s(positions.as_flattened()));
    let n = push(f32s(normals.as_flattened()));
    let t0 = push(f32s(uv0.as_flattened()));
    let t1 = push(f32s(uv1.as_flattened()));
    let i = push(indices.iter().flat_map(|i| i.to_le_bytes()).collect());
    let mut accessors = vec![
        json!({"bufferView": p, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]}),
        json!({"bufferView": n, "componentType": 5126, "count": 4, "type": "VEC3"}),
        json!({"bufferView": t0, "componentType": 5126, "count": 4, "type": "VEC2"}),
        json!({"bufferView": t1, "componentType": 5126, "count": 4, "type": "VEC2"}),
        json!({"bufferView": i, "componentType": 5123, "count": 6, "type": "SCALAR"}),
    ];
    let mut attributes = json!({"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TEXCOORD_1": 3});
    if let Some(c) = colors {
        // {"bytes": [...], "componentType": ..., "type": "VEC3"|"VEC4", "normalized": bool}
        let bytes: Vec<u8> = serde_json::from_value(c["bytes"].clone()).unwrap();
        let view = push(bytes);
        accessors.push(
            json!({"bufferView": view, "componentType": c["componentType"], "count": 4,
            "type": c["type"], "normalized": c["normalized"]}),
        );
        attributes["COLOR_0"] = json!(accessors.len() - 1);
    }
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_texture_transform", "KHR_materials_unlit",
            "KHR_materials_specular", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": 4, "material": 0}]}],
        "materials": [material],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64::encode(&bin))}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "images": images.iter().map(|u| json!({"uri": u})).collect::<Vec<_>>(),
        "textures": (0..images.len()).map(|k| json!({"source": k, "sampler": 0})).collect::<Vec<_>>(),
    });
    if light {
        doc["extensions"] = json!({"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 1.0}]}});
        doc["scenes"][0]["nodes"] = json!([0, 1]);
        doc["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!({"extensions": {"KHR_lights_punctual": {"light": 0}}}));
    }
    doc
}

/// The quad seen head-on from z = 2, `width` × 1 pixels across its middle, on a black
/// background with ambient light `ambient`; returns each pixel's linear colour.
fn render_row(doc: &Value, width: u32, ambient: Vec3) -> (Vec<Vec3>, RenderStats) {
    let dir = tempfile::tempdir().unwrap();
    let path = common::write_gltf(dir.path(), "quad", doc);
    let mut scene = rayme::load_scene(&path).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    scene.ambient = ambient;
    common::render_row_head_on(&scene, width)
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

/// cos of the half-angle a pixel at the row's edge sees the quad at (narrow field: ~1).
const TOL: f32 = 2e-3;

#[test]
fn rough_metal_and_rough_dielectric_per_texel_are_never_black() {
    // Texel 0: metallic 1, roughness 1; texel 1: metallic 0, roughness 1 (B = metal, G = rough).
    let mr = png_uri(2, 1, &[[0, 255, 255, 255], [0, 255, 0, 255]]);
    let base = Vec3::new(0.8, 0.3, 0.1);
    let material = json!({"pbrMetallicRoughness": {
        "baseColorFactor": [base.x, base.y, base.z, 1.0],
        "metallicRoughnessTexture": {"index": 0}}});
    let (row, _) = render_row(&quad_doc(material, &[mr], None, true), 4, Vec3::ZERO);
    // The old mapping gave the metal half diffuse = base × (1 − 1) = 0 and specular × (1 − 1) = 0.
    for &px in &row[..2] {
        assert!(close(px, base, TOL), "rough metal reflects its base colour: {px}");
    }
    let dielectric = base * 0.96 + Vec3::splat(0.04);
    for &px in &row[2..] {
        assert!(
            close(px, dielectric, TOL),
            "rough dielectric is Lambert: {px} vs {dielectric}"
        );
    }
}

#[test]
fn smooth_metal_is_a_mirror_of_its_base_colour() {
    // A smooth gold mirror facing the camera reflects the camera's side: here a grey wall
    // behind the eye would be needed, so check the mirror weight instead: no lobe, no diffuse,
    // the mirror's reflections tinted by the base colour (the background, black, and nothing
    // lit directly).
    let base = Vec3::new(1.0, 0.8, 0.3);
    let material = json!({"pbrMetallicRoughness": {
        "baseColorFactor": [base.x, base.y, base.z, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.0}});
    let (row, stats) = render_row(&quad_doc(material, &[], None, true), 2, Vec3::splat(0.2));
    for px in row {
        assert!(
            px.max_element() < 1e-6,
            "diffuse and lobe are zero; ambient goes to the mirror: {px}"
        );
    }
    assert_eq!(stats.reflection_rays, 2, "every hit traces a mirror ray");
    let m = rayme::scene::PbrMaterial::default();
    let phong = m.phong(base, 1.0, 0.0, 1.5);
    assert_eq!(
        (phong.diffuse, phong.specular, phong.mirror),
        (Vec3::ZERO, Vec3::ZERO, base)
    );
    assert!(
        close(phong.mirror_at(0.0), Vec3::ONE, 1e-6),
        "Fresnel: white at grazing"
    );
}

/// A normal map texel (linear) encoding the tangent-space unit normal `n`.
fn normal_texel(n: Vec3) -> [u8; 4] {
    let c = (n * 0.5 + Vec3::splat(0.5)) * 255.0;
    [c.x.round() as u8, c.y.round() as u8, c.z.round() as u8, 255]
}

#[test]
fn normal_maps_tilt_the_lighting_with_and_without_tangents() {
    // The light comes from (0, sin φ, cos φ); the map tilts the normal towards it about the
    // tangent (green = +Y, OpenGL), so a mapped Lambert surface gets E instead of E cos φ.
    let phi = 40f32.to_radians();
    let tilt = Vec3::new(0.0, phi.sin(), phi.cos());
    let encoded = normal_texel(tilt);
    let decoded =
        (Vec3::new(encoded[0] as f32, encoded[1] as f32, encoded[2] as f32) / 255.0 * 2.0 - Vec3::ONE).normalize();
    let map = png_uri(1, 1, &[encoded]);
    let material = |normal: bool| {
        let mut m = json!({"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0}});
        if normal {
            m["normalTexture"] = json!({"index": 0});
        }
        m
    };
    let with_light = |mut doc: Value| {
        doc["extensions"]["KHR_lights_punctual"]["lights"][0]["type"] = json!("directional");
        // Rotate the light node so that its −Z points along `light_dir`: about X by −φ.
        let (s, c) = ((-phi / 2.0).sin(), (-phi / 2.0).cos());
        doc["nodes"][1]["rotation"] = json!([s, 0.0, 0.0, c]);
        doc
    };
    let plain = render_row(
        &with_light(quad_doc(material(false), std::slice::from_ref(&map), None, true)),
        1,
        Vec3::ZERO,
    )
    .0[0];
    let mapped_doc = with_light(quad_doc(material(true), &[map], None, true));
    let (mapped, stats) = render_row(&mapped_doc, 1, Vec3::ZERO);
    assert_eq!(stats.normal_map_lookups, 1);
    let ratio = mapped[0].x / plain.x;
    let expected = decoded.dot(tilt) / phi.cos();
    assert!(
        (ratio - expected).abs() < 2e-3,
        "MikkTSpace frame: ratio {ratio}, expected {expected}"
    );
    // A glTF mesh without normals is flat, and its normal map still has a frame (MikkTSpace
    // over explicit flat normals).
    let mut bare = mapped_doc.clone();
    bare["meshes"][0]["primitives"][0]["attributes"]
        .as_object_mut()
        .unwrap()
        .remove("NORMAL");
    let (bare_mapped, stats) = render_row(&bare, 1, Vec3::ZERO);
    assert_eq!(stats.normal_map_lookups, 1);
    assert!(
        (bare_mapped[0].x - mapped[0].x).abs() < 1e-5 * mapped[0].x,
        "{bare_mapped:?} {mapped:?}"
    );
    // The same with TANGENT given: (1, 0, 0) with w = 1 is the frame MikkTSpace derives here;
    // w = −1 flips the bitangent, so the map tilts the normal away from the light instead.
    for (w, sign) in [(1.0f32, 1.0f32), (-1.0, -1.0)] {
        let mut doc = mapped_doc.clone();
        let tangents: Vec<u8> = (0..4)
            .flat_map(|_| [1.0f32, 0.0, 0.0, w])
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let offset = {
            let uri = doc["buffers"][0]["uri"].as_str().unwrap().to_string();
            let mut bin = base64::decode(uri.split_once(",").unwrap().1).unwrap();
            let offset = bin.len();
            bin.extend(&tangents);
            doc["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{}", base64::encode(&bin)));
            doc["buffers"][0]["byteLength"] = json!(bin.len());
            offset
        };
        doc["bufferViews"]
            .as_array_mut()
            .unwrap()
            .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": 64}));
        let view = doc["bufferViews"].as_array().unwrap().len() - 1;
        doc["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({"bufferView": view, "componentType": 5126, "count": 4, "type": "VEC4"}));
        let accessor = doc["accessors"].as_array().unwrap().len() - 1;
        doc["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = json!(accessor);
        let given = render_row(&doc, 1, Vec3::ZERO).0[0];
        let flipped = Vec3::new(decoded.x, sign * decoded.y, decoded.z);
        let expected = flipped.dot(tilt).max(0.0) / phi.cos();
        let ratio = given.x / plain.x;
        assert!(
            (ratio - expected).abs() < 2e-3,
            "TANGENT w = {w}: ratio {ratio}, expected {expected}"
        );
    }
}

#[test]
fn emissive_and_occlusion_textures() {
    // Emission: texel × factor × strength; a black, specular-free base adds nothing else.
    let emissive = png_uri(2, 1, &[[255, 0, 0, 255], [0, 0, 255, 255]]);
    let material = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0.0},
        "emissiveTexture": {"index": 0}, "emissiveFactor": [1.0, 0.5, 0.5],
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0},
            "KHR_materials_specular": {"specularFactor": 0.0}}});
    let (row, _) = render_row(&quad_doc(material, &[emissive], None, true), 2, Vec3::splat(0.2));
    assert!(close(row[0], Vec3::new(2.0, 0.0, 0.0), TOL), "{}", row[0]);
    assert!(close(row[1], Vec3::new(0.0, 0.0, 1.0), TOL), "{}", row[1]);
    // Occlusion multiplies the ambient term only: white rough dielectric has ambient
    // reflectance 0.96 + 0.04 = 1; texel 0.25 (linear red) at strength 1 and 0.5.
    let occlusion = png_uri(1, 1, &[[64, 255, 255, 255]]);
    let occ = 64.0 / 255.0;
    for strength in [1.0f32, 0.5] {
        let material = json!({"pbrMetallicRoughness": {"metallicFactor": 0.0},
            "occlusionTexture": {"index": 0, "strength": strength}});
        let (row, _) = render_row(
            &quad_doc(material, std::slice::from_ref(&occlusion), None, false),
            1,
            Vec3::splat(0.2),
        );
        // Without lights the headlight at the eye adds E = 1 head-on (not occluded).
        let expected = Vec3::splat(0.2 * (1.0 + strength * (occ - 1.0)) + 1.0);
        assert!(
            close(row[0], expected, TOL),
            "strength {strength}: {} vs {expected}",
            row[0]
        );
    }
}

#[test]
fn tex_coord_sets_and_the_transform_override() {
    // Texel 0 red, texel 1 green; TEXCOORD_1 is TEXCOORD_0 mirrored in u.
    let tex = png_uri(2, 1, &[[255, 0, 0, 255], [0, 255, 0, 255]]);
    let unlit = |info: Value| {
        json!({"pbrMetallicRoughness": {"baseColorTexture": info},
            "extensions": {"KHR_materials_unlit": {}}})
    };
    let row = |info: Value| {
        render_row(
            &quad_doc(unlit(info), std::slice::from_ref(&tex), None, true),
            2,
            Vec3::ZERO,
        )
        .0
    };
    let (red, green) = (Vec3::X, Vec3::Y);
    let set0 = row(json!({"index": 0}));
    assert!(close(set0[0], red, TOL) && close(set0[1], green, TOL), "{set0:?}");
    let set1 = row(json!({"index": 0, "texCoord": 1}));
    assert!(close(set1[0], green, TOL) && close(set1[1], red, TOL), "{set1:?}");
    let overridden = row(json!({"index": 0, "texCoord": 1,
        "extensions": {"KHR_texture_transform": {"texCoord": 0}}}));
    assert!(
        close(overridden[0], red, TOL),
        "the transform's texCoord wins: {overridden:?}"
    );
    let shifted = row(json!({"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0]}}}));
    assert!(
        close(shifted[0], green, TOL) && close(shifted[1], red, TOL),
        "{shifted:?}"
    );
}

#[test]
fn vertex_colours_in_every_encoding_multiply_the_base_colour() {
    // Unlit, so the pixel is base × COLOR_0 exactly.
    let material = json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 0.5, 1.0]},
        "extensions": {"KHR_materials_unlit": {}}});
    let color = Vec4::new(0.2, 0.6, 1.0, 1.0);
    let encodings = [
        (
            5126,
            "VEC3",
            false,
            (0..4)
                .flat_map(|_| color.truncate().to_array())
                .flat_map(f32::to_le_bytes)
                .collect::<Vec<u8>>(),
        ),
        (
            5121,
            "VEC4",
            true,
            (0..4)
                .flat_map(|_| color.to_array().map(|c| (c * 255.0).round() as u8))
                .collect(),
        ),
        (
            5123,
            "VEC4",
            true,
            (0..4)
                .flat_map(|_| color.to_array().map(|c| (c * 65535.0).round() as u16))
                .flat_map(u16::to_le_bytes)
                .collect(),
        ),
    ];
    for (component, kind, normalized, bytes) in encodings {
        let colors = json!({"bytes": bytes, "componentType": component, "type": kind, "normalized": normalized});
        let (row, _) = render_row(&quad_doc(material.clone(), &[], Some(colors), true), 1, Vec3::ZERO);
        let expected = Vec3::new(0.2, 0.6, 0.5);
        assert!(
            close(row[0], expected, 2e-3),
            "{kind} {component}: {} vs {expected}",
            row[0]
        );
    }
}

#[test]
fn khr_materials_specular_scales_the_dielectric_part_only() {
    let row = |metallic: f32, specular: f32| {
        let material = json!({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": metallic},
            "extensions": {"KHR_materials_specular": {"specularFactor": specular}}});
        render_row(&quad_doc(material, &[], None, true), 1, Vec3::ZERO).0[0]
    };
    assert!(close(row(0.0, 1.0), Vec3::splat(0.5 * 0.96 + 0.04), TOL));
    assert!(
        close(row(0.0, 0.0), Vec3::splat(0.5), TOL),
        "no dielectric reflection, all diffuse"
    );
    assert!(
        close(row(1.0, 0.0), row(1.0, 1.0), 1e-6),
        "a metal's reflection is untouched"
    );
}

#[test]
fn transmissive_gltf_defaults_to_ior_one_and_a_half() {
    let dir = tempfile::tempdir().unwrap();
    let doc = quad_doc(
        json!({"extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}}}),
        &[],
        None,
        false,
    );
    let mut doc = doc;
    doc["extensionsUsed"] = json!(["KHR_materials_transmission"]);
    let scene = rayme::load_scene(&common::write_gltf(dir.path(), "glass", &doc)).unwrap();
    assert_eq!(scene.materials[0].refractive_index, Some(1.5));
    assert_eq!(scene.materials[0].opacity, 0.0);
}

#[test]
fn normalised_lobe_keeps_its_energy_as_the_exponent_changes() {
    // Directional albedo at normal view of ks·(s + 8)/(8π)·(N·H)^s·(N·L), integrated over the
    // hemisphere of light directions in the plane of incidence (the integrand is symmetric
    // in φ for a normal view): the (s + 8)/8 normalisation keeps it within 1–1.08 from s = 0 to
    // s = 4096, where OpenGL's lobe falls by orders of magnitude.
    let albedo = |s: f32, normalized: bool| {
        let nt = 4000;
        let mut sum = 0.0f64;
        for i in 0..nt {
            let theta = (i as f32 + 0.5) / nt as f32 * std::f32::consts::FRAC_PI_2;
            let l = Vec3::new(theta.sin(), 0.0, theta.cos());
            let h = (l + Vec3::Z).normalize();
            let lobe = h.z.powf(s) * if normalized { (s + 8.0) / 8.0 * l.z } else { 1.0 };
            // ∫ over φ is symmetric: 2π; the 1/π of the BRDF in OpenGL's units.
            let d_omega = theta.sin() * (std::f32::consts::FRAC_PI_2 / nt as f32) * 2.0 * std::f32::consts::PI;
            sum += (lobe * d_omega / std::f32::consts::PI) as f64;
        }
        sum as f32
    };
    let samples: Vec<(f32, f32)> = [0.0, 1.0, 8.0, 64.0, 512.0, 4096.0]
        .iter()
        .map(|&s| (s, albedo(s, true)))
        .collect();
    for &(s, a) in &samples {
        assert!((0.99..=1.08).contains(&a), "exponent {s}: albedo {a} ({samples:?})");
    }
    assert!(albedo(4096.0, false) < 0.01, "the unnormalised lobe loses its energy");
}

#[test]
fn clearcoat_is_a_fresnel_weighted_mirror_over_the_base() {
    // Head-on, a coat of factor 1 reflects Schlick's F0 = 0.04 as a mirror (its reflection is
    // the black background) and the base below is seen through 1 − 0.04: a rough dielectric
    // gives (0.96 × base + 0.04) × 0.96. A clearcoat texture of 0 in its red channel removes it.
    let base = Vec3::new(0.8, 0.3, 0.1);
    let dielectric = base * 0.96 + Vec3::splat(0.04);
    let coat_map = png_uri(2, 1, &[[255, 0, 0, 255], [0, 0, 0, 255]]);
    let material = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [base.x, base.y, base.z, 1.0], "metallicFactor": 0.0},
        "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0, "clearcoatTexture": {"index": 0}}}});
    let mut doc = quad_doc(material, &[coat_map], None, true);
    doc["extensionsUsed"]
        .as_array_mut()
        .unwrap()
        .push(json!("KHR_materials_clearcoat"));
    let (row, stats) = render_row(&doc, 4, Vec3::ZERO);
    for &px in &row[..2] {
        assert!(
            close(px, dielectric * 0.96, TOL),
            "coated: {px} vs {}",
            dielectric * 0.96
        );
    }
    for &px in &row[2..] {
        assert!(close(px, dielectric, TOL), "no coat where the texture is 0: {px}");
    }
    assert!(stats.reflection_rays >= 2, "the coat traces mirror rays");
}

#[test]
fn khr_materials_volume_gives_beer_absorption_unless_thin_walled() {
    let dir = tempfile::tempdir().unwrap();
    for (thickness, expect_absorbing) in [(0.5, true), (0.0, false)] {
        let material = json!({
            "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_volume": {"thicknessFactor": thickness, "attenuationDistance": 2.0,
                    "attenuationColor": [0.5, 1.0, 0.25]}}});
        let mut doc = quad_doc(material, &[], None, true);
        for ext in ["KHR_materials_transmission", "KHR_materials_volume"] {
            doc["extensionsUsed"].as_array_mut().unwrap().push(json!(ext));
        }
        let path = common::write_gltf(dir.path(), "volume", &doc);
        let scene = rayme::load_scene(&path).unwrap();
        let absorption = scene.materials[0].absorption;
        let expected = if expect_absorbing {
            Vec3::new(2f32.ln() / 2.0, 0.0, 4f32.ln() / 2.0)
        } else {
            Vec3::ZERO
        };
        assert!(close(absorption, expected, 1e-5), "thickness {thickness}: {absorption}");
    }
}

#[test]
fn rough_transmission_is_blurred_and_keeps_its_light() {
    // A glass pane under a uniform sky, seen head-on: with roughness 0.5 its reflected and
    // refracted rays spread over the lobe (several per pixel, counted as glossy); the light it
    // sends back stays that of the smooth pane (the sky is uniform: blur moves nothing).
    let dir = tempfile::tempdir().unwrap();
    let row = |roughness: f32| {
        let mut doc = quad_doc(
            json!({"pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": roughness},
                   "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}}}),
            &[],
            None,
            false,
        );
        doc["extensionsUsed"] = json!(["KHR_materials_transmission"]);
        let mut scene = rayme::load_scene(&common::write_gltf(dir.path(), "glass", &doc)).unwrap();
        scene.sky = Vec3::ONE;
        common::render_row_head_on(&scene, 4)
    };
    let (sharp, sharp_stats) = row(0.0);
    let (rough, rough_stats) = row(0.5);
    println!(
        "sharp {sharp:?} ({} refracted), rough {rough:?} ({} refracted)",
        sharp_stats.refraction_rays, rough_stats.refraction_rays
    );
    assert_eq!(sharp_stats.glossy_rays, 0);
    assert!(rough_stats.glossy_rays >= 4 * 4, "{}", rough_stats.glossy_rays);
    assert!(
        rough_stats.refraction_rays > 4 * sharp_stats.refraction_rays / 2,
        "{rough_stats:?}"
    );
    for (s, r) in sharp.iter().zip(&rough) {
        assert!(
            s.x > 0.5 && (*s - *r).abs().max_element() < 0.02 * s.x,
            "{s} sharp, {r} rough"
        );
    }
}
