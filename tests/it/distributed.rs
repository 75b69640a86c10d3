//! Split renders: `rayme render --tiles K/N` and `rayme merge` give the one-process image byte
//! for byte, and refuse parts that do not make one image.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn rayme(args: &[&str]) -> Output {
    common::rayme_command().args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Renders `scene` in `n` parts with `options`, returning the part files.
fn render_parts(dir: &Path, scene: &Path, n: u32, options: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let part = dir.join(format!("part-{k}-of-{n}.rpart"));
            let share = format!("{k}/{n}");
            let mut args = vec!["render", s(scene), "--tiles", &share, "-q", "-o", s(&part)];
            args.extend_from_slice(options);
            let out = rayme(&args);
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            part
        })
        .collect()
}

#[test]
fn merged_parts_equal_the_single_render_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("still-life.obj");
    for (n, options) in [
        (4, vec!["--width", "200", "--height", "130"]),
        (3, vec!["--width", "97", "--height", "61", "--aa", "adaptive"]),
        (1, vec!["--width", "40", "--height", "30", "--aa", "4"]),
    ] {
        let parts = render_parts(dir.path(), &scene, n, &options);
        for ext in ["png", "exr"] {
            let single = dir.path().join(format!("single.{ext}"));
            let merged = dir.path().join(format!("merged.{ext}"));
            let mut args = vec!["render", s(&scene), "-q", "-o", s(&single)];
            args.extend_from_slice(&options);
            assert!(rayme(&args).status.success());
            let mut args = vec!["merge", "-q", "-o", s(&merged)];
            // Any order of the parts.
            args.extend(parts.iter().rev().map(|p| s(p)));
            let out = rayme(&args);
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            assert!(
                std::fs::read(&single).unwrap() == std::fs::read(&merged).unwrap(),
                "{n} parts {options:?} .{ext}: merged differs from the single render"
            );
        }
    }
}

#[test]
fn merge_refuses_missing_overlapping_and_mismatched_parts() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("cornell-box.gltf");
    let size = ["--width", "100", "--height", "70"];
    let parts = render_parts(dir.path(), &scene, 3, &size);
    let out_png = dir.path().join("out.png");
    let merge = |files: &[&Path]| {
        let mut args = vec!["merge", "-o", s(&out_png)];
        args.extend(files.iter().map(|p| s(p)));
        rayme(&args)
    };
    let check = |out: Output, needles: &[&str]| {
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(!out.status.success(), "should fail: {err}");
        for n in needles {
            assert!(err.contains(n), "{err:?} lacks {n:?}");
        }
        assert!(!err.contains("panick"), "{err}");
        assert!(!out_png.exists(), "no output on failure");
    };
    check(merge(&[&parts[0], &parts[2]]), &["missing", "share 1/3"]);
    check(
        merge(&[&parts[0], &parts[1], &parts[2], &parts[1]]),
        &["overlaps", "part-1-of-3.rpart"],
    );
    // Another render's share (other AA) is refused by its settings.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    let foreign = render_parts(&other, &scene, 3, &["--width", "100", "--height", "70", "--aa", "4"]);
    check(
        merge(&[&parts[0], &foreign[1], &parts[2]]),
        &["other settings", "other/part-1-of-3.rpart"],
    );
    // And so is a share drawn with another --seed: its noise would not match its neighbours'.
    let seeded = dir.path().join("seeded");
    std::fs::create_dir(&seeded).unwrap();
    let reseeded = render_parts(&seeded, &scene, 3, &["--width", "100", "--height", "70", "--seed", "3"]);
    check(
        merge(&[&parts[0], &reseeded[1], &parts[2]]),
        &["other settings", "seeded/part-1-of-3.rpart"],
    );
    // Truncated and non-part files.
    let bytes = std::fs::read(&parts[1]).unwrap();
    let cut = dir.path().join("cut.rpart");
    std::fs::write(&cut, &bytes[..bytes.len() - 7]).unwrap();
    check(merge(&[&parts[0], &cut, &parts[2]]), &["cut.rpart", "truncated"]);
    let png = dir.path().join("fake.rpart");
    std::fs::write(&png, b"\x89PNG\r\n").unwrap();
    check(merge(&[&png]), &["fake.rpart", "not a rayme partial"]);
    check(merge(&[&dir.path().join("absent.rpart")]), &["absent.rpart"]);
    // And the complete set merges.
    assert!(merge(&[&parts[2], &parts[0], &parts[1]]).status.success());
    assert!(out_png.exists());

    // --tiles needs a .rpart output, and .rpart needs --tiles; bad shares are refused.
    for (args, needle) in [
        (vec!["--tiles", "0/2", "-o", "x.png"], ".rpart"),
        (vec!["-o", "x.rpart"], "--tiles"),
        (vec!["--tiles", "2/2", "-o", "x.rpart"], "K/N"),
        (vec!["--tiles", "1", "-o", "x.rpart"], "K/N"),
    ] {
        let mut full = vec!["render", s(&scene), "-q"];
        full.extend(args.iter().copied());
        let out = rayme(&full);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(needle), "{args:?}: {err}");
    }
}
