//! Lights with a size against closed forms: a sphere light and a sun's disc behind the straight
//! edge of a half-plane. Seen from a floor point, the light is a cone of angular radius θ and
//! the edge a great circle at angular distance δ from its axis; the visible share of a small
//! cone is that of a disc cut by a chord, 1 − (θ²·acos(δ/θ) − δ·√(θ² − δ²)) / (πθ²).
use crate::common::{self, build};

use glam::Vec3;
use rayme::render::{RenderStats, WhittedSettings};
use rayme::scene::{Light, LightKind, Material, Scene};
use rayme::{Accel, Backend, CameraSpec, Renderer};

/// Shadow samples per light and point in these tests.
const SAMPLES: u32 = 1024;

/// The visible share of a cone of angular radius `theta` whose axis lies at signed angular
/// distance `delta` on the open side of an edge (small-angle form).
fn visible_share(theta: f32, delta: f32) -> f32 {
    if delta >= theta {
        return 1.0;
    }
    if delta <= -theta {
        return 0.0;
    }
    let d = delta;
    let hidden = (theta * theta * (d / theta).acos() - d * (theta * theta - d * d).sqrt())
        / (std::f32::consts::PI * theta * theta);
    (1.0 - hidden).clamp(0.0, 1.0)
}

/// Floor (diffuse 0.8, no ambient) and, at height 2, a single-sided half-plane over x < 0 that
/// faces down: the camera above looks through its back, shadow rays from the floor stop on it.
fn scene(light: Light, occluded: bool) -> Scene {
    let floor = Material {
        ambient: Vec3::ZERO,
        ..Material::default()
    };
    let occluder = Material {
        double_sided: false,
        ..build::black()
    };
    let mut prims = vec![build::floor(0.0, 8.0, 0)];
    if occluded {
        prims.push(build::quad(
            [
                Vec3::new(-10.0, 2.0, -10.0),
                Vec3::new(0.0, 2.0, -10.0),
                Vec3::new(0.0, 2.0, 10.0),
                Vec3::new(-10.0, 2.0, 10.0),
            ],
            1,
        ));
    }
    build::scene(prims, vec![floor, occluder], vec![light])
}

/// The floor's colour at x = −1 … 1 (`pixels` across, seen straight down) with [`SAMPLES`]
/// light samples.
fn row(scene: &Scene, pixels: u32, backend: Backend) -> (Vec<Vec3>, RenderStats) {
    let settings = WhittedSettings {
        background: Vec3::ZERO,
        light_samples: SAMPLES,
        ..WhittedSettings::default()
    };
    common::render_down(scene, settings, (0.0, 2.0), pixels, backend)
}

/// The floor x of pixel `i` of [`row`].
fn pixel_x(i: u32, pixels: u32) -> f32 {
    -1.0 + (i as f32 + 0.5) * 2.0 / pixels as f32
}

/// Checks the soft shadow of `light` against `share(x)`, the closed-form visible share at floor
/// point x, with `theta_at(x)` the light's angular radius there (its square bounds the
/// small-angle form's error).
fn check(name: &str, light: Light, share: impl Fn(f32) -> f32, theta_at: impl Fn(f32) -> f32) {
    let pixels = 41;
    for backend in Backend::available() {
        let (soft, stats) = row(&scene(light.clone(), true), pixels, backend);
        let (open, _) = row(&scene(light.clone(), false), pixels, backend);
        let point = Light {
            radius: 0.0,
            angular_diameter_deg: 0.0,
            ..light.clone()
        };
        let (hard, _) = row(&scene(point.clone(), false), pixels, backend);
        assert!(stats.light_samples > 0, "{name}: no light samples");
        // Unoccluded, the light lights the floor exactly as the point light of its intensity.
        assert_eq!(
            open, hard,
            "{name} {backend}: a sized light's power differs from the point light's"
        );
        let mut penumbra = 0;
        let mut worst = 0.0f32;
        for i in 0..pixels {
            let x = pixel_x(i, pixels);
            let expected = share(x);
            let measured = soft[i as usize].x / open[i as usize].x;
            // Three standard deviations of SAMPLES independent samples (stratified ones do
            // better), plus the small-angle form's error.
            let tolerance = 3.0 * (expected * (1.0 - expected) / SAMPLES as f32).sqrt() + theta_at(x).powi(2) + 1e-4;
            assert!(
                (measured - expected).abs() <= tolerance,
                "{name} {backend} x {x:.3}: visible {measured:.4}, closed form {expected:.4} (± {tolerance:.4})"
            );
            worst = worst.max((measured - expected).abs());
            if expected > 0.02 && expected < 0.98 {
                penumbra += 1;
                // The colour is grey: the visible share times the point light's shading.
                assert!((soft[i as usize].x - soft[i as usize].z).abs() < 1e-6);
            }
            if expected == 0.0 || expected == 1.0 {
                assert_eq!(
                    measured, expected,
                    "{name} {backend} x {x:.3}: umbra and light are exact"
                );
            }
        }
        println!("{name} {backend}: {penumbra} penumbra pixels, largest error {worst:.4}");
        assert!(penumbra >= 5, "{name}: the penumbra spans only {penumbra} pixels");
    }
}

#[test]
fn a_sphere_lights_penumbra_behind_an_edge_matches_the_closed_form() {
    let (light, share, theta) = sphere_light();
    check("sphere", light, share, theta);
}

/// A sphere light over the edge, its closed-form visible share at floor point x and its
/// angular radius there.
fn sphere_light() -> (Light, impl Fn(f32) -> f32, impl Fn(f32) -> f32 + Copy) {
    let (centre, radius) = (Vec3::new(0.0, 4.0, 0.0), 0.4);
    let light = Light {
        radius,
        ..Light::point(centre, Vec3::ONE)
    };
    let theta = move |x: f32| (radius / Vec3::new(-x, 4.0, 0.0).length()).asin();
    // The plane through the floor point and the edge (the z axis at height 2) has normal
    // (2, x)/|(2, x)|; the centre's direction (−x, 4) lies at sin δ = 2x / (|(2, x)|·|(−x, 4)|).
    let delta = |x: f32| (2.0 * x / ((4.0 + x * x).sqrt() * (16.0 + x * x).sqrt())).asin();
    (light, move |x| visible_share(theta(x), delta(x)), theta)
}

/// The visible share of [`sphere_light`] each of `pixels` pixels across the penumbra measures
/// with `spp` camera samples and one shadow ray each, drawn with `seed`: the shadowed render
/// over the open one.
fn measured_shares(light: &Light, pixels: u32, spp: u32, seed: u32) -> Vec<f32> {
    let [soft, open] = [true, false].map(|occluded| {
        let settings = WhittedSettings {
            background: Vec3::ZERO,
            light_samples: 1,
            seed: rayme::math::SampleSeed(seed),
            ..WhittedSettings::default()
        };
        let aa = rayme::render::AntiAliasing::Samples(spp);
        let scene = scene(light.clone(), occluded);
        common::render_down_with(&scene, (settings, aa), (0.0, 2.0), pixels, Backend::default_available()).0
    });
    soft.iter().zip(&open).map(|(s, o)| s.x / o.x).collect()
}

/// The pixels of [`measured_shares`]' row inside the penumbra (expected share 0.05-0.95), with
/// each one's expected share: `share`'s mean over the pixel's width.
fn penumbra_pixels(share: impl Fn(f32) -> f32, pixels: u32) -> Vec<(usize, f32)> {
    let width = 2.0 / pixels as f32;
    let mean_share = |i: u32| {
        (0..64)
            .map(|k| share(-1.0 + (i as f32 + (k as f32 + 0.5) / 64.0) * width))
            .sum::<f32>()
            / 64.0
    };
    let penumbra: Vec<_> = (0..pixels)
        .map(|i| (i as usize, mean_share(i)))
        .filter(|(_, expected)| (0.05..0.95).contains(expected))
        .collect();
    assert!(penumbra.len() >= 5, "the penumbra spans only {} pixels", penumbra.len());
    penumbra
}

/// The RMS error of `measured` over the `penumbra`'s pixels.
fn penumbra_rms(measured: &[f32], penumbra: &[(usize, f32)]) -> f64 {
    let squared: f64 = penumbra
        .iter()
        .map(|&(i, expected)| f64::from(measured[i] - expected).powi(2))
        .sum();
    (squared / penumbra.len() as f64).sqrt()
}

#[test]
fn a_pixels_light_samples_are_stratified_across_its_camera_samples() {
    // 64 camera samples with one shadow ray each: were each camera sample's light sample drawn
    // from a sequence of its own, the penumbra's error would be that of 64 independent samples,
    // √(p(1 − p)/64) on average. Drawn from one sequence for the pixel, the 64 points are a net
    // over the light's cone, and the error falls well below that.
    let (light, share, _) = sphere_light();
    let (pixels, spp) = (41, 64);
    let penumbra = penumbra_pixels(share, pixels);
    let rms = penumbra_rms(&measured_shares(&light, pixels, spp, 0), &penumbra);
    let variance: f64 = penumbra
        .iter()
        .map(|&(_, p)| f64::from(p * (1.0 - p)) / f64::from(spp))
        .sum();
    let independent = (variance / penumbra.len() as f64).sqrt();
    println!(
        "{} penumbra pixels: RMS error {rms:.4}, independent samples' {independent:.4}",
        penumbra.len()
    );
    assert!(
        rms < 0.5 * independent,
        "RMS error {rms:.4} against independent samples' {independent:.4}"
    );
}

#[test]
fn renders_with_different_seeds_have_independent_noise() {
    // Under 8 seeds, 4 camera samples and one shadow ray each. Were the seeds to draw the same
    // points, or correlated ones, their images' average would keep the error of one; drawn
    // independently, its error is about 1/√8 = 0.35 of one's.
    let (light, share, _) = sphere_light();
    let (pixels, spp, seeds) = (81, 4, 8);
    let penumbra = penumbra_pixels(share, pixels);
    let renders: Vec<Vec<f32>> = (0..seeds)
        .map(|seed| measured_shares(&light, pixels, spp, seed))
        .collect();
    assert_ne!(renders[0], renders[1], "seeds 0 and 1 drew the same samples");
    let errors: Vec<f64> = renders.iter().map(|r| penumbra_rms(r, &penumbra)).collect();
    let single = errors.iter().sum::<f64>() / f64::from(seeds);
    let average: Vec<f32> = (0..pixels as usize)
        .map(|i| renders.iter().map(|r| r[i]).sum::<f32>() / seeds as f32)
        .collect();
    let averaged = penumbra_rms(&average, &penumbra);
    println!("RMS error of one seed {single:.4} (each {errors:.4?}), of the {seeds} seeds' average {averaged:.4}");
    assert!(
        averaged < 0.6 * single,
        "averaging {seeds} seeds took the error from {single:.4} to {averaged:.4} only"
    );
}

#[test]
fn a_suns_disc_softens_its_shadow_by_its_angular_diameter() {
    let light = Light {
        kind: LightKind::Directional { direction: -Vec3::Y },
        angular_diameter_deg: 12.0,
        ..Light::point(Vec3::ZERO, Vec3::ONE)
    };
    let theta = 6f32.to_radians();
    // Straight up from the floor point, the edge's plane lies at sin δ = x / |(2, x)|.
    let delta = |x: f32| (x / (4.0 + x * x).sqrt()).asin();
    check("sun", light, |x| visible_share(theta, delta(x)), |_| theta);
}

#[test]
fn trace_pixel_reports_a_sized_lights_samples_and_visible_share() {
    let light = Light {
        radius: 0.4,
        ..Light::point(Vec3::new(0.0, 4.0, 0.0), Vec3::ONE)
    };
    let s = scene(light, true);
    let accel = Accel::build(&s, Backend::default_available()).unwrap();
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 10.0, 0.0),
        target: Vec3::ZERO,
        up: -Vec3::Z,
        vfov_deg: 2.0 * (1.0f32 / 41.0 / 10.0).atan().to_degrees(),
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let renderer = Renderer::new(&s, &accel)
        .resolution(41, 1)
        .camera(camera)
        .with_settings(WhittedSettings {
            background: Vec3::ZERO,
            light_samples: SAMPLES,
            ..WhittedSettings::default()
        });
    // The middle pixel looks at x = 0, where the edge halves the light.
    let tree = renderer.trace_pixel(20, 0, [0.5, 0.5]).unwrap();
    let shadow = tree.lights[0].shadow_ray.as_ref().unwrap();
    assert_eq!(shadow.samples, SAMPLES);
    assert!((shadow.visibility - 0.5).abs() < 0.03, "{}", shadow.visibility);
    // The ray tree's single-ray path agrees with the render's batched one.
    let (film, _) = renderer.render_with_stats().unwrap();
    assert!((film.get(20, 0).x - tree.radiance[0]).abs() < 1e-6);
}

#[test]
fn settings_files_and_gltf_extras_give_lights_a_size() {
    let dir = tempfile::tempdir().unwrap();
    let obj = common::write(dir.path(), "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let settings = |lights: &str| common::write(dir.path(), "t.rayme.json", format!("{{\"lights\": [{lights}]}}"));
    settings(
        r#"{"type": "point", "position": [0, 2, 0], "radius": 0.25},
           {"type": "directional", "direction": [0, -1, 0], "angular_diameter_deg": 0.53}"#,
    );
    let lit = rayme::load_scene_lit(&obj, None, Default::default()).unwrap();
    let lights = &lit.scene.lights;
    assert_eq!((lights[0].radius, lights[1].angular_diameter_deg), (0.25, 0.53));
    for (bad, why) in [
        (r#"{"type": "point", "position": [0, 2, 0], "radius": -1}"#, "radius -1"),
        (
            r#"{"type": "directional", "direction": [0, -1, 0], "radius": 1}"#,
            "is for point and spot",
        ),
        (
            r#"{"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0], "angular_diameter_deg": 1}"#,
            "is for directional",
        ),
        (
            r#"{"type": "directional", "direction": [0, -1, 0], "angular_diameter_deg": 200}"#,
            "below 180",
        ),
    ] {
        settings(bad);
        let err = rayme::load_scene_lit(&obj, None, Default::default())
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("t.rayme.json") && err.contains(why), "{err}");
    }
    // glTF: KHR_lights_punctual with extras.
    let mut doc = common::gltf_doc(dir.path(), "g", &common::TRIANGLE, None);
    let light_doc = |extras: serde_json::Value| {
        serde_json::json!({"lights": [
            {"type": "point", "intensity": 1.0, "extras": extras},
            {"type": "directional", "extras": {"angular_diameter_deg": 0.53}}
        ]})
    };
    doc["extensionsUsed"] = serde_json::json!(["KHR_lights_punctual"]);
    doc["extensions"] = serde_json::json!({"KHR_lights_punctual": light_doc(serde_json::json!({"radius": 0.5}))});
    doc["nodes"].as_array_mut().unwrap().extend([
        serde_json::json!({"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 3, 0]}),
        serde_json::json!({"extensions": {"KHR_lights_punctual": {"light": 1}}}),
    ]);
    let n = doc["nodes"].as_array().unwrap().len();
    doc["scenes"][0]["nodes"] = serde_json::json!((0..n).collect::<Vec<_>>());
    let scene = rayme::load_scene(&common::write_gltf(dir.path(), "g", &doc)).unwrap();
    assert_eq!(scene.lights.len(), 2);
    assert_eq!(
        (scene.lights[0].radius, scene.lights[1].angular_diameter_deg),
        (0.5, 0.53)
    );
    doc["extensions"] = serde_json::json!({"KHR_lights_punctual": light_doc(serde_json::json!({"radius": -2}))});
    let err = rayme::load_scene(&common::write_gltf(dir.path(), "g", &doc))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("g.gltf") && err.contains("radius -2"), "{err}");
    // The CLI names its flag.
    let out = common::rayme(&[
        &"render",
        &obj,
        &"-o",
        &dir.path().join("x.png"),
        &"--light-samples",
        &"0",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("--light-samples"), "{stderr}");
}
