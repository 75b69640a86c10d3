#!/usr/bin/env python3
"""rayme's environment map and thin-lens camera against Mitsuba 3's `direct` integrator with an
`envmap` emitter and a `thinlens` sensor.

Two scenes, both OBJ, both with the floor (Lambert, albedo 0.8) and the grey square of
mitsuba_area.py:
- envmap: no other light than a 128x64 equirectangular map written here (a blue sky brighter
  towards the zenith, a small bright sun 25 degrees up whose light casts the square's shadow
  towards the camera, a dark ground), for rayme's `--environment` and Mitsuba's `envmap`.
  rayme's map puts -Z at its middle column, Mitsuba's at its left edge: the two read the same
  file half a turn apart, so rayme is given `--environment-rotate 180`; as a control, rayme's
  converged image with the map a quarter turn off is measured too (the error must be larger).
  The camera looks down at the floor, so no camera ray sees the map.
- lens: mitsuba_area.py's disc lamp over the floor and the square, seen through a thin lens of
  radius 0.2 focused on the plane through the floor point (0, 0, 2.5), in front of the square
  (`--aperture`, `--focus-distance`; Mitsuba's `aperture_radius`, `focus_distance`): the square
  and the far floor are blurred; as a control, rayme's converged image through a pinhole is
  measured too.

Mitsuba renders each reference at 1024 spp (scalar_rgb: its llvm variant's area emitter needs an
LLVM newer than Debian 12's; the envmap scene uses the same variant), then rayme at 1, 4, 16 and 64
spp with one light sample each (a sample is a camera ray, a lens point and one emitter sample, as
Mitsuba's is), and at 1024 spp to check that the two converged images agree. Reports the relative
RMSE (RMS error / mean of the reference) after one linear fit of rayme's image to Mitsuba's, the
fitted scale (1 when the units agree), the error's slope against samples per pixel (-0.5 is
1/sqrt(N)) and Mitsuba's own error at 16 spp. Installs nothing; skips without the `mitsuba`
package.
Usage: bench/peers/mitsuba_envmap_lens.py [RAYME_BINARY]"""
import math
import os
import subprocess
import sys
import tempfile
import time

import mitsuba_area as area  # beside this script: the floor, the square, the lamp, the fit

WIDTH, HEIGHT = area.WIDTH, area.HEIGHT
REFERENCE_SPP = 1024
SPPS = (1, 4, 16, 64)
# The envmap scene's camera: looking down, so every camera ray meets the floor.
ENV_EYE, ENV_TARGET = (0.0, 3.0, 4.0), (0.0, 0.0, 0.0)
ENV_SIZE = (128, 64)
SUN_ELEVATION_DEG, SUN_AZIMUTH_DEG, SUN_RADIUS_DEG = 25.0, 20.0, 4.0
SUN_RADIANCE = (150.0, 140.0, 120.0)
APERTURE = 0.2
# The lens's focal plane goes through this point of the floor, nearer than the square.
FOCUS_POINT = (0.0, 0.0, 2.5)
# What each case's control render leaves out: its error must be larger than the case's own.
CONTROLS = {"envmap": "with the map a quarter turn off", "lens": "through a pinhole (no lens)"}


def environment(np):
    """The map as rows of RGB, row 0 at the zenith, column u at azimuth 2*pi*u in Mitsuba's
    convention (direction (sin(phi) sin(theta), cos(theta), -cos(phi) sin(theta)))."""
    w, h = ENV_SIZE
    sun_theta = math.radians(90.0 - SUN_ELEVATION_DEG)
    sun_phi = math.radians(SUN_AZIMUTH_DEG)
    sun = np.array([math.sin(sun_phi) * math.sin(sun_theta), math.cos(sun_theta),
                    -math.cos(sun_phi) * math.sin(sun_theta)])
    img = np.zeros((h, w, 3), dtype=np.float32)
    for row in range(h):
        theta = (row + 0.5) / h * math.pi
        for col in range(w):
            phi = (col + 0.5) / w * 2 * math.pi
            d = np.array([math.sin(phi) * math.sin(theta), math.cos(theta), -math.cos(phi) * math.sin(theta)])
            if d[1] > 0:
                up = d[1]
                img[row, col] = (0.25 + 0.35 * up, 0.35 + 0.4 * up, 0.6 + 0.5 * up)
            else:
                img[row, col] = (0.05, 0.045, 0.04)
            if math.degrees(math.acos(max(-1.0, min(1.0, float(d @ sun))))) < SUN_RADIUS_DEG:
                img[row, col] = SUN_RADIANCE
    return img


def write_scenes(mi, np, d):
    """mitsuba_area's files, plus the envmap scene's OBJ (floor and square) and the map."""
    area.write_scene(d)
    with open(os.path.join(d, "floor.obj")) as f:
        floor = f.read()
    with open(os.path.join(d, "occluder.obj")) as f:
        square = f.read()
    floor_vertices = sum(1 for line in floor.splitlines() if line.startswith("v "))

    def shifted(face_line, by):
        return "f " + " ".join(str(int(i) + by) for i in face_line.split()[1:])
    lines = ["mtllib scene.mtl", "usemtl floor"] + floor.splitlines() + ["usemtl occluder"]
    for line in square.splitlines():
        lines.append(shifted(line, floor_vertices) if line.startswith("f ") else line)
    with open(os.path.join(d, "env.obj"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(d, "env.rayme.json"), "w") as f:
        f.write('{"ambient": [0, 0, 0], "camera": {"eye": %s, "target": %s, "up": [0, 1, 0], "vfov_deg": %g}}\n'
                % (list(ENV_EYE), list(ENV_TARGET), area.VFOV))
    mi.Bitmap(environment(np)).write(os.path.join(d, "sky.exr"))


def focus_distance():
    """The depth of the focus point along the lens scene's view axis."""
    axis = [t - e for t, e in zip(area.TARGET, area.EYE)]
    norm = math.sqrt(sum(a * a for a in axis))
    return sum((c - e) * a for c, e, a in zip(FOCUS_POINT, area.EYE, axis)) / norm


def look_at(mi, eye, target):
    try:
        return mi.ScalarTransform4f.look_at(origin=eye, target=target, up=(0, 1, 0))
    except TypeError:
        return mi.ScalarTransform4f().look_at(origin=eye, target=target, up=(0, 1, 0))


def env_scene(mi, d, spp):
    grey = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.5, 0.5, 0.5]}}
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {"type": "perspective", "fov": area.VFOV, "fov_axis": "y", "to_world": look_at(mi, ENV_EYE, ENV_TARGET),
                   "film": {"type": "hdrfilm", "width": WIDTH, "height": HEIGHT, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": spp}},
        "floor": {"type": "obj", "filename": os.path.join(d, "floor.obj"),
                  "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}}},
        "occluder": {"type": "obj", "filename": os.path.join(d, "occluder.obj"),
                     "bsdf": {"type": "twosided", "bsdf": grey}},
        "sky": {"type": "envmap", "filename": os.path.join(d, "sky.exr")},
    })


def lens_scene(mi, d, spp):
    scene = area.mitsuba_scene(mi, d, spp)
    params = {
        "type": "thinlens", "fov": area.VFOV, "fov_axis": "y", "to_world": look_at(mi, area.EYE, area.TARGET),
        "aperture_radius": APERTURE, "focus_distance": focus_distance(),
        "film": {"type": "hdrfilm", "width": WIDTH, "height": HEIGHT, "rfilter": {"type": "box"}},
        "sampler": {"type": "independent", "sample_count": spp},
    }
    # The area scene with its pinhole replaced by the lens.
    sensor = mi.load_dict(params)
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": sensor,
        **{f"shape{i}": shape for i, shape in enumerate(scene.shapes())},
    })


def main():
    peers = area.setup("mitsuba_envmap_lens")
    if peers is None:
        return 0
    mi, np, rayme = peers
    with tempfile.TemporaryDirectory() as d:
        write_scenes(mi, np, d)
        sky = ["--environment", os.path.join(d, "sky.exr"), "--environment-rotate"]
        cases = [
            ("envmap", env_scene, "env.obj", sky + ["180"], sky + ["270"]),
            ("lens", lens_scene, "scene.obj", ["--aperture", str(APERTURE), "--focus-distance", "%.6f" % focus_distance(),
                                               "--background", "0,0,0"], ["--background", "0,0,0"]),
        ]
        for name, scene, obj, flags, control in cases:
            start = time.perf_counter()
            reference = np.array(mi.render(scene(mi, d, REFERENCE_SPP)))[:, :, :3]
            print(f"{name}: mitsuba {mi.__version__} scalar_rgb reference, {REFERENCE_SPP} spp in "
                  f"{time.perf_counter() - start:.1f} s")

            def ours(spp, given=flags):
                out = os.path.join(d, "ours.exr")
                subprocess.run([rayme, "render", os.path.join(d, obj), "-o", out, "-q", "--width", str(WIDTH),
                                "--height", str(HEIGHT), "--spp", str(spp), "--light-samples", "1"] + given, check=True)
                return np.array(mi.Bitmap(out))[:, :, :3]

            errors = []
            for spp in SPPS:
                rel, a = area.compare(np, ours(spp), reference)
                errors.append((spp, rel))
                print(f"{name}: rayme --spp {spp:3d} --light-samples 1: relative RMSE {rel:.4f}, fitted scale {a:.4f}")
            (n0, e0), (n1, e1) = errors[0], errors[-1]
            print(f"{name}: error slope against spp: {math.log(e1 / e0) / math.log(n1 / n0):.2f} (1/sqrt(N) is -0.50)")
            rel, a = area.compare(np, ours(REFERENCE_SPP), reference)
            print(f"{name}: rayme at {REFERENCE_SPP} spp against Mitsuba's reference: relative RMSE {rel:.4f}, "
                  f"fitted scale {a:.4f}")
            rel, _ = area.compare(np, ours(REFERENCE_SPP, control), reference)
            print(f"{name}: control, rayme at {REFERENCE_SPP} spp {CONTROLS[name]}: relative RMSE {rel:.4f}")
            own = np.array(mi.render(scene(mi, d, 16), seed=1))[:, :, :3]
            rel, _ = area.compare(np, own, reference)
            print(f"{name}: mitsuba at 16 spp against its own reference: relative RMSE {rel:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
