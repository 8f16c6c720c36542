"""Probes of bonus assignment B, a closed form for every ray (solutions/closed_form_all.glsl):
the Chapman-function depths against the float64 integral for upward, horizontal and downward
rays at every altitude, on the course's world and another one, the depths between two points,
and the in-scattering with the planet's shadow against the converged float64 integral."""
from __future__ import annotations

import dataclasses

import numpy as np

from ... import reference
from ...scene import Scene, preset
from .base import ProbeSet, fmt, probe, rows
from .cases import (another_world, course_expectations, between_probe, in_scattering_on_rays, in_scattering_probe,
                    rays_past_the_planet, unit_vectors, view_rays)

CLOSED_ALL = ["closed_form_all.glsl"]
# Altitude rises by this many scale heights over the path that stands for "without a top".
UNBOUNDED_SCALE_HEIGHTS = 40.0


def exponential_depth(scene: Scene, origin, direction, length, order: int = 256) -> np.ndarray:
    """The optical depth (units of T) along o + s d, 0 <= s <= length, of the exponential
    density rho = exp(-h / H0) continued below the ground too (where framework.reference takes
    the ground's density), by Gauss-Legendre quadrature with `order` nodes."""
    nodes, weights = reference.gauss_legendre(order)
    s = np.asarray(length, dtype=np.float64)[:, None] * nodes
    r = np.linalg.norm(origin[:, None, :] + s[..., None] * direction[:, None, :], axis=-1)
    rho = np.exp((scene.planet.radius - r) / (scene.thickness * scene.atmosphere.scale_height))
    return (rho @ weights) * length / scene.thickness


def unbounded_depth(scene: Scene, r, mu) -> np.ndarray:
    """D_inf(r, mu) (units of T) in float64: the integral of rho from radius r along a ray at
    cosine mu >= 0 to the vertical, with no top (the density of `scene` continued upwards),
    summed on pieces of growing length up to where the air is UNBOUNDED_SCALE_HEIGHTS scale
    heights thinner."""
    r, mu = np.asarray(r, dtype=np.float64), np.asarray(mu, dtype=np.float64)
    origin = np.stack([np.zeros_like(r), r, np.zeros_like(r)], axis=-1)
    direction = np.stack([np.sqrt(1.0 - mu ** 2), mu, np.zeros_like(r)], axis=-1)
    scale_height = scene.atmosphere.scale_height * scene.thickness
    _, far = reference.ray_sphere(origin, direction, r + UNBOUNDED_SCALE_HEIGHTS * scale_height)
    ends = far[:, None] * np.array([0.0, 0.01, 0.03, 0.1, 0.3, 1.0])
    total = np.zeros_like(r)
    for start, end in zip(ends.T[:-1], ends.T[1:]):
        total += exponential_depth(scene, origin + start[:, None] * direction, direction, end - start)
    return total


def direction_at(p: np.ndarray, mu: np.ndarray, rng) -> np.ndarray:
    """Unit directions at cosine mu to the vertical p / |p|, in random azimuths."""
    up = p / np.linalg.norm(p, axis=1, keepdims=True)
    side = unit_vectors(rng, len(p))
    side -= np.sum(side * up, axis=1)[:, None] * up
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    return mu[:, None] * up + np.sqrt(np.maximum(1.0 - mu ** 2, 0.0))[:, None] * side


def points_at(rng, scene: Scene, altitude: np.ndarray) -> np.ndarray:
    return unit_vectors(rng, len(altitude)) * (scene.planet.radius + altitude * scene.thickness)[:, None]


def altitudes(rng, n: int) -> np.ndarray:
    """Altitudes (fractions of T) over the whole air, the ground and the top's last 1% among them."""
    h = rng.uniform(0.0, 1.0, n)
    h[: n // 8] = 0.0
    h[n // 8: n // 4] = rng.uniform(0.99, 0.999, n // 4 - n // 8)
    return h


def horizon_cosine(scene: Scene, p: np.ndarray) -> np.ndarray:
    """The cosine to the vertical below which a ray from p meets the planet (<= 0)."""
    r = np.linalg.norm(p, axis=1)
    return -np.sqrt(np.maximum(1.0 - (scene.planet.radius / r) ** 2, 0.0))


def to_top_probe(scene: Scene, p: np.ndarray, u: np.ndarray, note: str = "",
                 vertical: np.ndarray | None = None) -> ProbeSet:
    """D(p -> top) along u; where `vertical` is True the GLSL direction is normalize(p), as
    the framework makes a vertical ray, so that dot(p, dir) / |p| rounds as it does there."""
    expected = reference.optical_depth_to_top(scene, p, u, order=512)[:, None]
    flag = np.zeros(len(p)) if vertical is None else vertical.astype(np.float64)
    calls = [f"optical_depth_chapman(p={fmt(a)}, dir={'normalize(p)' if f else fmt(b)})"
             for a, b, f in zip(p, u, flag)]
    body = "result.x = optical_depth_chapman(in0.xyz, in1.w > 0.5 ? normalize(in0.xyz) : in1.xyz);"
    return ProbeSet(CLOSED_ALL, body, [rows(p), rows(u, flag)], expected, calls, scene, note=note)


def upward_rays(rng, scene: Scene, n: int):
    """Rays above the local horizon (mu from 0 to 1, three in ten exactly straight up: there
    mu = dot(p, u) / |p| may round above 1 in float32, and sqrt(1 - mu^2) is NaN unclamped)."""
    p = points_at(rng, scene, altitudes(rng, n))
    mu = rng.uniform(0.0, 1.0, n)
    vertical = 3 * n // 10
    mu[:vertical] = 1.0
    u = direction_at(p, mu, rng)
    u[:vertical] = p[:vertical] / np.linalg.norm(p[:vertical], axis=1, keepdims=True)
    return p, u, np.arange(n) < vertical


def downward_rays(rng, scene: Scene, n: int):
    """Rays horizontal (one in four) or below the local horizon that miss the planet, some
    passing within 1% of T above the ground."""
    p = points_at(rng, scene, altitudes(rng, n))
    p[: n // 8] = points_at(rng, scene, rng.uniform(0.0, 1.0, n // 8))      # no ground: all go down
    lowest = horizon_cosine(scene, p)
    fraction = rng.uniform(0.0, 0.999, n)
    fraction[: n // 4] = 0.0
    fraction[n // 4: n // 3] = rng.uniform(0.99, 0.9999, n // 3 - n // 4)
    return p, direction_at(p, fraction * lowest, rng)


@probe
def chapman_depth_unbounded(rng):
    """D_inf(r, mu) from radii between 0.5 T below the ground and the top, along rays from the
    horizontal (mu = 0) to straight up (mu = 1), against the float64 integral without a top."""
    scene = preset("noon_horizon")
    n = 80
    r = scene.planet.radius + rng.uniform(-0.5, 1.0, n) * scene.thickness
    mu = rng.uniform(0.0, 1.0, n)
    mu[:8], mu[8:16] = 0.0, 1.0
    calls = [f"chapman_depth(r={a:.6g}, mu={b:.6g})" for a, b in zip(r, mu)]
    return ProbeSet(CLOSED_ALL, "result.x = chapman_depth(in0.x, in0.y);", [rows(r, mu)],
                    unbounded_depth(scene, r, mu)[:, None], calls, scene)


@probe
def optical_depth_chapman_upwards(rng):
    """D(p -> top) along rays above the local horizon, from the ground to the top."""
    scene = preset("noon_horizon")
    p, u, vertical = upward_rays(rng, scene, 80)
    return to_top_probe(scene, p, u, vertical=vertical)


@probe
def optical_depth_chapman_downwards(rng):
    """D(p -> top) along horizontal rays and rays below the local horizon that miss the planet
    (where O'Neil's scale() explodes)."""
    scene = preset("noon_horizon")
    return to_top_probe(scene, *downward_rays(rng, scene, 80))


@probe
def optical_depth_chapman_another_world(rng):
    """Upward, horizontal and downward rays on another world than the course's (another_world)."""
    scene = another_world()
    p_up, u_up, _ = upward_rays(rng, scene, 40)
    p_down, u_down = downward_rays(rng, scene, 40)
    p, u = np.concatenate([p_up, p_down]), np.concatenate([u_up, u_down])
    return dataclasses.replace(to_top_probe(scene, p, u), course_expected=course_expectations(
        scene, lambda world: to_top_probe(world, p, u).expected))


def thick_world() -> Scene:
    """another_world with a thick, low atmosphere: radii 1 and 1.5, H0 0.2, so that X = r / Hs
    is 10 at the ground, where the Chapman function's second-order expansion is 3.5% off the
    exact integral (against 0.2% on the course's world, X = 160)."""
    world = another_world()
    return dataclasses.replace(world, planet=dataclasses.replace(world.planet, radius=1.0),
                               atmosphere=dataclasses.replace(world.atmosphere, radius=1.5, scale_height=0.2))


THICK_WORLD_NOTE = ("These cases are on a thick atmosphere (radii 1 and 1.5, H0 0.2: X = r / Hs = 10), where the "
                    "Chapman function is about 3% off the exact integral, and the expected values are the "
                    "Chapman function's own: the depth must come from the closed form, not from a sum.")


@probe
def chapman_depth_thick_atmosphere(rng):
    """D_inf(r, mu) on the thick world against the Chapman function in float64 (chapman_model)."""
    from .. import chapman_model
    scene = thick_world()
    n = 60
    r = scene.planet.radius + rng.uniform(-0.5, 1.0, n) * scene.thickness
    mu = rng.uniform(0.0, 1.0, n)
    mu[:6], mu[6:12] = 0.0, 1.0
    expected = np.array([chapman_model.chapman_depth(scene, a, b) for a, b in zip(r, mu)])[:, None]
    calls = [f"chapman_depth(r={a:.6g}, mu={b:.6g})" for a, b in zip(r, mu)]
    return ProbeSet(CLOSED_ALL, "result.x = chapman_depth(in0.x, in0.y);", [rows(r, mu)], expected, calls,
                    scene, note=THICK_WORLD_NOTE)


@probe
def optical_depth_chapman_thick_atmosphere(rng):
    """Upward, horizontal and downward rays on the thick world against the closed form built
    from the Chapman function in float64 (chapman_model)."""
    from .. import chapman_model
    scene = thick_world()
    p_up, u_up, _ = upward_rays(rng, scene, 40)
    p_down, u_down = downward_rays(rng, scene, 40)
    p, u = np.concatenate([p_up, p_down]), np.concatenate([u_up, u_down])
    expected = np.array([chapman_model.optical_depth_chapman(scene, a, b) for a, b in zip(p, u)])[:, None]
    calls = [f"optical_depth_chapman(p={fmt(a)}, dir={fmt(b)})" for a, b in zip(p, u)]
    return ProbeSet(CLOSED_ALL, "result.x = optical_depth_chapman(in0.xyz, in1.xyz);", [rows(p), rows(u)],
                    expected, calls, scene, note=THICK_WORLD_NOTE)


@probe
def optical_depth_between_chapman_upwards(rng):
    return between_probe(rng, "optical_depth_between_chapman", CLOSED_ALL, False)


@probe
def optical_depth_between_chapman_towards_ground(rng):
    return between_probe(rng, "optical_depth_between_chapman", CLOSED_ALL, True)


def in_scattering_chapman_probe(rng, shadowed: bool, output: str = "radiance", limb: bool = False) -> ProbeSet:
    """in_scattering_chapman at N = 16 against the converged float64 integral: the nodes on the
    lit pieces converge fast enough there, and the per-sample shadow test does not."""
    return in_scattering_probe(rng, "in_scattering_chapman", shadowed, output, CLOSED_ALL, 16, limb=limb)


@probe
def in_scattering_chapman_sunlit(rng):
    return in_scattering_chapman_probe(rng, False)


@probe
def in_scattering_chapman_twilight(rng):
    return in_scattering_chapman_probe(rng, True)


@probe
def in_scattering_chapman_limb(rng):
    return in_scattering_chapman_probe(rng, False, limb=True)


@probe
def in_scattering_chapman_transmittance(rng):
    """The view transmittance of rays through the planet's shadow against exp(-(4 pi K) D(Pa Pb))
    with D from the Chapman function in float64 (chapman_model), not the exact integral: on the
    long rays that graze the ground (D up to 8, 4.8 in blue) the Chapman function's 0.2% off the
    exact depth moves the blue transmittance by 1%, the whole tolerance. The last two rays pass
    below their camera's horizon and miss the planet, where D(Pa, dir) takes the Chapman
    function of a ray heading down (random rays had none under seed 8)."""
    from .. import chapman_model
    scene = preset("noon_horizon")
    rays = [np.concatenate(parts) for parts in zip(view_rays(rng, scene, 38, True),
                                                  rays_past_the_planet(rng, scene, 2, True))]
    return in_scattering_on_rays(scene, rays, "in_scattering_chapman", "transmittance", CLOSED_ALL, 16,
                                 model=chapman_model.in_scattering_chapman)


@probe(ladder=(2, 8))
def in_scattering_chapman_follows_its_samples(rng):
    """Rays through the shadow at N = 2 and N = 8 against the converged float64 integral."""
    probe_set = in_scattering_chapman_probe(rng, True)
    body = probe_set.body.replace("in2.xyz, 16, view_transmittance", "in2.xyz, {samples}, view_transmittance")
    return dataclasses.replace(probe_set, body=body)


@probe
def in_scattering_chapman_at_many_samples(rng):
    """Rays through the shadow at N = 256: the closed form costs N loop iterations a ray; an
    outer sum that takes N^2 samples to keep a per-sample shadow test accurate does not finish
    within the grader's shader loop budget (llvmpipe: 65535 iterations) or its CPU-time limit."""
    return in_scattering_probe(rng, "in_scattering_chapman", True, "radiance", CLOSED_ALL, 256)


# The outer sum's nodes in the thick atmosphere's in-scattering: the closed form costs that many
# loop iterations a ray, a file that sums its depths numerically that many times (1 + 2 M) for
# M inner samples, so that within llvmpipe's 65535 iterations M is at most 127.
THICK_IN_SCATTERING_SAMPLES = 256

THICK_IN_SCATTERING_NOTE = (
    "These rays are on a thick atmosphere (radii 1 and 1.5, H0 0.2: X = r / Hs = 10), under a sun near or "
    "below the horizon, and the expected values are the in-scattering built from the Chapman function's "
    "depths, which are about 3% off the exact integral there: both depths of every node, to the sun and "
    "back to Pa, must come from the closed form, not from a sum.")


@probe
def in_scattering_chapman_thick_atmosphere(rng):
    """Rays through the planet's shadow on the thick world at N = 256 against the in-scattering
    with both depths of every node from the Chapman function in float64
    (chapman_model.in_scattering_chapman): the sun's long, low paths make the depths large, so
    that the Chapman function's 3% off the exact integral moves the radiance by 1% to 5.5%, which
    a file that sums its depths, however finely, shows."""
    from .. import chapman_model
    scene = thick_world()
    probe_set = in_scattering_on_rays(scene, view_rays(rng, scene, 40, True), "in_scattering_chapman", "radiance",
                                      CLOSED_ALL, THICK_IN_SCATTERING_SAMPLES,
                                      model=chapman_model.in_scattering_chapman)
    return dataclasses.replace(probe_set, note=THICK_IN_SCATTERING_NOTE)
