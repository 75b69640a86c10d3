//! Wavefront OBJ + MTL through tobj. Polygons are fan-triangulated here (not by tobj) so faces
//! with fewer than three vertices and zero-area triangles can be counted as they are skipped.
//!
//! Materials are [`super::mtl`]'s.

use super::mtl;
use super::{check_finite, is_degenerate, LoadBudget, LoadOptions};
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
    let positions: Vec<Vec3> = mesh
        .positions
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect();
    check_finite(path, "vertex position", positions.iter().flat_map(|p| p.to_array()))?;
    let normals: Vec<Vec3> = if mesh.normals.len() == mesh.positions.len() {
        mesh.normals
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect()
    } else {
        Vec::new()
    };
    check_finite(path, "vertex normal", normals.iter().flat_map(|n| n.to_array()))?;
    let uvs: Vec<Vec2> = if mesh.texcoords.len() / 2 == positions.len() {
        // OBJ's v runs up the image; rayme's (glTF's) runs down from the top row.
        mesh.texcoords
            .chunks_exact(2)
            .map(|c| Vec2::new(c[0], 1.0 - c[1]))
            .collect()
    } else {
        Vec::new()
    };
    check_finite(path, "texture coordinate", uvs.iter().flat_map(|t| t.to_array()))?;

    // `v x y z r g b`: colours given as Kd is, multiplying it.
    let colors: Vec<Vec4> = if mesh.vertex_color.len() == mesh.positions.len() {
        mesh.vertex_color
            .chunks_exact(3)
            .map(|c| Vec4::new(c[0], c[1], c[2], 1.0))
            .collect()
    } else {
        Vec::new()
    };
    check_finite(path, "vertex colour", colors.iter().flat_map(|c| c.to_array()))?;
    let n_vertices = positions.len() as u32;
    let mut triangles = Vec::with_capacity(mesh.indices.len() / 3);
    let mut push_fan = |face: &[u32], stats: &mut LoadStats| -> Result<()> {
        stats.faces_read += 1;
        if face.len() < 3 {
            stats.skipped_short_faces += 1;
            return Ok(());
        }
        if let Some(&bad) = face.iter().find(|&&i| i >= n_vertices) {
            return Err(Error::parse(
                path,
                format!("face vertex index {bad} out of range ({n_vertices} vertices)"),
            ));
        }
        if face.len() > 3 {
            stats.polygons_triangulated += 1;
        }
        for k in 1..face.len() - 1 {
            let tri = [face[0], face[k], face[k + 1]];
            if is_degenerate(&positions, tri) {
                stats.skipped_degenerate += 1;
            } else {
                triangles.push(tri);
            }
        }
        Ok(())
    };
    if mesh.face_arities.is_empty() {
        for face in mesh.indices.chunks_exact(3) {
            push_fan(face, stats)?;
        }
    } else {
        let mut start = 0usize;
        for &arity in &mesh.face_arities {
            let end = start + arity as usize;
            let face = mesh
                .indices
                .get(start..end)
                .ok_or_else(|| Error::parse(path, "face list shorter than its face sizes"))?;
            push_fan(face, stats)?;
            start = end;
        }
    }
    if triangles.is_empty() {
        return Ok(None);
    }
    Ok(Some(Primitive {
        positions,
        normals,
        uvs,
        colors,
        triangles,
        material,
        ..Primitive::default()
    }))
}
