#!/usr/bin/env python3
"""Scale test: N copies of the monastery as glTF nodes sharing one mesh (instanced), and the
same N copies as N distinct meshes (distinct: rayme loads, normals and builds each copy), on
a square grid. Renders each with `rayme render --stats-json` and reports peak memory (max RSS)
and time. Writes the scenes to target/scale/.
Usage: bench/peers/scale-instances.py [N[d][c][l][m][s] ...]
  N: N instances; d: N distinct copies instead; c: with --compact-bvh; l: with
  --build-quality low; m: with --build-quality medium (without l or m, rayme chooses: at
  1280x720 the 100 distinct copies get a low-quality compact BVH); s: with
  --gltf-smooth-normals (the file has no normals: glTF's rule makes them flat, so by default
  none are generated). E.g. 100dcl.
  (default: 1 10 100 1d 10d 100d 100dm 100dc 100dl 100dcl 100ds)"""
import json, os, pathlib, resource, subprocess, sys, struct, time
import common  # beside this script

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent

def write_scene(path, verts, tris, n, flatten):
    blob = b"".join(struct.pack("<3f", *v) for v in verts) + b"".join(struct.pack("<3I", *t) for t in tris)
    vbytes = 12 * len(verts)
    lo = [min(v[k] for v in verts) for k in range(3)]; hi = [max(v[k] for v in verts) for k in range(3)]
    side = max(1, round(n ** 0.5)); step = 1.05 * max(hi[0] - lo[0], hi[2] - lo[2])
    meshes = n if flatten else 1
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": path.with_suffix(".bin").name, "byteLength": len(blob)}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": vbytes, "target": 34962},
                           {"buffer": 0, "byteOffset": vbytes, "byteLength": len(blob) - vbytes, "target": 34963}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(verts), "type": "VEC3", "min": lo, "max": hi},
                         {"bufferView": 1, "componentType": 5125, "count": 3 * len(tris), "type": "SCALAR"}],
           "materials": [{"name": "stone", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.78, 0.72, 1], "metallicFactor": 0}}],
           "meshes": [{"name": f"monastery-{m}", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}
                      for m in range(meshes)],
           "nodes": [{"mesh": i if flatten else 0, "translation": [(i % side) * step, 0, (i // side) * step]} for i in range(n)],
           "scenes": [{"nodes": list(range(n))}], "scene": 0}
    path.with_suffix(".bin").write_bytes(blob)
    path.write_text(json.dumps(doc))

def main():
    if not common.scene_present():
        print(f"scale: skipped: {common.OBJ} not present"); return 0
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    rayme = ROOT / "target" / "release" / "rayme"
    out = ROOT / "target" / "scale"; out.mkdir(parents=True, exist_ok=True)
    verts, tris = common.read_obj()
    specs = sys.argv[1:] or ["1", "10", "100", "1d", "10d", "100d", "100dm", "100dc", "100dl", "100dcl", "100ds"]
    runs = [(int(c.rstrip("dclms")), *(f in c.lstrip("0123456789") for f in "dclms")) for c in specs]
    print("| copies | layout | triangles | load s | build s | render s | peak RSS MiB |\n|---|---|---|---|---|---|---|")
    for n, flatten, compact, low, medium, smooth in runs:
        name = f"monastery-{n}{'-distinct' if flatten else ''}"
        flags = [f for f, on in (("--compact-bvh", compact), ("--build-quality low", low),
                                 ("--build-quality medium", medium), ("--gltf-smooth-normals", smooth)) if on]
        options = " ".join(flags).split()
        layout = ", ".join(["distinct" if flatten else "instanced"] + flags)
        scene = out / f"{name}.gltf"
        write_scene(scene, verts, tris, n, flatten)
        stats = out / f"{name}.json"
        # Each render in its own child, so its peak RSS is its own (ru_maxrss of the waited child).
        pid = os.fork()
        if pid == 0:
            os.execv(str(rayme), [str(rayme), "render", str(scene), "-o", str(out / f"{name}.png"), "--width", "1280",
                                  "--height", "720", "--point-light", "0,2000,0", "--stats-json", str(stats), "-q"]
                     + options)
        _, status, usage = os.wait4(pid, 0)
        if status != 0:
            print(f"| {n} | {layout} | render failed ({status}) |"); continue
        s = json.loads(stats.read_text())
        print(f"| {n} | {layout} | {n * len(tris)} | {s['load_s']:.2f} | {s['build_s']:.2f} | "
              f"{s['render_s']:.2f} | {usage.ru_maxrss / 1024:.0f} |")
    return 0

if __name__ == "__main__":
    sys.exit(main())
