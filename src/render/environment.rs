//! Importance sampling of an environment map: directions drawn in proportion to each texel's
//! luminance times its solid angle (a marginal distribution over rows, a conditional one over
//! the columns of each row, piecewise constant as pbrt's `PiecewiseConstant2D`), so a small
//! bright sun in a dim sky gets most of the samples.

use crate::color::luminance;
use crate::scene::EnvironmentMap;
use glam::Vec3;

/// The sampling distribution of one environment map.
#[derive(Clone, Debug)]
pub(super) struct EnvironmentSampler {
    /// Cumulative row weights, `height + 1` values from 0 to 1.
    rows: Vec<f32>,
    /// Per row, cumulative column weights, `width + 1` values from 0 to 1.
    columns: Vec<f32>,
    /// Each texel's weight over the mean weight: the density over the unit square.
    density: Vec<f32>,
    width: usize,
    height: usize,
}

/// One sampled direction.
#[derive(Clone, Copy, Debug)]
pub(super) struct EnvironmentSample {
    /// Unit direction towards the environment.
    pub(super) direction: Vec3,
    /// The radiance arriving from it.
    pub(super) radiance: Vec3,
    /// Its probability density per unit solid angle.
    pub(super) pdf: f32,
}

/// The index `i` with `cdf[i] <= u < cdf[i + 1]`, and where `u` lies within that bin.
fn find(cdf: &[f32], u: f32) -> (usize, f32) {
    let i = cdf.partition_point(|&c| c <= u).clamp(1, cdf.len() - 1) - 1;
    let width = cdf[i + 1] - cdf[i];
    let t = if width > 0.0 { (u - cdf[i]) / width } else { 0.5 };
    (i, t.clamp(0.0, 1.0 - f32::EPSILON))
}

/// `weights` made cumulative and normalised; all zero weights become uniform.
fn cumulative(weights: impl Iterator<Item = f32>) -> Vec<f32> {
    let mut cdf = vec![0.0f32];
    let mut sum = 0.0f64;
    for w in weights {
        sum += w as f64;
        cdf.push(sum as f32);
    }
    let n = cdf.len() - 1;
    if sum > 0.0 {
        cdf.iter_mut().for_each(|c| *c /= sum as f32);
    } else {
        cdf.iter_mut().enumerate().for_each(|(i, c)| *c = i as f32 / n as f32);
    }
    cdf
}

impl EnvironmentSampler {
    /// The distribution of `map`.
    pub(super) fn new(map: &EnvironmentMap) -> EnvironmentSampler {
        let (width, height) = (map.width as usize, map.height as usize);
        let sin_theta = |y: usize| (std::f32::consts::PI * (y as f32 + 0.5) / height as f32).sin();
        let weight: Vec<f32> = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| luminance(map.texels[y * width + x]).max(0.0) * sin_theta(y))
            .collect();
        let mean = weight.iter().map(|&w| w as f64).sum::<f64>() / weight.len() as f64;
        let density = if mean > 0.0 {
            weight.iter().map(|&w| (w as f64 / mean) as f32).collect()
        } else {
            vec![1.0; weight.len()]
        };
        let rows = cumulative(weight.chunks(width).map(|row| row.iter().sum::<f32>()));
        let columns = weight
            .chunks(width)
            .flat_map(|row| cumulative(row.iter().copied()))
            .collect();
        EnvironmentSampler {
            rows,
            columns,
            density,
            width,
            height,
        }
    }

    /// The direction two numbers in [0, 1) pick from `map`.
    pub(super) fn sample(&self, map: &EnvironmentMap, u1: f32, u2: f32) -> EnvironmentSample {
        let (y, ty) = find(&self.rows, u1);
        let row = &self.columns[y * (self.width + 1)..(y + 1) * (self.width + 1)];
        let (x, tx) = find(row, u2);
        let (u, v) = (
            (x as f32 + tx) / self.width as f32,
            (y as f32 + ty) / self.height as f32,
        );
        let direction = map.direction_of(u, v);
        // Density over the unit square, to solid angle: dω = 2π² sin θ du dv.
        let sin_theta = (std::f32::consts::PI * v).sin().max(1e-6);
        let pdf = self.density[y * self.width + x] / (2.0 * std::f32::consts::PI * std::f32::consts::PI * sin_theta);
        EnvironmentSample {
            direction,
            radiance: map.texels[y * self.width + x],
            pdf,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_fall_where_the_light_is_and_their_weights_integrate_the_map() {
        // Bright in the quarter of the sphere around +X (u in [0.625, 0.875)), dim elsewhere.
        let (w, h) = (16, 8);
        let texels = (0..h)
            .flat_map(|_| {
                (0..w).map(|x| {
                    if (10..14).contains(&x) {
                        Vec3::splat(8.0)
                    } else {
                        Vec3::splat(0.5)
                    }
                })
            })
            .collect();
        let map = EnvironmentMap::new(w, h, texels).unwrap();
        let sampler = EnvironmentSampler::new(&map);
        // ∫ L dω by importance sampling against the texels' exact integral.
        let exact: f32 = (0..h)
            .map(|y| {
                let (t0, t1) = (
                    std::f32::consts::PI * y as f32 / h as f32,
                    std::f32::consts::PI * (y + 1) as f32 / h as f32,
                );
                let band = std::f32::consts::TAU / w as f32 * (t0.cos() - t1.cos());
                (0..w).map(|x| map.texels[(y * w + x) as usize].x * band).sum::<f32>()
            })
            .sum();
        let n = 4096;
        let mut estimate = 0.0;
        let mut bright = 0;
        for j in 0..n {
            let s = sampler.sample(&map, sobol_burley::sample(j, 0, 7), sobol_burley::sample(j, 1, 7));
            estimate += s.radiance.x / s.pdf / n as f32;
            bright += usize::from(s.radiance.x > 1.0);
            assert!((map.radiance(s.direction) - s.radiance).length() < 1e-6 || s.direction.y.abs() > 0.999);
        }
        assert!((estimate - exact).abs() < 0.01 * exact, "{estimate} vs {exact}");
        // The bright quarter holds 8·4/(8·4 + 0.5·12) = 84% of the light.
        assert!((bright as f32 / n as f32 - 32.0 / 38.0).abs() < 0.02, "{bright}");
    }
}
