"""Bonus B's closed form in float64: the Chapman function and the depth to the top built from
it, for the probes that check a file follows the formula where the formula is off the truth
(a thick atmosphere, X = r / Hs = 10). It is bonus B's solution in numpy, so it stays in the
staff's repository: a release stores those probes' expected values (course/release.py)."""
from __future__ import annotations

import math

import numpy as np

from .. import reference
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


def optical_depth_between_chapman(scene: Scene, a, b) -> float:
    """D(a b) by the subtraction trick along the direction whose path to the top misses the
    planet, clamped at 0 (as bonus B's solution)."""
    offset = np.asarray(b, dtype=np.float64) - a
    distance = float(np.linalg.norm(offset))
    if distance <= 0.0:
        return 0.0
    u = offset / distance
    if _meets_ground(scene, a, u):
        depth = optical_depth_chapman(scene, b, -u) - optical_depth_chapman(scene, a, -u)
    else:
        depth = optical_depth_chapman(scene, a, u) - optical_depth_chapman(scene, b, u)
    return max(depth, 0.0)


def _meets_ground(scene: Scene, origin, direction) -> bool:
    """Whether the ray from `origin` goes on into the planet (ground_distance >= 0)."""
    along = float(np.dot(origin, direction))
    return along < 0.0 and float(np.dot(origin, origin)) - along * along < scene.planet.radius ** 2


def in_scattering_chapman(scene: Scene, eye, direction, t_start: float, t_end: float, order: int = 64):
    """Iv and the view transmittance of the segment eye + t d, t_start <= t <= t_end, as the
    float64 integral of reference.in_scattering (Gauss-Legendre nodes on the sunlit pieces)
    with both depths of every node, to the sun and back to Pa, from the Chapman function
    instead of the exact integral: the value bonus B's closed form converges to."""
    eye, direction = np.asarray(eye, dtype=np.float64), np.asarray(direction, dtype=np.float64)
    sun = np.asarray(scene.sun.direction, dtype=np.float64)
    pa = eye + t_start * direction
    length = t_end - t_start
    s_in, s_out = reference.shadow_interval(scene, pa, direction, length)
    towards_ground = _meets_ground(scene, pa, direction)
    away = -direction if towards_ground else direction
    depth_at_camera = optical_depth_chapman(scene, pa, away)
    nodes, weights = reference.gauss_legendre(order)
    ext = reference.extinction(scene.atmosphere)
    integral = np.zeros(3)
    for start, width in ((0.0, float(s_in)), (float(s_out), length - float(s_out))):
        for node, weight in zip(start + width * nodes, width * weights):
            p = pa + node * direction
            depth_here = optical_depth_chapman(scene, p, away)
            view_depth = depth_here - depth_at_camera if towards_ground else depth_at_camera - depth_here
            depth = optical_depth_chapman(scene, p, sun) + max(view_depth, 0.0)
            integral += weight * reference.density(scene, np.linalg.norm(p)) * np.exp(-ext * depth)
    cos_theta = -float(direction @ sun)
    atmosphere = scene.atmosphere
    scattering = (reference.rayleigh_coefficients(atmosphere) * reference.phase(cos_theta, 0.0)
                  + atmosphere.mie * reference.phase(cos_theta, atmosphere.mie_g))
    radiance = atmosphere.sun_intensity * scattering * integral / scene.thickness
    view_depth = optical_depth_between_chapman(scene, pa, eye + t_end * direction)
    return radiance, np.exp(-ext * view_depth)
