//! The committed scenes against stored reference images, with a numeric metric and a
//! tolerance rather than byte equality (floating point differs across CPUs and backends).
//! Regenerate after an intended change with `RAYME_UPDATE_REFERENCES=1 cargo test --test images`.
use crate::common;

use rayme::accel::{Accel, Backend};
use rayme::render::AntiAliasing;
use rayme::{Film, Renderer};
use std::path::PathBuf;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 120;
/// Smallest accepted PSNR (dB, on 8-bit sRGB) against the reference.
const MIN_PSNR_DB: f64 = 38.0;
/// Largest accepted fraction of pixels off by more than 8/255 in some channel.
const MAX_OUTLIER_FRACTION: f64 = 0.01;

fn reference_path(name: &str) -> PathBuf {
    common::root().join("tests/reference").join(format!("{name}.png"))
}

fn render(name: &str, backend: Backend) -> Film {
    let path = common::scene_path(name);
    let scene = rayme::load_scene_lit(&path, None, Default::default()).unwrap().scene;
    let accel = Accel::build(&scene, backend).unwrap();
    Renderer::new(&scene, &accel)
        .resolution(WIDTH, HEIGHT)
        .anti_aliasing(AntiAliasing::X4)
        .render()
        .unwrap()
}

/// (PSNR in dB, fraction of outlier pixels) of `a` against `b`, on 8-bit sRGB values.
fn compare(a: &[u8], b: &[u8]) -> (f64, f64) {
    let mse = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    };
    let outliers = a
        .chunks(3)
        .zip(b.chunks(3))
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(&x, &y)| x.abs_diff(y) > 8))
        .count();
    (psnr, outliers as f64 / (a.len() / 3) as f64)
}

#[test]
fn committed_scenes_match_their_references() {
    let update = std::env::var_os("RAYME_UPDATE_REFERENCES").is_some();
    for name in ["cornell-box", "mirror-table", "still-life", "interior"] {
        let file = match name {
            "still-life" => "still-life.obj".to_string(),
            n => format!("{n}.gltf"),
        };
        let reference = reference_path(name);
        if update {
            rayme::save_film(&render(&file, Backend::default_available()), &reference).unwrap();
            eprintln!("updated {}", reference.display());
            continue;
        }
        let expected = image::open(&reference)
            .unwrap_or_else(|e| panic!("{}: {e}", reference.display()))
            .to_rgb8();
        for backend in Backend::available() {
            let film = render(&file, backend);
            let got = film.to_srgb8();
            let (psnr, outliers) = compare(&got, expected.as_raw());
            println!(
                "{name} ({backend}): PSNR {psnr:.1} dB, {:.3}% outlier pixels",
                100.0 * outliers
            );
            assert!(
                psnr >= MIN_PSNR_DB && outliers <= MAX_OUTLIER_FRACTION,
                "{name} ({backend}) drifted from its reference: PSNR {psnr:.1} dB, outliers {outliers:.4}"
            );
        }
    }
}

#[test]
fn the_metric_detects_a_real_change() {
    // Guard against a metric that passes anything: the same scene rendered with its lamp
    // dimmed must fail the tolerance.
    let path = common::scene_path("cornell-box.gltf");
    let mut scene = rayme::load_scene(&path).unwrap();
    for m in scene.materials.iter_mut().filter(|m| m.name == "lamp") {
        m.emission *= 0.7;
    }
    let accel = Accel::build(&scene, Backend::default_available()).unwrap();
    let film = Renderer::new(&scene, &accel)
        .resolution(WIDTH, HEIGHT)
        .anti_aliasing(AntiAliasing::X4)
        .render()
        .unwrap();
    let expected = image::open(reference_path("cornell-box")).unwrap().to_rgb8();
    let (psnr, outliers) = compare(&film.to_srgb8(), expected.as_raw());
    assert!(
        psnr < MIN_PSNR_DB || outliers > MAX_OUTLIER_FRACTION,
        "a 30% dimmer light passed: {psnr} dB, {outliers}"
    );
}
