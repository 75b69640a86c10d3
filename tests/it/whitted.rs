//! The Whitted light model against closed forms: OpenGL lighting per pixel, shadows through
//! transparent slabs, mirrors, Fresnel-weighted glass, recursion limits, culling, textures, AA.

use crate::common::build;
use glam::{Vec2, Vec3, Vec4};
use rayme::accel::{Accel, Backend};
use rayme::camera::{CameraSpec, PerspectiveCamera};
use rayme::render::optics::FresnelModel;
use rayme::render::{sampling, AntiAliasing, RenderStats, WhittedSettings};
use rayme::scene::{Light, LightKind, Material, Scene, TextureMode};
use rayme::texture::{Filter, Texture};
use rayme::{Film, Renderer};

fn render(
    scene: &Scene,
    camera: CameraSpec,
    (w, h): (u32, u32),
    settings: WhittedSettings,
    aa: AntiAliasing,
) -> (Film, RenderStats) {
    let accel = Accel::build(scene, Backend::default_available()).unwrap();
    Renderer::new(scene, &accel)
        .resolution(w, h)
        .camera(camera)
        .with_settings(settings)
        .anti_aliasing(aa)
        .render_with_stats()
        .unwrap()
}

fn black_background() -> WhittedSettings {
    WhittedSettings {
        background: Vec3::ZERO,
        ..WhittedSettings::default()
    }
}

/// OpenGL's fixed-function lighting, written out independently of rayme's code.
fn opengl_reference(p: Vec3, n: Vec3, v: Vec3, m: &Material, lights: &[Light], global_ambient: Vec3) -> Vec3 {
    let mut c = m.emission + global_ambient * m.ambient;
    for l in lights {
        let (dir_to_light, dist, spot_axis) = match l.kind {
            LightKind::Directional { direction } => (-direction, None, None),
            LightKind::Point { position } => ((position - p).normalize(), Some((position - p).length()), None),
            LightKind::Spot {
                position,
                direction,
                cutoff_deg,
                exponent,
            } => (
                (position - p).normalize(),
                Some((position - p).length()),
                Some((direction, cutoff_deg, exponent)),
            ),
        };
        let att = dist.map_or(1.0, |d| {
            1.0 / (l.attenuation[0] + l.attenuation[1] * d + l.attenuation[2] * d * d)
        });
        let spot = match spot_axis {
            None => 1.0,
            Some((axis, cutoff, e)) => {
                let cos = (-dir_to_light).dot(axis);
                if cos < cutoff.to_radians().cos() {
                    0.0
                } else {
                    cos.powf(e)
                }
            }
        };
        let ndl = n.dot(dir_to_light).max(0.0);
        let h = (dir_to_light + v).normalize();
        let spec = if ndl > 0.0 {
            n.dot(h).max(0.0).powf(m.shininess)
        } else {
            0.0
        };
        c += att * spot * (l.ambient * m.ambient + l.diffuse * m.diffuse * ndl + l.specular * m.specular * spec);
    }
    c
}

#[test]
fn lit_plane_matches_the_opengl_formula_per_pixel() {
    let m = Material {
        ambient: Vec3::new(0.2, 0.1, 0.05),
        diffuse: Vec3::new(0.7, 0.5, 0.3),
        specular: Vec3::new(0.5, 0.5, 0.5),
        shininess: 30.0,
        ..Material::default()
    };
    let point = |att: [f32; 3]| Light {
        ambient: Vec3::splat(0.1),
        attenuation: att,
        ..Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 0.9, 0.8))
    };
    let spot = Light {
        kind: LightKind::Spot {
            position: Vec3::new(0.0, 0.0, 4.0),
            direction: Vec3::new(0.1, 0.0, -1.0).normalize(),
            cutoff_deg: 25.0,
            exponent: 5.0,
        },
        attenuation: [1.0, 0.1, 0.0],
        ..Light::point(Vec3::ZERO, Vec3::ONE)
    };
    let sun = Light {
        kind: LightKind::Directional {
            direction: Vec3::new(0.3, -0.4, -1.0).normalize(),
        },
        ..Light::point(Vec3::ZERO, Vec3::new(0.6, 0.6, 0.7))
    };
    let configs: Vec<(&str, Vec<Light>)> = vec![
        ("point constant", vec![point([1.0, 0.0, 0.0])]),
        ("point linear", vec![point([0.0, 0.5, 0.0])]),
        ("point quadratic", vec![point([0.0, 0.0, 0.2])]),
        ("spot at its cutoff", vec![spot.clone()]),
        ("directional", vec![sun.clone()]),
        ("all", vec![point([1.0, 0.1, 0.01]), spot, sun]),
    ];
    let camera = CameraSpec {
        eye: Vec3::new(0.5, -1.5, 5.0),
        target: Vec3::new(0.0, 0.3, 0.0),
        up: Vec3::Y,
        vfov_deg: 60.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (w, h) = (80, 60);
    let cam = PerspectiveCamera::new(&camera, w, h);
    for (name, lights) in configs {
        let wall = build::quad(
            [
                Vec3::new(-20.0, -20.0, 0.0),
                Vec3::new(20.0, -20.0, 0.0),
                Vec3::new(20.0, 20.0, 0.0),
                Vec3::new(-20.0, 20.0, 0.0),
            ],
            0,
        );
        let mut scene = build::scene(vec![wall], vec![m.clone()], lights.clone());
        scene.ambient = Vec3::splat(0.2);
        let (film, stats) = render(&scene, camera, (w, h), WhittedSettings::default(), AntiAliasing::None);
        let mut bad = 0;
        let mut max_err = 0.0f32;
        for y in 0..h {
            for x in 0..w {
                let ray = cam.ray(x as f32 + 0.5, y as f32 + 0.5);
                let p = ray.at(-ray.origin.z / ray.direction.z);
                let expected = opengl_reference(p, Vec3::Z, -ray.direction, &m, &lights, scene.ambient);
                let err = (film.get(x, y) - expected).abs().max_element();
                max_err = max_err.max(err.min(1.0));
                if err > 1e-3 * expected.max_element().max(1.0) {
                    bad += 1;
                }
            }
        }
        // Only pixels straddling the spot's cutoff may round to the other side.
        let allowed = if name.contains("spot") || name == "all" {
            (w * h) as usize / 100
        } else {
            0
        };
        assert!(
            bad <= allowed,
            "{name}: {bad} pixels differ from the formula (max error {max_err})"
        );
        if name.starts_with("spot") {
            assert!(
                stats.lights_skipped_cone > 500,
                "{name}: the cutoff must be in view: {stats:?}"
            );
        }
    }
}

/// A floor lit at 45° by a directional light, with a slab above it casting its shadow onto the
/// part of the floor the camera sees (the slab itself is out of view).
fn slab_scene(slab: Material, thickness: f32) -> (Scene, CameraSpec) {
    let floor_m = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(0.8),
        specular: Vec3::ZERO,
        ..Material::default()
    };
    let floor = build::floor(0.0, 20.0, 0);
    let slab_box = build::cuboid(Vec3::new(-5.0, 2.0, -5.0), Vec3::new(5.0, 2.0 + thickness, 5.0), 1);
    let sun = Light {
        kind: LightKind::Directional {
            direction: Vec3::new(1.0, -1.0, 0.0).normalize(),
        },
        ..Light::point(Vec3::ZERO, Vec3::ONE)
    };
    let scene = build::scene(vec![floor, slab_box], vec![floor_m, slab], vec![sun]);
    // The camera sits below the slab looking straight down at x = 2; the light reaching that
    // spot crosses the slab from its bottom face to its top face.
    let camera = CameraSpec {
        eye: Vec3::new(2.0, 1.0, 0.0),
        target: Vec3::new(2.0, 0.0, 0.0),
        up: Vec3::Z,
        vfov_deg: 20.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    (scene, camera)
}

#[test]
fn transparent_slab_dims_its_shadow_by_thickness() {
    let lit = 0.8 * std::f32::consts::FRAC_1_SQRT_2; // kd × cos 45°
    let opacity = 0.6f32;
    for thickness in [0.02f32, 0.5, 1.5] {
        let glass = Material {
            opacity,
            refractive_index: Some(1.5),
            ..build::black()
        };
        let (scene, camera) = slab_scene(glass, thickness);
        let (film, _) = render(&scene, camera, (16, 16), WhittedSettings::default(), AntiAliasing::None);
        // The light crosses the slab diagonally: path length thickness·√2.
        let expected = lit
            * (1.0 - opacity).powf(thickness * std::f32::consts::SQRT_2 / rayme::render::SHADOW_REFERENCE_THICKNESS);
        let got = film.get(8, 8).x;
        assert!(
            (got - expected).abs() < 1e-4,
            "thickness {thickness}: {got} vs {expected}"
        );
        assert!(got > 0.0, "a transparent occluder never casts a black shadow");
        if thickness < 0.05 {
            assert!(got > 0.95 * lit, "thin glass barely darkens: {got} vs {lit}");
        }
    }
    // An opaque slab casts a black shadow.
    let (scene, camera) = slab_scene(build::black(), 0.5);
    let (film, _) = render(&scene, camera, (16, 16), WhittedSettings::default(), AntiAliasing::None);
    assert_eq!(film.get(8, 8), Vec3::ZERO);
}

#[test]
fn objects_with_cast_shadow_false_cast_none() {
    let lit = 0.8 * std::f32::consts::FRAC_1_SQRT_2;
    let (scene, camera) = slab_scene(
        Material {
            cast_shadow: false,
            ..build::black()
        },
        0.5,
    );
    let (film, _) = render(&scene, camera, (16, 16), WhittedSettings::default(), AntiAliasing::None);
    assert!((film.get(8, 8).x - lit).abs() < 1e-5);
    // The per-node annotation works the same way, and overrides the material.
    let (mut scene, camera) = slab_scene(build::black(), 0.5);
    scene.instances[1].cast_shadow = Some(false);
    let (film, _) = render(&scene, camera, (16, 16), WhittedSettings::default(), AntiAliasing::None);
    assert!((film.get(8, 8).x - lit).abs() < 1e-5);
}

/// A 10×10 mirror at z = 0 facing +z with `reflectance`, and a large wall emitting `emission`
/// at z = 10 facing it (behind the camera).
fn mirror_scene(reflectance: Vec3, emission: Vec3) -> Scene {
    let mirror = Material {
        reflective_color: Some(reflectance),
        ..build::black()
    };
    let wall = Material {
        emission,
        ..build::black()
    };
    let m = build::quad(
        [
            Vec3::new(-5.0, -5.0, 0.0),
            Vec3::new(5.0, -5.0, 0.0),
            Vec3::new(5.0, 5.0, 0.0),
            Vec3::new(-5.0, 5.0, 0.0),
        ],
        0,
    );
    let w = build::quad(
        [
            Vec3::new(50.0, -50.0, 10.0),
            Vec3::new(-50.0, -50.0, 10.0),
            Vec3::new(-50.0, 50.0, 10.0),
            Vec3::new(50.0, 50.0, 10.0),
        ],
        1,
    );
    build::scene(vec![m, w], vec![mirror, wall], vec![])
}

/// Camera → mirror (at z = 0, facing +z, tilted view) → emissive wall. The mirror reflects the
/// wall with its reflectance.
#[test]
fn mirror_reflects_with_its_reflectance() {
    let e = Vec3::new(0.9, 0.6, 0.3);
    let scene = mirror_scene(Vec3::new(0.6, 0.5, 0.4), e);
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 0.0, 3.0),
        target: Vec3::new(0.2, 0.1, 0.0),
        up: Vec3::Y,
        vfov_deg: 30.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (film, stats) = render(&scene, camera, (20, 20), black_background(), AntiAliasing::None);
    let expected = e * Vec3::new(0.6, 0.5, 0.4);
    for p in film.pixels() {
        assert!((*p - expected).abs().max_element() < 1e-5, "{p} vs {expected}");
    }
    assert_eq!(stats.reflection_rays, 400);
    // --reflection-scale trims it.
    let half = WhittedSettings {
        reflection_scale: 0.5,
        ..black_background()
    };
    let (film, _) = render(&scene, camera, (20, 20), half, AntiAliasing::None);
    assert!((film.get(10, 10) - 0.5 * expected).abs().max_element() < 1e-5);
}

/// A glass pane (index 1.5, fully transparent) before an emissive wall, seen at normal
/// incidence: each face transmits T = 1 − R with R = 0.04, and the light bouncing inside adds
/// a geometric series: E·T²/(1 − R²).
#[test]
fn glass_pane_transmits_by_fresnel() {
    let e = Vec3::splat(0.8);
    let glass = Material {
        opacity: 0.0,
        refractive_index: Some(1.5),
        ..build::black()
    };
    let wall = Material {
        emission: e,
        ..build::black()
    };
    let pane = build::cuboid(Vec3::new(-5.0, -5.0, -0.1), Vec3::new(5.0, 5.0, 0.0), 0);
    let w = build::quad(
        [
            Vec3::new(-50.0, -50.0, -3.0),
            Vec3::new(50.0, -50.0, -3.0),
            Vec3::new(50.0, 50.0, -3.0),
            Vec3::new(-50.0, 50.0, -3.0),
        ],
        1,
    );
    let scene = build::scene(vec![pane, w], vec![glass, wall], vec![]);
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        vfov_deg: 1.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (r, t) = (0.04f32, 0.96f32);
    for model in [FresnelModel::Schlick, FresnelModel::Exact] {
        let deep = WhittedSettings {
            max_depth: 30,
            min_contribution: 1e-7,
            fresnel: model,
            ..black_background()
        };
        let (film, stats) = render(&scene, camera, (3, 3), deep, AntiAliasing::None);
        let got = film.get(1, 1).x;
        let expected = e.x * t * t / (1.0 - r * r);
        assert!((got - expected).abs() < 2e-4, "{model}: {got} vs {expected}");
        assert!(stats.refraction_rays >= 18, "two refractions per pixel at least");
        let trimmed = WhittedSettings {
            refraction_scale: 0.5,
            ..deep
        };
        let (film, _) = render(&scene, camera, (3, 3), trimmed, AntiAliasing::None);
        let expected = e.x * 0.25 * t * t / (1.0 - r * r);
        assert!(
            (film.get(1, 1).x - expected).abs() < 2e-4,
            "refraction scale applies per refraction"
        );
    }
}

#[test]
fn recursion_stops_at_depth_and_contribution() {
    // Two parallel mirrors facing each other: an infinite ray tree without the limits.
    let mirror = Material {
        reflective_color: Some(Vec3::splat(0.5)),
        emission: Vec3::splat(0.1),
        ..build::black()
    };
    let a = build::quad(
        [
            Vec3::new(-50.0, -50.0, 0.0),
            Vec3::new(50.0, -50.0, 0.0),
            Vec3::new(50.0, 50.0, 0.0),
            Vec3::new(-50.0, 50.0, 0.0),
        ],
        0,
    );
    let b = build::quad(
        [
            Vec3::new(50.0, -50.0, 4.0),
            Vec3::new(-50.0, -50.0, 4.0),
            Vec3::new(-50.0, 50.0, 4.0),
            Vec3::new(50.0, 50.0, 4.0),
        ],
        0,
    );
    let scene = build::scene(vec![a, b], vec![mirror], vec![]);
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::Y,
        vfov_deg: 10.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let pixels = 16u64;
    let depth3 = WhittedSettings {
        max_depth: 3,
        min_contribution: 1e-6,
        ..black_background()
    };
    let (film, stats) = render(&scene, camera, (4, 4), depth3, AntiAliasing::None);
    assert_eq!(stats.reflection_rays, 3 * pixels);
    assert_eq!(stats.depth_cutoffs, pixels);
    // The ray tree's sum: 0.1·(1 + 0.5 + 0.25 + 0.125).
    assert!((film.get(2, 2).x - 0.1 * 1.875).abs() < 1e-5);
    // Weights 0.5, 0.25, 0.125 pass a 0.1 threshold; 0.0625 does not.
    let cut = WhittedSettings {
        max_depth: 30,
        min_contribution: 0.1,
        ..black_background()
    };
    let (_, stats) = render(&scene, camera, (4, 4), cut, AntiAliasing::None);
    assert_eq!(stats.reflection_rays, 3 * pixels);
    assert_eq!(stats.contribution_cutoffs, pixels);
    assert_eq!(stats.non_finite_samples, 0);
}

#[test]
fn unreachable_lights_are_skipped_before_any_shadow_ray() {
    let m = Material {
        diffuse: Vec3::ONE,
        ..build::black()
    };
    let floor = build::floor(0.0, 10.0, 0);
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 3.0, 0.01),
        target: Vec3::ZERO,
        up: Vec3::Z,
        vfov_deg: 40.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let far = Light {
        range: Some(5.0),
        ..Light::point(Vec3::new(0.0, 50.0, 0.0), Vec3::ONE)
    };
    let away = Light {
        kind: LightKind::Spot {
            position: Vec3::new(0.0, 2.0, 0.0),
            direction: Vec3::Y,
            cutoff_deg: 30.0,
            exponent: 1.0,
        },
        ..Light::point(Vec3::ZERO, Vec3::ONE)
    };
    let below = Light {
        kind: LightKind::Directional { direction: Vec3::Y },
        ..Light::point(Vec3::ZERO, Vec3::ONE)
    };
    let scene = build::scene(vec![floor], vec![m], vec![far, away, below]);
    let (film, stats) = render(&scene, camera, (8, 8), black_background(), AntiAliasing::None);
    assert_eq!(stats.shadow_rays, 0, "{stats:?}");
    assert_eq!(
        (
            stats.lights_skipped_range,
            stats.lights_skipped_cone,
            stats.lights_skipped_behind
        ),
        (64, 64, 64)
    );
    assert!(film.pixels().iter().all(|p| *p == Vec3::ZERO));
}

#[test]
fn texture_modes_on_a_textured_quad() {
    // A 2×2 texture: red, green / blue, white (alpha ½ on white).
    let texels = vec![
        Vec4::new(1.0, 0.0, 0.0, 1.0),
        Vec4::new(0.0, 1.0, 0.0, 1.0),
        Vec4::new(0.0, 0.0, 1.0, 1.0),
        Vec4::new(1.0, 1.0, 1.0, 0.5),
    ];
    let texture = Texture::new("quads", 2, 2, texels.clone());
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        vfov_deg: 40.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let quad = build::quad(
        [
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, -0.5, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(-0.5, 0.5, 0.0),
        ],
        0,
    );
    let lit = Vec3::new(0.5, 0.4, 0.3); // emission stands in for the lit colour (no lights needed)
    let settings = WhittedSettings {
        texture_filter: Filter::Nearest,
        ..black_background()
    };
    for mode in [
        TextureMode::Replace,
        TextureMode::Modulate,
        TextureMode::Blend,
        TextureMode::Decal,
    ] {
        let m = Material {
            emission: lit,
            diffuse_texture: Some(0),
            texture_mode: mode,
            blend_color: Vec3::new(0.0, 0.5, 1.0),
            ..build::black()
        };
        let mut scene = build::scene(
            vec![quad.clone()],
            vec![m.clone()],
            vec![Light {
                diffuse: Vec3::ZERO,
                specular: Vec3::ZERO,
                ..Light::point(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO)
            }],
        );
        scene.textures.push(texture.clone());
        let (film, stats) = render(&scene, camera, (40, 40), settings, AntiAliasing::None);
        assert!(stats.texture_lookups > 0);
        // The quad spans pixels ~[6, 34); sample the middle of each quadrant.
        for (px, py, texel) in [
            (14u32, 14u32, texels[0]),
            (26, 14, texels[1]),
            (14, 26, texels[2]),
            (26, 26, texels[3]),
        ] {
            let expected = rayme::render::apply_texture(mode, lit, texel, m.blend_color);
            let got = film.get(px, py);
            assert!(
                (got - expected).abs().max_element() < 1e-5,
                "{mode:?} at {px},{py}: {got} vs {expected}"
            );
        }
    }
    assert_eq!(
        rayme::render::apply_texture(TextureMode::Replace, lit, texels[1], Vec3::ZERO),
        Vec3::Y
    );
    let _ = Vec2::ZERO;
}

#[test]
fn adaptive_aa_refines_edges_not_flat_regions() {
    let m = Material {
        diffuse: Vec3::splat(0.7),
        ..build::black()
    };
    let sun = Light {
        kind: LightKind::Directional { direction: -Vec3::Y },
        ..Light::point(Vec3::ZERO, Vec3::ONE)
    };
    let flat = build::scene(vec![build::floor(0.0, 100.0, 0)], vec![m.clone()], vec![sun.clone()]);
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 5.0, 0.01),
        target: Vec3::ZERO,
        up: Vec3::Z,
        vfov_deg: 30.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (_, stats) = render(&flat, camera, (32, 32), black_background(), AntiAliasing::Adaptive);
    assert_eq!(stats.pixels_refined, 0, "a flat region needs no extra samples");
    // One tile: its 33×33 pixel corners and 32×32 centres, two rays a pixel, nothing more.
    assert_eq!(stats.primary_rays, 33 * 33 + 32 * 32);
    // A small floor against the black background has an edge.
    let edged = build::scene(vec![build::floor(0.0, 0.7, 0)], vec![m], vec![sun]);
    let (adaptive, stats) = render(&edged, camera, (32, 32), black_background(), AntiAliasing::Adaptive);
    assert!(
        stats.pixels_refined > 0 && stats.pixels_refined < 32 * 32 / 4,
        "{stats:?}"
    );
    // Every pixel's samples not taken are counted against 64, so the refinement samples are
    // 64 a pixel less those; the rest of the camera rays are the corners and the centres. A
    // pixel whose corners already straddle the edge is refined without tracing its centre.
    let refinement = 64 * 32 * 32 - stats.aa_samples_skipped;
    let centres = stats.primary_rays - 33 * 33 - refinement;
    let refined_by_corners = 32 * 32 - centres;
    assert!(
        refined_by_corners > 0 && refined_by_corners <= stats.pixels_refined,
        "{refined_by_corners} of {} refined pixels skipped their centre",
        stats.pixels_refined
    );
    let (x16, _) = render(&edged, camera, (32, 32), black_background(), AntiAliasing::X16);
    let (x4, _) = render(&edged, camera, (32, 32), black_background(), AntiAliasing::X4);
    let (none, _) = render(&edged, camera, (32, 32), black_background(), AntiAliasing::None);
    let err = |f: &Film| {
        f.pixels()
            .iter()
            .zip(x16.pixels())
            .map(|(a, b)| (*a - *b).length_squared())
            .sum::<f32>()
    };
    assert!(
        err(&adaptive) < err(&x4) && err(&x4) < err(&none),
        "adaptive {} 4x {} none {}",
        err(&adaptive),
        err(&x4),
        err(&none)
    );
    let (again, _) = render(&edged, camera, (32, 32), black_background(), AntiAliasing::Adaptive);
    assert_eq!(adaptive, again, "deterministic");
}

/// A pinhole camera at `eye` looking straight down, −Z up in the image.
fn looking_down(eye: Vec3, vfov_deg: f32) -> CameraSpec {
    CameraSpec {
        eye,
        target: Vec3::new(eye.x, 0.0, eye.z),
        up: -Vec3::Z,
        vfov_deg,
        aperture_radius: 0.0,
        focus_distance: None,
    }
}

/// Settings for a sky-lit scene: `light_samples` sky rays per hit, a black background.
fn sky_settings(light_samples: u32) -> WhittedSettings {
    WhittedSettings {
        light_samples,
        ..black_background()
    }
}

/// A floor under a wide opening in a ceiling: most sky rays reach the sky and a few low ones
/// hit the ceiling, so a pixel's light samples take few distinct values, and its first few
/// samples often agree by chance though it is noisy. Adaptive AA must take enough samples
/// before trusting its error estimate: even at a coarse threshold (0.1) its image is within 2×
/// the error of its most samples everywhere (64 spp). (Trusting a first round of 4 samples
/// gave 4.5×: chance agreement stopped pixels with 4-sample noise.)
#[test]
fn adaptive_aa_does_not_stop_noisy_pixels_whose_first_samples_agree_by_chance() {
    let m = Material {
        diffuse: Vec3::splat(0.7),
        ..build::black()
    };
    // The ceiling at height 1: four slabs around an 8 × 8 opening over the origin.
    let slab = |x0: f32, x1: f32, z0: f32, z1: f32| {
        build::quad(
            [
                Vec3::new(x0, 1.0, z1),
                Vec3::new(x1, 1.0, z1),
                Vec3::new(x1, 1.0, z0),
                Vec3::new(x0, 1.0, z0),
            ],
            0,
        )
    };
    let (h, far) = (4.0, 50.0);
    let mut scene = build::scene(
        vec![
            build::floor(0.0, far, 0),
            slab(-far, far, h, far),
            slab(-far, far, -far, -h),
            slab(-far, -h, -h, h),
            slab(h, far, -h, h),
        ],
        vec![m],
        vec![],
    );
    scene.sky = Vec3::splat(0.5);
    let camera = looking_down(Vec3::new(0.0, 0.9, 0.0), 60.0);
    let settings = sky_settings(4);
    let (w, h) = (32, 32);
    let accel = Accel::build(&scene, Backend::default_available()).unwrap();
    let render = |settings: WhittedSettings, aa: AntiAliasing| {
        Renderer::new(&scene, &accel)
            .resolution(w, h)
            .camera(camera)
            .with_settings(settings)
            .anti_aliasing(aa)
            .aa_threshold(0.1)
            .render()
            .unwrap()
    };
    let converged = render(
        WhittedSettings {
            light_samples: 64,
            ..settings
        },
        AntiAliasing::Samples(256),
    );
    // RMS error in display values, what the threshold is in.
    let err = |f: &Film| {
        let sum: f32 = f
            .pixels()
            .iter()
            .zip(converged.pixels())
            .map(|(a, b)| {
                let (a, b) = (sampling::display(*a), sampling::display(*b));
                (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>() / 3.0
            })
            .sum();
        (sum / (w * h) as f32).sqrt()
    };
    let adaptive = err(&render(settings, AntiAliasing::Adaptive));
    let most = err(&render(
        settings,
        AntiAliasing::Samples(sampling::ADAPTIVE_MAX_SAMPLES as u32),
    ));
    assert!(adaptive < 2.0 * most, "adaptive at 0.1: {adaptive}; 64 spp: {most}");
}

#[test]
fn adaptive_aa_samples_noisy_light_by_its_error_and_flat_light_once() {
    // A floor under a uniform sky, seen from above, with a low wall standing on it along the
    // image's left edge: on an open floor every sky ray reaches the sky, so every sample of a
    // pixel is the same; beside the wall, the share of the sky a point sees is estimated from
    // a few rays and varies from sample to sample.
    let m = Material {
        diffuse: Vec3::splat(0.7),
        ..build::black()
    };
    let wall = build::quad(
        [
            Vec3::new(-0.2, 0.0, -5.0),
            Vec3::new(-0.2, 0.0, 5.0),
            Vec3::new(-0.2, 0.3, 5.0),
            Vec3::new(-0.2, 0.3, -5.0),
        ],
        0,
    );
    let lit_by_sky = |prims| {
        let mut scene = build::scene(prims, vec![m.clone()], vec![]);
        scene.sky = Vec3::splat(0.8);
        scene
    };
    let camera = looking_down(Vec3::new(2.0, 6.0, 0.0), 40.0);
    let settings = sky_settings(2);
    let size = (32, 32);
    let pixels = 32 * 32;
    let max = sampling::ADAPTIVE_MAX_SAMPLES as u64;
    let first = u64::from(sampling::NOISY_FIRST_ROUND);
    // The open floor: every pixel stops after its first round.
    let open = lit_by_sky(vec![build::floor(0.0, 100.0, 0)]);
    let (_, stats) = render(&open, camera, size, settings, AntiAliasing::Adaptive);
    assert_eq!(stats.aa_samples_skipped, (max - first) * pixels, "{stats:?}");
    // Beside the wall, pixels take more, far from it few, and the image is closer to the
    // converged one than the same number of samples spread evenly.
    let walled = lit_by_sky(vec![build::floor(0.0, 100.0, 0), wall]);
    let (adaptive, stats) = render(&walled, camera, size, settings, AntiAliasing::Adaptive);
    let taken = max * pixels - stats.aa_samples_skipped;
    assert!(
        taken > first * pixels && taken < max * pixels / 2,
        "{taken} samples for {pixels} pixels"
    );
    let even = (taken / pixels) as u32;
    let (uniform, _) = render(&walled, camera, size, settings, AntiAliasing::Samples(even));
    let (converged, _) = render(&walled, camera, size, settings, AntiAliasing::Samples(256));
    let err = |f: &Film| {
        let sum: f32 = f
            .pixels()
            .iter()
            .zip(converged.pixels())
            .map(|(a, b)| (*a - *b).length_squared())
            .sum();
        (sum / pixels as f32).sqrt()
    };
    println!(
        "adaptive {} ({taken} samples), {even} spp {}",
        err(&adaptive),
        err(&uniform)
    );
    assert!(
        err(&adaptive) < err(&uniform),
        "adaptive {} against {even} spp {}",
        err(&adaptive),
        err(&uniform)
    );
}

#[test]
fn exr_keeps_linear_hdr_values() {
    let m = Material {
        emission: Vec3::new(3.0, 0.25, 1.5),
        ..build::black()
    };
    let scene = build::scene(
        vec![build::floor(0.0, 100.0, 0)],
        vec![m],
        vec![Light::point(Vec3::new(0.0, 5.0, 0.0), Vec3::ZERO)],
    );
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 5.0, 0.01),
        target: Vec3::ZERO,
        up: Vec3::Z,
        vfov_deg: 30.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (film, _) = render(&scene, camera, (8, 6), black_background(), AntiAliasing::None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hdr.exr");
    rayme::save_film(&film, &path).unwrap();
    let back = rayme::image_io::load_film(&path).unwrap();
    assert_eq!((back.width(), back.height()), (8, 6));
    for (a, b) in film.pixels().iter().zip(back.pixels()) {
        assert!((*a - *b).abs().max_element() < 1e-6, "{a} vs {b}");
    }
    assert!(back.get(3, 3).x > 2.9, "values above 1 survive");
}

#[test]
fn secondary_falloff_dims_reflections_with_distance() {
    // The mirror test scene: the wall is 10 units from the mirror along the reflected rays
    // near the image centre; 1/(1 + k·d) with k = 0.1 halves the reflection.
    let e = Vec3::splat(0.8);
    let scene = mirror_scene(Vec3::ONE, e);
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 0.0, 3.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        vfov_deg: 1.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (off, _) = render(&scene, camera, (3, 3), black_background(), AntiAliasing::None);
    assert!(
        (off.get(1, 1).x - 0.8).abs() < 1e-5,
        "off by default: radiance does not fade"
    );
    let on = WhittedSettings {
        secondary_falloff: 0.1,
        ..black_background()
    };
    let (film, _) = render(&scene, camera, (3, 3), on, AntiAliasing::None);
    assert!((film.get(1, 1).x - 0.4).abs() < 1e-3, "{}", film.get(1, 1).x);
}

#[test]
fn trilinear_filtering_averages_distant_texture_detail() {
    // A 64×64 checker on a floor seen from far away: each pixel covers many texels, so
    // trilinear filtering returns the mean (0.5); nearest sampling aliases to 0 or 1.
    let texels: Vec<Vec4> = (0..64 * 64)
        .map(|i: usize| {
            if (i % 64 + i / 64).is_multiple_of(2) {
                Vec4::ONE
            } else {
                Vec4::new(0.0, 0.0, 0.0, 1.0)
            }
        })
        .collect();
    let m = Material {
        emission: Vec3::ONE,
        diffuse_texture: Some(0),
        texture_mode: TextureMode::Modulate,
        ..build::black()
    };
    let mut scene = build::scene(
        vec![build::floor(0.0, 1.0, 0)],
        vec![m],
        vec![Light::point(Vec3::new(0.0, 9.0, 0.0), Vec3::ZERO)],
    );
    scene.textures.push(Texture::new("checker", 64, 64, texels));
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 30.0, 0.001),
        target: Vec3::ZERO,
        up: Vec3::Z,
        vfov_deg: 3.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let centre = |filter: Filter| {
        let (film, _) = render(
            &scene,
            camera,
            (8, 8),
            WhittedSettings {
                texture_filter: filter,
                ..black_background()
            },
            AntiAliasing::None,
        );
        film.pixels().iter().map(|p| p.x).collect::<Vec<f32>>()
    };
    let tri = centre(Filter::Trilinear);
    assert!(tri.iter().all(|&v| (v - 0.5).abs() < 0.05), "trilinear: {tri:?}");
    let nearest = centre(Filter::Nearest);
    assert!(nearest.iter().all(|&v| v == 0.0 || v == 1.0), "nearest: {nearest:?}");
    // Close up (a pixel covers less than a texel) trilinear shows the texels themselves.
    let near_cam = CameraSpec {
        eye: Vec3::new(0.0, 0.3, 0.001),
        target: Vec3::ZERO,
        up: Vec3::Z,
        vfov_deg: 20.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (film, _) = render(&scene, near_cam, (8, 8), black_background(), AntiAliasing::None);
    let spread = film.pixels().iter().map(|p| p.x).fold(0.0f32, f32::max)
        - film.pixels().iter().map(|p| p.x).fold(1.0f32, f32::min);
    assert!(spread > 0.6, "magnified checker keeps its contrast: {spread}");
}
