//! Glossy reflection: a Phong mirror of finite shininess s, seen straight down, reflects a
//! uniform sky (an OpenGL lobe takes no direct light from it: what it shows comes through its
//! reflection rays). Open to the whole sky it sends back the whole mirror weight × the sky (the
//! blur moves light, it does not make or lose any); under a black ceiling over x < 0, the
//! share it reflects at x is the probability that a ray reflected about a Blinn-Phong
//! microfacet normal (drawn ∝ (N·H)^s (N·H)) passes the ceiling's edge, which the test
//! integrates by quadrature; a perfect mirror (shininess 128, or no glossy samples) is a step.
use crate::common::{self, build};

use glam::Vec3;
use rayme::render::WhittedSettings;
use rayme::scene::{Material, Scene};
use rayme::Backend;

/// A Phong shininess whose reflectivity estimate ((s − 64)/64)² is 1/4.
const SHININESS: f32 = 96.0;
const MIRROR: f32 = 0.25;
const CEILING: f32 = 1.0;
/// At the first glossy surface a reflection of weight w takes w × this many rays: 256 here.
const GLOSSY_SAMPLES: u32 = 1024;
const SAMPLES_TAKEN: u32 = 256;
const SKY: f32 = 2.0;

/// A Phong floor of `shininess` (white specular, no diffuse: its reflectivity is estimated from
/// the shininess) under a sky, with a black ceiling at height 1 over x < 0 unless `open`.
fn scene(shininess: f32, open: bool) -> Scene {
    let mirror = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ONE,
        shininess,
        ..Material::default()
    };
    // Facing down (the camera above looks through its back).
    let (y, s) = (CEILING, 200.0);
    let ceiling = build::quad(
        [
            Vec3::new(-s, y, -s),
            Vec3::new(0.0, y, -s),
            Vec3::new(0.0, y, s),
            Vec3::new(-s, y, s),
        ],
        1,
    );
    let dark = Material {
        double_sided: false,
        ..build::black()
    };
    let mut prims = vec![build::floor(0.0, 200.0, 0)];
    if !open {
        prims.push(ceiling);
    }
    let mut scene = build::scene(prims, vec![mirror, dark], vec![]);
    scene.sky = Vec3::splat(SKY);
    scene
}

fn settings(glossy_samples: u32) -> WhittedSettings {
    WhittedSettings {
        background: Vec3::ZERO,
        glossy_samples,
        light_samples: 1,
        ..WhittedSettings::default()
    }
}

/// The probability that the view ray from the eye at (0, 10, 0), reflected at (x, 0, 0) about a
/// microfacet normal drawn ∝ cos^(s+1) θ sin θ dθ dφ, reaches x > 0 at the ceiling's height.
fn reaching_share(x: f64, s: f64) -> f64 {
    let len = (x * x + 100.0).sqrt();
    let v = [-x / len, 10.0 / len, 0.0];
    let (n_theta, n_phi) = (2000, 720);
    let mut share = 0.0;
    let mut total = 0.0;
    for i in 0..n_theta {
        let theta = (i as f64 + 0.5) / n_theta as f64 * std::f64::consts::FRAC_PI_2;
        let w = theta.cos().powf(s + 1.0) * theta.sin();
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) / n_phi as f64 * std::f64::consts::TAU;
            let h = [theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()];
            // r = 2 (h·v) h − v.
            let hv = h[0] * v[0] + h[1] * v[1];
            let r = [2.0 * hv * h[0] - v[0], 2.0 * hv * h[1] - v[1], 2.0 * hv * h[2]];
            total += w;
            if r[1] > 0.0 && x + f64::from(CEILING) * r[0] / r[1] > 0.0 {
                share += w;
            }
        }
    }
    share / total
}

#[test]
fn a_blurred_mirror_keeps_the_light_it_reflects() {
    for backend in Backend::available() {
        let (row, stats) = common::render_down(
            &scene(SHININESS, true),
            settings(GLOSSY_SAMPLES),
            (0.0, 1.0),
            5,
            backend,
        );
        assert_eq!(stats.glossy_rays, 5 * u64::from(SAMPLES_TAKEN), "{backend}");
        for p in row {
            // Only rays whose microfacet normal is beyond 45° go below the floor: 0.5^(s+2).
            assert!((p.x - MIRROR * SKY).abs() < 1e-5, "{backend}: {p}");
        }
    }
}

#[test]
fn a_blurred_mirror_spreads_an_edge_as_its_lobe_says() {
    let pixels = 13;
    for backend in Backend::available() {
        let (row, _) = common::render_down(
            &scene(SHININESS, false),
            settings(GLOSSY_SAMPLES),
            (0.0, 1.2),
            pixels,
            backend,
        );
        let mut worst = 0.0f64;
        for (i, p) in row.iter().enumerate() {
            let x = -0.6 + (i as f64 + 0.5) * 1.2 / f64::from(pixels);
            let expected = reaching_share(x, f64::from(SHININESS));
            let measured = f64::from(p.x / (MIRROR * SKY));
            let tolerance = 3.0 * (expected * (1.0 - expected) / f64::from(SAMPLES_TAKEN)).sqrt() + 0.005;
            worst = worst.max((measured - expected).abs());
            assert!(
                (measured - expected).abs() <= tolerance,
                "{backend} x {x:.3}: reflected share {measured:.4}, quadrature {expected:.4} (± {tolerance:.4})"
            );
        }
        // The blur is real: some pixels see neither all nor none of the edge's bright side.
        assert!(row.iter().filter(|p| p.x > 0.05 && p.x < MIRROR * SKY - 0.05).count() >= 4);
        println!("glossy edge {backend}: largest error {worst:.4}");
    }
}

#[test]
fn perfect_mirrors_and_no_glossy_samples_keep_a_sharp_edge() {
    let backend = Backend::default_available();
    for (shininess, samples) in [(128.0, GLOSSY_SAMPLES), (SHININESS, 0)] {
        let (row, stats) = common::render_down(&scene(shininess, false), settings(samples), (0.0, 1.2), 12, backend);
        assert_eq!(stats.glossy_rays, 0);
        for (i, p) in row.iter().enumerate() {
            let mirror = ((shininess - 64.0) / 64.0f32).powi(2);
            let expected = if i >= 6 { mirror * SKY } else { 0.0 };
            assert!(
                (p.x - expected).abs() < 1e-5,
                "shininess {shininess}, {samples} samples, pixel {i}: {p}"
            );
        }
    }
}

#[test]
fn each_glossy_ray_takes_light_samples_by_the_share_it_carries() {
    // The blurred mirror (weight 1/4) under a grey ceiling, both lit by a sphere light between
    // them. With 32 glossy samples the floor takes 32 × 1/4 = 8 rays, each carrying 1/32 of the
    // pixel, so with 64 light samples a camera hit takes 64 and each ceiling hit its rays find
    // 64/32 = 2 (the share of light its path carries), not the 64 × 1/4 = 16 of the whole
    // reflection.
    let (light_samples, rays) = (64u64, 8u64);
    let mut scene = scene(SHININESS, false);
    scene.materials[1] = Material {
        diffuse: Vec3::splat(0.5),
        double_sided: false,
        ..Material::default()
    };
    scene.lights = vec![rayme::scene::Light {
        radius: 0.05,
        ..rayme::scene::Light::point(Vec3::new(-2.0, 0.5, 0.3), Vec3::ONE)
    }];
    scene.sky = Vec3::ZERO;
    let settings = WhittedSettings {
        light_samples: light_samples as u32,
        ..settings(32)
    };
    for backend in Backend::available() {
        let (row, stats) = common::render_down(&scene, settings, (-2.0, 0.2), 4, backend);
        assert!(
            row.iter().all(|p| p.x > 0.0),
            "{backend}: the floor shows no light: {row:?}"
        );
        assert_eq!(stats.glossy_rays, 4 * rays, "{backend}");
        let per_pixel = stats.light_samples / 4;
        assert!(
            (light_samples + rays..=light_samples + 2 * rays).contains(&per_pixel),
            "{backend}: {per_pixel} light samples a pixel (the whole reflection's share would give {})",
            light_samples + rays * light_samples / 4
        );
    }
}
