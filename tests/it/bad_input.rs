//! Bad input: a one-line error naming the file and the problem, a non-zero exit, no panic and
//! no output file.
use crate::common;

use std::path::{Path, PathBuf};

/// Runs `rayme render SCENE -o OUT` and checks the failure contract; returns stderr.
fn render_fails(scene: &Path, extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let size: &[&str] = if extra.contains(&"--width") {
        &[]
    } else {
        &["--width", "32", "--height", "24"]
    };
    let result = common::rayme_command()
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(&out)
        .arg("-q")
        .args(size)
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
    assert!(
        !result.status.success(),
        "expected failure for {}: {stderr}",
        scene.display()
    );
    assert_eq!(
        result.status.code(),
        Some(1),
        "a clean error exit, not a crash: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("rayme: error: "), "{stderr}");
    assert!(!out.exists(), "no output file on failure");
    let leftovers: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(leftovers.is_empty(), "no temporary files left: {leftovers:?}");
    stderr
}

fn expect(stderr: &str, needles: &[&str]) {
    for n in needles {
        assert!(stderr.contains(n), "expected {n:?} in {stderr:?}");
    }
}

#[test]
fn missing_file_and_unknown_extension() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nothing.obj");
    expect(&render_fails(&missing, &[]), &["nothing.obj", "No such file"]);
    let stl = common::write(dir.path(), "model.stl", "solid x\nendsolid x\n");
    expect(&render_fails(&stl, &[]), &["model.stl", "unknown scene format .stl"]);
    let noext = common::write(dir.path(), "model", "");
    expect(&render_fails(&noext, &[]), &["model", "no file extension"]);
}

#[test]
fn malformed_obj_and_mtl() {
    let dir = tempfile::tempdir().unwrap();
    let p = common::write(dir.path(), "short.obj", "v 1 2\nf 1 1 1\n");
    expect(&render_fails(&p, &[]), &["short.obj", "malformed OBJ"]);
    let p = common::write(dir.path(), "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    expect(&render_fails(&p, &[]), &["range.obj"]);
    let p = common::write(dir.path(), "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    expect(&render_fails(&p, &[]), &["nan.obj", "NaN or infinite"]);
    let p = common::write(dir.path(), "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
    expect(&render_fails(&p, &[]), &["inf.obj", "NaN or infinite"]);
    let p = common::write(
        dir.path(),
        "nanuv.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 NaN\nf 1/1 2/1 3/1\n",
    );
    expect(&render_fails(&p, &[]), &["nanuv.obj", "texture coordinate is NaN"]);
    let p = common::write(
        dir.path(),
        "nannormal.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 inf 1\nf 1//1 2//1 3//1\n",
    );
    expect(&render_fails(&p, &[]), &["nannormal.obj", "normal is NaN"]);
    // Not UTF-8 (a Latin-1 object name): still loads, the name decoded lossily.
    let p = common::write(
        dir.path(),
        "latin1.obj",
        b"o caf\xe9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".as_slice(),
    );
    assert_eq!(rayme::load_scene(&p).unwrap().unique_triangle_count(), 1);
    let p = common::write(
        dir.path(),
        "nomtl.obj",
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    // A missing material library is a warning (the default material is used), an error under
    // --strict.
    let out = dir.path().join("nomtl.png");
    let run = common::rayme_command()
        .args(["render", "-q", "--width", "8", "--height", "8", "-o"])
        .arg(&out)
        .arg(&p)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("warning") && stderr.contains("gone.mtl"), "{stderr}");
    std::fs::remove_file(&out).unwrap();
    expect(
        &render_fails(&p, &["--strict"]),
        &["gone.mtl", "No such file", "--strict"],
    );
    // Found by fuzzing: a two-number colour used to panic inside tobj.
    common::write(dir.path(), "two.mtl", "newmtl a\nKe 0 1\n");
    let p = common::write(
        dir.path(),
        "two.obj",
        "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    expect(&render_fails(&p, &[]), &["two.mtl", "Ke needs 1 or 3 numbers"]);
    common::write(dir.path(), "bad.mtl", "newmtl a\nKd 1 x 1\n");
    let p = common::write(
        dir.path(),
        "badmtl.obj",
        "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    expect(&render_fails(&p, &[]), &["bad.mtl", "malformed MTL"]);
}

#[test]
fn malformed_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let p = common::write(dir.path(), "notjson.gltf", "{ not json");
    expect(&render_fails(&p, &[]), &["notjson.gltf", "malformed glTF"]);
    let p = common::write(dir.path(), "truncated.glb", b"glTF\x02\x00\x00\x00\xff\x00\x00\x00JSON");
    expect(&render_fails(&p, &[]), &["truncated.glb", "malformed glTF"]);

    // Missing .bin.
    let mut doc = common::gltf_doc(dir.path(), "a", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["buffers"][0]["uri"] = serde_json::json!("missing.bin");
    expect(
        &render_fails(&common::write_gltf(dir.path(), "nobin", &doc), &[]),
        &["nobin.gltf", "buffer"],
    );

    // A required extension rayme cannot read is named.
    let mut doc = common::gltf_doc(dir.path(), "e", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["extensionsUsed"] = serde_json::json!(["KHR_texture_basisu", "KHR_mesh_quantization", "EXT_fancy"]);
    doc["extensionsRequired"] = serde_json::json!(["KHR_texture_basisu", "KHR_mesh_quantization", "EXT_fancy"]);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "basisu", &doc), &[]),
        &[
            "basisu.gltf",
            "requires the glTF extensions KHR_texture_basisu, EXT_fancy, which rayme cannot read",
        ],
    );
    // A Draco stream that is not one is an error naming the extension.
    let mut doc = common::gltf_doc(dir.path(), "d", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    doc["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    doc["meshes"][0]["primitives"][0]["extensions"] = serde_json::json!({
        "KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}});
    expect(
        &render_fails(&common::write_gltf(dir.path(), "draco", &doc), &[]),
        &["draco.gltf", "KHR_draco_mesh_compression data: cannot decode"],
    );

    // A scene index past the file's scenes.
    let doc = common::gltf_doc(dir.path(), "s", &common::TRIANGLE, Some(&[0, 1, 2]));
    expect(
        &render_fails(&common::write_gltf(dir.path(), "scenes", &doc), &["--gltf-scene", "3"]),
        &["scenes.gltf", "has no scene 3 (it has 1"],
    );

    // Vertex index out of range.
    let doc = common::gltf_doc(dir.path(), "b", &common::TRIANGLE, Some(&[0, 1, 7]));
    expect(
        &render_fails(&common::write_gltf(dir.path(), "range", &doc), &[]),
        &["range.gltf", "index 7 out of range"],
    );

    // NaN position.
    let mut tri = common::TRIANGLE;
    tri[1][1] = f32::NAN;
    let mut doc = common::gltf_doc(dir.path(), "c", &tri, Some(&[0, 1, 2]));
    doc["accessors"][0]["min"] = serde_json::json!([0.0, 0.0, 0.0]);
    doc["accessors"][0]["max"] = serde_json::json!([1.0, 1.0, 0.0]);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "nan", &doc), &[]),
        &["nan.gltf", "NaN or infinite"],
    );

    // An accessor that claims more vertices than its buffer view holds.
    let mut doc = common::gltf_doc(dir.path(), "d", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["accessors"][0]["count"] = serde_json::json!(1000);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "overrun", &doc), &[]),
        &["overrun.gltf"],
    );

    // Wrong accessor types: float indices, 2-component positions.
    let mut doc = common::gltf_doc(dir.path(), "g", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["accessors"][1]["componentType"] = serde_json::json!(5126);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "floatidx", &doc), &[]),
        &["floatidx.gltf"],
    );
    let mut doc = common::gltf_doc(dir.path(), "h", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["accessors"][0]["type"] = serde_json::json!("VEC2");
    expect(
        &render_fails(&common::write_gltf(dir.path(), "vec2pos", &doc), &[]),
        &["vec2pos.gltf"],
    );

    // An absurd element count is refused before anything is allocated for it.
    let mut doc = common::gltf_doc(dir.path(), "i", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["accessors"][0]["count"] = serde_json::json!(4_000_000_000_000u64);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "absurd", &doc), &[]),
        &["absurd.gltf"],
    );
    let mut doc = common::gltf_doc(dir.path(), "j", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["accessors"][0] = serde_json::json!({"componentType": 5126, "count": 3_000_000_000u64, "type": "VEC3", "min": [0,0,0], "max": [1,1,0],
        "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5125}, "values": {"bufferView": 0}}});
    expect(
        &render_fails(&common::write_gltf(dir.path(), "sparse", &doc), &[]),
        &["sparse.gltf"],
    );

    // Found by fuzzing: an index accessor with no elements made the gltf crate's reader
    // compute `count - 1` and overflow.
    let mut doc = common::gltf_doc(dir.path(), "k", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["accessors"][1]["count"] = serde_json::json!(0);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "empty", &doc), &[]),
        &["empty.gltf", "accessor 1 has no elements"],
    );

    // A cyclic node graph.
    let mut doc = common::gltf_doc(dir.path(), "e", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["nodes"] = serde_json::json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "cycle", &doc), &[]),
        &["cycle.gltf"],
    );

    // Found by fuzzing: a primitive naming accessors the file does not have made the gltf
    // crate's validator panic; it is a clean error.
    let p = common::root().join("tests/hostile/missing-accessors.gltf");
    expect(&render_fails(&p, &[]), &["missing-accessors.gltf", "malformed glTF"]);

    // Found by fuzzing: an image with neither a uri nor a bufferView (or a bufferView without a
    // mimeType) made the gltf crate panic; it is a warning, and the render goes on.
    for image in [serde_json::json!({}), serde_json::json!({"bufferView": 0})] {
        let mut doc = common::gltf_doc(dir.path(), "img", &common::TRIANGLE, Some(&[0, 1, 2]));
        doc["images"] = serde_json::json!([image]);
        doc["textures"] = serde_json::json!([{"source": 0}]);
        doc["materials"] = serde_json::json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
        doc["meshes"][0]["primitives"][0]["material"] = serde_json::json!(0);
        let scene = rayme::load_scene(&common::write_gltf(dir.path(), "img", &doc)).unwrap();
        assert!(
            scene.warnings.iter().any(|w| w.contains("image 0 has neither a uri")),
            "{:?}",
            scene.warnings
        );
    }

    // A mesh index that does not exist.
    let mut doc = common::gltf_doc(dir.path(), "f", &common::TRIANGLE, Some(&[0, 1, 2]));
    doc["nodes"][0]["mesh"] = serde_json::json!(5);
    expect(
        &render_fails(&common::write_gltf(dir.path(), "nomesh", &doc), &[]),
        &["nomesh.gltf"],
    );
}

#[test]
fn bad_options_fail_before_work() {
    let scene = common::scene_path("cornell-box.gltf");
    expect(&render_fails(&scene, &["--width", "100000"]), &["too large"]);
    expect(&render_fails(&scene, &["--width", "0"]), &["no pixels"]);
    expect(&render_fails(&scene, &["--threads", "0"]), &["threads"]);
    expect(
        &render_fails(&scene, &["--eye", "0,2.75,0", "--target", "0,2.75,0"]),
        &["same point"],
    );
    let dir = tempfile::tempdir().unwrap();
    let cam = common::write(dir.path(), "cam.json", "{\"eye\": [0, 0]}");
    expect(
        &render_fails(&scene, &["--camera", cam.to_str().unwrap()]),
        &["cam.json", "not a camera file"],
    );
    let missing_cam = dir.path().join("nocam.json");
    expect(
        &render_fails(&scene, &["--camera", missing_cam.to_str().unwrap()]),
        &["nocam.json"],
    );
}

#[test]
fn unwritable_or_unknown_output_fails_before_rendering() {
    let scene = common::scene_path("cornell-box.gltf");
    for (out, needle) in [
        ("/nonexistent-dir/out.png", "/nonexistent-dir/out.png"),
        ("out.bmp", "unsupported image format"),
    ] {
        let r = common::rayme_command()
            .args(["render"])
            .arg(&scene)
            .args(["-o", out, "-q"])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
        assert!(!Path::new(out).exists());
    }
}

#[test]
fn unusable_textures_are_warnings_with_a_fallback_colour() {
    let dir = tempfile::tempdir().unwrap();
    // A PNG signature and an IHDR chunk claiming a 0×0 image; a truncated JPEG; a text file.
    let mut zero = b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR".to_vec();
    zero.extend([0, 0, 0, 0, 0, 0, 0, 0, 8, 2, 0, 0, 0, 0, 0, 0, 0]);
    std::fs::write(dir.path().join("zero.png"), zero).unwrap();
    std::fs::write(dir.path().join("cut.jpg"), b"\xff\xd8\xff\xe0\x00\x10JFIF").unwrap();
    std::fs::write(dir.path().join("text.png"), b"not an image").unwrap();
    common::write(
        dir.path(),
        "t.mtl",
        "newmtl a\nmap_Kd zero.png\nnewmtl b\nmap_Kd cut.jpg\nnewmtl c\nmap_Kd text.png\n",
    );
    let obj = common::write(
        dir.path(),
        "t.obj",
        "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl a\nf 1/1 2/1 3/1\nusemtl b\nf 1/1 2/1 3/1\nusemtl c\nf 1/1 2/1 3/1\n",
    );
    let scene = rayme::load_scene(&obj).unwrap();
    assert!(scene.materials.iter().all(|m| m.diffuse_texture.is_none()));
    for name in ["zero.png", "cut.jpg", "text.png"] {
        assert!(
            scene.warnings.iter().any(|w| w.contains(name)),
            "no warning for {name}: {:?}",
            scene.warnings
        );
    }
    // The CLI renders it, says why on stderr, and exits 0.
    let out = dir.path().join("out.png");
    let r = common::rayme_command()
        .arg("render")
        .arg(&obj)
        .arg("-o")
        .arg(&out)
        .args(["--width", "8", "--height", "8", "-q"])
        .output()
        .unwrap();
    assert!(r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("warning"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(out.is_file());
}

#[test]
fn library_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = common::write(dir.path(), "x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    let err = rayme::load_scene(&p).unwrap_err();
    assert!(matches!(err, rayme::Error::Parse { .. }), "{err:?}");
    assert!(err.to_string().contains("x.obj"), "{err}");
}

#[test]
fn a_settings_files_camera_refuses_unknown_keys() {
    let dir = tempfile::tempdir().unwrap();
    let obj = common::write(dir.path(), "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let camera = |extra: &str| {
        common::write(
            dir.path(),
            "t.rayme.json",
            format!(r#"{{"camera": {{"eye": [0, 0, 3], "target": [0, 0, 0]{extra}}}}}"#),
        );
        rayme::load_scene_lit(&obj, None, Default::default())
    };
    let scene = camera(r#", "vfov_deg": 30"#).unwrap().scene;
    assert_eq!(scene.cameras.first().map(|c| c.vfov_deg), Some(30.0));
    let err = camera(r#", "fov": 30"#).err().unwrap().to_string();
    assert!(
        err.contains("t.rayme.json") && err.contains("unknown camera key \"fov\"") && err.contains("vfov_deg"),
        "{err}"
    );
}
