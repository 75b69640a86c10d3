//! Numerical stability under stress: shadow acne, light leaks through seams, scenes far from
//! the origin and at extreme scales, grazing light, degenerate-looking geometry, and glass that
//! traps rays. Every backend must pass; figures are printed for the record.
use crate::common;

use crate::common::build;
use glam::{Mat4, Vec3};
use rayme::accel::{Accel, Backend, BuildOptions};
use rayme::camera::CameraSpec;
use rayme::render::{AntiAliasing, RenderStats, WhittedSettings};
use rayme::scene::{Light, LightKind, Material, Scene};
use rayme::{Film, Renderer};

/// Offsets from the origin and uniform scales the scenes are moved to.
const OFFSETS: [f32; 5] = [0.0, 1.0, 1e3, 1e5, 1e6];
const SCALES: [f32; 4] = [1e-3, 1e-1, 1e1, 1e3];

/// Every backend configuration: Embree default and robust, and the BVH.
fn configurations() -> Vec<(String, Backend, BuildOptions)> {
    let mut out = vec![("bvh".to_string(), Backend::Bvh, BuildOptions::default())];
    if Backend::Embree.is_available() {
        out.push(("embree".into(), Backend::Embree, BuildOptions::default()));
        out.push((
            "embree-robust".into(),
            Backend::Embree,
            BuildOptions {
                robust: true,
                ..BuildOptions::default()
            },
        ));
    }
    out
}

fn render(
    scene: &Scene,
    camera: CameraSpec,
    size: (u32, u32),
    backend: Backend,
    options: BuildOptions,
    settings: WhittedSettings,
) -> (Film, RenderStats) {
    let accel = Accel::build_with(scene, backend, options).unwrap();
    Renderer::new(scene, &accel)
        .resolution(size.0, size.1)
        .camera(camera)
        .with_settings(settings)
        .render_with_stats()
        .unwrap()
}

/// Applies `m` to every vertex, light and camera of the scene.
fn transform_scene(scene: &Scene, camera: &CameraSpec, m: Mat4) -> (Scene, CameraSpec) {
    let mut s = scene.clone();
    for mesh in &mut s.meshes {
        for p in &mut mesh.primitives {
            for v in &mut p.positions {
                *v = m.transform_point3(*v);
            }
        }
    }
    let scale = m.transform_vector3(Vec3::X).length();
    for l in &mut s.lights {
        match &mut l.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => {
                *position = m.transform_point3(*position)
            }
            LightKind::Directional { .. } => {}
        }
        // Keep the falloff over the scaled distances the same.
        l.attenuation = [
            l.attenuation[0],
            l.attenuation[1] / scale,
            l.attenuation[2] / (scale * scale),
        ];
        l.range = l.range.map(|r| r * scale);
    }
    let cam = CameraSpec {
        eye: m.transform_point3(camera.eye),
        target: m.transform_point3(camera.target),
        ..*camera
    };
    (s, cam)
}

/// A lit floor and the exact colour every pixel must have: kd·cos θ under a directional light.
fn floor_scene(light_elevation_deg: f32) -> (Scene, CameraSpec, f32) {
    // A little ambient light so that every floor pixel, lit or (wrongly) shadowed, is non-zero
    // while the background is black.
    let m = Material {
        diffuse: Vec3::splat(0.9),
        ambient: Vec3::splat(0.1),
        ..build::black()
    };
    // A tessellated floor: shadow rays start on many shared edges and vertices.
    let mut prims = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            let (x0, z0) = (-2.0 + i as f32, -2.0 + j as f32);
            prims.push(build::quad(
                [
                    Vec3::new(x0, 0.0, z0 + 1.0),
                    Vec3::new(x0 + 1.0, 0.0, z0 + 1.0),
                    Vec3::new(x0 + 1.0, 0.0, z0),
                    Vec3::new(x0, 0.0, z0),
                ],
                0,
            ));
        }
    }
    let e = light_elevation_deg.to_radians();
    let sun = Light {
        kind: LightKind::Directional {
            direction: -Vec3::new(e.cos(), e.sin(), 0.3 * e.cos()).normalize(),
        },
        ..Light::point(Vec3::ZERO, Vec3::ONE)
    };
    let cos = Vec3::Y.dot(-match sun.kind {
        LightKind::Directional { direction } => direction,
        _ => unreachable!(),
    });
    let mut scene = build::scene(prims, vec![m], vec![sun]);
    scene.ambient = Vec3::splat(0.1);
    let camera = CameraSpec {
        eye: Vec3::new(0.3, 1.5, 2.5),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::Y,
        vfov_deg: 50.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    (scene, camera, 0.01 + 0.9 * cos)
}

#[test]
fn no_shadow_acne_at_any_offset_scale_or_grazing_angle() {
    for elevation in [60.0f32, 20.0, 5.0] {
        let (scene, camera, expected) = floor_scene(elevation);
        // Offsets at scale 1, scales at the origin, and both together where f32 can still hold
        // the scene (a 4 mm scene 1e6 units out is below the float spacing there).
        let placements = OFFSETS
            .iter()
            .map(|&o| (o, 1.0))
            .chain(SCALES.iter().map(|&s| (0.0, s)))
            .chain([(1e3, 1e1), (1e5, 1e3), (1e3, 1e-1)]);
        for (offset, scale) in placements {
            {
                let m = Mat4::from_translation(Vec3::splat(offset)) * Mat4::from_scale(Vec3::splat(scale));
                let (s, cam) = transform_scene(&scene, &camera, m);
                for (name, backend, options) in configurations() {
                    let settings = WhittedSettings {
                        background: Vec3::ZERO,
                        ..WhittedSettings::default()
                    };
                    let (film, stats) = render(&s, cam, (48, 32), backend, options, settings);
                    let floor_pixels: Vec<f32> = film.pixels().iter().map(|p| p.x).filter(|&v| v > 0.0).collect();
                    let acne = floor_pixels.iter().filter(|&&v| v < expected - 1e-3).count();
                    assert!(floor_pixels.len() > 500, "floor not in view");
                    assert_eq!(acne, 0, "{name}: shadow acne on {acne} of {} pixels at offset {offset}, scale {scale}, elevation {elevation}°", floor_pixels.len());
                    assert_eq!(stats.non_finite_samples, 0);
                }
            }
        }
    }
}

/// A closed box room lit only from outside: any light inside is a leak through a seam.
#[test]
fn no_light_leaks_through_closed_seams() {
    let wall = Material {
        diffuse: Vec3::ONE,
        ambient: Vec3::ZERO,
        ..build::black()
    };
    // Inward-facing faces: a cuboid seen from inside; the faces share edges and corners exactly.
    let room = build::cuboid(Vec3::splat(-1.0), Vec3::splat(1.0), 0);
    let lights = vec![
        Light::point(Vec3::new(0.0, 3.0, 0.0), Vec3::ONE),
        Light::point(Vec3::new(1.5, 1.5, 1.5), Vec3::ONE), // aimed along the corner diagonal
        Light {
            kind: LightKind::Directional {
                direction: Vec3::new(-1.0, -1.0, -1.0).normalize(),
            },
            ..Light::point(Vec3::ZERO, Vec3::ONE)
        },
    ];
    let scene = build::scene(vec![room], vec![wall], lights);
    for &offset in &OFFSETS {
        for &scale in &[1e-2f32, 1.0, 1e2] {
            // Skip placements f32 cannot represent: the room must span at least 1000 float steps.
            let spacing = offset * f32::EPSILON;
            if offset > 0.0 && 2.0 * scale / spacing < 1000.0 {
                println!(
                    "offset {offset:e} scale {scale:e}: skipped, the room spans {:.0} float steps",
                    2.0 * scale / spacing
                );
                continue;
            }
            let m = Mat4::from_translation(Vec3::splat(offset)) * Mat4::from_scale(Vec3::splat(scale));
            // Look into the corner where three seams meet.
            let camera = CameraSpec {
                eye: Vec3::new(-0.5, -0.5, -0.5),
                target: Vec3::splat(1.0),
                up: Vec3::Y,
                vfov_deg: 80.0,
                aperture_radius: 0.0,
                focus_distance: None,
            };
            let (s, cam) = transform_scene(&scene, &camera, m);
            for (name, backend, options) in configurations() {
                let (film, _) = render(
                    &s,
                    cam,
                    (64, 64),
                    backend,
                    options,
                    WhittedSettings {
                        background: Vec3::ONE,
                        ..WhittedSettings::default()
                    },
                );
                let leaks = film.pixels().iter().filter(|p| p.max_element() > 0.0).count();
                println!("{name}: offset {offset:e} scale {scale:e}: {leaks} leaking pixels");
                // Watertight configurations may not leak where the room spans many float steps;
                // a 2 cm room 1e3 units out spans only ~300, where a pixel or two may slip
                // (reported above). Embree's default mode is not watertight: bounded loosely.
                let resolvable = scale >= 1.0 || offset == 0.0;
                let allowed = match (name.as_str(), resolvable) {
                    ("embree", _) => 8,
                    (_, true) => 0,
                    (_, false) => 4,
                };
                assert!(
                    leaks <= allowed,
                    "{name}: {leaks} pixels see light through the seams at offset {offset}, scale {scale}"
                );
            }
        }
    }
}

fn psnr(a: &Film, b: &Film) -> f64 {
    let (x, y) = (a.to_srgb8(), b.to_srgb8());
    let mse = x
        .iter()
        .zip(&y)
        .map(|(&p, &q)| (p as f64 - q as f64).powi(2))
        .sum::<f64>()
        / x.len() as f64;
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    }
}

#[test]
fn translated_renders_stay_close_to_the_original() {
    // Cornell box (5.5 units): at 1e6 from the origin a float step is 0.0625, so geometry itself
    // is quantised; the difference must grow gracefully, never blow up.
    let path = common::scene_path("cornell-box.gltf");
    let mut scene = rayme::load_scene(&path).unwrap();
    // Bake instances so the translation applies to vertices (as a far-away file would be).
    scene = common::flatten_instances(&scene);
    let camera = scene.cameras[0];
    let size = (96, 72);
    // Minimum PSNR against the untranslated render, per offset.
    let floor_db = [(1.0f32, 40.0f64), (1e3, 33.0), (1e5, 30.0), (1e6, 20.0)];
    for (name, backend, options) in configurations() {
        let (reference, _) = render(&scene, camera, size, backend, options, WhittedSettings::default());
        for &(offset, min_db) in &floor_db {
            let (s, cam) = transform_scene(
                &scene,
                &camera,
                Mat4::from_translation(Vec3::new(offset, -offset, offset)),
            );
            let (film, stats) = render(&s, cam, size, backend, options, WhittedSettings::default());
            let db = psnr(&film, &reference);
            if std::env::var_os("RAYME_DUMP").is_some() {
                rayme::save_film(&film, std::path::Path::new(&format!("/tmp/st_{name}_{offset}.png"))).unwrap();
                rayme::save_film(&reference, std::path::Path::new(&format!("/tmp/st_{name}_ref.png"))).unwrap();
            }
            println!("{name}: offset {offset:e}: PSNR {db:.1} dB against the untranslated render");
            assert_eq!(stats.non_finite_samples, 0);
            assert!(db >= min_db, "{name}: offset {offset}: PSNR {db:.1} dB < {min_db}");
        }
    }
}

#[test]
fn tiny_huge_and_coplanar_triangles_render_cleanly() {
    let red = Material {
        diffuse: Vec3::X,
        ..build::black()
    };
    let blue = Material {
        diffuse: Vec3::Z,
        ..build::black()
    };
    // Two coplanar overlapping quads (z-fighting), a huge triangle and a tiny one.
    let a = build::quad(
        [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        0,
    );
    let b = build::quad(
        [
            Vec3::new(-0.5, -1.5, 0.0),
            Vec3::new(1.5, -1.5, 0.0),
            Vec3::new(1.5, 0.5, 0.0),
            Vec3::new(-0.5, 0.5, 0.0),
        ],
        1,
    );
    let huge = rayme::scene::Primitive {
        positions: vec![
            Vec3::new(-1e7, -1e7, -5.0),
            Vec3::new(1e7, -1e7, -5.0),
            Vec3::new(0.0, 1e7, -5.0),
        ],
        triangles: vec![[0, 1, 2]],
        material: 0,
        ..Default::default()
    };
    let tiny = rayme::scene::Primitive {
        positions: vec![
            Vec3::new(0.2, 0.2, 0.5),
            Vec3::new(0.2 + 1e-6, 0.2, 0.5),
            Vec3::new(0.2, 0.2 + 1e-6, 0.5),
        ],
        triangles: vec![[0, 1, 2]],
        material: 1,
        ..Default::default()
    };
    let scene = build::scene(
        vec![a, b, huge, tiny],
        vec![red, blue],
        vec![Light::point(Vec3::new(0.3, 0.2, 4.0), Vec3::ONE)],
    );
    let camera = CameraSpec {
        eye: Vec3::new(0.1, 0.1, 3.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        vfov_deg: 60.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    for (name, backend, options) in configurations() {
        let (film, stats) = render(&scene, camera, (64, 64), backend, options, WhittedSettings::default());
        assert_eq!(stats.non_finite_samples, 0, "{name}");
        assert_eq!(film.non_finite_count(), 0, "{name}");
        // Every camera ray hits something: the huge triangle fills the background.
        let background = WhittedSettings::default().background;
        assert!(
            film.pixels().iter().all(|p| *p != background),
            "{name}: a ray slipped past the huge triangle"
        );
        // In the overlap, z-fighting may pick either quad but never a shadow from the other.
        let overlap = film.get(36, 30);
        assert!(
            overlap.x > 0.5 || overlap.z > 0.5,
            "{name}: overlap pixel {overlap} is shadowed"
        );
    }
}

#[test]
fn glass_that_traps_rays_terminates_without_nan() {
    let glass = Material {
        opacity: 0.0,
        refractive_index: Some(1.5),
        specular: Vec3::splat(0.5),
        shininess: 80.0,
        ..build::black()
    };
    let water = Material {
        opacity: 0.1,
        refractive_index: Some(1.33),
        ..build::black()
    };
    let floor = Material {
        diffuse: Vec3::splat(0.7),
        ..Material::default()
    };
    let prims = vec![
        build::floor(-1.0, 10.0, 2),
        build::cuboid(Vec3::splat(-0.8), Vec3::splat(0.8), 0), // thick glass block
        build::cuboid(Vec3::new(-0.4, -0.4, -0.4), Vec3::new(0.4, 0.4, 0.4), 1), // water nested inside
        build::cuboid(Vec3::new(1.0, -1.0, -0.5), Vec3::new(1.001, 0.5, 0.5), 0), // a 1 mm pane
    ];
    let scene = build::scene(
        prims,
        vec![glass, water, floor],
        vec![Light::point(Vec3::new(2.0, 4.0, 3.0), Vec3::ONE)],
    );
    for &(eye, vfov) in &[(Vec3::new(2.5, 1.2, 3.0), 50.0f32), (Vec3::new(0.05, 0.02, 0.1), 120.0)] {
        let camera = CameraSpec {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: vfov,
            aperture_radius: 0.0,
            focus_distance: None,
        };
        for (name, backend, options) in configurations() {
            // Deep recursion; the default contribution cut keeps the Fresnel tree finite while
            // total internal reflection (weight 1) runs until the depth bound.
            let settings = WhittedSettings {
                max_depth: 64,
                ..WhittedSettings::default()
            };
            let (film, stats) = render(&scene, camera, (40, 30), backend, options, settings);
            assert_eq!(stats.non_finite_samples, 0, "{name}");
            assert_eq!(film.non_finite_count(), 0, "{name}");
            assert!(
                stats.refraction_rays > 0 && stats.total_internal_reflections > 0,
                "{name}: {stats:?}"
            );
            // Every branch ends at the depth bound at the latest: at most 64 rays per branch.
            assert!(
                stats.reflection_rays + stats.refraction_rays <= 1200 * 64 * 64,
                "{name}: {stats:?}"
            );
        }
    }
}

#[test]
fn committed_scenes_render_without_non_finite_samples() {
    for name in [
        "cornell-box.gltf",
        "cornell-box.glb",
        "mirror-table.gltf",
        "still-life.obj",
    ] {
        let path = common::scene_path(name);
        let scene = rayme::load_scene_lit(&path, None, Default::default()).unwrap().scene;
        let camera = scene
            .cameras
            .first()
            .copied()
            .unwrap_or_else(|| CameraSpec::framing(&scene.bounds()));
        for (cfg, backend, options) in configurations() {
            let accel = Accel::build_with(&scene, backend, options).unwrap();
            let (film, stats) = Renderer::new(&scene, &accel)
                .resolution(80, 60)
                .camera(camera)
                .anti_aliasing(AntiAliasing::Adaptive)
                .render_with_stats()
                .unwrap();
            assert_eq!(
                (stats.non_finite_samples, film.non_finite_count()),
                (0, 0),
                "{name} ({cfg})"
            );
        }
    }
}

#[test]
fn shadow_rays_starting_on_edges_and_vertices_do_not_hit_their_surface() {
    use rayme::accel::{Accelerator, Hit};
    use rayme::math::Ray;
    let (scene, _, _) = floor_scene(30.0);
    // Barycentric positions at the three vertices, the three edge midpoints and the centre.
    let spots = [
        (0.0, 0.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (0.5, 0.0),
        (0.0, 0.5),
        (0.5, 0.5),
        (1.0 / 3.0, 1.0 / 3.0),
    ];
    for &offset in &[0.0f32, 1e3, 1e5] {
        let m = Mat4::from_translation(Vec3::splat(offset));
        let camera = CameraSpec {
            eye: Vec3::Y,
            target: Vec3::ZERO,
            up: Vec3::Z,
            vfov_deg: 40.0,
            aperture_radius: 0.0,
            focus_distance: None,
        };
        let (s, _) = transform_scene(&scene, &camera, m);
        let geometry = rayme::render::ShadingGeometry::new(&s);
        for (name, backend, options) in configurations() {
            let accel = Accel::build_with(&s, backend, options).unwrap();
            let mut blocked = 0;
            let mut total = 0;
            for id in 0..geometry.table().len() as u32 {
                for triangle in 0..2u32 {
                    for &(u, v) in &spots {
                        let hit = Hit {
                            t: 1.0,
                            u,
                            v,
                            geometry: id,
                            triangle,
                        };
                        // The incoming direction only orients the normal: arriving from above.
                        let probe = Ray::new(Vec3::ZERO, -Vec3::Y);
                        let si = rayme::render::surface_interaction(&geometry, &probe, &hit);
                        for light in [
                            Vec3::new(0.0, 5.0, 0.0),
                            Vec3::new(30.0, 1.0, -20.0),
                            Vec3::new(-3.0, 0.05, 4.0),
                        ] {
                            let (ray, _) =
                                rayme::render::spawn::spawn_ray_to(si.p, si.p_error, si.ng, m.transform_point3(light));
                            total += 1;
                            if accel.occluded(&ray) {
                                blocked += 1;
                                if std::env::var_os("RAYME_DBG").is_some() {
                                    eprintln!(
                                        "{name}: uv ({u},{v}) light {light} origin {} hit {:?}",
                                        ray.origin,
                                        accel.intersect(&ray)
                                    );
                                }
                            }
                        }
                    }
                }
            }
            assert_eq!(
                blocked, 0,
                "{name}: {blocked} of {total} shadow rays from vertices/edges hit the floor at offset {offset}"
            );
        }
    }
}
