#!/usr/bin/env python3
"""The committed interior at equal error: rayme against Mitsuba 3 (`direct` integrator), each
against its own converged render.

The scene for both, read from scenes/interior.gltf: its geometry (positions, normals, node
transforms), every material as a two-sided Lambert surface of its base colour (Mitsuba's
`direct` integrator follows no mirror or glossy paths, so the mirror and the steel ball are
matte here), the ceiling lamp as an emitter of the glTF's emissive radiance (emissiveFactor ×
emissiveStrength, from both faces, as rayme's OBJ materials are two-sided), the sun as a
parallel light (no disc: Mitsuba's `directional` has none), the settings file's sky as a
uniform one, the glTF camera, 320x240, box pixel filter. rayme reads it as an OBJ with an MTL
and a settings file, Mitsuba as one OBJ per material, all written into target/peers/interior/.
The sun's OpenGL colour is its irradiance ÷ π, so both renderers light a Lambert surface alike;
the references' relative RMSE checks the two scenes agree.

Error: relative RMSE of the linear RGB after one linear fit (a scale) to the renderer's own
reference: Mitsuba's the mean of two independent 512-spp renders, its errors net of that
reference's own (measured from the two renders' difference); rayme's 4096 spp (one light
sample each) with --seed 1, independent of the renders it checks (seed 0). Mitsuba is timed with
emitter sampling, BSDF sampling and both (MIS), in every RGB variant that renders this scene
(each probed in a child process; llvm_ad_rgb's area emitter needs an LLVM newer than Debian
12's); rayme with --spp N and --light-samples L. Times are render times only (no load, no BVH
build), the median of `--reps` alternating rounds (every setting of both renderers once per
round); then, at each of rayme's errors, Mitsuba's time read off its fastest strategy's curve
(log-log between the two settings that bracket that error).
Needs the `mitsuba` and `numpy` Python packages; installs nothing; skips otherwise.
Usage: mitsuba_interior.py RAYME_BINARY [--reps N] [--width W --height H]"""
import base64
import json
import math
import sys

import common

WIDTH, HEIGHT = 320, 240
# The references' spp (Mitsuba's: two independent halves), Mitsuba's direct integrator's sample
# counts by (emitter samples, BSDF samples) per hit (MIS, the fastest, also at 256 so that it
# reaches rayme's lowest error), rayme's (--spp, --light-samples).
PLAN = {
    "reference_spp": 1024, "rayme_reference_spp": 4096,
    "mitsuba_spp": {(1, 0): (1, 4, 16, 64), (0, 1): (1, 4, 16, 64), (1, 1): (1, 4, 16, 64, 256)},
    "rayme_settings": ((1, 1), (4, 1), (16, 1), (64, 1), (1, 4), (4, 4), (16, 4), (1, 16), (4, 16)),
}
GLTF = common.ROOT / "scenes" / "interior.gltf"
SETTINGS = common.ROOT / "scenes" / "interior.rayme.json"
OUT = common.PEERS_OUT / "interior"
COMPONENTS = {5126: ("f", 4), 5125: ("I", 4), 5123: ("H", 2)}
SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
# How far (metres) the flipped copy that makes an emitter two-sided for Mitsuba lies behind
# it: a coincident copy z-fights, and the ceiling 1 cm above the lamp then misses half the
# lamp's back face. Far above Mitsuba's ray epsilon, far below the scene's features.
BACK_FACE_OFFSET = 5e-4


def quat_rotate(q, v):
    """`v` rotated by the unit quaternion `q` = (x, y, z, w)."""
    x, y, z, w = q
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz, v[2] + w * tz + x * ty - y * tx)


def read_gltf():
    """The glTF's triangles by material (world positions and normals), its materials, sun and
    camera."""
    import struct
    gltf = json.loads(GLTF.read_text())
    data = base64.b64decode(gltf["buffers"][0]["uri"].split(",", 1)[1])

    def accessor(index):
        a = gltf["accessors"][index]
        view = gltf["bufferViews"][a["bufferView"]]
        fmt, size = COMPONENTS[a["componentType"]]
        n = SIZES[a["type"]]
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        stride = view.get("byteStride", size * n)
        return [struct.unpack_from("<" + fmt * n, data, start + i * stride) for i in range(a["count"])]

    by_material = {}
    for node in gltf["nodes"]:
        if "mesh" not in node:
            continue
        t = node.get("translation", (0, 0, 0))
        r = node.get("rotation", (0, 0, 0, 1))
        s = node.get("scale", (1, 1, 1))

        def to_world(p):
            p = quat_rotate(r, (p[0] * s[0], p[1] * s[1], p[2] * s[2]))
            return (p[0] + t[0], p[1] + t[1], p[2] + t[2])

        def normal_to_world(n):
            n = quat_rotate(r, (n[0] / s[0], n[1] / s[1], n[2] / s[2]))
            length = math.sqrt(sum(c * c for c in n))
            return tuple(c / length for c in n)

        for prim in gltf["meshes"][node["mesh"]]["primitives"]:
            positions = [to_world(p) for p in accessor(prim["attributes"]["POSITION"])]
            normals = [normal_to_world(n) for n in accessor(prim["attributes"]["NORMAL"])]
            indices = [i[0] for i in accessor(prim["indices"])]
            tris = by_material.setdefault(prim["material"], [])
            for k in range(0, len(indices), 3):
                tris.append([(positions[i], normals[i]) for i in indices[k:k + 3]])
    sun_node = next(n for n in gltf["nodes"] if n.get("name") == "sun")
    sun = gltf["extensions"]["KHR_lights_punctual"]["lights"][0]
    camera_node = next(n for n in gltf["nodes"] if "camera" in n)
    camera = {
        "eye": camera_node["translation"],
        "forward": quat_rotate(camera_node["rotation"], (0, 0, -1)),
        "up": quat_rotate(camera_node["rotation"], (0, 1, 0)),
        "vfov_deg": math.degrees(gltf["cameras"][0]["perspective"]["yfov"]),
    }
    sun_light = {
        "direction": quat_rotate(sun_node["rotation"], (0, 0, -1)),
        "irradiance": [c * sun["intensity"] for c in sun["color"]],
    }
    return by_material, gltf["materials"], sun_light, camera


def emission(material):
    strength = material.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1)
    return [c * strength for c in material.get("emissiveFactor", (0, 0, 0))]


def base_colour(material):
    return material["pbrMetallicRoughness"]["baseColorFactor"][:3]


def obj_text(groups, flip=False):
    """OBJ text of `groups`, (material name or None, triangles) pairs; `flip` reverses faces and
    moves them BACK_FACE_OFFSET behind the original along its normal."""
    lines, count = [], 0
    for name, tris in groups:
        if name:
            lines.append(f"usemtl {name}")
        for tri in (reversed(t) if flip else t for t in tris):
            tri = list(tri)
            for p, n in tri:
                if flip:
                    p = [p[k] - BACK_FACE_OFFSET * n[k] for k in range(3)]
                lines.append("v {!r} {!r} {!r}".format(*p))
                lines.append("vn {!r} {!r} {!r}".format(*(-c for c in n) if flip else n))
            lines.append("f " + " ".join(f"{count + k}//{count + k}" for k in (1, 2, 3)))
            count += 3
    return "\n".join(lines) + "\n"


def write_scenes(width, height):
    """The rayme OBJ, MTL and settings file, and Mitsuba's per-material OBJs; returns the rayme
    OBJ's path and the Mitsuba scene's shapes, emitters and camera."""
    OUT.mkdir(parents=True, exist_ok=True)
    by_material, materials, sun, camera = read_gltf()
    names = {i: materials[i]["name"] for i in by_material}
    (OUT / "interior.obj").write_text("mtllib interior.mtl\n" + obj_text(
        [(names[i], tris) for i, tris in sorted(by_material.items())]))
    mtl = []
    for i in sorted(by_material):
        kd, ke = base_colour(materials[i]), emission(materials[i])
        mtl.append(f"newmtl {names[i]}\nKa 0 0 0\nKd {kd[0]} {kd[1]} {kd[2]}\nKs 0 0 0\nNs 1\n"
                   f"Ke {ke[0]} {ke[1]} {ke[2]}\nillum 1\n")
    (OUT / "interior.mtl").write_text("".join(mtl))
    eye, forward = camera["eye"], camera["forward"]
    target = [eye[k] + forward[k] for k in range(3)]
    sky = json.loads(SETTINGS.read_text())["sky"]
    (OUT / "interior.rayme.json").write_text(json.dumps({
        "ambient": [0, 0, 0], "sky": sky,
        "camera": {"eye": eye, "target": target, "up": list(camera["up"]), "vfov_deg": camera["vfov_deg"]},
        "lights": [{"type": "directional", "name": "sun", "direction": list(sun["direction"]),
                    "color": [c / math.pi for c in sun["irradiance"]]}],
    }, indent=1))
    shapes = {}
    for i, tris in by_material.items():
        path = OUT / f"mitsuba-{names[i]}.obj"
        path.write_text(obj_text([(None, tris)]))
        shape = {"filename": str(path), "bsdf": base_colour(materials[i])}
        ke = emission(materials[i])
        if any(ke):
            # Mitsuba's area emitter lights one face: a flipped copy lights the other.
            back = OUT / f"mitsuba-{names[i]}-back.obj"
            back.write_text(obj_text([(None, tris)], flip=True))
            shapes[names[i] + "-back"] = {"filename": str(back), "bsdf": shape["bsdf"], "emitter": ke}
            shape["emitter"] = ke
        shapes[names[i]] = shape
    return OUT / "interior.obj", shapes, sun, sky, view_of(camera, width, height)


def view_of(camera, width, height):
    """The glTF camera as Mitsuba's sensor takes it, at `width` x `height`."""
    eye, forward = camera["eye"], camera["forward"]
    return {"eye": eye, "target": [eye[k] + forward[k] for k in range(3)], "up": list(camera["up"]),
            "vfov": camera["vfov_deg"], "width": width, "height": height}


def sensor(mi, view):
    """Mitsuba's perspective sensor for `view`: box pixel filter, independent sampler."""
    return {
        "type": "perspective", "fov": view["vfov"], "fov_axis": "y",
        "to_world": common.look_at(mi, view["eye"], view["target"], view["up"]),
        "film": {"type": "hdrfilm", "width": view["width"], "height": view["height"], "rfilter": {"type": "box"}},
        "sampler": {"type": "independent", "sample_count": 1},
    }


def image_size():
    """The image size the command line asks for (--width, --height), else WIDTH x HEIGHT."""
    width = int(sys.argv[sys.argv.index("--width") + 1]) if "--width" in sys.argv else WIDTH
    height = int(sys.argv[sys.argv.index("--height") + 1]) if "--height" in sys.argv else HEIGHT
    return width, height


def mitsuba_scene(mi, setup, emitter_samples, bsdf_samples):
    shapes, sun, sky, view = setup
    scene = {
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": emitter_samples, "bsdf_samples": bsdf_samples},
        "sensor": sensor(mi, view),
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": sky}},
        "sun": {"type": "directional", "direction": list(sun["direction"]),
                "irradiance": {"type": "rgb", "value": sun["irradiance"]}},
    }
    for name, shape in shapes.items():
        entry = {"type": "obj", "filename": shape["filename"], "face_normals": False,
                 "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse",
                                                        "reflectance": {"type": "rgb", "value": shape["bsdf"]}}}}
        if "emitter" in shape:
            entry["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": shape["emitter"]}}
        scene[name] = entry
    return mi.load_dict(scene)



def main():
    width, height = image_size()
    if len(sys.argv) >= 3 and sys.argv[1] == "--probe":
        return common.probe(sys.argv[2], lambda mi: mitsuba_scene(mi, write_scenes(16, 12)[1:], 1, 1))
    modules = common.mitsuba_modules("mitsuba_interior")
    if modules is None:
        return 0
    dr, mi, np = modules
    rayme = sys.argv[1]
    reps = int(sys.argv[sys.argv.index("--reps") + 1]) if "--reps" in sys.argv else 3
    obj, *setup = write_scenes(width, height)
    settings = OUT / "interior.rayme.json"

    def rayme_render(spp, light_samples, name, seed):
        return common.timed_rayme_render(mi, np, rayme, [
            obj, "--settings", settings, "--width", width, "--height", height, "--spp", spp,
            "--light-samples", light_samples, "--seed", seed], OUT / name)

    common.equal_error_comparison(__file__, mi, dr, np, lambda strategy: mitsuba_scene(mi, setup, *strategy),
                                  rayme_render, PLAN, reps)
    return 0


if __name__ == "__main__":
    sys.exit(main())
