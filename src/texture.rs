//! Image textures: linear-RGBA mip pyramids with OpenGL wrap modes, bilinear and trilinear
//! filtering. Level of detail comes from ray cones (see [`crate::render`]).

use glam::{Vec2, Vec4};

/// What happens to texture coordinates outside [0, 1] (OpenGL / glTF sampler wrap modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WrapMode {
    /// Tile the image (`GL_REPEAT`, the default).
    #[default]
    Repeat,
    /// Repeat, mirrored every other tile (`GL_MIRRORED_REPEAT`).
    MirroredRepeat,
    /// Clamp to the edge texels (`GL_CLAMP_TO_EDGE`).
    ClampToEdge,
}

impl WrapMode {
    /// Maps an integer texel coordinate into `0..size`.
    #[inline]
    fn texel(self, i: i64, size: usize) -> usize {
        let n = size as i64;
        match self {
            WrapMode::Repeat => i.rem_euclid(n) as usize,
            WrapMode::ClampToEdge => i.clamp(0, n - 1) as usize,
            WrapMode::MirroredRepeat => {
                let m = i.rem_euclid(2 * n);
                (if m < n { m } else { 2 * n - 1 - m }) as usize
            }
        }
    }
}

/// How a texture is filtered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// Nearest texel of the finest level.
    Nearest,
    /// Bilinear on the finest level.
    Bilinear,
    /// Bilinear on the two mip levels around the footprint, blended (default).
    #[default]
    Trilinear,
}

impl std::str::FromStr for Filter {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Filter> {
        match s.to_ascii_lowercase().as_str() {
            "nearest" => Ok(Filter::Nearest),
            "bilinear" => Ok(Filter::Bilinear),
            "trilinear" => Ok(Filter::Trilinear),
            other => Err(crate::Error::Invalid(format!(
                "unknown filter {other:?}; expected nearest, bilinear or trilinear"
            ))),
        }
    }
}

impl std::fmt::Display for Filter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Filter::Nearest => "nearest",
            Filter::Bilinear => "bilinear",
            Filter::Trilinear => "trilinear",
        })
    }
}

/// One level of the pyramid.
#[derive(Clone, Debug)]
struct Level {
    width: usize,
    height: usize,
    texels: Vec<Vec4>,
}

impl Level {
    #[inline]
    fn at(&self, x: usize, y: usize) -> Vec4 {
        self.texels[y * self.width + x]
    }

    /// The next coarser level: 2×2 box filter (odd sizes clamp the last row/column).
    fn downsample(&self) -> Level {
        let (w, h) = ((self.width / 2).max(1), (self.height / 2).max(1));
        let mut texels = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let (x0, y0) = ((2 * x).min(self.width - 1), (2 * y).min(self.height - 1));
                let (x1, y1) = ((2 * x + 1).min(self.width - 1), (2 * y + 1).min(self.height - 1));
                texels.push(0.25 * (self.at(x0, y0) + self.at(x1, y0) + self.at(x0, y1) + self.at(x1, y1)));
            }
        }
        Level {
            width: w,
            height: h,
            texels,
        }
    }
}

/// A texture image with its mip pyramid.
#[derive(Clone, Debug)]
pub struct Texture {
    /// Where it came from (file path or glTF image name).
    pub name: String,
    levels: Vec<Level>,
    /// Horizontal wrap mode.
    pub wrap_s: WrapMode,
    /// Vertical wrap mode.
    pub wrap_t: WrapMode,
    /// Magnified footprints (level of detail ≤ 0) take the nearest texel instead of a bilinear
    /// blend (a glTF sampler's `magFilter` NEAREST: pixel art, lookup tables).
    pub magnify_nearest: bool,
}

impl Texture {
    /// A texture from linear RGBA texels, row-major with row 0 at the top (v = 0 is the top row,
    /// as in glTF; OBJ's v is flipped by the loader). Sizes must be non-zero.
    pub fn new(name: impl Into<String>, width: usize, height: usize, texels: Vec<Vec4>) -> Texture {
        assert!(
            width > 0 && height > 0 && texels.len() == width * height,
            "texture size mismatch"
        );
        let mut levels = vec![Level { width, height, texels }];
        while levels.last().is_some_and(|l| l.width > 1 || l.height > 1) {
            let next = levels.last().expect("non-empty").downsample();
            levels.push(next);
        }
        Texture {
            name: name.into(),
            levels,
            wrap_s: WrapMode::Repeat,
            wrap_t: WrapMode::Repeat,
            magnify_nearest: false,
        }
    }

    /// Width of the finest level.
    pub fn width(&self) -> usize {
        self.levels[0].width
    }

    /// Height of the finest level.
    pub fn height(&self) -> usize {
        self.levels[0].height
    }

    /// Bytes the texture's pyramid holds.
    pub fn bytes(&self) -> u64 {
        self.levels
            .iter()
            .map(|l| (l.texels.len() * std::mem::size_of::<Vec4>()) as u64)
            .sum()
    }

    /// Number of mip levels.
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    fn bilinear(&self, level: usize, uv: Vec2) -> Vec4 {
        let l = &self.levels[level.min(self.levels.len() - 1)];
        let x = uv.x * l.width as f32 - 0.5;
        let y = uv.y * l.height as f32 - 0.5;
        let (fx, fy) = (x.floor(), y.floor());
        let (tx, ty) = (x - fx, y - fy);
        let (ix, iy) = (fx as i64, fy as i64);
        let (x0, x1) = (self.wrap_s.texel(ix, l.width), self.wrap_s.texel(ix + 1, l.width));
        let (y0, y1) = (self.wrap_t.texel(iy, l.height), self.wrap_t.texel(iy + 1, l.height));
        let top = l.at(x0, y0).lerp(l.at(x1, y0), tx);
        let bottom = l.at(x0, y1).lerp(l.at(x1, y1), tx);
        top.lerp(bottom, ty)
    }

    /// The filtered texel at `uv` for a footprint whose level of detail is `lod` (log2 of the
    /// footprint in finest-level texels; ≤ 0 means magnification).
    pub fn sample(&self, uv: Vec2, lod: f32, filter: Filter) -> Vec4 {
        if !uv.is_finite() {
            return self.levels[self.levels.len() - 1].texels[0];
        }
        let magnified = match filter {
            Filter::Nearest => true,
            Filter::Bilinear => self.magnify_nearest,
            // A NaN level of detail counts as magnified, as the trilinear path treats it.
            Filter::Trilinear => self.magnify_nearest && (lod <= 0.0 || lod.is_nan()),
        };
        if magnified {
            let l = &self.levels[0];
            let x = self.wrap_s.texel((uv.x * l.width as f32).floor() as i64, l.width);
            let y = self.wrap_t.texel((uv.y * l.height as f32).floor() as i64, l.height);
            return l.at(x, y);
        }
        match filter {
            Filter::Nearest | Filter::Bilinear => self.bilinear(0, uv),
            Filter::Trilinear => {
                let max = (self.levels.len() - 1) as f32;
                let lod = if lod.is_finite() { lod.clamp(0.0, max) } else { 0.0 };
                let base = lod.floor();
                let t = lod - base;
                let a = self.bilinear(base as usize, uv);
                if t == 0.0 {
                    a
                } else {
                    a.lerp(self.bilinear(base as usize + 1, uv), t)
                }
            }
        }
    }

    /// Mean of all texels (the coarsest level).
    pub fn average(&self) -> Vec4 {
        self.levels[self.levels.len() - 1].texels[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(n: usize) -> Texture {
        let texels = (0..n * n)
            .map(|i| {
                if (i % n + i / n).is_multiple_of(2) {
                    Vec4::ONE
                } else {
                    Vec4::new(0.0, 0.0, 0.0, 1.0)
                }
            })
            .collect();
        Texture::new("checker", n, n, texels)
    }

    #[test]
    fn wrap_modes_map_texels() {
        assert_eq!(WrapMode::Repeat.texel(-1, 4), 3);
        assert_eq!(WrapMode::Repeat.texel(9, 4), 1);
        assert_eq!(WrapMode::ClampToEdge.texel(-5, 4), 0);
        assert_eq!(WrapMode::ClampToEdge.texel(7, 4), 3);
        assert_eq!(WrapMode::MirroredRepeat.texel(4, 4), 3);
        assert_eq!(WrapMode::MirroredRepeat.texel(-1, 4), 0);
        assert_eq!(WrapMode::MirroredRepeat.texel(8, 4), 0);
    }

    #[test]
    fn pyramid_levels_preserve_the_mean() {
        let t = checker(8);
        assert_eq!(t.level_count(), 4); // 8, 4, 2, 1
        assert!((t.average() - Vec4::new(0.5, 0.5, 0.5, 1.0)).length() < 1e-6);
        // Level 1 of a 1-texel checker is uniform grey.
        assert!(
            (t.sample(Vec2::new(0.3, 0.6), 1.0, Filter::Trilinear) - Vec4::new(0.5, 0.5, 0.5, 1.0)).length() < 1e-6
        );
    }

    #[test]
    fn bilinear_interpolates_between_texel_centres() {
        let texels = vec![Vec4::ZERO, Vec4::ONE, Vec4::ZERO, Vec4::ONE];
        let mut t = Texture::new("ramp", 2, 2, texels);
        t.wrap_s = WrapMode::ClampToEdge;
        // Texel centres at u = 0.25 and 0.75: half-way is 0.5.
        assert!((t.sample(Vec2::new(0.5, 0.25), 0.0, Filter::Bilinear).x - 0.5).abs() < 1e-6);
        assert!((t.sample(Vec2::new(0.375, 0.25), 0.0, Filter::Bilinear).x - 0.25).abs() < 1e-6);
        assert_eq!(
            t.sample(Vec2::new(0.1, 0.25), 0.0, Filter::Bilinear).x,
            0.0,
            "clamped edge"
        );
        assert_eq!(t.sample(Vec2::new(0.6, 0.9), 0.0, Filter::Nearest).x, 1.0);
    }

    #[test]
    fn trilinear_blends_levels_by_lod() {
        let t = checker(4);
        let uv = Vec2::new(0.125, 0.125); // the centre of a white texel
        let fine = t.sample(uv, 0.0, Filter::Trilinear).x;
        let coarse = t.sample(uv, 2.0, Filter::Trilinear).x;
        let mid = t.sample(uv, 0.5, Filter::Trilinear).x;
        assert_eq!(fine, 1.0);
        assert!((coarse - 0.5).abs() < 1e-6);
        let level1 = t.sample(uv, 1.0, Filter::Trilinear).x;
        assert!((mid - 0.5 * (fine + level1)).abs() < 1e-6);
        assert_eq!(
            t.sample(uv, 99.0, Filter::Trilinear),
            t.average(),
            "lod clamps to the last level"
        );
    }
}
