"""Builds a small test scene in Blender (the `bpy` module) and exports it the way Blender users
get their files: glTF 2.0 binary (.glb) and OBJ + MTL with Blender's PBR extension keys.

The scene uses what real exports carry: an image base colour, a packed metallic-roughness
texture and a normal map (Normal Map node), an alpha-clipped leaf texture (MASK), a blended
pane (BLEND), an emissive strip, a glass ball (transmission, IOR), a clear-coated ball, point,
spot and sun lights, and a camera.

Usage: python blender_scene.py OUT_DIR   (with bpy installed: pip install bpy)
"""

import math
import os
import sys

import bpy
import numpy as np


def image(name, pixels, non_color=False):
    """A packed Blender image from an H x W x 4 float array (row 0 at the bottom, as Blender)."""
    h, w, _ = pixels.shape
    img = bpy.data.images.new(name, width=w, height=h, alpha=True)
    # The colour space first: changing it afterwards reloads the (empty) buffer.
    if non_color:
        img.colorspace_settings.name = "Non-Color"
    img.pixels.foreach_set(pixels.astype(np.float32).ravel())
    img.file_format = "PNG"
    # Saved as a file (the OBJ exporter references files), then packed into the .glb.
    img.update()
    img.filepath_raw = os.path.join(OUT, name + ".png")
    img.save()
    img.pack()
    return img


def checker(n=64, cells=8, a=(0.9, 0.85, 0.7), b=(0.25, 0.3, 0.45)):
    y, x = np.mgrid[0:n, 0:n]
    mask = ((x * cells // n) + (y * cells // n)) % 2 == 0
    out = np.ones((n, n, 4))
    out[mask, :3] = a
    out[~mask, :3] = b
    return out


def bumps_normal_map(n=64, cells=4):
    """A tangent-space normal map of round bumps (OpenGL convention, green up)."""
    y, x = np.mgrid[0:n, 0:n] / n * cells
    fx, fy = x % 1 - 0.5, y % 1 - 0.5
    h = np.clip(0.35 - np.hypot(fx, fy), 0, None)
    gy, gx = np.gradient(h * 8)
    normal = np.dstack([-gx, -gy, np.ones_like(h)])
    normal /= np.linalg.norm(normal, axis=2, keepdims=True)
    out = np.ones((n, n, 4))
    out[..., :3] = normal * 0.5 + 0.5
    return out


def roughness_metal(n=64):
    """Left half rough, right half smooth (G); top half metal (B), as Blender splits them."""
    out = np.ones((n, n, 4))
    out[..., 1] = np.where(np.arange(n)[None, :] < n // 2, 0.9, 0.15)
    out[..., 2] = np.where(np.arange(n)[:, None] >= n // 2, 1.0, 0.0)
    out[..., 0] = 0.0
    return out


def leaf_alpha(n=64):
    y, x = (np.mgrid[0:n, 0:n] + 0.5) / n - 0.5
    inside = (x / 0.45) ** 2 + (y / 0.25) ** 2 < 1
    out = np.ones((n, n, 4))
    out[..., :3] = (0.2, 0.6, 0.15)
    out[..., 3] = inside.astype(float)
    return out


def principled(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    return mat, mat.node_tree.nodes["Principled BSDF"], mat.node_tree


def smooth_sphere(name, radius, location):
    bpy.ops.mesh.primitive_uv_sphere_add(radius=radius, location=location, segments=24, ring_count=12)
    obj = bpy.context.object
    obj.name = name
    bpy.ops.object.shade_smooth()
    return obj


def tex_node(tree, img):
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = img
    return node


def build():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene

    # Floor: checker base colour, rough dielectric.
    bpy.ops.mesh.primitive_plane_add(size=8)
    floor = bpy.context.object
    floor.name = "Floor"
    mat, bsdf, tree = principled("Checker")
    tree.links.new(tex_node(tree, image("checker", checker())).outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.8
    floor.data.materials.append(mat)

    # Metal cube: packed roughness/metallic through Separate Color, and a normal map.
    bpy.ops.mesh.primitive_cube_add(size=1.2, location=(-1.6, 0, 0.6))
    cube = bpy.context.object
    cube.name = "MetalCube"
    mat, bsdf, tree = principled("BumpyMetal")
    bsdf.inputs["Base Color"].default_value = (0.95, 0.64, 0.54, 1)
    rm = tex_node(tree, image("roughness_metal", roughness_metal(), non_color=True))
    sep = tree.nodes.new("ShaderNodeSeparateColor")
    tree.links.new(rm.outputs["Color"], sep.inputs["Color"])
    tree.links.new(sep.outputs["Green"], bsdf.inputs["Roughness"])
    tree.links.new(sep.outputs["Blue"], bsdf.inputs["Metallic"])
    nmap = tree.nodes.new("ShaderNodeNormalMap")
    tree.links.new(tex_node(tree, image("bumps_normal", bumps_normal_map(), non_color=True)).outputs["Color"], nmap.inputs["Color"])
    tree.links.new(nmap.outputs["Normal"], bsdf.inputs["Normal"])
    cube.data.materials.append(mat)

    # Leaf: alpha clip (MASK) through a Math node, as Blender's exporter reads it.
    bpy.ops.mesh.primitive_plane_add(size=1.5, location=(0, -1.2, 1.2), rotation=(math.radians(70), 0, 0))
    leaf = bpy.context.object
    leaf.name = "Leaf"
    mat, bsdf, tree = principled("Leaf")
    tex = tex_node(tree, image("leaf", leaf_alpha()))
    tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    clip = tree.nodes.new("ShaderNodeMath")
    clip.operation = "ROUND"
    tree.links.new(tex.outputs["Alpha"], clip.inputs[0])
    tree.links.new(clip.outputs[0], bsdf.inputs["Alpha"])
    leaf.data.materials.append(mat)

    # Blended pane: constant alpha 0.4 (BLEND).
    bpy.ops.mesh.primitive_plane_add(size=1.4, location=(1.6, -1.4, 0.9), rotation=(math.radians(90), 0, 0))
    pane = bpy.context.object
    pane.name = "Pane"
    mat, bsdf, tree = principled("TintedPane")
    bsdf.inputs["Base Color"].default_value = (0.2, 0.5, 0.9, 1)
    bsdf.inputs["Alpha"].default_value = 0.4
    mat.surface_render_method = "BLENDED"
    pane.data.materials.append(mat)

    # Glass ball: transmission and IOR.
    ball = smooth_sphere("GlassBall", 0.6, (0.2, 0.4, 0.6))
    mat, bsdf, tree = principled("Glass")
    bsdf.inputs["Transmission Weight"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = 0.0
    bsdf.inputs["IOR"].default_value = 1.45
    ball.data.materials.append(mat)

    # Clear-coated red ball.
    coat = smooth_sphere("CoatedBall", 0.5, (1.7, 0.8, 0.5))
    mat, bsdf, tree = principled("CarPaint")
    bsdf.inputs["Base Color"].default_value = (0.6, 0.05, 0.05, 1)
    bsdf.inputs["Roughness"].default_value = 0.6
    bsdf.inputs["Coat Weight"].default_value = 1.0
    bsdf.inputs["Coat Roughness"].default_value = 0.05
    coat.data.materials.append(mat)

    # Emissive strip.
    bpy.ops.mesh.primitive_cube_add(size=1, location=(0, 2.5, 0.1), scale=(2.5, 0.1, 0.1))
    strip = bpy.context.object
    strip.name = "Strip"
    mat, bsdf, tree = principled("Glow")
    bsdf.inputs["Emission Color"].default_value = (1.0, 0.6, 0.2, 1)
    bsdf.inputs["Emission Strength"].default_value = 4.0
    strip.data.materials.append(mat)

    # Lights and camera.
    bpy.ops.object.light_add(type="POINT", location=(2.5, -2.5, 4))
    bpy.context.object.data.energy = 800
    bpy.ops.object.light_add(type="SPOT", location=(-3, -1, 4), rotation=(math.radians(35), math.radians(-30), 0))
    bpy.context.object.data.energy = 600
    bpy.context.object.data.spot_size = math.radians(50)
    bpy.ops.object.light_add(type="SUN", rotation=(math.radians(50), 0, math.radians(30)))
    bpy.context.object.data.energy = 1.5
    bpy.ops.object.camera_add(location=(4.5, -6.5, 4.2))
    cam = bpy.context.object
    direction = -cam.location
    cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    cam.data.lens = 32
    scene.camera = cam
    scene.render.resolution_x = 640
    scene.render.resolution_y = 400


OUT = os.path.abspath(sys.argv[-1]) if __name__ == "__main__" else os.getcwd()


def main():
    out = OUT
    os.makedirs(out, exist_ok=True)
    build()
    bpy.ops.export_scene.gltf(
        filepath=os.path.join(out, "blender-scene.glb"),
        export_format="GLB",
        export_cameras=True,
        export_lights=True,
        export_apply=True,
    )
    bpy.ops.wm.obj_export(
        filepath=os.path.join(out, "blender-scene.obj"),
        export_materials=True,
        export_pbr_extensions=True,
        path_mode="STRIP",
        export_triangulated_mesh=False,
    )
    print("wrote", out)


if __name__ == "__main__":
    main()
