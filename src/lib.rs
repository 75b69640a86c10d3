//! rayme — a fast, accurate Whitted-style ray tracer.
//!
//! Data flows one way: [`load`] a file into a [`Scene`], build an [`Accel`] (Embree 4 or the
//! pure-Rust BVH) over it, [`Renderer`] traces it into a [`Film`] ([`denoise`] can clean it, with
//! the renderer's [`render::Guides`]), and [`save_film`] writes it.
//!
//! ```no_run
//! # fn main() -> rayme::Result<()> {
//! use std::path::Path;
//! let scene = rayme::load_scene(Path::new("scenes/cornell-box.gltf"))?;
//! let accel = rayme::Accel::build(&scene, rayme::Backend::default_available())?;
//! let film = rayme::Renderer::new(&scene, &accel).resolution(640, 480).render()?;
//! rayme::save_film(&film, Path::new("cornell.png"))?;
//! # Ok(()) }
//! ```
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod accel;
pub mod atomic_write;
#[cfg(feature = "bench")]
pub mod bench;
pub mod camera;
pub mod color;
#[cfg(feature = "compare")]
pub mod compare;
#[cfg(feature = "labels")]
pub mod contact_sheet;
pub mod denoise;
#[cfg(rayme_embree)]
#[allow(unsafe_code)]
mod embree;
pub mod error;
pub mod files;
pub mod film;
pub mod footprint;
pub mod image_io;
pub mod load;
pub mod math;
#[cfg(feature = "overlay")]
pub mod overlay;
pub mod partial;
#[cfg(feature = "profile")]
pub mod profile;
pub mod render;
pub mod scene;
pub mod sobol;
#[cfg(feature = "labels")]
pub mod text;
pub mod texture;
#[cfg(feature = "viewer")]
pub mod viewer;

pub use accel::{Accel, Accelerator, Backend};
pub use camera::CameraSpec;
pub use error::{Error, Result};
pub use film::Film;
pub use image_io::save_film;
pub use load::{load_scene, load_scene_lit};
pub use render::Renderer;
pub use scene::Scene;
