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


def mitsuba_modules(name):
    """(drjit, mitsuba, numpy), or None after printing that script `name` is skipped without
    them."""
    try:
        import drjit
        import mitsuba
        import numpy
    except ImportError:
        print(f"{name}: skipped: needs the mitsuba and numpy packages")
        return None
    return drjit, mitsuba, numpy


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


def mitsuba_variant_works(script, variant, extra_args=()):
    """Whether Mitsuba's `variant` renders `script`'s scene, tried in a child process that runs
    `script --probe VARIANT [extra_args]` (Dr.Jit's LLVM backend aborts the process on
    intrinsics Debian 12's LLVM 15 cannot compile)."""
    probe = [sys.executable, str(script), "--probe", variant, *extra_args]
    ok = subprocess.run(probe, capture_output=True).returncode == 0
    if not ok:
        print(f"mitsuba: variant {variant} does not render this scene here")
    return ok


def probe(variant, scene_of):
    """What `script --probe VARIANT` does for `mitsuba_variant_works`: renders
    `scene_of(mitsuba)` at 1 spp in `variant` (the process aborts if Dr.Jit cannot compile it).
    Returns the exit status."""
    import drjit
    import mitsuba
    mitsuba.set_variant(variant)
    drjit.eval(mitsuba.render(scene_of(mitsuba), spp=1))
    return 0


def relative_error(np, image, reference, mask=None):
    """Relative RMSE of `image` after the scale that fits it best to `reference`, over the
    pixels of `mask` (every pixel without one)."""
    if mask is not None:
        image, reference = image[mask], reference[mask]
    scale = (image * reference).sum() / (image * image).sum()
    return float(np.sqrt(((scale * image - reference) ** 2).mean()) / np.sqrt((reference ** 2).mean()))


def below_one_away_from_edges(np, *references):
    """The pixels whose converged value is at most 1 in every channel in all `references`, and
    in their 8 neighbours': what an 8-bit image shows, without the edges of emitters seen
    directly or in mirrors, whose coverage error (an edge pixel of a lamp 30 times brighter than
    the ceiling) otherwise outweighs every other pixel's."""
    bright = np.zeros(references[0].shape[:2], dtype=bool)
    for reference in references:
        bright |= (reference > 1).any(axis=2)
    near = bright.copy()
    near[1:, :] |= bright[:-1, :]
    near[:-1, :] |= bright[1:, :]
    grown = near.copy()
    grown[:, 1:] |= near[:, :-1]
    grown[:, :-1] |= near[:, 1:]
    return ~grown


def timed_mitsuba_render(mi, dr, np, scene, spp, seed):
    """Mitsuba's render of `scene` (its linear RGB) and its time in seconds, waited for to the
    end (evaluated and synchronised)."""
    import time
    start = time.perf_counter()
    image = mi.render(scene, spp=spp, seed=seed)
    dr.eval(image)
    dr.sync_thread()
    return np.array(image)[:, :, :3], time.perf_counter() - start


def mitsuba_reference(mi, dr, np, scene, spp):
    """Mitsuba's converged render of `scene`: the mean of two independent renders of `spp`
    samples per pixel each; and that mean's own relative RMSE over a mask (every pixel for
    None), a function measured from the two renders' difference (the error of their mean is
    half the RMS of their difference)."""
    first, _ = timed_mitsuba_render(mi, dr, np, scene, spp, 98)
    second, _ = timed_mitsuba_render(mi, dr, np, scene, spp, 99)
    reference = (first + second) / 2
    half_difference = (first - second) / 2

    def own_error(mask=None):
        d, r = (half_difference, reference) if mask is None else (half_difference[mask], reference[mask])
        return float(np.sqrt((d ** 2).mean()) / np.sqrt((r ** 2).mean()))

    return reference, own_error


def timed_rounds(entries, rounds):
    """Every entry, a (renderer, setting, render) triple whose `render()` returns (image,
    seconds), run once per round for `rounds` rounds, forwards in even rounds and backwards in
    odd ones, so that both renderers see the machine's slow spells alike. Returns one dict per
    entry: renderer, setting, seconds (the median) and image (the last)."""
    import statistics
    times = [[] for _ in entries]
    images = [None] * len(entries)
    for r in range(rounds):
        order = range(len(entries)) if r % 2 == 0 else reversed(range(len(entries)))
        for i in order:
            images[i], seconds = entries[i][2]()
            times[i].append(seconds)
    return [{"renderer": renderer, "setting": setting, "seconds": statistics.median(times[i]),
             "image": images[i]} for i, (renderer, setting, _) in enumerate(entries)]


def time_at_error(curves, error):
    """The least time any of `curves` (each a list of (error, seconds) from fewest to most
    samples) takes to reach `error`, interpolated log-log between the two measured points that
    bracket it; None when no curve's measurements bracket it (no extrapolation)."""
    best = None
    for curve in curves:
        for (e0, t0), (e1, t1) in zip(curve, curve[1:]):
            if min(e0, e1) <= error <= max(e0, e1) and e0 != e1:
                f = math.log(error / e0) / math.log(e1 / e0)
                t = math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
                best = t if best is None else min(best, t)
    return best


def print_equal_error(ours, curves, peer):
    """For each of rayme's (setting, error, seconds) points: the peer's interpolated time at
    that error (`time_at_error` over its `curves`) and rayme's time as a ratio of it."""
    print(f"| rayme setting | relative RMSE | rayme ms | {peer} ms at that error | rayme / {peer} |")
    print("|---|---|---|---|---|")
    for setting, error, seconds in ours:
        peer_seconds = time_at_error(curves, error)
        if peer_seconds is None:
            print(f"| {setting} | {error:.4f} | {seconds * 1e3:.0f} | outside its measured range | |")
        else:
            print(f"| {setting} | {error:.4f} | {seconds * 1e3:.0f} | {peer_seconds * 1e3:.0f} "
                  f"| {seconds / peer_seconds:.2f} |")


def report_rounds(np, rows, reference, reference_error, ours_reference, peer, region=("every pixel", None)):
    """The table of `timed_rounds`' rows, each with its relative RMSE against its own
    renderer's reference over `region` (a name and a mask, None for every pixel), then
    `print_equal_error` of rayme's rows against the peer's strategies (a row's setting up to
    its last comma, e.g. "emitter 1, bsdf 1", names its strategy). The peer's errors are net
    of its reference's own, `reference_error(mask)` (independent errors add in quadrature).
    rayme's rows are against `ours_reference`, a render of another `--seed`: its noise is
    independent of theirs, and at many more samples adds little to their errors in quadrature
    (it is not subtracted)."""
    name, mask = region
    print(f"Relative RMSE over {name}\n")
    print("| renderer | setting | render ms | relative RMSE |\n|---|---|---|---|")
    curves, ours = {}, []
    own = reference_error(mask)
    for row in rows:
        if row["renderer"] == "rayme":
            error = relative_error(np, row["image"], ours_reference, mask)
        else:
            raw = relative_error(np, row["image"], reference, mask)
            error = math.sqrt(max(raw * raw - own * own, 0.0))
        print(f"| {row['renderer']} | {row['setting']} | {row['seconds'] * 1e3:.0f} | {error:.4f} |")
        if row["renderer"] == "rayme":
            ours.append((row["setting"], error, row["seconds"]))
        else:
            curves.setdefault(row["setting"].rsplit(",", 1)[0], []).append((error, row["seconds"]))
    print(f"\nEqual error over {name}: {peer}'s fastest strategy at each of rayme's errors\n")
    print_equal_error(ours, list(curves.values()), peer)


def timed_rayme_render(mi, np, rayme, args, out):
    """rayme's `render` with `args` into the EXR `out`: its linear RGB and its render time (no
    load, no BVH build), read from its --stats-json. The BVH is pinned to medium quality: for a
    small image of a large scene rayme's own choice is a low-quality one, which trades build
    time, not counted here, for slower rays."""
    subprocess.run([rayme, "render", *map(str, args), "-q", "-o", str(out), "--stats-json", f"{out}.json",
                    "--build-quality", "medium"], check=True)
    stats = json.loads(pathlib.Path(f"{out}.json").read_text())
    seconds = (stats[0] if isinstance(stats, list) else stats)["render_s"]
    return np.array(mi.Bitmap(str(out)))[:, :, :3], seconds


def equal_error_comparison(script, mi, dr, np, mitsuba_scene, rayme_render, plan, reps,
                           variants=("llvm_ad_rgb", "scalar_rgb"), regions=None, probe_args=()):
    """rayme against Mitsuba at equal error, each against its own converged render. `plan`:
    the Mitsuba reference's spp (`reference_spp`, two independent halves averaged), rayme's
    (`rayme_reference_spp`), Mitsuba's sample counts by strategy (`mitsuba_spp`; a strategy is
    an (emitter, BSDF) samples pair of the `direct` integrator, or a name; the reference takes
    the last) and rayme's (--spp, --light-samples) pairs (`rayme_settings`).
    `mitsuba_scene(strategy)` loads the scene in the variant set;
    `rayme_render(spp, light_samples, name, seed)` renders into `name` with `--seed seed` as
    `timed_rayme_render` does: rayme's reference takes seed 1, the timed renders seed 0, so
    the reference's noise is independent of theirs. Every Mitsuba variant of `variants` that
    renders the scene (each probed in a child process of `script`, given `probe_args`) is timed against rayme in `reps` alternating rounds (`timed_rounds`,
    `report_rounds`), over every pixel, then over each of `regions(mitsuba_reference,
    rayme_reference)`' (name, mask) pairs. Returns False when no variant renders it."""
    name = pathlib.Path(script).stem
    variants = [v for v in variants if mitsuba_variant_works(script, v, probe_args)]
    if not variants:
        print(f"{name}: skipped: no Mitsuba variant renders this scene")
        return False
    mi.set_variant(variants[0])
    strategies = list(plan["mitsuba_spp"])
    reference, reference_error = mitsuba_reference(mi, dr, np, mitsuba_scene(strategies[-1]), plan["reference_spp"] // 2)
    ours_reference, _ = rayme_render(plan["rayme_reference_spp"], 1, "rayme-reference.exr", 1)
    scale = (ours_reference * reference).sum() / (ours_reference ** 2).sum()
    areas = [("every pixel", None)] + (regions(reference, ours_reference) if regions else [])
    for area, mask in areas:
        print(f"Mitsuba's reference ({plan['reference_spp']} spp) over {area}: "
              f"its own relative RMSE {reference_error(mask):.4f}")
        print(f"references over {area}: rayme's against Mitsuba's, relative RMSE "
              f"{relative_error(np, ours_reference, reference, mask):.4f}"
              + (f" after a scale of {scale:.4f}" if mask is None else ""))
    # One Mitsuba variant per run of the rounds: drjit renders in the variant last set.
    for variant in variants:
        mi.set_variant(variant)
        entries = []
        for strategy, counts in plan["mitsuba_spp"].items():
            scene = mitsuba_scene(strategy)
            timed_mitsuba_render(mi, dr, np, scene, 1, 0)  # warm-up: JIT compilation, BVH
            label = f"emitter {strategy[0]}, bsdf {strategy[1]}" if isinstance(strategy, tuple) else strategy
            for spp in counts:
                entries.append((f"Mitsuba {mi.__version__} {variant}", f"{label}, {spp} spp",
                                lambda scene=scene, spp=spp: timed_mitsuba_render(mi, dr, np, scene, spp, 1)))
        for spp, light_samples in plan["rayme_settings"]:
            entries.append(("rayme", f"--spp {spp} --light-samples {light_samples}",
                            lambda spp=spp, ls=light_samples: rayme_render(spp, ls, f"rayme-{spp}-{ls}.exr", 0)))
        print(f"\n{reps} alternating rounds, median render times\n")
        rows = timed_rounds(entries, reps)
        for area in areas:
            report_rounds(np, rows, reference, reference_error, ours_reference, f"Mitsuba {variant}", area)
            print()
    return True
