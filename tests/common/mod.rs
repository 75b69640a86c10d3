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
        eprintln!(
            "{test}: skipped: {} not present (set RAYME_SHARED_DIR)",
            p.display()
        );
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
