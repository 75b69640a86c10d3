//! OBJ + MTL loader: the input is split at the first NUL byte into an OBJ file and the MTL file
//! `f.mtl` it may reference (`mtllib f.mtl`), beside the file-boundary cases of
//! `quiet::boundary_dir`. Loading must return Ok or Err, never panic or hang.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "quiet.rs"]
mod quiet;
use quiet::{boundary_dir, load_both_ways, quiet_caught_parser_panics};

fuzz_target!(|data: &[u8]| {
    quiet_caught_parser_panics();
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let dir = boundary_dir();
    std::fs::write(dir.join("f.mtl"), mtl).expect("write mtl");
    let path = dir.join("f.obj");
    std::fs::write(&path, obj).expect("write obj");
    if let Ok(scene) = load_both_ways(&path) {
        // Whatever loads must be internally consistent.
        for mesh in &scene.meshes {
            for p in &mesh.primitives {
                assert!(p.triangles.iter().flatten().all(|&i| (i as usize) < p.positions.len()));
                assert!((p.material as usize) < scene.materials.len());
            }
        }
    }
});
