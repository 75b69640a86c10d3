#!/usr/bin/env python3
"""The sky-lit monastery at equal error: rayme against Mitsuba 3 (direct integrator, `constant`
emitter), each against its own converged render. The scene for both: the monastery's
geometry (positions and faces only), one grey Lambert material (albedo 0.5, no ambient), a
uniform sky of radiance (0.5, 0.6, 0.8), no other light, the shared view, 480x270, box pixel
filter. rayme reads it as an OBJ with one MTL material (written into target/peers/), Mitsuba
as the PLY with vertex normals that mitsuba_direct.py uses.

Error: relative RMSE of the linear RGB after one linear fit (a scale) to the renderer's own
reference: Mitsuba's the mean of two independent 256-spp renders, its errors net of that
reference's own (measured from the two renders' difference); rayme's 4096 spp with --seed 1,
independent of the renders it checks (seed 0). Mitsuba is timed in each sampling
configuration (emitter sampling, BSDF sampling, both) and every RGB variant that runs this scene (llvm_ad_rgb aborts
on Debian 12's LLVM 15 for the constant emitter, "Cannot select: fmaximum"; each is probed in a
child process); rayme with --spp N and --light-samples 1, and with one sample a pixel and more
sky rays. Times are render times only (no load, no BVH build), the median of `--reps`
alternating rounds; then Mitsuba's time at each of rayme's errors (common.print_equal_error).
`--model` times Mitsuba's llvm variant instead, running rayme's light model
(whitted_model.py, a Dr.Jit integrator: per hit one cosine-distributed ray about the geometric
normal, the sky where it escapes) on the same scene.
Needs the `mitsuba` and `numpy` Python packages; installs nothing; skips otherwise.
Usage: mitsuba_sky.py RAYME_BINARY [--reps N] [--model]"""
import json
import sys

import common

try:
    import whitted_model  # imports mitsuba; main() says the script is skipped without it
except ImportError:
    whitted_model = None

WIDTH, HEIGHT = 480, 270
SKY = [0.5, 0.6, 0.8]
ALBEDO = 0.5
# The references' spp (Mitsuba's: two independent halves), Mitsuba's direct integrator's sample
# counts by (emitter samples, BSDF samples) per hit, rayme's (--spp, --light-samples).
PLAN = {
    "reference_spp": 512, "rayme_reference_spp": 4096,
    "mitsuba_spp": {(1, 0): (1, 4, 16, 64), (0, 1): (1, 4, 16, 64), (1, 1): (1, 4, 16, 64)},
    "rayme_settings": ((1, 1), (4, 1), (16, 1), (64, 1), (1, 4), (1, 16), (4, 4)),
}
# With --model: the model integrator's sample counts (one strategy).
MODEL_SPP = {"rayme's model": (1, 4, 16, 64)}
OUT = common.PEERS_OUT / "sky"
PLY = common.MONASTERY_PLY


def write_rayme_scene():
    """The OBJ, its MTL and its settings file (sky, no ambient) for rayme."""
    OUT.mkdir(parents=True, exist_ok=True)
    obj = OUT / "monastery-grey.obj"
    if not obj.is_file() or obj.stat().st_mtime < common.OBJ.stat().st_mtime:
        verts, tris = common.read_obj()
        with open(obj, "w") as f:
            f.write("mtllib monastery-grey.mtl\nusemtl grey\n")
            f.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in verts)
            f.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in tris)
    (OUT / "monastery-grey.mtl").write_text(
        f"newmtl grey\nKa 0 0 0\nKd {ALBEDO} {ALBEDO} {ALBEDO}\nKs 0 0 0\nNs 1\nillum 1\n")
    (OUT / "monastery-grey.rayme.json").write_text(json.dumps({"ambient": [0, 0, 0], "sky": SKY}))
    return obj


def model_scene(mi):
    """The scene with rayme's model as its integrator (one two-sided Lambert material, the sky)."""
    grey = {"diffuse": [ALBEDO] * 3, "specular": [0, 0, 0], "shininess": whitted_model.MAX_PBR_SHININESS,
            "mirror": [0, 0, 0], "smoothness": 0.0, "emission": [0, 0, 0], "double_sided": True}
    integrator = whitted_model.make_integrator()([grey], [], None, SKY)
    mi.register_integrator("rayme_model", lambda props: integrator)
    return mitsuba_scene(mi, integrator={"type": "rayme_model"})


def mitsuba_scene(mi, emitter_samples=1, bsdf_samples=1, integrator=None):
    """The scene with Mitsuba's `direct` integrator and a `constant` emitter, or `integrator`
    (which lights it itself)."""
    eye, target, up, vfov, _ = common.view()
    if integrator:
            bsdf = whitted_model.material_bsdf(0)
    else:
        bsdf = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [ALBEDO] * 3}}
    scene = {
        "type": "scene",
        "integrator": integrator or {"type": "direct", "emitter_samples": emitter_samples,
                                     "bsdf_samples": bsdf_samples},
        "sensor": {
            "type": "perspective", "fov": vfov, "fov_axis": "y",
            "to_world": common.look_at(mi, eye, target, up),
            "film": {"type": "hdrfilm", "width": WIDTH, "height": HEIGHT, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": 1},
        },
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": SKY}},
        "monastery": {"type": "ply", "filename": str(PLY), "bsdf": bsdf},
    }
    if integrator:
        del scene["sky"]
    return mi.load_dict(scene)



def main():
    model = "--model" in sys.argv
    if len(sys.argv) >= 3 and sys.argv[1] == "--probe":
        return common.probe(sys.argv[2], lambda mi: model_scene(mi) if model else mitsuba_scene(mi, 1, 1))
    try:
        import drjit as dr
        import mitsuba as mi
        import numpy as np
    except ImportError:
        print("mitsuba_sky: skipped: needs the mitsuba and numpy packages")
        return 0
    if not common.scene_present():
        print(f"mitsuba_sky: skipped: {common.OBJ} or {common.VIEW} not present")
        return 0
    rayme = sys.argv[1]
    reps = int(sys.argv[sys.argv.index("--reps") + 1]) if "--reps" in sys.argv else 3
    common.write_ply_with_normals(PLY)
    obj = write_rayme_scene()

    def rayme_render(spp, light_samples, name, seed):
        return common.timed_rayme_render(mi, np, rayme, [
            obj, "--camera", common.VIEW, "--width", WIDTH, "--height", HEIGHT, "--spp", spp,
            "--light-samples", light_samples, "--seed", seed], OUT / name)

    if model:
        common.equal_error_comparison(__file__, mi, dr, np, lambda _strategy: model_scene(mi), rayme_render,
                                      {**PLAN, "mitsuba_spp": MODEL_SPP}, reps, variants=("llvm_ad_rgb",),
                                      probe_args=("--model",))
    else:
        common.equal_error_comparison(__file__, mi, dr, np, lambda strategy: mitsuba_scene(mi, *strategy),
                                      rayme_render, PLAN, reps)
    return 0


if __name__ == "__main__":
    sys.exit(main())
