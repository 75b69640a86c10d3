//! Embree against the pure-Rust BVH: the same rays must give the same hits.
use crate::common;

use glam::Vec3;
use rayme::accel::{Accel, Accelerator, Backend, BuildOptions, GeometryTable, Hit, HitFilter};
use rayme::camera::{CameraSpec, PerspectiveCamera};
use rayme::math::{cosine_direction, hash32, unit_float, Ray};
use rayme::scene::AlphaMode;
use rayme::{load_scene, Scene};
use std::cell::Cell;

/// Largest tolerated rate of hit/miss or distance disagreements.
const MAX_MISMATCH_RATE: f64 = 1e-4;
/// Embree's default (non-robust) mode is not watertight: rays through exact shared edges may
/// pass between triangles. It is held to this looser bound; `--robust` to the one above.
const MAX_DEFAULT_MISMATCH_RATE: f64 = 1e-3;
/// Relative tolerance on hit distances.
const T_REL_TOL: f32 = 1e-4;

#[derive(Default, Debug)]
struct Agreement {
    rays: usize,
    hits: usize,
    hit_miss: usize,
    distance: usize,
    /// Same triangle, distances apart by more than the relative tolerance, but both within the
    /// float conditioning of the exact (f64) distance: grazing hits far from the origin.
    ill_conditioned: usize,
    ties: usize,
    barycentric: usize,
    /// One backend hits a surface within 1e-4 × scene size of the origin, the other does not:
    /// the ray starts on a surface (bounce rays in concave corners), where either answer is
    /// within floating-point error. Not a disagreement between the backends' traversals.
    at_origin: usize,
}

/// The f64 distance to the plane of `hit`'s triangle and the error any f32 ray/triangle test
/// may make there: a few dozen ulps of the coordinates' magnitude, divided by the cosine of
/// the incidence angle.
fn exact_distance(scene: &Scene, table: &GeometryTable, ray: &Ray, hit: &Hit) -> (f64, f64) {
    let g = table.get(hit.geometry);
    let inst = &scene.instances[g.instance as usize];
    let prim = &scene.meshes[inst.mesh as usize].primitives[g.primitive as usize];
    let [p0, p1, p2] = prim
        .corners(hit.triangle)
        .map(|p| inst.object_to_world.transform_point3(p).as_dvec3());
    let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
    let n = (p1 - p0).cross(p2 - p0).normalize();
    let t = n.dot(p0 - o) / n.dot(d);
    let magnitude = [o, p0, p1, p2]
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    let cos = (n.dot(d) / d.length()).abs().max(1e-6);
    (t, 64.0 * f32::EPSILON as f64 * magnitude / cos)
}

impl Agreement {
    fn mismatch_rate(&self) -> f64 {
        (self.hit_miss + self.distance) as f64 / self.rays.max(1) as f64
    }
}

fn compare(scene: &Scene, a: &Accel, b: &Accel, rays: &[Ray]) -> Agreement {
    compare_through(scene, a, b, rays, None)
}

/// [`compare`] for queries through `filter`, when given.
fn compare_through(scene: &Scene, a: &Accel, b: &Accel, rays: &[Ray], filter: Option<&dyn HitFilter>) -> Agreement {
    let query = |accel: &Accel, ray: &Ray| match filter {
        Some(f) => accel.intersect_filtered(ray, f),
        None => accel.intersect(ray),
    };
    let scale = scene.bounds().diagonal();
    let table = GeometryTable::new(scene);
    let mut out = Agreement {
        rays: rays.len(),
        ..Default::default()
    };
    for ray in rays {
        match (query(a, ray), query(b, ray)) {
            (None, None) => {}
            (Some(x), Some(y)) => {
                out.hits += 1;
                let tol = T_REL_TOL * x.t.max(y.t).max(1e-3 * scale);
                let same_triangle = (x.geometry, x.triangle) == (y.geometry, y.triangle);
                let within_conditioning = || {
                    let (t, bound) = exact_distance(scene, &table, ray, &x);
                    (x.t as f64 - t).abs() <= bound && (y.t as f64 - t).abs() <= bound
                };
                if (x.t - y.t).abs() > tol && x.t.min(y.t) <= 1e-4 * scale {
                    out.at_origin += 1;
                } else if (x.t - y.t).abs() > tol && same_triangle && within_conditioning() {
                    out.ill_conditioned += 1;
                } else if (x.t - y.t).abs() > tol {
                    if std::env::var_os("RAYME_DEBUG_MISMATCH").is_some() {
                        eprintln!("distance: {ray:?} a={x:?} b={y:?}");
                    }
                    out.distance += 1;
                } else if !same_triangle {
                    out.ties += 1; // same distance, different triangle: a shared edge or overlap
                } else if (x.u - y.u).abs() > 1e-3 || (x.v - y.v).abs() > 1e-3 {
                    out.barycentric += 1;
                }
            }
            (x, y) if x.or(y).is_some_and(|h| h.t <= 1e-4 * scale) => out.at_origin += 1,
            (x, y) => {
                if std::env::var_os("RAYME_DEBUG_MISMATCH").is_some() {
                    eprintln!("hit/miss: {ray:?} a={x:?} b={y:?}");
                }
                out.hit_miss += 1
            }
        }
    }
    out
}

fn camera_rays(spec: &CameraSpec, w: u32, h: u32) -> Vec<Ray> {
    let cam = PerspectiveCamera::new(spec, w, h);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| cam.ray(x as f32 + 0.5, y as f32 + 0.5)))
        .collect()
}

/// Rays with origins uniform in the (enlarged) bounds and directions uniform on the sphere.
fn random_rays(scene: &Scene, n: u32, seed: u32) -> Vec<Ray> {
    let b = scene.bounds();
    let (lo, size) = (b.min - 0.1 * (b.max - b.min), 1.2 * (b.max - b.min));
    (0..n)
        .map(|i| {
            let r = |k: u32| unit_float(hash32(seed ^ hash32(6 * i + k)));
            let o = lo + size * Vec3::new(r(0), r(1), r(2));
            let z = 1.0 - 2.0 * r(3);
            let phi = std::f32::consts::TAU * r(4);
            let s = (1.0 - z * z).max(0.0).sqrt();
            Ray::new(o, Vec3::new(s * phi.cos(), s * phi.sin(), z))
        })
        .collect()
}

/// Cosine-distributed rays leaving the camera-ray hit points (offset along the normal).
fn bounce_rays(scene: &Scene, accel: &Accel, primary: &[Ray], seed: u32) -> Vec<Ray> {
    let table = rayme::accel::GeometryTable::new(scene);
    let offset = 1e-4 * scene.bounds().diagonal();
    primary
        .iter()
        .enumerate()
        .filter_map(|(i, ray)| {
            let hit: Hit = accel.intersect(ray)?;
            // The hit's world-space geometric normal, facing the ray.
            let geo = table.get(hit.geometry);
            let inst = &scene.instances[geo.instance as usize];
            let prim = &scene.meshes[inst.mesh as usize].primitives[geo.primitive as usize];
            let [a, b, c] = prim
                .corners(hit.triangle)
                .map(|p| inst.object_to_world.transform_point3(p));
            let mut ng = (b - a).cross(c - a).normalize();
            if ng.dot(ray.direction) > 0.0 {
                ng = -ng;
            }
            let p = ray.origin + ray.direction * hit.t;
            let h = hash32(seed ^ i as u32);
            let d = cosine_direction(ng, unit_float(h), unit_float(hash32(h)));
            Some(Ray::new(p + ng * offset, d))
        })
        .collect()
}

fn check_scene(name: &str, scene: &Scene, camera: &CameraSpec, (w, h): (u32, u32), n_random: u32) {
    if !common::embree_or_skip(name) {
        return;
    }
    let robust = BuildOptions {
        robust: true,
        ..BuildOptions::default()
    };
    let embree_robust = Accel::build_with(scene, Backend::Embree, robust).unwrap();
    let embree = Accel::build(scene, Backend::Embree).unwrap();
    let bvh = Accel::build(scene, Backend::Bvh).unwrap();
    let scale = scene.bounds().diagonal();
    let primary = camera_rays(camera, w, h);
    let bounce = bounce_rays(scene, &embree, &primary, 7);
    let sets = [
        ("camera", primary),
        ("random", random_rays(scene, n_random, 11)),
        ("bounce", bounce),
    ];
    for ((kind, rays), (mode, embree, max_rate)) in sets.iter().flat_map(|s| {
        [
            (s, ("robust", &embree_robust, MAX_MISMATCH_RATE)),
            (s, ("default", &embree, MAX_DEFAULT_MISMATCH_RATE)),
        ]
    }) {
        let agreement = compare(scene, embree, &bvh, rays);
        println!(
            "{name} {kind} (embree {mode}): {} rays, {} hits, mismatch rate {:.2e} ({} hit/miss, {} distance), {} ill-conditioned, {} at origin, {} ties, {} barycentric",
            agreement.rays,
            agreement.hits,
            agreement.mismatch_rate(),
            agreement.hit_miss,
            agreement.distance,
            agreement.ill_conditioned,
            agreement.at_origin,
            agreement.ties,
            agreement.barycentric
        );
        assert!(
            agreement.hits > 0 || *kind == "random",
            "{name} {kind}: no hits at all, the test tests nothing"
        );
        assert!(
            agreement.mismatch_rate() <= max_rate,
            "{name} {kind} (embree {mode}): backends disagree on {:?}",
            agreement
        );
        assert!(
            agreement.ties as f64 <= 1e-2 * agreement.hits.max(100) as f64,
            "{name} {kind}: too many same-distance different-triangle hits (id mapping?): {agreement:?}"
        );
        assert!(
            agreement.barycentric as f64 <= MAX_MISMATCH_RATE * agreement.rays as f64,
            "{name} {kind}: barycentrics disagree: {agreement:?}"
        );
    }
    // Any-hit queries agree with closest-hit ones on both backends.
    for accel in [&embree_robust, &embree, &bvh] {
        let mut disagree = 0usize;
        for ray in sets[1].1.iter().take(20_000) {
            let closest = accel.intersect(ray).map(|h| h.t);
            let seg = Ray {
                t_max: 0.5 * scale,
                ..*ray
            };
            let expect = closest.is_some_and(|t| t <= 0.5 * scale);
            if accel.occluded(&seg) != expect {
                disagree += 1;
            }
        }
        assert!(
            disagree <= 2,
            "{}: occluded disagrees with intersect on {disagree} rays",
            accel.backend()
        );
    }
}

fn scene_camera(scene: &Scene) -> CameraSpec {
    scene
        .cameras
        .first()
        .copied()
        .unwrap_or_else(|| CameraSpec::framing(&scene.bounds()))
}

#[test]
fn backends_agree_on_committed_scenes() {
    for name in ["cornell-box.gltf", "mirror-table.gltf", "still-life.obj"] {
        let scene = load_scene(&common::scene_path(name)).unwrap();
        check_scene(name, &scene, &scene_camera(&scene), (160, 120), 50_000);
    }
}

#[test]
fn backends_agree_on_the_monastery() {
    let (Some(obj), Some(view)) = (common::monastery("monastery"), common::monastery_view("monastery")) else {
        return;
    };
    let scene = load_scene(&obj).unwrap();
    let camera = CameraSpec::load(&view).unwrap();
    check_scene("monastery", &scene, &camera, (480, 270), 100_000);
}

#[test]
fn embree_packets_match_single_rays() {
    if !common::embree_or_skip("embree_packets_match_single_rays") {
        return;
    }
    let scene = load_scene(&common::scene_path("mirror-table.gltf")).unwrap();
    let accel = Accel::build(&scene, Backend::Embree).unwrap();
    let mut rays = camera_rays(&scene_camera(&scene), 97, 61); // not a multiple of 16
    rays.extend(random_rays(&scene, 5003, 3));
    let segments: Vec<Ray> = rays.iter().map(|r| Ray { t_max: 3.0, ..*r }).collect();
    // Incoherent and coherent packet traversal, each against single rays.
    for coherent in [false, true] {
        let mut hits = vec![None; rays.len()];
        let mut blocked = vec![false; rays.len()];
        if coherent {
            accel.intersect_coherent(&rays, &mut hits);
            accel.occluded_coherent(&segments, &mut blocked);
        } else {
            accel.intersect_many(&rays, &mut hits);
            accel.occluded_many(&segments, &mut blocked);
        }
        let mut differ = 0;
        for (i, ray) in rays.iter().enumerate() {
            let single = accel.intersect(ray);
            match (single, hits[i]) {
                (None, None) => {}
                (Some(a), Some(b))
                    if (a.geometry, a.triangle) == (b.geometry, b.triangle) && (a.t - b.t).abs() <= 1e-5 * a.t => {}
                _ => differ += 1,
            }
            if accel.occluded(&segments[i]) != blocked[i] {
                differ += 1;
            }
        }
        assert!(hits.iter().any(|h| h.is_some()) && blocked.iter().any(|&b| b) && blocked.iter().any(|&b| !b));
        // Only rays grazing an edge may land on the neighbouring triangle.
        let allowed = if coherent { rays.len() / 2000 + 1 } else { 1 };
        assert!(
            differ <= allowed,
            "coherent {coherent}: {differ} of {} packet results differ from single rays",
            rays.len()
        );
    }
}

#[test]
fn instanced_and_flattened_meshes_give_the_same_hits() {
    // The Cornell boxes share one mesh (Embree instances); flattening the scene to one instance
    // per mesh copy must not change any hit.
    let scene = load_scene(&common::scene_path("cornell-box.gltf")).unwrap();
    assert!(
        scene.instance_counts().iter().any(|&c| c > 1),
        "the scene must exercise instancing"
    );
    let flat = common::flatten_instances(&scene);
    let backend = Backend::default_available();
    let a = Accel::build(&scene, backend).unwrap();
    let b = Accel::build(&flat, backend).unwrap();
    let rays = camera_rays(&scene_camera(&scene), 120, 90);
    let agreement = compare(&scene, &a, &b, &rays);
    assert_eq!(agreement.hit_miss + agreement.distance, 0, "{agreement:?}");
    assert!(agreement.hits > 5000);
    // Same ids: instance i of the instanced scene is instance i of the flat one, so apart from
    // rays through corners (equal distance to two walls) the triangles agree.
    assert!(agreement.ties * 100 < agreement.hits, "{agreement:?}");
}

#[test]
fn embree_instanced_layout_and_compact_bvh_give_the_same_hits() {
    // A large scene gives each transformed mesh its own Embree scene over the mesh's own
    // (shared) vertices; forced here with a limit of 0 on the flattened Cornell boxes, whose
    // meshes are all placed once with a transform. The hits must be those of the flattened
    // layout, and the compact BVH's too, while the compact BVH holds less memory.
    if !common::embree_or_skip("embree_instanced_layout_and_compact_bvh_give_the_same_hits") {
        return;
    }
    let mut flat = common::flatten_instances(&load_scene(&common::scene_path("cornell-box.gltf")).unwrap());
    // Each mesh, placed once, moved into place by its instance's transform.
    assert_eq!(flat.instance_counts().iter().max(), Some(&1));
    for (i, inst) in flat.instances.iter_mut().enumerate() {
        let offset = Vec3::new(0.37, -0.21, 0.13) * (i + 1) as f32;
        for prim in &mut flat.meshes[inst.mesh as usize].primitives {
            prim.positions.iter_mut().for_each(|p| *p -= offset);
        }
        inst.object_to_world = glam::Mat4::from_translation(offset) * inst.object_to_world;
    }
    let build = |options: BuildOptions| Accel::build_with(&flat, Backend::Embree, options).unwrap();
    let flattened = build(BuildOptions::default());
    let instanced = BuildOptions {
        flatten_limit_triangles: 0,
        ..BuildOptions::default()
    };
    let compact = BuildOptions {
        compact: true,
        ..instanced
    };
    let rays = camera_rays(&scene_camera(&flat), 120, 90);
    let mut memory = Vec::new();
    for options in [instanced, compact] {
        let accel = build(options);
        let agreement = compare(&flat, &flattened, &accel, &rays);
        // The compact BVH's triangle test (corners fetched through indices) is not the same
        // arithmetic: rays through shared edges may slip, as in Embree's default mode.
        let allowed = if options.compact {
            MAX_DEFAULT_MISMATCH_RATE
        } else {
            0.0
        };
        assert!(agreement.mismatch_rate() <= allowed, "{options:?}: {agreement:?}");
        assert!(
            agreement.hits > 5000 && agreement.ties * 100 < agreement.hits,
            "{agreement:?}"
        );
        memory.push(accel.memory().expect("Embree counts its memory"));
    }
    let flat_memory = flattened.memory().unwrap();
    assert!(
        flat_memory.current > 0 && flat_memory.peak >= flat_memory.current,
        "{flat_memory:?}"
    );
    assert!(
        memory.iter().all(|m| m.current > 0 && m.peak >= m.current),
        "{memory:?}"
    );
    // On a mesh large enough to fill Embree's allocation blocks, the compact BVH is smaller.
    let n = 300u32;
    let mut grid = rayme::scene::Primitive {
        positions: (0..=n)
            .flat_map(|y| (0..=n).map(move |x| Vec3::new(x as f32, y as f32, ((x * 7 + y * 13) % 5) as f32 * 0.1)))
            .collect(),
        ..Default::default()
    };
    grid.triangles = (0..n)
        .flat_map(|y| (0..n).map(move |x| y * (n + 1) + x))
        .flat_map(|i| [[i, i + 1, i + n + 2], [i, i + n + 2, i + n + 1]])
        .collect();
    let mut big = Scene::default();
    big.meshes.push(rayme::scene::Mesh {
        name: "grid".into(),
        primitives: vec![grid],
    });
    big.instances
        .push(rayme::scene::Instance::new("grid", 0, glam::Mat4::IDENTITY));
    big.materials.push(Default::default());
    let bytes = |compact| {
        let options = BuildOptions {
            compact,
            ..BuildOptions::default()
        };
        Accel::build_with(&big, Backend::Embree, options)
            .unwrap()
            .memory()
            .unwrap()
            .current
    };
    let (full, compact) = (bytes(false), bytes(true));
    assert!(compact < full * 3 / 4, "compact {compact} B, full {full} B");
}

/// A stand-in for an alpha texture and back-face culling: cuts surfaces out in a checkerboard
/// and lets rays through the back faces of odd geometry ids.
struct CheckerCut<'a> {
    scene: &'a Scene,
    table: GeometryTable,
    cells_per_unit: f32,
    asked: Cell<u64>,
}

impl CheckerCut<'_> {
    fn new(scene: &Scene) -> CheckerCut<'_> {
        CheckerCut {
            scene,
            table: GeometryTable::new(scene),
            cells_per_unit: 7.3 / scene.bounds().diagonal(),
            asked: Cell::new(0),
        }
    }
}

impl HitFilter for CheckerCut<'_> {
    fn passes(&self, ray: &Ray, hit: &Hit) -> bool {
        self.asked.set(self.asked.get() + 1);
        let g = self.table.get(hit.geometry);
        let inst = &self.scene.instances[g.instance as usize];
        let prim = &self.scene.meshes[inst.mesh as usize].primitives[g.primitive as usize];
        let [a, b, c] = prim
            .corners(hit.triangle)
            .map(|p| inst.object_to_world.transform_point3(p));
        // A checkerboard in space, continuous across triangle edges as an alpha texture is, its
        // cells tilted and sized off the scene's planes and grid lines.
        let p = (1.0 - hit.u - hit.v) * a + hit.u * b + hit.v * c;
        let cell = |axis: Vec3| (p.dot(axis.normalize()) * self.cells_per_unit).floor() as i32;
        let cut =
            (cell(Vec3::new(1.0, 0.31, 0.17)) + cell(Vec3::new(-0.23, 1.0, 0.41)) + cell(Vec3::new(0.37, -0.19, 1.0)))
                .rem_euclid(2)
                == 0;
        let back = (b - a).cross(c - a).dot(ray.direction) > 0.0;
        cut || (hit.geometry % 2 == 1 && back)
    }
}

#[test]
fn backends_agree_through_filtered_surfaces() {
    if !common::embree_or_skip("backends_agree_through_filtered_surfaces") {
        return;
    }
    // The Cornell box has Embree instances (instance ids in the filter), the still life none.
    for name in ["cornell-box.gltf", "still-life.obj"] {
        let mut scene = load_scene(&common::scene_path(name)).unwrap();
        // Opaque, double-sided materials never consult a filter.
        for m in &mut scene.materials {
            m.double_sided = true;
            m.alpha_mode = AlphaMode::Opaque;
        }
        let rays = {
            let mut r = camera_rays(&scene_camera(&scene), 120, 90);
            r.extend(random_rays(&scene, 20_000, 5));
            r
        };
        for backend in [Backend::Embree, Backend::Bvh] {
            let accel = Accel::build(&scene, backend).unwrap();
            let f = CheckerCut::new(&scene);
            for ray in &rays {
                let _ = accel.intersect_filtered(ray, &f);
            }
            assert_eq!(
                f.asked.get(),
                0,
                "{name} {backend}: opaque surfaces consulted the filter"
            );
        }
        for m in &mut scene.materials {
            m.alpha_mode = AlphaMode::Mask { cutoff: 0.5 };
        }
        let f = CheckerCut::new(&scene);
        let robust = BuildOptions {
            robust: true,
            ..BuildOptions::default()
        };
        let embree_robust = Accel::build_with(&scene, Backend::Embree, robust).unwrap();
        let embree = Accel::build(&scene, Backend::Embree).unwrap();
        let bvh = Accel::build(&scene, Backend::Bvh).unwrap();
        for (mode, embree, max_rate) in [
            ("robust", &embree_robust, MAX_MISMATCH_RATE),
            ("default", &embree, MAX_DEFAULT_MISMATCH_RATE),
        ] {
            let agreement = compare_through(&scene, embree, &bvh, &rays, Some(&f));
            println!("{name} filtered (embree {mode}): {agreement:?}");
            assert!(agreement.hits > 1000, "{name}: {agreement:?}");
            assert!(agreement.mismatch_rate() <= max_rate, "{name} {mode}: {agreement:?}");
            assert!(
                agreement.ties as f64 <= 1e-2 * agreement.hits as f64,
                "{name}: {agreement:?}"
            );
        }
        assert!(
            f.asked.get() > rays.len() as u64 / 4,
            "{name}: the filter was hardly asked"
        );
        for accel in [&embree_robust, &embree, &bvh] {
            let backend = accel.backend();
            // The filter changes what is hit: about half of the surfaces are cut out.
            let changed = rays
                .iter()
                .filter(|r| {
                    accel.intersect(r).map(|h| (h.geometry, h.triangle))
                        != accel.intersect_filtered(r, &f).map(|h| (h.geometry, h.triangle))
                })
                .count();
            assert!(
                changed * 5 > rays.len() / 4,
                "{name} {backend}: only {changed} rays changed"
            );
            // Any-hit and packet queries agree with single closest-hit ones.
            let segments: Vec<Ray> = rays
                .iter()
                .map(|r| Ray {
                    t_max: 0.3 * scene.bounds().diagonal(),
                    ..*r
                })
                .collect();
            for coherent in [false, true] {
                let mut hits = vec![None; rays.len()];
                accel.intersect_many_filtered(&rays, &mut hits, coherent, &f);
                let mut blocked = vec![false; rays.len()];
                accel.occluded_many_filtered(&segments, &mut blocked, coherent, &f);
                let mut differ = 0;
                for (i, ray) in rays.iter().enumerate() {
                    let single = accel.intersect_filtered(ray, &f);
                    if single.map(|h| (h.geometry, h.triangle)) != hits[i].map(|h| (h.geometry, h.triangle)) {
                        differ += 1;
                    }
                    let expect = accel.intersect_filtered(&segments[i], &f).is_some();
                    if accel.occluded_filtered(&segments[i], &f) != expect || blocked[i] != expect {
                        differ += 1;
                    }
                }
                assert!(
                    differ <= rays.len() / 1000 + 2,
                    "{name} {backend} coherent {coherent}: {differ} differ"
                );
            }
        }
    }
}
