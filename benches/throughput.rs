//! Criterion benchmark of ray throughput per backend: camera rays and shadow rays on a
//! committed scene, and on the monastery benchmark view when ../shared is present.
//! (`rayme bench` gives the full table that is compared with embree_raw.)
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::Vec3;
use rayme::accel::{Accel, Accelerator, Backend};
use rayme::bench::RaySets;
use rayme::camera::CameraSpec;
use std::path::{Path, PathBuf};

fn scenes() -> Vec<(String, PathBuf, Option<PathBuf>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = vec![("mirror-table".to_string(), root.join("scenes/mirror-table.gltf"), None)];
    let shared = root.join("../shared/scenes");
    let (obj, view) = (shared.join("samurai_monastry.obj"), shared.join("monastery-view.json"));
    if obj.is_file() && view.is_file() {
        out.push(("monastery".to_string(), obj, Some(view)));
    } else {
        eprintln!("throughput bench: monastery skipped ({} not present)", obj.display());
    }
    out
}

fn throughput(c: &mut Criterion) {
    for (name, path, view) in scenes() {
        let scene = rayme::load_scene(&path).unwrap();
        let camera = match &view {
            Some(v) => CameraSpec::load(v).unwrap(),
            None => scene
                .cameras
                .first()
                .copied()
                .unwrap_or_else(|| CameraSpec::framing(&scene.bounds())),
        };
        let light = scene.bounds().center() + Vec3::Y * scene.bounds().diagonal();
        let reference = Accel::build(&scene, Backend::default_available()).unwrap();
        let rays = RaySets::generate(&scene, &reference, &camera, light, 640, 360);
        let mut group = c.benchmark_group(format!("{name}-640x360"));
        group.sample_size(10);
        for backend in Backend::available() {
            let accel = Accel::build(&scene, backend).unwrap();
            group.throughput(Throughput::Elements(rays.primary.len() as u64));
            group.bench_function(format!("{backend}-primary-batch16"), |b| {
                let mut hits = vec![None; rays.primary.len()];
                b.iter(|| accel.intersect_many(&rays.primary, &mut hits))
            });
            group.throughput(Throughput::Elements(rays.shadow.len() as u64));
            group.bench_function(format!("{backend}-shadow-single"), |b| {
                b.iter(|| rays.shadow.iter().filter(|r| accel.occluded(r)).count())
            });
        }
        group.finish();
    }
}

criterion_group!(benches, throughput);
criterion_main!(benches);
