//! Tangent frames for normal maps: MikkTSpace (the glTF specification's requirement when a file
//! gives no `TANGENT`), from positions, normals and the normal map's texture coordinates.
//!
//! rayme's texture coordinates have v = 0 at the image's top (glTF's convention; the OBJ loader
//! flips OBJ's v), while MikkTSpace's bitangent follows increasing v. A normal map's green is
//! +Y up the image, towards decreasing v, so the handedness MikkTSpace reports is negated
//! (as three.js and Blender's glTF importer do).

use crate::scene::Primitive;
use glam::{Vec2, Vec4};

/// A primitive seen through MikkTSpace's interface: triangles, with per-corner tangents
/// accumulated per vertex (a vertex shared by triangles whose frames differ gets their mean,
/// re-orthogonalised when shaded).
struct Frames<'a> {
    prim: &'a Primitive,
    uvs: &'a [Vec2],
    sums: Vec<Vec4>,
}

impl Frames<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.prim.triangles[face][vert] as usize
    }
}

impl mikktspace::Geometry for Frames<'_> {
    fn num_faces(&self) -> usize {
        self.prim.triangles.len()
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.prim.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.prim.normals[self.vertex(face, vert)].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.vertex(face, vert)].to_array()
    }

    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        let v = self.vertex(face, vert);
        let [x, y, z, w] = tangent;
        // The handedness of the last corner wins; directions add up.
        self.sums[v] = Vec4::new(self.sums[v].x + x, self.sums[v].y + y, self.sums[v].z + z, w);
    }
}

/// Fills `prim.tangents` with MikkTSpace tangents for texture-coordinate set `tex_coord`.
/// Leaves them empty when the primitive lacks normals or those coordinates, or MikkTSpace
/// gives up (no area in texture space); the normal map is then not applied.
pub fn generate(prim: &mut Primitive, tex_coord: u32) {
    let uvs = if tex_coord == 1 { &prim.uvs1 } else { &prim.uvs };
    if prim.normals.len() != prim.positions.len() || uvs.len() != prim.positions.len() {
        return;
    }
    let mut frames = Frames {
        prim,
        uvs,
        sums: vec![Vec4::ZERO; prim.positions.len()],
    };
    if !mikktspace::generate_tangents(&mut frames) {
        return;
    }
    let tangents = frames
        .sums
        .into_iter()
        .map(|t| {
            let dir = t.truncate().normalize_or_zero();
            dir.extend(if t.w < 0.0 { 1.0 } else { -1.0 })
        })
        .collect();
    prim.tangents = tangents;
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn a_plane_mapped_along_x_gets_tangent_x() {
        let mut p = Primitive {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            normals: vec![Vec3::Z; 4],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        };
        generate(&mut p, 0);
        assert_eq!(p.tangents.len(), 4);
        for t in &p.tangents {
            assert!((t.truncate() - Vec3::X).length() < 1e-5, "{t}");
            assert_eq!(t.w, -1.0, "v grows along +Y, so green (up the image) is −Y = −(N × T)");
        }
        // Mirrored in u: the tangent turns round and the handedness flips.
        p.uvs = vec![Vec2::X, Vec2::ZERO, Vec2::Y, Vec2::ONE];
        generate(&mut p, 0);
        for t in &p.tangents {
            assert!((t.truncate() + Vec3::X).length() < 1e-5, "{t}");
            assert_eq!(t.w, 1.0, "N × T = −Y is up the image");
        }
        let mut bare = Primitive {
            normals: Vec::new(),
            ..p
        };
        bare.tangents.clear();
        generate(&mut bare, 0);
        assert!(bare.tangents.is_empty(), "no normals, no frame");
    }
}
