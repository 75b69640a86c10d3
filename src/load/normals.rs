//! Smooth vertex normals for meshes that have none, with a crease angle so hard edges stay hard.
//!
//! Corners at the same position (welded by exact coordinates, so UV seams do not split the
//! shading) average the normals of the faces around them whose normal lies within the crease
//! angle of the corner's own face, each weighted by the face's angle at that corner (Thürmer &
//! Wüthrich), so the result does not depend on how a polygon was triangulated. Each distinct
//! (vertex, normal) pair becomes a vertex of the output.
//!
//! No hashing: welding sorts the positions' bit patterns (a hostile file cannot make it slow
//! with colliding keys), the faces around each position are one flat table, and the output
//! vertices of each input vertex are a short chain.

use crate::scene::Primitive;
use glam::Vec3;

/// Default crease angle in degrees: edges sharper than this stay hard.
pub const DEFAULT_CREASE_ANGLE_DEG: f32 = 40.0;

/// End of a chain in [`smooth_normals`]'s vertex lists.
const NONE: u32 = u32::MAX;

/// One face around a welded position: its unit normal, its angle there, and which of its
/// corners lie there.
#[derive(Clone, Copy, Default)]
struct FaceAtCorner {
    unit: Vec3,
    angle: f32,
    face: u32,
    /// Bit k set: corner k of the face is at this position.
    corners: u8,
}

/// The faces around each welded position, in face order: `faces[start[g]..start[g + 1]]`,
/// laid out flat so a pass over the positions reads memory in order.
struct FacesAround {
    start: Vec<u32>,
    faces: Vec<FaceAtCorner>,
}

impl FacesAround {
    /// `group[v]` numbers vertex v's position (below `group.len()`); `face_unit[f]` and
    /// `face_angles[f][k]` are face f's unit normal and its angle at corner k.
    fn new(triangles: &[[u32; 3]], group: &[u32], face_unit: &[Vec3], face_angles: &[[f32; 3]]) -> FacesAround {
        let groups = group.len();
        // A face is listed once per position, with its angle at its first corner there.
        let corners = |tri: &[u32; 3]| {
            let g = tri.map(|v| group[v as usize]);
            let mask = |k: usize| (0..3).filter(|&j| g[j] == g[k]).fold(0u8, |m, j| m | 1 << j);
            [
                Some((g[0], 0, mask(0))),
                (g[1] != g[0]).then(|| (g[1], 1, mask(1))),
                (g[2] != g[0] && g[2] != g[1]).then(|| (g[2], 2, mask(2))),
            ]
        };
        let mut start = vec![0u32; groups + 1];
        for tri in triangles {
            for (g, _, _) in corners(tri).into_iter().flatten() {
                start[g as usize + 1] += 1;
            }
        }
        for g in 0..groups {
            start[g + 1] += start[g];
        }
        let mut fill = start.clone();
        let mut faces = vec![FaceAtCorner::default(); start[groups] as usize];
        for (f, tri) in triangles.iter().enumerate() {
            for (g, k, mask) in corners(tri).into_iter().flatten() {
                faces[fill[g as usize] as usize] = FaceAtCorner {
                    unit: face_unit[f],
                    angle: face_angles[f][k],
                    face: f as u32,
                    corners: mask,
                };
                fill[g as usize] += 1;
            }
        }
        FacesAround { start, faces }
    }

    /// Every corner's smooth normal, at `3 f + k` for corner k of face f: the angle-weighted
    /// sum of the normals around its position within the crease of its face's own normal,
    /// normalised (the face's own normal when that sum vanishes).
    fn corner_normals(&self, face_count: usize, crease_angle_deg: f32) -> Vec<Vec3> {
        let cos_crease = crease_angle_deg.to_radians().cos();
        // Faces all within this angle of one axis are pairwise within the crease, with a margin
        // no float error in the pairwise test can cross.
        let cos_half_crease = (0.5 * crease_angle_deg.to_radians() - CONE_MARGIN_RAD).max(0.0).cos();
        let mut normals = vec![Vec3::ZERO; 3 * face_count];
        let mut write = |corner: &FaceAtCorner, normal: Vec3| {
            for k in 0..3 {
                if corner.corners & 1 << k != 0 {
                    normals[3 * corner.face as usize + k] = normal;
                }
            }
        };
        for range in self.start.windows(2) {
            let around = &self.faces[range[0] as usize..range[1] as usize];
            if let Some(normal) = smooth_everywhere(around, cos_half_crease) {
                around.iter().for_each(|corner| write(corner, normal));
                continue;
            }
            for corner in around {
                let own = corner.unit;
                let mut sum = Vec3::ZERO;
                for face in around {
                    let weight = if face.unit.dot(own) >= cos_crease {
                        face.angle
                    } else {
                        0.0
                    };
                    sum += face.unit * weight;
                }
                write(corner, sum.try_normalize().unwrap_or(own));
            }
        }
        normals
    }
}

/// Slack of the cone test in [`smooth_everywhere`], in radians.
const CONE_MARGIN_RAD: f32 = 1e-3;

/// When every face around a position lies within the crease of every other (all within half
/// of it of their mean direction), every corner there sums all of them, in the same order:
/// that one normal, found with a pass over the faces instead of one per corner. `None` when
/// some pair may be creased, or the sum vanishes (each corner then falls back to its face's).
fn smooth_everywhere(around: &[FaceAtCorner], cos_half_crease: f32) -> Option<Vec3> {
    let axis = around
        .iter()
        .fold(Vec3::ZERO, |sum, face| sum + face.unit)
        .try_normalize()?;
    if !around.iter().all(|face| face.unit.dot(axis) >= cos_half_crease) {
        return None;
    }
    let mut sum = Vec3::ZERO;
    for face in around {
        sum += face.unit * face.angle;
    }
    sum.try_normalize()
}

/// Welds vertices by exact position: `group[v]` is the lowest-numbered vertex at `v`'s
/// position. Numbering by vertex rather than by sorted position keeps the mesh's own locality,
/// so the tables indexed by it are read and written near where the faces are.
fn weld(positions: &[Vec3]) -> Vec<u32> {
    let mut order: Vec<([u32; 3], u32)> = (positions.iter().enumerate())
        .map(|(v, p)| (p.to_array().map(f32::to_bits), v as u32))
        .collect();
    order.sort_unstable();
    let mut group = vec![0u32; positions.len()];
    let mut lowest = 0;
    for (i, &(key, v)) in order.iter().enumerate() {
        if i == 0 || order[i - 1].0 != key {
            lowest = v;
        }
        group[v as usize] = lowest;
    }
    group
}

/// Replaces the primitive's vertices with ones carrying smooth normals.
pub fn smooth_normals(prim: &mut Primitive, crease_angle_deg: f32) {
    let crease_angle_deg = crease_angle_deg.clamp(0.0, 180.0);
    let p = |v: u32| prim.positions[v as usize];
    let face_unit: Vec<Vec3> = prim
        .triangles
        .iter()
        .map(|&[a, b, c]| (p(b) - p(a)).cross(p(c) - p(a)).normalize_or_zero())
        .collect();
    // Each face's angle at each of its corners.
    let face_angles: Vec<[f32; 3]> = prim
        .triangles
        .iter()
        .map(|tri| {
            std::array::from_fn(|k| (p(tri[(k + 1) % 3]) - p(tri[k])).angle_between(p(tri[(k + 2) % 3]) - p(tri[k])))
        })
        .collect();
    let group = weld(&prim.positions);
    let around = FacesAround::new(&prim.triangles, &group, &face_unit, &face_angles);
    let corner_normals = around.corner_normals(prim.triangles.len(), crease_angle_deg);
    // One output vertex per distinct (vertex, normal), numbered in order of first use: those
    // made from input vertex v are the chain first[v] → next[..] → NONE.
    let n = prim.positions.len();
    let mut first = vec![NONE; n];
    let mut next: Vec<u32> = Vec::with_capacity(n);
    let mut source: Vec<u32> = Vec::with_capacity(n);
    let mut normals: Vec<Vec3> = Vec::with_capacity(n);
    let mut triangles = Vec::with_capacity(prim.triangles.len());
    for (f, tri) in prim.triangles.iter().enumerate() {
        let mut out = [0u32; 3];
        for (k, &v) in tri.iter().enumerate() {
            let normal = corner_normals[3 * f + k];
            let bits = normal.to_array().map(f32::to_bits);
            let mut link = first[v as usize];
            let mut last = NONE;
            while link != NONE && normals[link as usize].to_array().map(f32::to_bits) != bits {
                last = link;
                link = next[link as usize];
            }
            if link == NONE {
                link = source.len() as u32;
                source.push(v);
                normals.push(normal);
                next.push(NONE);
                if last == NONE {
                    first[v as usize] = link;
                } else {
                    next[last as usize] = link;
                }
            }
            out[k] = link;
        }
        triangles.push(out);
    }
    // Every other per-vertex attribute follows its vertex.
    fn gather<T: Copy>(values: &mut Vec<T>, source: &[u32]) {
        if !values.is_empty() {
            // One spare element: positions keep it (Primitive::pad_positions) and the rest
            // cost little.
            let mut out = Vec::with_capacity(source.len() + 1);
            out.extend(source.iter().map(|&v| values[v as usize]));
            *values = out;
        }
    }
    gather(&mut prim.positions, &source);
    gather(&mut prim.uvs, &source);
    gather(&mut prim.uvs1, &source);
    gather(&mut prim.colors, &source);
    gather(&mut prim.tangents, &source);
    prim.normals = normals;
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

    #[test]
    fn every_attribute_follows_its_vertex() {
        let mut p = cube();
        let tag = |v: Vec3| v.x + 2.0 * v.y + 4.0 * v.z;
        p.colors = p.positions.iter().map(|&v| glam::Vec4::splat(tag(v))).collect();
        p.uvs = p.positions.iter().map(|&v| glam::Vec2::splat(tag(v))).collect();
        p.uvs1 = p.uvs.clone();
        smooth_normals(&mut p, 40.0);
        assert_eq!(p.positions.len(), 24);
        assert_eq!(p.colors.len(), 24);
        assert_eq!(p.uvs1.len(), 24);
        for (i, &v) in p.positions.iter().enumerate() {
            assert_eq!(p.colors[i].x, tag(v));
            assert_eq!(p.uvs[i].x, tag(v));
            assert_eq!(p.uvs1[i].y, tag(v));
        }
    }
}
