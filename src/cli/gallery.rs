//! `rayme gallery`: every scene file under a folder rendered into one labelled contact sheet.

use super::args::{load_lit_scene, whitted_settings, ImageArgs, ShadingArgs};
use clap::Args;
use rayme::accel::{Accel, Backend};
use rayme::atomic_write::PendingOutput;
use rayme::contact_sheet::{ContactSheet, Tile};
use rayme::error::{Error, Result};
use rayme::image_io::write_rgb8_png;
use rayme::text::TextPainter;
use rayme::Renderer;
use std::path::{Path, PathBuf};

/// `rayme gallery` arguments.
#[derive(Args)]
pub struct GalleryArgs {
    /// Folders searched, with their subfolders, for scene files (.obj, .gltf, .glb).
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// The contact sheet (.png).
    #[arg(short, long, default_value = "gallery.png")]
    pub output: PathBuf,
    /// Each image's size, backend, threads and build options.
    #[command(flatten)]
    pub image: ImageArgs,
    /// Images per row (default: about as many as rows).
    #[arg(long)]
    pub columns: Option<u32>,
    #[command(flatten)]
    pub shading: ShadingArgs,
}

/// The scene files under `dir`, sorted by path; symbolic links to folders are not followed.
fn scene_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        let entries = std::fs::read_dir(&folder).map_err(|e| Error::io(&folder, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| Error::io(&folder, e))?;
            let path = entry.path();
            let kind = entry.file_type().map_err(|e| Error::io(&path, e))?;
            let is_scene = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| ["obj", "gltf", "glb"].iter().any(|known| e.eq_ignore_ascii_case(known)));
            if kind.is_dir() {
                pending.push(path);
            } else if is_scene {
                found.push(path);
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Renders one scene from its own camera (or the default view) at the tile size.
fn render_tile(path: &Path, args: &GalleryArgs, backend: Backend) -> Result<rayme::Film> {
    let scene = load_lit_scene(path, &args.shading, true)?;
    let aa = args.shading.anti_aliasing_or(rayme::render::AntiAliasing::Adaptive);
    let options = args.image.build_options(&scene, Some(args.image.camera_samples(aa, 1)));
    args.shading
        .files
        .check_footprint(&scene, backend, &options, args.image.width, args.image.height)?;
    let accel = Accel::build_with(&scene, backend, options)?;
    let mut renderer = Renderer::new(&scene, &accel)
        .resolution(args.image.width, args.image.height)
        .camera(scene.default_camera())
        .with_settings(whitted_settings(&args.shading, aa))
        .anti_aliasing(aa);
    if let Some(t) = args.image.threads {
        renderer = renderer.threads(t);
    }
    renderer.render()
}

/// Renders every scene under `args.dirs` and writes the sheet. A scene that fails is a red
/// tile with its error (and a warning); the sheet is still written.
pub fn gallery(args: GalleryArgs) -> Result<()> {
    rayme::image_io::ImageFormat::from_path(&args.output)?;
    if !args.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        return Err(Error::Invalid(format!(
            "{}: a contact sheet is a .png",
            args.output.display()
        )));
    }
    args.image.check()?;
    if args.columns == Some(0) {
        return Err(Error::Invalid("--columns must be at least 1".into()));
    }
    let backend = args.image.backend();
    if !backend.is_available() {
        return Err(Error::Invalid(format!("backend {backend} is not in this build")));
    }
    // Labels: the path under the folder, or with one folder of several, the path as found.
    let mut files: Vec<(PathBuf, String)> = Vec::new();
    for dir in &args.dirs {
        for path in scene_files(dir)? {
            let shown = if args.dirs.len() == 1 {
                path.strip_prefix(dir).unwrap_or(&path)
            } else {
                &path
            };
            let label = shown.display().to_string();
            files.push((path, label));
        }
    }
    if files.is_empty() {
        let names: Vec<String> = args.dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(Error::Invalid(format!(
            "{}: no scene files (.obj, .gltf, .glb) under it",
            names.join(", ")
        )));
    }
    let pending = PendingOutput::create(&args.output)?;
    let mut tiles = Vec::with_capacity(files.len());
    for (path, label) in files {
        let image = render_tile(&path, &args, backend).map_err(|e| {
            eprintln!("rayme: warning: {e}");
            e.to_string()
        });
        tiles.push(Tile { label, image });
    }
    let painter = TextPainter::load(None);
    if painter.is_none() {
        eprintln!("rayme: warning: no font found for the labels (set RAYME_FONT to a .ttf); the sheet has no names");
    }
    let sheet = ContactSheet {
        columns: args.columns.unwrap_or_else(|| ContactSheet::columns_for(tiles.len())),
        tile_width: args.image.width,
        tile_height: args.image.height,
    }
    .compose(&tiles, painter.as_ref());
    write_rgb8_png(&sheet.rgb, sheet.width, sheet.height, pending)?;
    let failed = tiles.iter().filter(|t| t.image.is_err()).count();
    eprintln!(
        "rayme: wrote {} ({} scenes{})",
        args.output.display(),
        tiles.len(),
        if failed > 0 {
            format!(", {failed} failed")
        } else {
            String::new()
        }
    );
    Ok(())
}
