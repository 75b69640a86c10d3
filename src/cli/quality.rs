//! `rayme bench-quality`: time against error for a sweep of settings, per scene.

use super::args::{load_lit_scene, ImageArgs, ShadingArgs};
use super::bench::apply_view;
use super::print_stdout;
use clap::Args;
use glam::Vec3;
use rayme::accel::Accel;
use rayme::atomic_write::PendingOutput;
use rayme::bench::{plot, quality};
use rayme::error::{Error, Result};
use std::path::{Path, PathBuf};

/// `rayme bench-quality` arguments.
#[derive(Args)]
pub struct QualityArgs {
    /// Scenes, each `SCENE` or `SCENE=VIEW` (a camera file, optionally with "light": [x,y,z]).
    #[arg(required = true)]
    pub scenes: Vec<String>,
    /// Directory for quality.csv, quality.md, quality.png and the reference images.
    #[arg(long, value_name = "DIR", default_value = "target/bench-quality")]
    pub out_dir: PathBuf,
    #[command(flatten)]
    pub image: ImageArgs,
    /// Timing rounds, each rendering every setting once; each setting keeps its fastest time.
    #[arg(long, default_value_t = 3)]
    pub reps: usize,
    /// Sweep only the anti-aliasing settings (none, 4, 8, 16, adaptive at every threshold), not
    /// depth and contribution.
    #[arg(long)]
    pub aa_only: bool,
    /// Sweep the sampling of soft light instead, for scenes lit by lights with a size, a sky
    /// or emitters: 1–64 samples per pixel with 1 and 4 light samples, 1/4/16 spp with 16, and
    /// adaptive AA; the table adds how the error falls with the sample count.
    #[arg(long, conflicts_with = "aa_only")]
    pub soft_light: bool,
    #[command(flatten)]
    pub shading: ShadingArgs,
}

fn scene_name(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned())
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf> {
    let path = dir.join(name);
    PendingOutput::create(&path)?.commit_bytes(bytes)?;
    Ok(path)
}

/// Runs the sweep on every scene and writes the table and the plot.
pub fn bench_quality(args: QualityArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out_dir).map_err(|e| Error::io(&args.out_dir, e))?;
    args.image.check()?;
    let backend = args.image.backend();
    let mut settings = match args.soft_light {
        true => quality::soft_light_sweep(),
        false => quality::standard_sweep(),
    };
    if args.aa_only {
        settings.retain(quality::QualitySetting::is_aa_sweep);
    }
    let mut points = Vec::new();
    for spec in &args.scenes {
        let (scene_path, view) = match spec.split_once('=') {
            Some((s, v)) => (PathBuf::from(s), Some(PathBuf::from(v))),
            None => (PathBuf::from(spec), None),
        };
        let mut scene = load_lit_scene(&scene_path, &args.shading, true)?;
        let options = args.image.build_options(&scene, None);
        args.shading
            .files
            .check_footprint(&scene, backend, &options, args.image.width, args.image.height)?;
        let default_camera = scene.default_camera();
        let camera = apply_view(view.as_deref(), &mut scene, default_camera)?;
        let accel = Accel::build_with(&scene, backend, options)?;
        let job = quality::QualityJob {
            name: scene_name(&scene_path),
            scene: &scene,
            accel: &accel,
            camera,
            width: args.image.width,
            height: args.image.height,
            threads: args.image.threads,
            reps: args.reps,
        };
        eprintln!("rayme: {}: reference render...", job.name);
        let (reference, ref_ms) = job.reference()?;
        let ref_path = args.out_dir.join(format!("reference-{}.png", job.name));
        rayme::save_film(&reference, &ref_path)?;
        eprintln!(
            "rayme: {}: reference in {:.0} ms; {} settings...",
            job.name,
            ref_ms,
            settings.len()
        );
        points.extend(job.sweep(&reference, &settings)?);
    }
    write(&args.out_dir, "quality.csv", quality::csv(&points).as_bytes())?;
    let md = quality::markdown(&points);
    write(&args.out_dir, "quality.md", md.as_bytes())?;
    let (w, h) = (1000, 700);
    let (rgb, labelled) = plot::time_error_plot(&points, w, h)?;
    let mut film = rayme::Film::new(w, h);
    for (px, c) in film.pixels_mut().iter_mut().zip(rgb.chunks_exact(3)) {
        *px = Vec3::new(
            rayme::color::decode_srgb8(c[0]),
            rayme::color::decode_srgb8(c[1]),
            rayme::color::decode_srgb8(c[2]),
        );
    }
    rayme::save_film(&film, &args.out_dir.join("quality.png"))?;
    if !labelled {
        eprintln!(
            "rayme: warning: no font found for the plot's labels (set RAYME_PLOT_FONT to a .ttf); drawn without text"
        );
    }
    print_stdout(&md);
    eprintln!(
        "rayme: wrote quality.csv, quality.md and quality.png in {}",
        args.out_dir.display()
    );
    Ok(())
}
