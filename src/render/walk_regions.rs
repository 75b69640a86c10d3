//! Where a shadow ray has to walk: the world-space boxes around the surfaces a plain any-hit
//! query would get wrong — transparent ones (light passes, dimmed) and ones that cast no
//! shadow (light passes untouched). A shadow ray whose segment meets none of them can only be
//! stopped by opaque casters, so the any-hit answer is the walk's answer, and the ray can go
//! to the backend with the others of its batch instead of walking surface by surface.

use crate::math::{Bounds3, Ray};
use crate::scene::Scene;

/// Boxes kept apart; a scene with more transparent or non-casting primitives gets one box
/// around them all (still exact, less selective), so the test per ray stays short.
const MAX_REGIONS: usize = 32;

/// Padding of each box, relative to its size and position, so the single-precision slab test
/// can only err towards "walk" ([`Bounds3::padded`]).
const REGION_PADDING: f32 = 1e-4;

/// The regions of one scene.
#[derive(Clone, Debug)]
pub(super) struct WalkRegions {
    /// Every shadow ray walks (the skip is off).
    everywhere: bool,
    boxes: Vec<Bounds3>,
}

impl WalkRegions {
    /// The regions of `scene`: a box around each placed primitive that is transparent
    /// (`transparent` of its material index) or casts no shadow (its instance's `castShadow`,
    /// else its material's); or every ray walks, when `everywhere`.
    pub(super) fn of(scene: &Scene, transparent: impl Fn(u32) -> bool, everywhere: bool) -> WalkRegions {
        let mut boxes = Vec::new();
        if !everywhere {
            for inst in &scene.instances {
                for prim in &scene.meshes[inst.mesh as usize].primitives {
                    let material = &scene.materials[prim.material as usize];
                    let casts = inst.cast_shadow.unwrap_or(material.cast_shadow);
                    if !casts || transparent(prim.material) {
                        let world = prim.bounds().transformed(&inst.object_to_world);
                        if !world.is_empty() {
                            boxes.push(world.padded(REGION_PADDING));
                        }
                    }
                }
            }
        }
        if boxes.len() > MAX_REGIONS {
            let all = boxes.iter().fold(Bounds3::EMPTY, |acc, b| acc.union(b));
            boxes = vec![all];
        }
        WalkRegions { everywhere, boxes }
    }

    /// Whether the shadow segment `ray` may meet a surface a plain any-hit query gets wrong.
    #[inline]
    pub(super) fn needs_walk(&self, ray: &Ray) -> bool {
        self.everywhere || self.boxes.iter().any(|b| b.may_be_hit_by(ray))
    }
}
