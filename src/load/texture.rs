//! Decoding texture images (PNG, JPEG, WebP) into linear-RGBA [`Texture`]s.

use crate::film::decode_srgb8;
use crate::texture::Texture;
use glam::Vec4;

/// Largest accepted texture side; larger images are refused before decoding.
pub const MAX_TEXTURE_SIDE: u32 = 16_384;

/// Bytes a decoded texture takes per texel: linear RGBA floats, and a third more for the mip
/// pyramid.
pub const TEXTURE_BYTES_PER_TEXEL: u64 = 16 * 4 / 3 + 1;

/// How an image's colour channels are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// Colour (base colour, emission, MTL maps): sRGB-encoded, decoded to linear.
    Srgb,
    /// Data (normal, metallic-roughness, occlusion maps): used as stored.
    Linear,
}

/// An image's size from its header, checked against [`MAX_TEXTURE_SIDE`]; nothing is decoded.
pub(super) fn probe(bytes: &[u8]) -> std::result::Result<(u32, u32), String> {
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
    Ok((w, h))
}

/// The bytes a decoded `w` × `h` texture takes, for the memory budget.
pub(super) fn texture_bytes(w: u32, h: u32) -> u64 {
    u64::from(w) * u64::from(h) * TEXTURE_BYTES_PER_TEXEL
}

/// Decodes an encoded image (`bytes`, named `name`) whose header [`probe`] accepted. Colour
/// channels are decoded by `space`; alpha is linear. 16-bit images keep their precision.
pub(super) fn decode(name: &str, bytes: &[u8], space: ColorSpace) -> std::result::Result<Texture, String> {
    let img = image::load_from_memory(bytes).map_err(|e| format!("cannot decode image: {e}"))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let sixteen_bit = matches!(
        img.color(),
        image::ColorType::L16 | image::ColorType::La16 | image::ColorType::Rgb16 | image::ColorType::Rgba16
    );
    let texels: Vec<Vec4> = if sixteen_bit {
        let channel = |v: f32| match space {
            ColorSpace::Srgb => srgb_to_linear(v),
            ColorSpace::Linear => v,
        };
        img.to_rgba32f()
            .pixels()
            .map(|p| Vec4::new(channel(p[0]), channel(p[1]), channel(p[2]), p[3]))
            .collect()
    } else {
        let channel = |c: u8| match space {
            ColorSpace::Srgb => decode_srgb8(c),
            ColorSpace::Linear => f32::from(c) / 255.0,
        };
        img.to_rgba8()
            .pixels()
            .map(|p| Vec4::new(channel(p[0]), channel(p[1]), channel(p[2]), f32::from(p[3]) / 255.0))
            .collect()
    };
    Ok(Texture::new(name, w, h, texels))
}

/// The sRGB transfer function's inverse, for one channel in 0–1.
fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}
