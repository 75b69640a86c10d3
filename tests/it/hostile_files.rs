//! Hostile files at the file boundary: devices, FIFOs, directories, endless or oversized input,
//! truncated buffers and paths that escape the asset root end with a one-line error naming the
//! file, exit status 1 and no output, on every command that reads files.
use crate::common;

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A command that has not ended by then is taken to hang (a hostile file should end at once;
/// this only keeps a regression from stalling the suite).
const HANG: Duration = Duration::from_secs(30);

/// Runs rayme with `args` (and `envs`), requires the failure contract, returns stderr.
fn fails(args: &[OsString], envs: &[(&str, &Path)]) -> String {
    let mut cmd = common::rayme_command();
    cmd.args(args)
        .env_remove("RAYME_ASSET_ROOT")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    for (k, v) in envs {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > HANG {
            child.kill().unwrap();
            panic!("rayme {args:?} hung on a hostile file");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "rayme {args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| !l.starts_with("rayme: warning")).collect();
    assert_eq!(errors.len(), 1, "one line for rayme {args:?}: {stderr}");
    assert!(errors[0].starts_with("rayme: error: "), "{stderr}");
    errors[0].to_string()
}

fn os(items: &[&dyn AsRef<std::ffi::OsStr>]) -> Vec<OsString> {
    items.iter().map(|i| i.as_ref().to_os_string()).collect()
}

/// Every command that reads a scene, with a tiny image, writing (if at all) into `out`.
fn scene_commands(scene: &Path, out: &Path) -> Vec<Vec<OsString>> {
    let png = out.join("out.png");
    let size: [&dyn AsRef<std::ffi::OsStr>; 4] = [&"--width", &"16", &"--height", &"12"];
    let with_size = |mut v: Vec<OsString>| {
        v.extend(os(&size));
        v
    };
    vec![
        with_size(os(&[&"render", &scene, &"-o", &png, &"-q"])),
        os(&[&"info", &scene]),
        with_size(os(&[&"view", &scene, &"--headless", &"--max-frames", &"1"])),
        with_size(os(&[&"trace-pixel", &scene, &"1", &"1"])),
        with_size(os(&[&"bench", &scene, &"--reps", &"1", &"--inner", &"1"])),
        with_size(os(&[&"bench-frame", &scene, &"--reps", &"1"])),
    ]
}

/// Requires every scene command to fail on `scene` with a message holding each of `needles`,
/// and no output file to appear.
fn every_command_refuses(scene: &Path, needles: &[&str], extra: &[&str], envs: &[(&str, &Path)]) {
    let out = tempfile::tempdir().unwrap();
    for mut args in scene_commands(scene, out.path()) {
        args.extend(extra.iter().map(OsString::from));
        let line = fails(&args, envs);
        for n in needles {
            assert!(line.contains(n), "expected {n:?} from {args:?}: {line}");
        }
    }
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0, "no output left");
}

/// The committed cornell box with its buffer moved to a file `dir/cornell.bin`, as JSON.
fn cornell_with_file_buffer(dir: &Path) -> serde_json::Value {
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(common::scene_path("cornell-box.gltf")).unwrap()).unwrap();
    let uri = doc["buffers"][0]["uri"].as_str().unwrap().to_string();
    let data = uri.split_once(";base64,").unwrap().1;
    let bytes = base64_decode(data);
    std::fs::write(dir.join("cornell.bin"), &bytes).unwrap();
    doc["buffers"][0]["uri"] = "cornell.bin".into();
    doc
}

/// A small base64 decoder, so the test does not share the loader's.
fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64"),
    };
    let digits: Vec<u8> = text.bytes().filter(|&c| c != b'=').map(value).collect();
    let mut out = Vec::new();
    for chunk in digits.chunks(4) {
        let mut n = 0u32;
        for (i, &d) in chunk.iter().enumerate() {
            n |= u32::from(d) << (18 - 6 * i);
        }
        out.extend(&n.to_be_bytes()[1..chunk.len()]);
    }
    out
}

fn with_buffer(dir: &Path, name: &str, uri: &str, byte_length: Option<u64>) -> PathBuf {
    let mut doc = cornell_with_file_buffer(dir);
    doc["buffers"][0]["uri"] = uri.into();
    if let Some(n) = byte_length {
        doc["buffers"][0]["byteLength"] = n.into();
    }
    common::write_gltf(dir, name, &doc)
}

#[test]
fn the_file_buffer_twin_loads() {
    // The control for the cases below: the same scene with a well-formed file buffer renders.
    let dir = tempfile::tempdir().unwrap();
    let scene = common::write_gltf(dir.path(), "ok", &cornell_with_file_buffer(dir.path()));
    let a = rayme::load_scene(&scene).unwrap();
    let b = rayme::load_scene(&common::scene_path("cornell-box.gltf")).unwrap();
    assert_eq!(a.unique_triangle_count(), b.unique_triangle_count());
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
}

#[test]
fn buffers_that_are_devices_endless_or_oversized() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for device in ["/dev/zero", "/dev/urandom"] {
        let scene = with_buffer(d, "device", device, None);
        every_command_refuses(&scene, &[device, "is a character device, not a regular file"], &[], &[]);
    }
    let scene = with_buffer(d, "huge", "cornell.bin", Some(1_000_000_000_000));
    every_command_refuses(
        &scene,
        &["cornell.bin", "byteLength", "more than the 4.0 GiB accepted"],
        &[],
        &[],
    );
    let scene = with_buffer(d, "zero-huge", "/dev/zero", Some(1_000_000_000_000));
    every_command_refuses(&scene, &["/dev/zero"], &[], &[]);
}

#[test]
fn truncated_and_long_buffers() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    cornell_with_file_buffer(d);
    let full = std::fs::read(d.join("cornell.bin")).unwrap();
    std::fs::write(d.join("short.bin"), &full[..full.len() - 1]).unwrap();
    let scene = with_buffer(d, "short", "short.bin", None);
    every_command_refuses(&scene, &["short.bin", "shorter than the buffer's byteLength"], &[], &[]);
    // Longer than declared: a warning, the declared bytes are used; --strict makes it an error.
    let mut long = full.clone();
    long.extend([0u8; 100]);
    std::fs::write(d.join("long.bin"), &long).unwrap();
    let scene = with_buffer(d, "long", "long.bin", None);
    let loaded = rayme::load_scene(&scene).unwrap();
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
    assert!(loaded.warnings[0].contains("100 bytes past buffer 0's byteLength"));
    every_command_refuses(&scene, &["long.bin", "--strict"], &["--strict"], &[]);
}

#[test]
fn images_and_material_libraries_that_are_devices() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut doc = cornell_with_file_buffer(d);
    doc["images"] = serde_json::json!([{"uri": "/dev/zero"}]);
    doc["textures"] = serde_json::json!([{"source": 0}]);
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = serde_json::json!({"index": 0});
    let scene = common::write_gltf(d, "image", &doc);
    every_command_refuses(&scene, &["/dev/zero", "an image file must be one"], &[], &[]);
    let obj = common::write(d, "m.obj", "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    every_command_refuses(&obj, &["/dev/zero", "a material library must be one"], &[], &[]);
}

#[test]
fn scenes_that_are_fifos_or_directories() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fifo = d.join("pipe.gltf");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    every_command_refuses(&fifo, &["pipe.gltf", "is a FIFO (named pipe)"], &[], &[]);
    let folder = d.join("folder.obj");
    std::fs::create_dir(&folder).unwrap();
    every_command_refuses(&folder, &["folder.obj", "is a directory"], &[], &[]);
    // A FIFO as a buffer, and as the settings file found next to a scene.
    assert!(Command::new("mkfifo")
        .arg(d.join("pipe.bin"))
        .status()
        .unwrap()
        .success());
    let scene = with_buffer(d, "fifo-buffer", "pipe.bin", None);
    every_command_refuses(&scene, &["pipe.bin", "is a FIFO"], &[], &[]);
    let scene = common::write_gltf(d, "sibling", &cornell_with_file_buffer(d));
    assert!(Command::new("mkfifo")
        .arg(d.join("sibling.rayme.json"))
        .status()
        .unwrap()
        .success());
    let out = tempfile::tempdir().unwrap();
    let line = fails(&os(&[&"render", &scene, &"-o", &out.path().join("o.png"), &"-q"]), &[]);
    assert!(line.contains("sibling.rayme.json: is a FIFO"), "{line}");
}

#[test]
fn camera_settings_view_and_part_files_that_are_devices() {
    let cornell = common::scene_path("cornell-box.gltf");
    let out = tempfile::tempdir().unwrap();
    let png = out.path().join("o.png");
    let size: Vec<OsString> = os(&[&"--width", &"16", &"--height", &"12"]);
    let cases: Vec<(Vec<OsString>, &str)> = vec![
        (
            os(&[&"render", &cornell, &"-o", &png, &"-q", &"--camera", &"/dev/zero"]),
            "a camera file",
        ),
        (
            os(&[&"render", &cornell, &"-o", &png, &"-q", &"--settings", &"/dev/urandom"]),
            "a settings file",
        ),
        (
            os(&[
                &"view",
                &cornell,
                &"--headless",
                &"--max-frames",
                &"1",
                &"--camera",
                &"/dev/zero",
            ]),
            "a camera file",
        ),
        (
            os(&[&"view", &cornell, &"--headless", &"--script", &"/dev/zero"]),
            "a script file",
        ),
        (
            os(&[&"trace-pixel", &cornell, &"1", &"1", &"--settings", &"/dev/zero"]),
            "a settings file",
        ),
        (
            os(&[&"bench", &cornell, &"--view", &"/dev/zero"]),
            "/dev/zero: is a character device",
        ),
        (
            os(&[&"bench-frame", &cornell, &"--view", &"/dev/urandom"]),
            "/dev/urandom: is a character device",
        ),
        (os(&[&"merge", &"/dev/zero", &"-o", &png]), "a partial render"),
        (os(&[&"merge", &out.path(), &"-o", &png]), "is a directory"),
        (os(&[&"compare", &"/dev/zero", &"/dev/zero"]), "an image file"),
    ];
    for (mut args, needle) in cases {
        if matches!(args[0].to_str(), Some("render" | "view" | "trace-pixel")) {
            args.extend(size.iter().cloned());
        }
        let line = fails(&args, &[]);
        assert!(line.contains(needle), "expected {needle:?} from {args:?}: {line}");
    }
    assert!(!png.exists());
}

#[test]
fn asset_root_refuses_escapes_from_flag_environment_and_settings() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("job");
    std::fs::create_dir(&root).unwrap();
    std::fs::write(dir.path().join("secret.bin"), vec![0u8; 4096]).unwrap();
    let doc = cornell_with_file_buffer(&root);
    let mut escape = doc.clone();
    escape["buffers"][0]["uri"] = "../secret.bin".into();
    let dots = common::write_gltf(&root, "dots", &escape);
    #[cfg(unix)]
    std::os::unix::fs::symlink(dir.path().join("secret.bin"), root.join("link.bin")).unwrap();
    let mut linked = doc.clone();
    linked["buffers"][0]["uri"] = "link.bin".into();
    let link = common::write_gltf(&root, "link", &linked);
    let mut passwd = doc.clone();
    passwd["buffers"][0]["uri"] = "../../../../../../../../etc/passwd".into();
    let etc = common::write_gltf(&root, "passwd", &passwd);
    let inside = common::write_gltf(&root, "inside", &doc);
    let root_arg = root.to_str().unwrap();
    for scene in [&dots, &link, &etc] {
        every_command_refuses(
            scene,
            &["outside the asset root", root_arg],
            &["--asset-root", root_arg],
            &[],
        );
        every_command_refuses(scene, &["outside the asset root"], &[], &[("RAYME_ASSET_ROOT", &root)]);
    }
    // Unrestricted by default: the escape loads (the secret is only the wrong geometry).
    assert!(rayme::load_scene(&dots).is_ok());
    // The root allows what lies inside it.
    let out = tempfile::tempdir().unwrap();
    let png = out.path().join("o.png");
    let ok = common::rayme_command()
        .args(tiny_render(&inside, &png))
        .args(["--asset-root", root_arg])
        .output()
        .unwrap();
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    // A settings file's root narrows: the flag's wider root does not let the escape through.
    let settings = common::write(&root, "narrow.json", r#"{"asset_root": "."}"#);
    let wide = dir.path().to_str().unwrap();
    let mut args = tiny_render(&dots, &png);
    args.extend(os(&[&"--settings", &settings, &"--asset-root", &wide]));
    let line = fails(&args, &[]);
    assert!(line.contains("outside the asset root"), "{line}");
    let line = fails(
        &os(&[&"info", &inside, &"--asset-root", &dir.path().join("nowhere")]),
        &[],
    );
    assert!(line.contains("nowhere"), "{line}");
}

/// `render SCENE -o PNG -q` at 8 × 8 pixels.
fn tiny_render(scene: &Path, png: &Path) -> Vec<OsString> {
    os(&[
        &"render",
        &scene,
        &"-o",
        &png,
        &"-q",
        &"--width",
        &"8",
        &"--height",
        &"8",
    ])
}

/// A PNG of `width` × `height` that is only a header and an empty data chunk.
fn png_header(width: u32, height: u32) -> Vec<u8> {
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut header = Vec::new();
    header.extend(width.to_be_bytes());
    header.extend(height.to_be_bytes());
    header.extend([8, 6, 0, 0, 0]);
    for (kind, data) in [(&b"IHDR"[..], header), (&b"IDAT"[..], Vec::new())] {
        let mut chunk = kind.to_vec();
        chunk.extend(&data);
        png.extend((data.len() as u32).to_be_bytes());
        png.extend(&chunk);
        png.extend(crc32(&chunk).to_be_bytes());
    }
    png
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn max_memory_refuses_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A texture whose header declares 16000 x 16000 texels: refused before decoding.
    std::fs::write(d.join("big.png"), png_header(16_000, 16_000)).unwrap();
    let mut doc = cornell_with_file_buffer(d);
    doc["images"] = serde_json::json!([{"uri": "big.png"}]);
    doc["textures"] = serde_json::json!([{"source": 0}]);
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = serde_json::json!({"index": 0});
    let scene = common::write_gltf(d, "big-texture", &doc);
    every_command_refuses(
        &scene,
        &["texture big.png, 16000x16000", "memory limit of 1.0 GiB"],
        &["--max-memory", "1G"],
        &[],
    );
    // Buffers are claimed by their declared length before they are read.
    std::fs::write(d.join("large.bin"), vec![0u8; 3 << 20]).unwrap();
    let scene = with_buffer(d, "large-buffer", "large.bin", Some(3 << 20));
    every_command_refuses(
        &scene,
        &["byteLengths", "memory limit of 2.0 MiB"],
        &["--max-memory", "2M"],
        &[],
    );
    // The whole estimate: the film alone passes a small limit at a large size.
    let cornell = common::scene_path("cornell-box.gltf");
    let out = tempfile::tempdir().unwrap();
    let line = fails(
        &os(&[
            &"render",
            &cornell,
            &"-o",
            &out.path().join("o.png"),
            &"-q",
            &"--width",
            &"4000",
            &"--height",
            &"4000",
            &"--max-memory",
            &"100M",
        ]),
        &[],
    );
    assert!(
        line.contains("film 488.3 MiB") && line.contains("--max-memory"),
        "{line}"
    );
}
