//! Rendering: camera rays over image tiles in parallel, shaded by the Whitted integrator, into
//! a film.

mod adaptive;
mod area_lights;
mod direct;
mod emitted;
mod environment;
pub mod glossy;
mod guides;
mod interaction;
pub mod light_samples;
mod lighting;
mod media;
pub mod optics;
mod pass_through;
pub mod path_samples;
mod paths;
pub mod progressive;
pub mod ray_tree;
pub mod sampling;
mod secondary;
mod shading_material;
mod shadow_batch;
mod skip;
mod sky;
mod sky_guide;
mod sky_learning;
pub mod spawn;
mod spherical_triangle;
mod stats;
mod surface_material;
mod tiles;
mod walk_regions;
mod whitted;

// Public for the robustness tests, which spawn rays from reconstructed surface points.
pub use guides::Guides;
pub use interaction::{surface_interaction, ShadingGeometry, SurfaceInteraction};
pub use progressive::{Progress, Progression};
pub use sampling::AntiAliasing;

/// Adaptive anti-aliasing's default threshold: a pixel whose corners and centre differ by more
/// than this (display values, 0–1) is refined.
pub const DEFAULT_AA_THRESHOLD: f32 = 0.05;

/// Deepest recursion a render accepts (camera rays are depth 0).
pub const MAX_DEPTH: u32 = 64;
pub use skip::SkipWork;
pub use stats::{timer_read_cost_ns, RayKind, RenderStats, Timings};
pub use tiles::{sample_passes, tiles, Tile, TileShare, PASS_SAMPLES, TILE_SIZE};
pub(crate) use tiles::{EmptyView, TileContext, TileScratch};
pub use whitted::{apply_texture, WhittedIntegrator, WhittedSettings, SHADOW_REFERENCE_THICKNESS};

use crate::accel::{Accel, AccelVisitor, Accelerator};
use crate::camera::{CameraSpec, PerspectiveCamera};
use crate::error::{Error, Result};
use crate::film::Film;
use crate::scene::Scene;
use optics::FresnelModel;
use ray_tree::TreeRay;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// Recursion depth of reference renders.
pub const REFERENCE_MAX_DEPTH: u32 = 16;
/// Minimum contribution of reference renders (far below one 8-bit step).
pub const REFERENCE_MIN_CONTRIBUTION: f32 = 1e-5;

pub use crate::film::{MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE};

/// Renders a scene with a builder-style set of parameters.
///
/// ```no_run
/// # fn main() -> rayme::Result<()> {
/// let scene = rayme::load_scene(std::path::Path::new("scenes/cornell-box.gltf"))?;
/// let accel = rayme::Accel::build(&scene, rayme::Backend::default_available())?;
/// let film = rayme::Renderer::new(&scene, &accel).resolution(320, 240).max_depth(6).render()?;
/// rayme::save_film(&film, std::path::Path::new("out.png"))?;
/// # Ok(()) }
/// ```
#[derive(Clone)]
pub struct Renderer<'a> {
    scene: &'a Scene,
    accel: &'a Accel<'a>,
    camera: Option<CameraSpec>,
    width: u32,
    height: u32,
    threads: Option<usize>,
    settings: WhittedSettings,
    aa: AntiAliasing,
    aa_threshold: f32,
    progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    profile: bool,
    share: Option<TileShare>,
    interrupt: Option<&'a AtomicBool>,
    pool: Option<&'a rayon::ThreadPool>,
    preview_scale: u32,
}

/// Largest [`Renderer::preview_scale`].
pub const MAX_PREVIEW_SCALE: u32 = 8;

impl<'a> Renderer<'a> {
    /// A renderer for `scene` traced through `accel` (built from the same scene).
    pub fn new(scene: &'a Scene, accel: &'a Accel<'a>) -> Self {
        Renderer {
            scene,
            accel,
            camera: None,
            width: 640,
            height: 480,
            threads: None,
            settings: WhittedSettings::default(),
            aa: AntiAliasing::None,
            aa_threshold: DEFAULT_AA_THRESHOLD,
            progress: None,
            profile: false,
            share: None,
            interrupt: None,
            pool: None,
            preview_scale: 1,
        }
    }

    /// The preview pass of a progressive render ([`Progression`]'s first) traces one ray
    /// per `scale` × `scale` block of pixels, each block taking its ray's value (1, the
    /// default: every pixel): `scale`² times fewer rays while a view moves. The final passes
    /// are unchanged.
    pub fn preview_scale(mut self, scale: u32) -> Self {
        self.preview_scale = scale;
        self
    }

    /// Image size in pixels.
    pub fn resolution(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// The camera; by default the file's first camera, else a framing of the scene bounds.
    pub fn camera(mut self, camera: CameraSpec) -> Self {
        self.camera = Some(camera);
        self
    }

    /// Worker threads; by default all cores. The image does not depend on it.
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }

    /// All integrator parameters at once.
    pub fn with_settings(mut self, settings: WhittedSettings) -> Self {
        self.settings = settings;
        self
    }

    /// Maximum recursion depth (camera rays are depth 0).
    pub fn max_depth(mut self, depth: u32) -> Self {
        self.settings.max_depth = depth;
        self
    }

    /// Smallest weight a secondary ray must carry to be traced.
    pub fn min_contribution(mut self, weight: f32) -> Self {
        self.settings.min_contribution = weight;
        self
    }

    /// Shadow samples per light with a size, sky rays and emitter points per shading point
    /// ([`WhittedSettings::light_samples`]).
    pub fn light_samples(mut self, samples: u32) -> Self {
        self.settings.light_samples = samples;
        self
    }

    /// Which independent scramble of the sample sequences to draw ([`WhittedSettings::seed`]).
    pub fn seed(mut self, seed: crate::math::SampleSeed) -> Self {
        self.settings.seed = seed;
        self
    }

    /// Fresnel formula.
    pub fn fresnel(mut self, model: FresnelModel) -> Self {
        self.settings.fresnel = model;
        self
    }

    /// Colour of rays that hit nothing.
    pub fn background(mut self, color: glam::Vec3) -> Self {
        self.settings.background = color;
        self
    }

    /// Anti-aliasing mode.
    pub fn anti_aliasing(mut self, aa: AntiAliasing) -> Self {
        self.aa = aa;
        self
    }

    /// Adaptive AA refines a pixel when its corners and centre differ by more than this (0–1,
    /// on display-encoded values), with more samples the more they differ.
    pub fn aa_threshold(mut self, threshold: f32) -> Self {
        self.aa_threshold = threshold;
        self
    }

    /// The reference quality that `rayme compare` and `rayme bench-quality` measure error
    /// against: 256 samples per pixel ([`AntiAliasing::Reference`]), recursion depth
    /// [`REFERENCE_MAX_DEPTH`] and minimum contribution [`REFERENCE_MIN_CONTRIBUTION`].
    pub fn reference(mut self) -> Self {
        self.aa = AntiAliasing::Reference;
        self.settings = self.settings.reference();
        self
    }

    /// Which unneeded work to skip (all by default); see [`SkipWork`].
    pub fn skip(mut self, skip: SkipWork) -> Self {
        self.settings.skip = skip;
        self
    }

    /// Time every backend call and every tile (see [`RenderStats::timings`]). Off by default:
    /// the clock reads cost a little (`rayme render --stats` reports how much).
    pub fn profile(mut self, on: bool) -> Self {
        self.profile = on;
        self
    }

    /// Render only one share of the tiles (see [`TileShare`]); the film's other pixels are left
    /// as they are. Each tile's pixels do not depend on which other tiles are rendered, so the
    /// shares of a render, merged, equal the whole render bit for bit.
    pub fn share(mut self, share: TileShare) -> Self {
        self.share = Some(share);
        self
    }

    /// Stop early once `flag` is set: tiles not yet started are skipped (their pixels are left
    /// as they were), so a render answers Ctrl-C within one tile.
    pub fn interrupt_flag(mut self, flag: &'a AtomicBool) -> Self {
        self.interrupt = Some(flag);
        self
    }

    /// Whether the interrupt flag is set.
    pub fn is_interrupted(&self) -> bool {
        self.interrupt.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// Called with (tiles done, tiles total) as tiles finish.
    pub fn progress(mut self, callback: &'a (dyn Fn(usize, usize) + Sync)) -> Self {
        self.progress = Some(callback);
        self
    }

    /// The integrator parameters in use.
    pub fn settings(&self) -> &WhittedSettings {
        &self.settings
    }

    /// Everything that decides this render's pixels, for a [`crate::partial::PartialFilm`]'s
    /// header, so that `merge` refuses shares of different renders: the scene's file name and
    /// size (paths differ between machines), its lights (a hash: they may come from options),
    /// resolution, camera, backend and its `build` options, integrator settings and AA.
    pub fn fingerprint(&self, build: crate::accel::BuildOptions) -> String {
        use std::hash::{Hash, Hasher};
        let source = &self.scene.source;
        let name = source
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let size = std::fs::metadata(source).map(|m| m.len()).unwrap_or(0);
        let mut lights = std::collections::hash_map::DefaultHasher::new();
        format!("{:?}", self.scene.lights).hash(&mut lights);
        format!(
            "scene {name} ({size} bytes) lights {:016x}, {}x{}, {:?}, {} {} robust {}, {:?}, aa {} threshold {}",
            lights.finish(),
            self.width,
            self.height,
            self.resolved_camera(),
            self.accel.backend(),
            build.quality,
            build.robust,
            self.settings,
            self.aa,
            self.aa_threshold
        )
    }

    /// Worker threads the render will use.
    pub fn thread_count(&self) -> usize {
        self.threads.unwrap_or_else(rayon::current_num_threads)
    }

    /// The camera this renderer will use.
    pub fn resolved_camera(&self) -> CameraSpec {
        self.camera.unwrap_or_else(|| self.scene.default_camera())
    }

    /// Checks every parameter before anything is allocated.
    pub fn validate(&self) -> Result<()> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 {
            return Err(Error::Invalid(format!("image size {w}x{h} has no pixels")));
        }
        if w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE || u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
            return Err(Error::Invalid(format!(
                "image size {w}x{h} is too large (at most {MAX_IMAGE_SIDE} per side and {MAX_IMAGE_PIXELS} pixels)"
            )));
        }
        if let Some(share) = self.share {
            if share.count == 0 || share.index >= share.count {
                return Err(Error::Invalid(format!("tile share {share} is not K/N with K < N")));
            }
        }
        if self.threads == Some(0) {
            return Err(Error::Invalid("the thread count must be at least 1".into()));
        }
        if !(1..=MAX_PREVIEW_SCALE).contains(&self.preview_scale) {
            return Err(Error::Invalid(format!(
                "the preview scale {} must be in 1..={MAX_PREVIEW_SCALE}",
                self.preview_scale
            )));
        }
        if let AntiAliasing::Samples(n) = self.aa {
            if !(1..=sampling::MAX_SAMPLES_PER_PIXEL).contains(&n) {
                return Err(Error::Invalid(format!(
                    "samples per pixel {n} must be in 1..={}",
                    sampling::MAX_SAMPLES_PER_PIXEL
                )));
            }
        }
        let s = &self.settings;
        if s.ambient_occlusion.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
            return Err(Error::Invalid("the ambient-occlusion distance must be positive".into()));
        }
        if !(1..=light_samples::MAX_LIGHT_SAMPLES).contains(&s.light_samples) {
            return Err(Error::Invalid(format!(
                "light samples {} must be in 1..={}",
                s.light_samples,
                light_samples::MAX_LIGHT_SAMPLES
            )));
        }
        if s.glossy_samples > glossy::MAX_GLOSSY_SAMPLES {
            return Err(Error::Invalid(format!(
                "glossy samples {} must be in 0..={}",
                s.glossy_samples,
                glossy::MAX_GLOSSY_SAMPLES
            )));
        }
        let finite_nonneg = |v: f32| v.is_finite() && v >= 0.0;
        if !finite_nonneg(s.min_contribution)
            || !finite_nonneg(s.reflection_scale)
            || !finite_nonneg(s.refraction_scale)
            || !finite_nonneg(s.secondary_falloff)
            || !finite_nonneg(self.aa_threshold)
            || !s.background.is_finite()
        {
            return Err(Error::Invalid(
                "min contribution, reflection/refraction scales, secondary falloff and AA threshold must be finite and not negative"
                    .into(),
            ));
        }
        if s.max_depth > MAX_DEPTH {
            return Err(Error::Invalid(format!(
                "maximum depth {} is above the limit of {MAX_DEPTH}",
                s.max_depth
            )));
        }
        self.resolved_camera().validate().map_err(Error::Invalid)
    }

    /// Renders the image.
    pub fn render(&self) -> Result<Film> {
        self.render_with_stats().map(|(film, _)| film)
    }

    /// Renders the image and returns what the render did.
    pub fn render_with_stats(&self) -> Result<(Film, RenderStats)> {
        self.validate()?;
        let mut film = Film::new(self.width, self.height);
        let stats = self.render_into(&mut film)?;
        Ok((film, stats))
    }

    /// Renders into an existing film of the renderer's resolution (every pixel is written), so
    /// a viewer or an animation reuses one buffer from frame to frame.
    pub fn render_into(&self, film: &mut Film) -> Result<RenderStats> {
        self.run_tiles(film, TileWork::Final)
    }

    /// Does `work` on every tile of `film` (of the renderer's share, if it has one).
    fn run_tiles(&self, film: &mut Film, work: TileWork) -> Result<RenderStats> {
        self.run_tiles_sharing(film, work, &mut None)
    }

    /// [`Renderer::run_tiles`] with the sky guide an earlier pass of the same view learnt, if
    /// `guide` holds one (else it receives the one learnt now; see
    /// [`Renderer::camera_and_integrator_sharing`]).
    fn run_tiles_sharing(
        &self,
        film: &mut Film,
        work: TileWork,
        guide: &mut Option<LearntGuide>,
    ) -> Result<RenderStats> {
        self.check_film(film)?;
        let (camera, integrator, mut stats) = self.camera_and_integrator_sharing(guide)?;
        let job = TileJob {
            renderer: self,
            camera,
            integrator: &integrator,
            film,
            work,
        };
        stats.merge(&self.install(|| self.accel.visit(job))?);
        Ok(stats)
    }

    /// Runs `f` on the renderer's thread pool.
    fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T> {
        match self.pool {
            Some(pool) => Ok(pool.install(f)),
            None => Ok(self.thread_pool()?.install(f)),
        }
    }

    /// Checks the parameters and that `film` has the renderer's resolution.
    fn check_film(&self, film: &Film) -> Result<()> {
        self.validate()?;
        if (film.width(), film.height()) != (self.width, self.height) {
            return Err(Error::Invalid(format!(
                "film is {}x{}, the render {}x{}",
                film.width(),
                film.height(),
                self.width,
                self.height
            )));
        }
        Ok(())
    }

    /// A thread pool for this renderer's thread count, its workers prepared for the backend
    /// (pass it to [`Renderer::pool`] to reuse it from frame to frame).
    pub fn thread_pool(&self) -> Result<rayon::ThreadPool> {
        let threads = self.thread_count();
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .start_handler(|_| crate::accel::prepare_thread())
            .build()
            .map_err(|e| Error::Invalid(format!("cannot start {threads} threads: {e}")))
    }

    /// Render on `pool` (made by [`Renderer::thread_pool`]) instead of starting threads for
    /// each render: what a viewer does at tens of frames a second.
    pub fn pool(mut self, pool: &'a rayon::ThreadPool) -> Self {
        self.pool = Some(pool);
        self
    }
}

impl Renderer<'_> {
    /// The camera and the integrator a render uses, with its sky guide learnt (see
    /// [`sky_guide`]), and the counts of that learning.
    fn camera_and_integrator(&self) -> Result<(PerspectiveCamera, WhittedIntegrator<'_>, RenderStats)> {
        self.camera_and_integrator_sharing(&mut None)
    }

    /// [`Renderer::camera_and_integrator`] for one pass of a progressive render: the guide is
    /// learnt once, by the first pass (`guide` is `None` before it, and receives what it learnt),
    /// and the later ones reuse it. The learning depends only on the scene, the view and the
    /// settings, which every pass of a progression shares (not on its tile share or sample
    /// range), so the passes steer their rays as a one-pass render does.
    fn camera_and_integrator_sharing(
        &self,
        guide: &mut Option<LearntGuide>,
    ) -> Result<(PerspectiveCamera, WhittedIntegrator<'_>, RenderStats)> {
        let spec = self.resolved_camera();
        let camera = PerspectiveCamera::new(&spec, self.width, self.height);
        let pixel_spread = 2.0 * (0.5 * spec.vfov_deg.to_radians()).tan() / self.height as f32;
        let integrator = WhittedIntegrator::new(self.scene, self.settings, spec.eye, pixel_spread);
        let mut stats = RenderStats::new(self.profile);
        if !integrator.wants_sky_guide() {
            return Ok((camera, integrator, stats));
        }
        let learnt = match guide {
            Some(learnt) => learnt.clone(),
            None => {
                let job = SkyGuideJob {
                    integrator: &integrator,
                    camera: &camera,
                    size: (self.width, self.height),
                    stats: &mut stats,
                };
                guide
                    .insert(self.install(|| self.accel.visit(job))?.map(Arc::new))
                    .clone()
            }
        };
        Ok((camera, integrator.with_sky_guide(learnt), stats))
    }

    /// The ray tree of the camera ray through `offset` (0–1 each) within pixel (x, y): every
    /// ray the render traces for that sample, with its hits, lights, Fresnel weights and
    /// contributions ([`TreeRay`]); it draws the first points of the pixel's sample sequences
    /// (lights with a size, sky, glossy lobes), so its radiance is the render's for the pixel's
    /// first sample (the centre, without anti-aliasing).
    pub fn trace_pixel(&self, x: u32, y: u32, offset: [f32; 2]) -> Result<TreeRay> {
        self.validate()?;
        if x >= self.width || y >= self.height {
            return Err(Error::Invalid(format!(
                "pixel ({x}, {y}) is outside the {}x{} image",
                self.width, self.height
            )));
        }
        if !offset.iter().all(|o| (0.0..=1.0).contains(o)) {
            return Err(Error::Invalid(format!(
                "sample position {offset:?} is not inside the pixel (0-1 each)"
            )));
        }
        let (camera, integrator, _) = self.camera_and_integrator()?;
        let mut rays = Vec::with_capacity(1);
        let seed = integrator.settings().seed;
        camera.rays_into(&[(x, y)], &[offset], seed, &mut rays);
        let tree = self.accel.visit(TraceJob {
            integrator: &integrator,
            ray: rays[0],
            samples: path_samples::PathSamples::pixel(x, y, 0, seed),
        });
        Ok(tree)
    }

    /// The albedo and normal guides of this render's image, for a denoiser ([`Guides`]).
    pub fn guides(&self) -> Result<Guides> {
        self.validate()?;
        let (camera, integrator, _) = self.camera_and_integrator()?;
        let job = GuideJob {
            integrator: &integrator,
            camera: &camera,
            width: self.width,
            height: self.height,
        };
        self.install(|| self.accel.visit(job))
    }

    /// The camera of the render at its resolution (to project points into its image).
    pub fn pinhole_camera(&self) -> PerspectiveCamera {
        PerspectiveCamera::new(&self.resolved_camera(), self.width, self.height)
    }
}

/// What a view's sky-guide learning gave: the guide, or `None` when no region needed one.
type LearntGuide = Option<Arc<sky_guide::SkyGuide>>;

struct SkyGuideJob<'r> {
    integrator: &'r WhittedIntegrator<'r>,
    camera: &'r PerspectiveCamera,
    size: (u32, u32),
    stats: &'r mut RenderStats,
}

impl AccelVisitor for SkyGuideJob<'_> {
    type Output = Option<sky_guide::SkyGuide>;

    fn visit<A: Accelerator>(self, accel: &A) -> Self::Output {
        self.integrator
            .learn_sky_guide(accel, self.camera, self.size, self.stats)
    }
}

struct GuideJob<'r> {
    integrator: &'r WhittedIntegrator<'r>,
    camera: &'r PerspectiveCamera,
    width: u32,
    height: u32,
}

impl AccelVisitor for GuideJob<'_> {
    type Output = Guides;

    fn visit<A: Accelerator>(self, accel: &A) -> Guides {
        self.integrator.guides(accel, self.camera, self.width, self.height)
    }
}

struct TraceJob<'r> {
    integrator: &'r WhittedIntegrator<'r>,
    ray: crate::math::Ray,
    /// Which points of the pixel's sample sequences it draws.
    samples: path_samples::PathSamples,
}

impl AccelVisitor for TraceJob<'_> {
    type Output = TreeRay;

    fn visit<A: Accelerator>(self, accel: &A) -> TreeRay {
        self.integrator.trace_tree(accel, &self.ray, self.samples)
    }
}

/// What a render does with each tile.
#[derive(Clone)]
enum TileWork {
    /// Renders its final pixels.
    Final,
    /// Adds these samples of each pixel's sequence to the film's sums (a fixed sample count's
    /// progressive pass).
    AddSamples(std::ops::Range<u32>),
}

struct TileJob<'r, 'a> {
    renderer: &'r Renderer<'a>,
    film: &'r mut Film,
    work: TileWork,
    camera: PerspectiveCamera,
    integrator: &'r WhittedIntegrator<'r>,
}

impl AccelVisitor for TileJob<'_, '_> {
    type Output = RenderStats;

    fn visit<A: Accelerator>(self, accel: &A) -> RenderStats {
        let r = self.renderer;
        let mut tiles = tiles::tiles_of(self.film);
        if let Some(share) = r.share {
            tiles = share.select(tiles).collect();
        }
        let total = tiles.len();
        let done = AtomicUsize::new(0);
        let context = TileContext {
            camera: &self.camera,
            accel,
            integrator: self.integrator,
            aa: r.aa,
            aa_threshold: r.aa_threshold,
            noisy: self.integrator.samples_light(),
            empty_view: EmptyView::new(accel.cull_bounds(), self.integrator.uniform_miss())
                .filter(|_| self.integrator.settings().skip.empty_tiles),
        };
        tiles
            .into_par_iter()
            .map_init(
                || (TileScratch::default(), RenderStats::new(r.profile)),
                |(scratch, stats), (tile, mut rows)| {
                    if r.is_interrupted() {
                        return RenderStats::new(r.profile);
                    }
                    match &self.work {
                        TileWork::Final => context.render_tile(&tile, &mut rows, scratch, stats),
                        TileWork::AddSamples(range) => {
                            context.add_samples_to_tile(&tile, range.clone(), &mut rows, scratch, stats)
                        }
                    }
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Some(cb) = r.progress {
                        cb(n, total);
                    }
                    // Hand the worker's counters over once per tile (cheap: no atomics).
                    std::mem::replace(stats, RenderStats::new(r.profile))
                },
            )
            .reduce(
                || RenderStats::new(r.profile),
                |mut a, b| {
                    a.merge(&b);
                    a
                },
            )
    }
}
