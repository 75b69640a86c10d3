//! Decoding texture images (PNG, JPEG, WebP) into linear-RGBA [`Texture`]s.

use crate::color::{decode_srgb, decode_srgb8};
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
            ColorSpace::Srgb => decode_srgb(v),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A PNG of `width` × 1 pixels from raw `data` in `color` at `depth`, with a palette when
    /// indexed.
    fn png(color: png::ColorType, depth: png::BitDepth, data: &[u8], width: u32, palette: Option<&[u8]>) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, width, 1);
            encoder.set_color(color);
            encoder.set_depth(depth);
            if let Some(p) = palette {
                encoder.set_palette(p.to_vec());
            }
            encoder.write_header().unwrap().write_image_data(data).unwrap();
        }
        out
    }

    fn texels(bytes: &[u8]) -> Vec<Vec4> {
        let t = decode("t", bytes, ColorSpace::Linear).unwrap();
        (0..t.width())
            .map(|x| {
                let u = (x as f32 + 0.5) / t.width() as f32;
                t.sample(glam::Vec2::new(u, 0.5), 0.0, crate::texture::Filter::Nearest)
            })
            .collect()
    }

    fn close(a: Vec4, b: Vec4, tol: f32) -> bool {
        (a - b).abs().max_element() <= tol
    }

    #[test]
    fn every_png_kind_decodes_to_the_same_texels() {
        use png::{BitDepth, ColorType};
        // Two pixels: (51, 102, 153) opaque and (255, 0, 0) at alpha 128, in each encoding.
        let rgba = [Vec4::new(0.2, 0.4, 0.6, 1.0), Vec4::new(1.0, 0.0, 0.0, 128.0 / 255.0)];
        let cases: Vec<(&str, Vec<u8>, [Vec4; 2])> = vec![
            (
                "rgba8",
                png(
                    ColorType::Rgba,
                    BitDepth::Eight,
                    &[51, 102, 153, 255, 255, 0, 0, 128],
                    2,
                    None,
                ),
                rgba,
            ),
            (
                "rgb16",
                png(
                    ColorType::Rgb,
                    BitDepth::Sixteen,
                    &[0x33, 0x33, 0x66, 0x66, 0x99, 0x99, 0xff, 0xff, 0, 0, 0, 0],
                    2,
                    None,
                ),
                [rgba[0], Vec4::new(1.0, 0.0, 0.0, 1.0)],
            ),
            (
                "palette",
                png(
                    ColorType::Indexed,
                    BitDepth::Eight,
                    &[1, 0],
                    2,
                    Some(&[255, 0, 0, 51, 102, 153]),
                ),
                [rgba[0], Vec4::new(1.0, 0.0, 0.0, 1.0)],
            ),
            (
                "grey8",
                png(ColorType::Grayscale, BitDepth::Eight, &[51, 255], 2, None),
                [Vec4::new(0.2, 0.2, 0.2, 1.0), Vec4::ONE],
            ),
            (
                "grey-alpha8",
                png(
                    ColorType::GrayscaleAlpha,
                    BitDepth::Eight,
                    &[51, 255, 255, 128],
                    2,
                    None,
                ),
                [Vec4::new(0.2, 0.2, 0.2, 1.0), Vec4::new(1.0, 1.0, 1.0, 128.0 / 255.0)],
            ),
            (
                "grey16",
                png(
                    ColorType::Grayscale,
                    BitDepth::Sixteen,
                    &[0x33, 0x34, 0xff, 0xff],
                    2,
                    None,
                ),
                [
                    Vec4::new(
                        0x3334 as f32 / 65535.0,
                        0x3334 as f32 / 65535.0,
                        0x3334 as f32 / 65535.0,
                        1.0,
                    ),
                    Vec4::ONE,
                ],
            ),
        ];
        for (name, bytes, expected) in cases {
            let got = texels(&bytes);
            for (g, e) in got.iter().zip(expected) {
                assert!(close(*g, e, 1e-6), "{name}: {g} vs {e}");
            }
        }
    }

    #[test]
    fn baseline_and_progressive_jpeg_decode_alike() {
        // A flat 16 × 16 colour: JPEG keeps a flat block exactly up to rounding.
        let pixels: Vec<u8> = [200u8, 100, 50].repeat(16 * 16);
        let mut decoded = Vec::new();
        for progressive in [false, true] {
            let mut bytes = Vec::new();
            let mut encoder = jpeg_encoder::Encoder::new(&mut bytes, 95);
            encoder.set_progressive(progressive);
            encoder.encode(&pixels, 16, 16, jpeg_encoder::ColorType::Rgb).unwrap();
            let t = texels(&bytes);
            assert!(
                close(
                    t[0],
                    Vec4::new(200.0 / 255.0, 100.0 / 255.0, 50.0 / 255.0, 1.0),
                    3.0 / 255.0
                ),
                "progressive {progressive}: {}",
                t[0]
            );
            decoded.push(t);
        }
        assert_eq!(decoded[0], decoded[1], "the same texels either way");
    }
}
