//! Profiling and work skipping: skipping changes the image by no more than the two cut-offs
//! allow (rays under the minimum contribution, lights under the faint limit), only the work
//! done (and the counts say what was skipped); batched shadow rays give the per-ray integrator's image; profiled
//! renders give the same image and a consistent time split; `--stats-json` and `compare`.
use crate::common;

use glam::Vec3;
use rayme::accel::{Accel, Backend};
use rayme::camera::PerspectiveCamera;
use rayme::render::{AntiAliasing, RenderStats, SkipWork, WhittedIntegrator, WhittedSettings};
use rayme::scene::{Light, Material};
use rayme::{Film, Renderer, Scene};

fn committed(name: &str) -> Scene {
    let path = common::scene_path(name);
    rayme::load_scene_lit(&path, None, Default::default()).unwrap().scene
}

fn render(scene: &Scene, accel: &Accel, skip: SkipWork, aa: AntiAliasing, profile: bool) -> (Film, RenderStats) {
    Renderer::new(scene, accel)
        .resolution(96, 72)
        .anti_aliasing(aa)
        .skip(skip)
        .profile(profile)
        .render_with_stats()
        .unwrap()
}

fn max_difference(a: &Film, b: &Film) -> f32 {
    a.pixels()
        .iter()
        .zip(b.pixels())
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max)
}

#[test]
fn skipping_work_changes_the_image_only_within_the_cutoffs() {
    for name in ["still-life.obj", "mirror-table.gltf", "cornell-box.gltf"] {
        let scene = committed(name);
        for backend in Backend::available() {
            let accel = Accel::build(&scene, backend).unwrap();
            let (skipping, s) = render(&scene, &accel, SkipWork::ALL, AntiAliasing::None, false);
            let (working, w) = render(&scene, &accel, SkipWork::NONE, AntiAliasing::None, false);
            // The exact skips change nothing; the minimum contribution (1/256 of a path's weight)
            // and the faint-light limit (1/4096) bound what the two approximate ones drop.
            let diff = max_difference(&skipping, &working);
            // A cut ray carries under 1/256 of its path's weight and at most the brightest
            // radiance in view; a few can be cut per pixel.
            let brightest = working.pixels().iter().map(|p| p.max_element()).fold(1.0, f32::max);
            let bound = if s.contribution_cutoffs > 0 || s.lights_skipped_faint > 0 {
                4.0 * brightest / 256.0
            } else {
                0.0
            };
            assert!(diff <= bound, "{name} on {backend}: {diff} > {bound}");
            // Doing the work means more rays and nothing counted as skipped.
            assert!(
                w.total_rays() > s.total_rays(),
                "{name}: {} vs {}",
                w.total_rays(),
                s.total_rays()
            );
            assert_eq!(
                (w.lights_skipped(), w.texture_lookups_skipped, w.specular_skipped),
                (0, 0, 0)
            );
            assert_eq!(
                (w.secondary_skipped, w.refraction_skipped, w.shadow_rays_any_hit),
                (0, 0, 0)
            );
            assert!(w.texture_lookups >= s.texture_lookups + s.texture_lookups_skipped);
            assert!(s.secondary_skipped + s.refraction_skipped > 0, "{name}: {s:?}");
        }
    }
}

#[test]
fn each_skip_is_counted_where_the_scene_allows_it() {
    let still = committed("still-life.obj");
    let accel = Accel::build(&still, Backend::default_available()).unwrap();
    let (_, s) = render(&still, &accel, SkipWork::ALL, AntiAliasing::Adaptive, false);
    assert!(s.lights_skipped() > 0 && s.specular_skipped > 0, "{s:?}");
    assert!(s.refraction_rays > 0 && s.refraction_skipped > 0, "{s:?}");
    assert!(s.aa_samples_skipped > 0 && s.pixels_refined > 0, "{s:?}");
    // Every pixel is refined (16 to 64 samples) or counted as not (all 64 skipped).
    let (pixels, max) = (96 * 72, rayme::render::sampling::ADAPTIVE_MAX_SAMPLES as u64);
    let unrefined = pixels - s.pixels_refined;
    assert!(
        s.aa_samples_skipped >= max * unrefined
            && s.aa_samples_skipped <= max * unrefined + (max - 16) * s.pixels_refined,
        "{s:?}"
    );
    let (_, all) = render(
        &still,
        &accel,
        SkipWork::ALL.without("aa").unwrap(),
        AntiAliasing::Adaptive,
        false,
    );
    assert_eq!((all.pixels_refined, all.aa_samples_skipped), (96 * 72, 0));
    let table = committed("mirror-table.gltf");
    let accel = Accel::build(&table, Backend::default_available()).unwrap();
    let (_, t) = render(&table, &accel, SkipWork::ALL, AntiAliasing::None, false);
    assert!(t.texture_lookups > 0 && t.texture_lookups_skipped > 0, "{t:?}");
    // Opaque, shadow-casting surfaces only: every shadow ray is one any-hit query.
    let opaque = common::build::scene(
        vec![
            common::build::floor(0.0, 5.0, 0),
            common::build::cuboid(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 1.0, 0.5), 0),
        ],
        vec![Material::default()],
        vec![Light::point(Vec3::new(1.0, 4.0, 2.0), Vec3::ONE)],
    );
    let accel = Accel::build(&opaque, Backend::default_available()).unwrap();
    let (_, c) = render(&opaque, &accel, SkipWork::ALL, AntiAliasing::None, false);
    assert!(c.shadow_rays > 0 && c.shadow_rays_any_hit == c.shadow_rays, "{c:?}");
    let (_, walk) = render(
        &opaque,
        &accel,
        SkipWork::ALL.without("shadows").unwrap(),
        AntiAliasing::None,
        false,
    );
    assert_eq!(walk.shadow_rays_any_hit, 0);
    assert!(walk.shadow_rays >= c.shadow_rays);
}

#[test]
fn shadow_rays_walk_only_near_transparent_or_non_casting_surfaces() {
    // Scenes with glass: a shadow ray that cannot meet a transparent (or non-casting) surface
    // is one any-hit query, the others walk; the image is the one every ray walking gives.
    for name in ["still-life.obj", "mirror-table.gltf"] {
        let scene = committed(name);
        for backend in Backend::available() {
            let accel = Accel::build(&scene, backend).unwrap();
            let (routed, r) = render(&scene, &accel, SkipWork::ALL, AntiAliasing::None, false);
            let everywhere = SkipWork::ALL.without("shadows").unwrap();
            let (walked, w) = render(&scene, &accel, everywhere, AntiAliasing::None, false);
            assert_eq!(w.shadow_rays_any_hit, 0);
            let walks = r.shadow_rays - r.shadow_rays_any_hit;
            assert!(
                walks > 0 && r.shadow_rays_any_hit > walks,
                "{name} on {backend}: {} any-hit, {walks} walked",
                r.shadow_rays_any_hit
            );
            // Embree's packets may resolve a ray grazing an edge differently from its single-ray
            // queries (as in the batching test below); the BVH answers both ray by ray.
            let differ = routed
                .pixels()
                .iter()
                .zip(walked.pixels())
                .filter(|(a, b)| a != b)
                .count();
            let allowed = if backend == Backend::Bvh {
                0
            } else {
                routed.pixels().len() / 1000
            };
            assert!(differ <= allowed, "{name} on {backend}: {differ} pixels differ");
        }
    }
    // A non-casting surface is walked through near it and only there.
    let mut scene = common::build::scene(
        vec![
            common::build::floor(0.0, 5.0, 0),
            common::build::cuboid(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 1.0, 0.5), 1),
        ],
        vec![Material::default(), Material::default()],
        vec![Light::point(Vec3::new(1.0, 4.0, 2.0), Vec3::ONE)],
    );
    scene.materials[1].cast_shadow = false;
    let accel = Accel::build(&scene, Backend::default_available()).unwrap();
    let (lit, c) = render(&scene, &accel, SkipWork::ALL, AntiAliasing::None, false);
    let walks = c.shadow_rays - c.shadow_rays_any_hit;
    assert!(walks > 0 && c.shadow_rays_any_hit > 0, "{c:?}");
    let (walked, _) = render(
        &scene,
        &accel,
        SkipWork::ALL.without("shadows").unwrap(),
        AntiAliasing::None,
        false,
    );
    assert_eq!(max_difference(&lit, &walked), 0.0, "the box casts no shadow either way");
}

#[test]
fn batched_shadow_rays_match_the_per_ray_integrator() {
    // Glass (transparent shadows, refraction), and an all-mirror cornell box (opaque shadows in
    // batches at every depth: each generation of secondary rays is traced and lit together).
    let mut mirrors = committed("cornell-box.gltf");
    for m in &mut mirrors.materials {
        m.reflective_color = Some(glam::Vec3::splat(0.5));
    }
    for scene in [committed("still-life.obj"), mirrors] {
        batched_matches_per_ray(&scene);
    }
}

fn batched_matches_per_ray(scene: &rayme::Scene) {
    let (w, h) = (64, 48);
    for backend in Backend::available() {
        let accel = Accel::build(scene, backend).unwrap();
        let renderer = Renderer::new(scene, &accel).resolution(w, h);
        let (film, render_stats) = renderer.render_with_stats().unwrap();
        assert!(render_stats.reflection_rays > 0);
        let spec = renderer.resolved_camera();
        let camera = PerspectiveCamera::new(&spec, w, h);
        let spread = 2.0 * (0.5 * spec.vfov_deg.to_radians()).tan() / h as f32;
        let integrator = WhittedIntegrator::new(scene, WhittedSettings::default(), spec.eye, spread);
        let mut stats = RenderStats::default();
        let mut differ = 0;
        for y in 0..h {
            for x in 0..w {
                let ray = camera.ray(x as f32 + 0.5, y as f32 + 0.5);
                let hit = rayme::Accelerator::intersect(&accel, &ray);
                let samples =
                    rayme::render::path_samples::PathSamples::pixel(x, y, 0, rayme::math::SampleSeed::default());
                let single = integrator.radiance(&accel, &ray, samples, hit, &mut stats);
                if single != film.get(x, y) {
                    differ += 1;
                }
            }
        }
        // The BVH answers batches ray by ray: bit-identical. Embree's packet traversal may put
        // a ray that grazes an edge on the neighbouring triangle: one pixel in 1000 camera and
        // secondary rays.
        let rays = render_stats.primary_rays + render_stats.reflection_rays + render_stats.refraction_rays;
        let allowed = if backend == Backend::Bvh {
            0
        } else {
            (rays / 1000) as usize + 1
        };
        assert!(differ <= allowed, "{differ} pixels differ on {backend}");
    }
}

#[test]
fn profiling_changes_no_pixel_and_splits_time_consistently() {
    let scene = committed("mirror-table.gltf");
    let accel = Accel::build(&scene, Backend::default_available()).unwrap();
    let (plain, p) = render(&scene, &accel, SkipWork::ALL, AntiAliasing::X4, false);
    let (profiled, q) = render(&scene, &accel, SkipWork::ALL, AntiAliasing::X4, true);
    assert_eq!(max_difference(&plain, &profiled), 0.0);
    assert_eq!(p.timings, Default::default(), "no timing unless asked");
    let t = &q.timings;
    assert!(t.intersect_primary_ns > 0 && t.intersect_shadow_ns > 0 && t.intersect_secondary_ns > 0);
    assert!(t.intersect_ns() <= t.tiles_ns, "{t:?}");
    assert_eq!(t.shade_ns() + t.intersect_ns(), t.tiles_ns);
    assert!(t.timer_reads > 0);
    assert_eq!((p.total_rays(), p.shadow_rays), (q.total_rays(), q.shadow_rays));
}

#[test]
fn stats_json_and_compare_from_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("cornell-box.gltf");
    let run = |args: &[&str]| common::rayme_command().args(args).output().unwrap();
    let img = |n: &str| dir.path().join(n).to_string_lossy().into_owned();
    let json = img("stats.json");
    let out = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        &img("a.png"),
        "--width",
        "64",
        "--height",
        "48",
        "--aa",
        "none",
        "--stats",
        "--stats-json",
        &json,
        "-q",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("intersect") && text.contains("shade") && text.contains("profiling overhead"));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["width"], 64);
    assert_eq!(v["stats"]["primary_rays"], 64 * 48);
    for key in [
        "load_s",
        "build_s",
        "render_s",
        "intersect_primary_s",
        "intersect_shadow_s",
        "shade_s",
        "camera_rays_s",
        "background_s",
        "shade_hits_s",
        "film_s",
    ] {
        assert!(v[key].as_f64().is_some_and(|x| x >= 0.0), "{key}: {}", v[key]);
    }
    // The shade split's parts are measured and add up to the shading time.
    let f = |key: &str| v[key].as_f64().unwrap();
    assert!(f("camera_rays_s") > 0.0 && f("film_s") > 0.0, "{v}");
    let parts = f("camera_rays_s") + f("background_s") + f("shade_hits_s") + f("film_s");
    assert!(
        (parts - f("shade_s")).abs() <= 1e-6 + 1e-3 * f("shade_s"),
        "{parts} vs {}",
        f("shade_s")
    );
    assert!(text.contains("shade split: camera rays"), "{text}");
    // A 4x render against the plain one: some error, and a heat map.
    let out = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        &img("b.png"),
        "--width",
        "64",
        "--height",
        "48",
        "--aa",
        "4",
        "-q",
    ]);
    assert!(out.status.success());
    let out = run(&[
        "compare",
        &img("b.png"),
        &img("a.png"),
        "--json",
        "--heatmap",
        &img("heat.png"),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let e: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(e["rmse"].as_f64().unwrap() > 0.0 && e["flip_mean"].as_f64().unwrap() > 0.0);
    assert!(dir.path().join("heat.png").exists());
    // Bad input: different sizes, a missing file, an unknown skip name.
    let out = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        &img("c.png"),
        "--width",
        "32",
        "--height",
        "48",
        "-q",
    ]);
    assert!(out.status.success());
    let out = run(&["compare", &img("a.png"), &img("c.png"), "--heatmap", &img("h2.png")]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("differ in size"));
    assert!(!dir.path().join("h2.png").exists(), "no half-written heat map");
    let out = run(&["compare", &img("a.png"), &img("missing.png")]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.png"));
    let out = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        &img("d.png"),
        "--no-skip",
        "lite",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown skip"));
}

#[test]
fn bench_quality_soft_light_sweeps_samples_and_reports_how_the_noise_falls() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("interior.gltf");
    let out = common::rayme_command()
        .args(["bench-quality", scene.to_str().unwrap(), "--soft-light"])
        .args(["--width", "48", "--height", "32", "--reps", "1", "--out-dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.path().join("quality.csv")).unwrap();
    let sweep = rayme::bench::quality::soft_light_sweep();
    assert_eq!(csv.lines().count(), 1 + sweep.len());
    let md = std::fs::read_to_string(dir.path().join("quality.md")).unwrap();
    // One fit per light-sample count with 1-64 spp; the interior's error is mostly noise, so
    // it falls about as 1/sqrt(spp).
    for light_samples in [1, 4] {
        let line = md
            .lines()
            .find(|l| l.contains(&format!("{light_samples} light samples: RMSE falls as spp^")))
            .unwrap_or_else(|| panic!("{md}"));
        let slope: f64 = line
            .split("spp^")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((-0.9..=-0.3).contains(&slope), "{line}");
    }
}

#[test]
fn bench_quality_and_bench_frame_write_their_reports() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("cornell-box.gltf");
    let out = common::rayme_command()
        .args([
            "bench-quality",
            scene.to_str().unwrap(),
            "--width",
            "32",
            "--height",
            "24",
            "--reps",
            "1",
        ])
        .arg("--out-dir")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.path().join("quality.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 1 + rayme::bench::quality::standard_sweep().len());
    assert!(rows[0].starts_with("scene,aa,"));
    // Every row has an error against the reference; at least one is on the Pareto front, and
    // the fastest setting (no AA) always is.
    assert!(rows[1..].iter().all(|r| r.split(',').count() == 12));
    assert!(rows[1..].iter().any(|r| r.ends_with(",true")));
    let md = std::fs::read_to_string(dir.path().join("quality.md")).unwrap();
    assert!(md.contains("| cornell-box | aa none") && md.contains("16x"));
    assert!(dir.path().join("quality.png").exists() && dir.path().join("reference-cornell-box.png").exists());

    let json = dir.path().join("frame.json");
    let out = common::rayme_command()
        .args([
            "bench-frame",
            scene.to_str().unwrap(),
            "--width",
            "48",
            "--height",
            "32",
            "--reps",
            "2",
        ])
        .args(["--backends", "bvh", "--variants", "plain,profiled,no-skip:lights+aa"])
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["plain", "profiled", "no-skip:lights+aa"]);
    assert!(
        v[1]["stats"]["timings"]["tiles_ns"].as_u64().unwrap() > 0,
        "the profiled variant is timed"
    );
    assert_eq!(v[0]["stats"]["timings"]["tiles_ns"], 0);
    let out = common::rayme(&[&"bench-frame", &scene, &"--variants", &"fast"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("unknown variant"));
}

#[test]
fn render_into_reuses_a_film_and_writes_every_pixel() {
    let scene = committed("still-life.obj");
    let accel = Accel::build(&scene, Backend::default_available()).unwrap();
    let renderer = Renderer::new(&scene, &accel)
        .resolution(40, 30)
        .anti_aliasing(AntiAliasing::Adaptive);
    let fresh = renderer.render().unwrap();
    let mut reused = Film::new(40, 30);
    reused.pixels_mut().fill(Vec3::splat(f32::NAN));
    renderer.render_into(&mut reused).unwrap();
    assert_eq!(max_difference(&fresh, &reused), 0.0);
    assert_eq!(reused.non_finite_count(), 0, "every pixel overwritten");
    let err = renderer.render_into(&mut Film::new(41, 30)).unwrap_err();
    assert!(err.to_string().contains("41x30"), "{err}");
}

#[test]
fn tiles_that_see_nothing_are_filled_as_their_rays_would_fill_them() {
    // The still life seen from afar, small in a wide view: most tiles see none of it.
    let mut scene = committed("still-life.obj");
    let bounds = scene.bounds();
    let centre = 0.5 * (bounds.min + bounds.max);
    let camera = rayme::camera::CameraSpec {
        eye: centre + Vec3::new(0.3, 0.2, 1.0) * 6.0 * bounds.diagonal(),
        target: centre,
        ..rayme::camera::CameraSpec::framing(&bounds)
    };
    for sky in [Vec3::ZERO, Vec3::new(0.2, 0.3, 0.5)] {
        scene.sky = sky;
        for backend in Backend::available() {
            let accel = Accel::build(&scene, backend).unwrap();
            for aa in [
                AntiAliasing::None,
                AntiAliasing::X4,
                AntiAliasing::Samples(3),
                AntiAliasing::Adaptive,
            ] {
                let render = |skip: SkipWork| {
                    Renderer::new(&scene, &accel)
                        .resolution(160, 120)
                        .camera(camera)
                        .background(Vec3::new(0.05, 0.1, 0.15))
                        .anti_aliasing(aa)
                        .skip(skip)
                        .render_with_stats()
                        .unwrap()
                };
                let (skipping, s) = render(SkipWork::ALL);
                let (tracing, t) = render(SkipWork::ALL.without("empty-tiles").unwrap());
                assert!(s.empty_tiles >= 10, "{aa:?} {backend}: {} empty tiles", s.empty_tiles);
                assert_eq!(t.empty_tiles, 0);
                assert!(
                    skipping.pixels() == tracing.pixels(),
                    "{aa:?} on {backend}, sky {sky}: the images differ"
                );
                // The same camera rays, counted whether traced or not, and the same shading.
                assert_eq!(
                    (s.primary_rays, s.shadow_rays),
                    (t.primary_rays, t.shadow_rays),
                    "{aa:?}"
                );
                assert_eq!(
                    (s.pixels_refined, s.aa_samples_skipped),
                    (t.pixels_refined, t.aa_samples_skipped),
                    "{aa:?}"
                );
            }
        }
    }
}
