//! Colour: luminance, and sRGB, the colour encoding of 8-bit images and of colour textures: the
//! transfer function (IEC 61966-2-1) both ways, for films written to PNG and textures read from
//! files.

/// Rec. 709 luminance of linear red, green and blue.
#[inline]
pub fn luminance(c: glam::Vec3) -> f32 {
    c.dot(glam::Vec3::new(0.2126, 0.7152, 0.0722))
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value, clamped, to 8 bits.
///
/// Exactly [`encode_srgb8_reference`], from tables and without branches on the value: the code
/// where the value's 1/4096 bucket starts, plus one if the value lies at or past the one code
/// boundary inside that bucket (codes are at least 1.24 buckets apart, the steepest part of the
/// curve being its linear toe, so a bucket holds at most one boundary; a test checks every one).
#[inline]
pub fn encode_srgb8(linear: f32) -> u8 {
    tables().encode(linear)
}

/// The tables, built on first use.
#[inline]
fn tables() -> &'static SrgbTables {
    static TABLES: std::sync::LazyLock<SrgbTables> = std::sync::LazyLock::new(SrgbTables::new);
    &TABLES
}

/// Resolution of the bucket tables.
const GUESS_STEPS: usize = 4096;

struct SrgbTables {
    /// The code at each bucket's lower edge.
    bucket_code: Vec<u8>,
    /// Where the next code starts if that is inside the bucket, else infinity.
    bucket_boundary: Vec<f32>,
}

impl SrgbTables {
    /// [`encode_srgb8`] with the tables at hand. Negative values and NaN fall in bucket 0
    /// below its boundary (the float-to-integer cast saturates at 0 and maps NaN to 0), values
    /// of 1 and more in the last bucket, which is all 255; only infinities need a test.
    #[inline]
    fn encode(&self, linear: f32) -> u8 {
        if linear.is_infinite() {
            return 0; // as the reference does
        }
        // Exact: multiplying by a power of two only changes the exponent.
        let bucket = ((linear * GUESS_STEPS as f32) as usize).min(GUESS_STEPS);
        self.bucket_code[bucket] + u8::from(linear >= self.bucket_boundary[bucket])
    }

    fn new() -> SrgbTables {
        let starts = code_starts();
        let mut bucket_code = Vec::with_capacity(GUESS_STEPS + 1);
        let mut bucket_boundary = Vec::with_capacity(GUESS_STEPS + 1);
        for i in 0..=GUESS_STEPS {
            let (lo, hi) = (i as f32 / GUESS_STEPS as f32, (i + 1) as f32 / GUESS_STEPS as f32);
            let code = encode_srgb8_reference(lo);
            bucket_code.push(code);
            let next = starts.get(code as usize).copied().unwrap_or(f32::INFINITY);
            bucket_boundary.push(if next < hi { next } else { f32::INFINITY });
        }
        SrgbTables {
            bucket_code,
            bucket_boundary,
        }
    }
}

/// For each code 1..=255, the smallest positive f32 the reference encoding maps to it or above
/// (found by bisection over the ordered bit patterns of positive floats; the encoding is
/// monotonic).
fn code_starts() -> [f32; 255] {
    let mut starts = [0f32; 255];
    for (k, start) in starts.iter_mut().enumerate() {
        let code = k as u8 + 1;
        let (mut lo, mut hi) = (0u32, 1.0f32.to_bits()); // encode(lo) < code <= encode(hi)
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if encode_srgb8_reference(f32::from_bits(mid)) >= code {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        *start = f32::from_bits(hi);
    }
    starts
}

/// The sRGB encoding computed directly (the definition [`encode_srgb8`] tabulates).
pub fn encode_srgb8_reference(linear: f32) -> u8 {
    let c = if linear.is_finite() {
        linear.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

/// Linear RGB pixels as 0RGB words of [`encode_srgb8`] codes (what a window shows), written
/// into `out` (resized to fit), rows in parallel.
pub fn encode_srgb8_0rgb(linear: &[glam::Vec3], out: &mut Vec<u32>) {
    use rayon::prelude::*;
    let t = tables();
    out.resize(linear.len(), 0);
    const CHUNK: usize = 4096;
    out.par_chunks_mut(CHUNK)
        .zip(linear.par_chunks(CHUNK))
        .for_each(|(words, pixels)| {
            // Runs of equal pixels (a preview's blocks, flat backgrounds) are encoded once.
            let mut last: Option<(glam::Vec3, u32)> = None;
            for (w, &p) in words.iter_mut().zip(pixels) {
                *w = match last {
                    Some((q, word)) if q == p => word,
                    _ => {
                        let [r, g, b] = [t.encode(p.x), t.encode(p.y), t.encode(p.z)].map(u32::from);
                        let word = (r << 16) | (g << 8) | b;
                        last = Some((p, word));
                        word
                    }
                };
            }
        });
}

/// [`encode_srgb8`] of every value.
pub fn encode_srgb8_all(linear: &[f32]) -> Vec<u8> {
    let t = tables();
    linear.iter().map(|&c| t.encode(c)).collect()
}

/// The linear value of an sRGB-encoded value in 0–1 (16-bit images keep their precision).
pub fn decode_srgb(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The linear value of an 8-bit sRGB code.
pub fn decode_srgb8(code: u8) -> f32 {
    decode_srgb(f32::from(code) / 255.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_the_per_channel_codes_with_runs_or_not() {
        let values = [
            0.0,
            1e-4,
            0.003_130_8,
            0.2,
            0.5,
            0.999,
            1.0,
            7.0,
            -1.0,
            f32::NAN,
            f32::INFINITY,
        ];
        let mut pixels = Vec::new();
        for (i, &a) in values.iter().enumerate() {
            let p = glam::Vec3::new(a, values[(i + 3) % values.len()], values[(i + 7) % values.len()]);
            // Runs of one pixel, then of several equal ones.
            pixels.extend(std::iter::repeat_n(p, 1 + i % 4));
        }
        let mut words = Vec::new();
        encode_srgb8_0rgb(&pixels, &mut words);
        assert_eq!(words.len(), pixels.len());
        for (p, w) in pixels.iter().zip(&words) {
            let expected = (u32::from(encode_srgb8(p.x)) << 16)
                | (u32::from(encode_srgb8(p.y)) << 8)
                | u32::from(encode_srgb8(p.z));
            assert_eq!(*w, expected, "{p}");
        }
    }

    #[test]
    fn table_encoding_equals_the_reference() {
        let mut x = 1e-9f32;
        while x < 2.0 {
            for v in [x, f32::from_bits(x.to_bits() + 1), f32::from_bits(x.to_bits() - 1)] {
                assert_eq!(encode_srgb8(v), encode_srgb8_reference(v), "{v:e}");
            }
            x *= 1.0003;
        }
        for code in 0..=255u8 {
            let c = decode_srgb8(code);
            assert_eq!(encode_srgb8(c), encode_srgb8_reference(c));
        }
        // Every code boundary and the floats around it, where a bucket table could go wrong.
        for start in code_starts() {
            let bits = start.to_bits();
            for v in (bits - 64..=bits + 64).map(f32::from_bits) {
                assert_eq!(encode_srgb8(v), encode_srgb8_reference(v), "{v:e}");
            }
        }
        // Every bucket edge too.
        for i in 0..=GUESS_STEPS {
            let bits = (i as f32 / GUESS_STEPS as f32).to_bits().max(64);
            for v in (bits - 64..=bits + 64).map(f32::from_bits) {
                assert_eq!(encode_srgb8(v), encode_srgb8_reference(v), "{v:e}");
            }
        }
        for v in [
            0.0,
            -0.0,
            -1.0,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            1.0,
            7.0,
            -1e-30,
            -5.0,
            f32::from_bits(1.0f32.to_bits() + 1),
            1e30,
            f32::MAX,
            f32::MIN,
            -f32::NAN,
        ] {
            assert_eq!(encode_srgb8(v), encode_srgb8_reference(v), "{v}");
        }
    }

    #[test]
    fn srgb_round_trips_every_code() {
        for code in 0..=255u8 {
            assert_eq!(encode_srgb8(decode_srgb8(code)), code);
        }
        assert_eq!(encode_srgb8(0.5), 188, "linear 0.5 is sRGB 188 (0.7354)");
        assert_eq!(encode_srgb8(f32::NAN), 0);
        assert_eq!(encode_srgb8(7.0), 255);
    }
}
