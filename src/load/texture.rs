//! Decoding texture images (PNG, JPEG) into linear-RGBA [`Texture`]s.

use super::{LoadBudget, LoadOptions};
use crate::error::{Error, Result};
use crate::files::FileRole;
use crate::film::decode_srgb8;
use crate::texture::Texture;
use glam::Vec4;
use std::path::Path;

/// Largest accepted texture side; larger images are refused before decoding.
pub const MAX_TEXTURE_SIDE: u32 = 16_384;

/// Bytes a decoded texture takes per texel: linear RGBA floats, and a third more for the mip
/// pyramid.
pub const TEXTURE_BYTES_PER_TEXEL: u64 = 16 * 4 / 3 + 1;

/// Decodes an encoded image (`bytes`, named `name` in messages); colour channels are sRGB and
/// converted to linear, alpha is linear. The image's size, read from its header, is claimed
/// against `budget` before it is decoded: passing the memory limit is an error (the outer
/// result); an image that cannot be decoded is the inner one.
pub(super) fn decode_texture(
    name: &str,
    bytes: &[u8],
    budget: &mut LoadBudget,
) -> Result<std::result::Result<Texture, String>> {
    let reader = match image::ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format() {
        Ok(r) => r,
        Err(e) => return Ok(Err(format!("cannot read image: {e}"))),
    };
    let (w, h) = match reader.into_dimensions() {
        Ok(d) => d,
        Err(e) => return Ok(Err(format!("cannot read image: {e}"))),
    };
    if w == 0 || h == 0 {
        return Ok(Err("image has zero size".into()));
    }
    if w > MAX_TEXTURE_SIDE || h > MAX_TEXTURE_SIDE {
        return Ok(Err(format!(
            "image is {w}x{h}, larger than {MAX_TEXTURE_SIDE} per side"
        )));
    }
    budget.claim(
        &format!("texture {name}, {w}x{h}"),
        u64::from(w) * u64::from(h) * TEXTURE_BYTES_PER_TEXEL,
    )?;
    let img = match image::load_from_memory(bytes) {
        Ok(i) => i.to_rgba8(),
        Err(e) => return Ok(Err(format!("cannot decode image: {e}"))),
    };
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
    Ok(Ok(Texture::new(name, w as usize, h as usize, texels)))
}

/// Loads a texture file referenced by a scene: the asset-root check and the file boundary
/// first (refusals there are errors, the outer result), then decoding (a missing file or one
/// that cannot be decoded is the inner error, for a warning).
pub(super) fn load_texture_file(
    path: &Path,
    options: &LoadOptions,
    budget: &mut LoadBudget,
) -> Result<std::result::Result<Texture, Error>> {
    let bytes = match super::read_referenced(path, FileRole::Image, options)? {
        Ok(b) => b,
        Err(e) => return Ok(Err(e)),
    };
    Ok(decode_texture(&path.display().to_string(), &bytes, budget)?.map_err(|m| Error::parse(path, m)))
}
