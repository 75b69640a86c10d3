//! `rayme trace-pixel`: the ray tree of chosen pixels, as text, JSON, or drawn over the image.

use super::args::{load_lit_scene, resolve_camera, whitted_settings, CameraArgs, ImageArgs, ShadingArgs};
use super::print_stdout;
use clap::Args;
use rayme::accel::Accel;
use rayme::error::{Error, Result};
use rayme::overlay::Canvas;
use rayme::render::ray_tree::{LightVerdict, TreeRay, TreeRayKind};
use rayme::Renderer;
use serde::Serialize;
use std::path::PathBuf;

#[derive(Args)]
pub struct TraceArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Pixel column and row, then more pairs for more pixels: X Y [X Y]...
    #[arg(required = true, num_args = 2.., value_name = "X Y")]
    pub coords: Vec<u32>,
    #[command(flatten)]
    pub image: ImageArgs,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub shading: ShadingArgs,
    /// Where in the pixel the camera ray passes, "sx,sy" (0-1 each; default the centre).
    #[arg(long, value_name = "SX,SY", default_value = "0.5,0.5")]
    pub sample: String,
    /// Print the trees as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also render the image and write it with the traced rays drawn over it (.png).
    #[arg(long, value_name = "FILE")]
    pub overlay: Option<PathBuf>,
}

#[derive(Serialize)]
struct PixelTree {
    x: u32,
    y: u32,
    sample: [f32; 2],
    rays: usize,
    tree: TreeRay,
}

fn parse_sample(s: &str) -> Result<[f32; 2]> {
    let bad = || Error::Invalid(format!("--sample {s:?}: expected \"sx,sy\" with 0 <= sx, sy <= 1"));
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let v = [
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ];
    if v.iter().all(|o: &f32| (0.0..=1.0).contains(o)) {
        Ok(v)
    } else {
        Err(bad())
    }
}

pub fn trace_pixel(args: TraceArgs) -> Result<()> {
    if !args.coords.len().is_multiple_of(2) {
        return Err(Error::Invalid(format!(
            "pixel coordinates come in pairs (X Y); got {} numbers",
            args.coords.len()
        )));
    }
    let sample = parse_sample(&args.sample)?;
    if let Some(path) = &args.overlay {
        if rayme::image_io::ImageFormat::from_path(path)? != rayme::image_io::ImageFormat::Png {
            return Err(Error::parse(path, "the overlay is an 8-bit image; name it .png"));
        }
    }
    let pending = args
        .overlay
        .as_deref()
        .map(rayme::atomic_write::PendingOutput::create)
        .transpose()?;
    args.image.check()?;
    let backend = args.image.backend();
    let scene = load_lit_scene(&args.scene, &args.shading, true)?;
    let default_camera = scene.default_camera();
    let camera = resolve_camera(&args.camera, default_camera)?;
    let aa = args.shading.anti_aliasing_or(rayme::render::AntiAliasing::None);
    // The traced pixels' samples, and the image's when one is drawn.
    let traced = (args.coords.len() / 2) as u64 * u64::from(aa.first_samples());
    let drawn = if pending.is_some() {
        args.image.camera_samples(aa, 1)
    } else {
        0
    };
    let options = args.image.build_options(&scene, Some(traced + drawn));
    args.shading
        .files
        .check_footprint(&scene, backend, &options, args.image.width, args.image.height)?;
    let accel = Accel::build_with(&scene, backend, options)?;
    let mut renderer = Renderer::new(&scene, &accel)
        .resolution(args.image.width, args.image.height)
        .camera(camera)
        .with_settings(whitted_settings(&args.shading, aa))
        .anti_aliasing(aa)
        .aa_threshold(args.shading.aa_threshold);
    if let Some(t) = args.image.threads {
        renderer = renderer.threads(t);
    }
    let mut trees = Vec::new();
    for pair in args.coords.chunks(2) {
        let tree = renderer.trace_pixel(pair[0], pair[1], sample)?;
        trees.push(PixelTree {
            x: pair[0],
            y: pair[1],
            sample,
            rays: tree.count(),
            tree,
        });
    }
    if let Some(pending) = pending {
        let film = renderer.render()?;
        let mut pixels = film.to_srgb8();
        let pinhole = renderer.pinhole_camera();
        let far = 2.0 * scene.bounds().diagonal().max(1e-3);
        let mut canvas = Canvas {
            pixels: &mut pixels,
            width: film.width(),
            height: film.height(),
        };
        for t in &trees {
            canvas.ray_tree(&pinhole, &t.tree, far);
            canvas.cross(t.x, t.y, [255, 255, 255]);
        }
        rayme::image_io::write_rgb8_png(&pixels, film.width(), film.height(), pending)?;
    }
    if args.json {
        print_stdout(&(serde_json::to_string_pretty(&trees).expect("trees serialise") + "\n"));
    } else {
        let mut out = String::new();
        for t in &trees {
            let r = t.tree.radiance;
            let shown = rayme::render::sampling::display(glam::Vec3::from_array(r)).map(|v| (v * 255.0).round() as u8);
            outln!(
                out,
                "pixel ({}, {}), camera ray through ({}, {}): radiance {}, displayed #{:02x}{:02x}{:02x}; {} rays",
                t.x,
                t.y,
                t.x as f32 + t.sample[0],
                t.y as f32 + t.sample[1],
                v3(r),
                shown[0],
                shown[1],
                shown[2],
                t.rays
            );
            write_ray(&mut out, &t.tree, 1);
        }
        print_stdout(&out);
    }
    Ok(())
}

fn v3(v: [f32; 3]) -> String {
    format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2])
}

fn write_ray(out: &mut String, ray: &TreeRay, level: usize) {
    let pad = "  ".repeat(level);
    let kind = match ray.kind {
        TreeRayKind::Primary => "primary",
        TreeRayKind::Reflected => "reflected",
        TreeRayKind::Refracted => "refracted",
    };
    outln!(
        out,
        "{pad}{kind} ray, depth {}: origin {} direction {} weight {}",
        ray.depth,
        v3(ray.origin),
        v3(ray.direction),
        v3(ray.weight)
    );
    match &ray.hit {
        None => outln!(out, "{pad}  missed: background {}", v3(ray.radiance)),
        Some(h) => {
            outln!(
                out,
                "{pad}  hit at t {:.4}: point {} normal {} ({} face)",
                h.t,
                v3(h.point),
                v3(h.normal),
                if h.front_face { "front" } else { "back" }
            );
            outln!(
                out,
                "{pad}  object: instance {} {:?} (mesh {:?}), triangle {}, material {} {:?}",
                h.instance,
                h.instance_name,
                h.mesh_name,
                h.triangle,
                h.material,
                h.material_name
            );
            for l in &ray.lights {
                let sampled = l.shadow_ray.as_ref().filter(|s| s.samples > 1);
                let verdict = match (&l.verdict, sampled) {
                    (LightVerdict::Culled(why), _) => format!("culled before any shadow ray: {why}"),
                    (_, Some(s)) => format!(
                        "{} shadow samples over its size, {:.4} of it visible ({:.4} occluded)",
                        s.samples,
                        s.visibility,
                        1.0 - s.visibility
                    ),
                    (LightVerdict::Occluded, None) => "occluded: its shadow ray is blocked".into(),
                    (LightVerdict::Dimmed(v), None) => format!("dimmed to {v:.4} by transparent occluders"),
                    (LightVerdict::Used, None) => "used: its shadow ray is clear".into(),
                };
                let shadow = l.shadow_ray.as_ref().map_or(String::new(), |s| {
                    format!(" (shadow ray from {} to t {:.4})", v3(s.origin), s.t_max)
                });
                outln!(
                    out,
                    "{pad}  light {} {:?} ({}): {verdict}{shadow}; adds {}",
                    l.index,
                    l.name,
                    l.kind,
                    v3(l.added)
                );
            }
            if let Some(e) = &ray.emitters {
                outln!(
                    out,
                    "{pad}  emissive surfaces ({} triangles): {} samples, {} shadow rays, {:.1}% occluded, added {}",
                    e.triangles,
                    e.samples,
                    e.shadow_rays,
                    100.0 * e.occluded,
                    v3(e.added)
                );
                for surface in &e.surfaces {
                    outln!(
                        out,
                        "{pad}    emitter {:?}: {} samples, {} shadow rays, {:.1}% occluded, added {}",
                        surface.name,
                        surface.samples,
                        surface.shadow_rays,
                        100.0 * surface.occluded,
                        v3(surface.added)
                    );
                }
            }
            if let Some(v) = ray.sky_visible {
                outln!(out, "{pad}  sky: {v:.4} of it visible (cosine-weighted)");
            }
            outln!(out, "{pad}  surface colour {}", v3(ray.surface));
            if let Some(f) = ray.fresnel {
                outln!(out, "{pad}  fresnel: R {:.4}, T {:.4}", f.reflectance, f.transmittance);
            }
            outln!(
                out,
                "{pad}  radiance {}, contribution to the sample {}",
                v3(ray.radiance),
                v3(ray.contribution)
            );
        }
    }
    for c in &ray.children {
        write_ray(out, c, level + 1);
    }
}
