#!/usr/bin/env python3
"""POV-Ray 3.7 on the monastery with reflection 0.3 on every surface and max trace level 5,
1920x1080, no anti-aliasing, 2 threads (+WT2): the mesh as mesh2, the shared view and light.
Prints POV-Ray's own trace time (parsing and the BVH build are reported separately).
Installs nothing: needs `povray` on PATH (Debian: apt-get install povray); skips otherwise."""
import re
import shutil
import subprocess
import sys
import tempfile
import time

import common


def main():
    exe = shutil.which("povray")
    if exe is None:
        print("povray: skipped: povray is not installed (Debian: apt-get install povray)")
        return 0
    if not common.scene_present():
        print(f"povray: skipped: {common.OBJ} or {common.VIEW} not present")
        return 0
    eye, target, up, vfov, light = common.view()
    verts, tris = common.read_obj()
    # POV-Ray is left-handed: mirror z to keep the image the same way round.
    flip = lambda p: f"<{p[0]},{p[1]},{-p[2]}>"
    with tempfile.TemporaryDirectory() as d:
        pov = f"{d}/monastery.pov"
        with open(pov, "w") as f:
            f.write("#version 3.7;\nglobal_settings { assumed_gamma 1.0 max_trace_level 5 }\n")
            f.write(f"camera {{ perspective location {flip(eye)} look_at {flip(target)} sky {flip(up)}\n"
                    f"  right x*{common.WIDTH}/{common.HEIGHT} angle {common.horizontal_fov(vfov)} }}\n")
            f.write(f"light_source {{ {flip(light)} color rgb 1 }}\nbackground {{ rgb <0.05,0.05,0.08> }}\n")
            f.write("mesh2 {\n vertex_vectors { %d,\n" % len(verts))
            f.write(",\n".join(flip(v) for v in verts))
            f.write("\n }\n face_indices { %d,\n" % len(tris))
            f.write(",\n".join(f"<{a},{b},{c}>" for a, b, c in tris))
            f.write("\n }\n texture { pigment { rgb 0.8 } finish { ambient 0.2 diffuse 0.8 reflection 0.3 } }\n}\n")
        cmd = [exe, f"+I{pov}", f"+O{d}/out.png", f"+W{common.WIDTH}", f"+H{common.HEIGHT}", "-A", "+WT2", "-D", "-V"]
        start = time.time()
        run = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.time() - start
        log = run.stdout + run.stderr
        if run.returncode != 0:
            print(f"povray: failed (exit {run.returncode}):\n{log[-2000:]}")
            return 1
        m = re.search(r"Trace Time:\s+(\d+) hours?\s+(\d+) minutes?\s+(\d+) seconds? \(([\d.]+) seconds\)", log)
        trace = float(m.group(4)) if m else float("nan")
        m = re.search(r"Parse Time:.*?\(([\d.]+) seconds\)", log)
        parse = float(m.group(1)) if m else float("nan")
        print(f"povray: trace {trace:.3f} s, parse {parse:.3f} s, wall {wall:.3f} s")
        if len(sys.argv) > 1:
            shutil.copy(f"{d}/out.png", sys.argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
