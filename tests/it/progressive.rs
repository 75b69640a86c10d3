//! Progressive renders: a preview, then interleaved shares of the final tiles, or with a fixed
//! sample count the samples accumulating; the last image is the one-pass render, and Ctrl-C
//! keeps the best image so far.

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
    assert_eq!(progress, Progress::Interrupted { done: 1, passes: 3 });
    let share0 = TileShare { index: 0, count: 3 };
    for (i, t) in grid.iter().enumerate() {
        let expected = if share0.holds(i) { &final_film } else { &preview };
        assert_eq!(film.get(t.x0, t.y0), expected.get(t.x0, t.y0), "tile {i}");
    }
}

/// Root-mean-square difference of two films (linear radiance).
fn rmse(a: &Film, b: &Film) -> f64 {
    let sum: f64 = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .map(|(p, q)| (*p - *q).length_squared() as f64)
        .sum();
    (sum / a.pixels().len() as f64).sqrt()
}

#[test]
fn a_fixed_sample_count_accumulates_and_each_pass_is_the_render_at_its_count() {
    // The interior: sky, sun, an area light and a glossy floor, so every pixel is noisy.
    let path = common::scene_path("interior.gltf");
    let scene = rayme::load_scene_lit(&path, None, Default::default()).unwrap().scene;
    for backend in Backend::available() {
        let accel = Accel::build(&scene, backend).unwrap();
        let at = |n: u32| {
            Renderer::new(&scene, &accel)
                .resolution(96, 64)
                .anti_aliasing(AntiAliasing::Samples(n))
        };
        let reference = at(64).render().unwrap();
        let renderer = at(12);
        let mut errors = Vec::new();
        let (film, stats, progress) = renderer
            .render_progressive(16, |film: &Film, done, passes| {
                assert_eq!(passes, 5, "samples 1, 2, 4, 8 and 12, not the 16 shares");
                if done > 0 {
                    let n = [1, 2, 4, 8, 12][done as usize - 1];
                    assert_eq!(
                        film,
                        &at(n).render().unwrap(),
                        "{backend}: pass {done} is the {n}-spp render"
                    );
                    errors.push(rmse(film, &reference));
                }
                Ok(())
            })
            .unwrap();
        assert_eq!(progress, Progress::Complete);
        let (one_pass, one_pass_stats) = at(12).render_with_stats().unwrap();
        assert_eq!(film, one_pass, "{backend}: bit for bit");
        // The sky guide is learnt once, by the first pass, and the others steer by it.
        assert!(one_pass_stats.sky_guide_rays > 0 && one_pass_stats.sky_guide_cells > 0);
        assert_eq!(
            (stats.sky_guide_rays, stats.sky_guide_cells),
            (one_pass_stats.sky_guide_rays, one_pass_stats.sky_guide_cells),
            "{backend}: one learning for the 5 passes"
        );
        println!("{backend}: RMSE against 64 spp after 1, 2, 4, 8, 12 spp: {errors:.4?}");
        assert!(
            errors[4] < 0.6 * errors[0] && errors[3] < errors[1],
            "{backend}: the image converges: {errors:?}"
        );

        // A renderer set to one share of the tiles still accumulates every pixel.
        let shared = at(4).share(TileShare { index: 0, count: 2 });
        let (film, _, _) = shared.render_progressive(16, |_, _, _| Ok(())).unwrap();
        assert_eq!(film, at(4).render().unwrap(), "{backend}: every tile");

        // Interrupted within a pass: the film keeps the last whole pass's image.
        let flag = AtomicBool::new(false);
        let (film, _, progress) = renderer
            .clone()
            .interrupt_flag(&flag)
            .render_progressive(16, |_, done, _| {
                if done == 2 {
                    flag.store(true, Ordering::Relaxed);
                }
                Ok(())
            })
            .unwrap();
        assert_eq!(progress, Progress::Interrupted { done: 2, passes: 5 });
        assert_eq!(
            film,
            at(2).render().unwrap(),
            "{backend}: the mean of the first 2 samples"
        );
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
            .args(["--width", "160", "--height", "120", "-o"])
            .arg(out)
            .args(extra)
            .output()
            .unwrap()
    };
    assert!(run(&["-q", "--aa", "adaptive"], &one).status.success());
    let out = run(&["--progressive", "0", "--aa", "adaptive"], &progressive);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.matches("progressive: wrote").count() >= 10,
        "an image after every pass: {err}"
    );
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&progressive).unwrap());
    assert!(!run(&["--progressive", "-1"], &progressive).status.success());

    // With --spp the passes are the samples accumulating (1, 2, 4, 8 per pixel).
    assert!(run(&["-q", "--spp", "8"], &one).status.success());
    let out = run(&["--progressive", "0", "--spp", "8"], &progressive);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("wrote") && err.contains("(3/4 final passes)"), "{err}");
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&progressive).unwrap());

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
