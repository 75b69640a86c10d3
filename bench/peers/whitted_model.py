"""rayme's light model for glTF metallic-roughness materials, written a second time as a
Mitsuba 3 integrator (Dr.Jit, vectorised): the committed interior with its own materials, seen
by Mitsuba through the same terms rayme evaluates, so that the two renderers' converged images
must agree and their times at equal error compare one model, not two.

The model, as README's material table and `rayme render` define it (units are OpenGL's: a
Lambert surface of reflectance kd under a light of colour Ld sends back kd·Ld·(N·L)):
- per material (PbrMaterial::phong): F0 = mix(0.04, base, metallic); diffuse = base ×
  (1 − metallic) × 0.96; smoothness = (1 − roughness)²; mirror = F0 × smoothness; highlight
  ks = F0 − mirror with exponent s = 2/α² − 2, α = roughness² (at most 8192);
- at a hit, with N the shading normal and V towards the eye: the emission; for each light the
  diffuse kd·Ld·(N·L) and the normalised Blinn-Phong ks·Ld·(s + 8)/8·(N·H)^s·(N·L), shadowed;
  the sun a cone of its angular diameter sampled uniformly, its colour × intensity as Ld; an
  emissive triangle's point q as Ld = Le·cos θq·A/(π r²) from its front face; the sky L as
  L·(kd + ks) × whether a cosine-distributed ray about the geometric normal escapes;
- the mirror ray of weight mirror + (smoothness − mirror)·(1 − N·V)⁵ (Schlick towards the
  smoothness): about N for a smooth surface (about the geometric normal if N's reflection
  goes below it), else about a microfacet normal H drawn ∝ (N·H)^(s+1) and lost below the
  surface; up to `max_depth` reflections, none whose path weight falls below
  `min_contribution`; rays that miss see the sky;
- single-sided surfaces: camera and mirror rays go through back faces, shadow rays stop at
  either side; N is the interpolated normal turned to the side of the geometric normal that
  faces the ray, or that geometric normal where N faces away from the viewer.
The estimators are this integrator's own: per hit one point on the sun's disc, one point on
the emitters (uniform on their area) and one cosine-distributed ray (the sky where it escapes;
with `mis`, an emitter where it meets one, the two emitter strategies weighted by Veach's power
heuristic), one mirror or glossy ray. rayme takes its own (solid-angle sampling near a lamp, several light
samples and glossy rays at some hits, Sobol points): that changes the noise, not the converged
image. Import it after the variant is set."""
import math

import drjit as dr
import mitsuba as mi

MAX_PBR_SHININESS = 8192.0
F0_DIELECTRIC = 0.04
# A shape tells the integrator its material through its BSDF (`material_bsdf`): a `diffuse`
# one whose red reflectance is the material's index / ID_SCALE.
ID_SCALE = 16
# Back faces a ray may pass through before it counts as lost (a single-sided mesh seen from
# behind, then its front).
MAX_PASSES = 8


def material_terms(material):
    """The model's terms of a glTF material (no textures; KHR_materials_emissive_strength)."""
    pbr = material.get("pbrMetallicRoughness", {})
    base = pbr.get("baseColorFactor", (1, 1, 1, 1))[:3]
    metallic = min(max(pbr.get("metallicFactor", 1.0), 0.0), 1.0)
    roughness = min(max(pbr.get("roughnessFactor", 1.0), 0.0), 1.0)
    f0 = [F0_DIELECTRIC + (b - F0_DIELECTRIC) * metallic for b in base]
    smoothness = (1 - roughness) ** 2
    mirror = [f * smoothness for f in f0]
    alpha = roughness * roughness
    shininess = min(max(2 / (alpha * alpha) - 2, 0.0), MAX_PBR_SHININESS) if alpha > 0 else MAX_PBR_SHININESS
    strength = material.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1)
    return {
        "diffuse": [b * (1 - metallic) * (1 - F0_DIELECTRIC) for b in base],
        "specular": [f - m for f, m in zip(f0, mirror)],
        "shininess": shininess,
        "mirror": mirror,
        "smoothness": smoothness,
        "emission": [c * strength for c in material.get("emissiveFactor", (0, 0, 0))],
        "double_sided": bool(material.get("doubleSided", False)),
    }


def material_bsdf(index):
    """The BSDF that marks a shape as made of material `index` of the integrator's table."""
    return {"type": "diffuse", "reflectance": {"type": "rgb", "value": [index / ID_SCALE, 0, 0]}}


def _material_ids(si, active):
    """The material index of each hit of `si` (`material_bsdf`'s mark)."""
    return mi.UInt32(dr.round(si.bsdf().eval_diffuse_reflectance(si, active).x * ID_SCALE))


def make_integrator():
    """The integrator class, for the variant set (a Dr.Jit JIT variant: it is traced once and
    runs as one kernel per render)."""

    def table(values):
        return mi.Float([c for v in values for c in v])

    class Whitted(mi.SamplingIntegrator):
        """rayme's model (module doc). `materials` is indexed by the shape's id; `emitters` the
        emissive triangles as (a, b, c, radiance); `sun` (direction the light travels, Ld,
        angular diameter in degrees); `sky` RGB. Without `mis` the emitters are sampled on
        their area alone and the cosine ray is an any-hit query for the sky: cheaper, and as
        good where no surface lies close to a lamp."""

        def __init__(self, materials, emitters, sun, sky, mis=True, max_depth=5, min_contribution=1 / 256):
            super().__init__(mi.Properties())
            self.diffuse = table([m["diffuse"] for m in materials])
            self.specular = table([m["specular"] for m in materials])
            self.mirror = table([m["mirror"] for m in materials])
            self.emission = table([m["emission"] for m in materials])
            self.shininess = mi.Float([m["shininess"] for m in materials])
            self.smoothness = mi.Float([m["smoothness"] for m in materials])
            self.double_sided = mi.Bool([m["double_sided"] for m in materials])
            areas = [0.5 * _length(_cross(_sub(b, a), _sub(c, a))) for a, b, c, _ in emitters]
            self.emitter_area = sum(areas)
            cdf, total = [], 0.0
            for area in areas:
                total += area
                cdf.append(total / self.emitter_area)
            # Without emitters the tables hold one black triangle that is never sampled.
            emitters = emitters or [((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 0))]
            self.mis = mis and bool(areas)
            self.emitter_cdf = mi.Float(cdf or [1.0])
            self.emitter_a = table([e[0] for e in emitters])
            self.emitter_b = table([e[1] for e in emitters])
            self.emitter_c = table([e[2] for e in emitters])
            self.emitter_radiance = table([e[3] for e in emitters])
            self.emitter_count = len(areas)
            self.has_sun = sun is not None
            direction, colour, diameter_deg = sun or ((0, -1, 0), (0, 0, 0), 0)
            self.sun_axis = mi.Vector3f(*(-c for c in direction))
            self.sun_colour = mi.Color3f(*colour)
            self.sun_cos_max = math.cos(math.radians(0.5 * diameter_deg))
            self.sky = mi.Color3f(*sky)
            self.max_depth = max_depth
            self.min_contribution = min_contribution

        def terms(self, n, v, l, ld, kd, ks, s):
            """OpenGL's diffuse and normalised Blinn-Phong terms of light Ld from l."""
            n_dot_l = dr.dot(n, l)
            h = dr.normalize(l + v)
            n_dot_h = _positive(dr.dot(n, h))
            # powf(0, 0) is 1 (an exponent-0 lobe is Lambert-shaped); exp2(0·log2 0) is NaN.
            lobe = dr.select(n_dot_h > 0, dr.power(n_dot_h, s), dr.select(s == 0, 1.0, 0.0))
            out = ld * n_dot_l * (kd + ks * lobe * (s + 8) / 8)
            return dr.select(n_dot_l > 0, out, 0.0)

        def sample_emitter(self, u_pick, u):
            """A point on the emitters uniform on their area, its front normal and radiance."""
            index = dr.binary_search(0, self.emitter_count - 1,
                                     lambda i: dr.gather(mi.Float, self.emitter_cdf, i) < u_pick)
            a = dr.gather(mi.Point3f, self.emitter_a, index)
            b = dr.gather(mi.Point3f, self.emitter_b, index)
            c = dr.gather(mi.Point3f, self.emitter_c, index)
            bary = _uniform_triangle(u)
            q = a * (1 - bary.x - bary.y) + b * bary.x + c * bary.y
            return q, dr.normalize(dr.cross(b - a, c - a)), dr.gather(mi.Color3f, self.emitter_radiance, index)

        @dr.syntax
        def sample(self, scene, sampler, ray, medium=None, active=True):
            ray = mi.Ray3f(ray)
            radiance = mi.Color3f(0.0)
            weight = mi.Color3f(1.0)
            depth = mi.UInt32(0)
            passes = mi.UInt32(0)
            active = mi.Bool(active)
            while active:
                si = scene.ray_intersect(ray, active)
                hit = active & si.is_valid()
                radiance = dr.select(active & ~hit, radiance + weight * self.sky, radiance)
                ids = _material_ids(si, hit)
                back = dr.dot(si.n, ray.d) > 0
                culled = hit & back & ~dr.gather(mi.Bool, self.double_sided, ids, hit)
                shade = hit & ~culled
                # The geometric normal (the winding's) turned to face the ray; the shading
                # normal turned to its side, and replaced by it where it faces away from the
                # viewer.
                ng = dr.select(back, -si.n, si.n)
                v = -ray.d
                ns = dr.select(dr.dot(si.sh_frame.n, ng) < 0, -si.sh_frame.n, si.sh_frame.n)
                n = dr.select(dr.dot(ns, v) > 0, ns, ng)
                kd = dr.gather(mi.Color3f, self.diffuse, ids, shade)
                ks = dr.gather(mi.Color3f, self.specular, ids, shade)
                s = dr.gather(mi.Float, self.shininess, ids, shade)
                local = dr.gather(mi.Color3f, self.emission, ids, shade)

                # The sun's disc.
                if self.has_sun:
                    cone = _uniform_cone(sampler.next_2d(shade), self.sun_cos_max)
                    l = mi.Frame3f(self.sun_axis).to_world(cone)
                    lit = shade & (dr.dot(ng, l) > 0) & ~scene.ray_test(si.spawn_ray(l), shade)
                    local += dr.select(lit, self.terms(n, v, l, self.sun_colour, kd, ks, s), 0.0)

                # The emissive triangles: a point uniform on their area, and (with `mis`) the
                # cosine ray below, combined by the power heuristic (near a lamp, as the ceiling
                # 1 cm over a two-sided one is, area sampling alone has unbounded variance).
                if self.emitter_count > 0:
                    q, qn, le = self.sample_emitter(sampler.next_1d(shade), sampler.next_2d(shade))
                    to_q = q - si.p
                    r2 = dr.squared_norm(to_q)
                    l = to_q / dr.sqrt(r2)
                    cos_q = -dr.dot(qn, l)
                    cos_g = dr.dot(ng, l)
                    lit = shade & (cos_q > 0) & (cos_g > 0) & ~scene.ray_test(si.spawn_ray_to(q), shade)
                    ld = le * (cos_q * self.emitter_area / (dr.pi * r2))
                    w = _power_heuristic(r2 / (cos_q * self.emitter_area), cos_g / dr.pi) if self.mis else 1.0
                    local += dr.select(lit, self.terms(n, v, l, ld, kd, ks, s) * w, 0.0)

                # A cosine-distributed ray about the geometric normal: the sky where it
                # escapes; with `mis`, an emitter's light where it meets one's emitting face.
                d = mi.Frame3f(ng).to_world(_cosine_hemisphere(sampler.next_2d(shade)))
                if self.mis:
                    seen = scene.ray_intersect(si.spawn_ray(d), shade)
                    local += dr.select(shade & ~seen.is_valid(), self.sky * (kd + ks), 0.0)
                    seen_ids = _material_ids(seen, shade)
                    le = dr.gather(mi.Color3f, self.emission, seen_ids, shade & seen.is_valid())
                    cos_q = -dr.dot(seen.n, d)
                    emitting = shade & seen.is_valid() & (_max_channel(le) > 0) & (
                        (cos_q > 0) | dr.gather(mi.Bool, self.double_sided, seen_ids, shade))
                    cos_q = dr.abs(cos_q)
                    p_cosine = dr.dot(ng, d) / dr.pi
                    w = _power_heuristic(p_cosine, seen.t * seen.t / (cos_q * self.emitter_area))
                    local += dr.select(emitting, self.terms(n, v, d, le / (dr.pi * p_cosine), kd, ks, s) * w, 0.0)
                else:
                    open_sky = shade & ~scene.ray_test(si.spawn_ray(d), shade)
                    local += dr.select(open_sky, self.sky * (kd + ks), 0.0)
                radiance = dr.select(shade, radiance + weight * local, radiance)

                # The mirror ray.
                cos_v = _positive(dr.dot(n, v))
                smooth = dr.gather(mi.Float, self.smoothness, ids, shade)
                f = dr.gather(mi.Color3f, self.mirror, ids, shade)
                f = f + (smooth - f) * dr.power(1 - cos_v, 5)
                continues = shade & (depth < self.max_depth) & (_max_channel(f) > 0) & (
                    _max_channel(weight * f) >= self.min_contribution)
                mirror_dir = ray.d - 2 * dr.dot(ray.d, n) * n
                mirror_dir = dr.select(dr.dot(mirror_dir, ng) > 0, mirror_dir,
                                       ray.d - 2 * dr.dot(ray.d, ng) * ng)
                u = sampler.next_2d(shade)
                cos_h = dr.power(u.x, 1 / (s + 2))
                sin_h = dr.sqrt(_positive(1 - cos_h * cos_h))
                sin_phi, cos_phi = dr.sincos(2 * dr.pi * u.y)
                h = mi.Frame3f(n).to_world(mi.Vector3f(sin_h * cos_phi, sin_h * sin_phi, cos_h))
                glossy_dir = ray.d - 2 * dr.dot(ray.d, h) * h
                blurs = s < MAX_PBR_SHININESS
                direction = dr.select(blurs, glossy_dir, mirror_dir)
                continues &= dr.dot(direction, ng) > 0
                weight = dr.select(continues, weight * f, weight)
                depth = dr.select(continues, depth + 1, depth)
                passes = dr.select(culled, passes + 1, passes)
                next_ray = si.spawn_ray(dr.select(culled, ray.d, direction))
                ray = dr.select(continues | culled, next_ray, ray)
                active = continues | (culled & (passes < MAX_PASSES))
            return radiance, mi.Bool(True), []

    return Whitted


def _positive(x):
    """max(x, 0), written as a select: Dr.Jit's maximum becomes LLVM's fmaximum, which Debian
    12's LLVM 15 cannot compile."""
    return dr.select(x > 0, x, 0.0)


def _power_heuristic(p, q):
    """Veach's power-heuristic weight of a sample drawn with density p against one of density q."""
    return p * p / (p * p + q * q)


def _max_channel(c):
    """The largest of a colour's channels (selects, as in `_positive`)."""
    m = dr.select(c.x > c.y, c.x, c.y)
    return dr.select(m > c.z, m, c.z)


# Mitsuba's own warps take square roots through dr.maximum (`_positive`'s reason).
def _uniform_cone(u, cos_max):
    """A direction uniform in the solid angle of the cone about +Z of half-angle acos(cos_max)."""
    cos_theta = 1 - u.x * (1 - cos_max)
    sin_theta = dr.sqrt(_positive(1 - cos_theta * cos_theta))
    sin_phi, cos_phi = dr.sincos(2 * dr.pi * u.y)
    return mi.Vector3f(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta)


def _cosine_hemisphere(u):
    """A direction about +Z with density cos θ / π."""
    sin_theta = dr.sqrt(u.x)
    sin_phi, cos_phi = dr.sincos(2 * dr.pi * u.y)
    return mi.Vector3f(sin_theta * cos_phi, sin_theta * sin_phi, dr.sqrt(_positive(1 - u.x)))


def _uniform_triangle(u):
    """Barycentrics (b1, b2) uniform on a triangle."""
    root = dr.sqrt(u.x)
    return mi.Point2f(1 - root, u.y * root)


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _length(a):
    return math.sqrt(sum(x * x for x in a))
