//! Render statistics: counted per tile (no shared atomics on the hot path) and summed.
//!
//! Besides the counts of rays and of work skipped, a profiled render ([`crate::Renderer::profile`])
//! times every backend call by ray kind, and each tile as a whole; shading is the tile time that
//! was not spent in the backend. Timing is per worker (each tile owns its accumulator), so the
//! hot path never touches shared state.

use serde::Serialize;
use std::time::Instant;

/// The kind of ray a backend call traces (for the intersection-time split).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    /// Camera rays.
    Primary,
    /// Shadow rays (occlusion queries and transparent-shadow walks).
    Shadow,
    /// Reflected and refracted rays.
    Secondary,
}

/// Thread-time accumulated by a profiled render, in nanoseconds summed over all workers.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Timings {
    /// Inside the backend tracing camera rays.
    pub intersect_primary_ns: u64,
    /// Inside the backend tracing shadow rays.
    pub intersect_shadow_ns: u64,
    /// Inside the backend tracing reflected and refracted rays.
    pub intersect_secondary_ns: u64,
    /// Whole tiles (camera rays, intersection, shading, sampling).
    pub tiles_ns: u64,
    /// Making camera rays (through the lens, when there is one).
    pub camera_rays_ns: u64,
    /// What camera rays that hit nothing see (background, sky, environment map).
    pub background_ns: u64,
    /// Writing pixels into the film (averaging their samples), for uniform patterns and fixed
    /// counts; adaptive AA writes as it decides, inside shading.
    pub film_ns: u64,
    /// Clock reads the profiling made (its cost is [`Timings::overhead_ns`]).
    pub timer_reads: u64,
}

impl Timings {
    /// All intersection time.
    pub fn intersect_ns(&self) -> u64 {
        self.intersect_primary_ns + self.intersect_shadow_ns + self.intersect_secondary_ns
    }

    /// Tile time outside the backend: lighting, textures, sampling, ray setup.
    pub fn shade_ns(&self) -> u64 {
        self.tiles_ns.saturating_sub(self.intersect_ns())
    }

    /// Shading time spent on hits (and sampling decisions): [`Timings::shade_ns`] without
    /// camera-ray generation, background and film writes.
    pub fn shade_hits_ns(&self) -> u64 {
        self.shade_ns()
            .saturating_sub(self.camera_rays_ns + self.background_ns + self.film_ns)
    }

    /// Estimated thread-time the clock reads themselves cost, given one read's cost.
    pub fn overhead_ns(&self, read_cost_ns: f64) -> f64 {
        self.timer_reads as f64 * read_cost_ns
    }
}

/// The cost of one clock read on this machine in nanoseconds (median of a few short runs).
pub fn timer_read_cost_ns() -> f64 {
    const READS: u32 = 20_000;
    let mut runs: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            let mut last = start;
            for _ in 0..READS {
                last = std::hint::black_box(Instant::now());
            }
            (last - start).as_nanos() as f64 / f64::from(READS)
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    runs[runs.len() / 2]
}

/// What a render did and what it skipped.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RenderStats {
    /// Camera rays (all samples).
    pub primary_rays: u64,
    /// Shadow rays traced (each segment of a transparent-shadow walk counts).
    pub shadow_rays: u64,
    /// Shadow rays answered by one any-hit query because the scene has no transparent or
    /// non-shadow-casting surface (no transparent-shadow walk).
    pub shadow_rays_any_hit: u64,
    /// Light evaluations skipped before any shadow ray: beyond the light's range.
    pub lights_skipped_range: u64,
    /// ... outside a spot cone.
    pub lights_skipped_cone: u64,
    /// ... attenuated below visibility.
    pub lights_skipped_faint: u64,
    /// ... behind the surface.
    pub lights_skipped_behind: u64,
    /// ... a parallel light (sun) that no learning point of the hit's cell saw, left out by
    /// roulette (see `UNSEEN_TRACE_SHARE`).
    pub lights_skipped_unseen: u64,
    /// Reflected rays traced.
    pub reflection_rays: u64,
    /// Refracted rays traced.
    pub refraction_rays: u64,
    /// Total internal reflections.
    pub total_internal_reflections: u64,
    /// Secondary rays not traced because the maximum depth was reached.
    pub depth_cutoffs: u64,
    /// Secondary rays not traced because their contribution was below the minimum.
    pub contribution_cutoffs: u64,
    /// Hits on surfaces that neither reflect nor transmit: no secondary ray was considered.
    pub secondary_skipped: u64,
    /// Hits on opaque surfaces: no Fresnel or refraction work.
    pub refraction_skipped: u64,
    /// Texture lookups.
    pub texture_lookups: u64,
    /// Hits on untextured materials: no lookup.
    pub texture_lookups_skipped: u64,
    /// Hits whose shading normal came from a normal map.
    pub normal_map_lookups: u64,
    /// Shadow samples towards lights with a size and points drawn on emissive surfaces (each
    /// one shadow ray, unless it pointed below the surface or at an emitter's back).
    pub light_samples: u64,
    /// Rays of glossy reflections and refractions (also counted as reflected or refracted).
    pub glossy_rays: u64,
    /// Rays towards a uniform sky (each one shadow ray to infinity).
    pub sky_rays: u64,
    /// Rays that learnt the sky guide before the render (see `sky_guide`): its camera rays
    /// and theirs towards the sky, counted apart from the image's.
    pub sky_guide_rays: u64,
    /// Wall-clock time the learning took, in nanoseconds (on all the render's threads).
    pub sky_guide_ns: u64,
    /// Cells of the scene whose sky rays the guide steers.
    pub sky_guide_cells: u64,
    /// Cells of the scene from which the guide's learning saw no parallel light (sun), summed
    /// over those lights: their shadow rays there are traced by roulette.
    pub unseen_light_cells: u64,
    /// Environment-map samples (each one shadow ray to infinity, unless below the surface).
    pub environment_rays: u64,
    /// Ambient-occlusion rays (any-hit rays of the occlusion distance).
    pub ambient_occlusion_rays: u64,
    /// Alpha-mask tests (hits on MASK materials, by every kind of ray).
    pub alpha_tests: u64,
    /// Back faces of single-sided materials that camera and secondary rays went through
    /// (candidate hits the backend showed the filter, so a ray grazing an edge may count twice).
    pub back_faces_culled: u64,
    /// Rays continued through a BLEND surface's uncovered part.
    pub pass_through_rays: u64,
    /// Lit light evaluations whose specular term was skipped (black specular colour).
    pub specular_skipped: u64,
    /// Pixels that adaptive anti-aliasing refined with more samples.
    pub pixels_refined: u64,
    /// Camera samples adaptive anti-aliasing did not take (flat pixels left unrefined).
    pub aa_samples_skipped: u64,
    /// Samples whose value was NaN or infinite (replaced by black).
    pub non_finite_samples: u64,
    /// Tiles that see none of the scene, filled without tracing their camera rays (which
    /// count as primary rays all the same).
    pub empty_tiles: u64,
    /// Time split of a profiled render (zero otherwise).
    pub timings: Timings,
    /// Whether backend calls are timed (set by the renderer; not a count).
    #[serde(skip)]
    pub profiling: bool,
}

impl RenderStats {
    /// Empty counters; `profiling` turns on the timing of backend calls.
    pub fn new(profiling: bool) -> RenderStats {
        RenderStats {
            profiling,
            ..RenderStats::default()
        }
    }

    /// Runs the backend call `f`, adding its duration to `kind`'s intersection time when
    /// profiling.
    #[inline]
    pub fn timed<R>(&mut self, kind: RayKind, f: impl FnOnce() -> R) -> R {
        if !self.profiling {
            return f();
        }
        let start = Instant::now();
        let r = f();
        let ns = start.elapsed().as_nanos() as u64;
        self.timings.timer_reads += 2;
        match kind {
            RayKind::Primary => self.timings.intersect_primary_ns += ns,
            RayKind::Shadow => self.timings.intersect_shadow_ns += ns,
            RayKind::Secondary => self.timings.intersect_secondary_ns += ns,
        }
        r
    }

    /// The start of a timed stretch of work, when profiling.
    #[inline]
    pub fn clock(&self) -> Option<Instant> {
        self.profiling.then(Instant::now)
    }

    /// Ends a stretch begun by [`RenderStats::clock`], adding its duration to `slot`.
    #[inline]
    pub fn add_time(&mut self, start: Option<Instant>, slot: impl FnOnce(&mut Timings) -> &mut u64) {
        if let Some(start) = start {
            *slot(&mut self.timings) += start.elapsed().as_nanos() as u64;
            self.timings.timer_reads += 2;
        }
    }

    /// Adds `other`'s counts and times to these.
    pub fn merge(&mut self, other: &RenderStats) {
        macro_rules! add {
            ($($field:ident),+) => { $(self.$field += other.$field;)+ };
        }
        add!(
            primary_rays,
            shadow_rays,
            shadow_rays_any_hit,
            lights_skipped_range,
            lights_skipped_cone,
            lights_skipped_faint,
            lights_skipped_behind,
            lights_skipped_unseen,
            reflection_rays,
            refraction_rays,
            total_internal_reflections,
            depth_cutoffs,
            contribution_cutoffs,
            secondary_skipped,
            refraction_skipped,
            texture_lookups,
            texture_lookups_skipped,
            normal_map_lookups,
            light_samples,
            glossy_rays,
            sky_rays,
            sky_guide_rays,
            sky_guide_ns,
            sky_guide_cells,
            unseen_light_cells,
            environment_rays,
            ambient_occlusion_rays,
            alpha_tests,
            back_faces_culled,
            pass_through_rays,
            specular_skipped,
            pixels_refined,
            aa_samples_skipped,
            non_finite_samples,
            empty_tiles
        );
        let (t, o) = (&mut self.timings, &other.timings);
        t.intersect_primary_ns += o.intersect_primary_ns;
        t.intersect_shadow_ns += o.intersect_shadow_ns;
        t.intersect_secondary_ns += o.intersect_secondary_ns;
        t.tiles_ns += o.tiles_ns;
        t.camera_rays_ns += o.camera_rays_ns;
        t.background_ns += o.background_ns;
        t.film_ns += o.film_ns;
        t.timer_reads += o.timer_reads;
    }

    /// Light evaluations skipped before a shadow ray, for any reason.
    pub fn lights_skipped(&self) -> u64 {
        self.lights_skipped_range
            + self.lights_skipped_cone
            + self.lights_skipped_faint
            + self.lights_skipped_behind
            + self.lights_skipped_unseen
    }

    /// All rays traced.
    pub fn total_rays(&self) -> u64 {
        self.primary_rays + self.shadow_rays + self.reflection_rays + self.refraction_rays
    }

    /// A human-readable summary of the counts.
    pub fn report(&self) -> String {
        format!(
            "rays: {} primary, {} shadow ({} as plain any-hit queries), {} reflected, {} refracted ({} total internal reflections)\n\
             lights skipped before a shadow ray: {} (range {}, cone {}, faint {}, behind {}, unseen from the cell {})\n\
             secondary rays cut: {} by depth, {} by contribution; hits needing none: {}; opaque hits (no refraction work): {}\n\
             texture lookups: {} ({} untextured hits skipped), normal-map lookups: {}; specular terms skipped (black specular): {}\n\
             light samples (lights with a size, emissive surfaces): {}, glossy rays: {}, sky rays: {} (guided in {} cells, learnt from {} rays in {:.3} s; suns unseen in {} cells), environment samples: {}, ambient-occlusion rays: {}; alpha tests: {}, back faces culled: {} (both during traversal), rays continued through blended surfaces: {}\n\
             adaptive AA: {} pixels refined, {} samples not taken; non-finite samples: {}; tiles seeing none of the scene (not traced): {}\n",
            self.primary_rays,
            self.shadow_rays,
            self.shadow_rays_any_hit,
            self.reflection_rays,
            self.refraction_rays,
            self.total_internal_reflections,
            self.lights_skipped(),
            self.lights_skipped_range,
            self.lights_skipped_cone,
            self.lights_skipped_faint,
            self.lights_skipped_behind,
            self.lights_skipped_unseen,
            self.depth_cutoffs,
            self.contribution_cutoffs,
            self.secondary_skipped,
            self.refraction_skipped,
            self.texture_lookups,
            self.texture_lookups_skipped,
            self.normal_map_lookups,
            self.specular_skipped,
            self.light_samples,
            self.glossy_rays,
            self.sky_rays,
            self.sky_guide_cells,
            self.sky_guide_rays,
            self.sky_guide_ns as f64 * 1e-9,
            self.unseen_light_cells,
            self.environment_rays,
            self.ambient_occlusion_rays,
            self.alpha_tests,
            self.back_faces_culled,
            self.pass_through_rays,
            self.pixels_refined,
            self.aa_samples_skipped,
            self.non_finite_samples,
            self.empty_tiles
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_only_when_profiling() {
        let mut quiet = RenderStats::new(false);
        assert_eq!(quiet.timed(RayKind::Shadow, || 7), 7);
        assert_eq!(quiet.timings, Timings::default());
        let mut loud = RenderStats::new(true);
        loud.timed(RayKind::Secondary, || {
            std::thread::sleep(std::time::Duration::from_millis(2))
        });
        assert!(loud.timings.intersect_secondary_ns >= 2_000_000);
        assert_eq!(loud.timings.intersect_primary_ns + loud.timings.intersect_shadow_ns, 0);
        assert_eq!(loud.timings.timer_reads, 2);
        let mut sum = RenderStats::default();
        sum.merge(&loud);
        sum.merge(&loud);
        assert_eq!(
            sum.timings.intersect_secondary_ns,
            2 * loud.timings.intersect_secondary_ns
        );
        assert_eq!(sum.timings.timer_reads, 4);
    }

    #[test]
    fn shade_time_is_tile_time_outside_the_backend() {
        let t = Timings {
            intersect_primary_ns: 10,
            intersect_shadow_ns: 20,
            intersect_secondary_ns: 5,
            tiles_ns: 100,
            camera_rays_ns: 5,
            background_ns: 10,
            film_ns: 5,
            timer_reads: 8,
        };
        assert_eq!(t.intersect_ns(), 35);
        assert_eq!(t.shade_ns(), 65);
        assert_eq!(t.shade_hits_ns(), 45);
        assert_eq!(t.overhead_ns(25.0), 200.0);
        assert!(timer_read_cost_ns() > 0.0);
    }
}
