#!/usr/bin/env python3
"""Mitsuba 3 on the monastery: `direct` integrator (one emitter sample, no BSDF sample), 1 spp,
one point light, diffuse surfaces, the shared view, 1920x1080. Measured at its best: every RGB
variant that runs here (llvm_ad_rgb, scalar_rgb) is timed, median of 5 renders after a warm-up
(which pays for JIT compilation and the BVH build), and the fastest is reported.
Installs nothing: needs the `mitsuba` Python package (3.9.1 is pinned by bench/peers/run); skips
otherwise. A variant is probed first, in a child process, with a point-light scene like the one
measured: Dr.Jit's LLVM backend aborts the process on intrinsics Debian 12's LLVM 15 cannot
compile ("Cannot select: fminimum"), which some plugins hit (the Cornell box's area light) and
the point light and direct integrator do not. So does Mitsuba's own vertex-normal generation for
an OBJ without normals, so the mesh is given as a PLY with vertex normals (common.py), which also
keeps the shading work equal to rayme's (interpolated normals)."""
import statistics
import sys
import time

import common

MESH = common.MONASTERY_PLY


def monastery(mi, width, height):
    """The measured scene: the monastery, diffuse, one point light, the shared view."""
    eye, target, up, vfov, light = common.view()
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective",
            "fov": vfov,
            "fov_axis": "y",
            "to_world": common.look_at(mi, eye, target, up),
            "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": 1},
        },
        "light": {"type": "point", "position": light, "intensity": {"type": "rgb", "value": [1e5, 1e5, 1e5]}},
        "monastery": {"type": "ply", "filename": str(MESH), "bsdf": {"type": "diffuse"}},
    })


def measure(mi, dr, variant):
    """The median render time (seconds) of the monastery frame in `variant`, and the image."""
    mi.set_variant(variant)
    scene = monastery(mi, common.WIDTH, common.HEIGHT)
    times = []
    for i in range(6):
        start = time.perf_counter()
        img = mi.render(scene, spp=1, seed=i)
        dr.eval(img)
        dr.sync_thread()
        times.append(time.perf_counter() - start)
    steady = statistics.median(times[1:])
    print(f"mitsuba ({variant}): render {steady * 1e3:.1f} ms (median of {len(times) - 1}, first {times[0] * 1e3:.0f} ms)")
    return steady, img


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--probe":
        import mitsuba as mi
        mi.set_variant(sys.argv[2])
        mi.render(monastery(mi, 16, 9), spp=1)
        return 0
    try:
        import drjit as dr
        import mitsuba as mi
    except ImportError:
        print("mitsuba: skipped: the mitsuba package is not installed (pip install mitsuba)")
        return 0
    if not common.scene_present():
        print(f"mitsuba: skipped: {common.OBJ} or {common.VIEW} not present")
        return 0
    common.write_ply_with_normals(MESH)
    results = [(measure(mi, dr, v), v) for v in ("llvm_ad_rgb", "scalar_rgb") if common.mitsuba_variant_works(__file__, v)]
    if not results:
        print("mitsuba: skipped: no usable variant")
        return 0
    (best, img), variant = min(results, key=lambda r: r[0][0])
    print(f"mitsuba {mi.__version__}: fastest variant {variant}, render {best * 1e3:.1f} ms")
    if len(sys.argv) > 1:
        mi.util.write_bitmap(sys.argv[1], img)
    return 0


if __name__ == "__main__":
    sys.exit(main())
