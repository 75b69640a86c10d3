//! Rendering: camera rays over image tiles in parallel, shaded by an integrator, into a film.

mod integrator;
mod interaction;
mod tiles;

pub use integrator::{HeadlightIntegrator, Integrator};
pub use interaction::{surface_interaction, SurfaceInteraction};
pub use tiles::{Tile, TILE_SIZE};

use crate::accel::{Accel, AccelVisitor, Accelerator};
use crate::camera::{CameraSpec, PinholeCamera};
use crate::error::{Error, Result};
use crate::film::Film;
use crate::scene::Scene;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Largest accepted image side, and pixel count (checked before allocating the film).
pub const MAX_IMAGE_SIDE: u32 = 65_536;
/// Largest accepted number of pixels (about 1 GiB of linear film).
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;

/// Renders a scene with a builder-style set of parameters.
///
/// ```no_run
/// # fn main() -> rayme::Result<()> {
/// let scene = rayme::load_scene(std::path::Path::new("scenes/cornell-box.gltf"))?;
/// let accel = rayme::Accel::build(&scene, rayme::Backend::default_available())?;
/// let film = rayme::Renderer::new(&scene, &accel).resolution(320, 240).render()?;
/// rayme::save_film(&film, std::path::Path::new("out.png"))?;
/// # Ok(()) }
/// ```
pub struct Renderer<'a> {
    scene: &'a Scene,
    accel: &'a Accel,
    camera: Option<CameraSpec>,
    width: u32,
    height: u32,
    threads: Option<usize>,
    background: Vec3,
    progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
}

impl<'a> Renderer<'a> {
    /// A renderer for `scene` traced through `accel` (built from the same scene).
    pub fn new(scene: &'a Scene, accel: &'a Accel) -> Self {
        Renderer {
            scene,
            accel,
            camera: None,
            width: 640,
            height: 480,
            threads: None,
            background: Vec3::new(0.05, 0.05, 0.08),
            progress: None,
        }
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

    /// Colour of rays that hit nothing.
    pub fn background(mut self, color: Vec3) -> Self {
        self.background = color;
        self
    }

    /// Called with (tiles done, tiles total) as tiles finish.
    pub fn progress(mut self, callback: &'a (dyn Fn(usize, usize) + Sync)) -> Self {
        self.progress = Some(callback);
        self
    }

    /// The camera this renderer will use.
    pub fn resolved_camera(&self) -> CameraSpec {
        self.camera
            .or_else(|| self.scene.cameras.first().copied())
            .unwrap_or_else(|| CameraSpec::framing(&self.scene.bounds()))
    }

    /// Checks the image size before anything is allocated.
    pub fn validate(&self) -> Result<()> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 {
            return Err(Error::Invalid(format!("image size {w}x{h} has no pixels")));
        }
        if w > MAX_IMAGE_SIDE
            || h > MAX_IMAGE_SIDE
            || u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS
        {
            return Err(Error::Invalid(format!(
                "image size {w}x{h} is too large (at most {MAX_IMAGE_SIDE} per side and {MAX_IMAGE_PIXELS} pixels)"
            )));
        }
        if self.threads == Some(0) {
            return Err(Error::Invalid("--threads must be at least 1".into()));
        }
        self.resolved_camera().validate().map_err(Error::Invalid)
    }

    /// Renders the image.
    pub fn render(&self) -> Result<Film> {
        self.validate()?;
        let integrator = HeadlightIntegrator::new(self.scene, self.background);
        let camera = PinholeCamera::new(&self.resolved_camera(), self.width, self.height);
        let threads = self.threads.unwrap_or_else(rayon::current_num_threads);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .start_handler(|_| crate::accel::prepare_thread())
            .build()
            .map_err(|e| Error::Invalid(format!("cannot start {threads} threads: {e}")))?;
        let job = TileJob {
            renderer: self,
            camera,
            integrator: &integrator,
        };
        Ok(pool.install(|| self.accel.visit(job)))
    }
}

struct TileJob<'r, 'a, I: Integrator> {
    renderer: &'r Renderer<'a>,
    camera: PinholeCamera,
    integrator: &'r I,
}

impl<I: Integrator> AccelVisitor for TileJob<'_, '_, I> {
    type Output = Film;

    fn visit<A: Accelerator>(self, accel: &A) -> Film {
        let r = self.renderer;
        let tiles = tiles::tiles(r.width, r.height);
        let done = AtomicUsize::new(0);
        let rendered: Vec<Vec<Vec3>> = tiles
            .par_iter()
            .map(|tile| {
                let pixels = tiles::render_tile(tile, &self.camera, accel, self.integrator);
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(cb) = r.progress {
                    cb(n, tiles.len());
                }
                pixels
            })
            .collect();
        let mut film = Film::new(r.width, r.height);
        for (tile, pixels) in tiles.iter().zip(rendered) {
            tile.write_into(&mut film, &pixels);
        }
        film
    }
}
