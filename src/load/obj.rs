//! Wavefront OBJ + MTL through tobj. Polygons are fan-triangulated here (not by tobj) so faces
//! with fewer than three vertices and zero-area triangles can be counted as they are skipped.
//!
//! Materials are [`super::mtl`]'s.

use super::mtl;
use super::primitive::{PrimitiveBuilder, VertexStreams};
use super::{LoadBudget, LoadOptions};
use crate::error::{Error, Result};
use crate::files::{self, FileRole};
use crate::scene::{Instance, LoadStats, Material, Mesh, Primitive, Scene};
use glam::{Mat4, Vec2, Vec3, Vec4};
use std::cell::RefCell;
use std::path::Path;

/// Loads an OBJ file (and the MTL files it references) into a one-instance scene, with default
/// options.
pub fn load_obj(path: &Path) -> Result<Scene> {
    load_obj_with(path, &LoadOptions::default())
}

/// Loads an OBJ file with `options`. A material library that is missing or unreadable is a
/// warning (its materials render as the default one, as in Blender and tinyobjloader); one
/// refused at the file boundary, or malformed, is an error.
pub fn load_obj_with(path: &Path, options: &LoadOptions) -> Result<Scene> {
    // Names in real files are not always UTF-8 (Latin-1 exports): decode lossily, so a name
    // never stops a model from loading.
    let mut budget = LoadBudget::new(path, options.max_memory);
    budget.claim("the scene file", files::check_regular(path, FileRole::Scene)?)?;
    let bytes = files::read(path, FileRole::Scene)?;
    let text = String::from_utf8_lossy(&bytes);
    let mut reader = text.as_bytes();
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let tobj_options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: false,
        ignore_lines: false,
    };
    // tobj does not say which MTL file failed; remember it ourselves.
    let mtl_failure: RefCell<Option<Error>> = RefCell::new(None);
    let warnings: RefCell<Vec<String>> = RefCell::new(Vec::new());
    let library_dirs: RefCell<Vec<std::path::PathBuf>> = RefCell::new(Vec::new());
    let load_mtl = |mtl_name: &Path| {
        let mtl_path = dir.join(mtl_name);
        let bytes = match super::read_referenced(&mtl_path, FileRole::MaterialLibrary, options) {
            Ok(Ok(bytes)) => bytes,
            Ok(Err(missing)) => {
                warnings
                    .borrow_mut()
                    .push(format!("{missing}; its materials render as the default material"));
                return Ok((Vec::new(), Default::default()));
            }
            Err(refused) => {
                *mtl_failure.borrow_mut() = Some(refused);
                return Err(tobj::LoadError::OpenFileFailed);
            }
        };
        let text = String::from_utf8_lossy(&bytes);
        let normalised = match mtl::normalise_mtl(&text) {
            Ok(t) => t,
            Err(m) => {
                *mtl_failure.borrow_mut() = Some(Error::parse(&mtl_path, format!("malformed MTL: {m}")));
                return Err(tobj::LoadError::MaterialParseError);
            }
        };
        let parsed = tobj::load_mtl_buf(&mut normalised.as_bytes()).inspect_err(|e| {
            *mtl_failure.borrow_mut() = Some(Error::parse(&mtl_path, format!("malformed MTL: {e}")));
        });
        if let Ok((materials, _)) = &parsed {
            // Texture names are relative to their MTL file; tobj appends libraries in order.
            let mtl_dir = mtl_path.parent().map(Path::to_path_buf).unwrap_or_default();
            library_dirs
                .borrow_mut()
                .extend(std::iter::repeat_n(mtl_dir, materials.len()));
        }
        parsed
    };
    // Defence in depth: a parser panic on a hostile file becomes an error, not a crash.
    let loaded = super::catching_parser_panics(|| tobj::load_obj_buf(&mut reader, &tobj_options, load_mtl))
        .ok_or_else(|| Error::parse(path, "malformed OBJ or MTL (the parser gave up)"))?;
    let (models, materials) = loaded.map_err(|e| Error::parse(path, format!("malformed OBJ: {e}")))?;
    if let Some(err) = mtl_failure.into_inner() {
        return Err(err);
    }
    let materials = materials.map_err(|e| Error::parse(path, format!("material library: {e}")))?;

    let mut warnings = warnings.into_inner();
    let mut library_dirs = library_dirs.into_inner();
    library_dirs.resize(materials.len(), dir.clone());
    let (mut scene_materials, textures) =
        mtl::convert_materials(&materials, &library_dirs, options, &mut budget, &mut warnings)?;
    let default_material = scene_materials.len() as u32;
    scene_materials.push(Material::default());

    let mut stats = LoadStats::default();
    let mut primitives = Vec::with_capacity(models.len());
    for model in &models {
        let material = match model.mesh.material_id {
            Some(id) if id < materials.len() => id as u32,
            _ => default_material,
        };
        if let Some(p) = convert_mesh(path, &model.mesh, material, &mut stats)? {
            primitives.push(p);
        }
    }
    let mesh = Mesh {
        name: path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        primitives,
    };
    Ok(Scene {
        source: path.to_path_buf(),
        instances: vec![Instance::new(mesh.name.clone(), 0, Mat4::IDENTITY)],
        meshes: vec![mesh],
        materials: scene_materials,
        textures,
        warnings,
        stats,
        ..Scene::default()
    })
}

fn convert_mesh(path: &Path, mesh: &tobj::Mesh, material: u32, stats: &mut LoadStats) -> Result<Option<Primitive>> {
    let vec3s = |v: &[f32]| v.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let streams = VertexStreams {
        positions: vec3s(&mesh.positions),
        normals: vec3s(&mesh.normals),
        // OBJ's v runs up the image; rayme's (glTF's) runs down from the top row.
        uvs: mesh
            .texcoords
            .chunks_exact(2)
            .map(|c| Vec2::new(c[0], 1.0 - c[1]))
            .collect(),
        // `v x y z r g b`: colours given as Kd is, multiplying it.
        colors: mesh
            .vertex_color
            .chunks_exact(3)
            .map(|c| Vec4::new(c[0], c[1], c[2], 1.0))
            .collect(),
        ..VertexStreams::default()
    };
    let mut builder = PrimitiveBuilder::new(path, streams)?;
    if mesh.face_arities.is_empty() {
        for face in mesh.indices.chunks_exact(3) {
            builder.polygon(face, stats)?;
        }
    } else {
        let mut start = 0usize;
        for &arity in &mesh.face_arities {
            let end = start + arity as usize;
            let face = mesh
                .indices
                .get(start..end)
                .ok_or_else(|| Error::parse(path, "face list shorter than its face sizes"))?;
            builder.polygon(face, stats)?;
            start = end;
        }
    }
    Ok(builder.finish(material))
}
