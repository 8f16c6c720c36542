"""Probes of assignment 3, the terrain (solutions/terrain.glsl): the surface's Lambert
radiance on another world than the course's, and the surface seen through the air."""
from __future__ import annotations

import numpy as np

from ... import reference
from .base import ProbeSet, fmt, probe, rows
from .cases import another_world, course_expectations, unit_vectors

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

    def expected_on(world):
        return (reference.terrain_albedo(normal) / np.pi * world.atmosphere.sun_intensity
                * sunlight * np.maximum(cos_sun, 0.0)[:, None])
    calls = [f"surface_radiance(p={fmt(p)}, sun_dir={fmt(s)}, sunlight={fmt(t)})"
             for p, s, t in zip(point, sun, sunlight)]
    return ProbeSet(["terrain.glsl"], "result.xyz = surface_radiance(in0.xyz, in1.xyz, in2.xyz);",
                    [rows(point), rows(sun), rows(sunlight)], expected_on(scene), calls, scene,
                    course_expected=course_expectations(scene, expected_on))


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

