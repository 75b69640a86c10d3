//! Environment maps against closed forms: a map bright (radiance L) over the half of the sphere
//! where x > 0 and black elsewhere lights a Lambert surface facing +X with irradiance πL (it
//! sends back albedo × L) and one facing −X not at all; turned by 180°, the other way round.
use crate::common::{self, build};

use glam::Vec3;
use rayme::render::{AntiAliasing, WhittedSettings};
use rayme::scene::{EnvironmentMap, Material, Scene};
use rayme::{Accel, Backend, CameraSpec, Film, Renderer};

const SAMPLES: u32 = 1024;
const L: f32 = 2.0;

/// 16 × 8 texels: L where the direction has x > 0 (u in (0.5, 1)), black elsewhere.
fn half_map(rotation_deg: f32) -> EnvironmentMap {
    let (w, h) = (16u32, 8u32);
    let texels = (0..h)
        .flat_map(|_| (0..w).map(move |x| if x >= w / 2 { Vec3::splat(L) } else { Vec3::ZERO }))
        .collect();
    let mut map = EnvironmentMap::new(w, h, texels).unwrap();
    map.rotation_deg = rotation_deg;
    map
}

/// A double-sided square in the plane x = 0 (diffuse 0.8, no ambient), lit by `map` alone.
fn scene(map: EnvironmentMap) -> Scene {
    let wall = build::quad(
        [
            Vec3::new(0.0, -1.0, 1.0),
            Vec3::new(0.0, -1.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ],
        0,
    );
    let material = Material {
        ambient: Vec3::ZERO,
        ..Material::default()
    };
    let mut s = build::scene(vec![wall], vec![material], vec![]);
    s.environment = Some(map);
    s
}

/// 3 × 3 pixels of the square's middle seen from `side` (±1) along x, or past it when `away`.
fn look(scene: &Scene, side: f32, away: bool, backend: Backend) -> Film {
    let accel = Accel::build(scene, backend).unwrap();
    let eye = Vec3::new(5.0 * side, 0.0, 0.0);
    let target = if away { eye * 2.0 } else { Vec3::ZERO };
    let renderer = Renderer::new(scene, &accel)
        .resolution(3, 3)
        .camera(CameraSpec {
            eye,
            target,
            up: Vec3::Y,
            vfov_deg: 2.0,
            aperture_radius: 0.0,
            focus_distance: None,
        })
        .with_settings(WhittedSettings {
            background: Vec3::new(0.1, 0.2, 0.3),
            light_samples: SAMPLES,
            ..WhittedSettings::default()
        })
        .anti_aliasing(AntiAliasing::None);
    let film = renderer.render().unwrap();
    // trace-pixel's single-ray path agrees with the render's batches.
    let tree = renderer.trace_pixel(1, 1, [0.5, 0.5]).unwrap();
    assert!((Vec3::from_array(tree.radiance) - film.get(1, 1)).abs().max_element() < 1e-6);
    film
}

fn pixels(film: &Film) -> Vec<Vec3> {
    (0..3)
        .flat_map(|y| (0..3).map(move |x| (x, y)))
        .map(|(x, y)| film.get(x, y))
        .collect()
}

#[test]
fn a_half_bright_map_lights_the_side_that_faces_it() {
    // Per sample 2·L·cos θ (uniform over the bright half): mean L, standard deviation L/√3.
    let tolerance = 3.0 * L / (3.0 * SAMPLES as f32).sqrt();
    for backend in Backend::available() {
        for (rotation, lit_side) in [(0.0, 1.0), (180.0, -1.0)] {
            let s = scene(half_map(rotation));
            for p in pixels(&look(&s, lit_side, false, backend)) {
                assert!(
                    (p / 0.8 - Vec3::splat(L)).abs().max_element() <= tolerance,
                    "{backend} {rotation}: {p}"
                );
            }
            for p in pixels(&look(&s, -lit_side, false, backend)) {
                assert_eq!(p, Vec3::ZERO, "{backend} {rotation}: the dark side");
            }
            // Rays that miss see the map: L looking towards the bright half, black the other way.
            for p in pixels(&look(&s, lit_side, true, backend)) {
                assert_eq!(p, Vec3::splat(L), "{backend} {rotation}: looking into the bright half");
            }
            for p in pixels(&look(&s, -lit_side, true, backend)) {
                assert_eq!(p, Vec3::ZERO, "{backend} {rotation}: looking into the dark half");
            }
        }
    }
}

#[test]
fn the_cli_reads_exr_and_turns_it() {
    let dir = tempfile::tempdir().unwrap();
    let map = half_map(0.0);
    let mut film = Film::new(map.width, map.height);
    for y in 0..map.height {
        for x in 0..map.width {
            film.set(x, y, map.texels[(y * map.width + x) as usize]);
        }
    }
    let exr = dir.path().join("half.exr");
    rayme::save_film(&film, &exr).unwrap();
    let loaded = rayme::load::environment::load_environment(&exr, 30.0).unwrap();
    assert_eq!((loaded.texels.clone(), loaded.rotation_deg), (map.texels.clone(), 30.0));
    // Looking along +X into the bright half, then turned half a turn into the dark one; with
    // --background, the background.
    let obj = common::write(dir.path(), "t.obj", "v 0 0 -9\nv 1 0 -9\nv 0 1 -9\nf 1 2 3\n");
    let render = |extra: &[&dyn AsRef<std::ffi::OsStr>]| {
        let out = dir.path().join("out.exr");
        let base: [&dyn AsRef<std::ffi::OsStr>; 14] = [
            &"render",
            &obj,
            &"-o",
            &out,
            &"-q",
            &"--width",
            &"4",
            &"--height",
            &"4",
            &"--eye",
            &"0,0,0",
            &"--target",
            &"1,0,0",
            &"--environment",
        ];
        common::rayme_ok(&[base.as_slice(), &[&exr], extra].concat());
        rayme::image_io::load_film(&out).unwrap().get(2, 2)
    };
    assert_eq!(render(&[]), Vec3::splat(L));
    assert_eq!(render(&[&"--environment-rotate", &"180"]), Vec3::ZERO);
    assert_eq!(render(&[&"--background", &"0.5,0.5,0.5"]), Vec3::splat(0.5));
    // A file that is not an image is one error naming it.
    let bad = common::write(dir.path(), "bad.exr", "not an image");
    let out = common::rayme(&[
        &"render",
        &obj,
        &"-o",
        &dir.path().join("x.png"),
        &"--environment",
        &bad,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("bad.exr") && stderr.lines().count() == 1,
        "{stderr}"
    );
}
