//! Image files: the film written as PNG (8-bit sRGB, clamped) or OpenEXR (linear, 32-bit float,
//! unclamped HDR), atomically, and read back for comparisons.

use crate::atomic_write::PendingOutput;
use crate::error::{Error, Result};
use crate::film::Film;
use std::path::Path;

/// Image formats rayme writes, chosen by the output file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// 8-bit sRGB PNG, values clamped to [0, 1].
    Png,
    /// OpenEXR, linear RGB 32-bit float, values as rendered.
    Exr,
}

impl ImageFormat {
    /// The format for `path`'s extension.
    pub fn from_path(path: &Path) -> Result<ImageFormat> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "png" => Ok(ImageFormat::Png),
            "exr" => Ok(ImageFormat::Exr),
            other => Err(Error::parse(
                path,
                format!("unsupported image format {other:?}; use .png or .exr"),
            )),
        }
    }
}

/// Encodes 8-bit RGB pixels (row-major, `width` × `height`) as PNG for `pending`'s destination
/// and moves it into place (films, overlays, screenshots).
pub fn write_rgb8_png(rgb: &[u8], width: u32, height: u32, pending: PendingOutput) -> Result<()> {
    let mut bytes = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut bytes),
        rgb,
        width,
        height,
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| Error::parse(pending.target(), format!("PNG encoding failed: {e}")))?;
    pending.commit_bytes(&bytes)
}

/// Encodes `film` for `pending`'s destination and moves it into place.
pub fn write_film(film: &Film, pending: PendingOutput) -> Result<()> {
    match ImageFormat::from_path(pending.target())? {
        ImageFormat::Png => write_rgb8_png(&film.to_srgb8(), film.width(), film.height(), pending),
        ImageFormat::Exr => {
            // The encoder takes the floats as native-endian bytes.
            let raw: Vec<u8> = film
                .pixels()
                .iter()
                .flat_map(|p| p.to_array())
                .flat_map(f32::to_ne_bytes)
                .collect();
            let mut bytes = std::io::Cursor::new(Vec::new());
            let encoder = image::codecs::openexr::OpenExrEncoder::new(&mut bytes);
            image::ImageEncoder::write_image(
                encoder,
                &raw,
                film.width(),
                film.height(),
                image::ExtendedColorType::Rgb32F,
            )
            .map_err(|e| Error::parse(pending.target(), format!("EXR encoding failed: {e}")))?;
            pending.commit_bytes(bytes.get_ref())
        }
    }
}

/// Writes `film` to `path` (temporary file, then rename).
pub fn save_film(film: &Film, path: &Path) -> Result<()> {
    ImageFormat::from_path(path)?;
    write_film(film, PendingOutput::create(path)?)
}

/// Reads an image as linear RGB: EXR values as stored, 8-bit images sRGB-decoded.
pub fn load_film(path: &Path) -> Result<Film> {
    let bytes = crate::files::read(path, crate::files::FileRole::Environment)?;
    let decoded = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?
        .decode()
        .map_err(|e| Error::parse(path, format!("cannot read image: {e}")))?;
    if ImageFormat::from_path(path).ok() == Some(ImageFormat::Exr) {
        let img = decoded.to_rgb32f();
        let mut film = Film::new(img.width(), img.height());
        for (x, y, p) in img.enumerate_pixels() {
            film.set(x, y, glam::Vec3::new(p[0], p[1], p[2]));
        }
        return Ok(film);
    }
    let img = decoded.to_rgb8();
    let mut film = Film::new(img.width(), img.height());
    for (x, y, p) in img.enumerate_pixels() {
        let c = glam::Vec3::new(
            crate::color::decode_srgb8(p[0]),
            crate::color::decode_srgb8(p[1]),
            crate::color::decode_srgb8(p[2]),
        );
        film.set(x, y, c);
    }
    Ok(film)
}
