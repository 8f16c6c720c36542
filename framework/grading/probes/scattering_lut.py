"""Probes of assignment 5, the lookup table (solutions/scattering_lut.glsl): the depths read
from a table that no exponential atmosphere has, the subtraction trick and the in-scattering
with the table's depths (the other table's functions are shared with the sky-view bonus)."""
from __future__ import annotations

import dataclasses
from functools import lru_cache, partial

import numpy as np

from ... import reference
from ...scene import Method, Scene
from .base import ProbeSet, fmt, probe, rows
from .cases import (TABLE_TOP, between_probe, hits_planet, in_scattering_probe, level_directions, paths_to_top,
                    unit_vectors)

LUT = ["scattering_lut.glsl"]

# Every LUT probe binds the table of another atmosphere (scale height 0.6 instead of the
# scene's 0.25): its depths differ from the scene's by a factor that changes with altitude
# and angle, so a LUT that reads its table follows it, and one that integrates the depths
# itself (rescaled by a table read or not) does not. The table's depths are also multiplied by
# a smooth field over (h, mu) that grows by half from the ground to the top, doubles from
# straight up to straight down, and undulates across both coordinates with phases drawn from
# the course seed (table_factor), so that no atmosphere with a few parameters has it: a file
# that reads a few texels to fit the table's scale height, a growth with altitude and a tilt
# with the angle, and integrates with them, is off by the undulations, up to 4 x 0.25 of the
# depth, on most cases of every probe (measured under seeds 0, 2, 3, 7, 21, 55). The field
# stays a table a lookup reads exactly: between 0.29 and 3.2 (200 seeds), the half-period of
# its fastest wave (10 over mu in [-1, 1]) 25 texels long, so that bilinear reading is off by
# at most 0.2%; its slope in h (at most 2.7) stays below the depth's own fall along most rays,
# which rise by up to 2% of their depth between points 1/40 of the path apart along a few
# (a difference of lookups that comes out < 0 is clamped at 0 in the expected values, as in
# the solution). The expected values are what the lookups give on that table (its depths to
# the top, their differences by the subtraction trick), with the scene's own density and
# coefficients for the scattering.
OTHER_TABLE_GROWTH = 0.5       # the field's rise from the ground to the top
OTHER_TABLE_TILT = 1.0         # ... and from mu = 1 (straight up) to mu = -1
OTHER_TABLE_WAVES = 0.25       # the amplitude of each undulation, and their (m, n): half-periods
OTHER_TABLE_WAVENUMBERS = ((0.5, 1), (1, 3), (0.5, 6), (1, 10))    # over h in [0, 1], over mu
# Gauss-Legendre nodes for the other table's depths: under a scale height of 0.6 the density
# changes by at most e^(1/0.6) along a path in the air, and 16 nodes give every in-air depth to
# the top to 1e-14 of 96 nodes' (2e5 random paths on noon_horizon, real_earth and another_world).
OTHER_TABLE_ORDER = 16
OTHER_TABLE_NOTE = ("The table bound in this test holds the depths of another atmosphere (scale height 0.6), "
                    "multiplied by a smooth field over altitude and angle that no atmosphere has: the answer "
                    "must follow the table, as a lookup-table method does.")


@lru_cache(maxsize=16)
def other_table_scene(scene: Scene) -> Scene:
    return dataclasses.replace(scene, atmosphere=dataclasses.replace(scene.atmosphere, scale_height=0.6))


def other_table_field(rng: np.random.Generator) -> tuple[float, ...]:
    """The field's phases (radians), two a wave, drawn from the probe's generator (make_probe: its
    name and the course seed)."""
    return tuple(float(v) for v in rng.uniform(0.0, 2.0 * np.pi, 2 * len(OTHER_TABLE_WAVENUMBERS)))


def undulations(field: tuple[float, ...], h, mu) -> np.ndarray:
    """sum_k sin(m_k pi h + a_k) cos(n_k pi (mu + 1) / 2 + b_k) over the OTHER_TABLE_WAVENUMBERS
    (m_k, n_k), with field = (a_1, b_1, a_2, b_2, ...): h in [0, 1] (fraction of T), mu in [-1, 1]."""
    h, mu = np.asarray(h, dtype=np.float64), np.asarray(mu, dtype=np.float64)
    return sum(np.sin(m * np.pi * h + field[2 * k]) * np.cos(n * np.pi * (mu + 1.0) / 2.0 + field[2 * k + 1])
               for k, (m, n) in enumerate(OTHER_TABLE_WAVENUMBERS))


def table_factor(field: tuple[float, ...], h, mu) -> np.ndarray:
    """1 + OTHER_TABLE_GROWTH h + OTHER_TABLE_TILT (1 - mu) / 2
    + OTHER_TABLE_WAVES undulations(field, h, mu)."""
    h, mu = np.asarray(h, dtype=np.float64), np.asarray(mu, dtype=np.float64)
    return (1.0 + OTHER_TABLE_GROWTH * h + OTHER_TABLE_TILT * (1.0 - mu) / 2.0
            + OTHER_TABLE_WAVES * undulations(field, h, mu))


def with_other_table(probe_set: ProbeSet, field: tuple[float, ...]) -> ProbeSet:
    note = " ".join(filter(None, [probe_set.note, OTHER_TABLE_NOTE]))
    return dataclasses.replace(probe_set, table_scene=other_table_scene(probe_set.scene), note=note,
                               table_field=field)


def other_table_to_top(scene: Scene, p, u, field: tuple[float, ...]) -> np.ndarray:
    """D(p -> top) along u as the other table holds it: other_table_scene(scene)'s depth times
    the table's field at (h, mu), h the altitude of p (fraction of T), mu = u . p / |p|."""
    p, u = np.atleast_2d(np.asarray(p, dtype=np.float64)), np.atleast_2d(np.asarray(u, dtype=np.float64))
    r = np.linalg.norm(p, axis=-1)
    h = (r - scene.planet.radius) / scene.thickness
    mu = np.sum(p * u, axis=-1) / r
    return (reference.optical_depth_to_top(other_table_scene(scene), p, u, order=OTHER_TABLE_ORDER)
            * table_factor(field, h, mu))


def other_table_depths(scene: Scene, a, b, field: tuple[float, ...]) -> np.ndarray:
    """D(a b) by the subtraction trick on the other table: along u = (b - a) / |b - a| where
    that line stays in the air, else along -u from b, clamped at 0."""
    a, b = np.atleast_2d(np.asarray(a, dtype=np.float64)), np.atleast_2d(np.asarray(b, dtype=np.float64))
    u = (b - a) / np.linalg.norm(b - a, axis=-1, keepdims=True)
    upward = other_table_to_top(scene, a, u, field) - other_table_to_top(scene, b, u, field)
    downward = other_table_to_top(scene, b, -u, field) - other_table_to_top(scene, a, -u, field)
    return np.maximum(np.where(hits_planet(scene, a, u), downward, upward), 0.0)


def lut_reading_another_table(scene: Scene, eye, direction, t_start: float, t_end: float,
                              field: tuple[float, ...], samples: int = 512):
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
    at_camera = other_table_to_top(scene, pa, away[:1], field)[0]
    here = other_table_to_top(scene, p, away, field)
    view = np.maximum(here - at_camera if towards_ground else at_camera - here, 0.0)
    depth = other_table_to_top(scene, p, np.broadcast_to(sun_dir, p.shape), field) + view
    along = p @ sun_dir
    lit = ~((along < 0.0) & (np.linalg.norm(p - along[:, None] * sun_dir, axis=1) < scene.planet.radius))
    extinction = reference.extinction(scene.atmosphere)
    rho = reference.density(scene, np.linalg.norm(p, axis=1)) * lit
    total = (rho[:, None] * np.exp(-depth[:, None] * extinction)).sum(axis=0) * step / scene.thickness
    transmittance = np.exp(-extinction * other_table_depths(scene, pa, eye + t_end * direction, field)[0])
    a = scene.atmosphere
    cos_theta = float(np.dot(sun_dir, -direction))
    scattering = (reference.rayleigh_coefficients(a) * reference.phase(cos_theta, 0.0)
                  + a.mie * reference.phase(cos_theta, a.mie_g))
    return a.sun_intensity * scattering * total, transmittance


# A texture() read of the table at (h, 0.5 mu + 0.5) of a file's own takes texel i's depth, made
# for h = i / (W - 1), at (i + 0.5) / W: it is off by (h - 0.5) / (W - 1) in h and mu / (H - 1) in
# mu, half a texel at the table's ends, and its depths by 1-3% on most paths, the tolerance of the
# paths probe (which then passed it under seeds 7, 8 and 21). Level paths near the table's top,
# where a short path's depth changes fastest with the altitude, show it best: 2 to 4 tolerances
# there (2e-2 |D| + 5e-3, the spec's) under 12 seeds' fields, on 74% to 99% of the candidates.
TELLS_THE_TEXEL_CENTRES = 2       # such paths at the end of the probe
TEXEL_MARGIN = 2.0                # tolerances off, each
PATHS_TOLERANCE = (2e-2, 5e-3)    # rtol and atol of "optical_depth_lut: paths to the top"


def read_off_the_texel_centres(scene: Scene, p, u, field: tuple[float, ...]) -> np.ndarray:
    """D(p -> top) along u as a texture() read of the other table (Method.table_size, texel
    (i, j) holding h = i / (W - 1), mu = 2 j / (H - 1) - 1) at (h, 0.5 mu + 0.5) gives it."""
    width, height = Method.table_size
    r = np.linalg.norm(p, axis=-1, keepdims=True)
    up = p / r
    h = (r - scene.planet.radius) / scene.thickness
    mu = np.sum(up * u, axis=-1, keepdims=True)
    h_read = np.clip((h * width - 0.5) / (width - 1), 0.0, 1.0)
    mu_read = 2.0 * np.clip(((mu + 1.0) / 2.0 * height - 0.5) / (height - 1), 0.0, 1.0) - 1.0
    level = u - mu * up
    level /= np.linalg.norm(level, axis=-1, keepdims=True)
    return other_table_to_top(scene, up * (scene.planet.radius + h_read * scene.thickness),
                              mu_read * up + np.sqrt(1.0 - mu_read ** 2) * level, field)


def paths_that_tell_the_texel_centres(rng, scene: Scene, field: tuple[float, ...], n: int):
    """n points 0.9 to 0.95 T up (TABLE_TOP) with directions 0.015 to 0.06 in cosine above
    their horizon, on which a read off the texel centres is TEXEL_MARGIN tolerances off."""
    rtol, atol = PATHS_TOLERANCE
    points, directions = np.empty((0, 3)), np.empty((0, 3))
    while len(points) < n:
        up = unit_vectors(rng, 16)
        mu = rng.uniform(0.015, 0.06, (16, 1))
        u = mu * up + np.sqrt(1.0 - mu ** 2) * level_directions(rng, up, 16)
        p = up * (scene.planet.radius + rng.uniform(0.9, TABLE_TOP, (16, 1)) * scene.thickness)
        exact = other_table_to_top(scene, p, u, field)
        tells = np.abs(read_off_the_texel_centres(scene, p, u, field) - exact) >= TEXEL_MARGIN * (
            rtol * np.abs(exact) + atol)
        points, directions = np.concatenate([points, p[tells]]), np.concatenate([directions, u[tells]])
    return points[:n], directions[:n]


@probe
def optical_depth_lut_paths(rng):
    """D(p -> top) from the table, for paths that stay in the air, the last two of them paths
    that tell a read off the texel centres."""
    field = other_table_field(rng)
    probe_set = paths_to_top(rng, "optical_depth_lut", LUT, 80 - TELLS_THE_TEXEL_CENTRES, clear_of_tangent=True)
    p, u = paths_that_tell_the_texel_centres(rng, probe_set.scene, field, TELLS_THE_TEXEL_CENTRES)
    p = np.concatenate([probe_set.inputs[0][:, :3], p])
    u = np.concatenate([probe_set.inputs[1][:, :3], u])
    calls = [f"optical_depth_lut(p={fmt(a)}, dir={fmt(b)})" for a, b in zip(p, u)]
    expected = other_table_to_top(probe_set.scene, p, u, field)[:, None]
    return with_other_table(dataclasses.replace(probe_set, inputs=[rows(p), rows(u)], expected=expected,
                                                calls=calls), field)


@probe
def optical_depth_between_lut_upwards(rng):
    field = other_table_field(rng)
    return with_other_table(between_probe(rng, "optical_depth_between_lut", LUT, False,
                                          partial(other_table_depths, field=field), clear_of_tangent=True), field)


@probe
def optical_depth_between_lut_towards_ground(rng):
    field = other_table_field(rng)
    return with_other_table(between_probe(rng, "optical_depth_between_lut", LUT, True,
                                          partial(other_table_depths, field=field), clear_of_tangent=True), field)


def in_scattering_lut_probe(rng, shadowed: bool = False, output: str = "radiance", limb: bool = False) -> ProbeSet:
    field = other_table_field(rng)
    return with_other_table(in_scattering_probe(rng, "in_scattering_lut", shadowed, output, LUT, 128,
                                                model=partial(lut_reading_another_table, field=field), limb=limb),
                            field)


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

