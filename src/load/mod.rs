//! Loaders: files in, [`Scene`] out. The format is chosen by extension.

mod gltf;
mod obj;

pub use self::gltf::load_gltf;
pub use self::obj::load_obj;

use crate::error::{Error, Result};
use crate::scene::Scene;
use glam::{DVec3, Vec3};
use std::path::Path;

/// Loads a scene file (`.obj`, `.gltf`, `.glb`).
pub fn load_scene(path: &Path) -> Result<Scene> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let scene = match ext.as_str() {
        "obj" => load_obj(path)?,
        "gltf" | "glb" => load_gltf(path)?,
        "" => {
            return Err(Error::parse(
                path,
                "no file extension; expected .obj, .gltf or .glb",
            ))
        }
        other => {
            return Err(Error::parse(
                path,
                format!("unknown scene format .{other}; expected .obj, .gltf or .glb"),
            ))
        }
    };
    Ok(scene)
}

/// Fails with a message naming `what` when any value is NaN or infinite.
fn check_finite(path: &Path, what: &str, values: impl IntoIterator<Item = f32>) -> Result<()> {
    if values.into_iter().any(|v| !v.is_finite()) {
        return Err(Error::parse(path, format!("a {what} is NaN or infinite")));
    }
    Ok(())
}

/// True when the triangle has zero area: a repeated index, or corners that are collinear in
/// exact (double-precision) arithmetic.
fn is_degenerate(positions: &[Vec3], [a, b, c]: [u32; 3]) -> bool {
    if a == b || b == c || a == c {
        return true;
    }
    let p = |i: u32| positions[i as usize].as_dvec3();
    let (pa, pb, pc): (DVec3, DVec3, DVec3) = (p(a), p(b), p(c));
    (pb - pa).cross(pc - pa).length_squared() == 0.0
}
