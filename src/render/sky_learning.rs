//! Learning the sky guide ([`SkyGuide`]) of a view before its render: a grid of camera rays,
//! and from each hit [`LEARNING_RAYS`] cosine-distributed rays towards the sky (only the
//! first [`PILOT_RAYS`] where those find open ground; none without a sky), plus one towards
//! each parallel light (sun) the point faces, traced in parallel and summed in the grid's order, so the guide never
//! depends on the thread count.

use super::interaction::surface_interaction;
use super::sky_guide::{
    learning_direction, LearningPoint, ParallelSightings, SkyGuide, LEARNING_COLUMNS, LEARNING_RAYS, OPEN_SHARE,
    PILOT_RAYS,
};
use super::spawn::spawn_ray;
use super::stats::{RayKind, RenderStats};
use super::whitted::WhittedIntegrator;
use crate::accel::{Accelerator, Hit};
use crate::camera::PerspectiveCamera;
use crate::math::Ray;
use crate::scene::LightKind;
use glam::Vec3;
use rayon::prelude::*;
use std::time::Instant;

impl WhittedIntegrator<'_> {
    /// Learns the sky guide of a `width`×`height` render through `camera` (on the current
    /// thread pool), counting its rays and its time in `stats` apart from the image's; `None`
    /// when no learning point saw enough sky. Called only where the integrator
    /// [wants one](WhittedIntegrator::wants_sky_guide).
    pub(super) fn learn_sky_guide<A: Accelerator>(
        &self,
        accel: &A,
        camera: &PerspectiveCamera,
        (width, height): (u32, u32),
        stats: &mut RenderStats,
    ) -> Option<SkyGuide> {
        let start = Instant::now();
        // The learning's own counts: its rays are not the image's.
        let mut learning = RenderStats::new(false);
        // LEARNING_COLUMNS along the longer side, the other by the aspect ratio.
        let across = |long: u32, short: u32| {
            ((LEARNING_COLUMNS as f32 * short as f32 / long as f32).round() as u32).clamp(1, short)
        };
        let (columns, rows) = if width >= height {
            (LEARNING_COLUMNS.min(width), across(width, height))
        } else {
            (across(height, width), LEARNING_COLUMNS.min(height))
        };
        let pixels: Vec<(u32, u32)> = (0..rows)
            .flat_map(|r| (0..columns).map(move |c| (c * width / columns, r * height / rows)))
            .collect();
        let mut rays = Vec::with_capacity(pixels.len());
        camera.rays_into(&pixels, &[[0.5, 0.5]], self.settings.seed, &mut rays);
        let mut hits: Vec<Option<Hit>> = vec![None; rays.len()];
        self.closest_hits(accel, &rays, &mut hits, RayKind::Primary, &mut learning);
        // Each hit's point and the bound on its rounding error (for spawning its rays).
        let (points, errors): (Vec<LearningPoint>, Vec<Vec3>) = rays
            .iter()
            .zip(&hits)
            .filter_map(|(ray, hit)| {
                let si = surface_interaction(&self.geometry, ray, hit.as_ref()?);
                Some((LearningPoint { p: si.p, ng: si.ng }, si.p_error))
            })
            .unzip();
        // The parallel lights (suns), and the direction towards each.
        let parallel: Vec<(usize, Vec3)> = self
            .lights
            .iter()
            .enumerate()
            .filter_map(|(index, light)| match light.kind {
                LightKind::Directional { direction } => Some((index, -direction)),
                _ => None,
            })
            .collect();
        let traced: Vec<(Vec<f32>, Vec<Option<bool>>, RenderStats)> = points
            .par_iter()
            .zip(&errors)
            .enumerate()
            .map(|(i, (point, &p_error))| {
                let mut local = RenderStats::new(false);
                let mut shares = Vec::with_capacity(LEARNING_RAYS as usize);
                let ray = |k: u32| spawn_ray(point.p, p_error, point.ng, learning_direction(i as u32, point.ng, k));
                if self.scene.sky != Vec3::ZERO {
                    self.learning_shares(accel, (0..PILOT_RAYS).map(ray), &mut shares, &mut local);
                    // A point that sees much of its sky is open ground, which gets no
                    // histogram: its first rays tell its share well enough.
                    if shares.iter().sum::<f32>() < OPEN_SHARE * PILOT_RAYS as f32 {
                        self.learning_shares(accel, (PILOT_RAYS..LEARNING_RAYS).map(ray), &mut shares, &mut local);
                    }
                }
                let seen = parallel
                    .iter()
                    .map(|&(_, to_light)| {
                        (point.ng.dot(to_light) > 0.0).then(|| {
                            let mut share = Vec::with_capacity(1);
                            let towards = spawn_ray(point.p, p_error, point.ng, to_light);
                            self.learning_shares(accel, std::iter::once(towards), &mut share, &mut local);
                            share[0] > 0.0
                        })
                    })
                    .collect();
                (shares, seen, local)
            })
            .collect();
        let mut escaped = Vec::with_capacity(traced.len());
        let mut sightings: Vec<ParallelSightings> = parallel
            .iter()
            .map(|&(light, _)| ParallelSightings {
                light,
                seen: Vec::with_capacity(traced.len()),
            })
            .collect();
        for (shares, seen, local) in traced {
            learning.merge(&local);
            escaped.push(shares);
            for (sighting, got_through) in sightings.iter_mut().zip(seen) {
                sighting.seen.push(got_through);
            }
        }
        stats.sky_guide_rays += rays.len() as u64 + learning.total_rays();
        stats.sky_guide_ns += start.elapsed().as_nanos() as u64;
        let guide = SkyGuide::learn(&points, &escaped, &sightings)?;
        stats.sky_guide_cells += guide.cells() as u64;
        stats.unseen_light_cells += guide.unseen_cells() as u64;
        Some(guide)
    }

    /// Appends to `shares` the light each of `rays` (towards the sky) brings back from it:
    /// 1 or 0, or through surfaces that dim light, their transmittance's mean (walked at once).
    /// The others go to the backend together.
    fn learning_shares<A: Accelerator>(
        &self,
        accel: &A,
        rays: impl Iterator<Item = Ray>,
        shares: &mut Vec<f32>,
        stats: &mut RenderStats,
    ) {
        // The batch's rays, and where each one's share goes.
        let (mut plain, mut slots) = (Vec::new(), Vec::new());
        for ray in rays {
            if self.walk.needs_walk(&ray) {
                shares.push(self.walk_shadow(accel, ray, ray.direction, None, stats).element_sum() / 3.0);
            } else {
                slots.push(shares.len());
                plain.push(ray);
                shares.push(0.0);
            }
        }
        let mut blocked = vec![false; plain.len()];
        self.blocked_many(accel, &plain, &mut blocked, false, stats);
        stats.shadow_rays += plain.len() as u64;
        for (&slot, blocked) in slots.iter().zip(blocked) {
            if !blocked {
                shares[slot] = 1.0;
            }
        }
    }
}
