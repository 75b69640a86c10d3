//! Many views in one run: `--camera` with a list of cameras or a glob of camera files renders
//! one frame each; `--frames K/N` splits them across processes.

use crate::common;

use std::path::Path;
use std::process::Output;

fn render(scene: &Path, camera: &str, output: &Path, extra: &[&str]) -> Output {
    common::rayme_command()
        .arg("render")
        .arg(scene)
        .args(["--camera", camera, "--width", "96", "--height", "64", "-q", "-o"])
        .arg(output)
        .args(extra)
        .output()
        .unwrap()
}

const CAMERAS: [&str; 3] = [
    r#"{"eye":[3,3,5],"target":[0,0.5,0],"up":[0,1,0],"vfov_deg":40}"#,
    r#"{"eye":[-3,2,5],"target":[0,0.5,0],"up":[0,1,0],"vfov_deg":35}"#,
    r#"{"eye":[0.5,4,3],"target":[0,0,0],"up":[0,1,0],"vfov_deg":60}"#,
];

#[test]
fn a_camera_list_renders_each_frame_as_a_single_render_would() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = common::scene_path("still-life.obj");
    let list = common::write(d, "shots.json", format!("[{}]", CAMERAS.join(",")));
    let out = render(&scene, list.to_str().unwrap(), &d.join("shot.png"), &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut frames = Vec::new();
    for (i, cam) in CAMERAS.iter().enumerate() {
        let file = common::write(d, &format!("cam{i}.json"), cam);
        let single = d.join(format!("single{i}.png"));
        assert!(render(&scene, file.to_str().unwrap(), &single, &[]).status.success());
        let frame = std::fs::read(d.join(format!("shot-{i:04}.png"))).unwrap();
        assert_eq!(frame, std::fs::read(&single).unwrap(), "frame {i}");
        frames.push(frame);
    }
    assert_ne!(frames[0], frames[1], "different views");

    // A glob of camera files, in name order, with a printf-style name.
    let pattern = d.join("cam*.json");
    let out = render(&scene, pattern.to_str().unwrap(), &d.join("g%02d.png"), &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (i, frame) in frames.iter().enumerate() {
        assert_eq!(&std::fs::read(d.join(format!("g{i:02}.png"))).unwrap(), frame);
    }

    // Split by frame: shares 0/2 and 1/2 write frames {0, 2} and {1}.
    let split = d.join("split");
    std::fs::create_dir(&split).unwrap();
    for share in ["0/2", "1/2"] {
        let out = render(
            &scene,
            list.to_str().unwrap(),
            &split.join("f.png"),
            &["--frames", share],
        );
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let mut names: Vec<String> = std::fs::read_dir(&split)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["f-0000.png", "f-0001.png", "f-0002.png"]);
    assert_eq!(&std::fs::read(split.join("f-0002.png")).unwrap(), &frames[2]);
}

#[test]
fn bad_camera_lists_are_refused_with_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = common::scene_path("cornell-box.gltf");
    let out_png = d.join("out.png");
    let bad_camera = r#"{"eye":[1,1,1],"target":[1,1,1],"up":[0,1,0],"vfov_deg":40}"#;
    let cases = [
        (common::write(d, "empty.json", "[]"), "empty list"),
        (
            common::write(d, "badone.json", format!("[{},{bad_camera}]", CAMERAS[0])),
            "camera 1",
        ),
        (common::write(d, "junk.json", "[{\"eye\": 3}]"), "not a camera file"),
        (d.join("none*.json"), "no camera file matches"),
    ];
    for (file, needle) in cases {
        let out = render(&scene, file.to_str().unwrap(), &out_png, &[]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{file:?}");
        assert!(
            err.contains(file.file_name().unwrap().to_str().unwrap()) && err.contains(needle),
            "{err}"
        );
        assert!(!out_png.exists() && !d.join("out-0000.png").exists(), "nothing written");
    }
    let list = common::write(d, "two.json", format!("[{},{}]", CAMERAS[0], CAMERAS[1]));
    let saved = d.join("saved.json");
    let out = render(
        &scene,
        list.to_str().unwrap(),
        &out_png,
        &["--save-camera", saved.to_str().unwrap()],
    );
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--save-camera"));
    let out = render(&scene, list.to_str().unwrap(), &out_png, &["--frames", "5/7"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("no frame"));
    // Commands that take one camera say so.
    let out = common::rayme(&[&"trace-pixel", &scene, &"1", &"1", &"--camera", &list]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("holds 2 cameras"));
}
