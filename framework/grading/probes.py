"""Probe tests: the student's GLSL functions called directly, checked against float64 values.

Each probe makes its cases (hand-picked ones and seeded random ones), the GLSL that calls the
function under test, and the expected values from framework.reference (or, for O'Neil's
closed form, from the float64 closed-form model in closed_form.py). Cases are deterministic:
the random generator is seeded by the probe's name.
"""
from __future__ import annotations

import dataclasses
import json
import os
import tomllib
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from .. import reference
from ..scene import Scene, preset, scene_from_dict, scene_to_toml


@dataclass
class ProbeSet:
    includes: list[str]            # GLSL files the probe needs (the assignment's, at least)
    body: str                      # GLSL reading in0..in3 and writing `result`
    inputs: list[np.ndarray]       # (n, 4) arrays
    expected: np.ndarray           # (n, k) float64: the first k components of `result`
    calls: list[str]               # each case as a call a student can read
    scene: Scene = field(default_factory=lambda: preset("noon_horizon"))   # uniforms
    needs_table: bool = False      # bind the optical-depth table (LUT probes)
    light_samples: int = 0         # M for in-scattering probes (u_light_samples)
    scale: np.ndarray | None = None   # (n,) per-case unit of error (e.g. the sphere's radius)
    scale_name: str = ""              # that unit in words
    # Metamorphic probes change what the method reads and expect its answer to follow:
    table_scene: Scene | None = None  # whose optical-depth table is bound (None: `scene`'s)
    note: str = ""                    # said when the probe fails, before the hint
    scale_fit: tuple[float, ...] | None = None   # u_scale_fit other than the scene's
    # Sample counts to run the body with ("{samples}" in it): the answers must converge
    # towards `expected` as a quadrature does, not be the same at every count.
    sample_ladder: tuple[int, ...] = ()
    # The bound table's depths times table_factor(table_field, h, mu) at each texel: a table
    # that no exponential atmosphere has (with_other_table); () leaves the table as it is.
    table_field: tuple[float, ...] = ()


PROBES: dict[str, Callable[[np.random.Generator], ProbeSet]] = {}


def probe(function: Callable[[np.random.Generator], ProbeSet]):
    PROBES[function.__name__] = function
    return function


# The probes' random cases are seeded by the probe's name and this course-wide number: 0 in
# the staff's repository and the student release (whose students see the cases), a number
# of its own in each Gradescope archive (course/gradescope.py), so that the cases graded
# there cannot be read out of the release and answered from a table.
PROBE_SEED_VARIABLE = "ATMOS_PROBE_SEED"


def closed_form():
    """O'Neil's closed form in float64 (closed_form.py), which the staff's repository has and a
    student release does not: there the closed-form probes come stored (stored_probe)."""
    from . import closed_form as model
    return model


def make_probe(name: str) -> ProbeSet:
    stored = stored_probe(name)
    if stored is not None:
        return stored
    course_seed = int(os.environ.get(PROBE_SEED_VARIABLE, "0") or 0)
    name_seed = zlib.crc32(name.encode())
    return PROBES[name](np.random.default_rng([name_seed, course_seed] if course_seed else name_seed))


def another_world() -> Scene:
    """noon_horizon with every constant of the model changed (radii 20 and 20.6, H0 0.3, Kr
    0.003, Km 0.0015, g -0.95, ESun 16): a file that writes the course's numbers in where it
    should read its uniforms gets these probes wrong."""
    scene = preset("noon_horizon")
    camera = scene.camera
    lifted = tuple(2.0 * x for x in camera.position)
    return dataclasses.replace(
        scene, planet=dataclasses.replace(scene.planet, radius=20.0),
        atmosphere=dataclasses.replace(scene.atmosphere, radius=20.6, scale_height=0.3, rayleigh=0.003,
                                       mie=0.0015, mie_g=-0.95, sun_intensity=16.0),
        camera=dataclasses.replace(camera, position=lifted))


ANOTHER_WORLD_NOTE = ("These cases are on another world than the course's (radii 20 and 20.6, H0 0.3, Kr 0.003, "
                      "Km 0.0015, g -0.95, ESun 16): read every constant from its uniform (u_sun_intensity, "
                      "u_scale_height, atmosphere_thickness(), ...), never write the course's numbers in.")


def probe_arrays(probe_set: ProbeSet) -> dict[str, np.ndarray]:
    """A probe set as arrays and one JSON string, as a student release stores it."""
    meta = {"includes": probe_set.includes, "body": probe_set.body, "calls": probe_set.calls,
            "scene": scene_to_toml(probe_set.scene), "needs_table": probe_set.needs_table,
            "light_samples": probe_set.light_samples, "scale_name": probe_set.scale_name,
            "table_scene": None if probe_set.table_scene is None else scene_to_toml(probe_set.table_scene),
            "note": probe_set.note, "scale_fit": probe_set.scale_fit, "sample_ladder": probe_set.sample_ladder,
            "table_field": probe_set.table_field, "inputs": len(probe_set.inputs)}
    arrays = {f"input{i}": a for i, a in enumerate(probe_set.inputs)}
    arrays.update(expected=probe_set.expected, meta=np.array(json.dumps(meta)))
    if probe_set.scale is not None:
        arrays["scale"] = probe_set.scale
    return arrays


def probe_from_arrays(data) -> ProbeSet:
    meta = json.loads(str(data["meta"]))

    def scene(text):
        return None if text is None else scene_from_dict(tomllib.loads(text), "stored probe")
    return ProbeSet(meta["includes"], meta["body"], [data[f"input{i}"] for i in range(meta["inputs"])],
                    data["expected"], meta["calls"], scene(meta["scene"]), meta["needs_table"],
                    meta["light_samples"], data["scale"] if "scale" in data else None, meta["scale_name"],
                    scene(meta["table_scene"]), meta["note"],
                    None if meta["scale_fit"] is None else tuple(meta["scale_fit"]), tuple(meta["sample_ladder"]),
                    tuple(meta.get("table_field", ())))


def stored_probe(name: str) -> ProbeSet | None:
    """The probe set a student release stores for `name` (expected.py), or None where the
    grader compares with the reference solutions."""
    from .expected import ExpectedDataError, default_source, read_manifest
    try:
        source = default_source()
    except ExpectedDataError:
        return None
    if not source.stored:
        return None
    entry = read_manifest(source.folder).get("probes", {}).get(name)
    if entry is None:
        return None
    with np.load(Path(source.folder) / entry) as data:
        return probe_from_arrays(data)


def fmt(values) -> str:
    values = np.atleast_1d(np.asarray(values, dtype=np.float64))
    text = ", ".join(f"{v:.6g}" for v in values)
    return f"({text})" if len(values) > 1 else text


def rows(*columns) -> np.ndarray:
    """Pack columns (each (n,) or (n, k)) into an (n, 4) input array, zero padded."""
    parts = [np.asarray(c, dtype=np.float64).reshape(len(c), -1) for c in columns]
    packed = np.concatenate(parts, axis=1)
    return np.pad(packed, ((0, 0), (0, 4 - packed.shape[1])))


def unit_vectors(rng: np.random.Generator, n: int) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def points_in_air(rng: np.random.Generator, scene: Scene, n: int, top: float = 0.999) -> np.ndarray:
    """Points at altitudes 0.001..top (fractions of T), random directions from the centre."""
    h = rng.uniform(0.001, top, n)
    return unit_vectors(rng, n) * (scene.planet.radius + h * scene.thickness)[:, None]


def hits_planet(scene: Scene, origin, direction) -> np.ndarray:
    """Whether rays from points in the air go on into the planet (as ground_distance says)."""
    origin, direction = np.asarray(origin), np.asarray(direction)
    _, far = reference.ray_sphere(origin, direction, scene.planet.radius)
    return (np.sum(origin * direction, axis=-1) < 0) & (far > 0)


# --- assignment 1: the camera ------------------------------------------------------------

CAMERA_BODY = "result.xyz = camera_ray(in0.xy, in0.zw, in1.xyz, in2.xyz, in1.w);"


def camera_probe(pixel, resolution, forward, up, fov) -> ProbeSet:
    expected = reference.primary_ray(pixel, resolution, forward, up, fov)
    calls = [f"camera_ray(pixel={fmt(p)}, resolution={fmt(r)}, forward={fmt(f)}, up={fmt(u)}, "
             f"fov_y={v:g})" for p, r, f, u, v in zip(pixel, resolution, forward, up, fov)]
    return ProbeSet(["camera.glsl"], CAMERA_BODY,
                    [rows(pixel, resolution), rows(forward, fov), rows(up)], expected, calls)


@probe
def camera_ray_hand_picked(rng):
    """Centre, corners and edges of landscape, portrait and square images, fov 60 and 90."""
    cases = []
    for width, height in ((64, 48), (48, 64), (100, 100)):
        for px, py in ((width / 2, height / 2), (0.5, 0.5), (width - 0.5, height - 0.5),
                       (0.5, height - 0.5), (width - 0.5, height / 2), (width / 2, 0.5)):
            for forward, up, fov in (((0, 0, -1), (0, 1, 0), 60.0), ((0, 0, -1), (0, 1, 0), 90.0),
                                     ((1, 0, 0), (0, 1, 0), 45.0), ((0, -0.6, -0.8), (0, 1, 0), 60.0)):
                cases.append(((px, py), (width, height), forward, up, fov))
    return camera_probe(*(np.array([c[i] for c in cases], dtype=np.float64) for i in range(5)))


@probe
def camera_ray_random(rng):
    """Random cameras: any forward, an up that is not orthogonal to it, any fov and image."""
    n = 160
    resolution = np.stack([rng.integers(16, 1025, n), rng.integers(16, 1025, n)], axis=1).astype(float)
    pixel = np.floor(rng.uniform(0, 1, (n, 2)) * resolution) + 0.5
    forward = unit_vectors(rng, n)
    up = unit_vectors(rng, n)
    up = np.where((np.abs(np.sum(up * forward, axis=1)) > 0.95)[:, None], np.cross(forward, up) + up, up)
    up = up / np.linalg.norm(up, axis=1, keepdims=True)
    return camera_probe(pixel, resolution, forward, up, rng.uniform(10, 120, n))


# --- assignment 2: ray-sphere -------------------------------------------------------------

RAY_SPHERE_BODY = "result.xy = ray_sphere(in0.xyz, in1.xyz, in0.w);"


def ray_sphere_probe(origin, direction, radius) -> ProbeSet:
    t0, t1 = reference.ray_sphere(origin, direction, radius)
    calls = [f"ray_sphere(origin={fmt(o)}, dir={fmt(d)}, radius={r:g})"
             for o, d, r in zip(origin, direction, radius)]
    return ProbeSet(["ray_sphere.glsl"], RAY_SPHERE_BODY, [rows(origin, radius), rows(direction)],
                    np.stack([t0, t1], axis=1), calls, scale=np.asarray(radius, dtype=np.float64),
                    scale_name="radii")


def well_conditioned(origin, direction, radius) -> np.ndarray:
    """Rays that are clearly hits or clearly misses (not within 1% of tangent)."""
    b = np.sum(origin * direction, axis=1)
    closest = np.linalg.norm(origin - b[:, None] * direction, axis=1)
    return np.abs(closest - radius) > 0.01 * radius


@probe
def ray_sphere_outside(rng):
    """Origins outside the sphere (1.2 to 50 radii): hits, misses and spheres behind."""
    n = 400
    radius = rng.choice([1.0, 10.0, 10.25, 6360.0], n)
    origin = unit_vectors(rng, n) * (radius * rng.uniform(1.2, 50, n))[:, None]
    target = unit_vectors(rng, n) * (radius * rng.uniform(0, 0.98, n))[:, None]
    direction = np.where(rng.uniform(size=(n, 1)) < 0.7, target - origin, unit_vectors(rng, n))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    keep = well_conditioned(origin, direction, radius)
    return ray_sphere_probe(origin[keep][:160], direction[keep][:160], radius[keep][:160])


@probe
def ray_sphere_inside(rng):
    """Origins inside the sphere (including its centre): one root behind, one ahead."""
    n = 120
    radius = rng.choice([1.0, 10.0, 10.25, 6420.0], n)
    origin = unit_vectors(rng, n) * (radius * rng.uniform(0.0, 0.99, n))[:, None]
    origin[:4] = 0.0
    return ray_sphere_probe(origin, unit_vectors(rng, n), radius)


@probe
def ray_sphere_tangent_and_surface(rng):
    """Exactly tangent rays, and origins exactly on the sphere looking in, out and along it."""
    cases = []
    for r in (1.0, 10.0, 4.0, 6360.0):
        cases += [((0, r, -5 * r), (0, 0, 1), r), ((r, 0, 3 * r), (0, 0, -1), r),
                  ((0, 0, r), (0, 0, -1), r), ((0, 0, r), (0, 0, 1), r), ((0, r, 0), (1, 0, 0), r),
                  ((0, -r, 0), (0, 0.6, 0.8), r), ((r, 0, 0), (-0.8, 0.6, 0), r)]
    origin, direction, radius = (np.array([c[i] for c in cases], dtype=np.float64) for i in range(3))
    return ray_sphere_probe(origin, direction, radius)


@probe
def ray_sphere_far_camera(rng):
    """A camera 1e3 to 1e4 radii away aimed at the sphere: b^2 - c cancels catastrophically
    in float32 there, so only a stable discriminant gets the distances right."""
    n = 80
    radius = np.full(n, 10.0)
    distance = radius * rng.uniform(1e3, 1e4, n)
    axis = unit_vectors(rng, n)
    offset = np.cross(axis, unit_vectors(rng, n))
    offset *= (rng.uniform(0, 0.9, n) * radius / np.linalg.norm(offset, axis=1))[:, None]
    origin = axis * distance[:, None]
    direction = offset - origin
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return ray_sphere_probe(origin, direction, radius)


# --- assignment 3: terrain ---------------------------------------------------------------

@probe
def surface_radiance_lambert(rng):
    """Ie at random surface points, suns above (three in four) and below the local horizon,
    random sunlight, on another world than the course's (another_world). Below the horizon
    Ie = 0, so a function returning 0 must be right in fewer than half the cases under any seed."""
    scene = another_world()
    n = 160
    normal = unit_vectors(rng, n)
    point = normal * scene.planet.radius
    sun = unit_vectors(rng, n)
    day = np.arange(n) < 3 * n // 4
    sun[day] *= np.where(np.sum(normal[day] * sun[day], axis=1) < 0.0, -1.0, 1.0)[:, None]
    sunlight = rng.uniform(0.05, 1.0, (n, 3))
    cos_sun = np.sum(normal * sun, axis=1)
    expected = (reference.terrain_albedo(normal) / np.pi * scene.atmosphere.sun_intensity
                * sunlight * np.maximum(cos_sun, 0.0)[:, None])
    calls = [f"surface_radiance(p={fmt(p)}, sun_dir={fmt(s)}, sunlight={fmt(t)})"
             for p, s, t in zip(point, sun, sunlight)]
    return ProbeSet(["terrain.glsl"], "result.xyz = surface_radiance(in0.xyz, in1.xyz, in2.xyz);",
                    [rows(point), rows(sun), rows(sunlight)], expected, calls, scene, note=ANOTHER_WORLD_NOTE)


@probe
def seen_through_air(rng):
    """I'v = Iv + Ie exp(-t(Pa Pb)) on random radiances and transmittances."""
    n = 80
    inscattered, surface = rng.uniform(0, 3, (n, 3)), rng.uniform(0, 3, (n, 3))
    view = rng.uniform(0, 1, (n, 3))
    calls = [f"seen_through_air(in_scattered={fmt(a)}, surface={fmt(b)}, view_transmittance={fmt(c)})"
             for a, b, c in zip(inscattered, surface, view)]
    return ProbeSet(["terrain.glsl"], "result.xyz = seen_through_air(in0.xyz, in1.xyz, in2.xyz);",
                    [rows(inscattered), rows(surface), rows(view)], inscattered + surface * view, calls)


# --- assignment 4: the slow integral -------------------------------------------------------

def phase_probe(cos_theta, g) -> ProbeSet:
    calls = [f"phase(cos_theta={c:.6g}, g={gg:g})" for c, gg in zip(cos_theta, g)]
    return ProbeSet(["scattering_slow.glsl"], "result.x = phase(in0.x, in0.y);",
                    [rows(cos_theta, g)], reference.phase(cos_theta, g)[:, None], calls)


@probe
def phase_function(rng):
    """F(theta, g) for Rayleigh (g = 0) and Mie (g from -0.99 to -0.5, and positive g)."""
    g = np.repeat([0.0, -0.5, -0.75, -0.9, -0.99, 0.5, 0.75], 16)
    cos_theta = np.concatenate([[-1.0, 1.0, 0.0], rng.uniform(-1, 1, len(g) - 3)])
    return phase_probe(cos_theta, g)


@probe
def phase_near_g_minus_one(rng):
    """F near its peak for g = -0.999 and -0.9999, where 1 + g^2 - 2 g cos cancels in float32."""
    g = np.repeat([-0.999, -0.9999], 8)
    cos_theta = np.tile([-1.0, -0.99999, -0.9999, -0.999, -0.99, -0.9, 0.0, 1.0], 2)
    return phase_probe(cos_theta, g)


@probe
def density_profile(rng):
    """rho(h) = exp(-h / H0) over altitudes below, inside and above the atmosphere."""
    h = np.concatenate([[0.0, 1.0, 0.25], rng.uniform(-0.1, 1.5, 37)])
    calls = [f"density(h={v:.6g})" for v in h]
    scene = preset("noon_horizon")
    return ProbeSet(["scattering_slow.glsl"], "result.x = density(in0.x);", [rows(h)],
                    np.exp(-h / scene.atmosphere.scale_height)[:, None], calls, scene)


def segments_in_air(rng, scene: Scene, n: int):
    """Random segments a -> b whose straight path stays in the air, at least 5% of the
    atmosphere's thickness long (shorter ones are below what float32 ends resolve to 1e-3)."""
    a = points_in_air(rng, scene, 4 * n)
    u = unit_vectors(rng, 4 * n)
    _, to_top = reference.ray_sphere(a, u, scene.atmosphere.radius)
    length = rng.uniform(0.02, 1.0, 4 * n) * to_top
    clear = ~hits_planet(scene, a, u) & (length >= 0.05 * scene.thickness)
    return a[clear][:n], u[clear][:n], length[clear][:n]


@probe
def optical_depth_slow_segments(rng):
    """D(a b) by the student's sum with 512 samples, against Gauss-Legendre in float64."""
    scene = preset("noon_horizon")
    a, u, length = segments_in_air(rng, scene, 60)
    b = a + u * length[:, None]
    samples = np.full(len(a), 512.0)
    calls = [f"optical_depth_slow(a={fmt(p)}, b={fmt(q)}, samples=512)" for p, q in zip(a, b)]
    expected = reference.optical_depth(scene, a, u, length, order=96)[:, None]
    return ProbeSet(["scattering_slow.glsl"], "result.x = optical_depth_slow(in0.xyz, in1.xyz, int(in1.w));",
                    [rows(a), rows(b, samples)], expected, calls, scene)


def paths_to_top(rng, function: str, includes: list[str], count: int, extra: str = "",
                 clear_of_tangent: bool = False) -> ProbeSet:
    """D(p -> top) by `function(p, dir{extra})` from points in the air, along directions whose
    path stays in the air, against Gauss-Legendre in float64; `clear_of_tangent` leaves out
    what the 64 x 256 table cannot resolve (see between_probe)."""
    scene = preset("noon_horizon")
    p = points_in_air(rng, scene, 4 * count)
    u = unit_vectors(rng, 4 * count)
    to_top = reference.ray_sphere(p, u, scene.atmosphere.radius)[1]
    # Paths at least 5% of the thickness long: shorter ones are below what float32 ends resolve.
    keep = ~hits_planet(scene, p, u) & (to_top >= 0.05 * scene.thickness)
    if clear_of_tangent:
        keep &= ~grazes_the_planet(scene, p, u) & (
            np.linalg.norm(p, axis=1) < scene.planet.radius + TABLE_TOP * scene.thickness)
    p, u = p[keep][:count], u[keep][:count]
    calls = [f"{function}(p={fmt(a)}, dir={fmt(b)}{extra})" for a, b in zip(p, u)]
    expected = reference.optical_depth_to_top(scene, p, u, order=96)[:, None]
    return ProbeSet(includes, f"result.x = {function}(in0.xyz, in1.xyz{extra});", [rows(p), rows(u)],
                    expected, calls, scene, needs_table="scattering_lut.glsl" in includes)


@probe
def optical_depth_to_sun_slow_paths(rng):
    """D(P Pc) from points in the air towards suns that the planet does not hide."""
    return paths_to_top(rng, "optical_depth_to_sun_slow", ["scattering_slow.glsl"], 60, ", 512")


def limb_direction(rng, scene: Scene, eye: np.ndarray) -> np.ndarray:
    """A unit direction from `eye` (outside the atmosphere) whose line passes the planet's
    centre at a distance between Ri and Ro: a ray that grazes the limb through the air."""
    r = np.linalg.norm(eye)
    closest = rng.uniform(scene.planet.radius + 0.01 * scene.thickness, scene.atmosphere.radius - 0.01 * scene.thickness)
    side = unit_vectors(rng, 1)[0]
    side -= np.dot(side, eye) / r * eye / r
    side /= np.linalg.norm(side)
    sin_angle = closest / r
    return np.sqrt(1.0 - sin_angle ** 2) * (-eye / r) + sin_angle * side


def view_rays(rng, scene: Scene, n: int, shadowed: bool, aligned: bool = False, limb: bool = False):
    """Rays from cameras on the ground, in the air and in space, with their view segments
    (as render.frag computes them); `shadowed` picks rays whose segment crosses the planet's
    shadow, with suns near and below the horizon, or rays entirely in sunlight; `aligned`
    sunlit rays within a few degrees of the sun or of the opposite direction (where the Mie
    phase function tells the two apart); `limb` rays from cameras in space that graze the
    planet's limb (the eye is not Pa, and the segment passes below its ends)."""
    cameras, dirs, suns, starts, ends = [], [], [], [], []
    while len(cameras) < n:
        kind = 2 if limb else rng.integers(3)
        altitude = (0.0005, rng.uniform(0.01, 0.9), rng.uniform(1.5, 40))[kind]
        up = unit_vectors(rng, 1)[0]
        eye = up * (scene.planet.radius + altitude * scene.thickness)
        d = unit_vectors(rng, 1)[0]
        if limb:
            d = limb_direction(rng, scene, eye)
        elif kind == 2:
            d = -up + 0.3 * unit_vectors(rng, 1)[0]
            d /= np.linalg.norm(d)
        sun = unit_vectors(rng, 1)[0]
        if shadowed:
            sun = sun - (np.dot(sun, up) + rng.uniform(0.0, 0.3)) * up
            sun /= np.linalg.norm(sun)
        if aligned:
            d = rng.choice([-1.0, 1.0]) * sun + 0.05 * unit_vectors(rng, 1)[0]
            d /= np.linalg.norm(d)
        t0, t1 = reference.ray_sphere(eye, d, scene.atmosphere.radius)
        if t1 <= 0:
            continue
        t_start, t_end = max(t0, 0.0), t1
        if hits_planet(scene, eye, d):
            t_end = max(reference.ray_sphere(eye, d, scene.planet.radius)[0], 0.0)
        length = t_end - t_start
        s_in, s_out = reference.shadow_interval(scene.with_sun(sun), eye + t_start * d, d, length)
        lit = length - (s_out - s_in)
        # Shadowed rays are partly lit (20% to 80%), so that both parts count.
        if (0.2 * length < lit < 0.8 * length) != shadowed or (not shadowed and lit < length) or length < 1e-2:
            continue
        cameras.append(eye), dirs.append(d), suns.append(sun), starts.append(t_start), ends.append(t_end)
    return np.array(cameras), np.array(dirs), np.array(suns), np.array(starts), np.array(ends)


def in_scattering_probe(rng, function: str, shadowed: bool, output: str, includes: list[str],
                        samples: int, light_samples: int = 0, model=None, aligned: bool = False,
                        limb: bool = False, scene: Scene | None = None) -> ProbeSet:
    """Radiance (output "radiance") or view transmittance ("transmittance") of an in-scattering
    function on random rays (see view_rays) of `scene` (default: noon_horizon's), against the
    float64 reference (or `model`). The limb rays are drawn in another world than the
    course's (another_world)."""
    scene = scene or (another_world() if limb else preset("noon_horizon"))
    n = 40
    eye, d, sun, t_start, t_end = view_rays(rng, scene, n, shadowed, aligned, limb)
    radiance, transmittance = np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        evaluate = model or reference.in_scattering
        radiance[i], transmittance[i] = evaluate(scene.with_sun(sun[i]), eye[i], d[i], t_start[i], t_end[i])
    extra = f", {light_samples}" if light_samples else ""
    call = f"{function}(eye, dir, t_start, t_end, sun_dir, {samples}{extra}, view_transmittance)"
    target = "result.xyz = " + ("value;" if output == "radiance" else "view_transmittance;")
    body = (f"vec3 view_transmittance;\nvec3 value = {function}(in0.xyz, in1.xyz, in0.w, in1.w, "
            f"in2.xyz, {samples}{extra}, view_transmittance);\n{target}")
    calls = [f"{call} with eye={fmt(e)}, dir={fmt(v)}, t_start={a:.6g}, t_end={b:.6g}, sun_dir={fmt(s)}"
             for e, v, a, b, s in zip(eye, d, t_start, t_end, sun)]
    expected = radiance if output == "radiance" else transmittance
    return ProbeSet(includes, body, [rows(eye, t_start), rows(d, t_end), rows(sun)], expected, calls,
                    scene, needs_table="scattering_lut.glsl" in includes, note=ANOTHER_WORLD_NOTE if limb else "")


@probe
def in_scattering_slow_sunlit(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "radiance", ["scattering_slow.glsl"], 128, 128)


@probe
def in_scattering_slow_shadowed(rng):
    return in_scattering_probe(rng, "in_scattering_slow", True, "radiance", ["scattering_slow.glsl"], 128, 128)


@probe
def in_scattering_slow_towards_and_away_from_the_sun(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "radiance", ["scattering_slow.glsl"], 128, 128,
                               aligned=True)


@probe
def in_scattering_slow_limb(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "radiance", ["scattering_slow.glsl"], 128, 128,
                               limb=True)


@probe
def in_scattering_slow_follows_its_samples(rng):
    """Sunlit rays at N = M = 2 and N = M = 8 against the converged float64 integral."""
    probe_set = in_scattering_probe(rng, "in_scattering_slow", False, "radiance", ["scattering_slow.glsl"], 0)
    body = probe_set.body.replace("in2.xyz, 0, view_transmittance", "in2.xyz, {samples}, {samples}, view_transmittance")
    return dataclasses.replace(probe_set, body=body, sample_ladder=(2, 8))


@probe
def in_scattering_slow_transmittance(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "transmittance", ["scattering_slow.glsl"], 128, 128)


# --- assignment 5: the lookup table --------------------------------------------------------

LUT = ["scattering_lut.glsl"]

# Every LUT probe binds the table of another atmosphere (scale height 0.6 instead of the
# scene's 0.25): its depths differ from the scene's by a factor that changes with altitude
# and angle, so a LUT that reads its table follows it, and one that integrates the depths
# itself (rescaled by a table read or not) does not. The table's depths are also multiplied by
# a smooth field over (h, mu) that grows by half from the ground to the top and undulates with
# random phases drawn from the course seed (table_factor), so that no atmosphere with a few
# parameters has it: a file that reads a few texels to fit the table's scale height (and a
# growth) and integrates with them does not follow it either. The expected values are what the
# lookups give on that table (its depths to the top, their differences by the subtraction
# trick), with the scene's own density and coefficients for the scattering.
OTHER_TABLE_GROWTH = 0.5       # the field's rise from the ground to the top
OTHER_TABLE_WAVES = 0.12       # the amplitude of each of its two undulations: its slope stays
                               # below the depth's own fall, so a difference of lookups stays > 0
OTHER_TABLE_NOTE = ("The table bound in this test holds the depths of another atmosphere (scale height 0.6), "
                    "multiplied by a smooth field over altitude and angle that no atmosphere has: the answer "
                    "must follow the table, as a lookup-table method does.")


def other_table_scene(scene: Scene) -> Scene:
    return dataclasses.replace(scene, atmosphere=dataclasses.replace(scene.atmosphere, scale_height=0.6))


def other_table_field() -> tuple[float, ...]:
    """The field's four phases (radians), drawn from the course seed (make_probe)."""
    course_seed = int(os.environ.get(PROBE_SEED_VARIABLE, "0") or 0)
    return tuple(float(v) for v in np.random.default_rng([zlib.crc32(b"other table"), course_seed])
                 .uniform(0.0, 2.0 * np.pi, 4))


def table_factor(field: tuple[float, ...], h, mu) -> np.ndarray:
    """1 + OTHER_TABLE_GROWTH h + OTHER_TABLE_WAVES sum_k sin(k pi h + a_k) cos(k pi (mu + 1) / 2 + b_k),
    k = 1, 2, with field = (a_1, b_1, a_2, b_2): h in [0, 1] (fraction of T), mu in [-1, 1]."""
    h, mu = np.asarray(h, dtype=np.float64), np.asarray(mu, dtype=np.float64)
    waves = sum(np.sin(k * np.pi * h + field[2 * k - 2]) * np.cos(k * np.pi * (mu + 1.0) / 2.0 + field[2 * k - 1])
                for k in (1, 2))
    return 1.0 + OTHER_TABLE_GROWTH * h + OTHER_TABLE_WAVES * waves


def with_other_table(probe_set: ProbeSet) -> ProbeSet:
    note = " ".join(filter(None, [probe_set.note, OTHER_TABLE_NOTE]))
    return dataclasses.replace(probe_set, table_scene=other_table_scene(probe_set.scene), note=note,
                               table_field=other_table_field())


def other_table_to_top(scene: Scene, p, u) -> np.ndarray:
    """D(p -> top) along u as the other table holds it: other_table_scene(scene)'s depth times
    the table's field at (h, mu), h the altitude of p (fraction of T), mu = u . p / |p|."""
    p, u = np.atleast_2d(np.asarray(p, dtype=np.float64)), np.atleast_2d(np.asarray(u, dtype=np.float64))
    r = np.linalg.norm(p, axis=-1)
    h = (r - scene.planet.radius) / scene.thickness
    mu = np.sum(p * u, axis=-1) / r
    return (reference.optical_depth_to_top(other_table_scene(scene), p, u, order=96)
            * table_factor(other_table_field(), h, mu))


def other_table_depths(scene: Scene, a, b) -> np.ndarray:
    """D(a b) by the subtraction trick on the other table: along u = (b - a) / |b - a| where
    that line stays in the air, else along -u from b, clamped at 0."""
    a, b = np.atleast_2d(np.asarray(a, dtype=np.float64)), np.atleast_2d(np.asarray(b, dtype=np.float64))
    u = (b - a) / np.linalg.norm(b - a, axis=-1, keepdims=True)
    upward = other_table_to_top(scene, a, u) - other_table_to_top(scene, b, u)
    downward = other_table_to_top(scene, b, -u) - other_table_to_top(scene, a, -u)
    return np.maximum(np.where(hits_planet(scene, a, u), downward, upward), 0.0)


def lut_reading_another_table(scene: Scene, eye, direction, t_start: float, t_end: float, samples: int = 512):
    """(radiance, view transmittance) of the LUT method on the other table, with this scene's
    density and coefficients; the outer integral converged by the midpoint rule, samples in
    the planet's shadow skipped, D(Pa P) by the subtraction trick along the direction whose
    path stays in the air."""
    eye, direction = np.asarray(eye, dtype=np.float64), np.asarray(direction, dtype=np.float64)
    step = (t_end - t_start) / samples
    s = (np.arange(samples) + 0.5) * step
    p = eye + (t_start + s)[:, None] * direction
    pa = eye + t_start * direction
    sun_dir = np.asarray(scene.sun.direction, dtype=np.float64)
    towards_ground = bool(hits_planet(scene, pa[None], direction[None])[0])
    away = np.broadcast_to(-direction if towards_ground else direction, p.shape)
    at_camera = other_table_to_top(scene, pa, away[:1])[0]
    here = other_table_to_top(scene, p, away)
    view = np.maximum(here - at_camera if towards_ground else at_camera - here, 0.0)
    depth = other_table_to_top(scene, p, np.broadcast_to(sun_dir, p.shape)) + view
    along = p @ sun_dir
    lit = ~((along < 0.0) & (np.linalg.norm(p - along[:, None] * sun_dir, axis=1) < scene.planet.radius))
    extinction = reference.extinction(scene.atmosphere)
    rho = reference.density(scene, np.linalg.norm(p, axis=1)) * lit
    total = (rho[:, None] * np.exp(-depth[:, None] * extinction)).sum(axis=0) * step / scene.thickness
    transmittance = np.exp(-extinction * other_table_depths(scene, pa, eye + t_end * direction)[0])
    a = scene.atmosphere
    cos_theta = float(np.dot(sun_dir, -direction))
    scattering = (reference.rayleigh_coefficients(a) * reference.phase(cos_theta, 0.0)
                  + a.mie * reference.phase(cos_theta, a.mie_g))
    return a.sun_intensity * scattering * total, transmittance


@probe
def optical_depth_lut_paths(rng):
    """D(p -> top) from the table, for paths that stay in the air."""
    probe_set = paths_to_top(rng, "optical_depth_lut", LUT, 80, clear_of_tangent=True)
    p, u = probe_set.inputs[0][:, :3], probe_set.inputs[1][:, :3]
    expected = other_table_to_top(probe_set.scene, p, u)[:, None]
    return with_other_table(dataclasses.replace(probe_set, expected=expected))


def grazes_the_planet(scene: Scene, origin, direction, height: float = 0.5) -> np.ndarray:
    """Rays that pass ahead of `origin` within `height` (fraction of T) above the planet
    without meeting it: where the 64 x 256 table's uniform mu cannot resolve D (it changes
    fastest at the tangent), so that a difference of two lookups is off by up to 12% at 0.05 T
    and 3.5% at 0.2 T."""
    along = np.sum(origin * direction, axis=-1)
    closest = np.linalg.norm(origin - along[:, None] * direction, axis=-1)
    return (along < 0) & (closest >= scene.planet.radius) & (closest < scene.planet.radius + height * scene.thickness)


# Above this altitude (fraction of T) D(h, mu) near the horizontal goes as sqrt(1 - h), which
# the table's linear interpolation between rows 1/63 apart does not follow (1e-2 off).
TABLE_TOP = 0.95


def between_probe(rng, function: str, includes: list[str], towards_ground: bool, model=None,
                  clear_of_tangent: bool = False) -> ProbeSet:
    """D(a b) for segments whose straight continuation beyond b does (towards_ground) or does
    not go into the planet, against the float64 integral (or `model`); `clear_of_tangent`
    leaves out what the 64 x 256 table cannot resolve: lines that graze the planet
    (grazes_the_planet) in either direction, and ends above TABLE_TOP."""
    scene = preset("noon_horizon")
    a = points_in_air(rng, scene, 800)
    u = unit_vectors(rng, 800)
    goes_down = hits_planet(scene, a, u)
    far = np.where(goes_down, reference.ray_sphere(a, u, scene.planet.radius)[0],
                   reference.ray_sphere(a, u, scene.atmosphere.radius)[1])
    length = rng.uniform(0.05, 0.95, 800) * far
    keep = goes_down == towards_ground
    if clear_of_tangent:
        b = a + u * length[:, None]
        below_the_top = np.maximum(np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)) < (
            scene.planet.radius + TABLE_TOP * scene.thickness)
        keep &= ~grazes_the_planet(scene, a, u) & ~grazes_the_planet(scene, b, -u) & below_the_top
    a, u, length = a[keep][:60], u[keep][:60], length[keep][:60]
    b = a + u * length[:, None]
    expected = (model(scene, a, b) if model else reference.optical_depth(scene, a, u, length, order=96))
    calls = [f"{function}(a={fmt(p)}, b={fmt(q)})" for p, q in zip(a, b)]
    return ProbeSet(includes, f"result.x = {function}(in0.xyz, in1.xyz);", [rows(a), rows(b)],
                    np.asarray(expected)[:, None], calls, scene, needs_table="scattering_lut.glsl" in includes)


@probe
def optical_depth_between_lut_upwards(rng):
    return with_other_table(between_probe(rng, "optical_depth_between_lut", LUT, False, other_table_depths,
                                          clear_of_tangent=True))


@probe
def optical_depth_between_lut_towards_ground(rng):
    return with_other_table(between_probe(rng, "optical_depth_between_lut", LUT, True, other_table_depths,
                                          clear_of_tangent=True))


def in_scattering_lut_probe(rng, shadowed: bool = False, output: str = "radiance", limb: bool = False) -> ProbeSet:
    return with_other_table(in_scattering_probe(rng, "in_scattering_lut", shadowed, output, LUT, 128,
                                                model=lut_reading_another_table, limb=limb))


@probe
def in_scattering_lut_sunlit(rng):
    return in_scattering_lut_probe(rng)


@probe
def in_scattering_lut_shadowed(rng):
    return in_scattering_lut_probe(rng, shadowed=True)


@probe
def in_scattering_lut_limb(rng):
    return in_scattering_lut_probe(rng, limb=True)


@probe
def in_scattering_lut_transmittance(rng):
    return in_scattering_lut_probe(rng, output="transmittance")


# --- assignment 6: O'Neil's closed form -------------------------------------------------------

CLOSED = ["scattering_closed_form.glsl"]


@probe
def scale_function(rng):
    """scale(cos) over O'Neil's fitted range (0..90 degrees) and beyond it."""
    scene = preset("noon_horizon")
    cos_angle = np.concatenate([[1.0, 0.0, -1.0, 0.5], rng.uniform(-1, 1, 60)])
    calls = [f"scale(cos_angle={c:.6g})" for c in cos_angle]
    return ProbeSet(CLOSED, "result.x = scale(in0.x);", [rows(cos_angle)],
                    closed_form().scale(scene, cos_angle)[:, None], calls, scene)


@probe
def optical_depth_closed_form_paths(rng):
    """rho(h) scale(mu) at random points and directions (above the local horizon)."""
    scene = preset("noon_horizon")
    p = points_in_air(rng, scene, 80)
    u = unit_vectors(rng, 80)
    mu = np.sum(p * u, axis=1) / np.linalg.norm(p, axis=1)
    u = np.where((mu < 0)[:, None], u - 2 * (mu[:, None] * p / np.linalg.norm(p, axis=1, keepdims=True)), u)
    calls = [f"optical_depth_closed_form(p={fmt(a)}, dir={fmt(b)})" for a, b in zip(p, u)]
    return ProbeSet(CLOSED, "result.x = optical_depth_closed_form(in0.xyz, in1.xyz);", [rows(p), rows(u)],
                    closed_form().optical_depth(scene, p, u)[:, None], calls, scene)


@probe
def optical_depth_between_closed_form_upwards(rng):
    return between_probe(rng, "optical_depth_between_closed_form", CLOSED, False, closed_form().optical_depth_between)


@probe
def optical_depth_between_closed_form_towards_ground(rng):
    return between_probe(rng, "optical_depth_between_closed_form", CLOSED, True, closed_form().optical_depth_between)


@probe
def in_scattering_closed_form_sunlit(rng):
    return in_scattering_probe(rng, "in_scattering_closed_form", False, "radiance", CLOSED, 512,
                               model=closed_form().in_scattering)


@probe
def in_scattering_closed_form_twilight(rng):
    return in_scattering_probe(rng, "in_scattering_closed_form", True, "radiance", CLOSED, 512,
                               model=closed_form().in_scattering)


# scale() coefficients other than O'Neil's (his c0 raised by 0.3, c2 lowered by 10%): a
# closed form built on scale() follows them, one that integrates the depths does not.
PERTURBED_SCALE_FIT = (0.3 - 0.00287, 0.459, 0.9 * 3.83, -6.80, 5.25)


@probe
def optical_depth_closed_form_follows_scale(rng):
    probe_set = optical_depth_closed_form_paths(rng)
    p, u = probe_set.inputs[0][:, :3], probe_set.inputs[1][:, :3]
    expected = closed_form().optical_depth(probe_set.scene, p, u, PERTURBED_SCALE_FIT)[:, None]
    return dataclasses.replace(probe_set, expected=expected, scale_fit=PERTURBED_SCALE_FIT)


@probe
def in_scattering_closed_form_follows_scale(rng):
    def model(scene, *ray):
        return closed_form().in_scattering(scene, *ray, coefficients=PERTURBED_SCALE_FIT)
    probe_set = in_scattering_probe(rng, "in_scattering_closed_form", False, "radiance", CLOSED, 512, model=model)
    return dataclasses.replace(probe_set, scale_fit=PERTURBED_SCALE_FIT)


@probe
def in_scattering_closed_form_limb(rng):
    return in_scattering_probe(rng, "in_scattering_closed_form", False, "radiance", CLOSED, 512,
                               model=closed_form().in_scattering, limb=True)


@probe
def in_scattering_closed_form_transmittance(rng):
    return in_scattering_probe(rng, "in_scattering_closed_form", False, "transmittance", CLOSED, 512,
                               model=closed_form().in_scattering)



# The bonus assignments' probes (framework/grading/bonus_probes/) register themselves here.
from . import bonus_probes  # noqa: E402,F401  (after every name they use is defined)
