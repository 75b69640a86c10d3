//! glTF materials and the textures they use.
//!
//! Every texture slot of every material is planned first (which glTF texture, decoded as
//! colour or as data), each planned image is checked and claimed against the memory budget
//! from its header, and then all are decoded in parallel, once each. A texture that cannot be
//! loaded is a warning; the material renders without it.

use super::super::texture::{decode, probe, texture_bytes, ColorSpace};
use super::super::{LoadBudget, LoadOptions};
use super::decode_data_uri;
use crate::error::{Error, Result};
use crate::files::{self, FileRole};
use crate::scene::{
    AlphaMode, Channel, Material, NormalMap, PbrMaterial, ScalarTexture, TextureRef, UvTransform, GLTF_DEFAULT_IOR,
};
use crate::texture::{Texture, WrapMode};
use glam::{Vec2, Vec3, Vec4};
use std::collections::HashMap;
use std::path::Path;

/// One decoded texture: a glTF texture (image and sampler) in one colour space.
type TextureKey = (usize, ColorSpace);

/// The textures of a document, decoded, and where each planned key landed.
pub(super) struct GltfTextures {
    /// The decoded textures, in plan order (those that failed are left out).
    pub(super) textures: Vec<Texture>,
    index: HashMap<TextureKey, u32>,
}

impl GltfTextures {
    fn get(&self, texture: usize, space: ColorSpace) -> Option<u32> {
        self.index.get(&(texture, space)).copied()
    }
}

/// KHR_materials_clearcoat's texture slots (read as JSON: the gltf crate has no accessor).
const CLEARCOAT_TEXTURES: [&str; 2] = ["clearcoatTexture", "clearcoatRoughnessTexture"];

/// The texture slots of `m`, with the colour space each is decoded in.
fn slots<'a>(document: &'a gltf::Document, m: &gltf::Material<'a>) -> Vec<(gltf::Texture<'a>, ColorSpace)> {
    let pbr = m.pbr_metallic_roughness();
    let mut out = Vec::new();
    if let Some(coat) = m.extension_value("KHR_materials_clearcoat") {
        for slot in CLEARCOAT_TEXTURES {
            let index = coat.get(slot).and_then(|t| t.get("index")).and_then(|i| i.as_u64());
            if let Some(t) = index.and_then(|i| document.textures().nth(i as usize)) {
                out.push((t, ColorSpace::Linear));
            }
        }
    }
    if let Some(t) = pbr.base_color_texture() {
        out.push((t.texture(), ColorSpace::Srgb));
    }
    if let Some(t) = pbr.metallic_roughness_texture() {
        out.push((t.texture(), ColorSpace::Linear));
    }
    if let Some(t) = m.normal_texture() {
        out.push((t.texture(), ColorSpace::Linear));
    }
    if let Some(t) = m.occlusion_texture() {
        out.push((t.texture(), ColorSpace::Linear));
    }
    if let Some(t) = m.emissive_texture() {
        out.push((t.texture(), ColorSpace::Srgb));
    }
    out
}

/// The encoded bytes of a glTF image: a file next to the glTF, a data URI, or a buffer view.
/// The outer error is a refusal at the file boundary (the load fails); the inner one a
/// missing or unreadable image (a warning).
fn image_bytes(
    image: &gltf::Image,
    buffers: &[gltf::buffer::Data],
    base: &Path,
    options: &LoadOptions,
) -> Result<std::result::Result<Vec<u8>, String>> {
    Ok(match image.source() {
        gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => decode_data_uri(uri),
        gltf::image::Source::Uri { uri, .. } => {
            let file = base.join(files::percent_decode(uri));
            super::super::read_referenced(&file, FileRole::Image, options)?.map_err(|e| e.to_string())
        }
        gltf::image::Source::View { view, .. } => match buffers.get(view.buffer().index()) {
            None => Err("image buffer missing".to_string()),
            Some(buffer) => buffer
                .get(view.offset()..view.offset() + view.length())
                .map(<[u8]>::to_vec)
                .ok_or_else(|| "image buffer view out of range".to_string()),
        },
    })
}

/// Whether `image` says where its bytes are, as glTF requires: a `uri`, or a `bufferView` with
/// a `mimeType` (the gltf crate's `Image::source` panics otherwise, and its validator lets
/// such an image through).
fn has_source(document: &gltf::Document, image: &gltf::Image) -> bool {
    document
        .as_json()
        .images
        .get(image.index())
        .is_some_and(|json| json.uri.is_some() || (json.buffer_view.is_some() && json.mime_type.is_some()))
}

/// The image a texture shows: EXT_texture_webp's source when it has one (WebP decodes here),
/// else its core `source`; `None` when only an extension rayme cannot decode gives one.
fn texture_image<'a>(document: &'a gltf::Document, texture: &gltf::Texture<'a>) -> Option<gltf::Image<'a>> {
    let webp = texture
        .extension_value("EXT_texture_webp")
        .and_then(|e| e.get("source"))
        .and_then(|s| s.as_u64())
        .and_then(|i| document.images().nth(i as usize));
    webp.or_else(|| texture.source())
}

fn wrap_mode(mode: gltf::texture::WrappingMode) -> WrapMode {
    match mode {
        gltf::texture::WrappingMode::ClampToEdge => WrapMode::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => WrapMode::MirroredRepeat,
        gltf::texture::WrappingMode::Repeat => WrapMode::Repeat,
    }
}

/// Plans, checks and decodes every texture the materials use.
pub(super) fn load_textures(
    document: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    base: &Path,
    options: &LoadOptions,
    budget: &mut LoadBudget,
    warnings: &mut Vec<String>,
) -> Result<GltfTextures> {
    let mut planned: Vec<(TextureKey, gltf::Texture)> = Vec::new();
    for m in document.materials() {
        for (texture, space) in slots(document, &m) {
            let key = (texture.index(), space);
            if !planned.iter().any(|(k, _)| *k == key) {
                planned.push((key, texture));
            }
        }
    }
    // The bytes of each image once, however many textures and colour spaces use it.
    let mut images: HashMap<usize, std::result::Result<Vec<u8>, String>> = HashMap::new();
    let mut jobs = Vec::new();
    for (key, texture) in &planned {
        let Some(image) = texture_image(document, texture) else {
            warnings.push(format!(
                "texture {} has no image rayme can decode (KHR_texture_basisu and MSFT_texture_dds are not read); rendering without it",
                texture.index()
            ));
            continue;
        };
        if !has_source(document, &image) {
            warnings.push(format!(
                "image {} has neither a uri nor a bufferView with a mimeType; texture {} renders without it",
                image.index(),
                texture.index()
            ));
            continue;
        }
        let name = match (image.name(), image.source()) {
            (Some(name), _) => name.to_string(),
            (None, gltf::image::Source::Uri { uri, .. }) if !uri.starts_with("data:") => files::percent_decode(uri),
            _ => format!("image {}", image.index()),
        };
        if let std::collections::hash_map::Entry::Vacant(slot) = images.entry(image.index()) {
            let bytes = image_bytes(&image, buffers, base, options)?;
            let probed = bytes.and_then(|b| probe(&b).map(|dims| (b, dims)));
            let bytes = match probed {
                Ok((b, (w, h))) => {
                    budget.claim(&format!("texture {name}, {w}x{h}"), texture_bytes(w, h))?;
                    Ok(b)
                }
                Err(e) => Err(e),
            };
            slot.insert(bytes);
        }
        jobs.push((*key, name, image.index(), texture.sampler()));
    }
    use rayon::prelude::*;
    let decoded: Vec<std::result::Result<Texture, String>> = jobs
        .par_iter()
        .map(|((_, space), name, image, _)| match &images[image] {
            Ok(bytes) => decode(name, bytes, *space),
            Err(e) => Err(e.clone()),
        })
        .collect();
    let mut out = GltfTextures {
        textures: Vec::new(),
        index: HashMap::new(),
    };
    for ((key, name, _, sampler), result) in jobs.into_iter().zip(decoded) {
        match result {
            Ok(mut t) => {
                t.wrap_s = wrap_mode(sampler.wrap_s());
                t.wrap_t = wrap_mode(sampler.wrap_t());
                t.magnify_nearest = sampler.mag_filter() == Some(gltf::texture::MagFilter::Nearest);
                out.index.insert(key, out.textures.len() as u32);
                out.textures.push(t);
            }
            Err(e) => {
                // One warning per image, not per colour space it was planned in.
                let warning = format!("texture {name}: {e}; rendering without it");
                if !warnings.contains(&warning) {
                    warnings.push(warning);
                }
            }
        }
    }
    Ok(out)
}

pub(super) fn extras_value(extras: &gltf::json::Extras, key: &str) -> Option<serde_json::Value> {
    let raw = extras.as_ref()?;
    let value: serde_json::Value = serde_json::from_str(raw.get()).ok()?;
    value.get(key).cloned()
}

pub(super) fn extras_bool(extras: &gltf::json::Extras, key: &str) -> Option<bool> {
    extras_value(extras, key)?.as_bool()
}

/// A number in `extras` (kept as written, to be checked by the caller).
pub(super) fn extras_number(extras: &gltf::json::Extras, key: &str) -> Option<f32> {
    extras_value(extras, key)?.as_f64().map(|v| v as f32)
}

fn extras_color(extras: &gltf::json::Extras, key: &str) -> Option<Vec3> {
    match extras_value(extras, key)? {
        serde_json::Value::Number(n) => n.as_f64().map(|v| Vec3::splat(v as f32)),
        serde_json::Value::Array(a) if a.len() >= 3 => {
            let c: Option<Vec<f32>> = a[..3].iter().map(|v| v.as_f64().map(|x| x as f32)).collect();
            c.map(|c| Vec3::new(c[0], c[1], c[2]))
        }
        _ => None,
    }
    .filter(|c| c.is_finite())
}

/// A KHR_texture_transform given as raw JSON (normal and occlusion textures, which the gltf
/// crate does not type), and its `texCoord` override.
fn raw_transform(value: Option<&serde_json::Value>) -> (UvTransform, Option<u32>) {
    let Some(v) = value else {
        return (UvTransform::IDENTITY, None);
    };
    let pair = |key: &str, default: Vec2| {
        v.get(key)
            .and_then(|a| a.as_array())
            .filter(|a| a.len() == 2)
            .and_then(|a| Some(Vec2::new(a[0].as_f64()? as f32, a[1].as_f64()? as f32)))
            .unwrap_or(default)
    };
    let rotation = v.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0) as f32;
    let tex_coord = v.get("texCoord").and_then(|t| t.as_u64()).map(|t| t as u32);
    (
        UvTransform::from_offset_rotation_scale(pair("offset", Vec2::ZERO), rotation, pair("scale", Vec2::ONE)),
        tex_coord,
    )
}

/// A texture slot given as raw JSON (a textureInfo of an extension the gltf crate does not
/// read), as a [`ScalarTexture`] of `channel`.
fn raw_scalar_ref(
    textures: &GltfTextures,
    info: Option<&serde_json::Value>,
    channel: Channel,
) -> Option<ScalarTexture> {
    let info = info?;
    let index = info.get("index")?.as_u64()? as usize;
    let tex_coord = info.get("texCoord").and_then(|t| t.as_u64()).unwrap_or(0) as u32;
    let (transform, override_set) = raw_transform(info.get("extensions").and_then(|e| e.get("KHR_texture_transform")));
    Some(ScalarTexture {
        texture: TextureRef {
            texture: textures.get(index, ColorSpace::Linear)?,
            tex_coord: override_set.unwrap_or(tex_coord),
            transform,
        },
        channel,
    })
}

/// KHR_materials_clearcoat into `pbr`: factor × texture (red), roughness × texture (green).
/// The coat's own normal map is not read: the coat takes the base's shading normal.
fn read_clearcoat(m: &gltf::Material, textures: &GltfTextures, pbr: &mut PbrMaterial) {
    let Some(coat) = m.extension_value("KHR_materials_clearcoat") else {
        return;
    };
    let factor = |key: &str| coat.get(key).and_then(|v| v.as_f64()).unwrap_or(0.0) as f32;
    pbr.clearcoat = factor("clearcoatFactor").clamp(0.0, 1.0);
    pbr.clearcoat_roughness = factor("clearcoatRoughnessFactor").clamp(0.0, 1.0);
    let [coat_slot, roughness_slot] = CLEARCOAT_TEXTURES;
    pbr.clearcoat_texture = raw_scalar_ref(textures, coat.get(coat_slot), Channel::Red);
    pbr.clearcoat_roughness_texture = raw_scalar_ref(textures, coat.get(roughness_slot), Channel::Green);
}

/// A material's texture slot as rayme's [`TextureRef`]: the decoded texture, the UV set (the
/// transform's `texCoord` override wins, as KHR_texture_transform says), the transform.
fn texture_ref(
    textures: &GltfTextures,
    texture: gltf::Texture,
    space: ColorSpace,
    tex_coord: u32,
    transform: (UvTransform, Option<u32>),
) -> Option<TextureRef> {
    let (transform, override_set) = transform;
    Some(TextureRef {
        texture: textures.get(texture.index(), space)?,
        tex_coord: override_set.unwrap_or(tex_coord),
        transform,
    })
}

fn info_ref(textures: &GltfTextures, info: Option<gltf::texture::Info>, space: ColorSpace) -> Option<TextureRef> {
    let info = info?;
    let transform = info.texture_transform().map_or((UvTransform::IDENTITY, None), |t| {
        (
            UvTransform::from_offset_rotation_scale(
                Vec2::from_array(t.offset()),
                t.rotation(),
                Vec2::from_array(t.scale()),
            ),
            t.tex_coord(),
        )
    });
    texture_ref(textures, info.texture(), space, info.tex_coord(), transform)
}

/// Converts a glTF material: its [`PbrMaterial`] (shaded per texel, see
/// [`PbrMaterial::phong`]) and the untextured Phong equivalent in the Phong fields. Opacity is
/// 1 − transmission (alpha is coverage, per texel, by the alpha mode); the index of refraction (for
/// refraction and for the dielectric's F0) is KHR_materials_ior's, else glTF's 1.5.
pub(super) fn convert_material(path: &Path, m: &gltf::Material, textures: &GltfTextures) -> Result<Material> {
    let pbr_json = m.pbr_metallic_roughness();
    let base_color = Vec4::from_array(pbr_json.base_color_factor());
    let mut pbr = PbrMaterial {
        base_color,
        base_color_texture: info_ref(textures, pbr_json.base_color_texture(), ColorSpace::Srgb),
        metallic: pbr_json.metallic_factor().clamp(0.0, 1.0),
        roughness: pbr_json.roughness_factor().clamp(0.0, 1.0),
        emissive_texture: info_ref(textures, m.emissive_texture(), ColorSpace::Srgb),
        unlit: m.unlit(),
        ..PbrMaterial::default()
    };
    if let Some(t) = info_ref(textures, pbr_json.metallic_roughness_texture(), ColorSpace::Linear) {
        pbr.metallic_texture = Some(ScalarTexture {
            texture: t,
            channel: Channel::Blue,
        });
        pbr.roughness_texture = Some(ScalarTexture {
            texture: t,
            channel: Channel::Green,
        });
    }
    let normal_map = m.normal_texture().and_then(|n| {
        let transform = raw_transform(n.extension_value("KHR_texture_transform"));
        Some(NormalMap {
            texture: texture_ref(textures, n.texture(), ColorSpace::Linear, n.tex_coord(), transform)?,
            scale: n.scale(),
        })
    });
    if let Some(o) = m.occlusion_texture() {
        pbr.occlusion_strength = o.strength().clamp(0.0, 1.0);
        let transform = raw_transform(o.extension_value("KHR_texture_transform"));
        pbr.occlusion_texture = texture_ref(textures, o.texture(), ColorSpace::Linear, o.tex_coord(), transform);
    }
    read_clearcoat(m, textures, &mut pbr);
    if let Some(s) = m.specular() {
        pbr.specular_factor = s.specular_factor();
        pbr.specular_color = Vec3::from_array(s.specular_color_factor());
    }
    let alpha_mode = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        gltf::material::AlphaMode::Mask => AlphaMode::Mask {
            cutoff: m.alpha_cutoff().unwrap_or(0.5),
        },
        gltf::material::AlphaMode::Blend => AlphaMode::Blend,
    };
    let transmission = m
        .transmission()
        .map_or(0.0, |t| t.transmission_factor().clamp(0.0, 1.0));
    let opacity = 1.0 - transmission;
    let extras = m.extras();
    let refractive_index = extras_value(extras, "refractiveIndex")
        .and_then(|v| v.as_f64())
        .map(|v| v as f32)
        .or(m.ior())
        .filter(|n| n.is_finite() && *n > 0.0)
        .or(Some(GLTF_DEFAULT_IOR));
    let emission = Vec3::from_array(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0);
    let phong = pbr.phong(
        base_color.truncate(),
        pbr.metallic,
        pbr.roughness,
        refractive_index.unwrap_or(GLTF_DEFAULT_IOR),
    );
    let material = Material {
        name: m.name().unwrap_or_default().to_string(),
        ambient: phong.ambient,
        diffuse: phong.diffuse,
        specular: phong.specular,
        emission,
        shininess: phong.shininess,
        opacity,
        refractive_index,
        reflective_color: extras_color(extras, "reflectiveColor"),
        cast_shadow: extras_bool(extras, "castShadow").unwrap_or(true),
        alpha_mode,
        double_sided: m.double_sided(),
        pbr: Some(pbr),
        normal_map,
        // A volume of thickness 0 is thin-walled: nothing inside to absorb.
        absorption: m
            .volume()
            .filter(|v| v.thickness_factor() > 0.0)
            .map_or(Vec3::ZERO, |v| {
                Material::absorption_for(Vec3::from_array(v.attenuation_color()), v.attenuation_distance())
            }),
        ..Material::default()
    };
    let values = [material.ambient, material.diffuse, material.specular, material.emission];
    if !values.iter().all(|v| v.is_finite()) || !material.opacity.is_finite() || !base_color.is_finite() {
        return Err(Error::parse(
            path,
            format!("material {:?} has a non-finite factor", material.name),
        ));
    }
    Ok(material)
}
