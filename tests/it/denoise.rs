//! Denoising: the guides a denoiser reads (albedo and normal of what each pixel sees first)
//! against the scene that made them, and Open Image Denoise bringing a noisy soft-light render
//! closer to its converged image (with the `denoise` feature; without it, `--denoise` is
//! refused with a message that says how to get it).
use crate::common::{self, build};

use glam::Vec3;
use rayme::camera::CameraSpec;
use rayme::scene::Material;
use rayme::{Accel, Backend, Renderer};

/// A grey-green floor seen from above at an angle, with the sky above the horizon.
fn floor_scene() -> rayme::Scene {
    let floor = Material {
        diffuse: Vec3::new(0.3, 0.6, 0.2),
        ambient: Vec3::ZERO,
        ..Material::default()
    };
    let mut scene = build::scene(vec![build::floor(0.0, 5.0, 0)], vec![floor], vec![]);
    scene.sky = Vec3::new(0.4, 0.5, 0.7);
    scene
}

fn camera() -> CameraSpec {
    CameraSpec {
        eye: Vec3::new(0.0, 1.0, 4.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::Y,
        vfov_deg: 60.0,
        ..CameraSpec::framing(&rayme::math::Bounds3::EMPTY)
    }
}

#[test]
fn guides_hold_the_first_surfaces_albedo_and_normal() {
    let scene = floor_scene();
    for backend in Backend::available() {
        let accel = Accel::build(&scene, backend).unwrap();
        let (w, h) = (40, 30);
        let guides = Renderer::new(&scene, &accel)
            .resolution(w, h)
            .camera(camera())
            .guides()
            .unwrap();
        assert_eq!(
            (guides.width, guides.height, guides.albedo.len()),
            (w, h, (w * h) as usize)
        );
        // The bottom row sees the floor: its albedo and its up-facing normal.
        let floor = (h - 1) * w + w / 2;
        assert!(
            (guides.albedo[floor as usize] - Vec3::new(0.3, 0.6, 0.2))
                .abs()
                .max_element()
                < 1e-6
        );
        assert!(
            (guides.normal[floor as usize] - Vec3::Y).length() < 1e-5,
            "{}",
            guides.normal[floor as usize]
        );
        // The top row sees the sky: no normal, the sky's colour as albedo.
        let sky = w / 2;
        assert_eq!(guides.normal[sky as usize], Vec3::ZERO);
        assert!((guides.albedo[sky as usize] - scene.sky).abs().max_element() < 1e-6);
        // Every value is in the range the denoiser expects.
        assert!(guides
            .albedo
            .iter()
            .all(|a| a.cmpge(Vec3::ZERO).all() && a.cmple(Vec3::ONE).all()));
        assert!(guides.normal.iter().all(|n| n.length() <= 1.0 + 1e-5));
    }
}

#[test]
fn denoise_is_refused_clearly_or_reduces_the_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let scene = common::scene_path("interior.gltf");
    let settings = common::scene_path("interior.rayme.json");
    let out = |name: &str| dir.join(name);
    let render = |spp: &str, name: &str, denoise: bool| {
        let mut args: Vec<std::ffi::OsString> = vec![
            "render".into(),
            scene.clone().into(),
            "--settings".into(),
            settings.clone().into(),
            "--spp".into(),
            spp.into(),
            "--width".into(),
            "160".into(),
            "--height".into(),
            "120".into(),
            "-q".into(),
            "-o".into(),
            out(name).into(),
        ];
        if denoise {
            args.push("--denoise".into());
        }
        common::rayme_command().args(&args).output().unwrap()
    };
    if !rayme::denoise::AVAILABLE {
        let o = render("2", "refused.png", true);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(stderr.contains("scripts/install-oidn"), "{stderr}");
        assert!(!out("refused.png").exists(), "no half-written output");
        common::skip(
            "denoise_is_refused_clearly_or_reduces_the_error (the denoising half)",
            "this build has no Open Image Denoise (scripts/install-oidn, then --features denoise)",
            "RAYME_REQUIRE_DENOISE",
        );
        return;
    }
    for (spp, name, denoise) in [
        ("64", "reference.png", false),
        ("2", "noisy.png", false),
        ("2", "denoised.png", true),
    ] {
        let o = render(spp, name, denoise);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let rmse = |name: &str| {
        let text = common::rayme_ok(&[&"compare", &out("reference.png"), &out(name), &"--json"]);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["rmse"].as_f64().unwrap()
    };
    let (noisy, denoised) = (rmse("noisy.png"), rmse("denoised.png"));
    assert!(denoised < 0.7 * noisy, "denoised rmse {denoised} against noisy {noisy}");
}
