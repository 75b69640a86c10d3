//! `rayme gallery`: scene files under a folder become one labelled contact sheet; a scene that
//! fails is a red tile, and the sheet is still written.
use crate::common;

const QUAD: &str = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n";

#[test]
fn every_scene_gets_a_tile_and_failures_are_red() {
    let dir = tempfile::tempdir().unwrap();
    common::write(dir.path(), "a-quad.obj", QUAD);
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    common::write(&dir.path().join("sub"), "b-broken.gltf", "{ not json");
    common::write(dir.path(), "notes.txt", "not a scene");
    let out = dir.path().join("sheet.png");
    let r = common::rayme_command()
        .args(["gallery", "--width", "64", "--height", "48", "--columns", "2", "-o"])
        .arg(&out)
        .arg(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert!(stderr.contains("b-broken.gltf"), "the failure is reported: {stderr}");
    assert!(stderr.contains("2 scenes, 1 failed"), "{stderr}");
    let sheet = image::open(&out).unwrap().to_rgb8();
    // Two cells of 64 + 4 wide and 48 + 20 + 4 high, with a 4-pixel margin.
    assert_eq!(sheet.dimensions(), (4 + 2 * 68, 4 + 72));
    let quad_centre = sheet.get_pixel(4 + 32, 4 + 24).0;
    let background = sheet.get_pixel(4 + 2, 4 + 2).0;
    assert_ne!(quad_centre, background, "the quad fills the middle of its tile");
    let failed = sheet.get_pixel(4 + 68 + 60, 4 + 44).0;
    assert!(
        failed[0] > 3 * failed[1].max(1),
        "the broken scene's tile is red: {failed:?}"
    );
}

#[test]
fn a_folder_without_scenes_is_an_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sheet.png");
    let r = common::rayme_command()
        .args(["gallery", "-o"])
        .arg(&out)
        .arg(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no scene files"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(!out.exists());
}
