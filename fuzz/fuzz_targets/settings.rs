//! Camera files and scene-settings files: parsing and validation must return Ok or Err, never
//! panic; what validates must build a camera and lights without NaN.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "quiet.rs"]
mod quiet;
use quiet::quiet_caught_parser_panics;

fuzz_target!(|data: &[u8]| {
    quiet_caught_parser_panics();
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("f.json");
    std::fs::write(&path, data).expect("write");
    if let Ok(cam) = rayme::camera::CameraSpec::load(&path) {
        let c = rayme::camera::PerspectiveCamera::new(&cam, 16, 9);
        assert!(c.ray(8.0, 4.5).direction.is_finite());
        // Through the lens too, when the file gives one.
        let mut rays = Vec::new();
        c.rays_at(&[[8.0, 4.5], [0.0, 0.0]], &mut rays);
        assert!(rays.iter().all(|r| r.direction.is_finite() && r.origin.is_finite()));
    }
    if let Ok(settings) = rayme::load::settings::Settings::load(&path) {
        let mut scene = rayme::Scene::default();
        settings.apply(&mut scene);
        for l in &scene.lights {
            assert!(l.diffuse.is_finite() && l.specular.is_finite());
        }
    }
});
