//! Arguments shared by several commands: camera, shading and lights, and their parsing.

use clap::Args;
use glam::Vec3;
use rayme::camera::CameraSpec;
use rayme::error::{Error, Result};
use rayme::load::settings::Settings;
use rayme::load::{load_scene_with, LoadOptions};
use rayme::render::optics::FresnelModel;
use rayme::render::{AntiAliasing, SkipWork, WhittedSettings, REFERENCE_MAX_DEPTH, REFERENCE_MIN_CONTRIBUTION};
use rayme::scene::{Light, LightKind, Scene};
use rayme::texture::Filter;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct CameraArgs {
    /// Camera file (JSON with eye, target, up, vfov_deg), e.g. a saved camera; for `render`
    /// also a JSON list of cameras or a quoted glob of camera files, one frame each.
    #[arg(long, value_name = "FILE")]
    pub camera: Option<PathBuf>,
    /// Eye position "x,y,z" (overrides the camera file / scene camera).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point looked at "x,y,z".
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up direction "x,y,z".
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long, value_name = "DEG")]
    pub vfov: Option<f32>,
}

#[derive(Args)]
pub struct ShadingArgs {
    /// Maximum recursion depth (camera rays are depth 0).
    #[arg(long, default_value_t = 5)]
    pub max_depth: u32,
    /// Secondary rays whose weight is below this are not traced.
    #[arg(long, default_value_t = 1.0 / 256.0)]
    pub min_contribution: f32,
    /// Anti-aliasing: none, 4, 8, 16 or adaptive.
    #[arg(long, default_value_t = AntiAliasing::None)]
    pub aa: AntiAliasing,
    /// Adaptive AA refines a pixel whose corners and centre differ by more than this (0-1, display values).
    #[arg(long, default_value_t = 0.05)]
    pub aa_threshold: f32,
    /// Fresnel formula at dielectric interfaces: schlick or exact.
    #[arg(long, default_value_t = FresnelModel::Schlick)]
    pub fresnel: FresnelModel,
    /// Multiplies every reflection's strength.
    #[arg(long, default_value_t = 1.0)]
    pub reflection_scale: f32,
    /// Multiplies every refraction's strength.
    #[arg(long, default_value_t = 1.0)]
    pub refraction_scale: f32,
    /// Dim secondary rays' radiance by 1/(1 + K·distance), as the original method did (0 = off).
    #[arg(long, value_name = "K", default_value_t = 0.0)]
    pub secondary_falloff: f32,
    /// Texture filtering: nearest, bilinear or trilinear (mip-mapped, ray-cone footprint).
    #[arg(long, default_value_t = Filter::Trilinear)]
    pub texture_filter: Filter,
    /// Background colour "r,g,b" (linear).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    pub background: Option<Vec3>,
    /// Global ambient light "r,g,b" (OpenGL default 0.2,0.2,0.2).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    pub ambient: Option<Vec3>,
    /// Scene-settings JSON with lights (default: SCENE.rayme.json next to the scene, if any).
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
    /// Add a white point light at "x,y,z" (repeatable).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub point_light: Vec<Vec3>,
    /// Add a white directional light travelling along "dx,dy,dz" (repeatable).
    #[arg(long, value_name = "DX,DY,DZ", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub directional_light: Vec<Vec3>,
    /// Crease angle in degrees for normals generated for meshes that have none.
    #[arg(long, value_name = "DEG", default_value_t = rayme::load::normals::DEFAULT_CREASE_ANGLE_DEG)]
    pub crease_angle: f32,
    /// Do the work a scene doesn't need anyway, to measure what skipping it saves: a list of
    /// lights, shading, secondary, shadows, aa, or all (the image is unchanged but for adaptive AA).
    #[arg(long, value_name = "LIST")]
    pub no_skip: Option<SkipWork>,
    /// Reference quality: 256 samples per pixel, max depth 16, min contribution 1e-5 (overrides
    /// --aa, --max-depth and --min-contribution); the ground truth for `rayme compare`.
    #[arg(long)]
    pub reference: bool,
    /// Make every surface a mirror of this reflectivity (0-1), overriding the materials' own.
    #[arg(long, value_name = "R")]
    pub reflectivity: Option<f32>,
}

pub fn parse_vec3(s: &str) -> std::result::Result<Vec3, String> {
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

/// The camera from (in increasing priority) the scene / automatic framing, a camera file, and
/// individual flags.
pub fn resolve_camera(args: &CameraArgs, default: CameraSpec) -> Result<CameraSpec> {
    let base = match &args.camera {
        Some(path) => {
            let mut list = CameraSpec::load_all(path)?;
            if list.len() != 1 {
                return Err(Error::parse(
                    path,
                    format!("holds {} cameras; this command takes one", list.len()),
                ));
            }
            list.remove(0)
        }
        None => default,
    };
    apply_camera_overrides(args, base)
}

/// The cameras of `--camera`: a camera file, a file holding a JSON list of cameras, or a glob
/// of camera files (`'shots/*.json'`, in name order); `None` without `--camera`.
pub fn load_camera_list(args: &CameraArgs) -> Result<Option<Vec<CameraSpec>>> {
    let Some(path) = &args.camera else {
        return Ok(None);
    };
    let text = path.to_string_lossy();
    if !text.contains(['*', '?', '[']) {
        return CameraSpec::load_all(path).map(Some);
    }
    let mut files: Vec<PathBuf> = glob::glob(&text)
        .map_err(|e| Error::parse(path, format!("not a valid file pattern: {e}")))?
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| Error::parse(path, format!("cannot list the pattern's files: {e}")))?;
    files.sort();
    if files.is_empty() {
        return Err(Error::parse(path, "no camera file matches the pattern"));
    }
    let mut cameras = Vec::new();
    for f in files {
        cameras.extend(CameraSpec::load_all(&f)?);
    }
    Ok(Some(cameras))
}

/// `base` with the individual camera flags applied, checked.
pub fn apply_camera_overrides(args: &CameraArgs, mut cam: CameraSpec) -> Result<CameraSpec> {
    cam.eye = args.eye.unwrap_or(cam.eye);
    cam.target = args.target.unwrap_or(cam.target);
    cam.up = args.up.unwrap_or(cam.up);
    cam.vfov_deg = args.vfov.unwrap_or(cam.vfov_deg);
    cam.validate().map_err(Error::Invalid)?;
    Ok(cam)
}

/// Loads the scene with the shading options' loader settings, lights and ambient light.
pub fn load_lit_scene(path: &Path, shading: &ShadingArgs, quiet: bool) -> Result<Scene> {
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
    if let Some(r) = shading.reflectivity {
        if !(0.0..=1.0).contains(&r) {
            return Err(Error::Invalid(format!("--reflectivity {r} is not in 0..1")));
        }
        for m in &mut scene.materials {
            m.reflective_color = Some(Vec3::splat(r));
        }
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

pub fn whitted_settings(s: &ShadingArgs) -> WhittedSettings {
    let defaults = WhittedSettings::default();
    let (max_depth, min_contribution) = if s.reference {
        (REFERENCE_MAX_DEPTH, REFERENCE_MIN_CONTRIBUTION)
    } else {
        (s.max_depth, s.min_contribution)
    };
    WhittedSettings {
        max_depth,
        min_contribution,
        fresnel: s.fresnel,
        reflection_scale: s.reflection_scale,
        refraction_scale: s.refraction_scale,
        secondary_falloff: s.secondary_falloff,
        texture_filter: s.texture_filter,
        background: s.background.unwrap_or(defaults.background),
        skip: s.no_skip.unwrap_or(SkipWork::ALL),
    }
}

impl ShadingArgs {
    /// The anti-aliasing in effect (the reference pattern under --reference).
    pub fn anti_aliasing(&self) -> AntiAliasing {
        if self.reference {
            AntiAliasing::Reference
        } else {
            self.aa
        }
    }
}
