//! A uniform sky against closed forms: an open floor sees all of it, a floor beside a wall the
//! share a wall of height h at distance x leaves, ½·(1 + x/√(x² + h²)) (one minus the view
//! factor of an infinitely long strip, ½·(sin 90° − sin atan(x/h))).
use crate::common::{self, build};

use glam::Vec3;
use rayme::render::{RenderStats, WhittedSettings};
use rayme::scene::{Material, Scene};
use rayme::Backend;

/// Sky rays per shading point in these tests.
const SAMPLES: u32 = 1024;

const SKY: Vec3 = Vec3::new(0.25, 0.5, 1.0);

/// A floor (diffuse 0.8, no ambient) under the sky, with no light, and a wall of height 1 at
/// x = 0 along z when `wall`.
fn scene(wall: bool) -> Scene {
    let floor = Material {
        ambient: Vec3::ZERO,
        ..Material::default()
    };
    let mut prims = vec![build::floor(0.0, 60.0, 0)];
    if wall {
        prims.push(build::quad(
            [
                Vec3::new(0.0, 0.0, 50.0),
                Vec3::new(0.0, 0.0, -50.0),
                Vec3::new(0.0, 1.0, -50.0),
                Vec3::new(0.0, 1.0, 50.0),
            ],
            1,
        ));
    }
    let mut s = build::scene(prims, vec![floor, build::black()], vec![]);
    s.sky = SKY;
    s
}

/// The floor's colour at x from `x0` to `x0` + 2 (`pixels` across, seen straight down).
fn row(scene: &Scene, x0: f32, pixels: u32, backend: Backend) -> (Vec<Vec3>, RenderStats) {
    common::render_down(scene, sky_settings(None), (x0 + 1.0, 2.0), pixels, backend)
}

/// Black background, [`SAMPLES`] rays per hit, and `ambient_occlusion`.
fn sky_settings(ambient_occlusion: Option<f32>) -> WhittedSettings {
    WhittedSettings {
        background: Vec3::ZERO,
        light_samples: SAMPLES,
        ambient_occlusion,
        ..WhittedSettings::default()
    }
}

#[test]
fn an_open_floor_under_a_sky_is_its_albedo_times_the_sky() {
    for backend in Backend::available() {
        let (pixels, stats) = row(&scene(false), -1.0, 9, backend);
        assert_eq!(stats.sky_rays, 9 * u64::from(SAMPLES));
        for p in pixels {
            // No headlight: the sky alone lights the floor.
            assert!((p - 0.8 * SKY).abs().max_element() < 1e-6, "{backend}: {p}");
        }
    }
}

#[test]
fn a_wall_occludes_the_sky_as_its_view_factor_says() {
    let pixels = 21;
    for backend in Backend::available() {
        let (row, _) = row(&scene(true), 0.05, pixels, backend);
        let mut worst = 0.0f32;
        for (i, p) in row.iter().enumerate() {
            let x = 0.05 + (i as f32 + 0.5) * 2.0 / pixels as f32;
            let expected = 0.5 * (1.0 + x / (x * x + 1.0).sqrt());
            let measured = p.z / (0.8 * SKY.z);
            // Three standard deviations of SAMPLES independent samples, plus the wall's finite
            // length (50 units either side: the strip's missing ends hide under 0.005).
            let tolerance = 3.0 * (expected * (1.0 - expected) / SAMPLES as f32).sqrt() + 0.005;
            worst = worst.max((measured - expected).abs());
            assert!(
                (measured - expected).abs() <= tolerance,
                "{backend} x {x:.3}: sky seen {measured:.4}, closed form {expected:.4} (± {tolerance:.4})"
            );
            assert!((p.x / p.z - SKY.x / SKY.z).abs() < 1e-5, "the sky's colour is kept");
        }
        println!("wall AO {backend}: largest error {worst:.4}");
    }
}

#[test]
fn the_cli_reads_a_sky_and_rays_that_miss_see_it() {
    let dir = tempfile::tempdir().unwrap();
    let obj = common::write(dir.path(), "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    // A camera looking away from the triangle: every ray misses.
    let camera = common::write(
        dir.path(),
        "cam.json",
        r#"{"eye": [0, 0, 1], "target": [0, 0, 5], "up": [0, 1, 0], "vfov_deg": 30}"#,
    );
    let exr = dir.path().join("sky.exr");
    let common_args: [&dyn AsRef<std::ffi::OsStr>; 8] =
        [&"render", &obj, &"-o", &exr, &"--camera", &camera, &"--width", &"8"];
    common::rayme_ok(
        &[
            common_args.as_slice(),
            &[&"--height", &"6", &"-q", &"--sky", &"0.25,0.5,1"],
        ]
        .concat(),
    );
    let film = rayme::image_io::load_film(&exr).unwrap();
    assert!((film.get(3, 3) - SKY).abs().max_element() < 1e-6, "{}", film.get(3, 3));
    // --background wins over the sky.
    common::rayme_ok(
        &[
            common_args.as_slice(),
            &[
                &"--height",
                &"6",
                &"-q",
                &"--sky",
                &"0.25,0.5,1",
                &"--background",
                &"0,0,0",
            ],
        ]
        .concat(),
    );
    assert_eq!(rayme::image_io::load_film(&exr).unwrap().get(3, 3), Vec3::ZERO);
    // Settings files carry one too; a negative sky is an error naming the file.
    common::write(dir.path(), "t.rayme.json", r#"{"sky": [0.1, 0.2, 0.3]}"#);
    let lit = rayme::load_scene_lit(&obj, None, Default::default()).unwrap();
    assert_eq!(lit.scene.sky, Vec3::new(0.1, 0.2, 0.3));
    common::write(dir.path(), "t.rayme.json", r#"{"sky": [0.1, -0.2, 0.3]}"#);
    let err = rayme::load_scene_lit(&obj, None, Default::default())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("t.rayme.json") && err.contains("sky"), "{err}");
}

#[test]
fn ambient_occlusion_scales_the_ambient_term_within_its_distance() {
    // Only ambient light: global ambient 0.5 on a floor of ambient reflectance 0.4 and no
    // diffuse or specular (the headlight adds nothing), beside the wall of height 1.
    let mut s = scene(true);
    s.sky = Vec3::ZERO;
    s.ambient = Vec3::splat(0.5);
    s.materials[0] = Material {
        ambient: Vec3::splat(0.4),
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        ..Material::default()
    };
    let pixels = 21;
    let render = |distance: f32, backend: Backend| {
        let (row, stats) = common::render_down(&s, sky_settings(Some(distance)), (1.05, 2.0), pixels, backend);
        assert_eq!(stats.ambient_occlusion_rays, u64::from(pixels * SAMPLES));
        row.iter().map(|p| p.x / 0.2).collect::<Vec<f32>>()
    };
    for backend in Backend::available() {
        // Far enough to reach all of the wall: the view factor, as under the sky.
        for (i, measured) in render(1000.0, backend).into_iter().enumerate() {
            let x = 0.05 + (i as f32 + 0.5) * 2.0 / pixels as f32;
            let expected = 0.5 * (1.0 + x / (x * x + 1.0).sqrt());
            let tolerance = 3.0 * (expected * (1.0 - expected) / SAMPLES as f32).sqrt() + 0.005;
            assert!(
                (measured - expected).abs() <= tolerance,
                "{backend} x {x:.3}: {measured:.4} vs {expected:.4}"
            );
        }
        // Shorter than the distance to the wall: nothing occludes, the ambient term is whole.
        for (i, measured) in render(0.04, backend).into_iter().enumerate() {
            assert_eq!(measured, 1.0, "{backend} pixel {i}");
        }
    }
}

#[test]
fn hits_seen_in_a_faint_mirror_take_a_share_of_the_sky_rays() {
    // Every camera ray meets a mirror of reflectance 0.3 and goes on up to a ceiling: the
    // ceiling's hits carry 0.3 of the light, so they take 16 × 0.3 rounded, 5 sky rays each,
    // where the mirror's hits take 16.
    let mirror = Material {
        reflective_color: Some(Vec3::splat(0.3)),
        ..build::black()
    };
    let ceiling = [
        Vec3::new(-60.0, 20.0, -60.0),
        Vec3::new(60.0, 20.0, -60.0),
        Vec3::new(60.0, 20.0, 60.0),
        Vec3::new(-60.0, 20.0, 60.0),
    ];
    let mut s = build::scene(
        vec![build::floor(0.0, 60.0, 0), build::quad(ceiling, 1)],
        vec![mirror, Material::default()],
        vec![],
    );
    s.sky = SKY;
    let settings = WhittedSettings {
        light_samples: 16,
        ..sky_settings(None)
    };
    for backend in Backend::available() {
        let (_, stats) = common::render_down(&s, settings, (0.0, 2.0), 9, backend);
        assert_eq!(stats.reflection_rays, 9, "{backend}");
        assert_eq!(stats.sky_rays, 9 * 16 + 9 * 5, "{backend}");
    }
}

/// The committed interior lit by its sky alone (no sun, no lamp), at 64×48 with `spp` camera
/// samples of one sky ray each, drawn with `seed`, its sky rays guided or not, on `threads`
/// threads.
fn interior(spp: u32, seed: u32, guided: bool, threads: usize) -> (rayme::Film, RenderStats) {
    let path = common::scene_path("interior.gltf");
    let mut scene = rayme::load_scene_lit(&path, None, Default::default()).unwrap().scene;
    scene.lights.clear();
    for m in &mut scene.materials {
        m.emission = Vec3::ZERO;
    }
    let accel = rayme::accel::Accel::build(&scene, Backend::default_available()).unwrap();
    let settings = WhittedSettings {
        light_samples: 1,
        sky_guide: guided,
        seed: rayme::math::SampleSeed(seed),
        ..WhittedSettings::default()
    };
    rayme::Renderer::new(&scene, &accel)
        .resolution(64, 48)
        .with_settings(settings)
        .anti_aliasing(rayme::render::AntiAliasing::Samples(spp))
        .threads(threads)
        .render_with_stats()
        .unwrap()
}

#[test]
fn guided_sky_rays_converge_to_the_same_room_with_less_noise() {
    // The interior sees its sky through a window: the guide must learn cells there, keep the
    // image's expectation (its mean over seeds against a converged unguided render) and lower
    // its error over the pixels an 8-bit image shows (converged value at most 1).
    let (reference, _) = interior(1024, 100, false, 2);
    let pixels: Vec<usize> = (0..reference.pixels().len())
        .filter(|&i| reference.pixels()[i].max_element() <= 1.0)
        .collect();
    let squared_error = |film: &rayme::Film| -> f64 {
        pixels
            .iter()
            .map(|&i| f64::from((film.pixels()[i] - reference.pixels()[i]).length_squared()))
            .sum::<f64>()
    };
    let (mut cosine, mut guided, mut mean_guided, mut mean_reference) = (0.0, 0.0, 0.0, 0.0);
    for seed in 1..=6 {
        let (plain, plain_stats) = interior(4, seed, false, 2);
        let (steered, stats) = interior(4, seed, true, 2);
        assert_eq!(plain_stats.sky_guide_cells, 0);
        assert!(stats.sky_guide_cells > 10, "{} cells", stats.sky_guide_cells);
        assert!(stats.sky_guide_rays > 0);
        assert_eq!(stats.sky_rays, plain_stats.sky_rays);
        cosine += squared_error(&plain);
        guided += squared_error(&steered);
        for &i in &pixels {
            mean_guided += f64::from(steered.pixels()[i].element_sum());
            mean_reference += f64::from(reference.pixels()[i].element_sum());
        }
    }
    let ratio = (guided / cosine).sqrt();
    println!(
        "guided sky: RMS error {ratio:.3} of the cosine rays'; mean {:.4} of the reference's",
        mean_guided / mean_reference
    );
    assert!(ratio < 0.7, "guided error {ratio:.3} of the cosine rays'");
    assert!(
        (mean_guided / mean_reference - 1.0).abs() < 0.01,
        "mean {}",
        mean_guided / mean_reference
    );
    // The guide is learnt the same on any thread count, so the image is too.
    assert_eq!(interior(4, 1, true, 1).0.pixels(), interior(4, 1, true, 2).0.pixels());
}

#[test]
fn the_cli_guides_sky_rays_unless_told_not_to() {
    // The committed interior's settings give it a sky: a render learns a guide and reports its
    // cells in --stats-json; --no-sky-guide learns none and draws as many sky rays.
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("interior.gltf");
    let stats = |extra: &[&str]| -> serde_json::Value {
        let json = dir.path().join("stats.json");
        let png = dir.path().join("out.png");
        let args: Vec<&dyn AsRef<std::ffi::OsStr>> = [
            &"render" as &dyn AsRef<std::ffi::OsStr>,
            &scene,
            &"-o",
            &png,
            &"--width",
            &"48",
            &"--height",
            &"36",
            &"--spp",
            &"1",
            &"-q",
            &"--stats-json",
            &json,
        ]
        .into_iter()
        .chain(extra.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>))
        .collect();
        common::rayme_ok(&args);
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&json).unwrap()).unwrap()["stats"].clone()
    };
    let guided = stats(&[]);
    let plain = stats(&["--no-sky-guide"]);
    assert!(guided["sky_guide_cells"].as_u64().unwrap() > 0, "{guided}");
    assert!(guided["sky_guide_rays"].as_u64().unwrap() > 0, "{guided}");
    assert_eq!(plain["sky_guide_cells"], 0);
    assert_eq!(plain["sky_guide_rays"], 0);
    assert_eq!(guided["sky_rays"], plain["sky_rays"]);
    assert!(plain["sky_rays"].as_u64().unwrap() > 0);
}

/// A floor lit by a sky of radiance `sky` and by a low sun (travelling along +x, 45° down) that a tall wall at
/// x = −1 hides from it, but for the stripe x ∈ [−1 + y0, −1 + y1] it reaches through a slit
/// in the wall at heights y0 to y1.
fn floor_behind_a_slit((y0, y1): (f32, f32), sky: f32) -> Scene {
    let floor = Material {
        ambient: Vec3::ZERO,
        specular: Vec3::ZERO,
        ..Material::default()
    };
    let wall = |bottom: f32, top: f32| {
        build::quad(
            [
                Vec3::new(-1.0, bottom, 50.0),
                Vec3::new(-1.0, bottom, -50.0),
                Vec3::new(-1.0, top, -50.0),
                Vec3::new(-1.0, top, 50.0),
            ],
            1,
        )
    };
    let mut s = build::scene(
        vec![build::floor(0.0, 60.0, 0), wall(0.0, y0), wall(y1, 200.0)],
        vec![floor, build::black()],
        vec![build::sun(Vec3::new(1.0, -1.0, 0.0))],
    );
    s.sky = Vec3::splat(sky);
    s
}

#[test]
fn a_sun_the_learning_never_saw_costs_few_shadow_rays_and_still_lights_what_it_reaches() {
    // 256 pixels over x ∈ [0, 2]: the sun's stripe, x ∈ [1.008, 1.023], falls on pixels 129
    // and 130, between the guide's learning points (every fourth pixel's centre), so every
    // cell of the floor learns that the sun does not reach it.
    let (pixels, spp) = (256, 2048);
    let settings = |unseen_suns: bool| WhittedSettings {
        background: Vec3::ZERO,
        skip: rayme::render::SkipWork {
            unseen_suns,
            ..Default::default()
        },
        ..WhittedSettings::default()
    };
    let aa = rayme::render::AntiAliasing::Samples(spp);
    // With a sky, and without one (the guide is learnt for the sun alone).
    for (sky, backend) in [0.05, 0.0]
        .into_iter()
        .flat_map(|sky| Backend::available().into_iter().map(move |b| (sky, b)))
    {
        let scene = floor_behind_a_slit((2.008, 2.023), sky);
        let (roulette, with) = common::render_down_with(&scene, (settings(true), aa), (1.0, 2.0), pixels, backend);
        let (traced, without) = common::render_down_with(&scene, (settings(false), aa), (1.0, 2.0), pixels, backend);
        // Seven of eight hits leave the sun out, and no shadow ray of theirs is traced.
        let hits = u64::from(pixels * spp);
        assert!(
            with.lights_skipped_unseen > hits * 6 / 8,
            "{backend}: {}",
            with.lights_skipped_unseen
        );
        assert_eq!(without.lights_skipped_unseen, 0);
        assert_eq!(without.shadow_rays - with.shadow_rays, with.lights_skipped_unseen);
        // Where the sun does not reach, nothing changes; the sky's rays are the same.
        let stripe = 127..133;
        for i in (0..pixels as usize).filter(|i| !stripe.contains(i)) {
            assert_eq!(roulette[i], traced[i], "{backend} pixel {i}");
        }
        // Where it does, the eighth of the hits that trace it weigh 8: the same light, with
        // noise. The sun adds L = 0.8 cos 45° to a pixel it covers; a pixel covered by a share f
        // of its samples has variance L²(8f − f²)/spp at most, below 8L²/spp.
        let sun = 0.8 * std::f32::consts::FRAC_1_SQRT_2;
        let lit: f32 = stripe.clone().map(|i| traced[i].x - traced[0].x).sum();
        assert!(lit > sun, "{backend}: the stripe is lit ({lit})");
        let difference: f32 = stripe.clone().map(|i| roulette[i].x - traced[i].x).sum();
        let tolerance = 4.0 * sun * (stripe.len() as f32 * 8.0 / spp as f32).sqrt();
        assert!(
            difference.abs() <= tolerance,
            "{backend}: the stripe's light {lit:.4} without the roulette, off by {difference:.4} with it (± {tolerance:.4})"
        );
    }
}
