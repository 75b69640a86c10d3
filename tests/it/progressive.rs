//! Progressive renders: a preview, then interleaved shares of the final tiles; the last image
//! is the one-pass render, and Ctrl-C keeps the best image so far.

use crate::common;

use rayme::accel::{Accel, Backend};
use rayme::render::progressive::Progress;
use rayme::render::TileShare;
use rayme::render::{tiles, AntiAliasing};
use rayme::{Film, Renderer};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};

#[test]
fn passes_land_final_tiles_over_the_preview_and_end_at_the_one_pass_image() {
    let scene = rayme::load_scene(&common::scene_path("still-life.obj")).unwrap();
    let accel = Accel::build(&scene, Backend::default_available()).unwrap();
    let renderer = Renderer::new(&scene, &accel)
        .resolution(150, 100)
        .anti_aliasing(AntiAliasing::Adaptive);
    let final_film = renderer.render().unwrap();
    let preview = renderer.preview().render().unwrap();
    assert_ne!(preview, final_film, "the preview is cheaper: no AA, no secondary rays");
    let grid = tiles(150, 100);
    let mut seen = Vec::new();
    let (film, _, progress) = renderer
        .render_progressive(3, |film: &Film, done, passes| {
            assert_eq!(passes, 3);
            // Tiles of the shares done hold the final pixels, the others the preview's.
            for (i, t) in grid.iter().enumerate() {
                let landed = (0..done).any(|k| TileShare { index: k, count: 3 }.holds(i));
                let expected = if landed { &final_film } else { &preview };
                for y in t.y0..t.y1 {
                    for x in t.x0..t.x1 {
                        assert_eq!(film.get(x, y), expected.get(x, y), "pass {done}, tile {i}");
                    }
                }
            }
            seen.push(done);
            Ok(())
        })
        .unwrap();
    assert_eq!(seen, vec![0, 1, 2, 3]);
    assert_eq!(progress, Progress::Complete);
    assert_eq!(film, final_film, "bit for bit");

    // Interrupted after the first share: the rest keeps the preview.
    let flag = AtomicBool::new(false);
    let interrupted = renderer.clone().interrupt_flag(&flag);
    let (film, _, progress) = interrupted
        .render_progressive(3, |_, done, _| {
            if done == 1 {
                flag.store(true, Ordering::Relaxed);
            }
            Ok(())
        })
        .unwrap();
    assert_eq!(progress, Progress::Interrupted(1));
    let share0 = TileShare { index: 0, count: 3 };
    for (i, t) in grid.iter().enumerate() {
        let expected = if share0.holds(i) { &final_film } else { &preview };
        assert_eq!(film.get(t.x0, t.y0), expected.get(t.x0, t.y0), "tile {i}");
    }
}

#[test]
fn cli_progressive_matches_one_pass_and_ctrl_c_keeps_the_best_image() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("cornell-box.gltf");
    let (one, progressive) = (dir.path().join("one.png"), dir.path().join("progressive.png"));
    let run = |extra: &[&str], out: &std::path::Path| {
        common::rayme_command()
            .arg("render")
            .arg(&scene)
            .args(["--width", "160", "--height", "120", "--aa", "adaptive", "-o"])
            .arg(out)
            .args(extra)
            .output()
            .unwrap()
    };
    assert!(run(&["-q"], &one).status.success());
    let out = run(&["--progressive", "0"], &progressive);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.matches("progressive: wrote").count() >= 10,
        "an image after every pass: {err}"
    );
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&progressive).unwrap());
    assert!(!run(&["--progressive", "-1"], &progressive).status.success());

    // A long render, interrupted once its preview is on disk.
    let slow = dir.path().join("slow.png");
    let child = common::rayme_command()
        .arg("render")
        .arg(&scene)
        .args([
            "--width",
            "1280",
            "--height",
            "960",
            "--reference",
            "--progressive",
            "0.2",
            "-o",
        ])
        .arg(&slow)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while !slow.exists() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(slow.exists(), "the preview is written first");
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted: wrote the best image so far"), "{err}");
    let image = image::open(&slow).unwrap();
    assert_eq!((image.width(), image.height()), (1280, 960));
    let leftovers = std::fs::read_dir(dir.path())
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".tmp"));
    assert_eq!(leftovers.count(), 0, "no temporary files left");
}
