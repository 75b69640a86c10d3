//! `rayme view`: the interactive viewer in a window (winit + softbuffer), or headless from a
//! script. The viewer itself lives in `rayme::viewer`; this is the shell around it.

use super::args::{load_lit_scene, resolve_camera, whitted_settings, CameraArgs, ImageArgs, ShadingArgs};
use super::print_stdout;
use clap::Args;
use rayme::error::{Error, Result};
use rayme::viewer::script::{self, Step};
use rayme::viewer::{rgb8, Input, Key, ViewSettings, Viewer};
use std::path::PathBuf;
use std::rc::Rc;
use std::time::Instant;

#[derive(Args)]
pub struct ViewArgs {
    /// Scene file.
    pub scene: PathBuf,
    #[command(flatten)]
    pub image: ImageArgs,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub shading: ShadingArgs,
    /// Where S saves the camera (JSON for `rayme render --camera`).
    #[arg(long, value_name = "FILE", default_value = "rayme-camera.json")]
    pub save_camera: PathBuf,
    /// Where R writes the view rendered at full settings.
    #[arg(long, value_name = "FILE", default_value = "rayme-view.png")]
    pub render_output: PathBuf,
    /// Drive the viewer from a script of camera moves and keys (one a frame; see
    /// rayme::viewer::script).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Stop after this many frames (default with --script: when the script is done and the
    /// image final).
    #[arg(long, value_name = "N")]
    pub max_frames: Option<u64>,
    /// Write the last frame shown to this PNG when the viewer stops (in a window: read back
    /// from the window).
    #[arg(long, value_name = "FILE")]
    pub screenshot: Option<PathBuf>,
    /// No window: run the viewer offscreen (needs --script or --max-frames).
    #[arg(long)]
    pub headless: bool,
    /// Print every frame's status line to stdout, and a summary at the end.
    #[arg(long)]
    pub report: bool,
    /// While the view moves, trace one ray per N × N pixels (1-8; default: the smallest N
    /// that keeps the preview within 640×360 pixels). Once the view rests, the image refines
    /// at full resolution as before.
    #[arg(long, value_name = "N")]
    pub preview_scale: Option<u32>,
}

pub fn view(args: ViewArgs) -> Result<()> {
    if let Some(path) = &args.screenshot {
        if rayme::image_io::ImageFormat::from_path(path)? != rayme::image_io::ImageFormat::Png {
            return Err(Error::parse(path, "screenshots are 8-bit; name it .png"));
        }
    }
    if args.headless && args.script.is_none() && args.max_frames.is_none() {
        return Err(Error::Invalid(
            "--headless needs --script or --max-frames to know when to stop".into(),
        ));
    }
    args.image.check()?;
    let steps = args.script.as_deref().map(script::load).transpose()?;
    let scene = load_lit_scene(&args.scene, &args.shading, true)?;
    let default_camera = scene.default_camera();
    let camera = resolve_camera(&args.camera, default_camera)?;
    let aa = args.shading.anti_aliasing_or(rayme::render::AntiAliasing::None);
    let settings = ViewSettings {
        width: args.image.width,
        height: args.image.height,
        whitted: whitted_settings(&args.shading, aa),
        aa,
        aa_threshold: args.shading.aa_threshold,
        reflections: true,
        refractions: true,
        threads: args.image.threads,
        build: args.image.build_options(&scene, None),
        camera_file: args.save_camera.clone(),
        render_file: args.render_output.clone(),
        preview_scale: args.preview_scale,
    };
    let backend = args.image.backend();
    args.shading
        .files
        .check_footprint(&scene, backend, &settings.build, args.image.width, args.image.height)?;
    let viewer = Viewer::new(&scene, backend, &camera, settings)?;
    let driver = Driver {
        steps: steps.unwrap_or_default(),
        next: 0,
        waiting: 0,
        frames: 0,
        limit: args.max_frames,
        scripted: args.script.is_some(),
        report: args.report,
        log: FrameLog::default(),
        started: None,
    };
    if args.headless {
        run_headless(viewer, driver, args.screenshot.as_deref())
    } else {
        run_window(viewer, driver, args.screenshot.clone())
    }
}

/// Feeds the script to the viewer frame by frame and decides when to stop.
struct Driver {
    steps: Vec<Step>,
    next: usize,
    waiting: u32,
    frames: u64,
    limit: Option<u64>,
    scripted: bool,
    report: bool,
    log: FrameLog,
    started: Option<Instant>,
}

impl Driver {
    /// The script's input for this frame, if any (one a frame, so moves render as a user's do).
    fn input(&mut self) -> Option<Input> {
        if self.waiting > 0 {
            self.waiting -= 1;
            return None;
        }
        let step = *self.steps.get(self.next)?;
        self.next += 1;
        match step {
            Step::Input(i) => Some(i),
            Step::Wait(n) => {
                self.waiting = n.saturating_sub(1);
                None
            }
        }
    }

    /// Whether to stop after the frame just done.
    fn done(&self, viewer: &Viewer) -> bool {
        if viewer.wants_quit() {
            return true;
        }
        match self.limit {
            Some(limit) => self.frames >= limit,
            None => self.scripted && self.next >= self.steps.len() && self.waiting == 0 && viewer.is_idle(),
        }
    }

    /// Marks the start of a frame (for the frame-time log).
    fn start_frame(&mut self) {
        self.started = Some(Instant::now());
    }

    /// One frame: the script's input, then the viewer's next piece of work (the caller logs the
    /// frame's whole time, showing included, with `FrameLog::shown`).
    fn frame(&mut self, viewer: &mut Viewer) -> Result<bool> {
        let input = self.input();
        if let Some(input) = input {
            viewer.apply(input)?;
        }
        let rendered = viewer.step()?;
        self.frames += 1;
        if rendered {
            self.log.add(viewer.last_frame());
            if self.report {
                print_stdout(&format!("frame {}: {}\n", self.frames, viewer.status_lines()[0]));
            }
        }
        // An input can change what is shown (a traced pixel) without new rendering.
        Ok(rendered || input.is_some())
    }
}

/// Frame times, for the summary.
#[derive(Default)]
struct FrameLog {
    /// Render time of each preview frame.
    preview_s: Vec<f64>,
    preview_rays: u64,
    /// Whole time of each preview frame: input, render, framebuffer, status lines, showing.
    preview_frame_s: Vec<f64>,
    refine_s: f64,
    /// The frame being logged is a preview, its whole time not yet known.
    open_preview: bool,
}

impl FrameLog {
    /// Logs a rendered frame (its whole time follows from [`FrameLog::shown`]).
    fn add(&mut self, f: rayme::viewer::FrameReport) {
        if f.preview {
            self.preview_s.push(f.seconds);
            self.preview_rays += f.rays;
        } else {
            self.refine_s += f.seconds;
        }
        self.open_preview = f.preview;
    }

    /// The whole time of the frame just shown.
    fn shown(&mut self, seconds: f64) {
        if std::mem::take(&mut self.open_preview) {
            self.preview_frame_s.push(seconds);
        }
    }

    fn summary(&self, frames: u64) -> String {
        let rate = |times: &[f64]| {
            let total: f64 = times.iter().sum();
            if total > 0.0 {
                times.len() as f64 / total
            } else {
                0.0
            }
        };
        let median = |times: &[f64]| {
            let mut sorted = times.to_vec();
            sorted.sort_by(f64::total_cmp);
            sorted.get(sorted.len() / 2).copied().unwrap_or(0.0)
        };
        let render_total: f64 = self.preview_s.iter().sum();
        format!(
            "{frames} frames: {} previews at {:.1} fps (whole frames, median {:.2} ms; rendering alone {:.1} fps, {:.1} Mrays/s); refinement {:.3} s\n",
            self.preview_s.len(),
            rate(&self.preview_frame_s),
            median(&self.preview_frame_s) * 1e3,
            rate(&self.preview_s),
            if render_total > 0.0 { self.preview_rays as f64 / render_total / 1e6 } else { 0.0 },
            self.refine_s
        )
    }
}

fn write_screenshot(path: &std::path::Path, pixels: &[u32], width: u32, height: u32) -> Result<()> {
    let pending = rayme::atomic_write::PendingOutput::create(path)?;
    rayme::image_io::write_rgb8_png(&rgb8(pixels), width, height, pending)
}

fn run_headless(mut viewer: Viewer, mut driver: Driver, screenshot: Option<&std::path::Path>) -> Result<()> {
    let start = Instant::now();
    let mut pixels = Vec::new();
    loop {
        driver.start_frame();
        if driver.frame(&mut viewer)? {
            // What a window would show, so frame times include it.
            viewer.framebuffer(&mut pixels);
            std::hint::black_box(&pixels);
        }
        if let Some(t) = driver.started {
            driver.log.shown(t.elapsed().as_secs_f64());
        }
        if driver.done(&viewer) {
            break;
        }
        if driver.limit.is_none() && !driver.scripted {
            break;
        }
    }
    if driver.report {
        print_stdout(&driver.log.summary(driver.frames));
        print_stdout(&format!("wall {:.3} s\n", start.elapsed().as_secs_f64()));
    }
    if let Some(path) = screenshot {
        viewer.framebuffer(&mut pixels);
        write_screenshot(path, &pixels, viewer.settings.width, viewer.settings.height)?;
    }
    Ok(())
}

/// Mouse and keys held in the window.
#[derive(Default)]
struct Pointer {
    left: bool,
    /// The left button went down here and has not moved since (a click, not a drag).
    pressed_at: Option<(f64, f64)>,
    middle: bool,
    right: bool,
    shift: bool,
    control: bool,
    at: Option<(f64, f64)>,
    /// Fly keys held with the right button: right, up, forward (−1, 0, 1 each).
    fly: [i8; 3],
}

struct App<'s> {
    viewer: Viewer<'s>,
    driver: Driver,
    screenshot: Option<PathBuf>,
    window: Option<Rc<winit::window::Window>>,
    surface: Option<softbuffer::Surface<Rc<winit::window::Window>, Rc<winit::window::Window>>>,
    pixels: Vec<u32>,
    pointer: Pointer,
    error: Option<Error>,
    shown: bool,
}

fn window_error(e: impl std::fmt::Display) -> Error {
    Error::Invalid(format!("cannot open a window: {e} (no display? try --headless)"))
}

fn run_window(viewer: Viewer, driver: Driver, screenshot: Option<PathBuf>) -> Result<()> {
    let event_loop = winit::event_loop::EventLoop::new().map_err(window_error)?;
    let mut app = App {
        viewer,
        driver,
        screenshot,
        window: None,
        surface: None,
        pixels: Vec::new(),
        pointer: Pointer::default(),
        error: None,
        shown: false,
    };
    event_loop.run_app(&mut app).map_err(window_error)?;
    if app.driver.report {
        print_stdout(&app.driver.log.summary(app.driver.frames));
    }
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl App<'_> {
    fn fail(&mut self, event_loop: &winit::event_loop::ActiveEventLoop, e: Error) {
        self.error.get_or_insert(e);
        event_loop.exit();
    }

    /// Presents the viewer's frame in the window.
    fn present(&mut self) -> std::result::Result<(), String> {
        let (Some(window), Some(surface)) = (&self.window, &mut self.surface) else {
            return Ok(());
        };
        self.viewer.framebuffer(&mut self.pixels);
        let (w, h) = (self.viewer.settings.width, self.viewer.settings.height);
        let (Some(nw), Some(nh)) = (std::num::NonZeroU32::new(w), std::num::NonZeroU32::new(h)) else {
            return Ok(());
        };
        surface.resize(nw, nh).map_err(|e| e.to_string())?;
        let mut buffer = surface.buffer_mut().map_err(|e| e.to_string())?;
        if buffer.len() == self.pixels.len() {
            buffer.copy_from_slice(&self.pixels);
        }
        buffer.present().map_err(|e| e.to_string())?;
        window.set_title(&format!("rayme — {}", self.viewer.status_lines().join(" · ")));
        self.shown = true;
        Ok(())
    }

    fn key(&mut self, key: &winit::keyboard::Key, pressed: bool) -> Option<Input> {
        use winit::keyboard::{Key as K, NamedKey};
        let name = match key {
            K::Character(c) => c.to_lowercase(),
            K::Named(NamedKey::Escape) => "escape".into(),
            K::Named(NamedKey::Shift) => {
                self.pointer.shift = pressed;
                return None;
            }
            K::Named(NamedKey::Control) => {
                self.pointer.control = pressed;
                return None;
            }
            _ => return None,
        };
        // With the right button held, W A S D Q E fly; otherwise keys are actions.
        let axis = match name.as_str() {
            "d" => Some((0, 1)),
            "a" => Some((0, -1)),
            "e" => Some((1, 1)),
            "q" => Some((1, -1)),
            "w" => Some((2, 1)),
            "s" => Some((2, -1)),
            _ => None,
        };
        if let Some((i, sign)) = axis {
            if self.pointer.right || self.pointer.fly[i] != 0 {
                self.pointer.fly[i] = if pressed { sign } else { 0 };
                return None;
            }
        }
        if !pressed {
            return None;
        }
        Key::from_name(&name).map(Input::Key)
    }
}

impl winit::application::ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &winit::event_loop::ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let size = winit::dpi::PhysicalSize::new(self.viewer.settings.width, self.viewer.settings.height);
        let attributes = winit::window::Window::default_attributes()
            .with_title("rayme")
            .with_inner_size(size)
            .with_resizable(true);
        let created = event_loop
            .create_window(attributes)
            .map_err(window_error)
            .and_then(|w| {
                let w = Rc::new(w);
                let context = softbuffer::Context::new(w.clone()).map_err(window_error)?;
                let surface = softbuffer::Surface::new(&context, w.clone()).map_err(window_error)?;
                Ok((w, surface))
            });
        match created {
            Ok((w, surface)) => {
                self.window = Some(w);
                self.surface = Some(surface);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(
        &mut self,
        event_loop: &winit::event_loop::ActiveEventLoop,
        _id: winit::window::WindowId,
        event: winit::event::WindowEvent,
    ) {
        use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
        let input = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                None
            }
            WindowEvent::Resized(size) => Some(Input::Resize(size.width, size.height)),
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.present() {
                    self.fail(event_loop, window_error(e));
                }
                None
            }
            WindowEvent::KeyboardInput { event, .. } => {
                self.key(&event.logical_key, event.state == ElementState::Pressed)
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let down = state == ElementState::Pressed;
                match button {
                    MouseButton::Left => {
                        self.pointer.left = down;
                        if down {
                            self.pointer.pressed_at = self.pointer.at;
                        } else if let Some((x, y)) = self.pointer.pressed_at.take() {
                            if x >= 0.0 && y >= 0.0 {
                                let (w, h) = (self.viewer.settings.width, self.viewer.settings.height);
                                let (px, py) = (x as u32, y as u32);
                                if px < w && py < h {
                                    // A click traces the pixel's rays; with Ctrl it focuses there.
                                    let input = if self.pointer.control {
                                        Input::Focus(px, py)
                                    } else {
                                        Input::Trace(px, py)
                                    };
                                    if let Err(e) = self.viewer.apply(input) {
                                        self.fail(event_loop, e);
                                    }
                                    if let Some(w) = &self.window {
                                        w.request_redraw();
                                    }
                                }
                            }
                        }
                    }
                    MouseButton::Middle => self.pointer.middle = down,
                    MouseButton::Right => {
                        self.pointer.right = down;
                        if !down {
                            self.pointer.fly = [0; 3];
                        }
                    }
                    _ => {}
                }
                None
            }
            WindowEvent::CursorMoved { position, .. } => {
                let last = self.pointer.at.replace((position.x, position.y));
                if self.pointer.left && last != Some((position.x, position.y)) {
                    self.pointer.pressed_at = None;
                }
                let height = f64::from(self.viewer.settings.height.max(1));
                match last {
                    Some((x, y)) if self.pointer.middle || (self.pointer.left && self.pointer.shift) => {
                        Some(Input::Pan {
                            right: (-(position.x - x) / height) as f32,
                            up: ((position.y - y) / height) as f32,
                        })
                    }
                    Some((x, y)) if self.pointer.left || self.pointer.right => Some(Input::Orbit {
                        yaw_deg: (-(position.x - x) * 0.3) as f32,
                        pitch_deg: ((position.y - y) * 0.3) as f32,
                    }),
                    _ => None,
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                };
                Some(Input::Zoom(0.9f32.powf(lines)))
            }
            _ => None,
        };
        if let Some(input) = input {
            if let Err(e) = self.viewer.apply(input) {
                self.fail(event_loop, e);
            }
        }
    }

    fn about_to_wait(&mut self, event_loop: &winit::event_loop::ActiveEventLoop) {
        if self.window.is_none() || self.error.is_some() {
            return;
        }
        let fly = self.pointer.fly;
        if fly != [0; 3] {
            // A tenth of the distance to the target per frame.
            let speed = 0.1 * (self.viewer.camera().target - self.viewer.camera().eye).length();
            let input = Input::Fly {
                right: f32::from(fly[0]) * speed,
                up: f32::from(fly[1]) * speed,
                forward: f32::from(fly[2]) * speed,
            };
            if let Err(e) = self.viewer.apply(input) {
                return self.fail(event_loop, e);
            }
        }
        self.driver.start_frame();
        match self.driver.frame(&mut self.viewer) {
            Err(e) => return self.fail(event_loop, e),
            Ok(changed) => {
                if changed || !self.shown {
                    if let Err(e) = self.present() {
                        return self.fail(event_loop, window_error(e));
                    }
                }
            }
        }
        if let Some(t) = self.driver.started {
            self.driver.log.shown(t.elapsed().as_secs_f64());
        }
        if self.driver.done(&self.viewer)
            && (self.driver.scripted || self.driver.limit.is_some() || self.viewer.wants_quit())
        {
            if let (Some(path), Some(surface)) = (self.screenshot.clone(), &mut self.surface) {
                // Read back what the window shows, not what was sent to it.
                match surface.fetch() {
                    Ok(pixels) => {
                        let (w, h) = (self.viewer.settings.width, self.viewer.settings.height);
                        if let Err(e) = write_screenshot(&path, &pixels, w, h) {
                            return self.fail(event_loop, e);
                        }
                    }
                    Err(e) => return self.fail(event_loop, window_error(format!("reading the window back: {e}"))),
                }
            }
            event_loop.exit();
            return;
        }
        let busy =
            !self.viewer.is_idle() || self.pointer.fly != [0; 3] || self.driver.scripted || self.driver.limit.is_some();
        event_loop.set_control_flow(if busy {
            winit::event_loop::ControlFlow::Poll
        } else {
            winit::event_loop::ControlFlow::Wait
        });
    }
}
