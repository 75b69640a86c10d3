"""Shared by the peer benchmarks: the monastery OBJ (positions and faces only) and its view."""
import json
import math
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = pathlib.Path(os.environ.get("RAYME_SHARED_DIR", ROOT.parent / "shared"))
OBJ = SHARED / "scenes" / "samurai_monastry.obj"
VIEW = SHARED / "scenes" / "monastery-view.json"
WIDTH, HEIGHT = 1920, 1080


def scene_present():
    return OBJ.is_file() and VIEW.is_file()


def view():
    v = json.loads(VIEW.read_text())
    return v["eye"], v["target"], v.get("up", [0, 1, 0]), v.get("vfov_deg", 50.0), v["light"]


def horizontal_fov(vfov_deg):
    return math.degrees(2 * math.atan(math.tan(math.radians(vfov_deg) / 2) * WIDTH / HEIGHT))


def read_obj():
    """Positions and triangles (polygons fanned, faces with < 3 vertices skipped), as rayme reads them."""
    verts, tris = [], []
    with open(OBJ, "r", errors="replace") as f:
        for line in f:
            if line.startswith("v "):
                x, y, z = line.split()[1:4]
                verts.append((float(x), float(y), float(z)))
            elif line.startswith("f "):
                idx = []
                for tok in line.split()[1:]:
                    i = int(tok.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                for k in range(1, len(idx) - 1):
                    tris.append((idx[0], idx[k], idx[k + 1]))
    return verts, tris


def write_ply_with_normals(path):
    """The monastery as a binary PLY with area-weighted vertex normals (a vertex whose faces are
    all degenerate gets +Y), so that a peer loads normals instead of computing them. Written once
    and reused while newer than the OBJ. Returns the path."""
    import numpy as np
    path = pathlib.Path(path)
    if path.is_file() and path.stat().st_mtime > OBJ.stat().st_mtime:
        return path
    verts, tris = read_obj()
    p = np.asarray(verts, dtype=np.float64)
    t = np.asarray(tris, dtype=np.int64)
    face = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    n = np.zeros_like(p)
    for k in range(3):
        np.add.at(n, t[:, k], face)
    length = np.linalg.norm(n, axis=1)
    n[length == 0] = (0.0, 1.0, 0.0)
    n /= np.maximum(length, 1e-300)[:, None] * (length > 0)[:, None] + (length == 0)[:, None]
    vertex = np.empty(len(p), dtype=[(c, "<f4") for c in ("x", "y", "z", "nx", "ny", "nz")])
    for i, c in enumerate("xyz"):
        vertex[c] = p[:, i]
        vertex["n" + c] = n[:, i]
    faces = np.empty(len(t), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"] = 3
    faces["i"] = t
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f:
        f.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {len(p)}\n"
                 + "".join(f"property float {c}\n" for c in ("x", "y", "z", "nx", "ny", "nz"))
                 + f"element face {len(t)}\nproperty list uchar int vertex_indices\nend_header\n").encode())
        f.write(vertex.tobytes())
        f.write(faces.tobytes())
    return path


# Where the peer scripts write what they generate; the monastery with vertex normals for Mitsuba.
PEERS_OUT = ROOT / "target" / "peers"
MONASTERY_PLY = PEERS_OUT / "monastery-normals.ply"


def look_at(mi, eye, target, up):
    """The camera transform (a static method before Mitsuba 3.6, a method of an instance after)."""
    try:
        return mi.ScalarTransform4f.look_at(origin=eye, target=target, up=up)
    except TypeError:
        return mi.ScalarTransform4f().look_at(origin=eye, target=target, up=up)


def mitsuba_variant_works(script, variant):
    """Whether Mitsuba's `variant` renders `script`'s scene, tried in a child process that runs
    `script --probe VARIANT` (Dr.Jit's LLVM backend aborts the process on intrinsics Debian 12's
    LLVM 15 cannot compile)."""
    probe = [sys.executable, str(script), "--probe", variant]
    ok = subprocess.run(probe, capture_output=True).returncode == 0
    if not ok:
        print(f"mitsuba: variant {variant} does not render this scene here")
    return ok


def relative_error(np, image, reference):
    """Relative RMSE of `image` after the scale that fits it best to `reference`."""
    scale = (image * reference).sum() / (image * image).sum()
    return float(np.sqrt(((scale * image - reference) ** 2).mean()) / np.sqrt((reference ** 2).mean()))


def timed_mitsuba_render(mi, dr, np, scene, spp, seed, runs):
    """Mitsuba's render of `scene` (its linear RGB) and the median of `runs` timed renders, each
    waited for to the end (evaluated and synchronised)."""
    import statistics
    import time
    times, image = [], None
    for _ in range(runs):
        start = time.perf_counter()
        image = mi.render(scene, spp=spp, seed=seed)
        dr.eval(image)
        dr.sync_thread()
        times.append(time.perf_counter() - start)
    return np.array(image)[:, :, :3], statistics.median(times)
