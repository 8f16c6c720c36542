"""Probes of assignment 2, ray-sphere intersection (solutions/ray_sphere.glsl): both roots
against framework.reference.ray_sphere in float64, in units of the sphere's radius."""
from __future__ import annotations

import numpy as np

from ... import reference
from .base import ProbeSet, fmt, probe, rows
from .cases import signed_permutation, unit_vectors

RAY_SPHERE_BODY = "result.xy = ray_sphere(in0.xyz, in1.xyz, in0.w);"


def ray_sphere_probe(origin, direction, radius) -> ProbeSet:
    t0, t1 = reference.ray_sphere(origin, direction, radius)
    calls = [f"ray_sphere(origin={fmt(o)}, dir={fmt(d)}, radius={r:g})"
             for o, d, r in zip(origin, direction, radius)]
    return ProbeSet(["ray_sphere.glsl"], RAY_SPHERE_BODY, [rows(origin, radius), rows(direction)],
                    np.stack([t0, t1], axis=1), calls, scale=np.asarray(radius, dtype=np.float64),
                    roots=True)


def well_conditioned(origin, direction, radius) -> np.ndarray:
    """Rays that are clearly hits or clearly misses (not within 1% of tangent)."""
    b = np.sum(origin * direction, axis=1)
    closest = np.linalg.norm(origin - b[:, None] * direction, axis=1)
    return np.abs(closest - radius) > 0.01 * radius




def closest_approach(origin, direction) -> np.ndarray:
    """The distance from the sphere's centre to the line o + t d (unit d)."""
    b = np.sum(origin * direction, axis=1)
    return np.linalg.norm(origin - b[:, None] * direction, axis=1)


@probe(unit="radii")
def ray_sphere_outside(rng):
    """Origins outside the sphere (1.2 to 50 radii): hits, misses and spheres behind (a line
    that meets the sphere behind the origin: both roots negative), 60, 50 and 50 of them."""
    n = 600
    radius = rng.choice([1.0, 10.0, 10.25, 6360.0], n)
    origin = unit_vectors(rng, n) * (radius * rng.uniform(1.2, 50, n))[:, None]
    target = unit_vectors(rng, n) * (radius * rng.uniform(0, 0.98, n))[:, None]
    kind = rng.integers(3, size=n)                  # 0 towards the sphere, 1 away from it, 2 anywhere
    direction = np.where((kind == 0)[:, None], target - origin,
                         np.where((kind == 1)[:, None], origin - target, unit_vectors(rng, n)))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    keep = well_conditioned(origin, direction, radius)
    meets = closest_approach(origin, direction) < radius
    ahead = np.sum(origin * direction, axis=1) < 0
    picked = np.concatenate([np.flatnonzero(keep & meets & ahead)[:60], np.flatnonzero(keep & meets & ~ahead)[:50],
                             np.flatnonzero(keep & ~meets)[:50]])
    picked = np.sort(picked)
    return ray_sphere_probe(origin[picked], direction[picked], radius[picked])


@probe(unit="radii")
def ray_sphere_inside(rng):
    """Origins inside the sphere (four at its centre): one root behind, one ahead."""
    n = 120
    radius = rng.choice([1.0, 10.0, 10.25, 6420.0], n)
    origin = unit_vectors(rng, n) * (radius * rng.uniform(0.0, 0.99, n))[:, None]
    origin[:4] = 0.0
    return ray_sphere_probe(origin, unit_vectors(rng, n), radius)


def exact_radius(rng, size: float) -> float:
    """A radius near `size` (within 25%) with at most 8 significant bits: it, its small
    multiples and the tangent cases built from them are exact in float32."""
    r = size * rng.uniform(0.8, 1.25)
    step = 2.0 ** (np.floor(np.log2(r)) - 7)
    return float(np.round(r / step) * step)


@probe(unit="radii")
def ray_sphere_tangent_and_surface(rng):
    """Exactly tangent rays (two heading for the tangent point, one leaving it behind), and
    origins exactly on the sphere looking in, out and along it, on spheres of radii near 1, 4,
    10 and 6360; each case turned by an exact signed permutation of the axes."""
    cases = []
    for size in (1.0, 10.0, 4.0, 6360.0):
        r = exact_radius(rng, size)
        before, beyond, behind = (float(rng.integers(2, 9)) for _ in range(3))
        cases += [((0, r, -before * r), (0, 0, 1), r), ((r, 0, beyond * r), (0, 0, -1), r),
                  ((-r, 0, behind * r), (0, 0, 1), r),
                  ((0, 0, r), (0, 0, -1), r), ((0, 0, r), (0, 0, 1), r), ((0, r, 0), (1, 0, 0), r),
                  ((0, -r, 0), (0, 0.6, 0.8), r), ((r, 0, 0), (-0.8, 0.6, 0), r)]
    turns = [signed_permutation(rng) for _ in cases]
    origin = np.array([turn @ np.array(c[0], float) for turn, c in zip(turns, cases)])
    direction = np.array([turn @ np.array(c[1], float) for turn, c in zip(turns, cases)])
    return ray_sphere_probe(origin, direction, np.array([c[2] for c in cases], dtype=np.float64))


@probe(unit="radii")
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

