//! Denoising a finished film with Intel Open Image Denoise (its `RT` filter, guided by the
//! albedo and normal of what each pixel sees first). Built with the `denoise` feature, which
//! links OIDN 2.5 (`scripts/install-oidn`); without it, asking to denoise is an error that says
//! how to get it.

use crate::error::{Error, Result};
use crate::film::Film;
use crate::render::Guides;

/// Whether this build can denoise.
pub const AVAILABLE: bool = cfg!(feature = "denoise");

/// Fails, saying how to get a build that denoises, when this one cannot.
pub fn require() -> Result<()> {
    if AVAILABLE {
        return Ok(());
    }
    Err(Error::Invalid(
        "this rayme was built without Open Image Denoise; run scripts/install-oidn and build with --features denoise"
            .into(),
    ))
}

/// Replaces `film`'s pixels by OIDN's estimate of the noise-free image (high dynamic range,
/// linear), guided by `guides` of the same size.
pub fn denoise(film: &mut Film, guides: &Guides) -> Result<()> {
    if (guides.width, guides.height) != (film.width(), film.height()) {
        return Err(Error::Invalid(format!(
            "denoise guides are {}x{}, the film {}x{}",
            guides.width,
            guides.height,
            film.width(),
            film.height()
        )));
    }
    run(film, guides)
}

#[cfg(feature = "denoise")]
fn run(film: &mut Film, guides: &Guides) -> Result<()> {
    let failed = |what: &str, e: oidn::Error| Error::Invalid(format!("Open Image Denoise: {what}: {e:?}"));
    let device = oidn::Device::cpu().map_err(|e| failed("no CPU device", e))?;
    let color: Vec<f32> = bytemuck::cast_slice(film.pixels()).to_vec();
    let albedo: &[f32] = bytemuck::cast_slice(&guides.albedo);
    let normal: &[f32] = bytemuck::cast_slice(&guides.normal);
    let mut output = vec![0.0f32; color.len()];
    let mut filter = oidn::RayTracing::try_new(&device).map_err(|e| failed("no RT filter", e))?;
    filter
        .hdr(true)
        .srgb(false)
        .image_dimensions(film.width() as usize, film.height() as usize)
        .albedo_normal(albedo, normal);
    filter.filter(&color, &mut output).map_err(|e| failed("filtering", e))?;
    device.get_error().map_err(|e| failed("device", e))?;
    let pixels: &[glam::Vec3] = bytemuck::cast_slice(&output);
    film.pixels_mut().copy_from_slice(pixels);
    Ok(())
}

#[cfg(not(feature = "denoise"))]
fn run(_film: &mut Film, _guides: &Guides) -> Result<()> {
    require()
}
