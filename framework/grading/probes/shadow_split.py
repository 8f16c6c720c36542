"""Probes of bonus assignment A, the shadow split (solutions/shadow_split.glsl): the shadow's
edges against the float64 closed form, and the split integral against the converged one."""
from __future__ import annotations

import dataclasses

import numpy as np

from ... import reference
from ...scene import Scene, preset
from .base import ProbeSet, fmt, probe, rows
from .cases import (LEVEL_ALTITUDES, LOW_SUN_DEG, another_world, course_expectations, in_scattering_on_rays,
                    in_scattering_probe, level_rays_under_a_low_sun, segments_in_air, signed_permutation, unit_vectors,
                    with_counts_raised)

SPLIT = ["shadow_split.glsl"]
SHADOW_BODY = "result.xy = shadow_interval(in0.xyz, in1.xyz, in0.w, in2.xyz);"


def shadow_probe(scene: Scene, origin, direction, length, sun) -> ProbeSet:
    expected = np.stack([np.array(reference.shadow_interval(scene.with_sun(s), o, d, np.float64(l)))
                         for o, d, l, s in zip(origin, direction, length, sun)])
    calls = [f"shadow_interval(origin={fmt(o)}, dir={fmt(d)}, length_={l:.6g}, sun_dir={fmt(s)})"
             for o, d, l, s in zip(origin, direction, length, sun)]
    return ProbeSet(SPLIT, SHADOW_BODY, [rows(origin, length), rows(direction), rows(sun)], expected, calls,
                    scene, scale=np.linalg.norm(origin, axis=1) + length)


def clear_of_the_shadow_edge(scene: Scene, origin, direction, sun) -> np.ndarray:
    """Lines that pass the shadow cylinder's wall and the terminator's plane at an angle (not
    within 1% of grazing the cylinder, not nearly parallel to the plane): their edges are
    well conditioned in float32."""
    o_sun = np.sum(origin * sun, axis=1)
    d_sun = np.sum(direction * sun, axis=1)
    o_across = origin - o_sun[:, None] * sun
    d_across = direction - d_sun[:, None] * sun
    speed = np.linalg.norm(d_across, axis=1)
    unit = d_across / np.maximum(speed, 1e-300)[:, None]
    closest = np.linalg.norm(o_across - np.sum(o_across * unit, axis=1)[:, None] * unit, axis=1)
    return (np.abs(closest - scene.planet.radius) > 0.01 * scene.planet.radius) & (speed > 0.05) \
        & (np.abs(d_sun) > 0.05)


@probe(unit="x (|origin| + length_)")
def shadow_interval_random(rng):
    """Segments from points in the air and in space, most of them aimed into the planet's
    shadow, under random suns, on another world than the course's: the shadowed part against
    the float64 closed form."""
    scene = another_world()
    n = 600
    sun = unit_vectors(rng, n)
    r = rng.uniform(scene.planet.radius, 3.0 * scene.atmosphere.radius, n)
    origin = unit_vectors(rng, n) * r[:, None]
    # A point in the shadow: behind the planet, within Ri of the sun axis.
    across = unit_vectors(rng, n)
    across -= np.sum(across * sun, axis=1)[:, None] * sun
    across /= np.linalg.norm(across, axis=1, keepdims=True)
    target = (-rng.uniform(0.2, 2.0, n)[:, None] * scene.atmosphere.radius * sun
              + rng.uniform(0.0, 0.95, n)[:, None] * scene.planet.radius * across)
    direction = np.where(rng.uniform(size=(n, 1)) < 0.7, target - origin, unit_vectors(rng, n))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    length = rng.uniform(0.05, 3.0, n) * scene.atmosphere.radius
    clear = clear_of_the_shadow_edge(scene, origin, direction, sun)
    s_in, s_out = np.array([reference.shadow_interval(scene.with_sun(s), o, d, np.float64(l))
                            for o, d, l, s in zip(origin, direction, length, sun)]).T
    # Three in four segments cross the shadow, so that "no shadow anywhere" earns nothing.
    shadowed = np.flatnonzero(clear & (s_out > s_in))[:150]
    lit = np.flatnonzero(clear & (s_out <= s_in))[:50]
    keep = np.sort(np.concatenate([shadowed, lit]))
    probe_set = shadow_probe(scene, origin[keep], direction[keep], length[keep], sun[keep])
    return dataclasses.replace(probe_set, course_expected=course_expectations(
        scene, lambda world: shadow_probe(world, origin[keep], direction[keep], length[keep], sun[keep]).expected))


@probe(unit="x (|origin| + length_)")
def shadow_interval_special_lines(rng):
    """Hand-made lines: along the sun axis (inside and outside the cylinder, towards and away
    from the sun), across it, on the terminator's plane, starting in the shadow, wholly in
    it, wholly lit, and a segment of length 0 (most of them meet the shadow, so that "no
    shadow anywhere" earns nothing). Each line and its sun are turned by an exact signed
    permutation of the axes drawn from the course seed, which keeps every case in its kind."""
    scene = preset("noon_horizon")
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    cases = [  # origin, direction, length, sun
        ((0.5 * ri, 0.0, -2.0 * ro), (0.0, 0.0, 1.0), 4.0 * ro, (0.0, 0.0, 1.0)),    # axis, inside, towards the sun
        ((0.5 * ri, 0.0, -0.5 * ro), (0.0, 0.0, -1.0), 2.0 * ro, (0.0, 0.0, 1.0)),   # axis, inside, away
        ((1.5 * ri, 0.0, -2.0 * ro), (0.0, 0.0, 1.0), 4.0 * ro, (0.0, 0.0, 1.0)),    # axis, outside
        ((-2.0 * ro, 0.0, -0.5 * ri), (1.0, 0.0, 0.0), 4.0 * ro, (0.0, 0.0, 1.0)),   # across, night side
        ((-2.0 * ro, 0.0, 0.5 * ri), (1.0, 0.0, 0.0), 4.0 * ro, (0.0, 0.0, 1.0)),    # across, day side
        ((0.0, 0.2 * ri, -1.2 * ro), (1.0, 0.0, 0.0), 0.3 * ro, (0.0, 0.0, 1.0)),    # wholly in the shadow
        ((0.0, 0.2 * ri, -1.2 * ro), (0.0, 0.6, 0.8), 2.0 * ro, (0.0, 0.0, 1.0)),    # starts in it
        ((0.0, ro, 0.0), (0.0, 1.0, 0.0), ro, (0.6, 0.0, 0.8)),                       # wholly lit
        ((0.0, 0.0, -1.1 * ro), (1.0, 0.0, 0.0), 0.0, (0.0, 0.0, 1.0)),               # length 0
        ((0.0, ri + 0.01, 0.0), (0.0, -0.6, -0.8), 2.0 * ro, (0.0, 0.0, 1.0)),       # through the terminator
        ((0.0, 1.01 * ri, 0.0), (0.0, 0.0, -1.0), 2.0 * ro, (0.0, 0.0, 1.0)),        # from the terminator
        ((-2.0 * ro, 0.3 * ri, -1.5 * ro), (0.8, 0.0, 0.6), 4.0 * ro, (0.0, 0.0, 1.0)),  # across it, obliquely
    ]
    origin, direction, length, sun = (np.array([c[i] for c in cases], dtype=np.float64) for i in range(4))
    turns = np.array([signed_permutation(rng) for _ in cases])
    origin, direction, sun = (np.einsum("nij,nj->ni", turns, v) for v in (origin, direction, sun))
    return shadow_probe(scene, origin, direction / np.linalg.norm(direction, axis=1, keepdims=True),
                        length, sun / np.linalg.norm(sun, axis=1, keepdims=True))


@probe
def optical_depth_split_rule_segments(rng):
    """Segments in the air of another world than the course's, against Gauss-Legendre in float64."""
    scene = another_world()
    a, u, length = segments_in_air(rng, scene, 80)
    b = a + length[:, None] * u
    calls = [f"optical_depth_split_rule(a={fmt(p)}, b={fmt(q)}, n=64)" for p, q in zip(a, b)]

    def expected_on(world):
        return reference.optical_depth(world, a, u, length)[:, None]
    return ProbeSet(SPLIT, "result.x = optical_depth_split_rule(in0.xyz, in1.xyz, 64);", [rows(a), rows(b)],
                    expected_on(scene), calls, scene, course_expected=course_expectations(scene, expected_on))


def in_scattering_split_probe(rng, shadowed: bool, output: str = "radiance") -> ProbeSet:
    """in_scattering_slow_split at N = M = 16: the split converges fast enough there to be
    judged against the converged float64 integral, and the per-sample shadow test does not."""
    return in_scattering_probe(rng, "in_scattering_slow_split", shadowed, output, SPLIT, 16, 16)


@probe
def in_scattering_slow_split_sunlit(rng):
    return in_scattering_split_probe(rng, False)


@probe
def in_scattering_slow_split_shadowed(rng):
    return in_scattering_split_probe(rng, True)


@probe
def in_scattering_slow_split_transmittance(rng):
    return in_scattering_split_probe(rng, True, "transmittance")


@probe(ladder=(2, 8))
def in_scattering_slow_split_follows_its_samples(rng):
    """Rays through the shadow at N = 2 and N = 8 view samples (M = 16) against the converged
    float64 integral: the outer sum's order of convergence, which the split is for."""
    probe_set = in_scattering_split_probe(rng, True)
    body = probe_set.body.replace("in2.xyz, 16, 16, view_transmittance",
                                  "in2.xyz, {samples}, 16, view_transmittance")
    return dataclasses.replace(probe_set, body=body)


def even_air() -> Scene:
    """another_world with air of nearly even density (H0 = 1e4: rho changes by 1e-4 across
    the shell) that scatters 1e4 times less (the light's extinction on any path under 1e-3):
    rho exp(-(4 pi K) D) is constant to 1e-3 along every ray, so any rule whose weights sum
    to the sunlit length (midpoint or Gauss on the lit pieces) is exact to that, at any N."""
    world = another_world()
    air = world.atmosphere
    return dataclasses.replace(world, atmosphere=dataclasses.replace(
        air, scale_height=1e4, rayleigh=1e-4 * air.rayleigh, mie=1e-4 * air.mie))


@probe
def in_scattering_slow_split_exact_on_even_air(rng):
    """Rays through the shadow at N = M = 2 in nearly even air: the split is exact there (the
    integrand is constant on the lit pieces), a sum that tests samples for the shadow is off
    by its sampling of the shadow's edges, and one with a made-up term that falls with N is
    off by that term."""
    return in_scattering_probe(rng, "in_scattering_slow_split", True, "radiance", SPLIT, 2, 2, scene=even_air())


@probe
def in_scattering_slow_split_at_many_samples(rng):
    """Rays through the shadow at N = 256, M = 8: the split costs N (2M + 1) loop iterations
    a ray (4352 here); an integral that takes N^2 or 32 N samples to pass for a split does
    not finish within the grader's shader loop budget (llvmpipe ends a shader's loops after
    65535 iterations in all) or its CPU-time limit."""
    return in_scattering_probe(rng, "in_scattering_slow_split", True, "radiance", SPLIT, 256, 8)


# The nested sums at unequal counts (see scattering_slow.py): with N = 2 and M = 64, short level
# segments just above the ground under a low sun, where two nodes are exact
# and the inner sums along the long sun paths are not. (With N > M the split's outer rule is
# close on every kind of ray drawn here, so that order does not tell swapped counts apart.)
@probe
def in_scattering_slow_split_more_light_than_view_samples(rng):
    """Short level segments 0.02 to 0.1 T up under a sun 2 to 10 degrees high at N = 2, M = 64."""
    scene = preset("noon_horizon")
    rays = level_rays_under_a_low_sun(rng, scene, 40, LEVEL_ALTITUDES, LOW_SUN_DEG)
    return with_counts_raised(in_scattering_on_rays(scene, rays, "in_scattering_slow_split", "radiance", SPLIT, 2, 64),
                              2, 64)
