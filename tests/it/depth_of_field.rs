//! The thin-lens camera against its closed form: a point at depth z seen through a lens of
//! radius A focused at depth D spreads over a disc of radius A·|z − D|/z on the focal plane,
//! that is r = A·|z − D|/z · H/(2·D·tan(fov/2)) pixels in an image H pixels high.
use crate::common::{self, build};

use glam::{Vec3, Vec4};
use rayme::render::{AntiAliasing, WhittedSettings};
use rayme::scene::{Material, PbrMaterial};
use rayme::{Accel, Backend, CameraSpec, Renderer};

const SIZE: u32 = 96;
const VFOV_DEG: f32 = 30.0;

/// The image of a tiny self-lit square at depth `z` on the view axis, through a lens of radius
/// `aperture` focused at `focus`: the radius of the uniform disc with the same second moment
/// about its centroid (E[ρ²] = r²/2; moments of a convolution add, so the square's sharp image
/// and the pixel grid's own 1/6 px² are taken off), and the total light.
fn blur_radius(z: f32, aperture: f32, focus: f32, backend: Backend) -> (f32, f32) {
    // A square of half-size 0.04: its sharp image w pixels wide adds w²/6 to the second moment.
    let s = 0.04;
    let square = build::quad(
        [
            Vec3::new(-s, -s, -z),
            Vec3::new(s, -s, -z),
            Vec3::new(s, s, -z),
            Vec3::new(-s, s, -z),
        ],
        0,
    );
    let glow = Material {
        pbr: Some(PbrMaterial {
            base_color: Vec4::ONE,
            unlit: true,
            ..PbrMaterial::default()
        }),
        ..Material::default()
    };
    let scene = build::scene(vec![square], vec![glow], vec![build::sun(-Vec3::Z)]);
    let accel = Accel::build(&scene, backend).unwrap();
    let camera = CameraSpec {
        eye: Vec3::ZERO,
        target: -Vec3::Z,
        up: Vec3::Y,
        vfov_deg: VFOV_DEG,
        aperture_radius: aperture,
        focus_distance: Some(focus),
    };
    let film = Renderer::new(&scene, &accel)
        .resolution(SIZE, SIZE)
        .camera(camera)
        .with_settings(WhittedSettings {
            background: Vec3::ZERO,
            ..WhittedSettings::default()
        })
        .anti_aliasing(AntiAliasing::Reference)
        .render()
        .unwrap();
    let mut total = 0.0f64;
    let (mut cx, mut cy) = (0.0f64, 0.0f64);
    let pixels: Vec<(f64, f64, f64)> = (0..SIZE)
        .flat_map(|y| (0..SIZE).map(move |x| (x, y)))
        .map(|(x, y)| (x as f64 + 0.5, y as f64 + 0.5, film.get(x, y).x as f64))
        .collect();
    for &(x, y, w) in &pixels {
        total += w;
        cx += w * x;
        cy += w * y;
    }
    let (cx, cy) = (cx / total, cy / total);
    let second: f64 = pixels
        .iter()
        .map(|&(x, y, w)| w * ((x - cx).powi(2) + (y - cy).powi(2)))
        .sum::<f64>()
        / total;
    let square_px = 2.0 * s as f64 * SIZE as f64 / (2.0 * z as f64 * (0.5 * VFOV_DEG as f64).to_radians().tan());
    let disc = second - square_px * square_px / 6.0 - 1.0 / 6.0;
    ((2.0 * disc).max(0.0).sqrt() as f32, total as f32)
}

#[test]
fn a_point_off_the_focal_plane_blurs_to_the_thin_lens_circle() {
    let (aperture, focus) = (0.5, 5.0);
    let pixels_per_unit = SIZE as f32 / (2.0 * focus * (0.5 * VFOV_DEG).to_radians().tan());
    // The camera is the same on every backend (their hit agreement is tested elsewhere).
    for backend in [Backend::default_available()] {
        let (sharp, sharp_light) = blur_radius(focus, aperture, focus, backend);
        assert!(sharp < 1.0, "{backend}: in focus, the square spreads by {sharp:.2} px");
        for z in [3.0f32, 4.0, 8.0] {
            let expected = aperture * (z - focus).abs() / z * pixels_per_unit;
            let (measured, light) = blur_radius(z, aperture, focus, backend);
            println!("{backend} depth {z}: blur radius {measured:.3} px, thin lens {expected:.3} px");
            // Three standard deviations of the radius estimated from n rays landing on the disc
            // (relative 0.29/√n: Var(ρ²) = E[ρ²]²/3 for a uniform disc, halved by the square
            // root), n = the light's pixel area × 256 samples, plus the pixel grid's 0.2 px.
            let n = light * 256.0;
            let tolerance = 3.0 * 0.29 / n.sqrt() * expected + 0.2;
            assert!(
                (measured - expected).abs() <= tolerance,
                "{backend} depth {z}: blur radius {measured:.3} px, thin lens {expected:.3} px"
            );
            // Defocus spreads the square's light, it does not lose it: the total is its image's
            // area, as without a lens.
            let area = (2.0 * 0.04 * SIZE as f32 / (2.0 * z * (0.5 * VFOV_DEG).to_radians().tan())).powi(2);
            assert!(
                (light - area).abs() <= 0.02 * area,
                "{backend} depth {z}: light {light} vs {area}"
            );
            let _ = sharp_light;
        }
        // A pinhole (no aperture) keeps everything sharp.
        assert!(blur_radius(3.0, 0.0, focus, backend).0 < 1.0);
    }
}

#[test]
fn camera_files_and_flags_give_the_lens() {
    let dir = tempfile::tempdir().unwrap();
    let path = common::write(
        dir.path(),
        "cam.json",
        r#"{"eye": [0, 0, 5], "target": [0, 0, 0], "aperture_radius": 0.1, "focus_distance": 4}"#,
    );
    let cam = CameraSpec::load(&path).unwrap();
    assert_eq!((cam.aperture_radius, cam.focus_distance), (0.1, Some(4.0)));
    // Saved and read back the same; a pinhole camera file keeps its old form.
    cam.save(&path).unwrap();
    assert_eq!(CameraSpec::load(&path).unwrap(), cam);
    let pinhole = CameraSpec {
        aperture_radius: 0.0,
        focus_distance: None,
        ..cam
    };
    pinhole.save(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(!text.contains("aperture") && !text.contains("focus"), "{text}");
    for bad in [r#""aperture_radius": -1"#, r#""focus_distance": 0"#] {
        common::write(
            dir.path(),
            "bad.json",
            format!(r#"{{"eye": [0, 0, 5], "target": [0, 0, 0], {bad}}}"#),
        );
        assert!(CameraSpec::load(&dir.path().join("bad.json")).is_err(), "{bad}");
    }
    // The flags, on the camera that `--save-camera` writes.
    let saved = dir.path().join("saved.json");
    common::rayme_ok(&[
        &"render",
        &common::scene_path("cornell-box.gltf"),
        &"-o",
        &dir.path().join("dof.png"),
        &"--width",
        &"16",
        &"--height",
        &"12",
        &"-q",
        &"--aperture",
        &"0.05",
        &"--focus-distance",
        &"9",
        &"--save-camera",
        &saved,
    ]);
    let saved = CameraSpec::load(&saved).unwrap();
    assert_eq!((saved.aperture_radius, saved.focus_distance), (0.05, Some(9.0)));
}
