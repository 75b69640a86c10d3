//! The scene model every loader produces and every later stage reads: meshes in object space,
//! instances placing them in the world, materials, lights and cameras.

mod environment;
mod light;
mod material;

pub use environment::EnvironmentMap;
pub use light::{Light, LightKind};
pub use material::{
    reflectivity_from_shininess, AlphaMode, BumpMap, Channel, Material, NormalMap, PbrMaterial, PbrPhong, PhongMaps,
    ScalarTexture, TextureMode, TextureRef, UvTransform, DEFAULT_REFRACTIVE_INDEX, GLTF_DEFAULT_IOR, MAX_PBR_SHININESS,
};

use crate::camera::CameraSpec;
use crate::math::Bounds3;
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use std::path::PathBuf;

/// Triangles sharing one material and one vertex layout (a glTF primitive, an OBJ group).
#[derive(Clone, Debug, Default)]
pub struct Primitive {
    /// Object-space vertex positions. Loaders leave room for one more (see
    /// [`Primitive::pad_positions`]) so Embree can read them where they lie.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals (same length as `positions`), or empty when the file has none.
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates, or empty.
    pub uvs: Vec<Vec2>,
    /// A second set of per-vertex texture coordinates (glTF `TEXCOORD_1`), or empty.
    pub uvs1: Vec<Vec2>,
    /// Per-vertex linear RGBA colours (glTF `COLOR_0`, OBJ `v x y z r g b`), or empty.
    pub colors: Vec<Vec4>,
    /// Per-vertex tangents (xyz, and w = ±1 the bitangent's handedness: B = w · N × T), or
    /// empty; given by the file (glTF `TANGENT`) or generated (MikkTSpace) for normal maps.
    pub tangents: Vec<Vec4>,
    /// Vertex indices, three per triangle; every index is below `positions.len()`.
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

impl Primitive {
    /// Makes room for one vertex past the last without adding it: Embree reads every vertex
    /// with a 16-byte load, 4 bytes past the last one, so it shares a positions buffer only
    /// when that spare capacity exists (and copies the vertices otherwise).
    pub fn pad_positions(&mut self) {
        self.positions.reserve_exact(1);
    }

    /// The object-space corners of triangle `t`.
    #[inline]
    pub fn corners(&self, t: u32) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t as usize];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Object-space bounds of the primitive's referenced vertices.
    pub fn bounds(&self) -> Bounds3 {
        let mut b = Bounds3::EMPTY;
        for p in &self.positions {
            b.include(*p);
        }
        b
    }
}

/// A mesh: one or more primitives placed together by instances.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Name from the file (may be empty).
    pub name: String,
    /// Its primitives.
    pub primitives: Vec<Primitive>,
}

impl Mesh {
    /// Number of triangles over all primitives.
    pub fn triangle_count(&self) -> usize {
        self.primitives.iter().map(|p| p.triangles.len()).sum()
    }

    /// Object-space bounds.
    pub fn bounds(&self) -> Bounds3 {
        self.primitives
            .iter()
            .fold(Bounds3::EMPTY, |acc, p| acc.union(&p.bounds()))
    }
}

/// One placement of a mesh in the world (a glTF node with a mesh; the whole OBJ).
#[derive(Clone, Debug)]
pub struct Instance {
    /// Node name (may be empty).
    pub name: String,
    /// Index into [`Scene::meshes`].
    pub mesh: u32,
    /// Object-to-world transform.
    pub object_to_world: Mat4,
    /// Per-node `castShadow` annotation; `None` defers to the material.
    pub cast_shadow: Option<bool>,
}

impl Instance {
    /// Creates an instance with no annotations.
    pub fn new(name: impl Into<String>, mesh: u32, object_to_world: Mat4) -> Instance {
        Instance {
            name: name.into(),
            mesh,
            object_to_world,
            cast_shadow: None,
        }
    }

    /// The matrix that takes object-space normals to world space (inverse transpose).
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.object_to_world).inverse().transpose()
    }
}

/// Counts of what a loader read and what it dropped.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadStats {
    /// Faces (OBJ) or triangles (glTF) read from the file.
    pub faces_read: usize,
    /// Faces with more than three vertices, fan-triangulated.
    pub polygons_triangulated: usize,
    /// Faces with fewer than three vertices (points, lines), skipped.
    pub skipped_short_faces: usize,
    /// Triangles with zero area (repeated or collinear vertices), skipped.
    pub skipped_degenerate: usize,
}

impl LoadStats {
    /// Adds `other`'s counts to these (the counts of parts loaded apart).
    pub fn add(&mut self, other: &LoadStats) {
        self.faces_read += other.faces_read;
        self.polygons_triangulated += other.polygons_triangulated;
        self.skipped_short_faces += other.skipped_short_faces;
        self.skipped_degenerate += other.skipped_degenerate;
    }
}

/// A loaded scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file it came from.
    pub source: PathBuf,
    /// Meshes in object space.
    pub meshes: Vec<Mesh>,
    /// Placements of meshes; a mesh may be placed several times (instancing).
    pub instances: Vec<Instance>,
    /// Materials, referenced by [`Primitive::material`]. Never empty after loading.
    pub materials: Vec<Material>,
    /// Textures, referenced by [`Material::diffuse_texture`].
    pub textures: Vec<crate::texture::Texture>,
    /// Lights (glTF KHR_lights_punctual, a settings file, or the command line), in world space.
    pub lights: Vec<Light>,
    /// OpenGL's global ambient light (`GL_LIGHT_MODEL_AMBIENT`, default 0.2 grey).
    pub ambient: Vec3,
    /// Radiance of a uniform sky in every direction, occluded by the scene (zero: no sky).
    pub sky: Vec3,
    /// An environment map lighting the scene from every direction, occluded by it.
    pub environment: Option<EnvironmentMap>,
    /// Cameras from the file, in world space.
    pub cameras: Vec<CameraSpec>,
    /// What the loader read and skipped.
    pub stats: LoadStats,
    /// Problems the loader worked around (a missing texture, say), for the user to see.
    pub warnings: Vec<String>,
}

/// OpenGL's default global ambient light.
pub const DEFAULT_AMBIENT: Vec3 = Vec3::splat(0.2);

impl Default for Scene {
    fn default() -> Self {
        Scene {
            source: PathBuf::new(),
            meshes: Vec::new(),
            instances: Vec::new(),
            materials: Vec::new(),
            textures: Vec::new(),
            lights: Vec::new(),
            ambient: DEFAULT_AMBIENT,
            sky: Vec3::ZERO,
            environment: None,
            cameras: Vec::new(),
            stats: LoadStats::default(),
            warnings: Vec::new(),
        }
    }
}

impl Scene {
    /// The camera a view of the scene starts from: the file's first camera, else one framing
    /// the scene's bounds.
    pub fn default_camera(&self) -> CameraSpec {
        self.cameras
            .first()
            .copied()
            .unwrap_or_else(|| CameraSpec::framing(&self.bounds()))
    }

    /// World-space bounds of all instances.
    pub fn bounds(&self) -> Bounds3 {
        let mesh_bounds: Vec<Bounds3> = self.meshes.iter().map(Mesh::bounds).collect();
        self.instances.iter().fold(Bounds3::EMPTY, |acc, inst| {
            acc.union(&mesh_bounds[inst.mesh as usize].transformed(&inst.object_to_world))
        })
    }

    /// Triangles in the world, counting every instance.
    pub fn instanced_triangle_count(&self) -> usize {
        self.instances
            .iter()
            .map(|i| self.meshes[i.mesh as usize].triangle_count())
            .sum()
    }

    /// Triangles stored once per mesh.
    pub fn unique_triangle_count(&self) -> usize {
        self.meshes.iter().map(Mesh::triangle_count).sum()
    }

    /// How many instances place each mesh.
    pub fn instance_counts(&self) -> Vec<u32> {
        let mut counts = vec![0u32; self.meshes.len()];
        for inst in &self.instances {
            counts[inst.mesh as usize] += 1;
        }
        counts
    }
}
