//! Whole-frame benchmark: the time to render one image after load and build, for several
//! variants (backend, work skipping, profiling) measured in alternating rounds so machine noise
//! hits every variant alike. Ratios between variants are what it is for. Frames render into a
//! film reused from frame to frame (steady state, as in a viewer or an animation).

use crate::accel::{Accel, Backend};
use crate::camera::CameraSpec;
use crate::error::Result;
use crate::render::{AntiAliasing, RenderStats, Renderer, SkipWork, WhittedSettings};
use crate::scene::Scene;
use serde::Serialize;
use std::time::Instant;

/// One way of rendering the frame.
#[derive(Clone, Debug)]
pub struct FrameVariant {
    /// Label in the report.
    pub name: String,
    /// Backend to trace with.
    pub backend: Backend,
    /// Work-skipping switches.
    pub skip: SkipWork,
    /// Whether backend calls are timed.
    pub profile: bool,
}

/// The frame every variant renders.
#[derive(Clone, Debug)]
pub struct FrameConfig {
    /// Camera.
    pub camera: CameraSpec,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Integrator parameters (each variant overrides `skip`).
    pub settings: WhittedSettings,
    /// Anti-aliasing.
    pub aa: AntiAliasing,
    /// Adaptive AA threshold.
    pub aa_threshold: f32,
    /// Worker threads (all cores when `None`).
    pub threads: Option<usize>,
    /// Timed renders per variant (after one untimed warm-up).
    pub reps: usize,
}

/// One variant's timings.
#[derive(Clone, Debug, Serialize)]
pub struct FrameResult {
    /// Variant label.
    pub name: String,
    /// Backend name.
    pub backend: String,
    /// Median frame time in milliseconds.
    pub median_ms: f64,
    /// Fastest frame.
    pub min_ms: f64,
    /// Slowest frame.
    pub max_ms: f64,
    /// Rays per frame.
    pub rays: u64,
    /// Rays per second at the median time, in millions.
    pub mrays_per_s: f64,
    /// Statistics of the last frame.
    pub stats: RenderStats,
}

/// Renders the frame with every variant, `config.reps` times each in alternating rounds.
/// `accels` holds one built structure per backend the variants use.
pub fn run(
    scene: &Scene,
    accels: &[(Backend, &Accel)],
    config: &FrameConfig,
    variants: &[FrameVariant],
) -> Result<Vec<FrameResult>> {
    let accel_for = |b: Backend| {
        accels
            .iter()
            .find(|(k, _)| *k == b)
            .map(|(_, a)| *a)
            .ok_or_else(|| crate::Error::Invalid(format!("bench-frame: backend {b} was not built")))
    };
    let films: Vec<std::cell::RefCell<crate::Film>> = variants
        .iter()
        .map(|_| std::cell::RefCell::new(crate::Film::new(config.width, config.height)))
        .collect();
    let render = |index: usize, v: &FrameVariant| -> Result<(f64, RenderStats)> {
        let mut r = Renderer::new(scene, accel_for(v.backend)?)
            .camera(config.camera)
            .resolution(config.width, config.height)
            .with_settings(config.settings)
            .anti_aliasing(config.aa)
            .aa_threshold(config.aa_threshold)
            .skip(v.skip)
            .profile(v.profile);
        if let Some(t) = config.threads {
            r = r.threads(t);
        }
        // One film per variant, reused from frame to frame as a viewer would (the first,
        // untimed frame pays for faulting its pages in).
        let mut film = films[index].borrow_mut();
        let start = Instant::now();
        let stats = r.render_into(&mut film)?;
        Ok((start.elapsed().as_secs_f64() * 1e3, stats))
    };
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut last: Vec<RenderStats> = vec![RenderStats::default(); variants.len()];
    for (i, v) in variants.iter().enumerate() {
        render(i, v)?; // warm-up: page in the structures and the film, start the caches
    }
    for _ in 0..config.reps.max(1) {
        for (i, v) in variants.iter().enumerate() {
            let (ms, stats) = render(i, v)?;
            times[i].push(ms);
            last[i] = stats;
        }
    }
    Ok(variants
        .iter()
        .zip(times)
        .zip(last)
        .map(|((v, mut t), stats)| {
            t.sort_by(f64::total_cmp);
            let median = t[t.len() / 2];
            let rays = stats.total_rays();
            FrameResult {
                name: v.name.clone(),
                backend: v.backend.to_string(),
                median_ms: median,
                min_ms: t[0],
                max_ms: t[t.len() - 1],
                rays,
                mrays_per_s: rays as f64 / (median * 1e-3) * 1e-6,
                stats,
            }
        })
        .collect())
}

/// The results as a Markdown table, each time also as a ratio to the first variant's.
pub fn table(results: &[FrameResult]) -> String {
    let mut out = String::from(
        "| variant | backend | median ms | min ms | max ms | rays | Mrays/s | time ÷ first |\n|---|---|---|---|---|---|---|---|\n",
    );
    let base = results.first().map_or(1.0, |r| r.median_ms);
    for r in results {
        out += &format!(
            "| {} | {} | {:.1} | {:.1} | {:.1} | {} | {:.2} | {:.3} |\n",
            r.name,
            r.backend,
            r.median_ms,
            r.min_ms,
            r.max_ms,
            r.rays,
            r.mrays_per_s,
            r.median_ms / base
        );
    }
    out
}
