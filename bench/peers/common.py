"""Shared by the peer benchmarks: the monastery OBJ (positions and faces only) and its view."""
import json
import math
import os
import pathlib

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
