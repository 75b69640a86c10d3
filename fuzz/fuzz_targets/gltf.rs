//! glTF / GLB loader: the input is loaded both as a `.glb` and as a `.gltf` (JSON) file, next
//! to a zeroed `buffer.bin` and the file-boundary cases of `quiet::boundary_dir` (FIFOs, a
//! directory, a link to a device, a file outside the asset root). Loading must return Ok or
//! Err, never panic or hang.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "quiet.rs"]
mod quiet;
use quiet::{boundary_dir, load_both_ways, quiet_caught_parser_panics};

fuzz_target!(|data: &[u8]| {
    quiet_caught_parser_panics();
    let dir = boundary_dir();
    for name in ["f.glb", "f.gltf"] {
        let path = dir.join(name);
        std::fs::write(&path, data).expect("write scene");
        if let Ok(scene) = load_both_ways(&path) {
            for inst in &scene.instances {
                assert!((inst.mesh as usize) < scene.meshes.len());
            }
            for mesh in &scene.meshes {
                for p in &mesh.primitives {
                    assert!(p.triangles.iter().flatten().all(|&i| (i as usize) < p.positions.len()));
                }
            }
        }
    }
});
