//! The interactive viewer: its core refines to exactly the render, keys do what they say, the
//! scripted headless mode drives it, and a real window under Xvfb shows the same pixels.

use crate::common;

use rayme::accel::{Accel, Backend};
use rayme::camera::CameraSpec;
use rayme::render::{AntiAliasing, WhittedSettings};
use rayme::viewer::{Input, Key, ViewSettings, Viewer, REFINEMENT_PASSES};
use rayme::Renderer;
use std::path::Path;
use std::process::{Command, Output};

fn settings(dir: &Path) -> ViewSettings {
    ViewSettings {
        width: 120,
        height: 80,
        whitted: WhittedSettings::default(),
        aa: AntiAliasing::None,
        aa_threshold: 0.05,
        reflections: true,
        refractions: true,
        threads: None,
        build: rayme::accel::BuildOptions::default(),
        camera_file: dir.join("camera.json"),
        render_file: dir.join("render.png"),
        preview_scale: None,
    }
}

fn settle(viewer: &mut Viewer) -> usize {
    let mut frames = 0;
    while viewer.step().unwrap() {
        frames += 1;
        assert!(frames <= 1 + REFINEMENT_PASSES as usize, "refinement ends");
    }
    frames
}

#[test]
fn the_viewer_refines_to_the_render_and_keys_change_what_they_say() {
    let dir = tempfile::tempdir().unwrap();
    let scene = rayme::load_scene(&common::scene_path("still-life.obj")).unwrap();
    let camera = CameraSpec::framing(&scene.bounds());
    let mut viewer = Viewer::new(&scene, Backend::default_available(), &camera, settings(dir.path())).unwrap();
    assert_eq!(
        settle(&mut viewer),
        1 + REFINEMENT_PASSES as usize,
        "a preview, then the shares"
    );
    assert!(viewer.is_idle() && !viewer.step().unwrap(), "nothing left to do");
    let render = |viewer: &Viewer, aa: AntiAliasing, depth: u32, reflections: bool| {
        let accel = Accel::build(&scene, viewer.backend()).unwrap();
        let mut w = WhittedSettings {
            max_depth: depth,
            ..WhittedSettings::default()
        };
        if !reflections {
            w.reflection_scale = 0.0;
        }
        Renderer::new(&scene, &accel)
            .resolution(120, 80)
            .camera(viewer.camera())
            .with_settings(w)
            .anti_aliasing(aa)
            .render()
            .unwrap()
    };
    assert_eq!(
        viewer.film(),
        &render(&viewer, AntiAliasing::None, 5, true),
        "final = rendered"
    );

    // Moving starts over from a preview; the result is again the render of the new view.
    viewer
        .apply(Input::Orbit {
            yaw_deg: 30.0,
            pitch_deg: 10.0,
        })
        .unwrap();
    viewer.apply(Input::Zoom(0.8)).unwrap();
    assert!(!viewer.is_idle());
    assert!(viewer.step().unwrap() && viewer.last_frame().preview);
    settle(&mut viewer);
    assert_eq!(viewer.film(), &render(&viewer, AntiAliasing::None, 5, true));

    // A fixed sample count refines by accumulating samples: 1, 2, 4 per pixel, then final.
    viewer.settings.aa = AntiAliasing::Samples(4);
    viewer.apply(Input::Zoom(1.0)).unwrap();
    assert!(viewer.step().unwrap() && viewer.last_frame().preview);
    let mut states = Vec::new();
    while viewer.step().unwrap() {
        states.push(viewer.status_lines()[0].clone());
    }
    assert_eq!(states.len(), 3, "{states:?}");
    assert!(
        states[0].contains("refining 1/4 samples") && states[1].contains("refining 2/4 samples"),
        "{states:?}"
    );
    assert!(states[2].contains("final"), "{states:?}");
    assert_eq!(viewer.film(), &render(&viewer, AntiAliasing::Samples(4), 5, true));
    viewer.settings.aa = AntiAliasing::None;

    // Keys: AA, depth, reflections, backend; each shows in the status and in the image.
    viewer.apply(Input::Key(Key::CycleAa)).unwrap();
    viewer.apply(Input::Key(Key::DepthDown)).unwrap();
    viewer.apply(Input::Key(Key::ToggleReflections)).unwrap();
    let status = viewer.status_lines().join("\n");
    assert!(
        status.contains("aa 4") && status.contains("depth 4") && status.contains("reflections off"),
        "{status}"
    );
    settle(&mut viewer);
    assert_eq!(viewer.film(), &render(&viewer, AntiAliasing::X4, 4, false));
    viewer.apply(Input::Key(Key::Backend)).unwrap();
    if Backend::Embree.is_available() {
        assert_ne!(viewer.backend(), Backend::default_available(), "switched");
    }
    assert!(viewer.status_lines()[1].starts_with(&viewer.backend().to_string()));
    settle(&mut viewer);

    // S saves a camera `rayme render` reads; R writes the full render.
    viewer.apply(Input::Key(Key::SaveCamera)).unwrap();
    assert_eq!(
        CameraSpec::load(&dir.path().join("camera.json")).unwrap(),
        viewer.camera()
    );
    viewer.apply(Input::Key(Key::RenderFull)).unwrap();
    let written = image::open(dir.path().join("render.png")).unwrap().to_rgb8();
    assert_eq!(written.into_raw(), viewer.film().to_srgb8());
    assert!(viewer.pending_render().is_none(), "a final image is written at once");

    // R on a view still refining renders in the background: the view keeps moving (each
    // frame still a preview), the render lands between frames and is the view R saw.
    std::fs::remove_file(dir.path().join("render.png")).unwrap();
    viewer.apply(Input::Zoom(0.9)).unwrap();
    let asked = render(&viewer, AntiAliasing::X4, 4, false);
    viewer.apply(Input::Key(Key::RenderFull)).unwrap();
    assert_eq!(viewer.pending_render(), Some(0));
    assert!(!dir.path().join("render.png").exists() && !viewer.is_idle());
    let mut frames = 0;
    while viewer.pending_render().is_some() {
        viewer
            .apply(Input::Orbit {
                yaw_deg: 2.0,
                pitch_deg: 0.0,
            })
            .unwrap();
        assert!(
            viewer.step().unwrap() && viewer.last_frame().preview,
            "the view answers"
        );
        viewer.step().unwrap();
        frames += 1;
        assert!(frames <= REFINEMENT_PASSES, "the render ends");
    }
    assert_eq!(frames, REFINEMENT_PASSES);
    let written = image::open(dir.path().join("render.png")).unwrap().to_rgb8();
    assert_eq!(
        written.into_raw(),
        asked.to_srgb8(),
        "the background render is the view R saw"
    );
    settle(&mut viewer);
    assert!(viewer.is_idle());

    // A click traces the pixel's rays and draws them until the view changes.
    let mut plain = Vec::new();
    viewer.apply(Input::Key(Key::ToggleHud)).unwrap();
    viewer.framebuffer(&mut plain);
    viewer.apply(Input::Trace(60, 40)).unwrap();
    assert!(viewer.traced().is_some_and(|t| t.count() >= 1));
    let mut drawn = Vec::new();
    viewer.framebuffer(&mut drawn);
    assert!(
        plain.iter().zip(&drawn).filter(|(a, b)| a != b).count() > 5,
        "rays drawn"
    );
    viewer.apply(Input::Pan { right: 0.01, up: 0.0 }).unwrap();
    assert!(viewer.traced().is_none());
    assert!(viewer.apply(Input::Trace(500, 0)).is_err(), "outside the image");
}

fn view(args: &[&str], display: bool) -> Output {
    let mut c = common::rayme_command();
    c.arg("view").args(args);
    if !display {
        c.env_remove("DISPLAY").env_remove("WAYLAND_DISPLAY");
    }
    c.output().unwrap()
}

#[test]
fn scripted_headless_runs_save_the_camera_render_uses() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = common::scene_path("mirror-table.gltf");
    let script = common::write(d, "tour.script", "orbit 20 5\nzoom 0.9\nkey s\nkey h\nwait 30\n");
    let (shot, saved) = (d.join("shot.png"), d.join("cam.json"));
    let out = view(
        &[
            scene.to_str().unwrap(),
            "--headless",
            "--script",
            script.to_str().unwrap(),
            "--save-camera",
            saved.to_str().unwrap(),
            "--screenshot",
            shot.to_str().unwrap(),
            "--report",
        ],
        false,
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("fps") && report.contains("previews"), "{report}");
    // The camera S saved renders, with `rayme render`, exactly what the viewer showed.
    let rendered = d.join("rendered.png");
    let out = common::rayme_command()
        .arg("render")
        .arg(&scene)
        .args(["--width", "640", "--height", "360", "--aa", "none", "-q", "--camera"])
        .arg(&saved)
        .arg("-o")
        .arg(&rendered)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let a = image::open(&shot).unwrap().to_rgb8();
    let b = image::open(&rendered).unwrap().to_rgb8();
    assert!(
        a == b,
        "viewer screenshot (status lines off) equals the render of the saved camera"
    );

    // Bad input: a broken script names its line; no display without --headless says so.
    let bad = common::write(d, "bad.script", "orbit 1 2\nspin 3\n");
    let out = view(
        &[scene.to_str().unwrap(), "--headless", "--script", bad.to_str().unwrap()],
        false,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("bad.script") && err.contains("line 2"),
        "{err}"
    );
    let out = view(&[scene.to_str().unwrap(), "--headless"], false);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--script"));
    let out = view(
        &[
            scene.to_str().unwrap(),
            "--headless",
            "--max-frames",
            "2",
            "--width",
            "100000",
            "--height",
            "100000",
        ],
        false,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(1) && err.contains("too large"), "{err}");
    let out = view(&[scene.to_str().unwrap(), "--max-frames", "3"], false);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--headless") && !err.contains("panick"),
        "{err}"
    );
}

#[test]
fn a_real_window_under_xvfb_shows_the_viewer_frame() {
    let test = "a_real_window_under_xvfb_shows_the_viewer_frame";
    let found = Command::new("sh").args(["-c", "command -v xvfb-run"]).output();
    if !found.is_ok_and(|f| f.status.success()) {
        common::skip(
            test,
            "xvfb-run is not installed (apt-get install xvfb)",
            "RAYME_REQUIRE_XVFB",
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = common::scene_path("cornell-box.gltf");
    let script = common::write(d, "w.script", "orbit 15 5\nkey h\nwait 25\n");
    let (window_shot, headless_shot) = (d.join("window.png"), d.join("headless.png"));
    let base = [
        scene.to_str().unwrap(),
        "--script",
        script.to_str().unwrap(),
        "--screenshot",
    ];
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(common::rayme_bin())
        .arg("view")
        .args(base)
        .arg(&window_shot)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = view(
        &[&base[..], &[headless_shot.to_str().unwrap(), "--headless"]].concat(),
        false,
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let shown = image::open(&window_shot).unwrap().to_rgb8();
    assert_eq!(shown.dimensions(), (640, 360));
    let colours: std::collections::HashSet<[u8; 3]> = shown.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 100, "not blank: {} colours", colours.len());
    let expected = image::open(&headless_shot).unwrap().to_rgb8();
    assert!(
        shown == expected,
        "the window (read back from the X server) shows the viewer's frame"
    );
}

#[test]
fn l_toggles_depth_of_field_and_a_focus_click_puts_the_focal_plane_on_the_surface() {
    let dir = tempfile::tempdir().unwrap();
    let scene = rayme::load_scene(&common::scene_path("still-life.obj")).unwrap();
    let camera = CameraSpec::framing(&scene.bounds());
    let mut viewer = Viewer::new(&scene, Backend::default_available(), &camera, settings(dir.path())).unwrap();
    assert!(!viewer.lens().on && viewer.camera().aperture_radius == 0.0);
    settle(&mut viewer);
    let sharp = viewer.film().clone();
    // Focus on what the middle pixel shows: the focal plane's depth is that surface's depth
    // along the view, as trace-pixel finds it.
    viewer.apply(Input::Focus(60, 40)).unwrap();
    let accel = Accel::build(&scene, viewer.backend()).unwrap();
    let tree = Renderer::new(&scene, &accel)
        .resolution(120, 80)
        .camera(camera)
        .trace_pixel(60, 40, [0.5, 0.5])
        .unwrap();
    let point = glam::Vec3::from_array(tree.hit.as_ref().expect("the middle pixel sees the still life").point);
    let depth = (point - camera.eye).dot((camera.target - camera.eye).normalize());
    let lens = viewer.lens();
    assert!(
        lens.on && (lens.focus_distance.unwrap() - depth).abs() < 1e-4 * depth,
        "{lens:?} vs {depth}"
    );
    let focused = viewer.camera();
    // (The viewer's eye comes back from its orbit's angles, so the depths agree to rounding.)
    assert!((focused.focus_distance.unwrap() - depth).abs() < 1e-4 * depth);
    assert!((focused.aperture_radius - 0.01 * depth).abs() < 1e-6);
    assert!(viewer.status_lines()[1].contains("depth of field on"));
    // The image is the render through that lens, and it differs from the pinhole's.
    settle(&mut viewer);
    let through_lens = Renderer::new(&scene, &accel)
        .resolution(120, 80)
        .camera(focused)
        .anti_aliasing(AntiAliasing::None)
        .render()
        .unwrap();
    assert_eq!(viewer.film(), &through_lens);
    assert_ne!(viewer.film(), &sharp);
    // L turns it off again: back to the pinhole image.
    viewer.apply(Input::Key(Key::from_name("l").unwrap())).unwrap();
    assert!(!viewer.lens().on && viewer.camera().aperture_radius == 0.0);
    settle(&mut viewer);
    assert_eq!(viewer.film(), &sharp);
    // Scripts say it as "focus X Y".
    let script = common::write(dir.path(), "s.txt", "focus 60 40\nkey l\n");
    let steps = rayme::viewer::script::load(&script).unwrap();
    assert_eq!(steps.len(), 2);
}

#[test]
fn a_scaled_preview_traces_blocks_and_the_view_still_refines_to_the_render() {
    let dir = tempfile::tempdir().unwrap();
    let scene = rayme::load_scene(&common::scene_path("still-life.obj")).unwrap();
    let camera = CameraSpec::framing(&scene.bounds());
    let (w, h) = (121, 81);
    let settings = ViewSettings {
        width: w,
        height: h,
        preview_scale: Some(3),
        ..settings(dir.path())
    };
    let mut viewer = Viewer::new(&scene, Backend::default_available(), &camera, settings).unwrap();
    assert!(viewer.step().unwrap() && viewer.last_frame().preview);
    assert!(
        viewer.status_lines()[0].contains("preview 1/3"),
        "{:?}",
        viewer.status_lines()
    );
    // The preview: 3x3 blocks of one value each (the edge blocks cut off), the value of the
    // preview render at a third of the size.
    let accel = Accel::build(&scene, viewer.backend()).unwrap();
    let small = Renderer::new(&scene, &accel)
        .resolution(w.div_ceil(3), h.div_ceil(3))
        .camera(viewer.camera())
        .preview()
        .render()
        .unwrap();
    let film = viewer.film();
    for y in 0..h {
        for x in 0..w {
            assert_eq!(film.get(x, y), small.get(x / 3, y / 3), "pixel ({x}, {y})");
        }
    }
    let distinct: std::collections::HashSet<[u32; 3]> =
        film.pixels().iter().map(|p| p.to_array().map(f32::to_bits)).collect();
    assert!(distinct.len() > 20, "the preview shows the scene");
    // At rest, the refinement lands the exact full-resolution render.
    settle(&mut viewer);
    let full = Renderer::new(&scene, &accel)
        .resolution(w, h)
        .camera(viewer.camera())
        .render()
        .unwrap();
    assert_eq!(viewer.film(), &full);
    // The default scale keeps previews within 640x360 pixels.
    assert_eq!(ViewSettings::auto_preview_scale(640, 360), 1);
    assert_eq!(ViewSettings::auto_preview_scale(1280, 720), 2);
    assert_eq!(ViewSettings::auto_preview_scale(1920, 1080), 3);
    assert_eq!(ViewSettings::auto_preview_scale(1, 1), 1);
}
