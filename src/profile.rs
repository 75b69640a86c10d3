//! Where a whole run's time went: load, acceleration build, render (split into intersection
//! by ray kind and shading, shading into camera rays, background, hits and film writes), and the counts of rays and of work skipped. `rayme render
//! --stats` prints it; `--stats-json` writes it for scripts and CI.

use crate::accel::AccelMemory;
use crate::files::format_bytes;
use crate::footprint::MeshMemory;
use crate::render::{RenderStats, Timings};
use serde::Serialize;

/// What one run rendered.
#[derive(Clone, Debug, Serialize)]
pub struct RunSetup {
    /// Scene file.
    pub scene: String,
    /// Backend name.
    pub backend: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Worker threads.
    pub threads: usize,
    /// A one-line summary of the render settings.
    pub settings: String,
}

/// Wall seconds of a run's phases.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct PhaseTimes {
    /// Loading the scene.
    pub load_s: f64,
    /// Building the acceleration structure.
    pub build_s: f64,
    /// Rendering.
    pub render_s: f64,
    /// Writing the image.
    pub write_s: f64,
}

/// The profile of one run. Serialised flat: the setup's and the phases' fields sit beside the
/// others (`scene`, `width`, `load_s`, ...).
#[derive(Clone, Debug, Serialize)]
pub struct RunProfile {
    /// What was rendered.
    #[serde(flatten)]
    pub setup: RunSetup,
    /// Wall seconds of each phase.
    #[serde(flatten)]
    pub phases: PhaseTimes,
    /// Thread-seconds inside the backend for camera rays.
    pub intersect_primary_s: f64,
    /// Thread-seconds inside the backend for shadow rays.
    pub intersect_shadow_s: f64,
    /// Thread-seconds inside the backend for reflected and refracted rays.
    pub intersect_secondary_s: f64,
    /// Thread-seconds in tiles outside the backend (lighting, textures, sampling, ray setup).
    pub shade_s: f64,
    /// Of which: making camera rays.
    pub camera_rays_s: f64,
    /// Of which: what camera rays that miss see.
    pub background_s: f64,
    /// Of which: shading hits (and sampling decisions).
    pub shade_hits_s: f64,
    /// Of which: writing pixels into the film.
    pub film_s: f64,
    /// Rays traced per wall second of rendering, in millions.
    pub mrays_per_s: f64,
    /// Cost of one clock read (ns), measured on this machine at start-up.
    pub timer_read_ns: f64,
    /// Estimated thread-seconds the profiling's own clock reads cost.
    pub timer_overhead_s: f64,
    /// That estimate as a fraction of all tile thread-time.
    pub timer_overhead_fraction: f64,
    /// Counts of rays and of work done and skipped.
    pub stats: RenderStats,
    /// What the scene's meshes take, by kind.
    pub mesh_memory: MeshMemory,
    /// What the acceleration structure holds (Embree's count), if the backend counts.
    pub accel_memory: Option<AccelMemory>,
}

fn seconds(ns: u64) -> f64 {
    ns as f64 * 1e-9
}

impl RunProfile {
    /// Fills the derived figures from the render's statistics.
    pub fn new(setup: RunSetup, phases: PhaseTimes, stats: RenderStats, timer_read_ns: f64) -> RunProfile {
        let render_s = phases.render_s;
        let t: &Timings = &stats.timings;
        let overhead = t.overhead_ns(timer_read_ns);
        RunProfile {
            setup,
            phases,
            intersect_primary_s: seconds(t.intersect_primary_ns),
            intersect_shadow_s: seconds(t.intersect_shadow_ns),
            intersect_secondary_s: seconds(t.intersect_secondary_ns),
            shade_s: seconds(t.shade_ns()),
            camera_rays_s: seconds(t.camera_rays_ns),
            background_s: seconds(t.background_ns),
            shade_hits_s: seconds(t.shade_hits_ns()),
            film_s: seconds(t.film_ns),
            mrays_per_s: if render_s > 0.0 {
                stats.total_rays() as f64 / render_s * 1e-6
            } else {
                0.0
            },
            timer_read_ns,
            timer_overhead_s: overhead * 1e-9,
            timer_overhead_fraction: if t.tiles_ns > 0 {
                overhead / t.tiles_ns as f64
            } else {
                0.0
            },
            stats,
            mesh_memory: MeshMemory::default(),
            accel_memory: None,
        }
    }

    /// The memory line of the report.
    fn memory_line(&self) -> String {
        let mesh = &self.mesh_memory;
        let accel = match self.accel_memory {
            Some(a) => format!(
                "{} BVH {} ({:.1} B/triangle; {} at the build's peak)",
                self.setup.backend,
                format_bytes(a.current),
                mesh.per_triangle(a.current),
                format_bytes(a.peak)
            ),
            None => format!("{} BVH not counted", self.setup.backend),
        };
        format!("memory: mesh {}, {accel}", mesh.describe())
    }

    /// The human-readable report.
    pub fn report(&self) -> String {
        let tiles = seconds(self.stats.timings.tiles_ns).max(1e-12);
        let share = |s: f64| 100.0 * s / tiles;
        let s = &self.stats;
        format!(
            "time: load {:.3} s, build {:.3} s, render {:.3} s, write {:.3} s ({}x{}, {}, {} threads)\n\
             render thread-time {:.3} s: intersect {:.3} s ({:.1}%: primary {:.3} s, shadow {:.3} s, secondary {:.3} s), shade {:.3} s ({:.1}%)\n\
             shade split: camera rays {:.3} s, background {:.3} s, hits {:.3} s, film writes {:.3} s\n\
             throughput: {:.2} Mrays/s ({} rays: {:.2} per pixel)\n\
             profiling overhead: {} clock reads x {:.1} ns = {:.4} s thread-time ({:.2}% of the render, estimated)\n\
             {}\n\
             {}",
            self.phases.load_s,
            self.phases.build_s,
            self.phases.render_s,
            self.phases.write_s,
            self.setup.width,
            self.setup.height,
            self.setup.backend,
            self.setup.threads,
            tiles,
            self.intersect_primary_s + self.intersect_shadow_s + self.intersect_secondary_s,
            share(self.intersect_primary_s + self.intersect_shadow_s + self.intersect_secondary_s),
            self.intersect_primary_s,
            self.intersect_shadow_s,
            self.intersect_secondary_s,
            self.shade_s,
            share(self.shade_s),
            self.camera_rays_s,
            self.background_s,
            self.shade_hits_s,
            self.film_s,
            self.mrays_per_s,
            s.total_rays(),
            s.total_rays() as f64 / (f64::from(self.setup.width) * f64::from(self.setup.height)).max(1.0),
            s.timings.timer_reads,
            self.timer_read_ns,
            self.timer_overhead_s,
            100.0 * self.timer_overhead_fraction,
            self.memory_line(),
            s.report()
        )
    }
}
