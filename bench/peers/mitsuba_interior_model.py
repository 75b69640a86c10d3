#!/usr/bin/env python3
"""The committed interior with its own materials (glossy floor, mirror, steel ball) at equal
error: rayme against Mitsuba 3 running rayme's light model (whitted_model.py: the model a second
time, as a Dr.Jit integrator), each against its own converged render.

Mitsuba 3 has no Phong BSDF, and its `direct` integrator follows no mirror, so its own
integrators cannot render this scene's model (mitsuba_interior.py compares the matte version
with Mitsuba's `direct`). Here both renderers evaluate the same terms; the references' relative
RMSE checks them against each other (the model's second implementation), the rounds compare
their speed on it. rayme renders scenes/interior.gltf with scenes/interior.rayme.json as
committed (its sun's 0.53° disc, its sky); Mitsuba the same triangles, normals, camera and
lights (the lamp's emissive triangles sampled by the integrator, no Mitsuba emitter: the llvm
variant's area emitter needs an LLVM newer than Debian 12's). 320x240, box pixel filter.

Error: relative RMSE after one linear fit to the renderer's own reference (Mitsuba's the mean of
two independent renders, its errors net of that reference's own; rayme's 2048 spp with --seed 1),
over every pixel, then away from bright edges (common.below_one_away_from_edges): the lamp's
edges, 30 times brighter than the ceiling, otherwise hold about 90% of the squared error.
Times are render times only, the median of `--reps` alternating rounds; then Mitsuba's time at
each of rayme's errors (log-log between the two settings that bracket it). Needs the `mitsuba`
and `numpy` Python packages; installs nothing; skips otherwise.
`--matte` renders mitsuba_interior.py's matte version instead (Lambert surfaces of the base
colours, the lamp two-sided, the sun parallel), so that Mitsuba's llvm variant can be timed on
that scene too, which its own area emitter cannot be here.
Usage: mitsuba_interior_model.py RAYME_BINARY [--reps N] [--width W --height H] [--matte]"""
import json
import math
import sys

import common
import mitsuba_interior

try:
    import whitted_model  # imports mitsuba; main() says the script is skipped without it
except ImportError:
    whitted_model = None

# The references' spp (Mitsuba's: two independent halves, MIS), Mitsuba's spp by strategy (one
# light sample of each kind and one mirror ray per hit; whitted_model's `mis` off and on),
# rayme's (--spp, --light-samples).
PLAN = {
    "reference_spp": 2048, "rayme_reference_spp": 2048,
    "mitsuba_spp": {"rayme's model, light sampling": (1, 4, 16, 64, 256), "rayme's model, MIS": (1, 4, 16, 64, 256)},
    "rayme_settings": ((1, 1), (4, 1), (16, 1), (64, 1), (1, 4), (4, 4), (16, 4)),
}
OUT = common.PEERS_OUT / "interior-model"
MATTE_OUT = common.PEERS_OUT / "interior-model-matte"


def lambert(material):
    """The model's terms of mitsuba_interior.py's matte version of `material`: a two-sided
    Lambert surface of its base colour, emitting from both faces."""
    terms = whitted_model.material_terms(material)
    return {**terms, "diffuse": material["pbrMetallicRoughness"]["baseColorFactor"][:3], "specular": [0, 0, 0],
            "mirror": [0, 0, 0], "smoothness": 0.0, "double_sided": True}


def write_scene(width, height, matte=False):
    """Mitsuba's per-material OBJs; returns what `mitsuba_scene` needs. `matte`: the scene
    mitsuba_interior.py compares (Lambert surfaces, a two-sided lamp, the sun parallel and its
    colour the OpenGL one of its irradiance, ÷ π)."""
    out = MATTE_OUT if matte else OUT
    out.mkdir(parents=True, exist_ok=True)
    by_material, materials, sun, camera = mitsuba_interior.read_gltf()
    gltf = json.loads(mitsuba_interior.GLTF.read_text())
    sun_extras = gltf["extensions"]["KHR_lights_punctual"]["lights"][0].get("extras", {})
    terms = [lambert(m) if matte else whitted_model.material_terms(m) for m in materials]
    shapes, emitters = {}, []
    for i, tris in sorted(by_material.items()):
        path = out / f"{materials[i]['name']}.obj"
        path.write_text(mitsuba_interior.obj_text([(None, tris)]))
        shapes[materials[i]["name"]] = (str(path), i)
        if any(terms[i]["emission"]):
            faces = [[p for p, _ in tri] for tri in tris]
            if terms[i]["double_sided"]:
                faces += [face[::-1] for face in faces]
            emitters += [(*face, terms[i]["emission"]) for face in faces]
    view = mitsuba_interior.view_of(camera, width, height)
    sky = json.loads(mitsuba_interior.SETTINGS.read_text())["sky"]
    if matte:
        sun = (sun["direction"], [c / math.pi for c in sun["irradiance"]], 0.0)
    else:
        # glTF's directional light: its colour × intensity is the OpenGL colour rayme lights with.
        sun = (sun["direction"], sun["irradiance"], sun_extras.get("angular_diameter_deg", 0.0))
    return shapes, terms, emitters, sun, sky, view


def mitsuba_scene(mi, setup, strategy="MIS"):
    """The scene in the variant set, its integrator rayme's model (with MIS when `strategy`
    ends so)."""
    shapes, terms, emitters, sun, sky, view = setup
    integrator = whitted_model.make_integrator()(terms, emitters, sun, sky, mis=strategy.endswith("MIS"))
    mi.register_integrator("rayme_model", lambda props: integrator)
    scene = {
        "type": "scene",
        "integrator": {"type": "rayme_model"},
        "sensor": mitsuba_interior.sensor(mi, view),
    }
    for name, (filename, index) in shapes.items():
        scene[name] = {"type": "obj", "filename": filename, "face_normals": False,
                       "bsdf": whitted_model.material_bsdf(index)}
    return mi.load_dict(scene)


def main():
    width, height = mitsuba_interior.image_size()
    if len(sys.argv) >= 3 and sys.argv[1] == "--probe":
        return common.probe(sys.argv[2], lambda mi: mitsuba_scene(mi, write_scene(16, 12)))
    modules = common.mitsuba_modules("mitsuba_interior_model")
    if modules is None:
        return 0
    dr, mi, np = modules
    rayme = sys.argv[1]
    reps = int(sys.argv[sys.argv.index("--reps") + 1]) if "--reps" in sys.argv else 3
    matte = "--matte" in sys.argv
    setup = write_scene(width, height, matte)
    if matte:
        obj, *_ = mitsuba_interior.write_scenes(width, height)
        scene_args = [obj, "--settings", mitsuba_interior.OUT / "interior.rayme.json"]
    else:
        scene_args = [mitsuba_interior.GLTF, "--settings", mitsuba_interior.SETTINGS]

    def rayme_render(spp, light_samples, name, seed):
        return common.timed_rayme_render(mi, np, rayme, [
            *scene_args, "--width", width, "--height", height,
            "--spp", spp, "--light-samples", light_samples, "--seed", seed], (MATTE_OUT if matte else OUT) / name)

    common.equal_error_comparison(__file__, mi, dr, np, lambda strategy: mitsuba_scene(mi, setup, strategy),
                                  rayme_render, PLAN, reps, variants=("llvm_ad_rgb",),
                                  regions=lambda *references: [
                                      ("the pixels at most 1, away from bright edges (the lamp and its reflections)",
                                       common.below_one_away_from_edges(np, *references))])
    return 0


if __name__ == "__main__":
    sys.exit(main())
