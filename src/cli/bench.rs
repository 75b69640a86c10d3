//! `rayme bench`: build time and ray throughput per backend and thread count.

use super::args::{load_lit_scene, whitted_settings, FileArgs, ShadingArgs};
use super::print_stdout;
use clap::Args;
use glam::Vec3;
use rayme::accel::Accel;
use rayme::accel::{Backend, BuildOptions, BuildQuality};
use rayme::atomic_write::PendingOutput;
use rayme::bench::frame::{self, FrameConfig, FrameVariant};
use rayme::camera::CameraSpec;
use rayme::error::{Error, Result};
use rayme::render::SkipWork;
use rayme::scene::{Light, Scene};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What every benchmark renders: a scene, a view and an image size.
#[derive(Args)]
pub struct BenchView {
    /// Scene file.
    pub scene: PathBuf,
    /// View file: a camera file, optionally with "light": [x,y,z] (the shadow rays' light; for
    /// renders, added as a white point light when the scene has no light otherwise).
    #[arg(long, value_name = "FILE")]
    pub view: Option<PathBuf>,
    /// Image width.
    #[arg(long, default_value_t = 1920)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 1080)]
    pub height: u32,
}

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub target: BenchView,
    /// Timed samples per configuration (median reported).
    #[arg(long, default_value_t = 5)]
    pub reps: usize,
    /// Passes over the ray set per timed sample (time reported per pass).
    #[arg(long, default_value_t = 10)]
    pub inner: usize,
    /// Backends to measure (default: all this build has).
    #[arg(long, value_delimiter = ',')]
    pub backends: Vec<Backend>,
    /// BVH build quality: low, medium or high.
    #[arg(long, default_value_t = BuildQuality::Medium)]
    pub build_quality: BuildQuality,
    /// Embree robust (watertight) mode.
    #[arg(long)]
    pub robust: bool,
    /// Thread counts to measure, e.g. 1,2 (default: 1 and all cores).
    #[arg(long, value_delimiter = ',')]
    pub threads: Vec<usize>,
    /// Also write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    #[command(flatten)]
    pub files: FileArgs,
}

/// The optional `"light": [x, y, z]` of a view file.
pub fn view_light(path: &Path) -> Result<Option<Vec3>> {
    let text = rayme::files::read_text(path, rayme::files::FileRole::View)?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::parse(path, format!("not JSON: {e}")))?;
    match value.get("light") {
        None => Ok(None),
        Some(l) => serde_json::from_value::<Vec3>(l.clone())
            .map(Some)
            .map_err(|e| Error::parse(path, format!("\"light\" is not [x, y, z]: {e}"))),
    }
}

/// The camera of `view` (or `default`), with the view's light added to `scene` as a white point
/// light when the scene has no light of its own.
pub fn apply_view(view: Option<&Path>, scene: &mut Scene, default: CameraSpec) -> Result<CameraSpec> {
    let Some(v) = view else {
        return Ok(default);
    };
    if let (Some(position), true) = (view_light(v)?, scene.lights.is_empty()) {
        scene.lights.push(Light {
            name: "view light".into(),
            ..Light::point(position, Vec3::ONE)
        });
    }
    CameraSpec::load(v)
}

pub fn bench(args: BenchArgs) -> Result<()> {
    let pending_json = args.json.as_deref().map(PendingOutput::create).transpose()?;
    let start = Instant::now();
    let scene = args.files.load_scene(&args.target.scene)?;
    let options = BuildOptions {
        quality: args.build_quality,
        robust: args.robust,
        ..BuildOptions::default()
    };
    args.files.check_footprint(
        &scene,
        Backend::default_available(),
        &options,
        args.target.width,
        args.target.height,
    )?;
    let load_seconds = start.elapsed().as_secs_f64();
    let bounds = scene.bounds();
    let (camera, light) = match &args.target.view {
        Some(v) => (CameraSpec::load(v)?, view_light(v)?),
        None => (CameraSpec::framing(&bounds), None),
    };
    let light = light.unwrap_or(bounds.center() + Vec3::Y * bounds.diagonal());
    let backends = if args.backends.is_empty() {
        Backend::available()
    } else {
        args.backends.clone()
    };
    let threads = if args.threads.is_empty() {
        let all = std::thread::available_parallelism().map_or(1, |n| n.get());
        if all > 1 {
            vec![1, all]
        } else {
            vec![1]
        }
    } else {
        args.threads.clone()
    };
    if threads.contains(&0) {
        return Err(Error::Invalid("thread counts must be at least 1".into()));
    }
    let config = rayme::bench::BenchConfig {
        camera,
        light,
        width: args.target.width,
        height: args.target.height,
        backends,
        options,
        thread_counts: threads,
        reps: args.reps,
        inner: args.inner,
    };
    let report = rayme::bench::run(&scene, load_seconds, &config)?;
    print_stdout(&report.table());
    if let Some(pending) = pending_json {
        let text = serde_json::to_string_pretty(&report).expect("report serialises");
        pending.commit_bytes(text.as_bytes())?;
    }
    Ok(())
}

/// `rayme bench-frame` arguments.
#[derive(Args)]
pub struct BenchFrameArgs {
    #[command(flatten)]
    pub target: BenchView,
    /// Timed frames per variant (median reported), after one warm-up each.
    #[arg(long, default_value_t = 5)]
    pub reps: usize,
    /// Backends to measure (default: all this build has).
    #[arg(long, value_delimiter = ',')]
    pub backends: Vec<Backend>,
    /// Variants per backend: plain, profiled, no-skip, or no-skip:LIST (LIST as --no-skip, with
    /// '+' between names).
    #[arg(long, value_delimiter = ',', default_value = "plain,profiled,no-skip")]
    pub variants: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// BVH build quality: low, medium or high (slower build, faster tracing).
    #[arg(long, default_value_t = BuildQuality::Medium)]
    pub build_quality: BuildQuality,
    #[command(flatten)]
    pub shading: ShadingArgs,
}

fn frame_variant(spec: &str, backend: Backend) -> Result<FrameVariant> {
    let (skip, profile) = match spec {
        "plain" => (SkipWork::ALL, false),
        "profiled" => (SkipWork::ALL, true),
        "no-skip" => (SkipWork::NONE, false),
        other => match other.strip_prefix("no-skip:") {
            Some(list) => (SkipWork::ALL.without(&list.replace('+', ","))?, false),
            None => {
                return Err(Error::Invalid(format!(
                    "unknown variant {other:?}; expected plain, profiled, no-skip or no-skip:LIST"
                )))
            }
        },
    };
    Ok(FrameVariant {
        name: spec.to_string(),
        backend,
        skip,
        profile,
    })
}

/// Renders one frame repeatedly per variant and prints the median times and their ratios.
pub fn bench_frame(args: BenchFrameArgs) -> Result<()> {
    let pending_json = args.json.as_deref().map(PendingOutput::create).transpose()?;
    let mut scene = load_lit_scene(&args.target.scene, &args.shading, true)?;
    let options = BuildOptions {
        quality: args.build_quality,
        ..BuildOptions::default()
    };
    args.shading.files.check_footprint(
        &scene,
        Backend::default_available(),
        &options,
        args.target.width,
        args.target.height,
    )?;
    let framing = CameraSpec::framing(&scene.bounds());
    let camera = apply_view(args.target.view.as_deref(), &mut scene, framing)?;
    let backends = if args.backends.is_empty() {
        Backend::available()
    } else {
        args.backends.clone()
    };
    let mut variants = Vec::new();
    for &b in &backends {
        for spec in &args.variants {
            variants.push(frame_variant(spec, b)?);
        }
    }
    let built: Vec<(Backend, Accel)> = backends
        .iter()
        .map(|&b| Ok((b, Accel::build_with(&scene, b, options)?)))
        .collect::<Result<_>>()?;
    let accels: Vec<(Backend, &Accel)> = built.iter().map(|(b, a)| (*b, a)).collect();
    let aa = args.shading.anti_aliasing_or(rayme::render::AntiAliasing::None);
    let config = FrameConfig {
        camera,
        width: args.target.width,
        height: args.target.height,
        settings: whitted_settings(&args.shading, aa),
        aa,
        aa_threshold: args.shading.aa_threshold,
        threads: args.threads,
        reps: args.reps,
    };
    let results = frame::run(&scene, &accels, &config, &variants)?;
    print_stdout(&frame::table(&results));
    if let Some(pending) = pending_json {
        let text = serde_json::to_string_pretty(&results).expect("results serialise");
        pending.commit_bytes(text.as_bytes())?;
    }
    Ok(())
}
