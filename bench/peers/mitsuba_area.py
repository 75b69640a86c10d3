#!/usr/bin/env python3
"""rayme's emissive area light against Mitsuba 3's `direct` integrator with an `area` emitter.

The scene (written here, OBJ for both): a Lambert floor (albedo 0.8), a 48-sided disc lamp of
radiance (3, 2, 1) at height 2 facing down, and a grey square halfway up that casts a soft
shadow; a camera below the lamp's height looking at the floor. Mitsuba renders the reference at
1024 spp (scalar_rgb: its llvm variant's area emitter needs an LLVM newer than Debian 12's); then
rayme at 1, 4, 16, 64 spp with one light sample each (so a sample is a camera ray and one
emitter sample, as Mitsuba's is), and at its defaults (adaptive AA, 4 light samples a hit). Reports
the relative RMSE (RMS error / mean of the reference) after one linear fit of rayme's image to
Mitsuba's, the fitted scale (1 when the units agree), and the error's slope against samples per
pixel (−0.5 is 1/√N). Installs nothing; skips without the `mitsuba` package.
Usage: bench/peers/mitsuba_area.py [RAYME_BINARY]"""
import math
import os
import subprocess
import sys
import tempfile

WIDTH, HEIGHT = 160, 120
REFERENCE_SPP = 1024
RADIUS, HEIGHT_LAMP, SIDES = 1.0, 2.0, 48
RADIANCE = (3.0, 2.0, 1.0)
EYE, TARGET, VFOV = (0.0, 1.6, 4.5), (0.0, 0.0, 0.0), 45.0


def write_scene(d):
    """OBJ files: one for rayme (with its MTL and settings file), one per shape for Mitsuba."""
    floor = [(-10, 0, 10), (10, 0, 10), (10, 0, -10), (-10, 0, -10)]  # counter-clockwise from above
    lamp_centre = (0.0, HEIGHT_LAMP, 0.0)
    rim = [(RADIUS * math.cos(a), HEIGHT_LAMP, RADIUS * math.sin(a))
           for a in (i * 2 * math.pi / SIDES for i in range(SIDES))]
    # Counter-clockwise seen from below: the front faces down.
    lamp_tris = [(lamp_centre, rim[i], rim[(i + 1) % SIDES]) for i in range(SIDES)]
    h = 0.3
    square = [(-h, 1.0, -h), (h, 1.0, -h), (h, 1.0, h), (-h, 1.0, h)]  # faces down
    shapes = {"floor": [floor], "lamp": lamp_tris, "occluder": [square]}

    def obj_text(parts, with_materials):
        lines, count = [], 0
        if with_materials:
            lines.append("mtllib scene.mtl")
        for name, faces in parts:
            if with_materials:
                lines.append(f"usemtl {name}")
            for face in faces:
                for v in face:
                    lines.append("v %.6f %.6f %.6f" % v)
                lines.append("f " + " ".join(str(count + k + 1) for k in range(len(face))))
                count += len(face)
        return "\n".join(lines) + "\n"

    with open(os.path.join(d, "scene.obj"), "w") as f:
        f.write(obj_text(list(shapes.items()), True))
    with open(os.path.join(d, "scene.mtl"), "w") as f:
        f.write("newmtl floor\nKa 0 0 0\nKd 0.8 0.8 0.8\nKs 0 0 0\n"
                "newmtl lamp\nKa 0 0 0\nKd 0 0 0\nKs 0 0 0\nKe %g %g %g\n"
                "newmtl occluder\nKa 0 0 0\nKd 0.5 0.5 0.5\nKs 0 0 0\n" % RADIANCE)
    with open(os.path.join(d, "scene.rayme.json"), "w") as f:
        f.write('{"ambient": [0, 0, 0], "camera": {"eye": %s, "target": %s, "up": [0, 1, 0], "vfov_deg": %g}}\n'
                % (list(EYE), list(TARGET), VFOV))
    for name, faces in shapes.items():
        with open(os.path.join(d, f"{name}.obj"), "w") as f:
            f.write(obj_text([(name, faces)], False))


def mitsuba_scene(mi, d, spp):
    def look_at():
        try:
            return mi.ScalarTransform4f.look_at(origin=EYE, target=TARGET, up=(0, 1, 0))
        except TypeError:
            return mi.ScalarTransform4f().look_at(origin=EYE, target=TARGET, up=(0, 1, 0))
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {"type": "perspective", "fov": VFOV, "fov_axis": "y", "to_world": look_at(),
                   "film": {"type": "hdrfilm", "width": WIDTH, "height": HEIGHT, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": spp}},
        "floor": {"type": "obj", "filename": os.path.join(d, "floor.obj"),
                  "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}}},
        "occluder": {"type": "obj", "filename": os.path.join(d, "occluder.obj"),
                     "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse",
                              "reflectance": {"type": "rgb", "value": [0.5, 0.5, 0.5]}}}},
        "lamp": {"type": "obj", "filename": os.path.join(d, "lamp.obj"),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0, 0, 0]}},
                 "emitter": {"type": "area", "radiance": {"type": "rgb", "value": list(RADIANCE)}}},
    })


def compare(np, ours, reference):
    """(relative RMSE after fitting ours × a to the reference, a)."""
    a = float((ours * reference).sum() / max((ours * ours).sum(), 1e-30))
    rmse = float(np.sqrt(((a * ours - reference) ** 2).mean()))
    return rmse / float(reference.mean()), a


def setup(script):
    """(mitsuba in its scalar_rgb variant, numpy, the rayme binary: the first argument, else the
    release build) for `script`; None, after saying it is skipped, without the packages."""
    try:
        import mitsuba as mi
        import numpy as np
    except ImportError:
        print(f"{script}: skipped: the mitsuba (and numpy) Python packages are not installed")
        return None
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    rayme = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "target", "release", "rayme")
    mi.set_variant("scalar_rgb")
    return mi, np, rayme


def main():
    peers = setup("mitsuba_area")
    if peers is None:
        return 0
    mi, np, rayme = peers
    with tempfile.TemporaryDirectory() as d:
        write_scene(d)
        import time
        start = time.perf_counter()
        reference = np.array(mi.render(mitsuba_scene(mi, d, REFERENCE_SPP)))[:, :, :3]
        print(f"mitsuba {mi.__version__} scalar_rgb reference: {REFERENCE_SPP} spp in {time.perf_counter() - start:.1f} s")

        def ours(args):
            out = os.path.join(d, "ours.exr")
            subprocess.run([rayme, "render", os.path.join(d, "scene.obj"), "-o", out, "-q", "--width", str(WIDTH),
                            "--height", str(HEIGHT), "--background", "0,0,0"] + args, check=True)
            return np.array(mi.Bitmap(out))[:, :, :3]

        errors = []
        for spp in (1, 4, 16, 64):
            rel, a = compare(np, ours(["--spp", str(spp), "--light-samples", "1"]), reference)
            errors.append((spp, rel))
            print(f"rayme --spp {spp:3d} --light-samples 1: relative RMSE {rel:.4f}, fitted scale {a:.4f}")
        rel, a = compare(np, ours([]), reference)
        print(f"rayme defaults (adaptive AA, 4 light samples a hit): relative RMSE {rel:.4f}, fitted scale {a:.4f}")
        (n0, e0), (n1, e1) = errors[0], errors[-1]
        print(f"error slope against spp: {math.log(e1 / e0) / math.log(n1 / n0):.2f} (1/sqrt(N) is -0.50)")
        mitsuba_16 = np.array(mi.render(mitsuba_scene(mi, d, 16), seed=1))[:, :, :3]
        rel, _ = compare(np, mitsuba_16, reference)
        print(f"mitsuba at 16 spp against its own reference: relative RMSE {rel:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
