"""Assignment 2: the two roots of a ray and a sphere, and why the stable form matters in float32."""
from __future__ import annotations

import numpy as np

from ... import reference
from . import SKY, new_figure

DISTANCES = np.logspace(0.2, 4.0, 40)     # camera distance, radii
RAYS = 400                                 # random rays towards the sphere per distance


def _chord_float32(origin, direction, stable: bool):
    """t1 - t0 in float32 arithmetic, radius 1: from the textbook discriminant b^2 - c, or from
    r^2 - |o - b d|^2 (the squared distance of the line from the centre)."""
    o, d = origin.astype(np.float32), direction.astype(np.float32)
    one = np.float32(1.0)
    b = np.sum(o * d, axis=-1)
    if stable:
        q = o - b[:, None] * d
        discriminant = one - np.sum(q * q, axis=-1)
    else:
        discriminant = b * b - (np.sum(o * o, axis=-1) - one)
    return 2 * np.sqrt(np.maximum(discriminant, 0))


def precision_curves():
    """Median relative error of the chord t1 - t0 against float64, per distance, both forms."""
    rng = np.random.default_rng(16)
    curves = {False: [], True: []}
    for distance in DISTANCES:
        origin = np.array([0.0, 0.0, distance])
        aim = rng.uniform(-0.6, 0.6, (RAYS, 2))               # points on the sphere's disc
        target = np.stack([aim[:, 0], aim[:, 1], np.zeros(RAYS)], -1)
        direction = target - origin
        direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
        origins = np.broadcast_to(origin, direction.shape)
        t0, t1 = reference.ray_sphere(origins, direction, 1.0)
        for stable in curves:
            chord = _chord_float32(origins, direction, stable).astype(np.float64)
            curves[stable].append(np.median(np.abs(chord - (t1 - t0)) / (t1 - t0)))
    return curves


def ray_sphere_roots():
    figure, (geometry, errors) = new_figure(2, 3.4)
    from matplotlib.patches import Circle
    geometry.add_patch(Circle((0, 0), 1.0, color="#e7eefb", ec=SKY, lw=1.5))
    geometry.plot(0, 0, "k+", ms=6)
    cases = ((np.array([-2.6, 0.3]), np.array([1.0, 0.0]), "outside: 0 < t0 < t1"),
             (np.array([-0.3, -0.35]), np.array([0.8, -0.6]), "inside: t0 < 0 < t1"),
             (np.array([-2.6, 1.0]), np.array([1.0, 0.0]), "tangent: t0 = t1"),
             (np.array([-2.6, 1.45]), np.array([1.0, 0.0]), "miss: vec2(-1)"))
    for origin, direction, label in cases:
        t0, t1 = (float(t) for t in reference.ray_sphere(np.append(origin, 0), np.append(direction, 0), 1.0))
        end = origin + (4.0 if direction[1] == 0 else max(t1, 0) + 0.5) * direction
        geometry.plot(*zip(origin, end), color="grey", lw=0.8)
        geometry.plot(*origin, "ko", ms=3)
        if direction[1] == 0:
            geometry.text(end[0] + 0.08, end[1] - 0.06, label, fontsize=7)
        else:
            geometry.text(end[0] + 0.08, end[1] - 0.1, label, fontsize=7)
        if t1 >= 0 or t0 > -1:
            for t, name in ((t0, "t0"), (t1, "t1")):
                point = origin + t * direction
                geometry.plot(*point, "o", color="crimson", ms=4)
                if label.startswith("tangent"):
                    break
    origin, direction = cases[0][0], cases[0][1]
    b = float(np.dot(origin, direction))
    closest = origin - b * direction
    geometry.plot([0, closest[0]], [0, closest[1]], color="#008040", lw=1)
    geometry.text(closest[0] + 0.04, 0.16, "|o - b d|", color="#008040", fontsize=7.5)
    geometry.text(-2.6, -1.75, "b = o.d;  disc = r^2 - |o - b d|^2\nt = -b -+ sqrt(disc)",
                  fontsize=8, va="top")
    geometry.set_xlim(-2.7, 3.6)
    geometry.set_ylim(-2.4, 1.6)
    geometry.set_aspect("equal")
    geometry.axis("off")
    geometry.set_title("the roots t0 <= t1 (red), radius r = 1", fontsize=9)
    curves = precision_curves()
    errors.loglog(DISTANCES, curves[False], color="crimson", label="from b*b - c")
    errors.loglog(DISTANCES, curves[True], color=SKY, label="from r^2 - |o - b d|^2")
    errors.axhline(1e-4, color="grey", lw=0.8, ls="--")
    errors.text(1.8, 1.4e-4, "1e-4", fontsize=7, color="grey")
    errors.set_xlabel("camera distance (radii)", fontsize=8)
    errors.set_ylabel("relative error of t1 - t0, float32", fontsize=8)
    errors.tick_params(labelsize=7)
    errors.legend(fontsize=7, loc="upper left")
    errors.set_title("the chord through the sphere:\nmedian of 400 rays that hit", fontsize=9)
    figure.tight_layout()
    return figure


FIGURES = {"ray_sphere_roots.png": ray_sphere_roots}
