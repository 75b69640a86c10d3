//! `rayme info`.

use super::args::FileArgs;
use super::print_stdout;
use clap::Args;
use rayme::accel::{embree_origin, Accel, Backend, BuildOptions};
use rayme::error::Result;
use rayme::files::format_bytes;
use rayme::footprint::{Footprint, MeshMemory};
use std::path::PathBuf;

#[derive(Args)]
pub struct InfoArgs {
    /// Scene file.
    pub scene: PathBuf,
    #[command(flatten)]
    pub files: FileArgs,
    /// Also build the default backend's acceleration structure and report its time and the
    /// memory it holds (Embree's own count).
    #[arg(long)]
    pub build: bool,
    /// With --build: Embree's compact BVH (see `rayme render --compact-bvh`).
    #[arg(long, requires = "build")]
    pub compact_bvh: bool,
}

pub fn info(args: InfoArgs) -> Result<()> {
    let path = &args.scene;
    let scene = args.files.load_scene(path)?;
    let backend = Backend::default_available();
    let options = BuildOptions {
        compact: args.compact_bvh,
        ..BuildOptions::default()
    };
    args.files.check_footprint(&scene, backend, &options, 0, 0)?;
    let footprint = Footprint::of(&scene, backend, &options, 0, 0);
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
    outln!(
        out,
        "memory     {} estimated before the film: mesh {}, textures {} ({} images), {backend} BVH {}",
        format_bytes(footprint.total()),
        format_bytes(footprint.mesh),
        format_bytes(footprint.textures),
        scene.textures.len(),
        format_bytes(footprint.accel)
    );
    let mesh_memory = MeshMemory::of(&scene);
    outln!(out, "mesh data  {}", mesh_memory.describe());
    if args.build {
        let start = std::time::Instant::now();
        let accel = Accel::build_with(&scene, backend, options)?;
        let build_s = start.elapsed().as_secs_f64();
        match accel.memory() {
            Some(m) => outln!(
                out,
                "built      {backend} in {build_s:.2} s: BVH {} ({:.1} B/triangle), {} at the build's peak",
                format_bytes(m.current),
                mesh_memory.per_triangle(m.current),
                format_bytes(m.peak)
            ),
            None => outln!(
                out,
                "built      {backend} in {build_s:.2} s (its memory is not counted)"
            ),
        }
    }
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
