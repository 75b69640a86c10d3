//! Integrators turn a camera ray and its closest hit into a colour.

use super::interaction::surface_interaction;
use crate::accel::{Accelerator, GeometryTable, Hit};
use crate::math::Ray;
use crate::scene::Scene;
use glam::Vec3;

/// What every integrator provides to the tile renderer.
pub trait Integrator: Sync {
    /// The radiance along `ray`, whose closest hit (`hit`) the renderer already traced.
    fn shade_primary<A: Accelerator>(&self, accel: &A, ray: &Ray, hit: Option<Hit>) -> Vec3;
}

/// A light at the eye: diffuse colour × |N·V|, plus the background. Shows geometry and
/// materials without any light set-up.
pub struct HeadlightIntegrator<'a> {
    scene: &'a Scene,
    table: GeometryTable,
    background: Vec3,
}

impl<'a> HeadlightIntegrator<'a> {
    /// An integrator for `scene` with the given background colour.
    pub fn new(scene: &'a Scene, background: Vec3) -> Self {
        HeadlightIntegrator {
            scene,
            table: GeometryTable::new(scene),
            background,
        }
    }
}

impl Integrator for HeadlightIntegrator<'_> {
    fn shade_primary<A: Accelerator>(&self, _accel: &A, ray: &Ray, hit: Option<Hit>) -> Vec3 {
        let Some(hit) = hit else {
            return self.background;
        };
        let si = surface_interaction(self.scene, &self.table, ray, &hit);
        let material = &self.scene.materials[si.material as usize];
        material.emission + material.diffuse * si.ns.dot(-ray.direction).max(0.0)
    }
}
