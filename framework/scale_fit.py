"""Fitting the closed form's scale function to any atmosphere (going beyond O'Neil's fit).

O'Neil (GPU Gems 2, 16.4.1) approximates the optical depth from sea level to the top of the
atmosphere along a ray at angle theta from the vertical by

    scale(cos theta) = H0 exp(c0 + x (c1 + x (c2 + x (c3 + x c4)))),   x = 1 - cos theta,

with coefficients fitted once, for H0 = 0.25 and T / Ri = 0.025, over 0..90 degrees. The
optical depth D (units of T) of a spherical shell with an exponential density depends on
the geometry only through H0 and T / Ri (scaling every length leaves D unchanged), so one
fit serves every atmosphere of the same proportions, and a new one is needed for others
(the real Earth has H0 = 8 / 60 = 0.133 and T / Ri = 60 / 6360 = 0.0094).

The fit here is a least-squares fit of log(D / H0) on the five powers of x, against the
float64 optical depth of framework.reference. By default the least-squares weights are
iterated (Lawson's algorithm) so that the largest relative error over 0..90 degrees is
minimised rather than the mean square error: the closed form's error is then bounded
everywhere, the horizon included, where D changes fastest.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import reference
from .scene import Atmosphere, Planet, Scene

ONEIL_COEFFICIENTS = (-0.00287, 0.459, 3.83, -6.80, 5.25)   # GPU Gems 2, 16.4.1
FIT_ANGLES = 361            # sample angles, uniform in x = 1 - cos over 0..90 degrees
CHECK_ANGLES = 901          # angles, uniform in theta, on which a fit's error is measured
QUADRATURE_ORDER = 256      # Gauss-Legendre nodes per optical depth (converged to 1e-12)
LAWSON_ITERATIONS = 400
_PLANET_RADIUS = 10.0       # any value: D depends only on H0 and T / Ri


def _shell(scale_height: float, thickness_ratio: float) -> Scene:
    if not (scale_height > 0 and thickness_ratio > 0):
        raise ValueError(f"scale height and T/Ri must be positive, got {scale_height}, {thickness_ratio}")
    return Scene(planet=Planet(radius=_PLANET_RADIUS),
                 atmosphere=Atmosphere(radius=_PLANET_RADIUS * (1.0 + thickness_ratio),
                                       scale_height=scale_height))


def sea_level_optical_depth(scale_height: float, thickness_ratio: float, theta) -> np.ndarray:
    """Float64 optical depth D (units of T) from sea level to the top of the atmosphere
    along rays at angles `theta` (radians) from the vertical, for an atmosphere of scale
    height H0 (fraction of T) and thickness T / Ri."""
    shell = _shell(scale_height, thickness_ratio)
    theta = np.asarray(theta, dtype=np.float64)
    directions = np.stack([np.sin(theta), np.cos(theta), np.zeros_like(theta)], axis=-1)
    origin = np.broadcast_to(np.array([0.0, _PLANET_RADIUS, 0.0]), directions.shape)
    return reference.optical_depth_to_top(shell, origin, directions, QUADRATURE_ORDER)


def scale_curve(coefficients, scale_height: float, cos_theta) -> np.ndarray:
    """scale(cos) = H0 exp(c0 + x (c1 + x (c2 + x (c3 + x c4)))), x = 1 - cos, in float64."""
    x = 1.0 - np.asarray(cos_theta, dtype=np.float64)
    c0, c1, c2, c3, c4 = (float(c) for c in coefficients)
    return scale_height * np.exp(c0 + x * (c1 + x * (c2 + x * (c3 + x * c4))))


@lru_cache(maxsize=64)
def fit_scale(scale_height: float, thickness_ratio: float, minimax: bool = True) -> tuple[float, ...]:
    """The coefficients (c0..c4) of scale() for an atmosphere of scale height H0 and
    thickness T / Ri, from sea level over 0..90 degrees: least squares on log(D / H0), with
    Lawson's reweighting towards the smallest largest error if `minimax`."""
    x = np.linspace(0.0, 1.0, FIT_ANGLES)
    depth = sea_level_optical_depth(scale_height, thickness_ratio, np.arccos(1.0 - x))
    target = np.log(depth / scale_height)
    powers = np.vander(x, 5, increasing=True)
    weights = np.full(x.shape, 1.0 / len(x))
    best, best_error = None, math.inf
    for _ in range(LAWSON_ITERATIONS if minimax else 1):
        root = np.sqrt(weights)
        coefficients = np.linalg.lstsq(powers * root[:, None], target * root, rcond=None)[0]
        residual = np.abs(powers @ coefficients - target)
        if residual.max() < best_error:
            best, best_error = coefficients, float(residual.max())
        weights = weights * residual
        total = weights.sum()
        if not total > 0.0:
            break
        weights /= total
    return tuple(float(c) for c in best)


def fit_for_scene(scene: Scene) -> tuple[float, ...]:
    """fit_scale for the scene's own H0 and T / Ri."""
    return fit_scale(float(scene.atmosphere.scale_height), float(scene.thickness / scene.planet.radius))


@dataclass(frozen=True)
class CurveError:
    """Relative error of a scale() curve against the float64 sea-level optical depth."""
    mean_relative: float       # mean over angles uniform in 0..90 degrees
    max_relative: float
    worst_angle_deg: float


def curve_error(coefficients, scale_height: float, thickness_ratio: float,
                max_angle_deg: float = 90.0) -> CurveError:
    theta = np.radians(np.linspace(0.0, max_angle_deg, CHECK_ANGLES))
    truth = sea_level_optical_depth(scale_height, thickness_ratio, theta)
    error = np.abs(scale_curve(coefficients, scale_height, np.cos(theta)) / truth - 1.0)
    worst = int(np.argmax(error))
    return CurveError(float(error.mean()), float(error.max()), float(np.degrees(theta[worst])))


def grows_past_the_horizon(coefficients, scale_height: float) -> bool:
    """Whether scale() keeps increasing from 90 to 180 degrees (x in 1..2): the closed form's
    only shadow is this growth (a sample whose sun is below its horizon is dimmed)."""
    x = np.linspace(1.0, 2.0, 201)
    return bool(np.all(np.diff(scale_curve(coefficients, scale_height, 1.0 - x)) > 0.0))
