//! The film: a linear-RGB image the renderer fills, and its conversion to 8-bit sRGB.

use glam::Vec3;

/// Largest accepted image side (checked before allocating the film).
pub const MAX_IMAGE_SIDE: u32 = 65_536;
/// Largest accepted number of pixels (about 1 GiB of linear film).
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;

/// A `width` × `height` linear-RGB image, row-major, y down.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    pixels: Vec<Vec3>,
}

impl Film {
    /// A black film.
    pub fn new(width: u32, height: u32) -> Film {
        // Zeroed floats come from the allocator as untouched zero pages (no serial memset of a
        // large film); the render's workers then fault them in in parallel.
        let zeros = vec![0f32; 3 * width as usize * height as usize];
        Film {
            width,
            height,
            pixels: bytemuck::allocation::cast_vec(zeros),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The linear value of pixel (x, y).
    #[inline]
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// Sets pixel (x, y).
    #[inline]
    pub fn set(&mut self, x: u32, y: u32, value: Vec3) {
        self.pixels[y as usize * self.width as usize + x as usize] = value;
    }

    /// All pixels, row-major.
    pub fn pixels(&self) -> &[Vec3] {
        &self.pixels
    }

    /// All pixels, row-major, for writing.
    pub fn pixels_mut(&mut self) -> &mut [Vec3] {
        &mut self.pixels
    }

    /// Number of pixels with a NaN or infinite component.
    pub fn non_finite_count(&self) -> usize {
        self.pixels.iter().filter(|p| !p.is_finite()).count()
    }

    /// 8-bit sRGB, values clamped to [0, 1] (non-finite values become 0).
    pub fn to_srgb8(&self) -> Vec<u8> {
        let floats: &[f32] = bytemuck::cast_slice(&self.pixels);
        crate::color::encode_srgb8_all(floats)
    }
}
