//! glTF alpha modes and single-sided materials against closed forms: back faces culled for
//! camera rays but casting shadows, alpha-masked shadows pixel-exact away from the cut, coverage
//! (BLEND) mixing what lies behind, on every backend this build has.
use crate::common;

use crate::common::build;
use glam::{Vec3, Vec4};
use rayme::accel::Backend;
use rayme::render::RenderStats;
use rayme::scene::{AlphaMode, Material, PbrMaterial, Primitive, Scene, TextureRef, UvTransform};
use rayme::texture::Texture;

/// A horizontal quad at height `y` over x ∈ [x0, x1], z ∈ [−1, 1]; facing up unless `down`.
/// u runs along +x.
fn slab(y: f32, x0: f32, x1: f32, down: bool, material: u32) -> Primitive {
    let mut corners = [
        Vec3::new(x0, y, 1.0),
        Vec3::new(x1, y, 1.0),
        Vec3::new(x1, y, -1.0),
        Vec3::new(x0, y, -1.0),
    ];
    let mut p = build::quad(corners, material);
    if down {
        corners.reverse();
        p = build::quad(corners, material);
        // Keep u along +x after reversing the corners.
        p.uvs.reverse();
    }
    p
}

/// An unlit PBR material of colour `base` (alpha included), with `mode`, sidedness and an
/// optional base colour texture (index 0).
fn unlit(base: Vec4, mode: AlphaMode, double_sided: bool, texture: bool) -> Material {
    Material {
        alpha_mode: mode,
        double_sided,
        pbr: Some(PbrMaterial {
            base_color: base,
            base_color_texture: texture.then_some(TextureRef {
                texture: 0,
                tex_coord: 0,
                transform: UvTransform::IDENTITY,
            }),
            unlit: true,
            ..PbrMaterial::default()
        }),
        ..Material::default()
    }
}

/// The default Phong floor material (diffuse 0.8), lit directly only.
fn floor_material() -> Material {
    Material {
        ambient: Vec3::ZERO,
        ..Material::default()
    }
}

/// Looks straight down at (`x`, 0, 0) from height 10, seeing `width` world units across in
/// `pixels` × 1 pixels (image right = +x).
fn render_down(scene: &Scene, x: f32, width: f32, pixels: u32, backend: Backend) -> (Vec<Vec3>, RenderStats) {
    common::render_down(scene, common::exact_settings(), (x, width), pixels, backend)
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-3
}

#[test]
fn single_sided_back_faces_are_invisible_but_cast_shadows() {
    let red = Vec4::new(1.0, 0.0, 0.0, 1.0);
    for backend in Backend::available() {
        let case = |occluder: Option<(bool, bool)>| {
            let mut prims = vec![build::floor(0.0, 5.0, 0)];
            let mut materials = vec![floor_material()];
            if let Some((down, double_sided)) = occluder {
                prims.push(slab(1.0, -2.0, 2.0, down, 1));
                materials.push(unlit(red, AlphaMode::Opaque, double_sided, false));
            }
            let scene = build::scene(prims, materials, vec![build::sun(-Vec3::Y)]);
            render_down(&scene, 0.0, 1.0, 2, backend)
        };
        let lit = case(None).0[0];
        assert!(close(lit, Vec3::splat(0.8)), "{lit}");
        // Facing away from the camera, single-sided: the camera sees the floor, in its shadow.
        let (culled, stats) = case(Some((true, false)));
        assert!(close(culled[0], Vec3::ZERO), "{backend}: {}", culled[0]);
        assert_eq!(stats.back_faces_culled, 2, "{backend}");
        // Double-sided: its back face is seen (unlit, so red from either side).
        assert!(close(case(Some((true, true))).0[0], red.truncate()), "{backend}");
        // Facing the camera: seen, single-sided or not.
        assert!(close(case(Some((false, false))).0[0], red.truncate()), "{backend}");
    }
}

#[test]
fn alpha_masked_shadows_are_pixel_exact() {
    // An occluder at height 1 over x ∈ [0.5, 1.5], opaque for x < 1 and cut out beyond (a 2×1
    // texture, alpha 1 | 0, mask at 0.5); light travelling along (1, −1, 0): its shadow on the
    // floor would cover x ∈ [1.5, 2.5), and the cut-out half of it is lit.
    let texture = Texture::new(
        "mask",
        2,
        1,
        vec![Vec4::new(0.0, 1.0, 0.0, 1.0), Vec4::new(0.0, 1.0, 0.0, 0.0)],
    );
    let lit = 0.8 * std::f32::consts::FRAC_1_SQRT_2;
    for backend in Backend::available() {
        for (mode, expect_lit_half) in [(AlphaMode::Mask { cutoff: 0.5 }, true), (AlphaMode::Opaque, false)] {
            let mut scene = build::scene(
                vec![build::floor(0.0, 5.0, 0), slab(1.0, 0.5, 1.5, false, 1)],
                vec![floor_material(), unlit(Vec4::ONE, mode, true, true)],
                vec![build::sun(Vec3::new(1.0, -1.0, 0.0))],
            );
            scene.textures.push(texture.clone());
            let (row, stats) = render_down(&scene, 2.0, 1.0, 8, backend);
            for (i, px) in row.iter().enumerate() {
                let expected = if i >= 4 && expect_lit_half { lit } else { 0.0 };
                // The pixels at the cut's shadow edge (3 and 4) are left out.
                if i == 3 || i == 4 {
                    continue;
                }
                assert!(close(*px, Vec3::splat(expected)), "{backend} {mode:?} pixel {i}: {px}");
            }
            if matches!(mode, AlphaMode::Mask { .. }) {
                assert!(stats.alpha_tests > 0, "{backend}");
            }
            // Straight down onto the occluder: its opaque half is seen (green), the floor
            // through the cut half, lit by light that passes the cut too.
            let mut overhead = scene.clone();
            overhead.lights = vec![build::sun(-Vec3::Y)];
            let (row, _) = render_down(&overhead, 1.0, 0.5, 4, backend);
            assert!(close(row[0], Vec3::Y), "{backend} {mode:?}: {}", row[0]);
            let through = if expect_lit_half { Vec3::splat(0.8) } else { Vec3::Y };
            assert!(close(row[3], through), "{backend} {mode:?}: {}", row[3]);
        }
    }
}

#[test]
fn blend_is_coverage_for_camera_and_shadow_rays() {
    // Alpha 0.25 red over a floor lit from straight above: the floor keeps 0.75 of the light
    // (0.8 × 0.75), and the camera sees 0.25 of the red and 0.75 of the floor.
    for backend in Backend::available() {
        let scene = build::scene(
            vec![build::floor(0.0, 5.0, 0), slab(1.0, -2.0, 2.0, false, 1)],
            vec![
                floor_material(),
                unlit(Vec4::new(1.0, 0.0, 0.0, 0.25), AlphaMode::Blend, true, false),
            ],
            vec![build::sun(-Vec3::Y)],
        );
        let (row, stats) = render_down(&scene, 0.0, 1.0, 1, backend);
        let floor = 0.8 * 0.75;
        let expected = Vec3::new(0.25, 0.0, 0.0) + Vec3::splat(0.75 * floor);
        assert!(close(row[0], expected), "{backend}: {} vs {expected}", row[0]);
        assert!(stats.pass_through_rays >= 1, "{backend}");
        assert_eq!(stats.refraction_rays, 0, "coverage, not glass");
    }
}

#[test]
fn gltf_alpha_mode_cutoff_and_sides_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = common::gltf_doc(dir.path(), "t", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["materials"] = serde_json::json!([
        {"alphaMode": "MASK", "alphaCutoff": 0.3},
        {"alphaMode": "MASK"},
        {"alphaMode": "BLEND", "doubleSided": true, "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.5]}},
        {}
    ]);
    let scene = rayme::load_scene(&common::write_gltf(dir.path(), "t", &doc)).unwrap();
    let m = &scene.materials;
    assert_eq!(m[0].alpha_mode, AlphaMode::Mask { cutoff: 0.3 });
    assert_eq!(
        m[1].alpha_mode,
        AlphaMode::Mask { cutoff: 0.5 },
        "glTF's default cutoff"
    );
    assert_eq!((m[2].alpha_mode, m[2].double_sided), (AlphaMode::Blend, true));
    assert_eq!(m[2].opacity, 1.0, "BLEND alpha is coverage, not the glass opacity");
    assert_eq!((m[3].alpha_mode, m[3].double_sided), (AlphaMode::Opaque, false));
}

#[test]
fn a_tinted_volume_tints_what_is_seen_through_it_and_its_shadow_by_beers_law() {
    // A clear box (opacity 0, index 1: no Fresnel, no bending) 1 unit thick over a lit floor;
    // its volume keeps (0.5, 0.8, 1) of the light per unit (KHR_materials_volume's
    // attenuationColor at attenuationDistance 1). The floor under it is lit through 1 unit and
    // seen through 1 unit: 0.8 × colour². Beside the box it is 0.8.
    let color = Vec3::new(0.5, 0.8, 1.0);
    let glass = Material {
        opacity: 0.0,
        refractive_index: Some(1.0),
        absorption: Material::absorption_for(color, 1.0),
        ..build::black()
    };
    for backend in Backend::available() {
        let scene = build::scene(
            vec![
                build::floor(0.0, 5.0, 0),
                build::cuboid(Vec3::new(-1.0, 1.0, -1.0), Vec3::new(0.0, 2.0, 1.0), 1),
            ],
            vec![floor_material(), glass.clone()],
            vec![build::sun(-Vec3::Y)],
        );
        let (row, _) = render_down(&scene, 0.0, 1.0, 4, backend);
        let under = 0.8 * color * color;
        assert!(close(row[0], under), "{backend}: under the box {} vs {under}", row[0]);
        assert!(close(row[3], Vec3::splat(0.8)), "{backend}: beside the box {}", row[3]);
    }
    assert_eq!(Material::absorption_for(color, f32::INFINITY), Vec3::ZERO);
}
