#!/usr/bin/env python3
"""Mitsuba 3 on the monastery: `direct` integrator (one emitter sample, no BSDF sample), 1 spp,
one point light, diffuse surfaces, the shared view, 1920x1080. Prints the median time of
`mi.render` after a warm-up render (which pays for JIT compilation and the BVH build).
Installs nothing: needs the `mitsuba` Python package; skips otherwise. On Debian 12 use
mitsuba==3.5.2: later Dr.Jit versions emit LLVM intrinsics that Debian 12's LLVM 15 cannot
compile ("Cannot select: fminimum"), so their llvm_ad_rgb variant aborts.
Variant: llvm_ad_rgb when it runs, else scalar_rgb (said in the output)."""
import statistics
import sys
import time

import common


def look_at(mi, eye, target, up):
    """The camera transform (a static method before Mitsuba 3.6, a method of an instance after)."""
    try:
        return mi.ScalarTransform4f.look_at(origin=eye, target=target, up=up)
    except TypeError:
        return mi.ScalarTransform4f().look_at(origin=eye, target=target, up=up)


def variant_works(variant):
    """Whether a tiny render in `variant` succeeds, tried in a child process: Dr.Jit's LLVM
    backend aborts the whole process on an LLVM it cannot use (seen with Debian 12's LLVM 15:
    'Cannot select: fminimum')."""
    import subprocess
    probe = ("import mitsuba as mi; mi.set_variant(%r); "
             "mi.render(mi.load_dict(mi.cornell_box()), spp=1)" % variant)
    ok = subprocess.run([sys.executable, "-c", probe], capture_output=True).returncode == 0
    if not ok:
        print(f"mitsuba: variant {variant} does not run here; trying the next one")
    return ok


def main():
    try:
        import drjit as dr
        import mitsuba as mi
    except ImportError:
        print("mitsuba: skipped: the mitsuba package is not installed (pip install mitsuba)")
        return 0
    if not common.scene_present():
        print(f"mitsuba: skipped: {common.OBJ} or {common.VIEW} not present")
        return 0
    variant = None
    for v in [v for v in ("llvm_ad_rgb", "scalar_rgb") if variant_works(v)]:
        try:
            mi.set_variant(v)
            variant = v
            break
        except Exception:
            continue
    if variant is None:
        print("mitsuba: skipped: no usable variant")
        return 0
    eye, target, up, vfov, light = common.view()
    scene = mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective",
            "fov": vfov,
            "fov_axis": "y",
            "to_world": look_at(mi, eye, target, up),
            "film": {"type": "hdrfilm", "width": common.WIDTH, "height": common.HEIGHT, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": 1},
        },
        "light": {"type": "point", "position": light, "intensity": {"type": "rgb", "value": [1e5, 1e5, 1e5]}},
        "monastery": {"type": "obj", "filename": str(common.OBJ), "bsdf": {"type": "diffuse"}},
    })
    times = []
    for i in range(6):
        start = time.perf_counter()
        img = mi.render(scene, spp=1, seed=i)
        dr.eval(img)
        dr.sync_thread()
        times.append(time.perf_counter() - start)
    steady = statistics.median(times[1:])
    print(f"mitsuba ({variant}): render {steady * 1e3:.1f} ms (median of {len(times) - 1}, first {times[0] * 1e3:.0f} ms)")
    if len(sys.argv) > 1:
        mi.util.write_bitmap(sys.argv[1], img)
    return 0


if __name__ == "__main__":
    sys.exit(main())
