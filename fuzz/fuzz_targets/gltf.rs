//! glTF / GLB loader: the input is loaded both as a `.glb` and as a `.gltf` (JSON) file, next
//! to an empty `buffer.bin`. Loading must return Ok or Err, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "quiet.rs"]
mod quiet;
use quiet::quiet_caught_parser_panics;

fuzz_target!(|data: &[u8]| {
    quiet_caught_parser_panics();
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("buffer.bin"), [0u8; 64]).expect("write bin");
    for name in ["f.glb", "f.gltf"] {
        let path = dir.path().join(name);
        std::fs::write(&path, data).expect("write scene");
        if let Ok(scene) = rayme::load_scene(&path) {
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
