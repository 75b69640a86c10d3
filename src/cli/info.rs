//! `rayme info`.

use super::print_stdout;
use rayme::accel::{embree_origin, Backend};
use rayme::error::Result;
use rayme::load_scene;
use std::path::Path;

pub fn info(path: &Path) -> Result<()> {
    let scene = load_scene(path)?;
    let mut out = String::new();
    let b = scene.bounds();
    let s = &scene.stats;
    outln!(out, "scene      {}", path.display());
    outln!(
        out,
        "meshes     {} ({} primitives)",
        scene.meshes.len(),
        scene.meshes.iter().map(|m| m.primitives.len()).sum::<usize>()
    );
    outln!(out, "instances  {}", scene.instances.len());
    outln!(
        out,
        "triangles  {} unique, {} instanced",
        scene.unique_triangle_count(),
        scene.instanced_triangle_count()
    );
    outln!(
        out,
        "faces      {} read, {} polygons triangulated, {} with <3 vertices skipped, {} zero-area skipped",
        s.faces_read,
        s.polygons_triangulated,
        s.skipped_short_faces,
        s.skipped_degenerate
    );
    outln!(out, "materials  {}", scene.materials.len());
    outln!(out, "lights     {}", scene.lights.len());
    outln!(out, "cameras    {}", scene.cameras.len());
    outln!(
        out,
        "bounds     ({:.4}, {:.4}, {:.4}) – ({:.4}, {:.4}, {:.4})",
        b.min.x,
        b.min.y,
        b.min.z,
        b.max.x,
        b.max.y,
        b.max.z
    );
    let backends: Vec<String> = Backend::available().iter().map(|b| b.to_string()).collect();
    outln!(
        out,
        "backends   {} (default {})",
        backends.join(", "),
        Backend::default_available()
    );
    if let Some(origin) = embree_origin() {
        outln!(out, "embree     {origin}");
    }
    print_stdout(&out);
    Ok(())
}
