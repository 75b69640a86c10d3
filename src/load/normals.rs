//! Smooth vertex normals for meshes that have none, with a crease angle so hard edges stay hard.
//!
//! Corners at the same position (welded by exact coordinates, so UV seams do not split the
//! shading) average the normals of the faces around them whose normal lies within the crease
//! angle of the corner's own face, each weighted by the face's angle at that corner (Thürmer &
//! Wüthrich), so the result does not depend on how a polygon was triangulated. Each distinct (vertex, normal) pair becomes a
//! vertex of the output.

use crate::scene::Primitive;
use glam::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Default crease angle in degrees: edges sharper than this stay hard.
pub const DEFAULT_CREASE_ANGLE_DEG: f32 = 40.0;

/// Gives every primitive without normals generated ones (in parallel over primitives).
pub fn generate_missing_normals(primitives: &mut [Primitive], crease_angle_deg: f32) {
    primitives
        .par_iter_mut()
        .filter(|p| p.normals.is_empty())
        .for_each(|p| smooth_normals(p, crease_angle_deg));
}

/// Replaces the primitive's vertices with ones carrying smooth normals.
pub fn smooth_normals(prim: &mut Primitive, crease_angle_deg: f32) {
    let cos_crease = crease_angle_deg.clamp(0.0, 180.0).to_radians().cos();
    let face_unit: Vec<Vec3> = prim
        .triangles
        .iter()
        .map(|&[a, b, c]| {
            let (pa, pb, pc) = (
                prim.positions[a as usize],
                prim.positions[b as usize],
                prim.positions[c as usize],
            );
            (pb - pa).cross(pc - pa).normalize_or_zero()
        })
        .collect();
    // The angle of face f at its corner in position group g.
    let corner_angle = |f: usize, g: u32, group: &[u32]| -> f32 {
        let tri = prim.triangles[f];
        let k = tri.iter().position(|&v| group[v as usize] == g).unwrap_or(0);
        let p = |i: usize| prim.positions[tri[i % 3] as usize];
        (p(k + 1) - p(k)).angle_between(p(k + 2) - p(k))
    };
    // Weld by position: position → faces touching it.
    let mut weld: HashMap<[u32; 3], u32> = HashMap::with_capacity(prim.positions.len());
    let group: Vec<u32> = prim
        .positions
        .iter()
        .map(|p| {
            let key = p.to_array().map(f32::to_bits);
            let next = weld.len() as u32;
            *weld.entry(key).or_insert(next)
        })
        .collect();
    let mut faces_at: Vec<Vec<u32>> = vec![Vec::new(); weld.len()];
    for (f, tri) in prim.triangles.iter().enumerate() {
        for &v in tri {
            let g = &mut faces_at[group[v as usize] as usize];
            if g.last() != Some(&(f as u32)) {
                g.push(f as u32);
            }
        }
    }
    // One normal per corner, then dedupe (vertex, normal) into new vertices.
    let mut remap: HashMap<(u32, [u32; 3]), u32> = HashMap::with_capacity(prim.positions.len());
    let mut positions = Vec::with_capacity(prim.positions.len());
    let mut normals = Vec::with_capacity(prim.positions.len());
    let mut uvs = Vec::with_capacity(if prim.uvs.is_empty() { 0 } else { prim.positions.len() });
    let mut triangles = Vec::with_capacity(prim.triangles.len());
    for (f, tri) in prim.triangles.iter().enumerate() {
        let mut out = [0u32; 3];
        for (k, &v) in tri.iter().enumerate() {
            let own = face_unit[f];
            let sum: Vec3 = faces_at[group[v as usize] as usize]
                .iter()
                .filter(|&&g| face_unit[g as usize].dot(own) >= cos_crease)
                .map(|&g| face_unit[g as usize] * corner_angle(g as usize, group[v as usize], &group))
                .sum();
            let n = sum.try_normalize().unwrap_or(own);
            let key = (v, n.to_array().map(f32::to_bits));
            out[k] = *remap.entry(key).or_insert_with(|| {
                positions.push(prim.positions[v as usize]);
                normals.push(n);
                if !prim.uvs.is_empty() {
                    uvs.push(prim.uvs[v as usize]);
                }
                positions.len() as u32 - 1
            });
        }
        triangles.push(out);
    }
    prim.positions = positions;
    prim.normals = normals;
    prim.uvs = uvs;
    prim.triangles = triangles;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube as 12 triangles over 8 shared corners.
    fn cube() -> Primitive {
        let positions: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Primitive {
            positions,
            triangles,
            ..Default::default()
        }
    }

    #[test]
    fn cube_edges_stay_hard_below_the_crease_angle() {
        let mut p = cube();
        smooth_normals(&mut p, 40.0);
        // Every corner keeps its face's axis-aligned normal: 6 faces × 4 corners.
        assert_eq!(p.positions.len(), 24);
        for (t, tri) in p.triangles.iter().enumerate() {
            let [a, b, c] = p.corners(t as u32);
            let face = (b - a).cross(c - a).normalize();
            for &v in tri {
                assert!((p.normals[v as usize] - face).length() < 1e-6);
            }
        }
    }

    #[test]
    fn cube_corners_average_above_the_crease_angle() {
        let mut p = cube();
        smooth_normals(&mut p, 100.0);
        assert_eq!(p.positions.len(), 8, "one normal per corner");
        for (v, n) in p.positions.iter().zip(&p.normals) {
            let outward = (*v - Vec3::splat(0.5)).normalize();
            assert!((*n - outward).length() < 1e-5, "{v}: {n}");
        }
    }

    #[test]
    fn seams_with_split_vertices_still_shade_smoothly() {
        // A tessellated cylinder band whose seam duplicates vertices (as UV seams do).
        let n = 16;
        let mut positions = Vec::new();
        for i in 0..=n {
            // The seam column (i = n) repeats column 0's coordinates exactly, as UV seams do.
            let a = std::f32::consts::TAU * (i % n) as f32 / n as f32;
            let p = Vec3::new(a.cos(), 0.0, a.sin());
            positions.push(p);
            positions.push(p + Vec3::Y);
        }
        let triangles = (0..n as u32)
            .flat_map(|i| [[2 * i, 2 * i + 1, 2 * i + 2], [2 * i + 1, 2 * i + 3, 2 * i + 2]])
            .collect();
        let mut p = Primitive {
            positions,
            triangles,
            ..Default::default()
        };
        smooth_normals(&mut p, 40.0);
        for (v, nrm) in p.positions.iter().zip(&p.normals) {
            let radial = Vec3::new(v.x, 0.0, v.z).normalize();
            assert!(nrm.dot(radial).abs() > 0.999, "normal at {v} is {nrm}");
        }
    }
}
