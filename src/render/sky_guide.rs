//! Guided sky rays. A room that sees its sky only through a window sends most of its
//! cosine-distributed sky rays into its own walls, and the few that leave make the noise. Before
//! a render, a coarse grid of camera rays learns which directions reach the sky, per cell of the
//! scene (a cube of space and the main axis of the surface's normal): a histogram over the
//! sphere of the cosine-distributed rays that got out. A sky ray then follows the cosine lobe or
//! that histogram, half the time each, and is weighted by the mixture's density (defensive
//! importance sampling), so the estimate of the visible, cosine-weighted share of the sky stays
//! unbiased wherever the histogram is wrong: where it is right, the rays go where the sky is.
//! Only cells that see little of their sky get a histogram; elsewhere all rays stay cosine.
//!
//! The same points learn where each parallel light (a sun) does not reach: a cell none of
//! whose points, nor its neighbours', saw the sun traces the sun's shadow rays at only the share
//! [`UNSEEN_TRACE_SHARE`] of its hits, weighted by its inverse (an unbiased roulette).
//!
//! The learning (`sky_learning`) depends only on the scene and the view (and, with a lens, the
//! seed), never on threads or tiles, so every tile and every node of a split render draws the
//! same rays.

use super::path_samples::PathSamples;
use crate::math::cosine_direction;
use glam::Vec3;
use std::f32::consts::{FRAC_1_PI, PI, TAU};

/// Columns of the grid of camera rays that learn the guide, along the image's longer side (the
/// other follows the aspect ratio).
pub(super) const LEARNING_COLUMNS: u32 = 64;

/// Cosine-distributed sky rays each learning point traces.
pub(super) const LEARNING_RAYS: u32 = 32;

/// The first of a learning point's rays: where at least [`OPEN_SHARE`] of them reach the sky,
/// the point stops there (open ground, whose cell gets no histogram unless its other points
/// see little sky).
pub(super) const PILOT_RAYS: u32 = 8;

/// The share of its pilot rays that makes a learning point open ground.
pub(super) const OPEN_SHARE: f32 = 0.5;

/// The cells across the largest extent of the learning points' bounds.
const CELLS_ACROSS: f32 = 8.0;

/// How far the grid reaches past the learning points' bounds on every side, in cells.
const GRID_PADDING: f32 = 1.0 / 16.0;

/// Bins of the histogram in the up (+Y) coordinate and in azimuth: equal solid angles.
const Z_BINS: usize = 16;
const PHI_BINS: usize = 16;
const BINS: usize = Z_BINS * PHI_BINS;

/// The share of sky rays that follow the cosine lobe where a cell has a histogram.
pub(super) const COSINE_SHARE: f32 = 0.5;

/// Least weight of escaped learning rays a cell needs to get a histogram.
const MIN_ESCAPED: f32 = 4.0;

/// Most share of a cell's learning rays that may reach the sky for the cell to get a
/// histogram: where more of the lobe sees the sky (open ground), cosine rays are nearly as good
/// and keep their stratification across a pixel's samples, which the mixture's choice breaks.
const MAX_ESCAPED_SHARE: f32 = 0.25;

/// Decorrelates the learning rays' sequence from the render's.
const LEARNING_STREAM: u32 = 0x6a1d_e5c7;

/// Learning points of a cell that must face a parallel light, with none of their rays towards
/// it getting through, for the light to count as unseen there.
const MIN_UNSEEN_TRIES: u32 = 4;

/// The share of a parallel light's shadow samples that are traced where its cell never saw
/// it (the others are taken as blocked); each traced one weighs its inverse, so the estimate
/// stays unbiased wherever the learning was wrong.
pub(super) const UNSEEN_TRACE_SHARE: f32 = 0.125;

/// Where the sky is seen from each cell of the scene, and where suns are not, learnt before a
/// render.
#[derive(Clone, Debug)]
pub(super) struct SkyGuide {
    grid: CellGrid,
    /// The histogram of each cell of the grid that has one (`NO_HISTOGRAM` elsewhere).
    cells: Vec<u32>,
    histograms: Vec<DirectionHistogram>,
    /// The parallel lights (suns) and the cells that never saw them.
    unseen: Vec<UnseenLight>,
}

/// A parallel light and, per cell of the grid, whether its learning points faced the light
/// and none of their rays towards it got through (a room the sun does not reach).
#[derive(Clone, Debug)]
struct UnseenLight {
    /// Its index among the scene's lights.
    light: usize,
    cells: Vec<bool>,
}

/// What the learning points saw of one parallel light: for each point, whether its ray
/// towards the light got through, or `None` where the point faces away from it.
#[derive(Clone, Debug)]
pub(super) struct ParallelSightings {
    /// The light's index among the scene's lights.
    pub light: usize,
    /// One per learning point.
    pub seen: Vec<Option<bool>>,
}

/// The cells over the learning points' bounds: cubes of space, each split six ways by the
/// main axis (with its sign) of the normals it holds, indexed densely.
#[derive(Clone, Copy, Debug)]
struct CellGrid {
    origin: Vec3,
    inverse_cell_size: f32,
    /// Cubes along each axis.
    cubes: [usize; 3],
}

/// What a cell's learning points brought back: the escaped rays' weight by bin, in all, and
/// the rays they traced.
#[derive(Clone, Debug)]
struct CellSums {
    bins: Box<[f32; BINS]>,
    escaped: f32,
    rays: u32,
}

/// A grid cell without a histogram.
const NO_HISTOGRAM: u32 = u32::MAX;

/// A point the guide learns from: where a camera ray hit, and its geometric normal.
#[derive(Clone, Copy, Debug)]
pub(super) struct LearningPoint {
    /// The hit point.
    pub p: Vec3,
    /// Its unit geometric normal, facing the camera.
    pub ng: Vec3,
}

/// A piecewise-constant distribution of directions over the sphere's equal-area bins.
#[derive(Clone, Debug)]
pub(super) struct DirectionHistogram {
    /// Cumulative probability up to and including each bin (the last is 1).
    cdf: Vec<f32>,
    /// Density per steradian in each bin.
    density: Vec<f32>,
}

/// One sky ray's direction and its weight: the cosine lobe's density over the density it was
/// drawn from, so a visible ray adds its weight to the estimate of the visible share.
#[derive(Clone, Copy, Debug)]
pub(super) struct SkyDirection {
    pub(super) direction: Vec3,
    pub(super) weight: f32,
}

impl DirectionHistogram {
    /// The distribution of `weights` (one per bin, not all zero), spread over each bin's
    /// neighbours so that a window seen by few learning rays is covered whole.
    fn new(weights: &[f32; BINS]) -> DirectionHistogram {
        let mut smoothed = [0.0f32; BINS];
        for z in 0..Z_BINS {
            for phi in 0..PHI_BINS {
                let mut sum = 0.0;
                for dz in z.saturating_sub(1)..(z + 2).min(Z_BINS) {
                    for dphi in [PHI_BINS - 1, 0, 1] {
                        sum += weights[dz * PHI_BINS + (phi + dphi) % PHI_BINS];
                    }
                }
                smoothed[z * PHI_BINS + phi] = sum;
            }
        }
        let total: f32 = smoothed.iter().sum();
        let bin_solid_angle = 4.0 * PI / BINS as f32;
        let mut cdf = Vec::with_capacity(BINS);
        let mut running = 0.0;
        for w in &smoothed {
            running += w / total;
            cdf.push(running);
        }
        cdf[BINS - 1] = 1.0;
        DirectionHistogram {
            cdf,
            density: smoothed.iter().map(|w| w / total / bin_solid_angle).collect(),
        }
    }

    /// The bin of unit direction `d`.
    fn bin(d: Vec3) -> usize {
        let z = (((d.y + 1.0) * 0.5 * Z_BINS as f32) as usize).min(Z_BINS - 1);
        let phi = ((d.z.atan2(d.x) + PI) / TAU * PHI_BINS as f32) as usize;
        z * PHI_BINS + phi.min(PHI_BINS - 1)
    }

    /// Its density (per steradian) at unit direction `d`.
    pub(super) fn density(&self, d: Vec3) -> f32 {
        self.density[DirectionHistogram::bin(d)]
    }

    /// The direction of `(u1, u2)` in [0, 1)²: `u1` picks the bin (and its place in the bin's
    /// up coordinate), `u2` the azimuth within it.
    pub(super) fn sample(&self, u1: f32, u2: f32) -> Vec3 {
        let b = self.cdf.partition_point(|&c| c <= u1).min(BINS - 1);
        let below = if b == 0 { 0.0 } else { self.cdf[b - 1] };
        let within = ((u1 - below) / (self.cdf[b] - below)).clamp(0.0, 1.0);
        let (z_bin, phi_bin) = (b / PHI_BINS, b % PHI_BINS);
        let z = (-1.0 + 2.0 * (z_bin as f32 + within) / Z_BINS as f32).clamp(-1.0, 1.0);
        let phi = -PI + TAU * (phi_bin as f32 + u2) / PHI_BINS as f32;
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), z, r * phi.sin())
    }
}

/// The sky ray direction of sample `u` about unit geometric normal `ng`: the cosine lobe's
/// (weight 1) without a histogram; with one, the mixture's (`u[2]` picks the strategy), or
/// `None` when the direction points below the surface (it counts, adding nothing).
pub(super) fn sky_direction(ng: Vec3, histogram: Option<&DirectionHistogram>, u: [f32; 4]) -> Option<SkyDirection> {
    let [u1, u2, u3, _] = u;
    let Some(histogram) = histogram else {
        return Some(SkyDirection {
            direction: cosine_direction(ng, u1, u2),
            weight: 1.0,
        });
    };
    let direction = if u3 < COSINE_SHARE {
        cosine_direction(ng, u1, u2)
    } else {
        histogram.sample(u1, u2)
    };
    let cos = direction.dot(ng);
    if cos <= 0.0 {
        return None;
    }
    let cosine_density = cos * FRAC_1_PI;
    let density = COSINE_SHARE * cosine_density + (1.0 - COSINE_SHARE) * histogram.density(direction);
    Some(SkyDirection {
        direction,
        weight: cosine_density / density,
    })
}

impl SkyGuide {
    /// The guide learnt from `points`: for each, the share of light each of its first rays
    /// ([`learning_direction`]; [`LEARNING_RAYS`], or [`PILOT_RAYS`] for open ground) brought
    /// back from the sky, and what it saw of each parallel light (`parallel`); `None` when no
    /// cell saw enough sky and every cell saw every parallel light it faced.
    pub(super) fn learn(
        points: &[LearningPoint],
        escaped: &[Vec<f32>],
        parallel: &[ParallelSightings],
    ) -> Option<SkyGuide> {
        let first = points.first()?;
        let (lo, hi) = points
            .iter()
            .fold((first.p, first.p), |(lo, hi), q| (lo.min(q.p), hi.max(q.p)));
        let extent = (hi - lo).max_element();
        let cell_size = if extent > 0.0 { extent / CELLS_ACROSS } else { 1.0 };
        // Padded, so that the render's points on the outermost surfaces (a floor the lowest
        // learning points lie on, which rounding and pixel area put on either side of them)
        // fall inside.
        let pad = Vec3::splat(GRID_PADDING * cell_size);
        let (lo, hi) = (lo - pad, hi + pad);
        let size = hi - lo;
        let inverse_cell_size = 1.0 / cell_size;
        let across = |d: f32| (d * inverse_cell_size).floor() as usize + 1;
        let grid = CellGrid {
            origin: lo,
            inverse_cell_size,
            cubes: [across(size.x), across(size.y), across(size.z)],
        };
        let mut sums: Vec<Option<CellSums>> = vec![None; grid.len()];
        for (i, (point, shares)) in points.iter().zip(escaped).enumerate() {
            let Some(cell) = grid.cell(point.p, point.ng) else {
                continue;
            };
            let sum = sums[cell].get_or_insert_with(|| CellSums {
                bins: Box::new([0.0; BINS]),
                escaped: 0.0,
                rays: 0,
            });
            sum.rays += shares.len() as u32;
            for (k, &share) in shares.iter().enumerate() {
                if share > 0.0 {
                    sum.bins[DirectionHistogram::bin(learning_direction(i as u32, point.ng, k as u32))] += share;
                    sum.escaped += share;
                }
            }
        }
        let mut guide = SkyGuide {
            grid,
            cells: vec![NO_HISTOGRAM; grid.len()],
            histograms: Vec::new(),
            unseen: parallel
                .iter()
                .map(|sightings| grid.unseen(points, sightings))
                .collect(),
        };
        for (cell, sum) in sums.into_iter().enumerate() {
            if let Some(sum) = sum {
                if sum.escaped >= MIN_ESCAPED && sum.escaped < MAX_ESCAPED_SHARE * sum.rays as f32 {
                    guide.cells[cell] = guide.histograms.len() as u32;
                    guide.histograms.push(DirectionHistogram::new(&sum.bins));
                }
            }
        }
        guide.unseen.retain(|light| light.cells.contains(&true));
        (!guide.histograms.is_empty() || !guide.unseen.is_empty()).then_some(guide)
    }

    /// Whether parallel light `light` was never seen from the cell of `p` (normal `n`).
    pub(super) fn light_unseen(&self, light: usize, p: Vec3, n: Vec3) -> bool {
        self.unseen
            .iter()
            .find(|u| u.light == light)
            .is_some_and(|u| self.grid.cell(p, n).is_some_and(|cell| u.cells[cell]))
    }

    /// The cells that never saw a parallel light, summed over the lights.
    pub(super) fn unseen_cells(&self) -> usize {
        self.unseen.iter().map(|u| u.cells.iter().filter(|&&c| c).count()).sum()
    }

    /// The histogram of the cell of `p` (normal `n`), if it learnt one.
    pub(super) fn at(&self, p: Vec3, n: Vec3) -> Option<&DirectionHistogram> {
        let histogram = self.cells[self.grid.cell(p, n)?];
        (histogram != NO_HISTOGRAM).then(|| &self.histograms[histogram as usize])
    }

    /// The cells that learnt a histogram.
    pub(super) fn cells(&self) -> usize {
        self.histograms.len()
    }
}

impl CellGrid {
    /// Cells in all (six a cube).
    fn len(&self) -> usize {
        self.cubes.iter().product::<usize>() * 6
    }

    /// The cells where at least [`MIN_UNSEEN_TRIES`] of `points` faced a parallel light and
    /// neither they nor any point of a neighbouring cell (with the same normal axis) saw it.
    fn unseen(&self, points: &[LearningPoint], sightings: &ParallelSightings) -> UnseenLight {
        let (mut tries, mut seen) = (vec![0u32; self.len()], vec![false; self.len()]);
        for (point, sighting) in points.iter().zip(&sightings.seen) {
            if let (Some(cell), Some(got_through)) = (self.cell(point.p, point.ng), sighting) {
                tries[cell] += 1;
                seen[cell] |= got_through;
            }
        }
        // A cell next to one that saw the light may hold lit surfaces its own points missed.
        let [nx, ny, nz] = self.cubes;
        let seen_near = |cell: usize| {
            let (cube, slot) = (cell / 6, cell % 6);
            let (x, y, z) = (cube / (ny * nz), (cube / nz) % ny, cube % nz);
            (x.saturating_sub(1)..(x + 2).min(nx)).any(|i| {
                (y.saturating_sub(1)..(y + 2).min(ny))
                    .any(|j| (z.saturating_sub(1)..(z + 2).min(nz)).any(|k| seen[((i * ny + j) * nz + k) * 6 + slot]))
            })
        };
        UnseenLight {
            light: sightings.light,
            cells: (0..self.len())
                .map(|cell| tries[cell] >= MIN_UNSEEN_TRIES && !seen_near(cell))
                .collect(),
        }
    }

    /// The cell of point `p` with unit normal `n`; `None` outside the grid.
    fn cell(&self, p: Vec3, n: Vec3) -> Option<usize> {
        // In cube units; in the grid a coordinate's integer part (its truncation) is its cube.
        let c = (p - self.origin) * self.inverse_cell_size;
        let mut cube = 0;
        for (coordinate, &cubes) in c.to_array().into_iter().zip(&self.cubes) {
            if !(coordinate >= 0.0 && coordinate < cubes as f32) {
                return None;
            }
            cube = cube * cubes + coordinate as usize;
        }
        let a = n.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        Some(cube * 6 + 2 * axis + usize::from(n[axis] < 0.0))
    }
}

/// Learning ray `k` of learning point `i` with normal `ng`: cosine-distributed about it,
/// stratified over the point's rays by an Owen-scrambled Sobol sequence.
pub(super) fn learning_direction(i: u32, ng: Vec3, k: u32) -> Vec3 {
    let [u1, u2, ..] = PathSamples::pixel(i, 0, 0, Default::default())
        .stream(LEARNING_STREAM, LEARNING_RAYS)
        .sample(k);
    cosine_direction(ng, u1, u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A histogram of escaped rays only within `cos_max` of `axis`.
    fn window_histogram(axis: Vec3, cos_max: f32) -> DirectionHistogram {
        let mut weights = [0.0f32; BINS];
        for i in 0..20_000u32 {
            let d = learning_direction(i % 977, Vec3::Y, i / 977);
            if d.dot(axis) > cos_max {
                weights[DirectionHistogram::bin(d)] += 1.0;
            }
        }
        DirectionHistogram::new(&weights)
    }

    fn sequence(n: u32) -> impl Iterator<Item = [f32; 4]> {
        let stream = PathSamples::pixel(3, 5, 0, Default::default()).stream(11, n);
        (0..n).map(move |j| stream.sample(j))
    }

    #[test]
    fn the_density_integrates_to_one_over_the_sphere() {
        let h = window_histogram(Vec3::new(0.3, 0.8, 0.2).normalize(), 0.9);
        let n = 400u32;
        let mut sum = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let z = -1.0 + 2.0 * (i as f32 + 0.5) / n as f32;
                let phi = TAU * (j as f32 + 0.5) / n as f32;
                let r = (1.0 - z * z).sqrt();
                sum += f64::from(h.density(Vec3::new(r * phi.cos(), z, r * phi.sin())));
            }
        }
        let integral = sum * 4.0 * std::f64::consts::PI / f64::from(n * n);
        assert!((integral - 1.0).abs() < 1e-3, "integral {integral}");
    }

    #[test]
    fn samples_fall_where_the_histogram_has_mass() {
        let axis = Vec3::new(0.3, 0.8, 0.2).normalize();
        let h = window_histogram(axis, 0.95);
        // The smoothed histogram reaches one bin (about 0.4 rad) beyond the window's 0.32 rad.
        let near = sequence(4096).filter(|u| h.sample(u[0], u[1]).dot(axis) > 0.6).count();
        assert_eq!(near, 4096);
        for u in sequence(256) {
            assert!((h.sample(u[0], u[1]).length() - 1.0).abs() < 1e-5);
        }
    }

    /// The visible share of the cosine lobe about `ng` when only the cone of `cos_max` about
    /// `axis` reaches the sky, estimated from `n` sky directions.
    fn estimate(ng: Vec3, h: Option<&DirectionHistogram>, (axis, cos_max): (Vec3, f32), n: u32) -> f64 {
        sequence(n)
            .filter_map(|u| sky_direction(ng, h, u))
            .filter(|s| s.direction.dot(axis) > cos_max)
            .map(|s| f64::from(s.weight))
            .sum::<f64>()
            / f64::from(n)
    }

    #[test]
    fn guided_estimates_are_unbiased_and_less_noisy_for_a_window() {
        // A window: a cone of half-angle acos(0.95) about an axis 40° from the normal; its
        // cosine-weighted share is ∫cos/π over the cone, computed by fine quadrature.
        let ng = Vec3::Y;
        let axis = Vec3::new(0.64, 0.77, 0.0).normalize();
        let cos_max = 0.95;
        let n = 2000u32;
        let mut exact = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let z = (i as f32 + 0.5) / n as f32;
                let phi = TAU * (j as f32 + 0.5) / n as f32;
                let r = (1.0 - z * z).sqrt();
                let d = Vec3::new(r * phi.cos(), z, r * phi.sin());
                if d.dot(axis) > cos_max {
                    exact += f64::from(z) / std::f64::consts::PI;
                }
            }
        }
        exact *= 2.0 * std::f64::consts::PI / f64::from(n * n);
        let window = window_histogram(axis, cos_max);
        // The same estimate many times over independent scrambles: its mean and spread.
        let trials = |h: Option<&DirectionHistogram>| -> (f64, f64) {
            let values: Vec<f64> = (0..200u32)
                .map(|t| {
                    let stream = PathSamples::pixel(t, 9, 0, Default::default()).stream(5, 16);
                    (0..16)
                        .filter_map(|j| sky_direction(ng, h, stream.sample(j)))
                        .filter(|s| s.direction.dot(axis) > cos_max)
                        .map(|s| f64::from(s.weight))
                        .sum::<f64>()
                        / 16.0
                })
                .collect();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64;
            (mean, var.sqrt())
        };
        let (cos_mean, cos_sd) = trials(None);
        let (guided_mean, guided_sd) = trials(Some(&window));
        let sd_of_mean = guided_sd.max(cos_sd) / (200f64).sqrt();
        assert!(
            (cos_mean - exact).abs() < 4.0 * sd_of_mean,
            "cosine {cos_mean} vs {exact}"
        );
        assert!(
            (guided_mean - exact).abs() < 4.0 * sd_of_mean,
            "guided {guided_mean} vs {exact}"
        );
        assert!(guided_sd < 0.5 * cos_sd, "guided sd {guided_sd}, cosine {cos_sd}");
        // Many samples: both converge to the closed form.
        let long = estimate(ng, Some(&window), (axis, cos_max), 1 << 16);
        assert!((long - exact).abs() < 0.02 * exact, "guided {long} vs {exact}");
    }

    #[test]
    fn an_open_sky_is_estimated_as_wholly_visible() {
        // Every direction above the surface reaches the sky: each sample's weight is the cosine
        // lobe's density over the mixture's, whose mean is 1.
        let ng = Vec3::new(0.2, 1.0, -0.1).normalize();
        let h = window_histogram(Vec3::Y, 0.0);
        let n = 1 << 16;
        let mean = sequence(n)
            .filter_map(|u| sky_direction(ng, Some(&h), u))
            .map(|s| f64::from(s.weight))
            .sum::<f64>()
            / f64::from(n);
        assert!((mean - 1.0).abs() < 0.01, "mean {mean}");
    }

    #[test]
    fn without_a_histogram_sky_rays_are_the_cosine_lobe() {
        for u in sequence(64) {
            let s = sky_direction(Vec3::Z, None, u).unwrap();
            assert_eq!(s.direction, cosine_direction(Vec3::Z, u[0], u[1]));
            assert_eq!(s.weight, 1.0);
        }
    }

    #[test]
    fn cells_hold_what_their_points_learnt() {
        // Two points far apart, one of which sees the sky straight up: only its cell guides.
        let points = [
            LearningPoint {
                p: Vec3::ZERO,
                ng: Vec3::Y,
            },
            LearningPoint {
                p: Vec3::new(10.0, 0.0, 0.0),
                ng: Vec3::Y,
            },
        ];
        let up: Vec<f32> = (0..LEARNING_RAYS)
            .map(|k| {
                if learning_direction(0, Vec3::Y, k).y > 0.9 {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let guide = SkyGuide::learn(&points, &[up, vec![0.0; LEARNING_RAYS as usize]], &[]).unwrap();
        assert_eq!(guide.cells(), 1);
        assert!(guide.at(Vec3::new(0.1, 0.0, 0.1), Vec3::Y).is_some());
        assert!(guide.at(Vec3::new(0.1, 0.0, 0.1), -Vec3::Y).is_none());
        assert!(guide.at(Vec3::new(9.9, 0.0, 0.0), Vec3::Y).is_none());
        // Outside the learning points' bounds, nothing was learnt.
        for outside in [
            Vec3::new(-0.1, 0.0, 0.1),
            Vec3::new(0.1, 2.0, 0.1),
            Vec3::new(f32::NAN, 0.0, 0.0),
        ] {
            assert!(guide.at(outside, Vec3::Y).is_none(), "{outside}");
        }
        assert!(SkyGuide::learn(
            &points,
            &[vec![0.0; LEARNING_RAYS as usize], vec![0.0; LEARNING_RAYS as usize]],
            &[]
        )
        .is_none());
        // Open ground, which sees most of its sky, keeps cosine rays.
        assert!(SkyGuide::learn(
            &points,
            &[vec![1.0; LEARNING_RAYS as usize], vec![0.0; LEARNING_RAYS as usize]],
            &[]
        )
        .is_none());
        // A cell's share of sky counts the rays its points traced: an open point's pilot
        // rays (4 of 8 out) beside one point that saw 6 of 32 make 10 of 40, a quarter, too
        // many for a histogram (10 of 64 would have had one).
        let mixed = [
            points[0],
            LearningPoint {
                p: Vec3::new(0.5, 0.0, 0.0),
                ng: Vec3::Y,
            },
            points[1],
        ];
        let pilot: Vec<f32> = (0..PILOT_RAYS).map(|k| f32::from(u8::from(k < 4))).collect();
        let few: Vec<f32> = (0..LEARNING_RAYS).map(|k| f32::from(u8::from(k < 6))).collect();
        let guide = SkyGuide::learn(&mixed, &[pilot, few, vec![1.0; LEARNING_RAYS as usize]], &[]);
        assert!(guide.is_none());
    }

    #[test]
    fn a_sun_is_unseen_only_where_enough_points_faced_it_and_no_neighbour_saw_it() {
        // Points along x from 0 to 16 (cells of 2 across), facing up; light 3 is a sun that
        // only the points at x ≥ 15 see. Points at x = 9 face away from it.
        let points: Vec<LearningPoint> = (0..=64)
            .map(|i| LearningPoint {
                p: Vec3::new(i as f32 * 0.25, 0.0, 0.0),
                ng: Vec3::Y,
            })
            .collect();
        let seen = points.iter().map(|q| (q.p.x != 9.0).then_some(q.p.x >= 15.0)).collect();
        let escaped = vec![Vec::new(); points.len()];
        let sightings = [ParallelSightings { light: 3, seen }];
        let guide = SkyGuide::learn(&points, &escaped, &sightings).unwrap();
        assert_eq!(guide.cells(), 0, "no sky was learnt");
        let unseen = |x: f32| guide.light_unseen(3, Vec3::new(x, 0.0, 0.0), Vec3::Y);
        // Dark cells far from the lit one: unseen; the lit cell and its neighbour: seen.
        assert!(unseen(1.0) && unseen(9.5) && unseen(11.0));
        // The floor the points lie on, wherever rounding puts its other points.
        assert!(guide.light_unseen(3, Vec3::new(1.0, -1e-5, 0.0), Vec3::Y));
        assert!(!unseen(13.0) && !unseen(15.5), "next to or in the lit cell");
        // Other normals, other lights, and points outside the grid learnt nothing.
        assert!(!guide.light_unseen(3, Vec3::new(1.0, 0.0, 0.0), -Vec3::Y));
        assert!(!guide.light_unseen(2, Vec3::new(1.0, 0.0, 0.0), Vec3::Y));
        assert!(!unseen(-1.0) && !unseen(f32::NAN));
        // The last cell but one and the lit cell are seen; the others (8 cells of 2, plus the
        // point at 16's) are not.
        assert_eq!(guide.unseen_cells(), 6);
        // Too few points facing the light in a cell: traced as usual.
        let sparse: Vec<Option<bool>> = (0..points.len()).map(|i| (i % 8 == 0).then_some(false)).collect();
        let sightings = [ParallelSightings { light: 3, seen: sparse }];
        assert!(SkyGuide::learn(&points, &escaped, &sightings).is_none());
    }
}
