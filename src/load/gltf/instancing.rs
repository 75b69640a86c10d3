//! EXT_mesh_gpu_instancing: a node that places its mesh many times (forests, crowds, city
//! blocks), each instance at the node's transform × its own translation, rotation and scale
//! (accessors of the node's `attributes`: TRANSLATION and SCALE as VEC3, ROTATION as a VEC4
//! quaternion x, y, z, w; floats, or normalized integers as KHR_mesh_quantization allows). A
//! missing attribute is the identity. Each instance becomes a scene instance of the one mesh,
//! so the backends keep one copy of its geometry.

use super::accessor::read_floats;
use super::check_accessor;
use crate::error::{Error, Result};
use glam::{Mat4, Quat, Vec3};
use std::path::Path;

/// The extension's name.
pub(super) const EXTENSION: &str = "EXT_mesh_gpu_instancing";

/// The per-instance local transforms of `node` (to be applied after its world transform), or
/// `None` when the node does not use the extension.
pub(super) fn instance_transforms(
    path: &Path,
    document: &gltf::Document,
    node: &gltf::Node,
    buffers: &[gltf::buffer::Data],
) -> Result<Option<Vec<Mat4>>> {
    let Some(ext) = node.extension_value(EXTENSION) else {
        return Ok(None);
    };
    let bad = |why: String| Error::parse(path, format!("{EXTENSION} of node {}: {why}", node.index()));
    let attributes = ext
        .get("attributes")
        .and_then(|a| a.as_object())
        .ok_or_else(|| bad("has no attributes object".into()))?;
    let accessor = |name: &str| -> Result<Option<gltf::Accessor>> {
        let Some(value) = attributes.get(name) else {
            return Ok(None);
        };
        let index = value
            .as_u64()
            .ok_or_else(|| bad(format!("{name} is not an accessor index")))?;
        let a = document
            .accessors()
            .nth(index as usize)
            .ok_or_else(|| bad(format!("{name} names accessor {index}, which does not exist")))?;
        check_accessor(path, &a, buffers)?;
        Ok(Some(a))
    };
    let vec3s = |name: &str| -> Result<Option<Vec<Vec3>>> {
        let Some(a) = accessor(name)? else {
            return Ok(None);
        };
        if a.dimensions() != gltf::accessor::Dimensions::Vec3 {
            return Err(bad(format!("{name} accessor {} is not VEC3", a.index())));
        }
        let values = read_floats::<3>(&a, buffers).ok_or_else(|| bad(format!("{name} accessor is not readable")))?;
        Ok(Some(values.into_iter().map(Vec3::from_array).collect()))
    };
    let translation = vec3s("TRANSLATION")?;
    let scale = vec3s("SCALE")?;
    let rotation = match accessor("ROTATION")? {
        None => None,
        Some(a) => {
            if a.dimensions() != gltf::accessor::Dimensions::Vec4 {
                return Err(bad(format!("ROTATION accessor {} is not VEC4", a.index())));
            }
            let values =
                read_floats::<4>(&a, buffers).ok_or_else(|| bad("ROTATION accessor is not readable".into()))?;
            Some(values.into_iter().map(Quat::from_array).collect::<Vec<_>>())
        }
    };
    let counts: Vec<usize> = [
        translation.as_ref().map(Vec::len),
        rotation.as_ref().map(Vec::len),
        scale.as_ref().map(Vec::len),
    ]
    .into_iter()
    .flatten()
    .collect();
    let Some(&count) = counts.first() else {
        return Err(bad("names none of TRANSLATION, ROTATION and SCALE".into()));
    };
    if counts.iter().any(|&c| c != count) {
        return Err(bad(format!("its attributes have different counts {counts:?}")));
    }
    (0..count)
        .map(|i| {
            let t = translation.as_ref().map_or(Vec3::ZERO, |v| v[i]);
            let s = scale.as_ref().map_or(Vec3::ONE, |v| v[i]);
            let r = rotation.as_ref().map_or(Quat::IDENTITY, |v| v[i]);
            let length = r.length();
            if !(length > 0.0 && length.is_finite()) {
                return Err(bad(format!("instance {i} has a zero or non-finite rotation")));
            }
            let r = r * (1.0 / length);
            let m = Mat4::from_scale_rotation_translation(s, r, t);
            if !m.is_finite() {
                return Err(bad(format!("instance {i} has a non-finite transform")));
            }
            Ok(m)
        })
        .collect::<Result<Vec<_>>>()
        .map(Some)
}
