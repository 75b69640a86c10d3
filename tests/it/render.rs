//! Rendering: closed-form images, determinism across threads, both backends, the CLI.
use crate::common;

use glam::Vec3;
use rayme::accel::{Accel, Backend};
use rayme::camera::{CameraSpec, PerspectiveCamera};
use rayme::scene::{Instance, Material, Mesh, Primitive, Scene};
use rayme::{Film, Renderer};

/// A 20×20 quad at z = 0 facing +z, diffuse `kd`.
/// No ambient light, no specular: only the headlight's diffuse term remains.
fn wall_scene(kd: Vec3) -> Scene {
    let positions = vec![
        Vec3::new(-10.0, -10.0, 0.0),
        Vec3::new(10.0, -10.0, 0.0),
        Vec3::new(10.0, 10.0, 0.0),
        Vec3::new(-10.0, 10.0, 0.0),
    ];
    let prim = Primitive {
        positions,
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    };
    Scene {
        meshes: vec![Mesh {
            name: "wall".into(),
            primitives: vec![prim],
        }],
        instances: vec![Instance::new("wall", 0, glam::Mat4::IDENTITY)],
        materials: vec![Material {
            diffuse: kd,
            ambient: Vec3::ZERO,
            ..Material::default()
        }],
        ambient: Vec3::ZERO,
        ..Scene::default()
    }
}

#[test]
fn headlight_at_the_eye_follows_the_cosine_law_per_pixel() {
    let kd = Vec3::new(0.8, 0.5, 0.2);
    let scene = wall_scene(kd);
    let camera = CameraSpec {
        eye: Vec3::new(1.0, 2.0, 6.0),
        target: Vec3::new(-0.5, 0.0, 0.0),
        up: Vec3::Y,
        vfov_deg: 60.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    for backend in Backend::available() {
        let accel = Accel::build(&scene, backend).unwrap();
        let film = Renderer::new(&scene, &accel)
            .resolution(64, 48)
            .camera(camera)
            .render()
            .unwrap();
        let cam = PerspectiveCamera::new(&camera, 64, 48);
        let mut max_err = 0.0f32;
        for y in 0..48 {
            for x in 0..64 {
                let d = cam.ray(x as f32 + 0.5, y as f32 + 0.5).direction;
                let expected = kd * d.z.abs(); // N = +z, V = -d
                max_err = max_err.max((film.get(x, y) - expected).abs().max_element());
            }
        }
        assert!(max_err < 1e-5, "{backend}: max error {max_err}");
    }
}

fn render_scene(name: &str, backend: Backend, threads: usize) -> Film {
    let scene = rayme::load_scene(&common::scene_path(name)).unwrap();
    let accel = Accel::build(&scene, backend).unwrap();
    Renderer::new(&scene, &accel)
        .resolution(96, 72)
        .threads(threads)
        .render()
        .unwrap()
}

#[test]
fn images_do_not_depend_on_thread_count() {
    for backend in Backend::available() {
        for name in ["cornell-box.gltf", "mirror-table.gltf"] {
            let one = render_scene(name, backend, 1);
            let two = render_scene(name, backend, 2);
            let three = render_scene(name, backend, 3);
            assert!(
                one == two && two == three,
                "{backend} {name}: thread count changed the image"
            );
            assert_eq!(one.to_srgb8(), render_scene(name, backend, 2).to_srgb8(), "runs differ");
        }
    }
}

#[test]
fn backends_render_the_same_image() {
    if !common::embree_or_skip("backends_render_the_same_image") {
        return;
    }
    for name in ["cornell-box.gltf", "mirror-table.gltf", "still-life.obj"] {
        let a = render_scene(name, Backend::Embree, 2);
        let b = render_scene(name, Backend::Bvh, 2);
        let differing = a
            .pixels()
            .iter()
            .zip(b.pixels())
            .filter(|(p, q)| (**p - **q).abs().max_element() > 1e-3)
            .count();
        println!(
            "{name}: {differing} of {} pixels differ by more than 1e-3",
            a.pixels().len()
        );
        // Pixels on a corner hit two walls at the same distance; which one wins is a tie.
        assert!(differing * 100 <= a.pixels().len(), "{name}: {differing} pixels differ");
    }
}

#[test]
fn cli_render_info_and_camera_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("mirror-table.gltf");
    let out1 = dir.path().join("a.png");
    let cam = dir.path().join("cam.json");
    let run = |args: &[&std::ffi::OsStr]| {
        common::rayme_ok(
            &args
                .iter()
                .map(|a| a as &dyn AsRef<std::ffi::OsStr>)
                .collect::<Vec<_>>(),
        )
    };
    // An explicit camera from flags, saved.
    run(&[
        "render".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        out1.as_os_str(),
        "--width".as_ref(),
        "80".as_ref(),
        "--height".as_ref(),
        "60".as_ref(),
        "--eye".as_ref(),
        "-2,3,5".as_ref(),
        "--target".as_ref(),
        "0,1,0".as_ref(),
        "--vfov".as_ref(),
        "40".as_ref(),
        "--save-camera".as_ref(),
        cam.as_os_str(),
        "-q".as_ref(),
    ]);
    let saved = CameraSpec::load(&cam).unwrap();
    assert_eq!(saved.eye, Vec3::new(-2.0, 3.0, 5.0));
    assert_eq!(saved.vfov_deg, 40.0);
    // Rendering from the saved camera reproduces the image byte for byte.
    let out2 = dir.path().join("b.png");
    run(&[
        "render".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        out2.as_os_str(),
        "--width".as_ref(),
        "80".as_ref(),
        "--height".as_ref(),
        "60".as_ref(),
        "--camera".as_ref(),
        cam.as_os_str(),
        "-q".as_ref(),
    ]);
    assert_eq!(std::fs::read(&out1).unwrap(), std::fs::read(&out2).unwrap());
    let img = rayme::image_io::load_film(&out1).unwrap();
    assert_eq!((img.width(), img.height()), (80, 60));
    // The shared view format (with its extra "light" key) is accepted as a camera.
    let view = common::write(
        dir.path(),
        "view.json",
        r#"{"eye": [0, 2, 6], "target": [0, 1, 0], "up": [0, 1, 0], "vfov_deg": 50, "light": [1, 2, 3]}"#,
    );
    run(&[
        "render".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        out2.as_os_str(),
        "--width".as_ref(),
        "16".as_ref(),
        "--height".as_ref(),
        "16".as_ref(),
        "--camera".as_ref(),
        view.as_os_str(),
        "-q".as_ref(),
    ]);
    let info = run(&["info".as_ref(), scene.as_os_str()]);
    assert!(info.contains("instances  9"), "{info}");
    assert!(info.contains("lights     3"), "{info}");
    assert!(info.contains("bvh"), "{info}");
}

/// A rippled 120×120-cell heightfield: 28,800 triangles in a glTF (no normals, so flat).
fn heightfield(dir: &std::path::Path) -> std::path::PathBuf {
    let cells = 120usize;
    let height = |i: usize, j: usize| 0.05 * ((i as f32 * 0.4).sin() + (j as f32 * 0.3).cos());
    let positions: Vec<[f32; 3]> = (0..=cells)
        .flat_map(|j| {
            (0..=cells).map(move |i| {
                [
                    i as f32 / cells as f32 - 0.5,
                    height(i, j),
                    j as f32 / cells as f32 - 0.5,
                ]
            })
        })
        .collect();
    let corner = |i: usize, j: usize| (j * (cells + 1) + i) as u32;
    let indices: Vec<u32> = (0..cells)
        .flat_map(|j| (0..cells).map(move |i| (i, j)))
        .flat_map(|(i, j)| {
            let [a, b, c, d] = [corner(i, j), corner(i + 1, j), corner(i, j + 1), corner(i + 1, j + 1)];
            [a, c, b, b, c, d]
        })
        .collect();
    let doc = common::gltf_doc(dir, "heightfield", &positions, Some(&indices));
    common::write_gltf(dir, "heightfield", &doc)
}

#[test]
fn a_render_with_few_samples_per_triangle_builds_a_low_quality_compact_bvh_with_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    let scene = heightfield(dir.path());
    // 28,800 triangles: rayme's choice is low quality under 4 × 28,800 = 115,200 camera samples.
    let render = |name: &str, size: (u32, u32), extra: &[&str]| {
        let png = dir.path().join(format!("{name}.png"));
        let json = dir.path().join(format!("{name}.json"));
        let (w, h) = (size.0.to_string(), size.1.to_string());
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"render", &scene, &"-o", &png, &"--stats-json", &json];
        let tail = [
            "--width",
            &w,
            "--height",
            &h,
            "--aa",
            "none",
            "--eye",
            "0,1.2,1.2",
            "--target",
            "0,0,0",
        ];
        args.extend(tail.iter().chain(extra).map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        let out = common::rayme(&args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let settings = stats["settings"].as_str().unwrap().to_owned();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        (image::open(&png).unwrap().to_rgb8(), settings, stderr)
    };
    // 320×240 at one sample: 76,800 samples, fewer than the bound.
    let (auto, settings, said) = render("auto", (320, 240), &[]);
    let compact = rayme::accel::Backend::default_available() == rayme::accel::Backend::Embree;
    assert!(
        settings.contains("low BVH") && settings.contains("(compact)") == compact,
        "{settings}"
    );
    assert!(
        said.contains("28800 unique triangles for 76800 camera samples"),
        "{said}"
    );
    let (medium, settings, said) = render("medium", (320, 240), &["--build-quality", "medium"]);
    assert!(
        settings.contains("medium BVH") && !settings.contains("compact"),
        "{settings}"
    );
    assert!(!said.contains("low-quality"), "{said}");
    // The BVH changes how fast rays find their hits, not which: at most a few rays through a
    // shared edge may pick the edge's other triangle (flat normals, so another shade).
    let differing = auto.pixels().zip(medium.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing <= 3, "{differing} of 76,800 pixels differ");
    // An explicit low quality is not compact unless asked.
    let (_, settings, _) = render("low", (320, 240), &["--build-quality", "low", "-q"]);
    assert!(
        settings.contains("low BVH") && !settings.contains("compact"),
        "{settings}"
    );
    // 400×300: 120,000 samples, over the bound: medium.
    let (_, settings, _) = render("large", (400, 300), &["-q"]);
    assert!(
        settings.contains("medium BVH") && !settings.contains("compact"),
        "{settings}"
    );
}

#[test]
fn the_memory_limit_counts_the_bvh_the_render_builds() {
    if !common::embree_or_skip("the_memory_limit_counts_the_bvh_the_render_builds") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = heightfield(dir.path());
    let png = dir.path().join("out.png");
    // 28,800 triangles: mesh 0.5 MB, an Embree BVH of 3.5 MB (1.7 MB compact, 2.3 MB low and
    // compact), against a limit of 3 MiB.
    let run = |extra: &[&str]| {
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"render", &scene, &"-o", &png, &"-q"];
        let fixed = ["--width", "32", "--height", "24", "--aa", "none", "--max-memory", "3M"];
        args.extend(fixed.iter().chain(extra).map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        common::rayme(&args)
    };
    let refused = run(&["--build-quality", "medium"]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success() && stderr.contains("--max-memory"), "{stderr}");
    assert!(!png.exists(), "a refused render writes nothing");
    for fits in [&["--build-quality", "medium", "--compact-bvh"][..], &[]] {
        let out = run(fits);
        assert!(
            out.status.success(),
            "{fits:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
