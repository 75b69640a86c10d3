//! Render statistics: counted per tile (no shared atomics on the hot path) and summed.

use serde::Serialize;

/// What a render did and what it skipped.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RenderStats {
    /// Camera rays (all samples).
    pub primary_rays: u64,
    /// Shadow rays traced (each segment of a transparent-shadow walk counts).
    pub shadow_rays: u64,
    /// Light evaluations skipped before any shadow ray: beyond the light's range.
    pub lights_skipped_range: u64,
    /// ... outside a spot cone.
    pub lights_skipped_cone: u64,
    /// ... attenuated below visibility.
    pub lights_skipped_faint: u64,
    /// ... behind the surface.
    pub lights_skipped_behind: u64,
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
    /// Texture lookups.
    pub texture_lookups: u64,
    /// Pixels that adaptive anti-aliasing refined with more samples.
    pub pixels_refined: u64,
    /// Samples whose value was NaN or infinite (replaced by black).
    pub non_finite_samples: u64,
}

impl RenderStats {
    /// Adds `other`'s counts to these.
    pub fn merge(&mut self, other: &RenderStats) {
        self.primary_rays += other.primary_rays;
        self.shadow_rays += other.shadow_rays;
        self.lights_skipped_range += other.lights_skipped_range;
        self.lights_skipped_cone += other.lights_skipped_cone;
        self.lights_skipped_faint += other.lights_skipped_faint;
        self.lights_skipped_behind += other.lights_skipped_behind;
        self.reflection_rays += other.reflection_rays;
        self.refraction_rays += other.refraction_rays;
        self.total_internal_reflections += other.total_internal_reflections;
        self.depth_cutoffs += other.depth_cutoffs;
        self.contribution_cutoffs += other.contribution_cutoffs;
        self.texture_lookups += other.texture_lookups;
        self.pixels_refined += other.pixels_refined;
        self.non_finite_samples += other.non_finite_samples;
    }

    /// Light evaluations skipped before a shadow ray, for any reason.
    pub fn lights_skipped(&self) -> u64 {
        self.lights_skipped_range + self.lights_skipped_cone + self.lights_skipped_faint + self.lights_skipped_behind
    }

    /// A human-readable summary.
    pub fn report(&self) -> String {
        format!(
            "rays: {} primary, {} shadow, {} reflected, {} refracted ({} total internal reflections)\n\
             lights skipped before a shadow ray: {} (range {}, cone {}, faint {}, behind {})\n\
             secondary rays cut: {} by depth, {} by contribution\n\
             texture lookups: {}; pixels refined by adaptive AA: {}; non-finite samples: {}\n",
            self.primary_rays,
            self.shadow_rays,
            self.reflection_rays,
            self.refraction_rays,
            self.total_internal_reflections,
            self.lights_skipped(),
            self.lights_skipped_range,
            self.lights_skipped_cone,
            self.lights_skipped_faint,
            self.lights_skipped_behind,
            self.depth_cutoffs,
            self.contribution_cutoffs,
            self.texture_lookups,
            self.pixels_refined,
            self.non_finite_samples
        )
    }
}
