//! MTL materials: the classic (Phong) keys and maps, and the PBR extension's keys, mapped to
//! rayme's [`Material`].
//!
//! Keys read: `Ka Kd Ks Ke Ns d Tr Ni illum`; maps `map_Kd map_Ks map_Ns map_Ke map_d`,
//! `bump`/`map_Bump` (a height map) and `norm` (a tangent-space normal map), each with its
//! options (`-s -o -clamp -bm -imfchan`, see [`mtl_map`]). A material with any of the PBR keys
//! (`Pr Pm Pc Pcr map_Pr map_Pm`) is a metallic-roughness material, shaded like glTF's: base
//! colour `Kd` × `map_Kd`, metallic `Pm` × `map_Pm`, roughness `Pr` × `map_Pr` (when `Pr` is
//! missing, Blender's rule from `Ns`: 1 − √(Ns/1000)), clearcoat `Pc`/`Pcr`, emission `Ke` ×
//! `map_Ke`, index `Ni` or glTF's 1.5. Sheen (`Ps`) and anisotropy are not read.
//!
//! Two readings follow what exporters write rather than the letter of the MTL specification:
//! - `map_Bump` whose image is a tangent-space normal map (mean colour near (0.5, 0.5, 1), as
//!   Blender's OBJ exporter writes its normal maps) is read as one, with `-bm` as its strength
//!   (Blender's importer does the same); a grey image is a height map.
//! - `map_d` reads the image's alpha when it has one (a PNG cutout), else its luminance; an
//!   `-imfchan` option wins. It cuts the surface out where below ½ (as glTF MASK does), for
//!   camera, secondary and shadow rays.
//!
//! rayme's own annotations are extra MTL keys, ignored by other programs: `rayme_reflective r g b`
//! (mirror colour/strength), `rayme_cast_shadow 0|1`, `rayme_texture_mode
//! modulate|replace|blend|decal` and `rayme_blend_color r g b`.
//!
//! Every texture is read and checked (file boundary, memory budget) in order, then all are
//! decoded in parallel, each (file, colour space) once.

use super::mtl_map::{self, MapStatement};
use super::texture::{decode, probe, texture_bytes, ColorSpace};
use super::{LoadBudget, LoadOptions};
use crate::error::{Error, Result};
use crate::files::FileRole;
use crate::scene::{
    AlphaMode, BumpMap, Channel, Material, NormalMap, PbrMaterial, PhongMaps, ScalarTexture, TextureMode, TextureRef,
    UvTransform, GLTF_DEFAULT_IOR,
};
use crate::texture::{Texture, WrapMode};
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::path::PathBuf;

/// Colour statements (`Ka Kd Ks Ke Tf`) may give one value for grey (the MTL spec: g and b
/// default to r); tobj needs three. Rewrites one-value colours and rejects two-value ones.
pub(super) fn normalise_mtl(text: &str) -> std::result::Result<String, String> {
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

/// The material slots that take a map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Diffuse,
    Specular,
    Shininess,
    Emission,
    Alpha,
    Bump,
    Normal,
    Roughness,
    Metallic,
}

impl Slot {
    /// Colour maps are sRGB; scalar and normal maps are data.
    fn color_space(self) -> ColorSpace {
        match self {
            Slot::Diffuse | Slot::Specular | Slot::Emission => ColorSpace::Srgb,
            _ => ColorSpace::Linear,
        }
    }
}

/// A texture as decoded once: a file in a colour space, clamped or repeating.
type TextureKey = (PathBuf, ColorSpace, bool);

/// The map statements of one material, by slot.
fn map_statements(m: &tobj::Material) -> Vec<(Slot, MapStatement)> {
    let unknown = |key: &str| m.unknown_param.get(key).map(String::as_str);
    let written = [
        (Slot::Diffuse, m.diffuse_texture.as_deref()),
        (Slot::Specular, m.specular_texture.as_deref()),
        (Slot::Shininess, m.shininess_texture.as_deref()),
        (Slot::Emission, unknown("map_Ke")),
        (Slot::Alpha, m.dissolve_texture.as_deref()),
        (Slot::Bump, m.normal_texture.as_deref()),
        (Slot::Normal, unknown("norm")),
        (Slot::Roughness, unknown("map_Pr")),
        (Slot::Metallic, unknown("map_Pm")),
    ];
    written
        .into_iter()
        .filter_map(|(slot, value)| Some((slot, mtl_map::parse(value?)?)))
        .collect()
}

/// The textures of a material library, decoded, and where each key landed.
struct MtlTextures {
    textures: Vec<Texture>,
    index: HashMap<TextureKey, u32>,
}

/// Reads, checks and decodes every texture `plans` name. A file that is missing or cannot be
/// decoded is a warning (the material renders without it); one the file boundary refuses, or
/// that passes the memory limit, is an error.
fn load_textures(
    plans: &[Vec<(Slot, MapStatement, PathBuf)>],
    options: &LoadOptions,
    budget: &mut LoadBudget,
    warnings: &mut Vec<String>,
) -> Result<MtlTextures> {
    let mut keys: Vec<TextureKey> = Vec::new();
    for (slot, map, path) in plans.iter().flatten() {
        let key = (path.clone(), slot.color_space(), map.clamp);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    let mut bytes: HashMap<PathBuf, std::result::Result<Vec<u8>, String>> = HashMap::new();
    for (path, _, _) in &keys {
        if bytes.contains_key(path) {
            continue;
        }
        // Each message names the file.
        let read = match super::read_referenced(path, FileRole::Image, options)? {
            Ok(b) => probe(&b)
                .map(|dims| (b, dims))
                .map_err(|e| format!("{}: {e}", path.display())),
            Err(e) => Err(e.to_string()),
        };
        let checked = match read {
            Ok((b, (w, h))) => {
                budget.claim(&format!("texture {}, {w}x{h}", path.display()), texture_bytes(w, h))?;
                Ok(b)
            }
            Err(e) => Err(e),
        };
        bytes.insert(path.clone(), checked);
    }
    use rayon::prelude::*;
    let decoded: Vec<std::result::Result<Texture, String>> = keys
        .par_iter()
        .map(|(path, space, _)| match &bytes[path] {
            Ok(b) => decode(&path.display().to_string(), b, *space),
            Err(e) => Err(e.clone()),
        })
        .collect();
    let mut out = MtlTextures {
        textures: Vec::new(),
        index: HashMap::new(),
    };
    for (key, result) in keys.into_iter().zip(decoded) {
        match result {
            Ok(mut t) => {
                if key.2 {
                    t.wrap_s = WrapMode::ClampToEdge;
                    t.wrap_t = WrapMode::ClampToEdge;
                }
                out.index.insert(key, out.textures.len() as u32);
                out.textures.push(t);
            }
            Err(e) => {
                let warning = if bytes[&key.0].is_err() {
                    format!("{e}; rendering without this texture")
                } else {
                    format!("{}: {e}; rendering without this texture", key.0.display())
                };
                if !warnings.contains(&warning) {
                    warnings.push(warning);
                }
            }
        }
    }
    Ok(out)
}

/// Converts material libraries: the materials, in order, and the textures they use, each
/// material's texture names relative to its own library's folder in `dirs`.
pub(super) fn convert_materials(
    materials: &[tobj::Material],
    dirs: &[PathBuf],
    options: &LoadOptions,
    budget: &mut LoadBudget,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Material>, Vec<Texture>)> {
    let plans: Vec<Vec<(Slot, MapStatement, PathBuf)>> = materials
        .iter()
        .zip(dirs)
        .map(|(m, dir)| {
            map_statements(m)
                .into_iter()
                .map(|(slot, map)| {
                    let path = mtl_map::locate(dir, &map.file);
                    (slot, map, path)
                })
                .collect()
        })
        .collect();
    let textures = load_textures(&plans, options, budget, warnings)?;
    let converted = materials
        .iter()
        .zip(&plans)
        .map(|(m, plan)| convert_material(m, plan, &textures))
        .collect::<Result<_>>()?;
    Ok((converted, textures.textures))
}

/// `-s` and `-o` act in OBJ's texture space (v up from the image's bottom); the loader's
/// coordinates have v down from the top: v' = s·v + (1 − s − o).
fn map_transform(map: &MapStatement) -> UvTransform {
    UvTransform::from_offset_rotation_scale(
        Vec2::new(map.offset.x, 1.0 - map.scale.y - map.offset.y),
        0.0,
        map.scale,
    )
}

/// The channel `-imfchan` names, else `default`.
fn channel(map: &MapStatement, default: Channel) -> Channel {
    match map.channel {
        Some('r') => Channel::Red,
        Some('g') => Channel::Green,
        Some('b') => Channel::Blue,
        Some('m') => Channel::Alpha,
        Some('l') => Channel::Luminance,
        _ => default,
    }
}

/// True when a linear texture looks like a tangent-space normal map: mean near (0.5, 0.5, 1).
fn looks_like_normal_map(t: &Texture) -> bool {
    let mean = t.average();
    (mean.x - 0.5).abs() < 0.1 && (mean.y - 0.5).abs() < 0.1 && mean.z > 0.75
}

/// One material's maps, resolved to decoded textures.
struct Maps<'a> {
    plan: &'a [(Slot, MapStatement, PathBuf)],
    textures: &'a MtlTextures,
}

impl Maps<'_> {
    /// The slot's statement and texture reference, when the slot has a map that loaded.
    fn get(&self, slot: Slot) -> Option<(&MapStatement, TextureRef)> {
        let (_, map, path) = self.plan.iter().find(|(s, _, _)| *s == slot)?;
        let texture = *self
            .textures
            .index
            .get(&(path.clone(), slot.color_space(), map.clamp))?;
        Some((
            map,
            TextureRef {
                texture,
                tex_coord: 0,
                transform: map_transform(map),
            },
        ))
    }

    fn texture(&self, slot: Slot) -> Option<TextureRef> {
        self.get(slot).map(|(_, r)| r)
    }

    fn scalar(&self, slot: Slot, default: Channel) -> Option<ScalarTexture> {
        self.get(slot).map(|(map, texture)| ScalarTexture {
            texture,
            channel: channel(map, default),
        })
    }

    fn decoded(&self, r: &TextureRef) -> &Texture {
        &self.textures.textures[r.texture as usize]
    }

    /// `map_d` as an alpha map: alpha if the image has any, else luminance.
    fn alpha(&self) -> Option<ScalarTexture> {
        let (map, texture) = self.get(Slot::Alpha)?;
        let has_alpha = self.decoded(&texture).average().w < 0.999;
        let default = if has_alpha { Channel::Alpha } else { Channel::Luminance };
        Some(ScalarTexture {
            texture,
            channel: channel(map, default),
        })
    }

    /// `norm`, or a `map_Bump` that is a normal map; else `map_Bump` as a height map.
    fn normal_and_bump(&self) -> (Option<NormalMap>, Option<BumpMap>) {
        if let Some((map, texture)) = self.get(Slot::Normal) {
            let scale = map.bump_multiplier;
            return (Some(NormalMap { texture, scale }), None);
        }
        let Some((map, texture)) = self.get(Slot::Bump) else {
            return (None, None);
        };
        if map.channel.is_none() && looks_like_normal_map(self.decoded(&texture)) {
            let scale = map.bump_multiplier;
            return (Some(NormalMap { texture, scale }), None);
        }
        let height = ScalarTexture {
            texture,
            channel: channel(map, Channel::Luminance),
        };
        (
            None,
            Some(BumpMap {
                height,
                multiplier: map.bump_multiplier,
            }),
        )
    }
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

/// A one-number key of the PBR extension (`Pr`, `Pm`, ...), if present.
fn parse_scalar(m: &tobj::Material, key: &str) -> Result<Option<f32>> {
    let Some(text) = m.unknown_param.get(key) else {
        return Ok(None);
    };
    match parse_floats(text).as_deref() {
        Some([v]) => Ok(Some(*v)),
        _ => Err(Error::Invalid(format!(
            "material {}: {key} expects one number, got {text:?}",
            m.name
        ))),
    }
}

/// The keys that make an MTL material a metallic-roughness one.
const PBR_KEYS: [&str; 6] = ["Pr", "Pm", "Pc", "Pcr", "map_Pr", "map_Pm"];

/// The `rayme_texture_mode` annotation (OpenGL's modulate by default).
fn texture_mode(m: &tobj::Material) -> Result<TextureMode> {
    let Some(mode) = m.unknown_param.get("rayme_texture_mode") else {
        return Ok(TextureMode::Modulate);
    };
    Ok(match mode.trim().to_ascii_lowercase().as_str() {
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
    })
}

/// The `rayme_cast_shadow` annotation (true by default).
fn cast_shadow(m: &tobj::Material) -> Result<bool> {
    match m.unknown_param.get("rayme_cast_shadow").map(|s| s.trim()) {
        None | Some("1") | Some("true") => Ok(true),
        Some("0") | Some("false") => Ok(false),
        Some(other) => Err(Error::Invalid(format!(
            "material {}: rayme_cast_shadow {other:?} is not 0 or 1",
            m.name
        ))),
    }
}

/// Makes `material` a metallic-roughness one from the PBR keys of `m` (see the module's
/// documentation); its Phong fields become the untextured equivalent, as glTF's do.
fn apply_pbr_keys(material: &mut Material, m: &tobj::Material, maps: &Maps, ns: Option<f32>) -> Result<()> {
    let metallic = parse_scalar(m, "Pm")?.unwrap_or(0.0).clamp(0.0, 1.0);
    let roughness = match parse_scalar(m, "Pr")? {
        Some(r) => r,
        None => 1.0 - (ns.unwrap_or(0.0) / 1000.0).clamp(0.0, 1.0).sqrt(),
    }
    .clamp(0.0, 1.0);
    let pbr = PbrMaterial {
        base_color: material.diffuse.extend(1.0),
        base_color_texture: maps.texture(Slot::Diffuse),
        metallic,
        roughness,
        metallic_texture: maps.scalar(Slot::Metallic, Channel::Luminance),
        roughness_texture: maps.scalar(Slot::Roughness, Channel::Luminance),
        emissive_texture: maps.texture(Slot::Emission),
        clearcoat: parse_scalar(m, "Pc")?.unwrap_or(0.0).clamp(0.0, 1.0),
        clearcoat_roughness: parse_scalar(m, "Pcr")?.unwrap_or(0.0).clamp(0.0, 1.0),
        ..PbrMaterial::default()
    };
    let ior = material.refractive_index.unwrap_or(GLTF_DEFAULT_IOR);
    let phong = pbr.phong(material.diffuse, metallic, roughness, ior);
    material.refractive_index = Some(ior);
    material.ambient = phong.ambient;
    material.diffuse = phong.diffuse;
    material.specular = phong.specular;
    material.shininess = phong.shininess;
    material.diffuse_texture = None;
    material.pbr = Some(pbr);
    Ok(())
}

fn convert_material(
    m: &tobj::Material,
    plan: &[(Slot, MapStatement, PathBuf)],
    textures: &MtlTextures,
) -> Result<Material> {
    let maps = Maps { plan, textures };
    let defaults = Material::default();
    let mut opacity = m.dissolve.unwrap_or(1.0);
    if m.dissolve.is_none() {
        if let Some(tr) = m.unknown_param.get("Tr").and_then(|t| t.trim().parse::<f32>().ok()) {
            opacity = 1.0 - tr;
        }
    }
    let texture_mode = texture_mode(m)?;
    let cast_shadow = cast_shadow(m)?;
    let scalar = |v: Option<f32>, name: &str| -> Result<Option<f32>> {
        match v {
            Some(x) if !x.is_finite() => Err(Error::Invalid(format!("material {}: {name} is not finite", m.name))),
            other => Ok(other),
        }
    };
    let diffuse_map = maps.texture(Slot::Diffuse);
    let (normal_map, bump_map) = maps.normal_and_bump();
    let alpha_map = maps.alpha();
    let ns = scalar(m.shininess, "Ns")?;
    let mut material = Material {
        name: m.name.clone(),
        ambient: color(m.ambient, defaults.ambient),
        diffuse: color(m.diffuse, defaults.diffuse),
        specular: color(m.specular, defaults.specular),
        emission: color(m.emissive, Vec3::ZERO),
        // MTL Ns runs 0..1000, OpenGL's GL_SHININESS 0..128.
        shininess: (ns.unwrap_or(0.0) * 0.128).clamp(0.0, 128.0),
        opacity: opacity.clamp(0.0, 1.0),
        refractive_index: scalar(m.optical_density, "Ni")?.filter(|&n| n > 0.0),
        reflective_color: parse_color(m, "rayme_reflective")?,
        cast_shadow,
        illum: m.illumination_model.map(u32::from),
        diffuse_texture: diffuse_map.map(|r| r.texture),
        uv_transform: diffuse_map.map_or(UvTransform::IDENTITY, |r| r.transform),
        texture_mode,
        blend_color: parse_color(m, "rayme_blend_color")?.unwrap_or(Vec3::ZERO),
        alpha_mode: if alpha_map.is_some() {
            AlphaMode::Mask { cutoff: 0.5 }
        } else {
            AlphaMode::Opaque
        },
        double_sided: true,
        pbr: None,
        phong_maps: None,
        normal_map,
        bump_map,
        alpha_map,
        absorption: Vec3::ZERO,
    };
    if PBR_KEYS.iter().any(|k| m.unknown_param.contains_key(*k)) {
        apply_pbr_keys(&mut material, m, &maps, ns)?;
    } else {
        let phong_maps = PhongMaps {
            specular: maps.texture(Slot::Specular),
            shininess: maps.scalar(Slot::Shininess, Channel::Luminance),
            emission: maps.texture(Slot::Emission),
        };
        if phong_maps != PhongMaps::default() {
            material.phong_maps = Some(Box::new(phong_maps));
        }
    }
    Ok(material)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn normal_maps_are_told_from_height_maps_by_their_mean() {
        let flat = Texture::new("n", 2, 2, vec![Vec4::new(0.5, 0.5, 1.0, 1.0); 4]);
        let grey = Texture::new("h", 2, 2, vec![Vec4::new(0.5, 0.5, 0.5, 1.0); 4]);
        assert!(looks_like_normal_map(&flat));
        assert!(!looks_like_normal_map(&grey));
    }

    #[test]
    fn imfchan_picks_the_channel() {
        let map = mtl_map::parse("-imfchan r mask.png").unwrap();
        assert_eq!(channel(&map, Channel::Luminance), Channel::Red);
        let map = mtl_map::parse("mask.png").unwrap();
        assert_eq!(channel(&map, Channel::Alpha), Channel::Alpha);
    }
}
