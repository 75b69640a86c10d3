//! Decoding texture images (PNG, JPEG) into linear-RGBA [`Texture`]s.

use crate::error::{Error, Result};
use crate::film::decode_srgb8;
use crate::texture::Texture;
use glam::Vec4;
use std::path::Path;

/// Largest accepted texture side; larger images are refused before decoding.
pub const MAX_TEXTURE_SIDE: u32 = 16_384;

/// Decodes an encoded image (`bytes`, named `name` in messages); colour channels are sRGB and
/// converted to linear, alpha is linear.
pub fn decode_texture(name: &str, bytes: &[u8]) -> std::result::Result<Texture, String> {
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read image: {e}"))?;
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| format!("cannot read image: {e}"))?;
    if w == 0 || h == 0 {
        return Err("image has zero size".into());
    }
    if w > MAX_TEXTURE_SIDE || h > MAX_TEXTURE_SIDE {
        return Err(format!("image is {w}x{h}, larger than {MAX_TEXTURE_SIDE} per side"));
    }
    let img = image::load_from_memory(bytes)
        .map_err(|e| format!("cannot decode image: {e}"))?
        .to_rgba8();
    let texels = img
        .pixels()
        .map(|p| {
            Vec4::new(
                decode_srgb8(p[0]),
                decode_srgb8(p[1]),
                decode_srgb8(p[2]),
                p[3] as f32 / 255.0,
            )
        })
        .collect();
    Ok(Texture::new(name, w as usize, h as usize, texels))
}

/// Loads a texture file.
pub fn load_texture_file(path: &Path) -> Result<Texture> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_texture(&path.display().to_string(), &bytes).map_err(|m| Error::parse(path, m))
}
