"""The case generators the assignments' probes share: points and directions in the air, view
rays of every kind, segments and paths, another world than the course's, and the jitter that
moves a hand-picked case within its class."""
from __future__ import annotations

import dataclasses
import itertools
from typing import Callable

import numpy as np

from ... import reference
from ...scene import Scene, preset
from .base import ProbeSet, fmt, rows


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


SIGNED_PERMUTATIONS = tuple(np.diag(signs) @ np.eye(3)[list(order)]
                            for order in itertools.permutations(range(3))
                            for signs in itertools.product((1.0, -1.0), repeat=3))


def signed_permutation(rng: np.random.Generator) -> np.ndarray:
    """One of the 48 rotations and reflections that permute the axes and flip their signs: it
    moves a hand-picked case (a tangent ray, an origin on a sphere, a line along the sun) to
    another of its class and keeps every coordinate exact in float32."""
    return SIGNED_PERMUTATIONS[rng.integers(len(SIGNED_PERMUTATIONS))]


def rotation(rng: np.random.Generator) -> np.ndarray:
    """A random rotation (a proper orthogonal 3 x 3 matrix, uniform over rotations)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def level_directions(rng: np.random.Generator, up: np.ndarray, n: int) -> np.ndarray:
    """n random unit directions in the local horizontal at `up` (the plane normal to it; one
    unit vector, or n of them, one a direction)."""
    level = unit_vectors(rng, n)
    level -= np.sum(level * up, axis=-1, keepdims=True) * up
    return level / np.linalg.norm(level, axis=1, keepdims=True)


def jittered(rng: np.random.Generator, values, fraction: float) -> np.ndarray:
    """Each value times a factor drawn from [1 - fraction, 1 + fraction] (its sign and, for
    fraction < 1, its side of 0 kept)."""
    values = np.asarray(values, dtype=np.float64)
    return values * rng.uniform(1.0 - fraction, 1.0 + fraction, values.shape)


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


def course_expectations(scene: Scene, expected_on: Callable[[Scene], np.ndarray]) -> dict[str, np.ndarray]:
    """The expected values `expected_on` gives on another world (`scene`) with one constant at
    a time set back to the course's (noon_horizon's), keyed by that constant in a message's
    words: a file that writes the course's number in where it should read the uniform answers
    these values. Not g: away from the sun the Mie light of g = -0.99 is too faint to tell from
    none, so that a file without the Mie term would seem to have written g in."""
    course = preset("noon_horizon")
    world, home = scene.atmosphere, course.atmosphere
    replace = dataclasses.replace
    one_at_a_time = {
        f"radii {course.planet.radius:g} and {home.radius:g}":
            replace(scene, planet=replace(scene.planet, radius=course.planet.radius),
                    atmosphere=replace(world, radius=home.radius)),
        f"H0 {home.scale_height:g}": replace(scene, atmosphere=replace(world, scale_height=home.scale_height)),
        f"Kr {home.rayleigh:g}": replace(scene, atmosphere=replace(world, rayleigh=home.rayleigh)),
        f"Km {home.mie:g}": replace(scene, atmosphere=replace(world, mie=home.mie)),
        f"ESun {home.sun_intensity:g}": replace(scene, atmosphere=replace(world, sun_intensity=home.sun_intensity)),
    }
    return {name: expected_on(changed) for name, changed in one_at_a_time.items()}


def segments_in_air(rng, scene: Scene, n: int):
    """Random segments a -> b whose straight path stays in the air, at least 5% of the
    atmosphere's thickness long (shorter ones are below what float32 ends resolve to 1e-3)."""
    a = points_in_air(rng, scene, 4 * n)
    u = unit_vectors(rng, 4 * n)
    _, to_top = reference.ray_sphere(a, u, scene.atmosphere.radius)
    length = rng.uniform(0.02, 1.0, 4 * n) * to_top
    clear = ~hits_planet(scene, a, u) & (length >= 0.05 * scene.thickness)
    return a[clear][:n], u[clear][:n], length[clear][:n]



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


def limb_directions(rng, scene: Scene, eye: np.ndarray) -> np.ndarray:
    """Unit directions from the eyes (m, 3), outside the atmosphere, whose lines pass the planet's
    centre at a distance between Ri and Ro: rays that graze the limb through the air."""
    r = np.linalg.norm(eye, axis=1, keepdims=True)
    closest = rng.uniform(scene.planet.radius + 0.01 * scene.thickness,
                          scene.atmosphere.radius - 0.01 * scene.thickness, (len(eye), 1))
    side = unit_vectors(rng, len(eye))
    side -= np.sum(side * eye, axis=1, keepdims=True) / r * eye / r
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    sin_angle = closest / r
    return np.sqrt(1.0 - sin_angle ** 2) * (-eye / r) + sin_angle * side


# How far (fraction of T) a view ray's line keeps from touching the planet ahead of the eye:
# within float32 rounding of the tangent (|closest - Ri| ~ 1e-6 at Ri = 10) a float32 file and
# the float64 reference decide the ray's side apart (it meets the ground, or passes above it),
# and O'Neil's closed form, above all with other scale() coefficients, is not continuous there.
TANGENT_MARGIN = 1e-4


def near_a_tangent(scene: Scene, eye, direction, margin: float = TANGENT_MARGIN) -> np.ndarray:
    """Rays whose line, ahead of the eye, passes within `margin` (fraction of T) of the
    planet's surface, above or below it."""
    eye, direction = np.asarray(eye, dtype=np.float64), np.asarray(direction, dtype=np.float64)
    along = np.sum(eye * direction, axis=-1)
    closest = np.linalg.norm(eye - along[..., None] * direction, axis=-1)
    return (along < 0) & (np.abs(closest - scene.planet.radius) < margin * scene.thickness)


def view_rays(rng, scene: Scene, n: int, shadowed: bool, aligned: bool = False, limb: bool = False):
    """Rays from cameras on the ground, in the air and in space, with their view segments
    (as render.frag computes them); `shadowed` picks rays whose segment crosses the planet's
    shadow, with suns near and below the horizon, or rays entirely in sunlight; `aligned`
    sunlit rays within a few degrees of the sun or of the opposite direction (where the Mie
    phase function tells the two apart); `limb` rays from cameras in space that graze the
    planet's limb (the eye is not Pa, and the segment passes below its ends). Ray i has the
    camera of kind i % 3 (ground, air, space) and, aligned, looks towards the sun for even i
    and away for odd i, so that every seed draws each of them; no ray runs within
    TANGENT_MARGIN of a tangent to the planet (near_a_tangent). Candidates are drawn and
    tested a batch at a time, for one class (kind and side) after another."""
    classes = 6 if aligned else 3
    rays = [np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty(n), np.empty(n)]
    for c in range(classes):
        index = np.arange(c, n, classes)
        found = [[] for _ in rays]
        while sum(len(part) for part in found[0]) < len(index):
            for part, drawn in zip(found, view_ray_candidates(rng, scene, 64, shadowed, aligned, limb, c)):
                part.append(drawn)
        for whole, part in zip(rays, found):
            whole[index] = np.concatenate(part)[:len(index)]
    return tuple(rays)


def view_ray_candidates(rng, scene: Scene, m: int, shadowed: bool, aligned: bool, limb: bool, c: int):
    """Of m candidate rays of class c (view_rays: camera kind c % 3, aligned towards the sun for even
    c), those that pass its tests, as (eyes, dirs, suns, t_starts, t_ends)."""
    kind = 2 if limb else c % 3
    altitude = (np.full(m, 0.0005), rng.uniform(0.01, 0.9, m), rng.uniform(1.5, 40, m))[kind]
    up = unit_vectors(rng, m)
    eye = up * (scene.planet.radius + altitude * scene.thickness)[:, None]
    d = unit_vectors(rng, m)
    if limb:
        d = limb_directions(rng, scene, eye)
    elif kind == 2:
        d = -up + 0.3 * unit_vectors(rng, m)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
    sun = unit_vectors(rng, m)
    if shadowed:
        sun = sun - (np.sum(sun * up, axis=1) + rng.uniform(0.0, 0.3, m))[:, None] * up
        sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    if aligned:
        d = (-1.0 if c % 2 else 1.0) * sun + 0.05 * unit_vectors(rng, m)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
    t0, t1 = reference.ray_sphere(eye, d, scene.atmosphere.radius)
    t_start = np.maximum(t0, 0.0)
    ground = np.maximum(reference.ray_sphere(eye, d, scene.planet.radius)[0], 0.0)
    t_end = np.where(hits_planet(scene, eye, d), ground, t1)
    length = t_end - t_start
    s_in, s_out = reference.shadow_interval(scene, eye + t_start[:, None] * d, d, length, sun)
    lit = length - (s_out - s_in)
    # Shadowed rays are partly lit (20% to 80%), so that both parts count.
    partly = (0.2 * length < lit) & (lit < 0.8 * length)
    keep = (t1 > 0) & ~near_a_tangent(scene, eye, d) & (length >= 1e-2) & (partly if shadowed else lit >= length)
    return eye[keep], d[keep], sun[keep], t_start[keep], t_end[keep]


def in_scattering_probe(rng, function: str, shadowed: bool, output: str, includes: list[str],
                        samples: int, light_samples: int = 0, model=None, aligned: bool = False,
                        limb: bool = False, scene: Scene | None = None) -> ProbeSet:
    """Radiance (output "radiance") or view transmittance ("transmittance") of an in-scattering
    function on random rays (see view_rays) of `scene` (default: noon_horizon's), against the
    float64 reference (or `model`). The limb rays are drawn in another world than the
    course's (another_world)."""
    scene = scene or (another_world() if limb else preset("noon_horizon"))
    rays = view_rays(rng, scene, 40, shadowed, aligned, limb)
    probe_set = in_scattering_on_rays(scene, rays, function, output, includes, samples, light_samples, model)
    if not limb:
        return probe_set
    return dataclasses.replace(probe_set, course_expected=course_expectations(
        scene, lambda changed: in_scattering_on_rays(changed, rays, function, output, includes, samples,
                                                     light_samples, model).expected))


# Where level_rays_under_a_low_sun tells swapped counts apart best (measured on the solutions
# and on swapped ones, under five seeds): just above the ground, under a sun a few degrees up.
LEVEL_ALTITUDES = (0.02, 0.1)
LOW_SUN_DEG = (2.0, 10.0)


def level_rays_under_a_low_sun(rng, scene: Scene, n: int, altitudes: tuple[float, float],
                               sun_elevations_deg: tuple[float, float]):
    """Short view segments (2% to 10% of T) along the local horizontal from points at
    `altitudes` (fractions of T), under a sun `sun_elevations_deg` above their horizon, in
    sunlight all along (rows as view_rays gives them): the integrand along such a segment is
    nearly linear, so any outer rule is exact with two samples, while each sample's light
    crosses a long, low stretch of air that the inner sums need many samples for."""
    cameras, dirs, suns, lengths = [], [], [], []
    while len(cameras) < n:
        up = unit_vectors(rng, 1)[0]
        eye = up * (scene.planet.radius + rng.uniform(*altitudes) * scene.thickness)
        level = level_directions(rng, up, 2)
        elevation = np.radians(rng.uniform(*sun_elevations_deg))
        sun = np.sin(elevation) * up + np.cos(elevation) * level[1]
        length = rng.uniform(0.02, 0.1) * scene.thickness
        s_in, s_out = reference.shadow_interval(scene.with_sun(sun), eye, level[0], length)
        if s_out > s_in:
            continue
        cameras.append(eye), dirs.append(level[0]), suns.append(sun), lengths.append(length)
    return np.array(cameras), np.array(dirs), np.array(suns), np.zeros(n), np.array(lengths)


def rays_past_the_planet(rng, scene: Scene, n: int, shadowed: bool, keep=None):
    """n rays (rows as view_rays gives them) from cameras 0.3 to 0.8 T up, 0.5 to 4.5 degrees
    above the tangent to the planet (down past the ground and out of the air: their depth from
    Pa runs below the horizon), `shadowed` 20% to 80% lit under a sun 1 to 13 degrees below their
    horizon, else in sunlight all along under a sun above it; of the candidates, those
    keep(scene under its sun, eye, dir, t_end) is true of (default all)."""
    radius, thickness = scene.planet.radius, scene.thickness
    rays = []
    while len(rays) < n:
        up = unit_vectors(rng, 1)[0]
        r = radius + rng.uniform(0.3, 0.8) * thickness
        level = level_directions(rng, up, 2)
        below = np.arccos(radius / r) - np.radians(rng.uniform(0.5, 4.5))
        d = np.cos(below) * level[0] - np.sin(below) * up
        elevation = -np.radians(rng.uniform(1.0, 13.0)) if shadowed else np.radians(rng.uniform(0.0, 90.0))
        lit = scene.with_sun(np.cos(elevation) * level[1] + np.sin(elevation) * up)
        eye, t_end = up * r, reference.ray_sphere(up * r, d, scene.atmosphere.radius)[1]
        s_in, s_out = reference.shadow_interval(lit, eye, d, t_end)
        share = 1.0 - (s_out - s_in) / t_end
        if near_a_tangent(scene, eye, d) or not (0.2 < share < 0.8 if shadowed else share == 1.0):
            continue
        if keep is None or keep(lit, eye, d, t_end):
            rays.append((eye, d, np.array(lit.sun.direction), 0.0, t_end))
    return tuple(np.array(column) for column in zip(*rays))


def in_scattering_on_rays(scene: Scene, rays, function: str, output: str, includes: list[str], samples: int,
                          light_samples: int = 0, model=None) -> ProbeSet:
    """An in-scattering function's radiance or view transmittance on the rays (eye, dir, sun,
    t_start, t_end) against the float64 reference (or `model`); asked again with the cameras
    moved to Pa where it fails (the recheck eye_at_pa: a camera in space is not at Pa)."""
    eye, d, sun, t_start, t_end = rays
    n = len(eye)
    if model is None:
        radiance, transmittance = reference.in_scattering(scene, eye, d, t_start, t_end, sun=sun)
    else:
        radiance, transmittance = np.empty((n, 3)), np.empty((n, 3))
        for i in range(n):
            radiance[i], transmittance[i] = model(scene.with_sun(sun[i]), eye[i], d[i], t_start[i], t_end[i])
    extra = f", {light_samples}" if light_samples else ""
    call = f"{function}(eye, dir, t_start, t_end, sun_dir, {samples}{extra}, view_transmittance)"
    target = "result.xyz = " + ("value;" if output == "radiance" else "view_transmittance;")
    body = (f"vec3 view_transmittance;\nvec3 value = {function}(in0.xyz, in1.xyz, in0.w, in1.w, "
            f"in2.xyz, {samples}{extra}, view_transmittance);\n{target}")
    calls = [f"{call} with eye={fmt(e)}, dir={fmt(v)}, t_start={a:.6g}, t_end={b:.6g}, sun_dir={fmt(s)}"
             for e, v, a, b, s in zip(eye, d, t_start, t_end, sun)]
    expected = radiance if output == "radiance" else transmittance
    at_pa = [rows(eye + t_start[:, None] * d, np.zeros_like(t_start)), rows(d, t_end - t_start), rows(sun)]
    return ProbeSet(includes, body, [rows(eye, t_start), rows(d, t_end), rows(sun)], expected, calls,
                    scene, needs_table="scattering_lut.glsl" in includes, rechecks={"eye_at_pa": (body, at_pa)})

# The counts a probe of unequal sample counts is asked again at (follows_counts): where both
# are this large, a sum that mixes them up converges too.
RAISED_COUNTS = 64


def with_counts_raised(probe_set: ProbeSet, view_samples: int, light_samples: int) -> ProbeSet:
    """An in-scattering probe at these unequal counts with the recheck follows_counts: its
    cases at RAISED_COUNTS view and light samples, where an error that comes of the counts
    (one used for the other) goes and an error of the formula stays."""
    counts = f", {view_samples}, {light_samples}, view_transmittance)"
    body = probe_set.body.replace(counts, f", {RAISED_COUNTS}, {RAISED_COUNTS}, view_transmittance)")
    return dataclasses.replace(probe_set, rechecks={**probe_set.rechecks, "follows_counts": (body, probe_set.inputs)})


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

