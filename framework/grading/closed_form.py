"""O'Neil's closed-form model in float64: what scattering_closed_form.glsl should compute.

The closed form is an approximation of the reference (framework/METHODS.md, "Accuracy of the methods"), so
its probes compare with this model of the approximation, evaluated in float64 with a
converged outer integral, rather than with the reference integral itself.
"""
from __future__ import annotations

import numpy as np

from .. import reference
from ..scene import Scene
from ..uniforms import ONEIL_SCALE_FIT


def scale(scene: Scene, cos_angle, coefficients=ONEIL_SCALE_FIT):
    """scale(cos) = H0 exp(c0 + x (c1 + x (c2 + x (c3 + x c4)))), x = 1 - cos."""
    x = 1.0 - np.asarray(cos_angle, dtype=np.float64)
    c0, c1, c2, c3, c4 = coefficients
    return scene.atmosphere.scale_height * np.exp(c0 + x * (c1 + x * (c2 + x * (c3 + x * c4))))


def optical_depth(scene: Scene, p, direction, coefficients=ONEIL_SCALE_FIT):
    """D(p -> top) ~ rho(h) scale(mu), mu the cosine between direction and the vertical at p."""
    p = np.asarray(p, dtype=np.float64)
    r = np.linalg.norm(p, axis=-1)
    mu = np.sum(p * np.asarray(direction, dtype=np.float64), axis=-1) / r
    return reference.density(scene, r) * scale(scene, mu, coefficients)


def optical_depth_between(scene: Scene, a, b, coefficients=ONEIL_SCALE_FIT, clamped: bool = True,
                          direction=None):
    """D(a b) by the subtraction trick, along the direction whose path stays in the air,
    clamped at 0 (the difference of two fitted depths can come out below it) unless not `clamped`.
    `direction`: the unit direction from a to b where the caller knows it (points b along one ray
    from a: its depth from a and whether it heads into the ground are then found once)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    u = reference._normalize(b - a) if direction is None else np.asarray(direction, dtype=np.float64)
    _, far = reference.ray_sphere(a, u, scene.planet.radius)
    towards_ground = (np.sum(a * u, axis=-1) < 0) & (far > 0)
    forward = optical_depth(scene, a, u, coefficients) - optical_depth(scene, b, u, coefficients)
    backward = optical_depth(scene, b, -u, coefficients) - optical_depth(scene, a, -u, coefficients)
    depth = np.where(towards_ground, backward, forward)
    return np.maximum(depth, 0.0) if clamped else depth


def in_scattering(scene: Scene, eye, direction, t_start: float, t_end: float, samples: int = 4096,
                  coefficients=ONEIL_SCALE_FIT, view_depth_clamped: bool = True):
    """(radiance, view transmittance) of the closed form along one view segment, with a
    converged midpoint sum; no explicit planet shadow, as in O'Neil's shaders. Not
    `view_depth_clamped`: the depth back to Pa left as the difference of two fitted depths,
    below 0 where they come out so (a mistake's model)."""
    eye, direction = np.asarray(eye, dtype=np.float64), np.asarray(direction, dtype=np.float64)
    step = (t_end - t_start) / samples
    t = t_start + (np.arange(samples) + 0.5) * step
    p = eye + t[:, None] * direction
    pa = eye + t_start * direction
    sun = np.asarray(scene.sun.direction, dtype=np.float64)
    depth = (optical_depth(scene, p, sun, coefficients)
             + optical_depth_between(scene, pa, p, coefficients, view_depth_clamped, direction))
    extinction = reference.extinction(scene.atmosphere)
    rho = reference.density(scene, np.linalg.norm(p, axis=1))
    total = (rho[:, None] * np.exp(-depth[:, None] * extinction)).sum(axis=0) * step / scene.thickness
    transmittance = np.exp(-extinction * optical_depth_between(scene, pa, eye + t_end * direction, coefficients))
    a = scene.atmosphere
    cos_theta = float(np.dot(sun, -direction))
    scattering = (reference.rayleigh_coefficients(a) * reference.phase(cos_theta, 0.0)
                  + a.mie * reference.phase(cos_theta, a.mie_g))
    return a.sun_intensity * scattering * total, transmittance
