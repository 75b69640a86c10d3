#!/usr/bin/env python3
"""Writes rayme's small test scenes under scenes/ (standard library only; output is committed).

  cornell-box.gltf    Cornell-style room: coloured walls, two boxes sharing one mesh (instancing),
                      lit by an emissive ceiling panel (an area light), a camera. Buffers embedded as
                      a data URI.
  cornell-box.glb     The same scene as binary glTF.
  mirror-table.gltf   The classic ray-tracing test room: a table (legs instanced) with a glass and a
                      chrome sphere in front of a mirror, checkerboard floor texture, point + spot +
                      directional lights, a camera. External buffer (mirror-table.bin) and texture.
  still-life.obj      OBJ + MTL: a quad floor (polygon faces), a shiny (Ns 900) cube, a glass
                      (d 0.3, Ni 1.5) icosphere and a matte pyramid; no lights, no normals.

Run: python3 scenes/make-scenes.py
"""
import base64
import json
import math
import os
import struct
import zlib

OUT = os.path.dirname(os.path.abspath(__file__))


# ---------------------------------------------------------------- geometry
def box(sx=1.0, sy=1.0, sz=1.0):
    """Axis-aligned box centred at the origin with per-face normals (24 vertices)."""
    faces = [
        ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
        ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
        ((0, 1, 0), (1, 0, 0), (0, 0, -1)),
        ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
        ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
        ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
    ]
    pos, nrm, uv, idx = [], [], [], []
    for n, u, v in faces:
        base = len(pos)
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            p = [0.5 * (n[i] + a * u[i] + b * v[i]) for i in range(3)]
            pos.append((p[0] * sx, p[1] * sy, p[2] * sz))
            nrm.append(n)
            uv.append(((a + 1) / 2, (b + 1) / 2))
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, uv, idx


def moved(geometry, offset):
    pos, nrm, uv, idx = geometry
    return [tuple(c + o for c, o in zip(p, offset)) for p in pos], nrm, uv, idx


def quad(corners, normal, uv_scale=1.0):
    pos = list(corners)
    nrm = [normal] * 4
    uv = [(0, 0), (uv_scale, 0), (uv_scale, uv_scale), (0, uv_scale)]
    return pos, nrm, uv, [0, 1, 2, 0, 2, 3]


def sphere(radius, rings=32, segments=64):
    pos, nrm, uv, idx = [], [], [], []
    for r in range(rings + 1):
        theta = math.pi * r / rings
        for s in range(segments + 1):
            phi = 2 * math.pi * s / segments
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
            pos.append(tuple(radius * c for c in n))
            nrm.append(n)
            uv.append((s / segments, r / rings))
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b = a + segments + 1
            if r != 0:
                idx += [a, a + 1, b]
            if r != rings - 1:
                idx += [a + 1, b + 1, b]
    return pos, nrm, uv, idx


# ---------------------------------------------------------------- glTF writer
class Gltf:
    def __init__(self):
        self.bin = bytearray()
        self.doc = {
            "asset": {"version": "2.0", "generator": "rayme scenes/make-scenes.py"},
            "extensionsUsed": [],
            "scene": 0,
            "scenes": [{"nodes": []}],
            "nodes": [], "meshes": [], "materials": [], "accessors": [], "bufferViews": [],
            "buffers": [],
        }

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        off = len(self.bin)
        self.bin += data
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": len(data), "target": target})
        return len(self.doc["bufferViews"]) - 1

    def _accessor(self, values, kind):
        if kind == "SCALAR":
            data = struct.pack("<%dI" % len(values), *values)
            view = self._view(data, 34963)
            acc = {"bufferView": view, "componentType": 5125, "count": len(values), "type": "SCALAR"}
        else:
            n = {"VEC2": 2, "VEC3": 3}[kind]
            flat = [c for v in values for c in v]
            data = struct.pack("<%df" % len(flat), *flat)
            view = self._view(data, 34962)
            acc = {"bufferView": view, "componentType": 5126, "count": len(values), "type": kind}
            if kind == "VEC3":
                acc["min"] = [min(v[i] for v in values) for i in range(3)]
                acc["max"] = [max(v[i] for v in values) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def material(self, name, color, metallic=0.0, roughness=0.8, emissive=None, extras=None, ior=None,
                 transmission=None, texture=None, emissive_strength=None):
        m = {"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": list(color) + [1.0], "metallicFactor": metallic, "roughnessFactor": roughness}}
        if emissive:
            m["emissiveFactor"] = list(emissive)
        if extras:
            m["extras"] = extras
        ext = {}
        if ior is not None:
            ext["KHR_materials_ior"] = {"ior": ior}
        if emissive_strength is not None:
            ext["KHR_materials_emissive_strength"] = {"emissiveStrength": emissive_strength}
        if transmission is not None:
            ext["KHR_materials_transmission"] = {"transmissionFactor": transmission}
        if ext:
            m["extensions"] = ext
            for k in ext:
                if k not in self.doc["extensionsUsed"]:
                    self.doc["extensionsUsed"].append(k)
        if texture is not None:
            m["pbrMetallicRoughness"]["baseColorTexture"] = {"index": texture}
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def texture(self, uri):
        self.doc.setdefault("images", []).append({"uri": uri})
        self.doc.setdefault("samplers", []).append({"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497})
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1,
                                                    "sampler": len(self.doc["samplers"]) - 1})
        return len(self.doc["textures"]) - 1

    def mesh(self, name, parts):
        """parts: list of ((pos, nrm, uv, idx), material)"""
        prims = []
        for (pos, nrm, uv, idx), mat in parts:
            prims.append({"attributes": {"POSITION": self._accessor(pos, "VEC3"),
                                         "NORMAL": self._accessor(nrm, "VEC3"),
                                         "TEXCOORD_0": self._accessor(uv, "VEC2")},
                          "indices": self._accessor(idx, "SCALAR"), "material": mat})
        self.doc["meshes"].append({"name": name, "primitives": prims})
        return len(self.doc["meshes"]) - 1

    def node(self, name, root=True, **kw):
        n = {"name": name}
        n.update(kw)
        self.doc["nodes"].append(n)
        i = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(i)
        return i

    def light(self, **kw):
        ext = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
        ext["lights"].append(kw)
        if "KHR_lights_punctual" not in self.doc["extensionsUsed"]:
            self.doc["extensionsUsed"].append("KHR_lights_punctual")
        return len(ext["lights"]) - 1

    def camera(self, yfov_deg, aspect=4 / 3):
        self.doc.setdefault("cameras", []).append(
            {"type": "perspective", "perspective": {"yfov": math.radians(yfov_deg), "aspectRatio": aspect,
                                                   "znear": 0.05}})
        return len(self.doc["cameras"]) - 1

    def write_gltf(self, path, external_bin=None):
        doc = json.loads(json.dumps(self.doc))
        if not doc["extensionsUsed"]:
            del doc["extensionsUsed"]
        if external_bin:
            with open(os.path.join(OUT, external_bin), "wb") as f:
                f.write(self.bin)
            doc["buffers"] = [{"uri": external_bin, "byteLength": len(self.bin)}]
        else:
            doc["buffers"] = [{"uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode(),
                               "byteLength": len(self.bin)}]
        with open(os.path.join(OUT, path), "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")

    def write_glb(self, path):
        doc = json.loads(json.dumps(self.doc))
        if not doc["extensionsUsed"]:
            del doc["extensionsUsed"]
        doc["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(doc).encode()
        js += b" " * ((4 - len(js) % 4) % 4)
        binary = bytes(self.bin) + b"\0" * ((4 - len(self.bin) % 4) % 4)
        total = 12 + 8 + len(js) + 8 + len(binary)
        with open(os.path.join(OUT, path), "wb") as f:
            f.write(struct.pack("<III", 0x46546C67, 2, total))
            f.write(struct.pack("<II", len(js), 0x4E4F534A) + js)
            f.write(struct.pack("<II", len(binary), 0x004E4942) + binary)


def look_at_quaternion(eye, target, up=(0, 1, 0)):
    """Rotation taking the camera's -Z to (target - eye) with +Y near `up`, as a glTF quaternion."""
    f = [t - e for t, e in zip(target, eye)]
    fl = math.sqrt(sum(c * c for c in f)); f = [c / fl for c in f]
    r = [f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]]
    rl = math.sqrt(sum(c * c for c in r)); r = [c / rl for c in r]
    u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]]
    # Columns of the rotation matrix: x = r, y = u, z = -f.
    m = [[r[0], u[0], -f[0]], [r[1], u[1], -f[1]], [r[2], u[2], -f[2]]]
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        return [(m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s]
    i = max(range(3), key=lambda k: m[k][k])
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1.0 + m[i][i] - m[j][j] - m[k][k]) * 2
    q = [0.0] * 4
    q[i] = 0.25 * s
    q[j] = (m[j][i] + m[i][j]) / s
    q[k] = (m[k][i] + m[i][k]) / s
    q[3] = (m[k][j] - m[j][k]) / s
    return q


def yrot(deg):
    a = math.radians(deg) / 2
    return [0.0, math.sin(a), 0.0, math.cos(a)]


# ---------------------------------------------------------------- scenes
def cornell():
    g = Gltf()
    white = g.material("white", (0.73, 0.73, 0.73))
    red = g.material("red", (0.65, 0.05, 0.05))
    green = g.material("green", (0.12, 0.45, 0.15))
    # The lamp panel is the room's only light (an area light: soft shadows).
    lamp = g.material("lamp", (0.9, 0.9, 0.9), emissive=(1.0, 0.95, 0.85), emissive_strength=40.0)
    h, s = 5.5, 2.75
    room = g.mesh("room", [
        (quad([(-s, 0, s), (s, 0, s), (s, 0, -s), (-s, 0, -s)], (0, 1, 0)), white),     # floor
        (quad([(-s, h, -s), (s, h, -s), (s, h, s), (-s, h, s)], (0, -1, 0)), white),    # ceiling
        (quad([(-s, 0, -s), (s, 0, -s), (s, h, -s), (-s, h, -s)], (0, 0, 1)), white),   # back
        (quad([(-s, 0, s), (-s, 0, -s), (-s, h, -s), (-s, h, s)], (1, 0, 0)), red),     # left
        (quad([(s, 0, -s), (s, 0, s), (s, h, s), (s, h, -s)], (-1, 0, 0)), green),      # right
    ])
    panel = g.mesh("lamp-panel", [(quad([(-0.6, h - 0.01, -0.5), (0.6, h - 0.01, -0.5), (0.6, h - 0.01, 0.5),
                                         (-0.6, h - 0.01, 0.5)], (0, -1, 0)), lamp)])
    cube = g.mesh("box", [(box(), white)])
    g.node("room", mesh=room)
    g.node("lamp-panel", mesh=panel)
    g.node("tall-box", mesh=cube, translation=[-0.9, 1.65, -0.8], rotation=yrot(18), scale=[1.6, 3.3, 1.6])
    g.node("short-box", mesh=cube, translation=[0.95, 0.825, 0.7], rotation=yrot(-17), scale=[1.6, 1.65, 1.6])
    cam = g.camera(39.3, 4 / 3)
    eye, target = (0.0, 2.75, 10.5), (0.0, 2.75, 0.0)
    g.node("camera", camera=cam, translation=list(eye), rotation=look_at_quaternion(eye, target))
    g.write_gltf("cornell-box.gltf")
    g.write_glb("cornell-box.glb")


def write_png(path, width, height, rgb_rows):
    raw = b"".join(b"\0" + bytes(row) for row in rgb_rows)
    def chunk(kind, data):
        c = struct.pack(">I", len(data)) + kind + data
        return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(os.path.join(OUT, path), "wb") as f:
        f.write(png)


def mirror_table():
    n = 64
    rows = []
    for y in range(n):
        row = []
        for x in range(n):
            c = (200, 200, 190) if ((x // 8) + (y // 8)) % 2 == 0 else (40, 45, 60)
            row += c
        rows.append(row)
    write_png("checker.png", n, n, rows)

    g = Gltf()
    checker = g.texture("checker.png")
    floor = g.material("floor", (1, 1, 1), roughness=0.9, texture=checker)
    wall = g.material("wall", (0.75, 0.72, 0.65))
    wood = g.material("wood", (0.45, 0.28, 0.15), roughness=0.6)
    mirror = g.material("mirror", (0.05, 0.05, 0.05), metallic=1.0, roughness=0.0,
                        extras={"reflectiveColor": [0.9, 0.9, 0.9]})
    frame = g.material("frame", (0.2, 0.15, 0.1))
    glass = g.material("glass", (1.0, 1.0, 1.0), roughness=0.0, ior=1.5, transmission=1.0)
    chrome = g.material("chrome", (0.8, 0.8, 0.85), metallic=1.0, roughness=0.05)

    side = g.material("side-wall", (0.55, 0.62, 0.72))
    ceiling = g.material("ceiling", (0.85, 0.85, 0.82))
    room = g.mesh("room", [
        (quad([(-5, 0, 6), (5, 0, 6), (5, 0, -3), (-5, 0, -3)], (0, 1, 0), uv_scale=6), floor),
        (quad([(-5, 0, -3), (5, 0, -3), (5, 5, -3), (-5, 5, -3)], (0, 0, 1)), wall),
        (quad([(5, 0, 6), (-5, 0, 6), (-5, 5, 6), (5, 5, 6)], (0, 0, -1)), wall),          # behind the camera
        (quad([(-5, 0, 6), (-5, 0, -3), (-5, 5, -3), (-5, 5, 6)], (1, 0, 0)), side),
        (quad([(5, 0, -3), (5, 0, 6), (5, 5, 6), (5, 5, -3)], (-1, 0, 0)), side),
        (quad([(-5, 5, -3), (5, 5, -3), (5, 5, 6), (-5, 5, 6)], (0, -1, 0)), ceiling),
    ])
    top = g.mesh("table-top", [(box(3.0, 0.1, 1.8), wood)])
    leg = g.mesh("table-leg", [(box(0.1, 0.9, 0.1), wood)])
    mirror_mesh = g.mesh("mirror", [
        (quad([(-1.5, 1.2, -2.95), (1.5, 1.2, -2.95), (1.5, 3.2, -2.95), (-1.5, 3.2, -2.95)], (0, 0, 1)), mirror),
        (moved(box(3.2, 2.2, 0.05), (0.0, 2.2, -2.99)), frame),  # frame just behind the glass
    ])
    ball = g.mesh("glass-ball", [(sphere(0.35), glass)])
    chrome_ball = g.mesh("chrome-ball", [(sphere(0.25), chrome)])
    g.node("room", mesh=room)
    table = g.node("table", translation=[0.0, 0.0, -0.5], children=[])
    tnode = g.doc["nodes"][table]
    top_i = g.node("table-top", root=False, mesh=top, translation=[0, 0.95, 0])
    tnode["children"].append(top_i)
    for i, (x, z) in enumerate([(-1.4, -0.8), (1.4, -0.8), (-1.4, 0.8), (1.4, 0.8)]):
        tnode["children"].append(g.node("leg%d" % i, root=False, mesh=leg, translation=[x, 0.45, z]))
    g.node("mirror", mesh=mirror_mesh)
    g.node("glass-ball", mesh=ball, translation=[-0.45, 1.35, -0.3])
    g.node("chrome-ball", mesh=chrome_ball, translation=[0.6, 1.25, -0.7])
    point = g.light(type="point", name="key", color=[1.0, 0.97, 0.9], intensity=22.0, range=40.0)
    g.node("key-light", translation=[2.5, 4.2, 3.0], extensions={"KHR_lights_punctual": {"light": point}})
    spot = g.light(type="spot", name="spot", color=[1.0, 0.9, 0.7], intensity=40.0,
                   spot={"innerConeAngle": 0.25, "outerConeAngle": 0.45})
    eye_s, tgt_s = (-3.0, 5.0, 2.5), (-0.45, 1.0, -0.5)
    g.node("spot-light", translation=list(eye_s), rotation=look_at_quaternion(eye_s, tgt_s),
           extensions={"KHR_lights_punctual": {"light": spot}})
    sun = g.light(type="directional", name="sky", color=[0.55, 0.6, 0.75], intensity=0.35)
    g.node("sky-light", rotation=look_at_quaternion((0, 0, 0), (0.3, -1.0, -0.4)),
           extensions={"KHR_lights_punctual": {"light": sun}})
    cam = g.camera(45.0, 4 / 3)
    eye, target = (0.8, 2.3, 4.6), (0.0, 1.4, -0.8)
    g.node("camera", camera=cam, translation=list(eye), rotation=look_at_quaternion(eye, target))
    g.write_gltf("mirror-table.gltf", external_bin="mirror-table.bin")


def still_life():
    lines = ["# rayme still life: OBJ + MTL, polygons, no normals, no lights", "mtllib still-life.mtl"]
    verts = []

    def v(p):
        verts.append(p)
        lines.append("v %.6f %.6f %.6f" % p)
        return len(verts)

    lines.append("o floor")
    lines.append("usemtl floor")
    a = [v(p) for p in [(-4, 0, 4), (4, 0, 4), (4, 0, -4), (-4, 0, -4)]]
    lines.append("f %d %d %d %d" % tuple(a))  # a quad: triangulated by the loader

    lines.append("o shiny-cube")
    lines.append("usemtl shiny")
    c = [v((x * 0.6 - 1.3, y * 1.2, z * 0.6 - 0.4)) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    for f in [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]:
        lines.append("f " + " ".join(str(c[i]) for i in f))

    lines.append("o glass-ball")
    lines.append("usemtl glass")
    pos, _, _, idx = sphere(0.55, rings=12, segments=24)
    base = len(verts)
    for p in pos:
        v((p[0] + 0.4, p[1] + 0.55, p[2] + 0.6))
    for i in range(0, len(idx), 3):
        lines.append("f %d %d %d" % (base + idx[i] + 1, base + idx[i + 1] + 1, base + idx[i + 2] + 1))

    lines.append("o pyramid")
    lines.append("usemtl clay")
    p = [v(q) for q in [(1.2, 0, -1.4), (2.4, 0, -1.4), (2.4, 0, -0.2), (1.2, 0, -0.2), (1.8, 1.3, -0.8)]]
    lines.append("f %d %d %d %d" % (p[3], p[2], p[1], p[0]))
    for i in range(4):
        lines.append("f %d %d %d" % (p[i], p[(i + 1) % 4], p[4]))
    lines.append("l %d %d" % (p[0], p[4]))  # a line element: skipped and counted
    with open(os.path.join(OUT, "still-life.obj"), "w") as f:
        f.write("\n".join(lines) + "\n")
    mtl = """# rayme still life materials
newmtl floor
Ka 0.2 0.2 0.2
Kd 0.55 0.55 0.5
Ks 0 0 0
Ns 0

newmtl shiny
Ka 0.1 0.02 0.02
Kd 0.6 0.1 0.1
Ks 0.9 0.9 0.9
Ns 900
illum 3

newmtl glass
Ka 0 0 0
Kd 0.05 0.05 0.05
Ks 0.9 0.9 0.9
Ns 1000
d 0.3
Ni 1.5
illum 6

newmtl clay
Ka 0.2 0.15 0.1
Kd 0.7 0.5 0.3
Ks 0.1 0.1 0.1
Ns 20
"""
    with open(os.path.join(OUT, "still-life.mtl"), "w") as f:
        f.write(mtl)
    settings = {
        "ambient": [0.15, 0.15, 0.17],
        "camera": {"eye": [3.2, 3.0, 5.2], "target": [0.3, 0.4, -0.3], "up": [0, 1, 0], "vfov_deg": 40},
        "lights": [
            {"type": "point", "name": "key", "position": [3.0, 5.0, 3.0], "color": [0.9, 0.85, 0.8],
             "attenuation": [1.0, 0.0, 0.01]},
            {"type": "spot", "name": "rim", "position": [-3.5, 4.0, -2.5], "direction": [3.5, -4.0, 2.5],
             "cutoff_deg": 25, "exponent": 6, "color": [0.5, 0.55, 0.7]},
            {"type": "directional", "name": "fill", "direction": [0.2, -1.0, -0.3], "diffuse": [0.15, 0.15, 0.2],
             "specular": [0, 0, 0]},
        ],
    }
    with open(os.path.join(OUT, "still-life.rayme.json"), "w") as f:
        json.dump(settings, f, indent=1)
        f.write("\n")


def interior():
    """A room lit as architecture is: sun and sky through a window, a ceiling lamp (an area
    light), a glossy floor and a mirror; no flat ambient (interior.rayme.json)."""
    g = Gltf()
    plaster = g.material("plaster", (0.8, 0.78, 0.74), roughness=0.9)
    floor = g.material("floor", (0.42, 0.27, 0.15), roughness=0.3)
    lamp = g.material("lamp", (0.9, 0.9, 0.9), emissive=(1.0, 0.9, 0.75), emissive_strength=30.0)
    mirror = g.material("mirror", (0.95, 0.95, 0.95), metallic=1.0, roughness=0.0)
    frame = g.material("frame", (0.15, 0.12, 0.1), roughness=0.5)
    steel = g.material("steel", (0.75, 0.75, 0.78), metallic=1.0, roughness=0.25)
    cloth = g.material("cloth", (0.2, 0.35, 0.55), roughness=1.0)
    x0, x1, y1, z0, z1 = -3.0, 3.0, 3.0, -4.0, 2.0
    # The window in the left wall: z from -2.8 to -0.8, y from 0.9 to 2.4.
    wz0, wz1, wy0, wy1 = -2.8, -0.8, 0.9, 2.4
    left = [
        quad([(x0, 0, z1), (x0, 0, z0), (x0, wy0, z0), (x0, wy0, z1)], (1, 0, 0)),        # below
        quad([(x0, wy1, z1), (x0, wy1, z0), (x0, y1, z0), (x0, y1, z1)], (1, 0, 0)),      # above
        quad([(x0, wy0, z1), (x0, wy0, wz1), (x0, wy1, wz1), (x0, wy1, z1)], (1, 0, 0)),  # front of it
        quad([(x0, wy0, wz0), (x0, wy0, z0), (x0, wy1, z0), (x0, wy1, wz0)], (1, 0, 0)),  # behind it
    ]
    # The window's reveals (the wall's thickness, 0.2).
    t = 0.2
    reveals = [
        quad([(x0 - t, wy0, wz0), (x0, wy0, wz0), (x0, wy0, wz1), (x0 - t, wy0, wz1)], (0, 1, 0)),
        quad([(x0 - t, wy1, wz1), (x0, wy1, wz1), (x0, wy1, wz0), (x0 - t, wy1, wz0)], (0, -1, 0)),
        quad([(x0 - t, wy0, wz0), (x0 - t, wy1, wz0), (x0, wy1, wz0), (x0, wy0, wz0)], (0, 0, 1)),
        quad([(x0, wy0, wz1), (x0, wy1, wz1), (x0 - t, wy1, wz1), (x0 - t, wy0, wz1)], (0, 0, -1)),
    ]
    room = g.mesh("room", [(p, plaster) for p in left + reveals] + [
        (quad([(x0, 0, z1), (x1, 0, z1), (x1, 0, z0), (x0, 0, z0)], (0, 1, 0), uv_scale=4), floor),
        (quad([(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)], (0, -1, 0)), plaster),   # ceiling
        (quad([(x0, 0, z0), (x1, 0, z0), (x1, y1, z0), (x0, y1, z0)], (0, 0, 1)), plaster),      # back
        (quad([(x1, 0, z1), (x0, 0, z1), (x0, y1, z1), (x1, y1, z1)], (0, 0, -1)), plaster),     # behind the camera
        (quad([(x1, 0, z0), (x1, 0, z1), (x1, y1, z1), (x1, y1, z0)], (-1, 0, 0)), plaster),     # right
    ])
    panel = g.mesh("lamp-panel", [(quad([(-0.5, y1 - 0.01, -1.8), (0.5, y1 - 0.01, -1.8), (0.5, y1 - 0.01, -1.2),
                                         (-0.5, y1 - 0.01, -1.2)], (0, -1, 0)), lamp)])
    # On the back wall, right of the ottoman: it shows the window and the lamp.
    mirror_mesh = g.mesh("mirror", [
        (quad([(0.9, 0.7, z0 + 0.03), (2.5, 0.7, z0 + 0.03), (2.5, 2.3, z0 + 0.03), (0.9, 2.3, z0 + 0.03)],
              (0, 0, 1)), mirror),
        (moved(box(1.7, 1.7, 0.02), (1.7, 1.5, z0 + 0.01)), frame),  # just behind the glass
    ])
    cube = g.mesh("box", [(box(), cloth)])
    ball = g.mesh("steel-ball", [(sphere(0.35), steel)])
    g.node("room", mesh=room)
    g.node("lamp-panel", mesh=panel)
    g.node("mirror", mesh=mirror_mesh)
    g.node("ottoman", mesh=cube, translation=[-0.6, 0.3, -2.0], rotation=yrot(25), scale=[1.2, 0.6, 0.8])
    g.node("steel-ball", mesh=ball, translation=[0.6, 0.35, -1.4])
    sun = g.light(type="directional", name="sun", color=[1.0, 0.93, 0.8], intensity=3.0,
                  extras={"angular_diameter_deg": 0.53})
    g.node("sun", rotation=look_at_quaternion((0, 0, 0), (0.75, -0.55, -0.25)),
           extensions={"KHR_lights_punctual": {"light": sun}})
    cam = g.camera(55.0, 4 / 3)
    eye, target = (2.2, 1.6, 1.5), (-0.6, 1.1, -2.4)
    g.node("camera", camera=cam, translation=list(eye), rotation=look_at_quaternion(eye, target))
    g.write_gltf("interior.gltf")
    with open(os.path.join(OUT, "interior.rayme.json"), "w") as f:
        json.dump({"ambient": [0.0, 0.0, 0.0], "sky": [0.45, 0.55, 0.75]}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    cornell()
    mirror_table()
    still_life()
    interior()
    print("wrote scenes to", os.path.normpath(OUT))
