//! `rayme render`.

use super::args::{load_lit_scene, resolve_camera, whitted_settings, CameraArgs, ShadingArgs};
use super::print_stdout;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayme::accel::{Accel, Backend, BuildOptions, BuildQuality};
use rayme::camera::CameraSpec;
use rayme::error::{Error, Result};
use rayme::output::PendingOutput;
use rayme::partial::{PartialFilm, TileShare};
use rayme::profile::RunProfile;
use rayme::render::timer_read_cost_ns;
use rayme::render::WhittedSettings;
use rayme::Renderer;
use rayme::Scene;
use std::path::PathBuf;
use std::time::Instant;

/// Everything that decides a render's pixels, so that `rayme merge` refuses shares of
/// different renders: the scene's file name and size (paths differ between machines),
/// its lights (a hash: they may come from options), resolution, camera, backend and build
/// options, integrator settings and AA.
fn render_fingerprint(
    args: &RenderArgs,
    scene: &Scene,
    backend: Backend,
    camera: &CameraSpec,
    settings: &WhittedSettings,
) -> String {
    use std::hash::{Hash, Hasher};
    let name = args
        .scene
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let size = std::fs::metadata(&args.scene).map(|m| m.len()).unwrap_or(0);
    let mut lights = std::collections::hash_map::DefaultHasher::new();
    format!("{:?}", scene.lights).hash(&mut lights);
    format!(
        "scene {name} ({size} bytes) lights {:016x}, {}x{}, {camera:?}, {backend} {} robust {}, {settings:?}, aa {} threshold {}",
        lights.finish(),
        args.width,
        args.height,
        args.build_quality,
        args.robust,
        args.shading.anti_aliasing(),
        args.shading.aa_threshold
    )
}

#[derive(Args)]
pub struct RenderArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Output image (.png or .exr), or with --tiles a partial render (.rpart).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// Render only share K of N of the image's tiles (0 <= K < N; every N-th tile from tile K)
    /// into a partial file (.rpart) that `rayme merge` assembles.
    #[arg(long, value_name = "K/N")]
    pub tiles: Option<TileShare>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// Intersection backend: embree or bvh (default: embree when built in).
    #[arg(long)]
    pub backend: Option<Backend>,
    /// Worker threads (default: all cores); the image does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// BVH build quality: low, medium or high (slower build, faster tracing).
    #[arg(long, default_value_t = BuildQuality::Medium)]
    pub build_quality: BuildQuality,
    /// Embree robust mode: watertight triangle tests (no ray slips between triangles sharing an
    /// edge), about 20-30% slower. The bvh backend is always watertight.
    #[arg(long)]
    pub robust: bool,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Write the camera used to this JSON file (reusable with --camera).
    #[arg(long, value_name = "FILE")]
    pub save_camera: Option<PathBuf>,
    #[command(flatten)]
    pub shading: ShadingArgs,
    /// Print where the time went (load, build, intersection by ray kind, shading) and what the
    /// render did and skipped, after writing the image.
    #[arg(long)]
    pub stats: bool,
    /// Write the same statistics as JSON to this file (implies profiling).
    #[arg(long, value_name = "FILE")]
    pub stats_json: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn render(args: RenderArgs) -> Result<()> {
    let is_part = args.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("rpart"));
    match (args.tiles, is_part) {
        (Some(_), false) => {
            return Err(Error::Invalid(format!(
                "{}: --tiles writes a partial render; name it .rpart",
                args.output.display()
            )))
        }
        (None, true) => {
            return Err(Error::Invalid(format!(
                "{}: .rpart files hold one share of a render; add --tiles K/N",
                args.output.display()
            )))
        }
        (None, false) => {
            rayme::image_io::ImageFormat::from_path(&args.output)?;
        }
        (Some(_), true) => {}
    }
    let backend = args.backend.unwrap_or_else(Backend::default_available);
    if !backend.is_available() {
        return Err(Error::Invalid(format!(
            "backend {backend} is not in this build; run scripts/install-embree and rebuild, or use --backend bvh"
        )));
    }
    // Reserve the output first: an unwritable path fails before any work.
    let pending = PendingOutput::create(&args.output)?;
    let pending_stats = args.stats_json.as_deref().map(PendingOutput::create).transpose()?;
    let profile = args.stats || pending_stats.is_some();
    // Measured before any work so the render's own threads do not disturb it.
    let timer_read_ns = if profile { timer_read_cost_ns() } else { 0.0 };
    let start = Instant::now();
    let scene = load_lit_scene(&args.scene, &args.shading, args.quiet)?;
    let load_s = start.elapsed().as_secs_f64();
    let default_camera = scene
        .cameras
        .first()
        .copied()
        .unwrap_or_else(|| CameraSpec::framing(&scene.bounds()));
    let camera = resolve_camera(&args.camera, default_camera)?;
    let options = BuildOptions {
        quality: args.build_quality,
        robust: args.robust,
    };
    let start = Instant::now();
    let accel = Accel::build_with(&scene, backend, options)?;
    let build_s = start.elapsed().as_secs_f64();
    let mut renderer = Renderer::new(&scene, &accel)
        .resolution(args.width, args.height)
        .camera(camera)
        .settings(whitted_settings(&args.shading))
        .anti_aliasing(args.shading.anti_aliasing())
        .aa_threshold(args.shading.aa_threshold)
        .profile(profile);
    if let Some(t) = args.threads {
        renderer = renderer.threads(t);
    }
    if let Some(share) = args.tiles {
        renderer = renderer.share(share);
    }
    renderer.validate()?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} rendering [{bar:40}] {pos}/{len} tiles {elapsed_precise} eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let on_progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let renderer = renderer.progress(&on_progress);
    let start = Instant::now();
    let (film, stats) = renderer.render_with_stats()?;
    let render_s = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let start = Instant::now();
    match args.tiles {
        Some(share) => {
            let settings = render_fingerprint(&args, &scene, backend, &camera, renderer.settings_ref());
            pending.commit_bytes(&PartialFilm::from_film(&film, share, &settings).to_bytes())?;
        }
        None => rayme::image_io::write_film(&film, pending)?,
    }
    let write_s = start.elapsed().as_secs_f64();
    if let Some(path) = &args.save_camera {
        camera.save(path)?;
    }
    if !args.quiet {
        eprintln!(
            "rayme: wrote {} ({}x{}, {backend})",
            args.output.display(),
            args.width,
            args.height
        );
    }
    if profile {
        let s = &args.shading;
        let settings = format!(
            "aa {}, max depth {}, min contribution {}, {}",
            s.anti_aliasing(),
            renderer.settings_ref().max_depth,
            renderer.settings_ref().min_contribution,
            renderer.settings_ref().skip
        );
        let run = RunProfile::new(
            args.scene.display().to_string(),
            backend.to_string(),
            (args.width, args.height),
            renderer.thread_count(),
            settings,
            (load_s, build_s, render_s, write_s),
            stats,
            timer_read_ns,
        );
        if args.stats {
            print_stdout(&run.report());
        }
        if let Some(pending) = pending_stats {
            let text = serde_json::to_string_pretty(&run).expect("profile serialises");
            pending.commit_bytes(text.as_bytes())?;
        }
    }
    Ok(())
}
