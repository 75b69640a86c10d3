//! Anti-aliasing: sample positions within a pixel and the adaptive refinement rule.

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
    /// The 4 rotated-grid samples first; where they differ by more than the threshold, or the
    /// pixel differs that much from a neighbour in its tile, the 16 samples of the 16× pattern
    /// as well (20 in all).
    Adaptive,
    /// The reference: a 16×16 grid of sub-pixel cell centres (256 samples), the box-filtered
    /// pixel integral to well under 8-bit precision on ordinary edges.
    Reference,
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

/// The standard 16× pattern (n-rooks: sixteen distinct rows and columns).
pub const PATTERN_16: [[f32; 2]; 16] = [
    [0.5625, 0.5625],
    [0.4375, 0.3125],
    [0.3125, 0.625],
    [0.75, 0.4375],
    [0.1875, 0.375],
    [0.625, 0.8125],
    [0.8125, 0.6875],
    [0.6875, 0.1875],
    [0.375, 0.875],
    [0.5, 0.0625],
    [0.25, 0.125],
    [0.125, 0.75],
    [0.0, 0.5],
    [0.9375, 0.25],
    [0.875, 0.9375],
    [0.0625, 0.0],
];

impl AntiAliasing {
    /// The first pass of samples every pixel gets.
    pub fn first_pass(self) -> &'static [[f32; 2]] {
        match self {
            AntiAliasing::None => &CENTER,
            AntiAliasing::X4 | AntiAliasing::Adaptive => &PATTERN_4,
            AntiAliasing::X8 => &PATTERN_8,
            AntiAliasing::X16 => &PATTERN_16,
            AntiAliasing::Reference => &REFERENCE_PATTERN,
        }
    }
}

/// Side of the reference grid.
const REFERENCE_GRID: usize = 16;

/// The reference pattern: cell centres of a 16×16 grid, row-major.
static REFERENCE_PATTERN: std::sync::LazyLock<Vec<[f32; 2]>> = std::sync::LazyLock::new(|| {
    let cell = 1.0 / REFERENCE_GRID as f32;
    (0..REFERENCE_GRID * REFERENCE_GRID)
        .map(|i| {
            let (x, y) = (i % REFERENCE_GRID, i / REFERENCE_GRID);
            [(x as f32 + 0.5) * cell, (y as f32 + 0.5) * cell]
        })
        .collect()
});

/// A value as displayed: sRGB-encoded to 8 bits, clamped, on a 0–1 scale per channel.
#[inline]
pub fn display(c: Vec3) -> [f32; 3] {
    c.to_array().map(|v| f32::from(crate::film::encode_srgb8(v)) / 255.0)
}

/// Whether two displayed values ([`display`]) differ by more than `threshold` in any channel
/// (adaptive AA's neighbour test: a feature thinner than the sample spacing shows as contrast
/// between neighbouring pixels even when each pixel's own samples agree).
#[inline]
pub fn contrast_exceeds(a: [f32; 3], b: [f32; 3], threshold: f32) -> bool {
    (0..3).any(|k| (a[k] - b[k]).abs() > threshold)
}

/// Whether samples disagree enough for adaptive AA to refine the pixel: the largest difference of
/// any channel between two samples, measured after display encoding (sRGB, clamped), exceeds
/// `threshold`.
pub fn needs_refinement(samples: &[Vec3], threshold: f32) -> bool {
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for &s in samples {
        let e = display(s);
        for k in 0..3 {
            lo[k] = lo[k].min(e[k]);
            hi[k] = hi[k].max(e[k]);
        }
    }
    (0..3).any(|k| hi[k] - lo[k] > threshold)
}

#[cfg(test)]
mod tests {
    use super::*;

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
                (mean[0] / n - 0.5).abs() < 0.07 && (mean[1] / n - 0.5).abs() < 0.07,
                "centred"
            );
        }
        let reference = AntiAliasing::Reference.first_pass();
        assert_eq!(reference.len(), 256);
        let mean = reference.iter().fold([0.0f32, 0.0], |a, s| [a[0] + s[0], a[1] + s[1]]);
        assert!((mean[0] / 256.0 - 0.5).abs() < 1e-6 && (mean[1] / 256.0 - 0.5).abs() < 1e-6);
        // A regular 2×2 grid is not n-rooks.
        assert!(!is_n_rooks(&[[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]));
    }

    #[test]
    fn refinement_triggers_on_disagreement_only() {
        let flat = [Vec3::splat(0.3); 4];
        assert!(!needs_refinement(&flat, 0.02));
        let edge = [Vec3::splat(0.3), Vec3::splat(0.3), Vec3::ONE, Vec3::splat(0.3)];
        assert!(needs_refinement(&edge, 0.02));
        // Differences far above white are clamped away.
        assert!(!needs_refinement(&[Vec3::splat(5.0), Vec3::splat(9.0)], 0.02));
        let d = |c: Vec3| display(c);
        assert!(contrast_exceeds(d(Vec3::splat(0.3)), d(Vec3::new(0.3, 0.5, 0.3)), 0.05));
        assert!(!contrast_exceeds(d(Vec3::splat(0.3)), d(Vec3::splat(0.301)), 0.05));
        assert!(
            !contrast_exceeds(d(Vec3::splat(2.0)), d(Vec3::splat(3.0)), 0.05),
            "both clamp to white"
        );
    }
}
