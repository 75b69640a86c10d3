//! The interactive viewer's core, without a window: camera motion, key actions, and
//! progressive refinement. While the view changes it shows a preview (one sample per pixel,
//! camera and shadow rays); once it rests, each frame lands one more pass of the final image
//! over it (a [`Progression`]: an interleaved share of its tiles, or with a fixed sample count
//! the next samples of every pixel, accumulated), so the picture sharpens without starting over
//! and ends equal to `rayme render` with the same settings. `rayme view` puts this in a window (or runs it
//! headless from a script).

pub mod controls;
pub mod hud;
pub mod script;

use crate::accel::{Accel, Backend, BuildOptions};
use crate::camera::CameraSpec;
use crate::error::{Error, Result};
use crate::film::Film;
use crate::render::ray_tree::TreeRay;
use crate::render::{AntiAliasing, Progression, Renderer, WhittedSettings};
use crate::scene::Scene;
use controls::OrbitCamera;
use hud::Hud;
use std::path::PathBuf;
use std::time::Instant;

/// Shares of the tiles the final image lands in, one per frame (a fixed sample count takes
/// [`crate::render::sample_passes`] instead).
pub const REFINEMENT_PASSES: u32 = 16;

/// A key action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// Switch between the Embree and the pure-Rust backend.
    Backend,
    /// One more level of recursion.
    DepthUp,
    /// One level less.
    DepthDown,
    /// Next anti-aliasing mode: none, 4, 8, 16, adaptive.
    CycleAa,
    /// Reflections on or off.
    ToggleReflections,
    /// Refractions on or off.
    ToggleRefractions,
    /// Save the camera as JSON (for `rayme render --camera`).
    SaveCamera,
    /// Render the view at full settings to a file, in the background: the window keeps
    /// answering while the render lands one share per frame.
    RenderFull,
    /// Status lines on or off.
    ToggleHud,
    /// Depth of field on or off (the camera's lens, else one of 1% of the focus distance).
    ToggleDepthOfField,
    /// Leave.
    Quit,
}

impl Key {
    /// The key for a name as scripts and the window use it: b m f t [ ] s r h l q.
    pub fn from_name(name: &str) -> Option<Key> {
        Some(match name {
            "b" => Key::Backend,
            "]" => Key::DepthUp,
            "[" => Key::DepthDown,
            "m" => Key::CycleAa,
            "f" => Key::ToggleReflections,
            "t" => Key::ToggleRefractions,
            "s" => Key::SaveCamera,
            "r" => Key::RenderFull,
            "h" => Key::ToggleHud,
            "l" => Key::ToggleDepthOfField,
            "escape" | "q" => Key::Quit,
            _ => return None,
        })
    }
}

/// Something the user (or a script) does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    /// Turn the eye about the target (degrees).
    Orbit {
        /// About the up axis.
        yaw_deg: f32,
        /// Towards the up axis.
        pitch_deg: f32,
    },
    /// Move across the view (fractions of its height).
    Pan {
        /// Rightwards.
        right: f32,
        /// Upwards.
        up: f32,
    },
    /// Multiply the distance to the target.
    Zoom(f32),
    /// Move in view space (world units).
    Fly {
        /// Rightwards.
        right: f32,
        /// Along world up.
        up: f32,
        /// Along the view.
        forward: f32,
    },
    /// A key action.
    Key(Key),
    /// The window's new size in pixels.
    Resize(u32, u32),
    /// Trace the ray tree of this pixel and draw it over the image (until the view changes).
    Trace(u32, u32),
    /// Focus on the surface this pixel sees (the depth of field's focal plane goes through it).
    Focus(u32, u32),
}

/// What the viewer renders with.
#[derive(Clone, Debug)]
pub struct ViewSettings {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The integrator's settings at full quality (depth, scales, background...).
    pub whitted: WhittedSettings,
    /// Anti-aliasing at full quality.
    pub aa: AntiAliasing,
    /// Adaptive AA threshold.
    pub aa_threshold: f32,
    /// Reflected rays traced.
    pub reflections: bool,
    /// Refracted rays traced.
    pub refractions: bool,
    /// Worker threads (all cores when `None`).
    pub threads: Option<usize>,
    /// How the acceleration structures are built.
    pub build: BuildOptions,
    /// Where `S` saves the camera.
    pub camera_file: PathBuf,
    /// Where `R` writes the full render.
    pub render_file: PathBuf,
    /// The preview, while the view moves, traces one ray per `preview_scale` × `preview_scale`
    /// pixels ([`Renderer::preview_scale`]); `None`: [`ViewSettings::auto_preview_scale`] of
    /// the current size. The refinement is at full resolution.
    pub preview_scale: Option<u32>,
}

/// Pixels a moving view's preview traces at most, by default: the size previews keep tens of
/// frames a second at on two cores (640×360).
pub const PREVIEW_PIXELS: u64 = 640 * 360;

impl ViewSettings {
    /// The smallest preview scale that keeps a `width` × `height` view's preview within
    /// [`PREVIEW_PIXELS`].
    pub fn auto_preview_scale(width: u32, height: u32) -> u32 {
        (1..crate::render::MAX_PREVIEW_SCALE)
            .find(|&k| u64::from(width.div_ceil(k)) * u64::from(height.div_ceil(k)) <= PREVIEW_PIXELS)
            .unwrap_or(crate::render::MAX_PREVIEW_SCALE)
    }

    /// The preview scale in use at the current size.
    pub fn preview_scale(&self) -> u32 {
        self.preview_scale
            .unwrap_or_else(|| ViewSettings::auto_preview_scale(self.width, self.height))
    }
}

/// What the last frame did.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameReport {
    /// Seconds it took to render.
    pub seconds: f64,
    /// Rays it traced.
    pub rays: u64,
    /// Whether it was a preview (the view had changed).
    pub preview: bool,
}

/// The viewer.
pub struct Viewer<'s> {
    scene: &'s Scene,
    accels: Vec<(Backend, Accel<'s>)>,
    backend: Backend,
    orbit: OrbitCamera,
    /// Current settings.
    pub settings: ViewSettings,
    film: Film,
    /// The refinement of the current view since its preview; `None` when a preview is due.
    progression: Option<Progression>,
    last: FrameReport,
    message: String,
    hud_on: bool,
    hud: Hud,
    quit: bool,
    /// The traced pixel and its ray tree, drawn over the image.
    traced: Option<(u32, u32, TreeRay)>,
    /// The lens when depth of field is on, and the one `L` turns on.
    lens: Lens,
    /// Worker threads kept from frame to frame.
    pool: rayon::ThreadPool,
    /// The full render `R` asked for, landing in the background.
    job: Option<RenderJob>,
}

/// A full render of one view, made in shares between the viewer's frames so the window never
/// waits for it; written when its last share lands.
struct RenderJob {
    /// The view and settings as they were when `R` was pressed.
    camera: CameraSpec,
    settings: ViewSettings,
    backend: Backend,
    film: Film,
    /// Its passes (the preview skipped).
    progression: Progression,
}

/// The viewer's depth of field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lens {
    /// Whether the camera has its lens (else it is a pinhole).
    pub on: bool,
    /// Lens radius when on; `None`: 1% of the focus distance.
    pub aperture_radius: Option<f32>,
    /// Depth of the focal plane; `None`: the target's.
    pub focus_distance: Option<f32>,
}

impl<'s> Viewer<'s> {
    /// A viewer of `scene` from `camera`, tracing with `backend`.
    pub fn new(scene: &'s Scene, backend: Backend, camera: &CameraSpec, settings: ViewSettings) -> Result<Viewer<'s>> {
        camera.validate().map_err(Error::Invalid)?;
        let accel = Accel::build_with(scene, backend, settings.build)?;
        // The film is allocated once the size is known to be sane.
        let film = Film::new(0, 0);
        let pool = Renderer::new(scene, &accel)
            .threads(settings.threads.unwrap_or_else(rayon::current_num_threads))
            .thread_pool()?;
        let mut viewer = Viewer {
            scene,
            accels: vec![(backend, accel)],
            backend,
            orbit: OrbitCamera::from_spec(camera),
            settings,
            film,
            progression: None,
            last: FrameReport::default(),
            message: String::new(),
            hud_on: true,
            hud: Hud::load(),
            quit: false,
            traced: None,
            lens: Lens {
                on: camera.aperture_radius > 0.0,
                aperture_radius: (camera.aperture_radius > 0.0).then_some(camera.aperture_radius),
                focus_distance: camera.focus_distance,
            },
            pool,
            job: None,
        };
        viewer.renderer().validate()?;
        viewer.film = Film::new(viewer.settings.width, viewer.settings.height);
        Ok(viewer)
    }

    /// The depth of field.
    pub fn lens(&self) -> Lens {
        self.lens
    }

    /// The camera now, with its lens when depth of field is on.
    pub fn camera(&self) -> CameraSpec {
        let spec = self.orbit.spec();
        if !self.lens.on {
            return spec;
        }
        let focus = self
            .lens
            .focus_distance
            .unwrap_or_else(|| spec.eye.distance(spec.target));
        CameraSpec {
            aperture_radius: self.lens.aperture_radius.unwrap_or(0.01 * focus),
            focus_distance: Some(focus),
            ..spec
        }
    }

    /// The backend now.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// Whether the user asked to leave.
    pub fn wants_quit(&self) -> bool {
        self.quit
    }

    /// Whether there is nothing left to do: the image is final and no full render is pending.
    pub fn is_idle(&self) -> bool {
        self.image_is_final() && self.job.is_none()
    }

    /// Whether the image shown is final (nothing left to refine).
    pub fn image_is_final(&self) -> bool {
        self.progression.as_ref().is_some_and(Progression::is_complete)
    }

    /// Whether a full render (`R`) is still landing, and how many of its shares have.
    pub fn pending_render(&self) -> Option<u32> {
        self.job.as_ref().map(|j| j.progression.done().unwrap_or(0))
    }

    /// The last frame's report.
    pub fn last_frame(&self) -> FrameReport {
        self.last
    }

    /// The film as it stands.
    pub fn film(&self) -> &Film {
        &self.film
    }

    /// The renderer for the current view at full settings.
    fn renderer(&self) -> Renderer<'_> {
        self.renderer_for(&self.settings, self.camera(), self.backend)
    }

    /// The renderer for `camera` with `s` on `backend` (built).
    fn renderer_for(&self, s: &ViewSettings, camera: CameraSpec, backend: Backend) -> Renderer<'_> {
        let accel = &self.accels.iter().find(|(b, _)| *b == backend).expect("built").1;
        let mut whitted = s.whitted;
        if !s.reflections {
            whitted.reflection_scale = 0.0;
        }
        if !s.refractions {
            whitted.refraction_scale = 0.0;
        }
        let mut r = Renderer::new(self.scene, accel)
            .resolution(s.width, s.height)
            .camera(camera)
            .with_settings(whitted)
            .anti_aliasing(s.aa)
            .aa_threshold(s.aa_threshold)
            .preview_scale(s.preview_scale())
            .pool(&self.pool);
        if let Some(t) = s.threads {
            r = r.threads(t);
        }
        r
    }

    /// Applies an input; a change of view or settings starts a new preview.
    pub fn apply(&mut self, input: Input) -> Result<()> {
        let mut changed = true;
        match input {
            Input::Orbit { yaw_deg, pitch_deg } => self.orbit.orbit(yaw_deg, pitch_deg),
            Input::Pan { right, up } => self.orbit.pan(right, up),
            Input::Zoom(f) => self.orbit.zoom(f),
            Input::Fly { right, up, forward } => self.orbit.fly(right, up, forward),
            Input::Resize(w, h) => {
                if (w, h) == (self.settings.width, self.settings.height) || w == 0 || h == 0 {
                    return Ok(());
                }
                self.settings.width = w;
                self.settings.height = h;
                self.renderer().validate()?;
                self.film = Film::new(w, h);
            }
            Input::Key(key) => changed = self.key(key)?,
            Input::Trace(x, y) => {
                let tree = self.renderer().trace_pixel(x, y, [0.5, 0.5])?;
                self.message = format!(
                    "pixel ({x}, {y}): {} rays, radiance ({:.3}, {:.3}, {:.3}) (rayme trace-pixel for the details)",
                    tree.count(),
                    tree.radiance[0],
                    tree.radiance[1],
                    tree.radiance[2]
                );
                self.traced = Some((x, y, tree));
                return Ok(());
            }
            Input::Focus(x, y) => {
                // Through the lens centre: the surface the pixel shows sharp.
                let tree = self
                    .renderer()
                    .camera(self.orbit.spec())
                    .trace_pixel(x, y, [0.5, 0.5])?;
                let Some(hit) = &tree.hit else {
                    self.message = format!("pixel ({x}, {y}) sees nothing to focus on");
                    return Ok(());
                };
                let spec = self.orbit.spec();
                let forward = (spec.target - spec.eye).normalize();
                let depth = (glam::Vec3::from_array(hit.point) - spec.eye).dot(forward);
                if depth.is_nan() || depth <= 0.0 {
                    return Ok(());
                }
                self.lens.focus_distance = Some(depth);
                self.lens.on = true;
                self.message = format!("focus at depth {depth:.3} (pixel ({x}, {y}))");
            }
        }
        if changed {
            self.progression = None;
            self.traced = None;
        }
        Ok(())
    }

    /// A key action; returns whether the image must be redone.
    fn key(&mut self, key: Key) -> Result<bool> {
        let s = &mut self.settings;
        match key {
            Key::Backend => {
                let next = match self.backend {
                    Backend::Embree => Backend::Bvh,
                    Backend::Bvh if Backend::Embree.is_available() => Backend::Embree,
                    Backend::Bvh => {
                        self.message = "only the bvh backend is in this build".into();
                        return Ok(false);
                    }
                };
                if !self.accels.iter().any(|(b, _)| *b == next) {
                    self.accels
                        .push((next, Accel::build_with(self.scene, next, self.settings.build)?));
                }
                self.backend = next;
                self.message = format!("backend {next}");
            }
            Key::DepthUp => {
                s.whitted.max_depth = (s.whitted.max_depth + 1).min(16);
                self.message = format!("max depth {}", s.whitted.max_depth);
            }
            Key::DepthDown => {
                s.whitted.max_depth = s.whitted.max_depth.saturating_sub(1);
                self.message = format!("max depth {}", s.whitted.max_depth);
            }
            Key::CycleAa => {
                s.aa = match s.aa {
                    AntiAliasing::None => AntiAliasing::X4,
                    AntiAliasing::X4 => AntiAliasing::X8,
                    AntiAliasing::X8 => AntiAliasing::X16,
                    AntiAliasing::X16 => AntiAliasing::Adaptive,
                    AntiAliasing::Adaptive | AntiAliasing::Reference | AntiAliasing::Samples(_) => AntiAliasing::None,
                };
                self.message = format!("anti-aliasing {}", s.aa);
            }
            Key::ToggleReflections => {
                s.reflections = !s.reflections;
                self.message = format!("reflections {}", on_off(s.reflections));
            }
            Key::ToggleRefractions => {
                s.refractions = !s.refractions;
                self.message = format!("refractions {}", on_off(s.refractions));
            }
            Key::SaveCamera => {
                let path = s.camera_file.clone();
                self.orbit.spec().save(&path)?;
                self.message = format!("saved the camera to {} (rayme render --camera)", path.display());
                return Ok(false);
            }
            Key::RenderFull => {
                let path = self.settings.render_file.clone();
                if self.image_is_final() {
                    crate::image_io::save_film(&self.film, &path)?;
                    self.message = format!("rendered the view to {}", path.display());
                } else {
                    let (camera, settings) = (self.camera(), self.settings.clone());
                    let progression = self
                        .renderer_for(&settings, camera, self.backend)
                        .progression(REFINEMENT_PASSES)
                        .skip_preview();
                    self.job = Some(RenderJob {
                        camera,
                        film: Film::new(settings.width, settings.height),
                        settings,
                        backend: self.backend,
                        progression,
                    });
                    self.message = format!("rendering the view to {} in the background", path.display());
                }
                return Ok(false);
            }
            Key::ToggleHud => {
                self.hud_on = !self.hud_on;
                return Ok(false);
            }
            Key::ToggleDepthOfField => {
                self.lens.on = !self.lens.on;
                self.message = format!("depth of field {}", on_off(self.lens.on));
            }
            Key::Quit => {
                self.quit = true;
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Does the next piece of work: the preview when the view changed, else the next pass of
    /// the final image (a share of its tiles, or more samples of every pixel). Returns whether
    /// the image changed (false once it is final).
    pub fn step(&mut self) -> Result<bool> {
        let start = Instant::now();
        let mut progression = match self.progression.take() {
            None => self.renderer().progression(REFINEMENT_PASSES),
            // A pending full render lands its passes before the view refines further; a moved
            // view's preview still comes first, so the window keeps answering.
            Some(p) if self.job.is_some() || p.is_complete() => {
                self.progression = Some(p);
                return match self.job {
                    Some(_) => self.job_step(),
                    None => Ok(false),
                };
            }
            Some(p) => p,
        };
        // The film is written while the renderer borrows the rest of the viewer.
        let mut film = std::mem::replace(&mut self.film, Film::new(0, 0));
        let result = progression.render_next(&self.renderer(), &mut film);
        self.film = film;
        let preview = progression.done() == Some(0);
        self.progression = Some(progression);
        let stats = result?;
        self.last = FrameReport {
            seconds: start.elapsed().as_secs_f64(),
            rays: stats.total_rays(),
            preview,
        };
        Ok(true)
    }

    /// Lands the next pass of the pending full render, and writes it once complete. Returns
    /// false: the image shown did not change.
    fn job_step(&mut self) -> Result<bool> {
        let Some(mut job) = self.job.take() else {
            return Ok(false);
        };
        let renderer = self.renderer_for(&job.settings, job.camera, job.backend);
        job.progression.render_next(&renderer, &mut job.film)?;
        if !job.progression.is_complete() {
            self.job = Some(job);
            return Ok(false);
        }
        let path = &job.settings.render_file;
        crate::image_io::save_film(&job.film, path)?;
        self.message = format!("rendered the view to {}", path.display());
        Ok(false)
    }

    /// The status lines: speed and state, settings, the last action.
    pub fn status_lines(&self) -> Vec<String> {
        let f = self.last;
        let progression = self.progression.as_ref();
        let state = match progression.and_then(|p| p.done().map(|done| (p, done))) {
            None | Some((_, 0)) if self.settings.preview_scale() > 1 => {
                format!("preview 1/{}", self.settings.preview_scale())
            }
            None | Some((_, 0)) => "preview".to_string(),
            Some((p, _)) if p.is_complete() => "final".to_string(),
            Some((p, done)) => match p.samples() {
                Some((have, of)) => format!("refining {have}/{of} samples"),
                None => format!("refining {done}/{}", p.passes()),
            },
        };
        let fps = if f.seconds > 0.0 { 1.0 / f.seconds } else { 0.0 };
        let mrays = if f.seconds > 0.0 {
            f.rays as f64 / f.seconds / 1e6
        } else {
            0.0
        };
        let s = &self.settings;
        let aa = if s.aa == AntiAliasing::Adaptive {
            format!("adaptive@{}", s.aa_threshold)
        } else {
            s.aa.to_string()
        };
        let mut lines = vec![
            format!("{fps:.1} fps  {mrays:.1} Mrays/s  {state}  {}x{}", s.width, s.height),
            format!(
                "{}  depth {}  aa {aa}  reflections {}  refractions {}  depth of field {}",
                self.backend,
                s.whitted.max_depth,
                on_off(s.reflections),
                on_off(s.refractions),
                on_off(self.lens.on)
            ),
        ];
        if !self.message.is_empty() {
            lines.push(self.message.clone());
        }
        if let Some(job) = &self.job {
            let done = job.progression.done().unwrap_or(0);
            lines.push(format!("background render {done}/{}", job.progression.passes()));
        }
        lines
    }

    /// The traced pixel's ray tree, if one is shown.
    pub fn traced(&self) -> Option<&TreeRay> {
        self.traced.as_ref().map(|t| &t.2)
    }

    /// The frame to show, 0RGB per pixel, with the traced rays and the status lines when they
    /// are on.
    pub fn framebuffer(&self, out: &mut Vec<u32>) {
        match &self.traced {
            None => self
                .pool
                .install(|| crate::color::encode_srgb8_0rgb(self.film.pixels(), out)),
            Some((x, y, tree)) => {
                let mut bytes = self.film.to_srgb8();
                let camera = self.renderer().pinhole_camera();
                let far = 2.0 * self.scene.bounds().diagonal().max(1e-3);
                let mut canvas = crate::overlay::Canvas {
                    pixels: &mut bytes,
                    width: self.settings.width,
                    height: self.settings.height,
                };
                canvas.ray_tree(&camera, tree, far);
                canvas.cross(*x, *y, [255, 255, 255]);
                out.clear();
                out.extend(
                    bytes
                        .chunks_exact(3)
                        .map(|c| (u32::from(c[0]) << 16) | (u32::from(c[1]) << 8) | u32::from(c[2])),
                );
            }
        }
        if self.hud_on {
            self.hud.draw(out, self.settings.width as usize, &self.status_lines());
        }
    }

    /// Whether the status lines can be drawn (a font was found).
    pub fn hud_has_font(&self) -> bool {
        self.hud.has_font()
    }
}

fn on_off(on: bool) -> &'static str {
    if on {
        "on"
    } else {
        "off"
    }
}

/// 0RGB pixels as 8-bit RGB.
pub fn rgb8(pixels: &[u32]) -> Vec<u8> {
    pixels
        .iter()
        .flat_map(|p| [(p >> 16) as u8, (p >> 8) as u8, *p as u8])
        .collect()
}
