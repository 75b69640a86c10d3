//! Ray-throughput benchmark (`rayme bench`): BVH build time and Mrays/s of primary, shadow and
//! incoherent (cosine-random) rays, single rays and 16-wide batches, on 1..N threads.
//!
//! The rays match `shared/bench/embree_raw.c` so the two can be compared side by side: primary
//! rays through pixel centres; from each primary hit a shadow ray to the view's point light and
//! a cosine-distributed ray about the geometric normal (facing the viewer), both starting 1e-3
//! along that normal; the same lowbias32 hash seeds the random directions. Rays are generated
//! once, untimed; the timed loop is ray set-up plus the backend call.

use crate::accel::{Accel, AccelVisitor, Accelerator, Backend, BuildOptions, Hit};
use crate::camera::{CameraSpec, PerspectiveCamera};
use crate::error::{Error, Result};
use crate::math::{cosine_direction, hash32, unit_float, Ray};
use crate::render::{surface_interaction, ShadingGeometry};
use crate::scene::Scene;
use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Rays per parallel work item for shadow and secondary rays (as in embree_raw.c).
const CHUNK: usize = 1920;

/// The three ray sets of one view.
pub struct RaySets {
    /// Image width (primary rays are traced row by row).
    pub width: u32,
    /// Primary rays, row-major.
    pub primary: Vec<Ray>,
    /// Shadow rays, one per primary hit.
    pub shadow: Vec<Ray>,
    /// Cosine-random rays, one per primary hit.
    pub secondary: Vec<Ray>,
}

impl RaySets {
    /// Generates the ray sets for `camera` at `width` × `height`, with hits found by `accel`.
    pub fn generate(
        scene: &Scene,
        accel: &Accel,
        camera: &CameraSpec,
        light: Vec3,
        width: u32,
        height: u32,
    ) -> RaySets {
        let cam = PerspectiveCamera::new(camera, width, height);
        let primary: Vec<Ray> = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| cam.ray(x as f32 + 0.5, y as f32 + 0.5))
            .collect();
        let geometry = ShadingGeometry::new(scene);
        let mut shadow = Vec::new();
        let mut secondary = Vec::new();
        for (pixel, ray) in primary.iter().enumerate() {
            let Some(hit) = accel.intersect(ray) else {
                continue;
            };
            let si = surface_interaction(&geometry, ray, &hit);
            let origin = ray.at(hit.t) + si.ng * 1e-3;
            let to_light = light - origin;
            let dist = to_light.length();
            shadow.push(Ray::segment(origin, to_light / dist, dist * (1.0 - 1e-4)));
            let h1 = hash32((pixel as u32).wrapping_mul(2).wrapping_add(0x9e37_79b9));
            let h2 = hash32(h1 ^ 0x85eb_ca6b);
            secondary.push(Ray::new(
                origin,
                cosine_direction(si.ng, unit_float(h1), unit_float(h2)),
            ));
        }
        RaySets {
            width,
            primary,
            shadow,
            secondary,
        }
    }
}

/// One timed configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Measurement {
    /// Backend name.
    pub backend: String,
    /// `primary`, `shadow` or `secondary`.
    pub kind: String,
    /// `single` (one ray per call) or `batch16` (16-wide packets / batches).
    pub mode: String,
    /// Worker threads.
    pub threads: usize,
    /// Rays traced per pass.
    pub rays: usize,
    /// Median seconds per pass.
    pub seconds: f64,
    /// Millions of rays per second at the median.
    pub mrays_per_s: f64,
}

/// What kind of query a timed pass makes.
#[derive(Clone, Copy)]
enum Query {
    Closest,
    Any,
}

struct Pass<'a> {
    rays: &'a [Ray],
    chunk: usize,
    query: Query,
    batched: bool,
}

impl AccelVisitor for Pass<'_> {
    type Output = usize;

    /// Traces all rays once; returns the number of hits (so the work cannot be optimised away).
    fn visit<A: Accelerator>(self, accel: &A) -> usize {
        self.rays
            .par_chunks(self.chunk)
            .map(|rays| match (self.query, self.batched) {
                (Query::Closest, false) => rays.iter().filter(|r| accel.intersect(r).is_some()).count(),
                (Query::Any, false) => rays.iter().filter(|r| accel.occluded(r)).count(),
                (Query::Closest, true) => {
                    let mut hits: Vec<Option<Hit>> = vec![None; rays.len()];
                    accel.intersect_many(rays, &mut hits);
                    hits.iter().filter(|h| h.is_some()).count()
                }
                (Query::Any, true) => {
                    let mut blocked = vec![false; rays.len()];
                    accel.occluded_many(rays, &mut blocked);
                    blocked.iter().filter(|&&b| b).count()
                }
            })
            .sum()
    }
}

/// One ray kind as traced one ray at a time and in batches (primary rays are reordered into
/// 4×4 blocks for batches); `*_chunk` is the rays per parallel work item.
struct RaySet<'a> {
    kind: &'static str,
    single: &'a [Ray],
    batched: &'a [Ray],
    single_chunk: usize,
    batch_chunk: usize,
    query: Query,
}

/// Reorders row-major primary rays into 4×4 pixel blocks (coherent 16-ray batches), with each
/// band of 4 rows kept together as one work item.
fn primary_in_blocks(rays: &[Ray], width: u32) -> Vec<Ray> {
    let w = width as usize;
    let h = rays.len() / w;
    let mut out = Vec::with_capacity(rays.len());
    for by in (0..h).step_by(4) {
        for bx in (0..w).step_by(4) {
            for y in by..(by + 4).min(h) {
                for x in bx..(bx + 4).min(w) {
                    out.push(rays[y * w + x]);
                }
            }
        }
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Times every ray kind × mode × thread count on `accel`: `reps` timed samples of `inner`
/// passes each; the median time per pass is reported.
pub fn measure(
    accel: &Accel,
    rays: &RaySets,
    thread_counts: &[usize],
    reps: usize,
    inner: usize,
) -> Result<Vec<Measurement>> {
    let blocked_primary = primary_in_blocks(&rays.primary, rays.width);
    let mut out = Vec::new();
    for &threads in thread_counts {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .start_handler(|_| crate::accel::prepare_thread())
            .build()
            .map_err(|e| Error::Invalid(format!("cannot start {threads} threads: {e}")))?;
        let band = rays.width as usize;
        let sets = [
            RaySet {
                kind: "primary",
                single: &rays.primary,
                batched: &blocked_primary,
                single_chunk: band,
                batch_chunk: 4 * band,
                query: Query::Closest,
            },
            RaySet {
                kind: "shadow",
                single: &rays.shadow,
                batched: &rays.shadow,
                single_chunk: CHUNK,
                batch_chunk: CHUNK,
                query: Query::Any,
            },
            RaySet {
                kind: "secondary",
                single: &rays.secondary,
                batched: &rays.secondary,
                single_chunk: CHUNK,
                batch_chunk: CHUNK,
                query: Query::Closest,
            },
        ];
        for RaySet {
            kind,
            single,
            batched,
            single_chunk,
            batch_chunk,
            query,
        } in sets
        {
            for (mode, set, chunk, is_batch) in [
                ("single", single, single_chunk, false),
                ("batch16", batched, batch_chunk, true),
            ] {
                let pass = || Pass {
                    rays: set,
                    chunk,
                    query,
                    batched: is_batch,
                };
                pool.install(|| accel.visit(pass())); // warm-up
                let times: Vec<f64> = (0..reps.max(1))
                    .map(|_| {
                        let start = Instant::now();
                        for _ in 0..inner.max(1) {
                            std::hint::black_box(pool.install(|| accel.visit(pass())));
                        }
                        start.elapsed().as_secs_f64() / inner.max(1) as f64
                    })
                    .collect();
                let seconds = median(times);
                out.push(Measurement {
                    backend: accel.backend().to_string(),
                    kind: kind.to_string(),
                    mode: mode.to_string(),
                    threads,
                    rays: set.len(),
                    seconds,
                    mrays_per_s: set.len() as f64 / seconds / 1e6,
                });
            }
        }
    }
    Ok(out)
}

/// Full benchmark results of one scene and view.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// Scene file.
    pub scene: String,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Seconds to load the scene.
    pub load_seconds: f64,
    /// BVH build options used (quality, robust).
    pub build_options: String,
    /// (backend, median build seconds).
    pub build_seconds: Vec<(String, f64)>,
    /// Fraction of primary rays that hit geometry.
    pub hit_fraction: f64,
    /// Timed passes.
    pub measurements: Vec<Measurement>,
}

/// What to benchmark.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    /// The view.
    pub camera: CameraSpec,
    /// Point light the shadow rays aim at.
    pub light: Vec3,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Backends to measure (the first one finds the primary hits the other rays start from).
    pub backends: Vec<Backend>,
    /// BVH build options.
    pub options: BuildOptions,
    /// Thread counts to measure.
    pub thread_counts: Vec<usize>,
    /// Timed samples per configuration (the median is reported).
    pub reps: usize,
    /// Passes over the whole ray set per timed sample (the time is per pass), so that short
    /// passes are not dominated by waking the worker threads.
    pub inner: usize,
}

/// Runs the whole benchmark.
pub fn run(scene: &Scene, load_seconds: f64, config: &BenchConfig) -> Result<BenchReport> {
    let BenchConfig {
        camera,
        light,
        width,
        height,
        ref backends,
        options,
        ref thread_counts,
        reps,
        inner,
    } = *config;
    let mut built = Vec::new();
    let mut build_seconds = Vec::new();
    for &b in backends {
        let mut times = Vec::new();
        let mut accel = None;
        for _ in 0..reps.clamp(1, 3) {
            let start = Instant::now();
            let a = Accel::build_with(scene, b, options)?;
            times.push(start.elapsed().as_secs_f64());
            accel = Some(a);
        }
        build_seconds.push((b.to_string(), median(times)));
        built.push(accel.expect("built at least once"));
    }
    let reference = built
        .first()
        .ok_or_else(|| Error::Invalid("no backend to benchmark".into()))?;
    let rays = RaySets::generate(scene, reference, &camera, light, width, height);
    let mut measurements = Vec::new();
    for accel in &built {
        measurements.extend(measure(accel, &rays, thread_counts, reps, inner)?);
    }
    Ok(BenchReport {
        scene: scene.source.display().to_string(),
        width,
        height,
        load_seconds,
        build_options: format!(
            "{} quality{}",
            options.quality,
            if options.robust { ", robust" } else { "" }
        ),
        build_seconds,
        hit_fraction: rays.shadow.len() as f64 / rays.primary.len() as f64,
        measurements,
    })
}

impl BenchReport {
    /// A plain-text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "scene {} at {}x{}: load {:.3} s, {:.1}% of primary rays hit\n",
            self.scene,
            self.width,
            self.height,
            self.load_seconds,
            100.0 * self.hit_fraction
        );
        for (b, t) in &self.build_seconds {
            s += &format!("build {b:<7} {:.3} s ({})\n", t, self.build_options);
        }
        s += &format!(
            "{:<8} {:<10} {:<8} {:>7} {:>10} {:>10} {:>9}\n",
            "backend", "rays", "mode", "threads", "count", "ms/pass", "Mrays/s"
        );
        for m in &self.measurements {
            s += &format!(
                "{:<8} {:<10} {:<8} {:>7} {:>10} {:>10.2} {:>9.2}\n",
                m.backend,
                m.kind,
                m.mode,
                m.threads,
                m.rays,
                m.seconds * 1e3,
                m.mrays_per_s
            );
        }
        s
    }
}
