//! Loaders: files in, [`Scene`] out. The format is chosen by extension.

pub mod environment;
mod gltf;
mod mtl;
mod mtl_map;
pub mod normals;
mod obj;
mod primitive;
pub mod settings;
pub mod tangents;
pub mod texture;

pub use self::gltf::load_gltf;
pub use self::obj::load_obj;

use crate::error::{Error, Result};
use crate::files::{self, format_bytes, AssetRoots, FileRole};
use crate::scene::{Primitive, Scene};
use glam::{DVec3, Vec3};
use std::path::Path;

/// Loads a scene file (`.obj`, `.gltf`, `.glb`) with default options.
pub fn load_scene(path: &Path) -> Result<Scene> {
    load_scene_with(path, &LoadOptions::default())
}

/// A scene with its scene-settings file applied.
#[derive(Clone, Debug)]
pub struct LitScene {
    /// The scene, with the file's lights, ambient light and camera.
    pub scene: Scene,
    /// The settings file that was applied, if any.
    pub settings_file: Option<std::path::PathBuf>,
}

/// Loads `path` as `rayme render` does: with its scene-settings file (`settings`, else
/// `SCENE.rayme.json` beside the scene when there is one). The file is read first: its
/// `asset_root` narrows `options`' roots; then the scene loads and the file's lights, ambient
/// light and camera are applied ([`settings::Settings::apply`]).
pub fn load_scene_lit(path: &Path, settings: Option<&Path>, mut options: LoadOptions) -> Result<LitScene> {
    let settings_file = settings
        .map(Path::to_path_buf)
        .or_else(|| settings::Settings::sibling_of(path));
    let parsed = settings_file.as_deref().map(settings::Settings::load).transpose()?;
    if let Some(root) = parsed.as_ref().and_then(|s| s.asset_root.as_deref()) {
        options.asset_roots.add(root)?;
    }
    let mut scene = load_scene_with(path, &options)?;
    if let Some(s) = &parsed {
        s.apply(&mut scene);
    }
    Ok(LitScene { scene, settings_file })
}

/// Fails with a message naming `what` when any value is NaN or infinite.
fn check_finite(path: &Path, what: &str, values: impl IntoIterator<Item = f32>) -> Result<()> {
    if values.into_iter().any(|v| !v.is_finite()) {
        return Err(Error::parse(path, format!("a {what} is NaN or infinite")));
    }
    Ok(())
}

/// True when the triangle has zero area: a repeated index, or corners that are collinear in
/// exact (double-precision) arithmetic.
fn is_degenerate(positions: &[Vec3], [a, b, c]: [u32; 3]) -> bool {
    if a == b || b == c || a == c {
        return true;
    }
    let p = |i: u32| positions[i as usize].as_dvec3();
    let (pa, pb, pc): (DVec3, DVec3, DVec3) = (p(a), p(b), p(c));
    (pb - pa).cross(pc - pa).length_squared() == 0.0
}

/// Options for loading a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadOptions {
    /// Crease angle in degrees for generated normals (OBJ meshes without normals get smooth
    /// ones; edges sharper than this stay hard).
    pub crease_angle_deg: f32,
    /// Give glTF meshes without normals smooth ones too, with the crease angle, instead of the
    /// flat shading the glTF specification prescribes for them.
    pub gltf_smooth_normals: bool,
    /// Folders the files a scene refers to (buffers, images, material libraries) must lie in;
    /// unrestricted by default.
    pub asset_roots: AssetRoots,
    /// Most bytes the loaded data may take: glTF buffers are refused before they are read, and
    /// textures before they are decoded, once they would pass it. `None`: no limit.
    pub max_memory: Option<u64>,
    /// The glTF scene to load (its index); `None`: the file's default scene, else its first.
    pub gltf_scene: Option<usize>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            crease_angle_deg: normals::DEFAULT_CREASE_ANGLE_DEG,
            gltf_smooth_normals: false,
            asset_roots: AssetRoots::unrestricted(),
            max_memory: None,
            gltf_scene: None,
        }
    }
}

/// The bytes a load has claimed against [`LoadOptions::max_memory`].
struct LoadBudget {
    scene: std::path::PathBuf,
    limit: Option<u64>,
    claimed: u64,
}

impl LoadBudget {
    fn new(scene: &Path, limit: Option<u64>) -> LoadBudget {
        LoadBudget {
            scene: scene.to_path_buf(),
            limit,
            claimed: 0,
        }
    }

    /// Claims `bytes` for `what`, failing (with an error naming the scene) before they are
    /// allocated when the total would pass the limit.
    fn claim(&mut self, what: &str, bytes: u64) -> Result<()> {
        self.claimed = self.claimed.saturating_add(bytes);
        match self.limit {
            Some(limit) if self.claimed > limit => Err(Error::parse(
                &self.scene,
                format!(
                    "loading needs more than {} ({what}: {}), past the memory limit of {}",
                    format_bytes(self.claimed),
                    format_bytes(bytes),
                    format_bytes(limit)
                ),
            )),
            _ => Ok(()),
        }
    }
}

/// How an optional side file (a texture, a material library) failed: missing or unreadable
/// files are warnings and rendering goes on without them; files refused at the boundary (not
/// regular, too large, outside the asset root) are errors.
fn optional_file(result: Result<Vec<u8>>) -> Result<std::result::Result<Vec<u8>, Error>> {
    match result {
        Ok(bytes) => Ok(Ok(bytes)),
        Err(e @ Error::Io { .. }) => Ok(Err(e)),
        Err(e) => Err(e),
    }
}

/// Reads an optional side file referenced by a scene, with the asset-root check first.
fn read_referenced(path: &Path, role: FileRole, options: &LoadOptions) -> Result<std::result::Result<Vec<u8>, Error>> {
    options.asset_roots.check(path)?;
    optional_file(files::read(path, role))
}

/// Loads a scene file with `options`: the format's loader, then normal generation.
pub fn load_scene_with(path: &Path, options: &LoadOptions) -> Result<Scene> {
    let mut smooth = true;
    let mut scene = match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("obj") => obj::load_obj_with(path, options)?,
        Some("gltf") | Some("glb") => {
            smooth = options.gltf_smooth_normals;
            self::gltf::load_gltf_with(path, options)?
        }
        None | Some("") => return Err(Error::parse(path, "no file extension; expected .obj, .gltf or .glb")),
        Some(other) => {
            return Err(Error::parse(
                path,
                format!("unknown scene format .{other}; expected .obj, .gltf or .glb"),
            ))
        }
    };
    if scene.instanced_triangle_count() == 0 {
        scene.warnings.push(format!(
            "{}: has no triangles; the image shows only the background",
            path.display()
        ));
    }
    // One parallel pass over every primitive of every mesh (not mesh by mesh), so a scene of
    // many small meshes keeps all cores busy too. A glTF mesh without normals is flat, as the
    // specification prescribes (and Blender and three.js show it): shading takes each face's
    // own normal, with no vertex normals at all, unless a normal map needs vertex normals for
    // its tangent frames (flat ones then: a crease angle of 0).
    use rayon::prelude::*;
    let materials = &scene.materials;
    let has_normal_map = |p: &Primitive| {
        materials
            .get(p.material as usize)
            .is_some_and(|m| m.normal_map.is_some())
    };
    scene
        .meshes
        .par_iter_mut()
        .flat_map(|m| m.primitives.par_iter_mut())
        .filter(|p| p.normals.is_empty())
        .for_each(|p| match (smooth, has_normal_map(p)) {
            (true, _) => normals::smooth_normals(p, options.crease_angle_deg),
            (false, true) => normals::smooth_normals(p, 0.0),
            (false, false) => {}
        });
    // Normal maps need tangent frames: MikkTSpace where the file gives none.
    scene
        .meshes
        .par_iter_mut()
        .flat_map(|m| m.primitives.par_iter_mut())
        .filter(|p| p.tangents.is_empty())
        .for_each(|p| {
            let normal_map = materials.get(p.material as usize).and_then(|m| m.normal_map);
            if let Some(map) = normal_map {
                tangents::generate(p, map.texture.tex_coord);
            }
        });
    Ok(scene)
}

thread_local! {
    static CATCHING_PARSER_PANIC: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs a third-party parser, turning a panic inside it (a bug it has on some hostile input)
/// into `None`. While it runs, [`is_catching_parser_panic`] is true on this thread, so a
/// program's panic hook can stay quiet about a panic that becomes an ordinary error.
pub fn catching_parser_panics<T>(parse: impl FnOnce() -> T) -> Option<T> {
    CATCHING_PARSER_PANIC.with(|c| c.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(parse)).ok();
    CATCHING_PARSER_PANIC.with(|c| c.set(false));
    result
}

/// True while [`catching_parser_panics`] runs on this thread.
pub fn is_catching_parser_panic() -> bool {
    CATCHING_PARSER_PANIC.with(|c| c.get())
}
