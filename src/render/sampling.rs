//! Anti-aliasing: sample positions within a pixel and the adaptive refinement rule.

use crate::math::SampleSeed;
use glam::Vec3;

/// Anti-aliasing mode.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AntiAliasing {
    /// One sample at the pixel centre.
    #[default]
    None,
    /// 4 samples, rotated grid.
    X4,
    /// 8 samples, n-rooks pattern.
    X8,
    /// 16 samples, n-rooks pattern.
    X16,
    /// Whitted-style: every pixel's four corners (shared with its neighbours) and centre first,
    /// two rays per pixel; where those five differ by more than the threshold, 16 stratified
    /// samples, then doublings (32, 64) until the count matches the deviation of the samples
    /// ([`adaptive_sample_count`]). The samples are prefixes of one Owen-scrambled Sobol
    /// sequence per pixel ([`AdaptiveSequence`]). Where the light is sampled (lights with a
    /// size, emitters, a sky...), every pixel instead takes 16 samples of its sequence and
    /// doubles them while the estimated error of their mean calls for more (see
    /// `render/adaptive.rs`).
    Adaptive,
    /// The reference: 256 samples, n-rooks on a 256×256 grid (see `REFERENCE_PATTERN`): the
    /// box-filtered pixel integral to under 8-bit precision even on axis-aligned edges.
    Reference,
    /// A fixed count (1 ≤ n ≤ [`MAX_SAMPLES_PER_PIXEL`]): the first n points of the pixel's
    /// Owen-scrambled Sobol sequence ([`AdaptiveSequence`]), in every pixel.
    Samples(u32),
}

/// The most samples per pixel `--spp` takes.
pub const MAX_SAMPLES_PER_PIXEL: u32 = 4096;

/// The samples every pixel of a noisy scene (one that samples light) starts with under
/// [`AntiAliasing::Adaptive`]. Its error estimate compares the means of the round's two halves:
/// with 2 + 2 samples that difference is small by chance in enough noisy pixels (about one in
/// twenty on the committed interior) that they stop with 4-sample noise, which sets a floor
/// under the image's error whatever the threshold; 8 + 8 measured best (the README's light
/// model, anti-aliasing).
pub const NOISY_FIRST_ROUND: u32 = 16;

impl AntiAliasing {
    /// The camera samples every pixel takes at least where light is sampled (a scene with
    /// lights with a size, emitters, a sky, an environment or ambient occlusion).
    pub fn first_samples(self) -> u32 {
        match self {
            AntiAliasing::None => 1,
            AntiAliasing::X4 => 4,
            AntiAliasing::X8 => 8,
            AntiAliasing::X16 => 16,
            AntiAliasing::Adaptive => NOISY_FIRST_ROUND,
            AntiAliasing::Reference => REFERENCE_SAMPLES as u32,
            AntiAliasing::Samples(n) => n,
        }
    }
}

impl std::str::FromStr for AntiAliasing {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "none" | "1" => Ok(AntiAliasing::None),
            "4" => Ok(AntiAliasing::X4),
            "8" => Ok(AntiAliasing::X8),
            "16" => Ok(AntiAliasing::X16),
            "adaptive" => Ok(AntiAliasing::Adaptive),
            "reference" | "256" => Ok(AntiAliasing::Reference),
            other => Err(crate::Error::Invalid(format!(
                "unknown anti-aliasing {other:?}; expected none, 4, 8, 16, adaptive or reference"
            ))),
        }
    }
}

impl std::fmt::Display for AntiAliasing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            AntiAliasing::None => "none",
            AntiAliasing::X4 => "4",
            AntiAliasing::X8 => "8",
            AntiAliasing::X16 => "16",
            AntiAliasing::Adaptive => "adaptive",
            AntiAliasing::Reference => "reference",
            AntiAliasing::Samples(n) => return write!(f, "{n} spp"),
        })
    }
}

/// The pixel centre.
pub const CENTER: [[f32; 2]; 1] = [[0.5, 0.5]];

/// The standard 4× rotated grid (the Vulkan/D3D standard positions): no two samples share a row
/// or a column, so near-horizontal and near-vertical edges get four distinct coverage levels.
pub const PATTERN_4: [[f32; 2]; 4] = [[0.375, 0.125], [0.875, 0.375], [0.125, 0.625], [0.625, 0.875]];

/// The standard 8× pattern (n-rooks: eight distinct rows and columns).
pub const PATTERN_8: [[f32; 2]; 8] = [
    [0.5625, 0.3125],
    [0.4375, 0.6875],
    [0.8125, 0.5625],
    [0.3125, 0.1875],
    [0.1875, 0.8125],
    [0.0625, 0.4375],
    [0.6875, 0.9375],
    [0.9375, 0.0625],
];

/// The standard 16× pattern (n-rooks: sixteen distinct rows and columns), moved to the centres
/// of its 1/16 cells. The D3D positions are integers −8…7 in 1/16 pixel around the centre, so
/// taken as they are their centroid sits 1/32 pixel up and left of the pixel centre: a shift of
/// the whole image that made 16× measurably worse than 8× (its ꟻLIP twice 8×'s on mirror-table).
pub const PATTERN_16: [[f32; 2]; 16] = [
    [0.59375, 0.59375],
    [0.46875, 0.34375],
    [0.34375, 0.65625],
    [0.78125, 0.46875],
    [0.21875, 0.40625],
    [0.65625, 0.84375],
    [0.84375, 0.71875],
    [0.71875, 0.21875],
    [0.40625, 0.90625],
    [0.53125, 0.09375],
    [0.28125, 0.15625],
    [0.15625, 0.78125],
    [0.03125, 0.53125],
    [0.96875, 0.28125],
    [0.90625, 0.96875],
    [0.09375, 0.03125],
];

impl AntiAliasing {
    /// The samples every pixel gets, the same in every pixel; `None` for adaptive AA and a
    /// fixed count, whose samples depend on the pixel ([`AdaptiveSequence`]).
    pub fn uniform_pattern(self) -> Option<&'static [[f32; 2]]> {
        Some(match self {
            AntiAliasing::None => &CENTER,
            AntiAliasing::X4 => &PATTERN_4,
            AntiAliasing::Adaptive | AntiAliasing::Samples(_) => return None,
            AntiAliasing::X8 => &PATTERN_8,
            AntiAliasing::X16 => &PATTERN_16,
            AntiAliasing::Reference => &REFERENCE_PATTERN,
        })
    }
}

/// Samples of a pixel's first refinement.
pub const ADAPTIVE_FIRST_REFINEMENT: usize = 16;

/// The most samples adaptive AA takes in one pixel.
pub const ADAPTIVE_MAX_SAMPLES: usize = 64;

/// Adaptive AA's refinement samples in one pixel: the two-dimensional Sobol sequence,
/// Owen-scrambled with seeds hashed from the pixel (computed once, for all its samples).
///
/// The Sobol sequence is a (0,2)-sequence: every power-of-two prefix of n points is a
/// (0,m,2)-net (one point in each of the n elementary intervals of every shape, so n-rooks and
/// 4×4-stratified at 16 points), which is what lets refinement add samples without disturbing
/// the stratification of the ones already taken. Unscrambled, though, its small prefixes are
/// lattices lined up along the diagonals, and every pixel would alias the same way: on the
/// committed mirror-table scene 16 unscrambled points everywhere measured ꟻLIP 0.0067 against
/// 0.0040 scrambled (0.0056 against 0.0028 at 32). Owen's nested uniform scrambling keeps
/// the net property of every prefix and makes each pixel's net an independent random one, so
/// the error on edges falls as n^(-3/4) on average instead of depending on the edge's angle.
#[derive(Clone, Copy, Debug)]
pub struct AdaptiveSequence {
    seed_x: u32,
    seed_y: u32,
}

impl AdaptiveSequence {
    /// The sequence of pixel (`x`, `y`) in a render of `seed`.
    #[inline]
    pub fn for_pixel(x: u32, y: u32, seed: SampleSeed) -> AdaptiveSequence {
        let seed = seed.reseed(pixel_seed(x, y));
        AdaptiveSequence {
            seed_x: seed,
            seed_y: seed.wrapping_mul(0x9e37_79b9) ^ 0x7f4a_7c15,
        }
    }

    /// Sample `i` (any index: adaptive AA takes fewer than [`ADAPTIVE_MAX_SAMPLES`], a fixed
    /// count up to [`MAX_SAMPLES_PER_PIXEL`]), within the pixel's unit square.
    #[inline]
    pub fn sample(&self, i: u32) -> [f32; 2] {
        let [sx, sy] = sobol_2d_bits(i);
        [
            unit_fraction(owen_scramble(sx, self.seed_x)),
            unit_fraction(owen_scramble(sy, self.seed_y)),
        ]
    }
}

/// A 32-bit fixed-point fraction as an f32 in [0, 1) (its top 24 bits, exactly).
#[inline]
fn unit_fraction(bits: u32) -> f32 {
    (bits >> 8) as f32 / (1u32 << 24) as f32
}

/// A well-mixed 32-bit seed for pixel (`x`, `y`) (a murmur-style finaliser of both
/// coordinates).
#[inline]
fn pixel_seed(x: u32, y: u32) -> u32 {
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ 0xcb1a_b31f;
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// Owen's nested uniform scrambling of the fixed-point fraction `v` (Burley 2020, "Practical
/// hash-based Owen scrambling"): a hash in which every bit depends only on the bits below it
/// (additions, odd multiplications, xor with a multiple), applied to the bit-reversed value,
/// so that each digit of `v` is flipped by a pseudo-random function of the digits above it.
#[inline]
fn owen_scramble(v: u32, seed: u32) -> u32 {
    let mut x = v.reverse_bits();
    x ^= x.wrapping_mul(0x3d20_adea);
    x = x.wrapping_add(seed);
    x = x.wrapping_mul((seed >> 16) | 1);
    x ^= x.wrapping_mul(0x0552_6c56);
    x ^= x.wrapping_mul(0x53a2_2864);
    x.reverse_bits()
}

/// Point `i` of the 2-D Sobol sequence as 32-bit fractions: the base-2 radical inverse, and
/// Sobol's second dimension (primitive polynomial x + 1, direction numbers v₁ = ½,
/// vₖ = vₖ₋₁ ⊕ vₖ₋₁/2).
fn sobol_2d_bits(i: u32) -> [u32; 2] {
    let (mut y, mut v, mut bits) = (0u32, 1u32 << 31, i);
    while bits != 0 {
        if bits & 1 == 1 {
            y ^= v;
        }
        bits >>= 1;
        v ^= v >> 1;
    }
    [i.reverse_bits(), y]
}

/// Point `i` of the 2-D Sobol sequence in [0, 1)².
fn sobol_2d(i: u32) -> [f32; 2] {
    sobol_2d_bits(i).map(unit_fraction)
}

/// Whether adaptive AA refines a pixel whose first five samples have the per-channel lowest and
/// highest linear values `lo` and `hi` (finite): when their display values spread by more than
/// `threshold` ([`display_spread`]).
#[inline]
pub fn needs_refinement(lo: Vec3, hi: Vec3, threshold: f32) -> bool {
    !closer_than_threshold(lo, hi, threshold) && display_spread(lo, hi) > threshold
}

/// Whether `lo` and `hi` are so close in linear terms that their display spread cannot exceed
/// `threshold` (the shortcut of [`needs_refinement`]).
#[inline]
fn closer_than_threshold(lo: Vec3, hi: Vec3, threshold: f32) -> bool {
    // The encoding's slope is at most 12.92 (its linear toe) and rounding to codes adds less
    // than one code, so samples this close in linear terms spread by under `threshold` minus a
    // code in display terms: the background and smoothly shaded pixels, most of an image,
    // skip the table lookups (which were a fifth of the first pass's time on the monastery).
    ENCODING_SLOPE_BOUND * (hi - lo).max_element() + 2.0 / 255.0 <= threshold
}

/// A bound on the sRGB encoding's slope (12.92 at most), with room for rounding.
const ENCODING_SLOPE_BOUND: f32 = 14.0;

/// How many samples a refined pixel takes, given the standard deviation of the display values
/// of the samples taken so far (the largest over the channels, [`DisplayMoments::deviation`]):
/// 10 × deviation ÷ threshold, rounded up to a power of two, at least
/// [`ADAPTIVE_FIRST_REFINEMENT`] and at most [`ADAPTIVE_MAX_SAMPLES`].
///
/// The count follows the deviation rather than the contrast: an edge of contrast c covering a
/// fraction f of the pixel spreads its samples by c but deviates by only c·√(f(1−f)), and the
/// error of their mean scales with the deviation, so an edge that just clips a corner needs
/// fewer samples than one that halves the pixel. In `rayme bench-quality --aa-only` runs, the
/// same ꟻLIP took about 20% fewer rays on mirror-table and 8% fewer on the monastery (1920×1080)
/// than counts of 8 × contrast ÷ threshold, a rule that also made every edge pay for its
/// whole contrast. (Counts growing as the square root of the contrast, which minimise the mean
/// error for a budget on paper, left high-contrast edges under-sampled.)
pub fn adaptive_sample_count(deviation: f32, threshold: f32) -> usize {
    let wanted = 10.0 * deviation / threshold;
    if wanted.is_nan() {
        return ADAPTIVE_FIRST_REFINEMENT;
    }
    (wanted.clamp(0.0, ADAPTIVE_MAX_SAMPLES as f32).ceil() as usize)
        .next_power_of_two()
        .clamp(ADAPTIVE_FIRST_REFINEMENT, ADAPTIVE_MAX_SAMPLES)
}

/// Running sums of a pixel's samples' display values, per channel, for their deviation.
#[derive(Clone, Copy, Debug, Default)]
pub struct DisplayMoments {
    sum: [f32; 3],
    sum_sq: [f32; 3],
    count: u32,
}

impl DisplayMoments {
    /// Adds the sample `c` (linear).
    #[inline]
    pub fn add(&mut self, c: Vec3) {
        for ((sum, sum_sq), d) in self.sum.iter_mut().zip(&mut self.sum_sq).zip(display(c)) {
            *sum += d;
            *sum_sq += d * d;
        }
        self.count += 1;
    }

    /// The largest per-channel standard deviation of the samples added (0 for none).
    pub fn deviation(&self) -> f32 {
        if self.count == 0 {
            return 0.0;
        }
        let n = self.count as f32;
        (0..3)
            .map(|k| (self.sum_sq[k] / n - (self.sum[k] / n).powi(2)).max(0.0).sqrt())
            .fold(0.0, f32::max)
    }
}

/// The largest per-channel spread, in display units, of samples whose per-channel lowest and
/// highest linear values are `lo` and `hi` (the encoding is monotonic).
pub fn display_spread(lo: Vec3, hi: Vec3) -> f32 {
    let (lo, hi) = (display(lo), display(hi));
    (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f32::max)
}

/// Samples of the reference pattern.
const REFERENCE_SAMPLES: usize = 256;

/// The reference pattern: the first 256 points of the 2-D Sobol sequence, a (0,8,2)-net, moved
/// to the centres of their 1/256 cells. Every row and column of a 256×256 grid holds one
/// sample, so even an axis-aligned edge's coverage comes out to 1/256, under half an 8-bit step
/// (a 16×16 grid would give it only 16 levels, and would favour a 16× pattern that shares its
/// columns).
static REFERENCE_PATTERN: std::sync::LazyLock<Vec<[f32; 2]>> = std::sync::LazyLock::new(|| {
    let half_cell = 0.5 / REFERENCE_SAMPLES as f32;
    (0..REFERENCE_SAMPLES as u32)
        .map(|i| sobol_2d(i).map(|v| v + half_cell))
        .collect()
});

/// A value as displayed: sRGB-encoded to 8 bits, clamped, on a 0–1 scale per channel.
#[inline]
pub fn display(c: Vec3) -> [f32; 3] {
    // Written out: `array::map` here compiled to an out-of-line call per channel.
    let encode = |v: f32| f32::from(crate::color::encode_srgb8(v)) / 255.0;
    [encode(c.x), encode(c.y), encode(c.z)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixel (`x`, `y`)'s sequence in the default seed's render.
    fn sequence(x: u32, y: u32) -> AdaptiveSequence {
        AdaptiveSequence::for_pixel(x, y, SampleSeed::default())
    }

    fn is_n_rooks(p: &[[f32; 2]]) -> bool {
        let n = p.len();
        let rows: std::collections::HashSet<u32> = p.iter().map(|s| (s[1] * n as f32).floor() as u32).collect();
        let cols: std::collections::HashSet<u32> = p.iter().map(|s| (s[0] * n as f32).floor() as u32).collect();
        rows.len() == n && cols.len() == n
    }

    #[test]
    fn patterns_are_stratified_not_regular_grids() {
        for p in [&PATTERN_4[..], &PATTERN_8[..], &PATTERN_16[..]] {
            assert!(is_n_rooks(p), "{} samples", p.len());
            assert!(p
                .iter()
                .all(|s| (0.0..1.0).contains(&s[0]) && (0.0..1.0).contains(&s[1])));
            let mean = p.iter().fold([0.0, 0.0], |a, s| [a[0] + s[0], a[1] + s[1]]);
            let n = p.len() as f32;
            assert!(
                (mean[0] / n - 0.5).abs() < 1e-6 && (mean[1] / n - 0.5).abs() < 1e-6,
                "centred: {:?}",
                mean
            );
        }
        let reference = AntiAliasing::Reference.uniform_pattern().unwrap();
        assert_eq!(reference.len(), 256);
        assert!(is_n_rooks(reference), "256 rows and columns");
        let mean = reference.iter().fold([0.0f32, 0.0], |a, s| [a[0] + s[0], a[1] + s[1]]);
        assert!((mean[0] / 256.0 - 0.5).abs() < 1e-6 && (mean[1] / 256.0 - 0.5).abs() < 1e-6);
        // A regular 2×2 grid is not n-rooks.
        assert!(!is_n_rooks(&[[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]));
    }

    #[test]
    fn adaptive_samples_are_scrambled_nets_in_every_pixel() {
        // Every power-of-two prefix, in every pixel, is a (0,m,2)-net: each of the n elementary
        // intervals of every shape 2^a × 2^b (a + b = m) holds exactly one point. The
        // unscrambled sequence is one too (the property the scrambling must keep).
        let is_net = |points: &[[f32; 2]], m: u32| {
            (0..=m).all(|a| {
                let (cols, rows) = (1usize << a, 1usize << (m - a));
                let mut count = vec![0; 1 << m];
                for p in points {
                    let (c, r) = ((p[0] * cols as f32) as usize, (p[1] * rows as f32) as usize);
                    count[r * cols + c] += 1;
                }
                count.iter().all(|&c| c == 1)
            })
        };
        let pixels = [(0, 0), (1, 0), (0, 1), (479, 269), (1919, 1079), (12345, 678)];
        for m in 1..=6u32 {
            let n = 1u32 << m;
            let plain: Vec<[f32; 2]> = (0..n).map(sobol_2d).collect();
            assert!(is_net(&plain, m), "unscrambled, {n} points");
            for &(x, y) in &pixels {
                let points: Vec<[f32; 2]> = (0..n).map(|i| sequence(x, y).sample(i)).collect();
                assert!(is_net(&points, m), "pixel ({x}, {y}), {n} points");
                assert!(points.iter().flatten().all(|v| (0.0..1.0).contains(v)));
            }
        }
        // Deterministic, and a different net in each pixel (not one pattern shifted around).
        assert_eq!(sequence(7, 9).sample(5), sequence(7, 9).sample(5));
        let firsts: std::collections::HashSet<[u32; 2]> = (0..64)
            .flat_map(|x| (0..64).map(move |y| sequence(x, y).sample(0).map(f32::to_bits)))
            .collect();
        assert!(
            firsts.len() > 4000,
            "{} distinct first samples in 4096 pixels",
            firsts.len()
        );
        // Unbiased: over many pixels the samples average to the pixel's centre.
        let (mut sum, mut count) = ([0.0f64; 2], 0);
        for x in 0..64 {
            for y in 0..64 {
                for i in 0..16 {
                    let p = sequence(x, y).sample(i);
                    sum[0] += p[0] as f64;
                    sum[1] += p[1] as f64;
                    count += 1;
                }
            }
        }
        for s in sum {
            assert!((s / count as f64 - 0.5).abs() < 0.002, "mean {}", s / count as f64);
        }
    }

    #[test]
    fn refinement_starts_above_the_threshold() {
        let t = 0.05;
        let grey = Vec3::splat(0.2);
        assert!(!needs_refinement(grey, grey, t));
        assert!(needs_refinement(Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0), t));
        assert!(
            needs_refinement(grey, grey + Vec3::new(0.0, 0.0, 0.01), 0.0),
            "threshold 0 refines a few codes of difference"
        );
        assert!(!needs_refinement(grey, grey + 1e-6, 0.0), "but not samples of one code");
    }

    #[test]
    fn refinement_decision_is_the_display_spread_against_the_threshold() {
        // The shortcut for close samples never changes the decision: over random extremes,
        // many a few codes apart (the shortcut's edge) and some in the steep toe of the curve,
        // and thresholds from 0 to 0.3, it agrees with comparing `display_spread` directly.
        let mut unit = unit_stream(0x7f4a_7c15);
        let mut shortcut_taken = 0;
        for i in 0..200_000 {
            let scale = [1.0, 0.01, 0.002][i % 3];
            let lo = Vec3::new(unit(), unit(), unit()) * [1.0, 0.05, 0.004][i % 3];
            let hi = lo + Vec3::new(unit(), unit(), unit()) * scale * unit().powi(4);
            let t = unit() * 0.3;
            let by_definition = display_spread(lo, hi) > t;
            assert_eq!(needs_refinement(lo, hi, t), by_definition, "{lo} {hi} {t}");
            shortcut_taken += usize::from(closer_than_threshold(lo, hi, t));
        }
        assert!(shortcut_taken > 10_000, "the shortcut was exercised ({shortcut_taken})");
    }

    #[test]
    fn sample_count_follows_deviation() {
        let t = 0.05;
        assert_eq!(
            adaptive_sample_count(0.0, t),
            ADAPTIVE_FIRST_REFINEMENT,
            "no fewer than the first"
        );
        assert_eq!(adaptive_sample_count(f32::NAN, t), ADAPTIVE_FIRST_REFINEMENT);
        assert_eq!(adaptive_sample_count(0.5, t), ADAPTIVE_MAX_SAMPLES);
        assert_eq!(adaptive_sample_count(0.5, 0.0), ADAPTIVE_MAX_SAMPLES, "threshold 0");
        // 10 × deviation ÷ threshold, rounded up to a power of two.
        assert_eq!(adaptive_sample_count(0.08, t), 16, "16 wanted");
        assert_eq!(adaptive_sample_count(0.09, t), 32, "18 wanted");
        assert_eq!(adaptive_sample_count(0.2, t), 64, "40 wanted");
        let mut last = 0;
        for k in 0..=1000 {
            let n = adaptive_sample_count(k as f32 / 2000.0, t);
            assert!(n >= last && n <= ADAPTIVE_MAX_SAMPLES && n.is_power_of_two());
            last = n;
        }
        // An edge that halves the pixel deviates by half its contrast; one clipping 1/16 of it
        // by under a quarter, and gets fewer samples.
        let edge = |covered: usize| {
            let mut m = DisplayMoments::default();
            for i in 0..16 {
                m.add(if i < covered { Vec3::ONE } else { Vec3::ZERO });
            }
            m
        };
        assert!((edge(8).deviation() - 0.5).abs() < 1e-6);
        assert!((edge(1).deviation() - (15.0f32 / 256.0).sqrt()).abs() < 1e-6);
        assert!(adaptive_sample_count(edge(1).deviation(), 0.1) < adaptive_sample_count(edge(8).deviation(), 0.1));
    }

    /// A deterministic xorshift stream of values in [0, 1].
    fn unit_stream(seed: u32) -> impl FnMut() -> f32 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32
        }
    }

    #[test]
    fn display_moments_match_a_two_pass_deviation() {
        let mut next = unit_stream(0x9e37_79b9);
        for n in [1usize, 2, 5, 16, 64] {
            let samples: Vec<Vec3> = (0..n).map(|_| Vec3::new(next(), next() * 0.1, next() * 2.0)).collect();
            let mut m = DisplayMoments::default();
            samples.iter().for_each(|&s| m.add(s));
            let two_pass = (0..3)
                .map(|k| {
                    let d: Vec<f64> = samples.iter().map(|&s| display(s)[k] as f64).collect();
                    let mean = d.iter().sum::<f64>() / n as f64;
                    (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt()
                })
                .fold(0.0, f64::max);
            assert!(
                (m.deviation() as f64 - two_pass).abs() < 1e-4,
                "{n}: {} vs {two_pass}",
                m.deviation()
            );
        }
        assert_eq!(DisplayMoments::default().deviation(), 0.0);
    }

    #[test]
    fn display_spread_matches_encoding_every_sample() {
        // The spread from per-channel extremes equals the spread of the encoded samples, for a
        // deterministic spread of sample sets, many straddling code boundaries and the clamp.
        let mut unit = unit_stream(0x2545_f491);
        let mut next = || unit() * 1.3 - 0.1;
        for _ in 0..20_000 {
            let n = 1 + (next().abs() * 6.0) as usize;
            let samples: Vec<Vec3> = (0..n).map(|_| Vec3::new(next(), next(), next())).collect();
            let (lo, hi) = samples[1..]
                .iter()
                .fold((samples[0], samples[0]), |(lo, hi), &s| (lo.min(s), hi.max(s)));
            let encoded: Vec<[f32; 3]> = samples.iter().map(|&s| display(s)).collect();
            let by_definition = (0..3)
                .map(|k| {
                    let (l, h) = encoded.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), e| {
                        (l.min(e[k]), h.max(e[k]))
                    });
                    h - l
                })
                .fold(0.0, f32::max);
            assert_eq!(display_spread(lo, hi), by_definition, "{samples:?}");
        }
        // Differences far above white are clamped away.
        assert_eq!(display_spread(Vec3::splat(5.0), Vec3::splat(9.0)), 0.0);
        assert!(display_spread(Vec3::splat(0.3), Vec3::new(0.3, 0.5, 0.3)) > 0.05);
    }
}
