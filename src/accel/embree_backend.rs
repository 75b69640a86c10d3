//! The Embree 4 backend. Embree reads the scene's vertex and index buffers where they lie
//! (shared buffers: one copy in memory). A mesh placed by several instances, or by one with a
//! transform in a large scene, is committed as its own scene (in parallel with the others) and
//! referenced by Embree instances; a mesh placed once as it is, or with a transform in a scene
//! small enough to flatten, is attached directly to the top-level scene (no instancing
//! overhead per ray).

use super::{Accelerator, BuildOptions, BuildQuality, GeometryTable, Hit, HitFilter};
use crate::embree::{
    self, Accept, Candidate, Device, DeviceMemory, Packet, Packet16, Packet4, Packet8, PacketWidth, RTCHit, RTCRay,
    RTCRayHit, RawHit, SceneBuilder, SceneFlags, INVALID_GEOMETRY_ID,
};
use crate::error::{Error, Result};
use crate::math::{Bounds3, Ray};
use crate::scene::{Material, Mesh, Scene};
use glam::Mat4;
use rayon::prelude::*;
use std::sync::Arc;

/// An Embree scene over a rayme scene, with the id mapping back to instances and primitives.
pub struct EmbreeAccel<'s> {
    scene: embree::Scene<'s>,
    /// Top-level Embree geometry id → geometry-table id (of primitive 0 for instances).
    top_to_table: Vec<u32>,
    device: Device,
    /// The scene's bounds, padded: rays that miss it are masked off their packets, and a packet
    /// whose rays all miss is not sent to Embree.
    cull: Bounds3,
    /// The packet width batches are traced in: the widest the CPU traces natively.
    packet_width: PacketWidth,
}

fn backend_err(e: embree::EmbreeError) -> Error {
    Error::Backend(e.to_string())
}

/// Whether rays may pass some of `materials[index]`'s surfaces (its geometry consults filters).
fn lets_rays_pass(materials: &[Material], index: u32) -> bool {
    materials.get(index as usize).is_some_and(|m| m.lets_rays_pass())
}

/// Attaches `mesh`'s primitives as they are, sharing their buffers.
fn attach_shared<'s>(builder: &mut SceneBuilder<'s>, mesh: &'s Mesh, materials: &[Material]) -> Result<Vec<u32>> {
    mesh.primitives
        .iter()
        .map(|prim| {
            builder
                .attach_shared_triangles(
                    &prim.positions,
                    &prim.triangles,
                    lets_rays_pass(materials, prim.material),
                )
                .map_err(backend_err)
        })
        .collect()
}

/// Attaches `mesh`'s primitives placed by `transform` (copied, transformed).
fn attach_transformed(
    builder: &mut SceneBuilder,
    mesh: &Mesh,
    materials: &[Material],
    transform: &Mat4,
) -> Result<Vec<u32>> {
    mesh.primitives
        .iter()
        .map(|prim| {
            let positions: Vec<[f32; 3]> = prim
                .positions
                .iter()
                .map(|&p| transform.transform_point3(p).to_array())
                .collect();
            builder
                .attach_triangles(&positions, &prim.triangles, lets_rays_pass(materials, prim.material))
                .map_err(backend_err)
        })
        .collect()
}

impl<'s> EmbreeAccel<'s> {
    /// Builds the Embree scene.
    pub fn build(scene: &'s Scene, options: BuildOptions) -> Result<EmbreeAccel<'s>> {
        let flags = SceneFlags {
            robust: options.robust,
            compact: options.compact,
        };
        let quality = match options.quality {
            BuildQuality::Low => embree::BuildQuality::Low,
            BuildQuality::Medium => embree::BuildQuality::Medium,
            BuildQuality::High => embree::BuildQuality::High,
        };
        // Rays that miss every vertex's box cannot hit a triangle.
        let cull = super::cull_bounds(scene);
        let device = Device::new("").map_err(backend_err)?;
        let table = GeometryTable::new(scene);
        let counts = scene.instance_counts();
        let large = scene.unique_triangle_count() >= options.flatten_limit_triangles;
        let mut moved = vec![false; scene.meshes.len()];
        for inst in &scene.instances {
            moved[inst.mesh as usize] |= inst.object_to_world != Mat4::IDENTITY;
        }
        // Meshes that become child scenes, committed in parallel.
        let build_child = |(m, mesh): (usize, &'s Mesh)| -> Result<Option<Arc<embree::Scene<'s>>>> {
            if !(counts[m] > 1 || (counts[m] == 1 && large && moved[m])) {
                return Ok(None);
            }
            let mut child = SceneBuilder::new(&device, quality, flags).map_err(backend_err)?;
            let ids = attach_shared(&mut child, mesh, &scene.materials)?;
            debug_assert!(ids.iter().enumerate().all(|(i, &id)| id == i as u32));
            Ok(Some(Arc::new(child.commit().map_err(backend_err)?)))
        };
        let shared: Vec<Option<Arc<embree::Scene<'s>>>> = scene
            .meshes
            .par_iter()
            .enumerate()
            .map(build_child)
            .collect::<Result<_>>()?;
        let mut top = SceneBuilder::new(&device, quality, flags).map_err(backend_err)?;
        let mut top_to_table = Vec::new();
        for (i, inst) in scene.instances.iter().enumerate() {
            let base = table.instance_base(i as u32);
            let mesh = &scene.meshes[inst.mesh as usize];
            let ids: Vec<u32> = match &shared[inst.mesh as usize] {
                Some(child) => {
                    let id = top
                        .attach_instance(child, &inst.object_to_world.to_cols_array())
                        .map_err(backend_err)?;
                    vec![id]
                }
                None if inst.object_to_world == Mat4::IDENTITY => attach_shared(&mut top, mesh, &scene.materials)?,
                None => attach_transformed(&mut top, mesh, &scene.materials, &inst.object_to_world)?,
            };
            for (k, id) in ids.into_iter().enumerate() {
                let id = id as usize;
                if top_to_table.len() <= id {
                    top_to_table.resize(id + 1, u32::MAX);
                }
                top_to_table[id] = base + k as u32;
            }
        }
        let scene = top.commit().map_err(backend_err)?;
        Ok(EmbreeAccel {
            scene,
            top_to_table,
            packet_width: device.native_packet_width(),
            device,
            cull,
        })
    }

    /// What Embree allocated for this scene: its BVHs and the buffers it copied (transformed
    /// vertices), now and at the build's peak.
    pub fn memory(&self) -> DeviceMemory {
        self.device.memory()
    }

    /// The width of the packets batches of rays are traced in.
    pub fn packet_width(&self) -> PacketWidth {
        self.packet_width
    }

    /// The Embree runtime version in use.
    pub fn version(&self) -> String {
        self.device.version_string()
    }

    #[inline]
    fn table_id(&self, geom_id: u32, inst_id: u32) -> u32 {
        if inst_id != INVALID_GEOMETRY_ID {
            self.top_to_table[inst_id as usize] + geom_id
        } else {
            self.top_to_table[geom_id as usize]
        }
    }

    #[inline]
    fn rtc_ray(ray: &Ray) -> RTCRay {
        RTCRay {
            org_x: ray.origin.x,
            org_y: ray.origin.y,
            org_z: ray.origin.z,
            tnear: ray.t_min,
            dir_x: ray.direction.x,
            dir_y: ray.direction.y,
            dir_z: ray.direction.z,
            time: 0.0,
            tfar: ray.t_max,
            mask: u32::MAX,
            id: 0,
            flags: 0,
        }
    }

    #[inline]
    fn rtc_ray_hit(ray: &Ray) -> RTCRayHit {
        RTCRayHit {
            ray: Self::rtc_ray(ray),
            hit: RTCHit {
                geomID: INVALID_GEOMETRY_ID,
                instID: [INVALID_GEOMETRY_ID],
                ..Default::default()
            },
        }
    }

    /// The hit a single-ray query found, if any.
    #[inline]
    fn hit_of(&self, rh: &RTCRayHit) -> Option<Hit> {
        (rh.hit.geomID != INVALID_GEOMETRY_ID).then(|| Hit {
            t: rh.ray.tfar,
            u: rh.hit.u,
            v: rh.hit.v,
            geometry: self.table_id(rh.hit.geomID, rh.hit.instID[0]),
            triangle: rh.hit.primID,
        })
    }
}

impl Accelerator for EmbreeAccel<'_> {
    fn cull_bounds(&self) -> Bounds3 {
        self.cull
    }

    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut rh = Self::rtc_ray_hit(ray);
        self.scene.intersect1(&mut rh);
        self.hit_of(&rh)
    }

    #[inline]
    fn occluded(&self, ray: &Ray) -> bool {
        let mut r = Self::rtc_ray(ray);
        self.scene.occluded1(&mut r)
    }

    fn intersect_many(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        self.intersect_packets(rays, hits, false, None);
    }

    fn occluded_many(&self, rays: &[Ray], blocked: &mut [bool]) {
        self.occluded_packets(rays, blocked, false, None);
    }

    fn intersect_coherent(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        self.intersect_packets(rays, hits, true, None);
    }

    fn occluded_coherent(&self, rays: &[Ray], blocked: &mut [bool]) {
        self.occluded_packets(rays, blocked, true, None);
    }

    fn intersect_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> Option<Hit> {
        if !self.scene.is_filtered() {
            return self.intersect(ray);
        }
        let mut rh = Self::rtc_ray_hit(ray);
        let accept = |c: &Candidate| !filter.passes(ray, &self.raw_hit(&c.hit));
        self.scene.intersect1_filtered(&mut rh, &accept);
        self.hit_of(&rh)
    }

    fn occluded_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> bool {
        if !self.scene.is_filtered() {
            return self.occluded(ray);
        }
        let mut r = Self::rtc_ray(ray);
        let accept = |c: &Candidate| !filter.passes(ray, &self.raw_hit(&c.hit));
        self.scene.occluded1_filtered(&mut r, &accept)
    }

    fn intersect_many_filtered(&self, rays: &[Ray], hits: &mut [Option<Hit>], coherent: bool, filter: &dyn HitFilter) {
        if !self.scene.is_filtered() {
            return self.intersect_packets(rays, hits, coherent, None);
        }
        self.intersect_packets(rays, hits, coherent, Some(filter));
    }

    fn occluded_many_filtered(&self, rays: &[Ray], blocked: &mut [bool], coherent: bool, filter: &dyn HitFilter) {
        if !self.scene.is_filtered() {
            return self.occluded_packets(rays, blocked, coherent, None);
        }
        self.occluded_packets(rays, blocked, coherent, Some(filter));
    }
}

impl EmbreeAccel<'_> {
    /// Closest hits of `rays` in packets of the native width; `filter`, when given, is
    /// consulted on filtered geometries.
    fn intersect_packets(
        &self,
        rays: &[Ray],
        hits: &mut [Option<Hit>],
        coherent: bool,
        filter: Option<&dyn HitFilter>,
    ) {
        match self.packet_width {
            PacketWidth::Four => self.intersect_packets_of::<Packet4>(rays, hits, coherent, filter),
            PacketWidth::Eight => self.intersect_packets_of::<Packet8>(rays, hits, coherent, filter),
            PacketWidth::Sixteen => self.intersect_packets_of::<Packet16>(rays, hits, coherent, filter),
        }
    }

    /// Occlusion of `rays` in packets of the native width; `filter` as for
    /// [`EmbreeAccel::intersect_packets`].
    fn occluded_packets(&self, rays: &[Ray], blocked: &mut [bool], coherent: bool, filter: Option<&dyn HitFilter>) {
        match self.packet_width {
            PacketWidth::Four => self.occluded_packets_of::<Packet4>(rays, blocked, coherent, filter),
            PacketWidth::Eight => self.occluded_packets_of::<Packet8>(rays, blocked, coherent, filter),
            PacketWidth::Sixteen => self.occluded_packets_of::<Packet16>(rays, blocked, coherent, filter),
        }
    }

    /// Closest hits in packets of `P`'s width. Rays that miss the scene's bounds stay inactive,
    /// and a packet with no active lane is not sent to Embree.
    fn intersect_packets_of<P: Packet>(
        &self,
        rays: &[Ray],
        hits: &mut [Option<Hit>],
        coherent: bool,
        filter: Option<&dyn HitFilter>,
    ) {
        let mut packet = P::default();
        for (chunk, out) in rays.chunks(P::LANES).zip(hits.chunks_mut(P::LANES)) {
            for k in 0..P::LANES {
                let ray = chunk.get(k).filter(|r| self.cull.may_be_hit_by(r));
                packet.set_lane(k, ray.map(Self::rtc_ray).as_ref());
            }
            if !packet.any_active() {
                out.fill(None);
                continue;
            }
            let accept =
                |c: &Candidate| filter.is_some_and(|f| !f.passes(&chunk[c.ray as usize], &self.raw_hit(&c.hit)));
            packet.intersect(&self.scene, coherent, filter.map(|_| &accept as &Accept<'_>));
            for (k, h) in out.iter_mut().enumerate() {
                *h = packet.hit(k).map(|l| self.raw_hit(&l));
            }
        }
    }

    /// Occlusion in packets of `P`'s width.
    fn occluded_packets_of<P: Packet>(
        &self,
        rays: &[Ray],
        blocked: &mut [bool],
        coherent: bool,
        filter: Option<&dyn HitFilter>,
    ) {
        let mut packet = P::default();
        for (chunk, out) in rays.chunks(P::LANES).zip(blocked.chunks_mut(P::LANES)) {
            for k in 0..P::LANES {
                packet.set_lane(k, chunk.get(k).map(Self::rtc_ray).as_ref());
            }
            let accept =
                |c: &Candidate| filter.is_some_and(|f| !f.passes(&chunk[c.ray as usize], &self.raw_hit(&c.hit)));
            packet.occlude(&self.scene, coherent, filter.map(|_| &accept as &Accept<'_>));
            for (k, b) in out.iter_mut().enumerate() {
                *b = packet.blocked(k);
            }
        }
    }

    /// An Embree hit (a packet lane's, a filter candidate's) in rayme's terms.
    #[inline]
    fn raw_hit(&self, l: &RawHit) -> Hit {
        Hit {
            t: l.t,
            u: l.u,
            v: l.v,
            geometry: self.table_id(l.geom_id, l.inst_id),
            triangle: l.prim_id,
        }
    }
}
