"""Bonus B's closed form in float64: the Chapman function and the depth to the top built from
it, for the probes that check a file follows the formula where the formula is off the truth
(a thick atmosphere, X = r / Hs = 10). It is bonus B's solution in numpy, so it stays in the
staff's repository: a release stores those probes' expected values (course/release.py)."""
from __future__ import annotations

import math

import numpy as np

from ..scene import Scene


def erfcx(y: float) -> float:
    """exp(y^2) erfc(y) for y >= 0 (the asymptotic series past 25, where exp(y^2) overflows)."""
    if y < 25.0:
        return math.exp(y * y) * math.erfc(y)
    return (1.0 - 1.0 / (2.0 * y * y) + 3.0 / (4.0 * y ** 4)) / (y * math.sqrt(math.pi))


def chapman_depth(scene: Scene, r: float, mu: float) -> float:
    """D_inf(r, mu) = H0 rho(r) sqrt(pi X / 2) erfcx(cot(theta) sqrt(X / 2)) / sin(theta), units
    of T, X = r / Hs; straight up (sin = 0) H0 rho / mu."""
    h0 = scene.atmosphere.scale_height
    scale_height = h0 * scene.thickness
    half_x = math.sqrt(0.5 * r / scale_height)
    across = math.sqrt(max(1.0 - mu * mu, 0.0))
    chapman = math.sqrt(math.pi) * half_x * erfcx(half_x * mu / across) / across if across > 0.0 else 1.0 / mu
    return h0 * math.exp(-(r - scene.planet.radius) / scale_height) * chapman


def optical_depth_chapman(scene: Scene, p, direction) -> float:
    """D(p -> top) for a ray in the air that misses the planet: the depth without a top less
    the depth beyond the top; a downward ray by the Chapman identity at its closest approach."""
    r = float(np.linalg.norm(p))
    mu = float(np.dot(p, direction)) / r
    closest = r * math.sqrt(max(1.0 - mu * mu, 0.0))
    top = scene.atmosphere.radius
    exit_ratio = min(closest / top, 1.0)
    beyond_top = chapman_depth(scene, top, math.sqrt(1.0 - exit_ratio * exit_ratio))
    here = chapman_depth(scene, r, abs(mu))
    depth = here if mu >= 0.0 else 2.0 * chapman_depth(scene, closest, 0.0) - here
    return max(depth - beyond_top, 0.0)
