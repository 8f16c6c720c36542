"""Probes of assignment 1, the camera (solutions/camera.glsl): primary rays against
framework.reference.primary_ray in float64."""
from __future__ import annotations

import numpy as np

from ... import reference
from .base import ProbeSet, fmt, probe, rows
from .cases import rotation, unit_vectors

CAMERA_BODY = "result.xyz = camera_ray(in0.xy, in0.zw, in1.xyz, in2.xyz, in1.w);"
# camera_ray's answers are directions, unit vectors: its absolute tolerance is a component's.
DIRECTION_UNIT = "in each component of the unit vector"


# The ways a picture comes out turned (the PROBE_EVIDENCE names of the rechecks), each as the
# axes of the pixel it mirrors within the image: a file whose rays come out turned that way
# answers the mirrored pixels right.
TURNS = {"upside_down": (False, True), "mirrored_left_right": (True, False), "turned_half_a_turn": (True, True)}
# The pixel moved by half a pixel: a file that adds 0.5 to gl_FragCoord (already the pixel's
# centre) answers right where it is asked half a pixel lower and to the left, and one that
# takes 0.5 off where it is asked half a pixel higher and to the right.
HALF_PIXEL = {"half_a_pixel_added": -0.5, "half_a_pixel_taken_off": 0.5}


def camera_probe(pixel, resolution, forward, up, fov) -> ProbeSet:
    """camera_ray's answers for these cases, asked again with each pixel mirrored in y, in
    x and in both (rechecks: the image upside down, mirrored left-right, turned half a turn),
    and moved by half a pixel either way (HALF_PIXEL)."""
    expected = reference.primary_ray(pixel, resolution, forward, up, fov)
    calls = [f"camera_ray(pixel={fmt(p)}, resolution={fmt(r)}, forward={fmt(f)}, up={fmt(u)}, "
             f"fov_y={v:g})" for p, r, f, u, v in zip(pixel, resolution, forward, up, fov)]
    rest = [rows(forward, fov), rows(up)]
    rechecks = {name: (CAMERA_BODY, [rows(np.where(axes, resolution - pixel, pixel), resolution), *rest])
                for name, axes in TURNS.items()}
    rechecks.update({name: (CAMERA_BODY, [rows(pixel + shift, resolution), *rest])
                     for name, shift in HALF_PIXEL.items()})
    return ProbeSet(["camera.glsl"], CAMERA_BODY, [rows(pixel, resolution), *rest], expected, calls,
                    rechecks=rechecks)



def image_sizes(rng) -> tuple[tuple[int, int], ...]:
    """A landscape, a portrait and a square image of even sides (so that the centre falls on a
    pixel's corner), 40 to 200 pixels across."""
    width = 2 * int(rng.integers(30, 101))
    height = 2 * int(round(width * rng.uniform(0.5, 0.85) / 2))
    side = 2 * int(rng.integers(20, 101))
    return (width, height), (height, width), (side, side)


@probe(unit=DIRECTION_UNIT)
def camera_ray_hand_picked(rng):
    """Centre, corners and edges of a landscape, a portrait and a square image; cameras looking
    level (fields of view near 45, 60 and 90 degrees) and down with an up that is not
    orthogonal to forward, all turned by one rotation drawn from the course seed."""
    turn = rotation(rng)
    views = [((0, 0, -1), (0, 1, 0), 60.0), ((0, 0, -1), (0, 1, 0), 90.0), ((1, 0, 0), (0, 1, 0), 45.0),
             ((0, -0.6, -0.8), (0, 1, 0), 60.0)]
    views = [(turn @ np.array(f, float), turn @ np.array(u, float), fov + rng.uniform(-5.0, 5.0))
             for f, u, fov in views]
    cases = []
    for width, height in image_sizes(rng):
        for px, py in ((width / 2, height / 2), (0.5, 0.5), (width - 0.5, height - 0.5),
                       (0.5, height - 0.5), (width - 0.5, height / 2), (width / 2, 0.5)):
            for forward, up, fov in views:
                cases.append(((px, py), (width, height), forward, up, fov))
    return camera_probe(*(np.array([c[i] for c in cases], dtype=np.float64) for i in range(5)))


@probe(unit=DIRECTION_UNIT)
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

