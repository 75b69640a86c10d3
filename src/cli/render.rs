//! `rayme render`.

use super::args::{
    apply_camera_overrides, load_camera_list, load_lit_scene, whitted_settings, CameraArgs, ImageArgs, ShadingArgs,
};
use super::print_stdout;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayme::accel::{Accel, Backend, BuildOptions, BuildQuality};
use rayme::atomic_write::PendingOutput;
use rayme::camera::CameraSpec;
use rayme::error::{Error, Result};
use rayme::partial::PartialFilm;
use rayme::profile::{PhaseTimes, RunProfile, RunSetup};
use rayme::render::progressive::Progress;
use rayme::render::timer_read_cost_ns;
use rayme::render::TileShare;
use rayme::Renderer;
use rayme::Scene;
use std::path::PathBuf;
use std::time::Instant;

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
    /// With a list of cameras, render only frames K, K+N, K+2N... (0 <= K < N), e.g. one share
    /// per job-array task.
    #[arg(long, value_name = "K/N")]
    pub frames: Option<TileShare>,
    #[command(flatten)]
    pub image: ImageArgs,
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
    /// Write the image every SECONDS while rendering: a quick preview first, then the final
    /// tiles as they land (with --spp N, the whole image as its samples accumulate: 1, 2, 4…
    /// per pixel, doubling up to 8 or a sixteenth of N a pass), until the final image (equal
    /// to a one-pass render); on Ctrl-C, the best image so far.
    #[arg(long, value_name = "SECONDS")]
    pub progressive: Option<f64>,
    /// Denoise the finished image with Intel Open Image Denoise, guided by the albedo and
    /// normal of what each pixel sees (builds with the `denoise` feature; see
    /// scripts/install-oidn). The image is then no longer the exact render.
    #[arg(long)]
    pub denoise: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Shares of the tiles a progressive render lands its final image in (a fixed sample count
/// accumulates its samples instead: [`rayme::render::sample_passes`]).
const PROGRESSIVE_PASSES: u32 = 16;

/// Checks the options that do not need the scene: the output's kind, threads, depth, backend
/// and progressive interval (the library checks some of these too; the command names its flags).
fn check_options(args: &RenderArgs) -> Result<Backend> {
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
    args.image.check()?;
    if args.denoise {
        rayme::denoise::require()?;
        if args.tiles.is_some() {
            return Err(Error::Invalid(
                "--denoise needs the whole image: it cannot denoise one share of --tiles".into(),
            ));
        }
    }
    if args
        .shading
        .ambient_occlusion
        .is_some_and(|d| !(d > 0.0 && d.is_finite()))
    {
        return Err(Error::Invalid("--ambient-occlusion must be a positive distance".into()));
    }
    let max_samples = rayme::render::light_samples::MAX_LIGHT_SAMPLES;
    if args
        .shading
        .light_samples
        .is_some_and(|n| !(1..=max_samples).contains(&n))
    {
        return Err(Error::Invalid(format!("--light-samples must be in 1..={max_samples}")));
    }
    let max_glossy = rayme::render::glossy::MAX_GLOSSY_SAMPLES;
    if args.shading.glossy_samples > max_glossy {
        return Err(Error::Invalid(format!("--glossy-samples must be in 0..={max_glossy}")));
    }
    let max_spp = rayme::render::sampling::MAX_SAMPLES_PER_PIXEL;
    if args.shading.spp.is_some_and(|n| !(1..=max_spp).contains(&n)) {
        return Err(Error::Invalid(format!("--spp must be in 1..={max_spp}")));
    }
    if args.shading.max_depth > rayme::render::MAX_DEPTH {
        return Err(Error::Invalid(format!(
            "--max-depth {} is above the limit of {}",
            args.shading.max_depth,
            rayme::render::MAX_DEPTH
        )));
    }
    let backend = args.image.backend();
    if !backend.is_available() {
        return Err(Error::Invalid(format!(
            "backend {backend} is not in this build; run scripts/install-embree and rebuild, or use --backend bvh"
        )));
    }
    if let Some(seconds) = args.progressive {
        if !(seconds.is_finite() && seconds >= 0.0) || args.tiles.is_some() {
            return Err(Error::Invalid(format!(
                "--progressive {seconds}: needs a finite interval of 0 seconds or more, and no --tiles"
            )));
        }
    }
    Ok(backend)
}

/// The frames this process renders: the cameras of `--camera` (one per frame; `None` for the
/// scene's own camera) and the indices `--frames` gives it.
struct FramePlan {
    cameras: Option<Vec<CameraSpec>>,
    count: usize,
    mine: Vec<usize>,
}

fn plan_frames(args: &RenderArgs) -> Result<FramePlan> {
    let cameras = load_camera_list(&args.camera)?;
    let count = cameras.as_ref().map_or(1, Vec::len);
    let mine: Vec<usize> = (0..count)
        .filter(|&i| args.frames.is_none_or(|share| share.holds(i)))
        .collect();
    if count > 1 && args.save_camera.is_some() {
        return Err(Error::Invalid(
            "--save-camera saves one camera; the --camera list has several".into(),
        ));
    }
    if mine.is_empty() {
        return Err(Error::Invalid(format!(
            "--frames {}: no frame of the {count} cameras falls in this share",
            args.frames.map(|f| f.to_string()).unwrap_or_default()
        )));
    }
    Ok(FramePlan { cameras, count, mine })
}

/// Writes the profiles of the frames to `--stats-json`: one object, or a list for several.
fn write_profiles(pending: PendingOutput, runs: &[RunProfile]) -> Result<()> {
    let text = if runs.len() == 1 {
        serde_json::to_string_pretty(&runs[0])
    } else {
        serde_json::to_string_pretty(runs)
    }
    .expect("profile serialises");
    pending.commit_bytes(text.as_bytes())
}

pub fn render(args: RenderArgs) -> Result<()> {
    let backend = check_options(&args)?;
    let plan = plan_frames(&args)?;
    // Reserve every output first: an unwritable path fails before any work.
    let outputs: Vec<PathBuf> = if plan.count > 1 {
        plan.mine.iter().map(|&i| frame_path(&args.output, i)).collect()
    } else {
        vec![args.output.clone()]
    };
    let pending = outputs
        .iter()
        .map(|p| PendingOutput::create(p))
        .collect::<Result<Vec<_>>>()?;
    let pending_stats = args.stats_json.as_deref().map(PendingOutput::create).transpose()?;
    let profile = args.stats || pending_stats.is_some();
    // Measured before any work so the render's own threads do not disturb it.
    let timer_read_ns = if profile { timer_read_cost_ns() } else { 0.0 };
    let start = Instant::now();
    let scene = load_lit_scene(&args.scene, &args.shading, args.quiet)?;
    let options = build_options(&args, &scene, backend, plan.count);
    args.shading
        .files
        .check_footprint(&scene, backend, &options, args.image.width, args.image.height)?;
    let load_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let accel = Accel::build_with(&scene, backend, options)?;
    let build_s = start.elapsed().as_secs_f64();
    let interrupt = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    if args.progressive.is_some() {
        let flag = interrupt.clone();
        ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed))
            .map_err(|e| Error::Invalid(format!("cannot catch Ctrl-C: {e}")))?;
    }
    let frame = FrameContext {
        args: &args,
        scene: &scene,
        accel: &accel,
        backend,
        build: options,
        profile,
        interrupt: &interrupt,
    };
    let mut runs = Vec::new();
    for ((&index, output), pending) in plan.mine.iter().zip(&outputs).zip(pending) {
        let base = plan.cameras.as_ref().map_or(scene.default_camera(), |l| l[index]);
        let camera = apply_camera_overrides(&args.camera, base)?;
        let done = frame.render(camera, output, pending)?;
        if !profile {
            continue;
        }
        let setup = RunSetup {
            scene: args.scene.display().to_string(),
            backend: backend.to_string(),
            width: args.image.width,
            height: args.image.height,
            threads: done.threads,
            settings: done.settings,
        };
        let phases = PhaseTimes {
            load_s,
            build_s,
            render_s: done.render_s,
            write_s: done.write_s,
        };
        let mut run = RunProfile::new(setup, phases, done.stats, timer_read_ns);
        run.mesh_memory = rayme::footprint::MeshMemory::of(&scene);
        run.accel_memory = accel.memory();
        if plan.count > 1 {
            run.setup.settings = format!("frame {index}: {}", run.setup.settings);
        }
        if args.stats {
            print_stdout(&run.report());
        }
        runs.push(run);
    }
    match pending_stats {
        Some(pending) => write_profiles(pending, &runs),
        None => Ok(()),
    }
}

/// The output of frame `index` of several: `%d`/`%04d`-style patterns in the name are replaced
/// by the number, else `-NNNN` is added before the extension (`out.png` → `out-0003.png`).
pub fn frame_path(output: &std::path::Path, index: usize) -> PathBuf {
    let name = output
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let replaced = if let Some(at) = name.find('%') {
        let rest = &name[at + 1..];
        let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
        rest[digits.len()..].strip_prefix('d').map(|tail| {
            let width: usize = digits.parse().unwrap_or(0);
            format!("{}{index:0width$}{tail}", &name[..at])
        })
    } else {
        None
    };
    let name = replaced.unwrap_or_else(|| {
        let stem = output
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        match output.extension() {
            Some(ext) => format!("{stem}-{index:04}.{}", ext.to_string_lossy()),
            None => format!("{stem}-{index:04}"),
        }
    });
    output.with_file_name(name)
}

/// One rendered frame: its statistics, seconds rendering and writing, threads and a
/// settings line.
struct FrameOutcome {
    stats: rayme::render::RenderStats,
    render_s: f64,
    write_s: f64,
    threads: usize,
    settings: String,
}

/// What every frame of one `rayme render` shares.
struct FrameContext<'a> {
    args: &'a RenderArgs,
    scene: &'a Scene,
    accel: &'a Accel<'a>,
    backend: Backend,
    /// How `accel` was built (a split render's parts must agree on it).
    build: BuildOptions,
    profile: bool,
    interrupt: &'a std::sync::atomic::AtomicBool,
}

/// The anti-aliasing a render takes: `--aa` or `--spp`, else adaptive.
fn anti_aliasing(args: &RenderArgs) -> rayme::render::AntiAliasing {
    args.shading.anti_aliasing_or(rayme::render::AntiAliasing::Adaptive)
}

/// The build options for `frames` frames of `scene` on `backend`: every frame and tile of the whole job
/// counts, so that every part of a split render builds alike; a progressive render has no
/// bound. Says so when rayme's choice is a low-quality BVH.
fn build_options(args: &RenderArgs, scene: &Scene, backend: Backend, frames: usize) -> BuildOptions {
    let aa = anti_aliasing(args);
    let samples = args
        .progressive
        .is_none()
        .then(|| args.image.camera_samples(aa, frames));
    // As built, so that the notice, the stats and the part fingerprint describe it.
    let options = args.image.build_options(scene, samples).on(backend);
    if args.image.build_quality.is_none() && options.quality == BuildQuality::Low && !args.quiet {
        eprintln!(
            "rayme: {} unique triangles for {} camera samples: building a low-quality{} BVH, \
             which saves more build time than its slower rays cost (--build-quality medium for faster rays)",
            scene.unique_triangle_count(),
            samples.unwrap_or_default(),
            if options.compact { ", compact" } else { "" }
        );
    }
    options
}

/// The tile progress bar on stderr (hidden under `--quiet`).
fn progress_bar(quiet: bool) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} rendering [{bar:40}] {pos}/{len} tiles {elapsed_precise} eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar
}

impl<'a> FrameContext<'a> {
    /// The renderer of one frame with `camera`, checked.
    fn renderer(&self, camera: CameraSpec) -> Result<Renderer<'a>> {
        let args = self.args;
        let aa = anti_aliasing(args);
        let mut renderer = Renderer::new(self.scene, self.accel)
            .resolution(args.image.width, args.image.height)
            .camera(camera)
            .with_settings(whitted_settings(&args.shading, aa))
            .anti_aliasing(aa)
            .aa_threshold(args.shading.aa_threshold)
            .profile(self.profile);
        if let Some(t) = args.image.threads {
            renderer = renderer.threads(t);
        }
        if let Some(share) = args.tiles {
            renderer = renderer.share(share);
        }
        if args.progressive.is_some() {
            renderer = renderer.interrupt_flag(self.interrupt);
        }
        renderer.validate()?;
        Ok(renderer)
    }

    /// Renders one frame with `camera` and writes it to `pending` (reserved for `output`).
    fn render(&self, camera: CameraSpec, output: &std::path::Path, pending: PendingOutput) -> Result<FrameOutcome> {
        let args = self.args;
        let renderer = self.renderer(camera)?;
        let bar = progress_bar(args.quiet);
        let on_progress = |done: usize, total: usize| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        };
        let renderer = renderer.progress(&on_progress);
        let start = Instant::now();
        let (mut film, stats, progress) = match args.progressive {
            None => {
                let (film, stats) = renderer.render_with_stats()?;
                (film, stats, Progress::Complete)
            }
            Some(seconds) => {
                let interval = std::time::Duration::from_secs_f64(seconds);
                let mut last: Option<Instant> = None;
                renderer.render_progressive(PROGRESSIVE_PASSES, |film, done, passes| {
                    if done < passes && last.is_none_or(|t| t.elapsed() >= interval) {
                        rayme::image_io::write_film(film, PendingOutput::create(output)?)?;
                        last = Some(Instant::now());
                        if !args.quiet {
                            bar.suspend(|| {
                                eprintln!(
                                    "rayme: progressive: wrote {} ({done}/{passes} final passes)",
                                    output.display()
                                )
                            });
                        }
                    }
                    Ok(())
                })?
            }
        };
        bar.finish_and_clear();
        if args.denoise && progress == Progress::Complete {
            let start = Instant::now();
            rayme::denoise::denoise(&mut film, &renderer.guides()?)?;
            if !args.quiet {
                eprintln!(
                    "rayme: denoised with Open Image Denoise (albedo and normal guides) in {:.2} s",
                    start.elapsed().as_secs_f64()
                );
            }
        }
        let render_s = start.elapsed().as_secs_f64();
        let start = Instant::now();
        match args.tiles {
            Some(share) => {
                let settings = renderer.fingerprint(self.build);
                pending.commit_bytes(&PartialFilm::from_film(&film, share, &settings).to_bytes())?;
            }
            None => rayme::image_io::write_film(&film, pending)?,
        }
        if let Progress::Interrupted { done, passes } = progress {
            return Err(Error::Interrupted(format!(
                "wrote the best image so far to {} ({done} of {passes} final passes)",
                output.display()
            )));
        }
        let write_s = start.elapsed().as_secs_f64();
        if let Some(path) = &args.save_camera {
            camera.save(path)?;
        }
        if !args.quiet {
            eprintln!(
                "rayme: wrote {} ({}x{}, {})",
                output.display(),
                args.image.width,
                args.image.height,
                self.backend
            );
        }
        let s = renderer.settings();
        let settings = format!(
            "aa {}, max depth {}, min contribution {}, {}, {} BVH{}",
            anti_aliasing(args),
            s.max_depth,
            s.min_contribution,
            s.skip,
            self.build.quality,
            if self.build.compact { " (compact)" } else { "" }
        );
        Ok(FrameOutcome {
            stats,
            render_s,
            write_s,
            threads: renderer.thread_count(),
            settings,
        })
    }
}
