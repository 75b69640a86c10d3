//! Memory estimates: what loading, building and rendering a scene will take, so that a render
//! node can refuse a scene larger than its allocation before the work starts.

use crate::accel::{Backend, BuildOptions, BuildQuality};
use crate::error::{Error, Result};
use crate::files::format_bytes;
use crate::scene::Scene;

/// Bytes an acceleration structure takes per unique triangle, by backend and build, with its
/// build's temporaries: the growth of peak resident memory from loading a large scene to
/// rendering it, the larger of one BVH over 1.2M triangles and a BVH per mesh over 12.5M,
/// rounded up (the commits that set these numbers give the measurements).
fn accel_bytes_per_triangle(backend: Backend, options: &BuildOptions) -> u64 {
    match (backend, options.compact, options.quality) {
        (Backend::Bvh, ..) => 400,
        (Backend::Embree, false, BuildQuality::High) => 140,
        (Backend::Embree, false, _) => 120,
        (Backend::Embree, true, BuildQuality::Low) => 80,
        (Backend::Embree, true, _) => 60,
    }
}

/// Bytes a rendered pixel takes: the linear film, the tile scratch, and the encoded output.
const FILM_BYTES_PER_PIXEL: u64 = 32;

/// The memory a scene's meshes take, by kind: what each triangle costs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct MeshMemory {
    /// Unique triangles (each mesh counted once).
    pub triangles: u64,
    /// Vertex positions.
    pub positions: u64,
    /// Triangle vertex indices.
    pub indices: u64,
    /// Vertex normals (from the file or generated).
    pub normals: u64,
    /// Texture coordinates (both sets).
    pub uvs: u64,
    /// Vertex colours and tangents.
    pub other: u64,
}

impl MeshMemory {
    /// Measures `scene`'s mesh data.
    pub fn of(scene: &Scene) -> MeshMemory {
        let mut m = MeshMemory::default();
        for p in scene.meshes.iter().flat_map(|m| &m.primitives) {
            let bytes = |len: usize, item: usize| (len * item) as u64;
            m.triangles += p.triangles.len() as u64;
            m.positions += bytes(p.positions.len(), 12);
            m.indices += bytes(p.triangles.len(), 12);
            m.normals += bytes(p.normals.len(), 12);
            m.uvs += bytes(p.uvs.len() + p.uvs1.len(), 8);
            m.other += bytes(p.colors.len() + p.tangents.len(), 16);
        }
        m
    }

    /// All of it.
    pub fn total(&self) -> u64 {
        self.positions + self.indices + self.normals + self.uvs + self.other
    }

    /// `bytes` per unique triangle.
    pub fn per_triangle(&self, bytes: u64) -> f64 {
        bytes as f64 / self.triangles.max(1) as f64
    }

    /// One line: the total, then each kind in bytes per triangle.
    pub fn describe(&self) -> String {
        let b = |x: u64| self.per_triangle(x);
        format!(
            "{} ({:.1} B/triangle: positions {:.1}, indices {:.1}, normals {:.1}, uvs {:.1}, colours and tangents {:.1})",
            format_bytes(self.total()),
            b(self.total()),
            b(self.positions),
            b(self.indices),
            b(self.normals),
            b(self.uvs),
            b(self.other)
        )
    }
}

/// The estimated memory of a render, by part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Footprint {
    /// Vertex attributes and triangle indices ([`MeshMemory`]).
    pub mesh: u64,
    /// Decoded texture pyramids.
    pub textures: u64,
    /// The acceleration structure (an estimate per triangle and backend).
    pub accel: u64,
    /// The film and what writes it out.
    pub film: u64,
}

impl Footprint {
    /// The estimate for rendering `scene` at `width` × `height` on `backend`, its acceleration
    /// structure built with `options`.
    pub fn of(scene: &Scene, backend: Backend, options: &BuildOptions, width: u32, height: u32) -> Footprint {
        Footprint {
            mesh: MeshMemory::of(scene).total(),
            textures: scene.textures.iter().map(|t| t.bytes()).sum(),
            accel: scene.unique_triangle_count() as u64 * accel_bytes_per_triangle(backend, options),
            film: u64::from(width) * u64::from(height) * FILM_BYTES_PER_PIXEL,
        }
    }

    /// The whole estimate.
    pub fn total(&self) -> u64 {
        self.mesh + self.textures + self.accel + self.film
    }

    /// Fails, naming each part, when the estimate is larger than `limit` bytes.
    pub fn check(&self, limit: u64) -> Result<()> {
        if self.total() <= limit {
            return Ok(());
        }
        Err(Error::Invalid(format!(
            "the render needs an estimated {} (mesh {}, textures {}, BVH {}, film {}), more than the memory limit of {}",
            format_bytes(self.total()),
            format_bytes(self.mesh),
            format_bytes(self.textures),
            format_bytes(self.accel),
            format_bytes(self.film),
            format_bytes(limit)
        )))
    }
}

/// Parses a memory size: bytes, or a number with a unit `K`, `M`, `G`, `T` (powers of 1024;
/// `KB`/`KiB` and the like are read the same), e.g. `512M`, `1.5GiB`, `4096`.
pub fn parse_size(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let split = t.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number
        .parse()
        .map_err(|_| format!("{text:?} is not a size (e.g. 4096, 512M, 1.5G)"))?;
    let shift = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 0,
        "K" | "KB" | "KIB" => 10,
        "M" | "MB" | "MIB" => 20,
        "G" | "GB" | "GIB" => 30,
        "T" | "TB" | "TIB" => 40,
        _ => return Err(format!("{text:?} has an unknown unit; use K, M, G or T")),
    };
    let bytes = value * (1u64 << shift) as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!("{text:?} is not a positive size"));
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("4096"), Ok(4096));
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_size("2g"), Ok(2 << 30));
        assert_eq!(parse_size("64 KB"), Ok(64 << 10));
        for bad in ["", "M", "0", "-1G", "1X", "1.2.3G"] {
            assert!(parse_size(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn footprint_counts_every_part() {
        use crate::scene::{Mesh, Primitive};
        use glam::Vec3;
        let mut scene = Scene::default();
        scene.meshes.push(Mesh {
            name: "m".into(),
            primitives: vec![Primitive {
                positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
                normals: vec![Vec3::Z; 3],
                triangles: vec![[0, 1, 2]],
                ..Default::default()
            }],
        });
        let f = Footprint::of(&scene, Backend::Bvh, &BuildOptions::default(), 10, 10);
        assert_eq!(f.mesh, 3 * 12 + 3 * 12 + 12);
        let m = MeshMemory::of(&scene);
        assert_eq!((m.positions, m.normals, m.indices, m.uvs, m.other), (36, 36, 12, 0, 0));
        assert!(m.describe().contains("84.0 B/triangle"), "{}", m.describe());
        assert_eq!(f.film, 100 * FILM_BYTES_PER_PIXEL);
        assert_eq!(
            f.accel,
            accel_bytes_per_triangle(Backend::Bvh, &BuildOptions::default())
        );
        // Embree's compact BVH takes half the memory of its default one; a spatial-split build
        // more.
        let embree = |options: BuildOptions| Footprint::of(&scene, Backend::Embree, &options, 10, 10).accel;
        let medium = embree(BuildOptions::default());
        let compact = embree(BuildOptions {
            compact: true,
            ..BuildOptions::default()
        });
        let high = embree(BuildOptions {
            quality: BuildQuality::High,
            ..BuildOptions::default()
        });
        assert!(compact * 2 <= medium && medium < high, "{compact} {medium} {high}");
        assert!(f.check(f.total()).is_ok());
        let err = f.check(f.total() - 1).unwrap_err().to_string();
        assert!(err.contains("more than the memory limit"), "{err}");
    }
}
