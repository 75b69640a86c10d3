//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A committed scene.
pub fn scene_path(name: &str) -> PathBuf {
    root().join("scenes").join(name)
}

/// The workplace's shared folder (`../shared`, or `RAYME_SHARED_DIR`).
pub fn shared_dir() -> PathBuf {
    std::env::var_os("RAYME_SHARED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared"))
}

/// A file under shared/, or `None` with a skip message when it is absent.
pub fn shared_file(relative: &str, test: &str) -> Option<PathBuf> {
    let p = shared_dir().join(relative);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("{test}: skipped: {} not present (set RAYME_SHARED_DIR)", p.display());
        None
    }
}

/// The monastery OBJ, if present.
pub fn monastery(test: &str) -> Option<PathBuf> {
    shared_file("scenes/samurai_monastry.obj", test)
}

/// The monastery benchmark view, if present.
pub fn monastery_view(test: &str) -> Option<PathBuf> {
    shared_file("scenes/monastery-view.json", test)
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The `rayme` binary built for these tests.
pub fn rayme_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_rayme"))
}

/// A minimal glTF document (one mesh, one node) over `positions` and optional `indices`,
/// with its buffer written to `dir/<name>.bin`; returned as JSON so tests can break it.
pub fn gltf_doc(dir: &Path, name: &str, positions: &[[f32; 3]], indices: Option<&[u32]>) -> serde_json::Value {
    let mut bin: Vec<u8> = positions.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
    let pos_len = bin.len();
    let mut views = vec![serde_json::json!({"buffer": 0, "byteOffset": 0, "byteLength": pos_len})];
    let lo: Vec<f32> = (0..3)
        .map(|k| positions.iter().map(|p| p[k]).fold(f32::INFINITY, f32::min))
        .collect();
    let hi: Vec<f32> = (0..3)
        .map(|k| positions.iter().map(|p| p[k]).fold(f32::NEG_INFINITY, f32::max))
        .collect();
    let mut accessors = vec![serde_json::json!({
        "bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3",
        "min": lo, "max": hi
    })];
    let mut primitive = serde_json::json!({"attributes": {"POSITION": 0}});
    if let Some(idx) = indices {
        bin.extend(idx.iter().flat_map(|i| i.to_le_bytes()));
        views.push(serde_json::json!({"buffer": 0, "byteOffset": pos_len, "byteLength": idx.len() * 4}));
        accessors
            .push(serde_json::json!({"bufferView": 1, "componentType": 5125, "count": idx.len(), "type": "SCALAR"}));
        primitive["indices"] = serde_json::json!(1);
    }
    std::fs::write(dir.join(format!("{name}.bin")), &bin).unwrap();
    serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [primitive]}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"uri": format!("{name}.bin"), "byteLength": bin.len()}]
    })
}

/// Writes a glTF document to `dir/<name>.gltf`.
pub fn write_gltf(dir: &Path, name: &str, doc: &serde_json::Value) -> PathBuf {
    write(dir, &format!("{name}.gltf"), serde_json::to_string_pretty(doc).unwrap())
}

/// One unit right triangle in the z = 0 plane.
pub const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
