//! Emissive surfaces as area lights against closed forms: a Lambert floor under a polygonal
//! disc light, by Lambert's formula for the irradiance from a polygon of uniform radiance
//! (E = L/2 · Σ over edges of the angle the edge subtends × the cosine between the floor's normal
//! and the normal of the plane through the point and the edge); the sides a material emits from;
//! light drawn by power over many triangles; and no headlight in a scene lit by a lamp.
use crate::common::{self, build};

use glam::{DVec3, Vec3};
use rayme::render::{RenderStats, WhittedSettings};
use rayme::scene::{Material, Primitive, Scene};
use rayme::Backend;

/// Emitter samples per shading point in these tests.
const SAMPLES: u32 = 1024;

/// The disc's radiance, its radius and height.
const RADIANCE: Vec3 = Vec3::new(3.0, 2.0, 1.0);
const RADIUS: f32 = 1.0;
const HEIGHT: f32 = 2.0;
/// Sides of the polygon standing in for the disc (the closed form is the polygon's own).
const SIDES: usize = 48;
const ALBEDO: f32 = 0.8;

/// The disc's corners, counter-clockwise seen from below (so its front faces down).
fn disc_corners() -> Vec<Vec3> {
    (0..SIDES)
        .map(|i| {
            let a = i as f32 * std::f32::consts::TAU / SIDES as f32;
            Vec3::new(RADIUS * a.cos(), HEIGHT, RADIUS * a.sin())
        })
        .collect()
}

/// The disc as a fan of triangles around its centre, of material 1.
fn disc() -> Primitive {
    let mut positions = vec![Vec3::new(0.0, HEIGHT, 0.0)];
    positions.extend(disc_corners());
    let triangles = (0..SIDES as u32)
        .map(|i| [0, 1 + i, 1 + (i + 1) % SIDES as u32])
        .collect();
    Primitive {
        positions,
        triangles,
        material: 1,
        ..Primitive::default()
    }
}

/// A Lambert surface of reflectance [`ALBEDO`]: no ambient, no highlight.
fn lambert() -> Material {
    Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(ALBEDO),
        specular: Vec3::ZERO,
        ..Material::default()
    }
}

/// A Lambert floor under the disc, emitting from its front only unless `double_sided`.
fn scene(double_sided: bool) -> Scene {
    let floor = lambert();
    let lamp = Material {
        emission: RADIANCE,
        double_sided,
        ..build::black()
    };
    build::scene(vec![build::floor(0.0, 20.0, 0), disc()], vec![floor, lamp], vec![])
}

/// Lambert's irradiance at `p` (normal +Y) from a polygon of unit radiance with `corners`.
fn polygon_irradiance(p: Vec3, corners: &[Vec3]) -> f64 {
    let r: Vec<DVec3> = corners.iter().map(|c| (*c - p).as_dvec3().normalize()).collect();
    let mut sum = 0.0;
    for i in 0..r.len() {
        let (a, b) = (r[i], r[(i + 1) % r.len()]);
        let angle = a.dot(b).clamp(-1.0, 1.0).acos();
        sum += angle * a.cross(b).normalize().dot(DVec3::Y);
    }
    0.5 * sum.abs()
}

/// The range of cos θ·cos θ′/d² (what one uniform sample on the disc weighs, up to the disc's
/// area) seen from `p`, over a fine grid of the disc: by Popoviciu's inequality half of it
/// bounds the standard deviation of one sample.
fn weight_range(p: Vec3) -> (f64, f64) {
    let mut range = (f64::INFINITY, 0.0f64);
    for i in 0..=40 {
        for k in 0..=40 {
            let (x, z) = (i as f32 / 20.0 - 1.0, k as f32 / 20.0 - 1.0);
            if x * x + z * z > 1.0 {
                continue;
            }
            let q = Vec3::new(RADIUS * x, HEIGHT, RADIUS * z);
            let d = (q - p).as_dvec3();
            let w = (d.y / d.length()).powi(2) / d.length_squared();
            range = (range.0.min(w), range.1.max(w));
        }
    }
    range
}

fn settings() -> WhittedSettings {
    WhittedSettings {
        background: Vec3::ZERO,
        light_samples: SAMPLES,
        ..WhittedSettings::default()
    }
}

fn row(scene: &Scene, pixels: u32, backend: Backend) -> (Vec<Vec3>, RenderStats) {
    common::render_down(scene, settings(), (1.5, 3.0), pixels, backend)
}

#[test]
fn a_floor_under_a_disc_light_gets_lamberts_irradiance() {
    let pixels = 15;
    let corners = disc_corners();
    for backend in Backend::available() {
        let (row, stats) = row(&scene(false), pixels, backend);
        assert!(
            stats.light_samples >= u64::from(pixels * SAMPLES),
            "{}",
            stats.light_samples
        );
        let mut worst = 0.0f64;
        for (i, p) in row.iter().enumerate() {
            let x = (i as f32 + 0.5) * 3.0 / pixels as f32;
            let at = Vec3::new(x, 0.0, 0.0);
            // Radiance = albedo/π × E; E per unit radiance from the polygon.
            let expected = f64::from(ALBEDO) / std::f64::consts::PI * polygon_irradiance(at, &corners);
            let measured = f64::from(p.x / RADIANCE.x);
            // Three standard deviations of the mean of SAMPLES samples, each at most half the
            // range of its weight × the disc's area × albedo/π (Sobol stratification does better).
            let (lo, hi) = weight_range(at);
            let area = 0.5 * SIDES as f64 * (std::f64::consts::TAU / SIDES as f64).sin() * f64::from(RADIUS).powi(2);
            let sigma = 0.5 * (hi - lo) * area * f64::from(ALBEDO) / std::f64::consts::PI;
            let tolerance = 3.0 * sigma / f64::from(SAMPLES).sqrt() + 1e-6;
            worst = worst.max((measured - expected).abs());
            assert!(
                (measured - expected).abs() <= tolerance,
                "{backend} x {x:.3}: {measured:.5} against Lambert's {expected:.5} (± {tolerance:.5})"
            );
            // The light keeps its colour.
            assert!((p.y / p.x - RADIANCE.y / RADIANCE.x).abs() < 1e-4, "{p}");
        }
        println!("disc light {backend}: largest error {worst:.5}");
    }
}

#[test]
fn a_single_sided_emitter_lights_only_its_front() {
    // Flipped upside down, the lamp faces the sky: the floor stays black, unless the lamp's
    // material is double-sided.
    let flip = |double_sided: bool| {
        let mut s = scene(double_sided);
        for t in &mut s.meshes[1].primitives[0].triangles {
            t.swap(1, 2);
        }
        s
    };
    // Beyond the disc's rim (a double-sided lamp hides the floor under it from the camera).
    let backend = Backend::default_available();
    let beside = |scene: &Scene| common::render_down(scene, settings(), (2.25, 1.5), 3, backend).0;
    let (front, back, both) = (beside(&scene(false)), beside(&flip(false)), beside(&flip(true)));
    for k in 0..3 {
        assert!(front[k].x > 0.05, "{}", front[k]);
        assert_eq!(back[k], Vec3::ZERO, "a back face emits nothing");
        assert!(
            (both[k] - front[k]).abs().max_element() < 0.02 * front[k].x,
            "{} vs {}",
            both[k],
            front[k]
        );
    }
}

#[test]
fn an_occluder_under_the_lamp_casts_a_soft_shadow() {
    // A square of half-side 0.3 halfway up hides from the origin the square of half-side 0.6
    // it projects to on the disc: what is left is Lambert's disc minus Lambert's square.
    let half = 0.3;
    let mut s = scene(false);
    s.materials.push(Material {
        double_sided: false,
        ..build::black()
    });
    s.instances
        .push(rayme::scene::Instance::new("", 2, glam::Mat4::IDENTITY));
    // Facing down, so the camera above looks through its back face.
    let square = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    s.meshes.push(rayme::scene::Mesh {
        name: String::new(),
        primitives: vec![build::quad(square.map(|(x, z)| Vec3::new(half * x, 1.0, half * z)), 2)],
    });
    let hidden: Vec<Vec3> = square
        .iter()
        .map(|&(x, z)| Vec3::new(2.0 * half * x, HEIGHT, 2.0 * half * z))
        .collect();
    let backend = Backend::default_available();
    let under = |scene: &Scene| common::render_down(scene, settings(), (0.0, 0.001), 1, backend).0[0];
    let (open, shaded) = (under(&scene(false)), under(&s));
    let (disc, blocked) = (
        polygon_irradiance(Vec3::ZERO, &disc_corners()),
        polygon_irradiance(Vec3::ZERO, &hidden),
    );
    let expected = (disc - blocked) / disc;
    let measured = f64::from(shaded.x / open.x);
    assert!(
        (measured - expected).abs() < 0.02,
        "the shadow leaves {measured:.4} of the light, Lambert {expected:.4}"
    );
}

#[test]
fn a_scene_lit_by_a_lamp_gets_no_headlight() {
    // The committed Cornell box is lit by its emissive ceiling panel alone.
    let mut scene = rayme::load_scene(&common::scene_path("cornell-box.gltf")).unwrap();
    assert!(scene.lights.is_empty());
    let integrator = |scene: &Scene| {
        rayme::render::WhittedIntegrator::new(scene, WhittedSettings::default(), Vec3::ZERO, 1e-3)
            .lights()
            .len()
    };
    assert_eq!(integrator(&scene), 0);
    let accel = rayme::Accel::build(&scene, Backend::default_available()).unwrap();
    let (film, stats) = rayme::Renderer::new(&scene, &accel)
        .resolution(80, 60)
        .render_with_stats()
        .unwrap();
    assert!(stats.light_samples > 0 && stats.shadow_rays > 0);
    let lamp = film.get(40, 7);
    assert!(lamp.min_element() > 1.0, "the lamp is seen at its radiance: {lamp}");
    drop(accel);
    // Without the emission, the room is unlit and gets its headlight back.
    for m in &mut scene.materials {
        m.emission = Vec3::ZERO;
    }
    assert_eq!(integrator(&scene), 1);
}

#[test]
fn a_textured_emitter_emits_its_texture() {
    // A square lamp of side 2 at height 1 whose `map_Ke` is black over its half x > 0: by
    // symmetry the point below its centre gets exactly half the light of the plain lamp. (Its
    // emission only textured, the scene gets a headlight at the eye above, which the lamp's
    // back hides from the floor.)
    use rayme::scene::{PhongMaps, TextureRef, UvTransform};
    let lamp_square = build::quad(
        [
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(1.0, 1.0, -1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(-1.0, 1.0, 1.0),
        ],
        1,
    );
    let make = |textured: bool| {
        let mut s = scene(false);
        s.meshes[1].primitives[0] = lamp_square.clone();
        if textured {
            s.textures.push(rayme::texture::Texture::new(
                "half",
                2,
                1,
                vec![glam::Vec4::ONE, glam::Vec4::new(0.0, 0.0, 0.0, 1.0)],
            ));
            s.materials[1].phong_maps = Some(Box::new(PhongMaps {
                emission: Some(TextureRef {
                    texture: 0,
                    tex_coord: 0,
                    transform: UvTransform::IDENTITY,
                }),
                ..PhongMaps::default()
            }));
        }
        s
    };
    let settings = WhittedSettings {
        texture_filter: rayme::texture::Filter::Nearest,
        ..settings()
    };
    let backend = Backend::default_available();
    let under = |scene: &Scene| common::render_down(scene, settings, (0.0, 0.001), 1, backend).0[0];
    let (plain, textured) = (under(&make(false)), under(&make(true)));
    let share = textured.x / plain.x;
    println!("textured lamp: {share:.4} of the plain one's light ({textured} / {plain})");
    assert!(
        (share - 0.5).abs() < 0.03,
        "the textured lamp gives {share:.4} of the plain one's light"
    );
}

#[test]
fn the_error_of_a_fixed_sample_count_falls_at_least_as_one_over_root_n() {
    // The Cornell box's soft shadows at 1, 4 and 16 samples per pixel against 256: each
    // fourfold increase must at least halve the RMS error of the displayed values (clamped to
    // 1: the lamp's radiance is 40) (1/√N; the stratified sequences do better), and the image
    // must not depend on the thread count.
    use rayme::render::AntiAliasing;
    let scene = rayme::load_scene(&common::scene_path("cornell-box.gltf")).unwrap();
    let accel = rayme::Accel::build(&scene, Backend::default_available()).unwrap();
    let render = |n: u32, threads: usize| {
        rayme::Renderer::new(&scene, &accel)
            .resolution(48, 36)
            .anti_aliasing(AntiAliasing::Samples(n))
            .threads(threads)
            .render()
            .unwrap()
    };
    let reference = render(256, 2);
    let rmse = |film: &rayme::Film| {
        let sum: f64 = film
            .pixels()
            .iter()
            .zip(reference.pixels())
            .map(|(a, b)| f64::from((a.min(Vec3::ONE) - b.min(Vec3::ONE)).length_squared()) / 3.0)
            .sum();
        (sum / film.pixels().len() as f64).sqrt()
    };
    let errors: Vec<f64> = [1, 4, 16].iter().map(|&n| rmse(&render(n, 2))).collect();
    println!("RMSE at 1, 4, 16 spp against 256: {errors:.5?}");
    assert!(
        errors[1] <= 0.5 * errors[0] && errors[2] <= 0.5 * errors[1],
        "{errors:?}"
    );
    assert!(render(4, 1) == render(4, 2), "the thread count changed the image");
}

#[test]
fn the_cli_takes_a_sample_count_and_refuses_a_bad_one() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("cornell-box.gltf");
    let out = dir.path().join("x.png");
    let size: [&dyn AsRef<std::ffi::OsStr>; 4] = [&"--width", &"16", &"--height", &"12"];
    common::rayme_ok(
        &[
            [
                &"render" as &dyn AsRef<std::ffi::OsStr>,
                &scene,
                &"-o",
                &out,
                &"--spp",
                &"3",
            ]
            .as_slice(),
            &size,
        ]
        .concat(),
    );
    assert!(out.exists());
    for bad in ["0", "4097"] {
        let o = dir.path().join(format!("bad-{bad}.png"));
        let run = common::rayme(
            &[
                [
                    &"render" as &dyn AsRef<std::ffi::OsStr>,
                    &scene,
                    &"-o",
                    &o,
                    &"--spp",
                    &bad,
                ]
                .as_slice(),
                &size,
            ]
            .concat(),
        );
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success() && stderr.contains("--spp"), "{stderr}");
        assert!(!o.exists(), "no output for a refused count");
    }
}

#[test]
fn the_ray_tree_keeps_each_emitters_samples_apart() {
    // The disc lamp, and a small bright square off to the side hidden from the origin by a
    // black square halfway: at the origin the tree says which lamp each sample went to, the
    // hidden one fully occluded and the disc not at all.
    let mut s = scene(false);
    s.materials[1].name = "lamp".into();
    s.materials.push(Material {
        name: "spot".into(),
        emission: Vec3::splat(50.0),
        ..build::black()
    });
    s.materials.push(Material {
        name: "blocker".into(),
        ..build::black()
    });
    let square = |cx: f32, y: f32, half: f32| {
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, z)| Vec3::new(cx + half * x, y, half * z))
    };
    for (material, corners) in [(2, square(3.0, HEIGHT, 0.2)), (3, square(1.5, 1.0, 0.3))] {
        s.instances.push(rayme::scene::Instance::new(
            "",
            s.meshes.len() as u32,
            glam::Mat4::IDENTITY,
        ));
        s.meshes.push(rayme::scene::Mesh {
            name: format!("mesh{material}"),
            primitives: vec![build::quad(corners, material)],
        });
    }
    let accel = rayme::Accel::build(&s, Backend::default_available()).unwrap();
    let camera = rayme::CameraSpec {
        eye: Vec3::new(0.0, 1.5, 0.0),
        target: Vec3::ZERO,
        up: Vec3::Z,
        vfov_deg: 10.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let tree = rayme::Renderer::new(&s, &accel)
        .resolution(9, 9)
        .camera(camera)
        .with_settings(WhittedSettings {
            light_samples: 256,
            ..settings()
        })
        .trace_pixel(4, 4, [0.5, 0.5])
        .unwrap();
    let e = tree.emitters.as_ref().expect("the floor sees the emitters");
    assert_eq!(e.surfaces.len(), 2, "{:?}", e.surfaces);
    let by_name = |suffix: &str| e.surfaces.iter().find(|x| x.name.ends_with(suffix)).unwrap();
    let (lamp, spot) = (by_name("/lamp"), by_name("/spot"));
    assert_eq!(lamp.samples + spot.samples, e.samples);
    assert!(spot.samples > 0 && spot.shadow_rays > 0 && lamp.shadow_rays > 0);
    assert_eq!(spot.occluded, 1.0, "the black square hides the spot");
    assert_eq!(lamp.occluded, 0.0, "nothing is between the floor and the disc");
    assert_eq!(spot.added, [0.0; 3]);
    for k in 0..3 {
        assert!((lamp.added[k] - e.added[k]).abs() <= 1e-6 * e.added[k].abs().max(1.0));
    }
    let expected_occluded = spot.shadow_rays as f32 / e.shadow_rays as f32;
    assert!(
        (e.occluded - expected_occluded).abs() < 1e-5,
        "{} vs {expected_occluded}",
        e.occluded
    );
}

/// Renders the committed Cornell box at 40×30 with the CLI and `extra` flags into
/// `dir/name.exr`, and returns that path.
fn render_small_cornell(dir: &std::path::Path, name: &str, extra: &[&str]) -> std::path::PathBuf {
    let out = dir.join(format!("{name}.exr"));
    let scene = common::scene_path("cornell-box.gltf");
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![
        &"render",
        &scene,
        &"-q",
        &"--width",
        &"40",
        &"--height",
        &"30",
        &"-o",
        &out,
    ];
    args.extend(extra.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
    common::rayme_ok(&args);
    out
}

/// The CLI's `--light-samples` default is 16 a pixel, spread over the camera samples every
/// pixel takes at least, and 4 under adaptive AA (whose noisy pixels take 16 to 64): each
/// anti-aliasing mode renders the committed Cornell box (lit by an emissive lamp) exactly as
/// with that count given, and adaptive AA's default is not 16.
#[test]
fn the_clis_default_light_samples_are_16_over_a_pixels_first_camera_samples() {
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, extra: &[&str]| std::fs::read(render_small_cornell(dir.path(), name, extra)).unwrap();
    for (aa, light_samples) in [
        (["--aa", "none"], "16"),
        (["--aa", "adaptive"], "4"),
        (["--aa", "8"], "2"),
        (["--spp", "32"], "1"),
    ] {
        let default = render("default", &aa);
        let given = render("given", &[aa[0], aa[1], "--light-samples", light_samples]);
        assert!(
            default == given,
            "{aa:?}: the default is not --light-samples {light_samples}"
        );
    }
    assert!(
        render("adaptive", &[]) != render("sixteen", &["--light-samples", "16"]),
        "adaptive AA's default light samples are 16"
    );
}

/// `--seed` draws another scramble of every sample sequence (camera, lens, lamp): seed 0 is
/// the default image, another seed a different image that it gives again on every run, with
/// the same mean brightness within its noise (values clamped to 1, as on a display: the few
/// pixels that see the lamp, 20 times brighter, would otherwise decide the mean).
#[test]
fn the_clis_seed_changes_the_noise_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, extra: &[&str]| -> Vec<f32> {
        let lens = [&["--spp", "4", "--aperture", "0.05"], extra].concat();
        let film = rayme::image_io::load_film(&render_small_cornell(dir.path(), name, &lens)).unwrap();
        film.pixels().iter().flat_map(|p| p.to_array()).collect()
    };
    let default = render("default", &[]);
    assert!(
        render("zero", &["--seed", "0"]) == default,
        "--seed 0 is not the default image"
    );
    let seven = render("seven", &["--seed", "7"]);
    assert!(seven != default, "--seed 7 draws the default samples");
    assert!(
        render("seven-again", &["--seed", "7"]) == seven,
        "--seed 7 is not reproducible"
    );
    let mean = |image: &[f32]| image.iter().map(|&v| f64::from(v.min(1.0))).sum::<f64>() / image.len() as f64;
    let (a, b) = (mean(&default), mean(&seven));
    assert!(
        (a - b).abs() < 0.03 * a,
        "mean brightness {a:.4} with seed 0, {b:.4} with seed 7"
    );
}

#[test]
fn a_surface_seen_in_a_faint_mirror_is_lit_by_its_share_of_light_samples() {
    // A ceiling 20 over a mirror of reflectance 0.3, lit from below by a lamp and a sphere
    // light off to the side, seen in the mirror from 10 above it: its hits take 16 × 0.3 → 5
    // light samples. Their mean must be the light the ceiling gets, measured in the same
    // geometry turned upside down without the mirror (a floor under the lights, seen directly
    // through a field three times as wide, the ceiling being 30 away along the reflected rays)
    // with 256 samples.
    let pixels = 64;
    let lamp_at = |y: f32| {
        let (x, s) = (8.0, 1.5);
        [(-s, -s), (s, -s), (s, s), (-s, s)].map(|(dx, dz)| Vec3::new(x + dx, y, dz))
    };
    let lamp = Material {
        emission: Vec3::splat(40.0),
        ..build::black()
    };
    let sphere = |y: f32| rayme::scene::Light {
        radius: 1.0,
        ..rayme::scene::Light::point(Vec3::new(-8.0, y, 0.0), Vec3::splat(0.5))
    };
    let ceiling = {
        let c = build::floor(20.0, 60.0, 1);
        Primitive {
            triangles: c.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect(),
            ..c
        }
    };
    let mirror = Material {
        reflective_color: Some(Vec3::splat(0.3)),
        ..build::black()
    };
    // Corners in the order that turns the lamp's front up (towards the ceiling), and down.
    let up = {
        let [a, b, c, d] = lamp_at(14.0);
        build::quad([d, c, b, a], 2)
    };
    let seen_in_mirror = build::scene(
        vec![build::floor(0.0, 60.0, 0), ceiling, up],
        vec![mirror, lambert(), lamp.clone()],
        vec![sphere(14.0)],
    );
    let seen_directly = build::scene(
        vec![build::floor(0.0, 60.0, 0), build::quad(lamp_at(6.0), 1)],
        vec![lambert(), lamp],
        vec![sphere(6.0)],
    );
    let with = |light_samples: u32| WhittedSettings {
        background: Vec3::ZERO,
        light_samples,
        ..WhittedSettings::default()
    };
    for backend in Backend::available() {
        let (mirrored, _) = common::render_down(&seen_in_mirror, with(16), (0.0, 2.0), pixels, backend);
        let (direct, _) = common::render_down(&seen_directly, with(256), (0.0, 6.0), pixels, backend);
        let differences: Vec<f64> = mirrored
            .iter()
            .zip(&direct)
            .map(|(m, d)| f64::from(m.x / 0.3 - d.x))
            .collect();
        let n = f64::from(pixels);
        let mean = differences.iter().sum::<f64>() / n;
        let deviation = (differences.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let level = direct.iter().map(|d| f64::from(d.x)).sum::<f64>() / n;
        println!(
            "{backend}: ceiling {level:.4}, mean difference {mean:.5} ± {:.5}",
            deviation / n.sqrt()
        );
        assert!(level > 0.05, "{backend}: the lights barely reach the ceiling ({level})");
        assert!(
            mean.abs() < 4.0 * deviation / n.sqrt() + 1e-3 * level,
            "{backend}: seen in the mirror {mean:+.5} off the ceiling's {level:.4} (± {:.5})",
            deviation / n.sqrt()
        );
    }
}
