//! The `rayme` command line: render, info, bench.
#![forbid(unsafe_code)]

use clap::{Args, Parser, Subcommand};
use glam::Vec3;
use indicatif::{ProgressBar, ProgressStyle};
use rayme::accel::{embree_origin, Accel, Backend, BuildOptions, BuildQuality};
use rayme::camera::CameraSpec;
use rayme::error::{Error, Result};
use rayme::load::settings::Settings;
use rayme::load::{load_scene_with, LoadOptions};
use rayme::output::PendingOutput;
use rayme::render::optics::FresnelModel;
use rayme::render::{AntiAliasing, WhittedSettings};
use rayme::scene::{Light, LightKind, Scene};
use rayme::texture::Filter;
use rayme::{load_scene, Renderer};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "rayme",
    version,
    about = "A fast, accurate Whitted-style ray tracer (Embree 4 or a pure-Rust BVH)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (.obj, .gltf, .glb) to an image.
    Render(RenderArgs),
    /// Print a scene's triangle, instance, material and light counts, its bounds, and the
    /// backends this build has.
    Info {
        /// Scene file.
        scene: PathBuf,
    },
    /// Measure BVH build time and ray throughput (primary, shadow, cosine-random rays).
    Bench(BenchArgs),
}

#[derive(Args)]
struct CameraArgs {
    /// Camera file (JSON with eye, target, up, vfov_deg), e.g. a saved camera.
    #[arg(long, value_name = "FILE")]
    camera: Option<PathBuf>,
    /// Eye position "x,y,z" (overrides the camera file / scene camera).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    eye: Option<Vec3>,
    /// Point looked at "x,y,z".
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    target: Option<Vec3>,
    /// Up direction "x,y,z".
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    up: Option<Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long, value_name = "DEG")]
    vfov: Option<f32>,
}

#[derive(Args)]
struct ShadingArgs {
    /// Maximum recursion depth (camera rays are depth 0).
    #[arg(long, default_value_t = 5)]
    max_depth: u32,
    /// Secondary rays whose weight is below this are not traced.
    #[arg(long, default_value_t = 1.0 / 256.0)]
    min_contribution: f32,
    /// Anti-aliasing: none, 4, 8, 16 or adaptive.
    #[arg(long, default_value_t = AntiAliasing::None)]
    aa: AntiAliasing,
    /// Adaptive AA adds samples where the first 4 differ by more than this (0-1, display values).
    #[arg(long, default_value_t = 0.05)]
    aa_threshold: f32,
    /// Fresnel formula at dielectric interfaces: schlick or exact.
    #[arg(long, default_value_t = FresnelModel::Schlick)]
    fresnel: FresnelModel,
    /// Multiplies every reflection's strength.
    #[arg(long, default_value_t = 1.0)]
    reflection_scale: f32,
    /// Multiplies every refraction's strength.
    #[arg(long, default_value_t = 1.0)]
    refraction_scale: f32,
    /// Dim secondary rays' radiance by 1/(1 + K·distance), as the original method did (0 = off).
    #[arg(long, value_name = "K", default_value_t = 0.0)]
    secondary_falloff: f32,
    /// Texture filtering: nearest, bilinear or trilinear (mip-mapped, ray-cone footprint).
    #[arg(long, default_value_t = Filter::Trilinear)]
    texture_filter: Filter,
    /// Background colour "r,g,b" (linear).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    background: Option<Vec3>,
    /// Global ambient light "r,g,b" (OpenGL default 0.2,0.2,0.2).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    ambient: Option<Vec3>,
    /// Scene-settings JSON with lights (default: SCENE.rayme.json next to the scene, if any).
    #[arg(long, value_name = "FILE")]
    settings: Option<PathBuf>,
    /// Add a white point light at "x,y,z" (repeatable).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    point_light: Vec<Vec3>,
    /// Add a white directional light travelling along "dx,dy,dz" (repeatable).
    #[arg(long, value_name = "DX,DY,DZ", value_parser = parse_vec3, allow_hyphen_values = true)]
    directional_light: Vec<Vec3>,
    /// Crease angle in degrees for normals generated for meshes that have none.
    #[arg(long, value_name = "DEG", default_value_t = rayme::load::normals::DEFAULT_CREASE_ANGLE_DEG)]
    crease_angle: f32,
}

#[derive(Args)]
struct RenderArgs {
    /// Scene file.
    scene: PathBuf,
    /// Output image (.png).
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480)]
    height: u32,
    /// Intersection backend: embree or bvh (default: embree when built in).
    #[arg(long)]
    backend: Option<Backend>,
    /// Worker threads (default: all cores); the image does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// BVH build quality: low, medium or high (slower build, faster tracing).
    #[arg(long, default_value_t = BuildQuality::Medium)]
    build_quality: BuildQuality,
    /// Embree robust mode: watertight triangle tests (no ray slips between triangles sharing an
    /// edge), about 20-30% slower. The bvh backend is always watertight.
    #[arg(long)]
    robust: bool,
    #[command(flatten)]
    camera: CameraArgs,
    /// Write the camera used to this JSON file (reusable with --camera).
    #[arg(long, value_name = "FILE")]
    save_camera: Option<PathBuf>,
    #[command(flatten)]
    shading: ShadingArgs,
    /// Print render statistics (rays by kind, lights skipped, cut-offs) after writing the image.
    #[arg(long)]
    stats: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args)]
struct BenchArgs {
    /// Scene file.
    scene: PathBuf,
    /// View file: a camera file, optionally with "light": [x,y,z] for the shadow rays.
    #[arg(long, value_name = "FILE")]
    view: Option<PathBuf>,
    /// Image width.
    #[arg(long, default_value_t = 1920)]
    width: u32,
    /// Image height.
    #[arg(long, default_value_t = 1080)]
    height: u32,
    /// Timed samples per configuration (median reported).
    #[arg(long, default_value_t = 5)]
    reps: usize,
    /// Passes over the ray set per timed sample (time reported per pass).
    #[arg(long, default_value_t = 10)]
    inner: usize,
    /// Backends to measure (default: all this build has).
    #[arg(long, value_delimiter = ',')]
    backends: Vec<Backend>,
    /// BVH build quality: low, medium or high.
    #[arg(long, default_value_t = BuildQuality::Medium)]
    build_quality: BuildQuality,
    /// Embree robust (watertight) mode.
    #[arg(long)]
    robust: bool,
    /// Thread counts to measure, e.g. 1,2 (default: 1 and all cores).
    #[arg(long, value_delimiter = ',')]
    threads: Vec<usize>,
    /// Also write the results as JSON.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

fn parse_vec3(s: &str) -> std::result::Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>().map_err(|_| format!("{t:?} is not a number")))
        .collect::<std::result::Result<_, _>>()?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(Vec3::new(x, y, z)),
        [_, _, _] => Err("components must be finite".into()),
        _ => Err(format!("expected three comma-separated numbers, got {s:?}")),
    }
}

/// `writeln!` into a String.
macro_rules! outln {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*);
    }};
}

/// Prints to stdout; a closed pipe (`rayme info x | head`) is not an error worth a panic.
fn print_stdout(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn main() -> ExitCode {
    // A bug must still fail with one line, not a backtrace dump.
    // (Parser panics the loaders catch and report as errors stay quiet.)
    std::panic::set_hook(Box::new(|info| {
        if !rayme::load::is_catching_parser_panic() {
            eprintln!("rayme: internal error: {info}");
        }
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(args),
        Command::Info { scene } => info(&scene),
        Command::Bench(args) => bench(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rayme: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The camera from (in increasing priority) the scene / automatic framing, a camera file, and
/// individual flags.
fn resolve_camera(args: &CameraArgs, default: CameraSpec) -> Result<CameraSpec> {
    let mut cam = match &args.camera {
        Some(path) => CameraSpec::load(path)?,
        None => default,
    };
    cam.eye = args.eye.unwrap_or(cam.eye);
    cam.target = args.target.unwrap_or(cam.target);
    cam.up = args.up.unwrap_or(cam.up);
    cam.vfov_deg = args.vfov.unwrap_or(cam.vfov_deg);
    cam.validate().map_err(Error::Invalid)?;
    Ok(cam)
}

/// Loads the scene with the shading options' loader settings, lights and ambient light.
fn load_lit_scene(path: &Path, shading: &ShadingArgs, quiet: bool) -> Result<Scene> {
    if !(0.0..=180.0).contains(&shading.crease_angle) {
        return Err(Error::Invalid(format!(
            "--crease-angle {} is not in 0..180",
            shading.crease_angle
        )));
    }
    let mut scene = load_scene_with(
        path,
        &LoadOptions {
            crease_angle_deg: shading.crease_angle,
        },
    )?;
    let settings_path = shading.settings.clone().or_else(|| Settings::sibling_of(path));
    if let Some(p) = settings_path {
        Settings::load(&p)?.apply(&mut scene);
        if !quiet {
            eprintln!("rayme: lights from {}", p.display());
        }
    }
    for &position in &shading.point_light {
        scene.lights.push(Light {
            name: "cli point".into(),
            ..Light::point(position, Vec3::ONE)
        });
    }
    for &direction in &shading.directional_light {
        let direction = direction
            .try_normalize()
            .ok_or_else(|| Error::Invalid("--directional-light direction is zero".into()))?;
        scene.lights.push(Light {
            name: "cli directional".into(),
            kind: LightKind::Directional { direction },
            ..Light::point(Vec3::ZERO, Vec3::ONE)
        });
    }
    if let Some(a) = shading.ambient {
        if a.min_element() < 0.0 {
            return Err(Error::Invalid("--ambient must not be negative".into()));
        }
        scene.ambient = a;
    }
    for w in &scene.warnings {
        eprintln!("rayme: warning: {w}");
    }
    Ok(scene)
}

fn whitted_settings(s: &ShadingArgs) -> WhittedSettings {
    let defaults = WhittedSettings::default();
    WhittedSettings {
        max_depth: s.max_depth,
        min_contribution: s.min_contribution,
        fresnel: s.fresnel,
        reflection_scale: s.reflection_scale,
        refraction_scale: s.refraction_scale,
        secondary_falloff: s.secondary_falloff,
        texture_filter: s.texture_filter,
        background: s.background.unwrap_or(defaults.background),
    }
}

fn render(args: RenderArgs) -> Result<()> {
    rayme::image_io::ImageFormat::from_path(&args.output)?;
    let backend = args.backend.unwrap_or_else(Backend::default_available);
    if !backend.is_available() {
        return Err(Error::Invalid(format!(
            "backend {backend} is not in this build; run scripts/install-embree and rebuild, or use --backend bvh"
        )));
    }
    // Reserve the output first: an unwritable path fails before any work.
    let pending = PendingOutput::create(&args.output)?;
    let scene = load_lit_scene(&args.scene, &args.shading, args.quiet)?;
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
    let accel = Accel::build_with(&scene, backend, options)?;
    let mut renderer = Renderer::new(&scene, &accel)
        .resolution(args.width, args.height)
        .camera(camera)
        .settings(whitted_settings(&args.shading))
        .anti_aliasing(args.shading.aa)
        .aa_threshold(args.shading.aa_threshold);
    if let Some(t) = args.threads {
        renderer = renderer.threads(t);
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
    let (film, stats) = renderer.render_with_stats()?;
    bar.finish_and_clear();
    rayme::image_io::write_film(&film, pending)?;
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
    if args.stats {
        print_stdout(&stats.report());
    }
    Ok(())
}

fn info(path: &Path) -> Result<()> {
    let scene = load_scene(path)?;
    let mut out = String::new();
    let b = scene.bounds();
    let s = &scene.stats;
    outln!(out, "scene      {}", path.display());
    outln!(
        out,
        "meshes     {} ({} primitives)",
        scene.meshes.len(),
        scene.meshes.iter().map(|m| m.primitives.len()).sum::<usize>()
    );
    outln!(out, "instances  {}", scene.instances.len());
    outln!(
        out,
        "triangles  {} unique, {} instanced",
        scene.unique_triangle_count(),
        scene.instanced_triangle_count()
    );
    outln!(
        out,
        "faces      {} read, {} polygons triangulated, {} with <3 vertices skipped, {} zero-area skipped",
        s.faces_read,
        s.polygons_triangulated,
        s.skipped_short_faces,
        s.skipped_degenerate
    );
    outln!(out, "materials  {}", scene.materials.len());
    outln!(out, "lights     {}", scene.lights.len());
    outln!(out, "cameras    {}", scene.cameras.len());
    outln!(
        out,
        "bounds     ({:.4}, {:.4}, {:.4}) – ({:.4}, {:.4}, {:.4})",
        b.min.x,
        b.min.y,
        b.min.z,
        b.max.x,
        b.max.y,
        b.max.z
    );
    let backends: Vec<String> = Backend::available().iter().map(|b| b.to_string()).collect();
    outln!(
        out,
        "backends   {} (default {})",
        backends.join(", "),
        Backend::default_available()
    );
    if let Some(origin) = embree_origin() {
        outln!(out, "embree     {origin}");
    }
    print_stdout(&out);
    Ok(())
}

/// The optional `"light": [x, y, z]` of a view file.
fn view_light(path: &Path) -> Result<Option<Vec3>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::parse(path, format!("not JSON: {e}")))?;
    match value.get("light") {
        None => Ok(None),
        Some(l) => serde_json::from_value::<Vec3>(l.clone())
            .map(Some)
            .map_err(|e| Error::parse(path, format!("\"light\" is not [x, y, z]: {e}"))),
    }
}

fn bench(args: BenchArgs) -> Result<()> {
    let pending_json = args.json.as_deref().map(PendingOutput::create).transpose()?;
    let start = Instant::now();
    let scene = load_scene(&args.scene)?;
    let load_seconds = start.elapsed().as_secs_f64();
    let bounds = scene.bounds();
    let (camera, light) = match &args.view {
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
        width: args.width,
        height: args.height,
        backends,
        options: BuildOptions {
            quality: args.build_quality,
            robust: args.robust,
        },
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
