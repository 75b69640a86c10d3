//! Arguments shared by several commands: camera, shading and lights, and their parsing.

use clap::Args;
use glam::Vec3;
use rayme::accel::{Backend, BuildOptions, BuildQuality};
use rayme::camera::CameraSpec;
use rayme::error::{Error, Result};
use rayme::files::AssetRoots;
use rayme::footprint::Footprint;
use rayme::load::normals::DEFAULT_CREASE_ANGLE_DEG;
use rayme::load::settings::Settings;
use rayme::load::{load_scene_with, LoadOptions};
use rayme::render::light_samples::default_light_samples;
use rayme::render::optics::FresnelModel;
use rayme::render::{AntiAliasing, SkipWork, WhittedSettings};
use rayme::scene::{Light, LightKind, Scene};
use rayme::texture::Filter;
use std::path::{Path, PathBuf};

/// The image and how it is traced: size, backend, threads and build options, the same flags in
/// every command that renders. Each command sets its own default size (`mut_arg` on its
/// subcommand in `main.rs`).
#[derive(Args, Clone, Debug)]
pub struct ImageArgs {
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
    /// BVH build quality: low, medium or high (slower build, faster tracing). Default: medium,
    /// or low with a compact BVH for a render taking only a few camera samples per unique
    /// triangle (a huge scene seen once), where the build would cost more than the rays.
    #[arg(long)]
    pub build_quality: Option<BuildQuality>,
    /// Embree robust mode: watertight triangle tests (no ray slips between triangles sharing an
    /// edge), about 20-30% slower. The bvh backend is always watertight.
    #[arg(long)]
    pub robust: bool,
    /// Embree compact BVH: leaves index the vertex buffers instead of copying triangles, for
    /// scenes that would not fit in memory otherwise; rays are slower. The bvh backend ignores it.
    #[arg(long)]
    pub compact_bvh: bool,
}

impl ImageArgs {
    /// Refuses values no render can use, naming the flag.
    pub fn check(&self) -> Result<()> {
        if self.threads == Some(0) {
            return Err(Error::Invalid("--threads must be at least 1".into()));
        }
        Ok(())
    }

    /// The backend asked for, else the best this build has.
    pub fn backend(&self) -> Backend {
        self.backend.unwrap_or_else(Backend::default_available)
    }

    /// The acceleration structure's build options for `scene` rendered with about
    /// `camera_samples` camera samples (`None`: no bound): `--build-quality` when given, else
    /// rayme's choice ([`BuildOptions::for_render`]); `--robust` and `--compact-bvh` on top.
    pub fn build_options(&self, scene: &Scene, camera_samples: Option<u64>) -> BuildOptions {
        let chosen = match self.build_quality {
            Some(quality) => BuildOptions {
                quality,
                ..BuildOptions::default()
            },
            None => BuildOptions::for_render(scene.unique_triangle_count(), camera_samples),
        };
        BuildOptions {
            robust: self.robust,
            compact: chosen.compact || self.compact_bvh,
            ..chosen
        }
    }

    /// The camera samples of `frames` frames of this size at `aa`, at least (adaptive AA's
    /// first round where light is sampled).
    pub fn camera_samples(&self, aa: AntiAliasing, frames: usize) -> u64 {
        u64::from(self.width) * u64::from(self.height) * u64::from(aa.first_samples()) * frames as u64
    }
}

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
    /// Thin-lens radius in world units (depth of field; 0 is a pinhole). Blur needs several
    /// samples per pixel: --aa 16, adaptive or reference.
    #[arg(long, value_name = "R")]
    pub aperture: Option<f32>,
    /// Depth of the focal plane along the view axis (default: the target's).
    #[arg(long, value_name = "D")]
    pub focus_distance: Option<f32>,
}

/// What a command may read: the asset root, the memory ceiling, and whether warnings fail.
#[derive(Args, Clone, Default)]
pub struct FileArgs {
    /// Refuse any file the scene refers to (buffers, images, material libraries) that resolves
    /// outside DIR, after `..` and symbolic links. RAYME_ASSET_ROOT and a settings file's
    /// "asset_root" restrict too; a file must lie inside all of them. Default: unrestricted.
    #[arg(long, value_name = "DIR")]
    pub asset_root: Option<PathBuf>,
    /// Refuse a scene whose estimated memory (mesh, textures, BVH, film) is larger than SIZE
    /// (bytes, or with K, M, G, T: 512M, 1.5G), before the work starts.
    #[arg(long, value_name = "SIZE", value_parser = rayme::footprint::parse_size)]
    pub max_memory: Option<u64>,
    /// Make warnings (a missing texture or material library, ignored buffer bytes) errors.
    #[arg(long)]
    pub strict: bool,
    /// Load the glTF file's scene N (numbered from 0) instead of its default scene.
    #[arg(long, value_name = "N")]
    pub gltf_scene: Option<usize>,
    /// Give glTF meshes without normals smooth normals (with the crease angle), as OBJ meshes
    /// get, instead of the flat shading the glTF specification prescribes for them.
    #[arg(long)]
    pub gltf_smooth_normals: bool,
}

/// The environment variable that sets an asset root, as `--asset-root` does.
pub const ASSET_ROOT_ENV: &str = "RAYME_ASSET_ROOT";

impl FileArgs {
    /// The loader options: `crease_angle_deg`, the asset roots (flag, environment, settings
    /// file) and the memory ceiling.
    pub fn load_options(&self, crease_angle_deg: f32, settings: Option<&Settings>) -> Result<LoadOptions> {
        let mut asset_roots = AssetRoots::unrestricted();
        if let Some(dir) = &self.asset_root {
            asset_roots.add(dir)?;
        }
        if let Some(dir) = std::env::var_os(ASSET_ROOT_ENV).filter(|d| !d.is_empty()) {
            asset_roots.add(Path::new(&dir))?;
        }
        if let Some(dir) = settings.and_then(|s| s.asset_root.as_deref()) {
            asset_roots.add(dir)?;
        }
        Ok(LoadOptions {
            crease_angle_deg,
            gltf_smooth_normals: self.gltf_smooth_normals,
            asset_roots,
            max_memory: self.max_memory,
            gltf_scene: self.gltf_scene,
        })
    }

    /// Loads a scene without a settings file (`rayme info`, `rayme bench`), reporting its
    /// warnings.
    pub fn load_scene(&self, path: &Path) -> Result<Scene> {
        let scene = load_scene_with(path, &self.load_options(DEFAULT_CREASE_ANGLE_DEG, None)?)?;
        self.report_warnings(&scene)?;
        Ok(scene)
    }

    /// Prints the scene's warnings, or fails on the first under `--strict`.
    pub fn report_warnings(&self, scene: &Scene) -> Result<()> {
        if self.strict {
            if let Some(w) = scene.warnings.first() {
                return Err(Error::Invalid(format!("{w} (--strict makes warnings errors)")));
            }
        }
        for w in &scene.warnings {
            eprintln!("rayme: warning: {w}");
        }
        Ok(())
    }

    /// Fails when `--max-memory` is set and rendering `scene` at `width` × `height` on
    /// `backend` is estimated to need more.
    pub fn check_footprint(
        &self,
        scene: &Scene,
        backend: Backend,
        options: &BuildOptions,
        width: u32,
        height: u32,
    ) -> Result<()> {
        match self.max_memory {
            Some(limit) => Footprint::of(scene, backend, options, width, height)
                .check(limit)
                .map_err(|e| Error::Invalid(format!("{}: {e} (--max-memory)", scene.source.display()))),
            None => Ok(()),
        }
    }
}

#[derive(Args)]
pub struct ShadingArgs {
    /// Maximum recursion depth (camera rays are depth 0).
    #[arg(long, default_value_t = WhittedSettings::default().max_depth)]
    pub max_depth: u32,
    /// Secondary rays whose weight is below this are not traced.
    #[arg(long, default_value_t = WhittedSettings::default().min_contribution)]
    pub min_contribution: f32,
    /// Shadow rays per light with a size (a "radius" or "angular_diameter_deg"), points on the
    /// emissive surfaces, sky and ambient-occlusion rays, per shading point: more for smoother
    /// penumbrae and ambient occlusion. Hits seen in reflections and refractions take a share in
    /// proportion to the light their ray carries (each of a glossy reflection's N rays 1/N of
    /// it; rounded, at least 1).
    /// Default: 16 a pixel, over the camera samples it takes
    /// at least (16 with --aa none, 1 from --spp 16 up), and 4 with adaptive AA, whose noisy
    /// pixels take 16 to 64 samples.
    #[arg(long, value_name = "N")]
    pub light_samples: Option<u32>,
    /// Most rays a glossy reflection or refraction (a finite shininess, a glTF roughness above
    /// 0) takes at the first glossy surface, by the weight it reflects; 0 keeps perfect mirrors.
    #[arg(long, value_name = "N", default_value_t = WhittedSettings::default().glossy_samples)]
    pub glossy_samples: u32,
    /// Anti-aliasing: none, 4, 8, 16 or adaptive (default: adaptive for render and gallery; none
    /// for view, trace-pixel and the benchmarks).
    #[arg(long, conflicts_with = "spp")]
    pub aa: Option<AntiAliasing>,
    /// A fixed count of samples per pixel (1-4096), from each pixel's Owen-scrambled Sobol
    /// sequence; each sample also draws its own light, sky, lens and emitter samples.
    #[arg(long, value_name = "N")]
    pub spp: Option<u32>,
    /// Which independent scramble of the pixels' sample sequences to draw (camera positions
    /// under --spp and adaptive AA, lens, light, sky, glossy samples): renders with different
    /// seeds have independent noise, so they can be averaged or checked against each other. 0
    /// is the default image.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub seed: u32,
    /// Adaptive AA refines a pixel whose corners and centre differ by more than this (0-1, display values).
    #[arg(long, default_value_t = rayme::render::DEFAULT_AA_THRESHOLD)]
    pub aa_threshold: f32,
    /// Fresnel formula at dielectric interfaces: schlick or exact.
    #[arg(long, default_value_t = WhittedSettings::default().fresnel)]
    pub fresnel: FresnelModel,
    /// Multiplies every reflection's strength.
    #[arg(long, default_value_t = WhittedSettings::default().reflection_scale)]
    pub reflection_scale: f32,
    /// Multiplies every refraction's strength.
    #[arg(long, default_value_t = WhittedSettings::default().refraction_scale)]
    pub refraction_scale: f32,
    /// Dim secondary rays' radiance by 1/(1 + K·distance), as the original method did (0 = off).
    #[arg(long, value_name = "K", default_value_t = WhittedSettings::default().secondary_falloff)]
    pub secondary_falloff: f32,
    /// Texture filtering: nearest, bilinear or trilinear (mip-mapped, ray-cone footprint).
    #[arg(long, default_value_t = WhittedSettings::default().texture_filter)]
    pub texture_filter: Filter,
    /// Background colour "r,g,b" (linear).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    pub background: Option<Vec3>,
    /// Global ambient light "r,g,b" (OpenGL default 0.2,0.2,0.2).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    pub ambient: Option<Vec3>,
    /// A uniform sky of radiance "r,g,b" in every direction, occluded by the scene (traced with
    /// --light-samples rays per shading point); rays that miss see it unless --background.
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    pub sky: Option<Vec3>,
    /// Draw every sky ray from the cosine lobe, without the guide that a grid of camera rays
    /// learns before the render (which sends half of them where each region sees the sky, as
    /// through a window).
    #[arg(long)]
    pub no_sky_guide: bool,
    /// An environment map lighting the scene (equirectangular, +Y up; .exr or .hdr radiance, or
    /// an sRGB image): importance-sampled with --light-samples rays per hit; rays that miss see
    /// it unless --background.
    #[arg(long, value_name = "FILE")]
    pub environment: Option<PathBuf>,
    /// Turn the environment map about +Y, counter-clockwise seen from above (degrees).
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_hyphen_values = true)]
    pub environment_rotate: f32,
    /// Scale the ambient term by the share of each hit's hemisphere that no surface hides within
    /// DISTANCE (world units; --light-samples rays per hit): a cheap shaded preview.
    #[arg(long, value_name = "DISTANCE")]
    pub ambient_occlusion: Option<f32>,
    /// Scene-settings JSON with lights (default: SCENE.rayme.json next to the scene, if any).
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
    /// Add a white point light at "x,y,z" (repeatable).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub point_light: Vec<Vec3>,
    /// Add a white directional light travelling along "dx,dy,dz" (repeatable).
    #[arg(long, value_name = "DX,DY,DZ", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub directional_light: Vec<Vec3>,
    /// Crease angle in degrees for the smooth normals generated for OBJ meshes that have none
    /// (and glTF ones with --gltf-smooth-normals).
    #[arg(long, value_name = "DEG", default_value_t = rayme::load::normals::DEFAULT_CREASE_ANGLE_DEG)]
    pub crease_angle: f32,
    /// Do the work a scene doesn't need anyway, to measure what skipping it saves: a list of
    /// lights, untextured, black-specular, shading (both), secondary, shadows, aa, empty-tiles,
    /// unseen-suns, or all (the image is unchanged but for adaptive AA, and for unseen-suns
    /// the noise of any sunlit point in a cell whose learning points saw no sun).
    #[arg(long, value_name = "LIST")]
    pub no_skip: Option<SkipWork>,
    /// Reference quality: 256 samples per pixel, max depth 16, min contribution 1e-5 (overrides
    /// --aa, --max-depth and --min-contribution); the ground truth for `rayme compare`.
    #[arg(long)]
    pub reference: bool,
    /// Make every surface a mirror of this reflectivity (0-1), overriding the materials' own.
    #[arg(long, value_name = "R")]
    pub reflectivity: Option<f32>,
    #[command(flatten)]
    pub files: FileArgs,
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
    cam.aperture_radius = args.aperture.unwrap_or(cam.aperture_radius);
    cam.focus_distance = args.focus_distance.or(cam.focus_distance);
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
    let options = shading.files.load_options(shading.crease_angle, None)?;
    let lit = rayme::load_scene_lit(path, shading.settings.as_deref(), options)?;
    let mut scene = lit.scene;
    if let (Some(p), false) = (lit.settings_file, quiet) {
        eprintln!("rayme: lights from {}", p.display());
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
    if let Some(path) = &shading.environment {
        scene.environment = Some(rayme::load::environment::load_environment(
            path,
            shading.environment_rotate,
        )?);
    }
    if let Some(sky) = shading.sky {
        if sky.min_element() < 0.0 {
            return Err(Error::Invalid("--sky must not be negative".into()));
        }
        scene.sky = sky;
    }
    shading.files.report_warnings(&scene)?;
    Ok(scene)
}

/// The integrator settings the flags ask for under the anti-aliasing `aa`: `--background`, when
/// given, is what rays that miss see, rather than the scene's environment map or sky;
/// `--light-samples`, when not given, is rayme's choice for `aa`.
pub fn whitted_settings(s: &ShadingArgs, aa: AntiAliasing) -> WhittedSettings {
    let defaults = WhittedSettings::default();
    let settings = WhittedSettings {
        max_depth: s.max_depth,
        min_contribution: s.min_contribution,
        fresnel: s.fresnel,
        reflection_scale: s.reflection_scale,
        refraction_scale: s.refraction_scale,
        secondary_falloff: s.secondary_falloff,
        texture_filter: s.texture_filter,
        background: s.background.unwrap_or(defaults.background),
        environment_visible: s.background.is_none(),
        light_samples: s.light_samples.unwrap_or_else(|| default_light_samples(aa)),
        glossy_samples: s.glossy_samples,
        ambient_occlusion: s.ambient_occlusion,
        sky_guide: !s.no_sky_guide,
        skip: s.no_skip.unwrap_or(SkipWork::ALL),
        seed: rayme::math::SampleSeed(s.seed),
    };
    if s.reference {
        settings.reference()
    } else {
        settings
    }
}

impl ShadingArgs {
    /// The anti-aliasing in effect: the reference pattern under --reference, else --spp, else
    /// --aa, else the command's `default`.
    pub fn anti_aliasing_or(&self, default: AntiAliasing) -> AntiAliasing {
        if self.reference {
            AntiAliasing::Reference
        } else if let Some(n) = self.spp {
            AntiAliasing::Samples(n)
        } else {
            self.aa.unwrap_or(default)
        }
    }
}
