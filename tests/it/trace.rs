//! `rayme trace-pixel` and `Renderer::trace_pixel`: the ray tree equals the render, and says
//! truthfully what happened to every light.

use crate::common;

use crate::common::build;
use glam::Vec3;
use rayme::accel::{Accel, Backend};
use rayme::camera::CameraSpec;
use rayme::render::ray_tree::{LightVerdict, TreeRay, TreeRayKind};
use rayme::scene::{Light, LightKind, Material};
use rayme::Renderer;

/// Every node's radiance is its surface colour plus its children's radiance times their
/// weights; contributions are the product of the weights on the way down times the radiance;
/// depths grow by one; Fresnel R + T = 1.
fn check_tree(node: &TreeRay, factor: Vec3) {
    let radiance = Vec3::from_array(node.radiance);
    let contribution = Vec3::from_array(node.contribution);
    assert!(
        (contribution - factor * radiance).abs().max_element() <= 1e-5 * (1.0 + radiance.max_element()),
        "{contribution} vs {}",
        factor * radiance
    );
    if node.hit.is_some() {
        let sum = node.children.iter().fold(Vec3::from_array(node.surface), |s, c| {
            s + Vec3::from_array(c.weight) * Vec3::from_array(c.radiance)
        });
        assert!((sum - radiance).abs().max_element() <= 1e-5, "{sum} vs {radiance}");
    } else {
        assert!(node.children.is_empty() && node.lights.is_empty());
    }
    if let Some(f) = node.fresnel {
        assert!((f.reflectance + f.transmittance - 1.0).abs() < 1e-6);
        assert!((0.0..=1.0).contains(&f.reflectance));
    }
    for c in &node.children {
        assert_eq!(c.depth, node.depth + 1);
        assert_ne!(c.kind, TreeRayKind::Primary);
        check_tree(c, factor * Vec3::from_array(c.weight));
    }
}

#[test]
fn tree_radiance_is_the_rendered_pixel() {
    for name in ["still-life.obj", "mirror-table.gltf", "cornell-box.gltf"] {
        let scene = rayme::load_scene(&common::scene_path(name)).unwrap();
        // The pure-Rust backend traces single rays and packets identically, so the render's
        // batched pixels and the tree's single rays must agree to the bit.
        let accel = Accel::build(&scene, Backend::Bvh).unwrap();
        let renderer = Renderer::new(&scene, &accel).resolution(64, 48);
        let film = renderer.render().unwrap();
        let (mut reflected, mut refracted, mut shadowed) = (0, 0, 0);
        for y in (0..48).step_by(3) {
            for x in (0..64).step_by(3) {
                let tree = renderer.trace_pixel(x, y, [0.5, 0.5]).unwrap();
                assert_eq!(
                    Vec3::from_array(tree.radiance),
                    film.get(x, y),
                    "{name} pixel ({x}, {y})"
                );
                check_tree(&tree, Vec3::ONE);
                let mut stack = vec![&tree];
                while let Some(n) = stack.pop() {
                    reflected += usize::from(n.kind == TreeRayKind::Reflected);
                    refracted += usize::from(n.kind == TreeRayKind::Refracted);
                    shadowed += n
                        .lights
                        .iter()
                        .filter(|l| matches!(l.verdict, LightVerdict::Occluded | LightVerdict::Dimmed(_)))
                        .count();
                    // The Cornell box's lamp is an emissive panel: its samples' occluded share.
                    shadowed += n.emitters.iter().filter(|e| e.occluded > 0.0).count();
                    stack.extend(&n.children);
                }
            }
        }
        assert!(shadowed > 0, "{name}: some light is occluded or dimmed");
        if name != "cornell-box.gltf" {
            assert!(reflected > 0, "{name}: some traced pixel reflects");
        }
        if name == "still-life.obj" {
            assert!(refracted > 0, "still-life has glass");
        }
    }
}

#[test]
fn every_light_verdict_is_explained() {
    let floor = Material {
        diffuse: Vec3::splat(0.8),
        ..build::black()
    };
    let glass = Material {
        diffuse: Vec3::splat(0.8),
        opacity: 0.5,
        ..build::black()
    };
    let above = Vec3::new(0.0, 4.0, 0.0);
    let lights = vec![
        Light {
            name: "clear".into(),
            ..Light::point(Vec3::new(3.0, 4.0, 0.0), Vec3::ONE)
        },
        Light {
            name: "far".into(),
            range: Some(1.0),
            ..Light::point(above, Vec3::ONE)
        },
        Light {
            name: "away".into(),
            kind: LightKind::Spot {
                position: above,
                direction: Vec3::Y,
                cutoff_deg: 20.0,
                exponent: 0.0,
            },
            ..Light::point(above, Vec3::ONE)
        },
        Light {
            name: "below".into(),
            ..Light::point(Vec3::new(0.0, -3.0, 0.0), Vec3::ONE)
        },
        Light {
            name: "blocked".into(),
            ..Light::point(Vec3::new(-3.0, 4.0, 0.0), Vec3::ONE)
        },
        Light {
            name: "through glass".into(),
            ..Light::point(Vec3::new(0.0, 4.0, 3.0), Vec3::ONE)
        },
    ];
    // An opaque slab over the path to "blocked", a glass one over the path to "through glass".
    let scene = build::scene(
        vec![
            build::floor(0.0, 10.0, 0),
            build::cuboid(Vec3::new(-1.8, 2.0, -0.5), Vec3::new(-1.2, 2.2, 0.5), 0),
            build::cuboid(Vec3::new(-0.5, 2.0, 1.2), Vec3::new(0.5, 2.2, 1.8), 1),
        ],
        vec![floor, glass],
        lights,
    );
    let accel = Accel::build(&scene, Backend::default_available()).unwrap();
    let camera = CameraSpec {
        eye: Vec3::new(0.0, 1.0, 0.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        up: Vec3::Z,
        vfov_deg: 10.0,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let renderer = Renderer::new(&scene, &accel).resolution(9, 9).camera(camera);
    let tree = renderer.trace_pixel(4, 4, [0.5, 0.5]).unwrap();
    let hit = tree.hit.as_ref().expect("the floor");
    assert!(hit.point[1].abs() < 1e-4 && hit.point[0].abs() < 0.05 && hit.point[2].abs() < 0.05);
    let verdict = |name: &str| {
        let l = tree.lights.iter().find(|l| l.name == name).unwrap();
        (l.verdict.clone(), l.shadow_ray.is_some(), Vec3::from_array(l.added))
    };
    let (v, ray, added) = verdict("clear");
    assert!(v == LightVerdict::Used && ray && added.min_element() > 0.0, "{v:?}");
    for (name, why) in [
        ("far", "out of range"),
        ("away", "outside the spot cone"),
        ("below", "the surface faces away from it"),
    ] {
        let (v, ray, added) = verdict(name);
        assert_eq!(v, LightVerdict::Culled(why.into()), "{name}");
        assert!(!ray && added == Vec3::ZERO, "{name}: no shadow ray, nothing added");
    }
    let (v, ray, added) = verdict("blocked");
    assert!(v == LightVerdict::Occluded && ray && added == Vec3::ZERO, "{v:?}");
    let (v, ray, added) = verdict("through glass");
    match v {
        LightVerdict::Dimmed(f) => assert!(f > 0.0 && f < 1.0 && ray && added.min_element() > 0.0),
        other => panic!("through glass: {other:?}"),
    }
    // The tree's radiance is what the render gives that pixel.
    let film = renderer.render().unwrap();
    assert_eq!(Vec3::from_array(tree.radiance), film.get(4, 4));
    assert!(renderer.trace_pixel(9, 0, [0.5, 0.5]).is_err(), "outside the image");
    assert!(renderer.trace_pixel(0, 0, [1.5, 0.5]).is_err(), "outside the pixel");
}

#[test]
fn cli_prints_json_and_draws_the_overlay() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::scene_path("mirror-table.gltf");
    let out = common::rayme(&[
        &"trace-pixel",
        &scene,
        &"250",
        &"80",
        &"10",
        &"20",
        &"--width",
        &"480",
        &"--height",
        &"270",
        &"--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let trees: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(trees.as_array().unwrap().len(), 2);
    assert_eq!(trees[0]["tree"]["kind"], "primary");
    assert!(trees[0]["rays"].as_u64().unwrap() >= 2, "the mirror reflects");
    assert_eq!(trees[0]["tree"]["children"][0]["kind"], "reflected");

    let plain = dir.path().join("plain.png");
    let overlay = dir.path().join("overlay.png");
    common::rayme_ok(&[
        &"render",
        &scene,
        &"--width",
        &"480",
        &"--height",
        &"270",
        &"--aa",
        &"none",
        &"-q",
        &"-o",
        &plain,
    ]);
    let out = common::rayme(&[
        &"trace-pixel",
        &scene,
        &"250",
        &"80",
        &"--width",
        &"480",
        &"--height",
        &"270",
        &"--overlay",
        &overlay,
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("reflected ray, depth 1"));
    let (a, b) = (
        image::open(&plain).unwrap().to_rgb8(),
        image::open(&overlay).unwrap().to_rgb8(),
    );
    assert_eq!(a.dimensions(), b.dimensions());
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(changed > 50 && changed < 480 * 270 / 4, "{changed} pixels drawn over");
    assert_eq!(b.get_pixel(250, 80 + 3).0, [255, 255, 255], "the pixel's cross");

    for bad in [vec!["240"], vec!["480", "0"], vec!["1", "2", "3"]] {
        let out = common::rayme_command()
            .arg("trace-pixel")
            .arg(&scene)
            .args(&bad)
            .args(["--width", "480", "--height", "270"])
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panick"), "{bad:?}");
    }
}
