//! The one primitive builder both loaders use: vertex attributes checked (finite, and of the
//! positions' count, else dropped to be regenerated or go unused), faces checked against the
//! vertex count and triangulated, zero-area triangles skipped, and every skip counted.

use super::{check_finite, is_degenerate};
use crate::error::{Error, Result};
use crate::scene::{LoadStats, Primitive};
use glam::{Vec2, Vec3, Vec4};
use std::path::Path;

/// A primitive's vertex attributes as a file gives them.
#[derive(Default)]
pub(super) struct VertexStreams {
    pub(super) positions: Vec<Vec3>,
    pub(super) normals: Vec<Vec3>,
    pub(super) uvs: Vec<Vec2>,
    pub(super) uvs1: Vec<Vec2>,
    pub(super) colors: Vec<Vec4>,
    pub(super) tangents: Vec<Vec4>,
}

/// Collects the triangles of one primitive over checked vertex attributes.
pub(super) struct PrimitiveBuilder<'a> {
    path: &'a Path,
    vertices: VertexStreams,
    triangles: Vec<[u32; 3]>,
}

/// Keeps `values` only when there is one per vertex.
fn one_per_vertex<T>(mut values: Vec<T>, count: usize) -> Vec<T> {
    if values.len() != count {
        values.clear();
    }
    values
}

impl<'a> PrimitiveBuilder<'a> {
    /// Checks `streams` of the file at `path`: a non-finite value is an error; an attribute
    /// whose count differs from the positions' is dropped, and tangents without the normals
    /// they were made for (both are then generated).
    pub(super) fn new(path: &'a Path, streams: VertexStreams) -> Result<PrimitiveBuilder<'a>> {
        let count = streams.positions.len();
        let normals = one_per_vertex(streams.normals, count);
        let tangents = if normals.is_empty() {
            Vec::new()
        } else {
            one_per_vertex(streams.tangents, count)
        };
        let vertices = VertexStreams {
            positions: streams.positions,
            normals,
            uvs: one_per_vertex(streams.uvs, count),
            uvs1: one_per_vertex(streams.uvs1, count),
            colors: one_per_vertex(streams.colors, count),
            tangents,
        };
        let v = &vertices;
        check_finite(path, "vertex position", v.positions.iter().flat_map(|p| p.to_array()))?;
        check_finite(path, "vertex normal", v.normals.iter().flat_map(|n| n.to_array()))?;
        let uvs = v.uvs.iter().chain(&v.uvs1).flat_map(|t| t.to_array());
        check_finite(path, "texture coordinate", uvs)?;
        check_finite(path, "vertex colour", v.colors.iter().flat_map(|c| c.to_array()))?;
        check_finite(path, "vertex tangent", v.tangents.iter().flat_map(|t| t.to_array()))?;
        Ok(PrimitiveBuilder {
            path,
            vertices,
            triangles: Vec::new(),
        })
    }

    /// How many vertices there are.
    pub(super) fn vertex_count(&self) -> usize {
        self.vertices.positions.len()
    }

    fn check_indices(&self, face: &[u32]) -> Result<()> {
        let n = self.vertex_count();
        match face.iter().find(|&&i| i as usize >= n) {
            Some(bad) => Err(Error::parse(
                self.path,
                format!("vertex index {bad} out of range ({n} vertices)"),
            )),
            None => Ok(()),
        }
    }

    /// Adds a triangle (a zero-area one is skipped and counted).
    pub(super) fn triangle(&mut self, tri: [u32; 3], stats: &mut LoadStats) -> Result<()> {
        self.check_indices(&tri)?;
        stats.faces_read += 1;
        if is_degenerate(&self.vertices.positions, tri) {
            stats.skipped_degenerate += 1;
        } else {
            self.triangles.push(tri);
        }
        Ok(())
    }

    /// Adds a polygon as a fan of triangles around its first vertex (one with fewer than three
    /// vertices is skipped and counted).
    pub(super) fn polygon(&mut self, face: &[u32], stats: &mut LoadStats) -> Result<()> {
        stats.faces_read += 1;
        if face.len() < 3 {
            stats.skipped_short_faces += 1;
            return Ok(());
        }
        self.check_indices(face)?;
        if face.len() > 3 {
            stats.polygons_triangulated += 1;
        }
        for k in 1..face.len() - 1 {
            let tri = [face[0], face[k], face[k + 1]];
            if is_degenerate(&self.vertices.positions, tri) {
                stats.skipped_degenerate += 1;
            } else {
                self.triangles.push(tri);
            }
        }
        Ok(())
    }

    /// The primitive with `material`, or `None` when no triangle has area.
    pub(super) fn finish(self, material: u32) -> Option<Primitive> {
        if self.triangles.is_empty() {
            return None;
        }
        let v = self.vertices;
        let mut prim = Primitive {
            positions: v.positions,
            normals: v.normals,
            uvs: v.uvs,
            uvs1: v.uvs1,
            colors: v.colors,
            tangents: v.tangents,
            triangles: self.triangles,
            material,
        };
        prim.pad_positions();
        Some(prim)
    }
}
