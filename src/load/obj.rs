//! Wavefront OBJ + MTL through tobj. Polygons are fan-triangulated here (not by tobj) so faces
//! with fewer than three vertices and zero-area triangles can be counted as they are skipped.
//!
//! MTL keys read: `Ka Kd Ks Ke Ns d Tr Ni illum map_Kd`. rayme's own annotations are extra MTL
//! keys, ignored by other programs: `rayme_reflective r g b` (mirror colour/strength),
//! `rayme_cast_shadow 0|1`, `rayme_texture_mode modulate|replace|blend|decal` and
//! `rayme_blend_color r g b`.

use super::mtl_map;
use super::{check_finite, is_degenerate, LoadBudget, LoadOptions};
use crate::error::{Error, Result};
use crate::files::{self, FileRole};
use crate::scene::{Instance, LoadStats, Material, Mesh, Primitive, Scene, TextureMode, UvTransform};
use glam::{Mat4, Vec2, Vec3, Vec4};
use std::cell::RefCell;
use std::path::{Path, PathBuf};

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
        let normalised = match normalise_mtl(&text) {
            Ok(t) => t,
            Err(m) => {
                *mtl_failure.borrow_mut() = Some(Error::parse(&mtl_path, format!("malformed MTL: {m}")));
                return Err(tobj::LoadError::MaterialParseError);
            }
        };
        tobj::load_mtl_buf(&mut normalised.as_bytes()).inspect_err(|e| {
            *mtl_failure.borrow_mut() = Some(Error::parse(&mtl_path, format!("malformed MTL: {e}")));
        })
    };
    // Defence in depth: a parser panic on a hostile file becomes an error, not a crash.
    let loaded = super::catching_parser_panics(|| tobj::load_obj_buf(&mut reader, &tobj_options, load_mtl))
        .ok_or_else(|| Error::parse(path, "malformed OBJ or MTL (the parser gave up)"))?;
    let (models, materials) = loaded.map_err(|e| Error::parse(path, format!("malformed OBJ: {e}")))?;
    if let Some(err) = mtl_failure.into_inner() {
        return Err(err);
    }
    let materials = materials.map_err(|e| Error::parse(path, format!("material library: {e}")))?;

    let mut textures = TextureCache::new(budget, options);
    textures.warnings = warnings.into_inner();
    let mut scene_materials: Vec<Material> = materials
        .iter()
        .map(|m| convert_material(m, &dir, &mut textures))
        .collect::<Result<_>>()?;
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
        textures: textures.textures,
        warnings: textures.warnings,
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
        mesh.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect()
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

/// Colour statements (`Ka Kd Ks Ke Tf`) may give one value for grey (the MTL spec: g and b
/// default to r); tobj needs three. Rewrites one-value colours and rejects two-value ones.
fn normalise_mtl(text: &str) -> std::result::Result<String, String> {
    let mut out = String::with_capacity(text.len() + 64);
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let key = words.next();
        if let Some(k @ ("Ka" | "Kd" | "Ks" | "Ke" | "Tf")) = key {
            let values: Vec<&str> = words.collect();
            match values.len() {
                1 => {
                    out.push_str(&format!("{k} {v} {v} {v}\n", v = values[0]));
                    continue;
                }
                0 | 2 => return Err(format!("line {}: {k} needs 1 or 3 numbers", n + 1)),
                _ => {}
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

fn color(c: Option<[f32; 3]>, default: Vec3) -> Vec3 {
    c.map(Vec3::from_array).unwrap_or(default)
}

fn parse_floats(text: &str) -> Option<Vec<f32>> {
    text.split_whitespace()
        .map(|t| t.parse::<f32>().ok().filter(|v| v.is_finite()))
        .collect()
}

fn parse_color(m: &tobj::Material, key: &str) -> Result<Option<Vec3>> {
    let Some(text) = m.unknown_param.get(key) else {
        return Ok(None);
    };
    match parse_floats(text).as_deref() {
        Some([r, g, b]) => Ok(Some(Vec3::new(*r, *g, *b))),
        Some([v]) => Ok(Some(Vec3::splat(*v))),
        _ => Err(Error::Invalid(format!(
            "material {}: {key} expects 1 or 3 numbers, got {text:?}",
            m.name
        ))),
    }
}

/// Texture files loaded once each; a file that cannot be read becomes a warning and the
/// material renders with its plain diffuse colour.
struct TextureCache<'a> {
    options: &'a LoadOptions,
    budget: LoadBudget,
    by_path: std::collections::HashMap<PathBuf, Option<u32>>,
    textures: Vec<crate::texture::Texture>,
    warnings: Vec<String>,
}

impl<'a> TextureCache<'a> {
    fn new(budget: LoadBudget, options: &'a LoadOptions) -> TextureCache<'a> {
        TextureCache {
            options,
            budget,
            by_path: Default::default(),
            textures: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// The texture at `path`, loaded on first use; `None` (with a warning) when it cannot be
    /// read or decoded; an error when the file boundary refuses it.
    fn get(&mut self, path: PathBuf, clamp: bool) -> Result<Option<u32>> {
        if let Some(found) = self.by_path.get(&path) {
            return Ok(*found);
        }
        let index = match super::texture::load_texture_file(&path, self.options, &mut self.budget)? {
            Ok(mut t) => {
                if clamp {
                    t.wrap_s = crate::texture::WrapMode::ClampToEdge;
                    t.wrap_t = crate::texture::WrapMode::ClampToEdge;
                }
                self.textures.push(t);
                Some(self.textures.len() as u32 - 1)
            }
            Err(e) => {
                self.warnings.push(format!("{e}; rendering without this texture"));
                None
            }
        };
        self.by_path.insert(path, index);
        Ok(index)
    }
}

fn convert_material(m: &tobj::Material, dir: &Path, textures: &mut TextureCache<'_>) -> Result<Material> {
    let defaults = Material::default();
    let mut opacity = m.dissolve.unwrap_or(1.0);
    if m.dissolve.is_none() {
        if let Some(tr) = m.unknown_param.get("Tr").and_then(|t| t.trim().parse::<f32>().ok()) {
            opacity = 1.0 - tr;
        }
    }
    let texture_mode = match m
        .unknown_param
        .get("rayme_texture_mode")
        .map(|s| s.trim().to_ascii_lowercase())
    {
        None => TextureMode::Modulate,
        Some(s) => match s.as_str() {
            "modulate" => TextureMode::Modulate,
            "replace" => TextureMode::Replace,
            "blend" => TextureMode::Blend,
            "decal" => TextureMode::Decal,
            other => {
                return Err(Error::Invalid(format!(
                    "material {}: unknown rayme_texture_mode {other:?}",
                    m.name
                )))
            }
        },
    };
    let cast_shadow = match m.unknown_param.get("rayme_cast_shadow").map(|s| s.trim()) {
        None => true,
        Some("1") | Some("true") => true,
        Some("0") | Some("false") => false,
        Some(other) => {
            return Err(Error::Invalid(format!(
                "material {}: rayme_cast_shadow {other:?} is not 0 or 1",
                m.name
            )))
        }
    };
    let scalar = |v: Option<f32>, name: &str| -> Result<Option<f32>> {
        match v {
            Some(x) if !x.is_finite() => Err(Error::Invalid(format!("material {}: {name} is not finite", m.name))),
            other => Ok(other),
        }
    };
    let diffuse_map = m.diffuse_texture.as_deref().and_then(mtl_map::parse);
    let diffuse_texture = match &diffuse_map {
        None => None,
        Some(map) => textures.get(mtl_map::locate(dir, &map.file), map.clamp)?,
    };
    // `-s` and `-o` act in OBJ's texture space (v up from the image's bottom); the loader's
    // coordinates have v down from the top: v' = s·v + (1 − s − o).
    let uv_transform = diffuse_map.as_ref().map_or(UvTransform::IDENTITY, |map| {
        UvTransform::from_offset_rotation_scale(
            Vec2::new(map.offset.x, 1.0 - map.scale.y - map.offset.y),
            0.0,
            map.scale,
        )
    });
    Ok(Material {
        name: m.name.clone(),
        ambient: color(m.ambient, defaults.ambient),
        diffuse: color(m.diffuse, defaults.diffuse),
        specular: color(m.specular, defaults.specular),
        emission: color(m.emissive, Vec3::ZERO),
        // MTL Ns runs 0..1000, OpenGL's GL_SHININESS 0..128.
        shininess: (scalar(m.shininess, "Ns")?.unwrap_or(0.0) * 0.128).clamp(0.0, 128.0),
        opacity: opacity.clamp(0.0, 1.0),
        refractive_index: scalar(m.optical_density, "Ni")?.filter(|&n| n > 0.0),
        reflective_color: parse_color(m, "rayme_reflective")?,
        cast_shadow,
        illum: m.illumination_model.map(u32::from),
        diffuse_texture,
        uv_transform,
        texture_mode,
        blend_color: parse_color(m, "rayme_blend_color")?.unwrap_or(Vec3::ZERO),
        alpha_mode: crate::scene::AlphaMode::Opaque,
        double_sided: true,
        pbr: None,
    })
}
