"""What a failing test's numbers say about its cause: a constant factor.

A function whose every answer is the same multiple k of the expected one has its physics right
and one constant wrong: a length in the wrong unit (a step ds in world units where the optical
depth and the in-scattering sums count in units of T, the atmosphere's thickness), 4 pi or 1/pi
put in or left out, a sum not divided by its sample count, the sun's intensity ESun missing or
applied twice. constant_factor finds k where it is the same over the cases (within a
tolerance, leaving out the cases whose expected value is about 0); likely_causes names the
constants of the test's own scene and sample counts that k matches, nearest first.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..scene import Scene

# Expected values at most this share of the largest one say nothing about a ratio (float32
# rounding, a shadowed channel).
NEGLIGIBLE_SHARE = 1e-3
MIN_VALUES = 3
# A factor is named only where it differs from 1 by more than this, and the informative
# values that agree with it must be at least MIN_AGREEING of them.
MIN_DEPARTURE = 0.05
MIN_AGREEING = 0.9
# A picture may hold pixels that no scattering function draws (the sun's disc added on top):
# it is uniformly scaled where this share of its informative pixels agree.
MIN_AGREEING_PIXELS = 0.85
# How close (relative) k must be to a constant of the scene for that constant to be named.
MATCH_TOLERANCE = 0.03


@dataclass(frozen=True)
class Diagnosis:
    message: str         # the lines a failing test shows
    explained: bool      # the factor is one of the scene's constants: a hint on the physics is not the cause


@dataclass(frozen=True)
class Cause:
    factor: float        # actual / expected that this mistake gives
    name: str            # the constant, in the handout's words
    mistake: str         # what a student wrote to get it


def scene_causes(scene: Scene, samples: tuple[int, ...] = ()) -> list[Cause]:
    """The usual constant factors for functions run on `scene` with these sample counts."""
    thickness = scene.atmosphere.radius - scene.planet.radius
    sun = scene.atmosphere.sun_intensity
    causes = [
        Cause(thickness, f"T = {thickness:g}",
              "a step ds in world units where the optical depth and the in-scattering sums count in "
              "units of T: divide world lengths by atmosphere_thickness()"),
        Cause(1.0 / thickness, f"1/T = {1.0 / thickness:.4g}",
              "a length divided by T where it is already in units of T (or divided twice)"),
        Cause(4.0 * math.pi, "4 pi", "4 pi applied twice, or outside the extinction where it belongs in it"),
        Cause(1.0 / (4.0 * math.pi), "1/(4 pi)", "the 4 pi of the extinction t = 4 pi K D left out"),
        Cause(math.pi, "pi", "a factor pi too many"),
        Cause(1.0 / math.pi, "1/pi", "a 1/pi too many (a Lambert 1/pi where the course's model has none)"),
        Cause(sun, f"ESun = {sun:g}", "ESun (u_sun_intensity) applied twice"),
        Cause(1.0 / sun, f"1/ESun = {1.0 / sun:.4g}", "ESun (u_sun_intensity) left out"),
    ]
    for n in sorted(set(samples)):
        if n > 1:
            causes += [Cause(float(n), f"N = {n}", f"a sum of {n} samples not multiplied by its step (the sample "
                                                    f"weight 1/N left out)"),
                       Cause(1.0 / n, f"1/N = {1.0 / n:.4g}", f"a sum of {n} samples divided by N once too often")]
    return causes


def constant_factor(actual: np.ndarray, expected: np.ndarray, tolerance: float,
                    floor: float = 0.0, agreeing_share: float = MIN_AGREEING) -> float | None:
    """k where actual is k times expected in (nearly) every informative value: the values
    whose |expected| exceeds `floor` and NEGLIGIBLE_SHARE of the largest; each agrees when
    |actual - k expected| <= tolerance |k expected|. None where there is no such k, where
    fewer than MIN_VALUES values inform, or where k is within MIN_DEPARTURE of 1; at least
    `agreeing_share` of the informative values must agree."""
    actual = np.asarray(actual, dtype=np.float64).ravel()
    expected = np.asarray(expected, dtype=np.float64).ravel()
    if not np.isfinite(expected).all() or expected.size == 0:
        return None
    largest = float(np.max(np.abs(expected)))
    informative = (np.abs(expected) > max(floor, NEGLIGIBLE_SHARE * largest)) & np.isfinite(actual)
    if informative.sum() < MIN_VALUES:
        return None
    ratios = actual[informative] / expected[informative]
    k = float(np.median(ratios))
    if not np.isfinite(k) or k <= 0.0 or abs(k - 1.0) <= MIN_DEPARTURE:
        return None
    agreeing = np.abs(ratios - k) <= tolerance * k
    return k if agreeing.mean() >= agreeing_share else None


def likely_causes(k: float, causes: list[Cause]) -> list[Cause]:
    """The causes whose factor is within MATCH_TOLERANCE of k, nearest first."""
    near = [(abs(math.log(k / c.factor)), c) for c in causes if abs(k / c.factor - 1.0) <= MATCH_TOLERANCE]
    return [c for _, c in sorted(near, key=lambda pair: pair[0])]


def factor_message(k: float, causes: list[Cause], what: str) -> Diagnosis:
    """What to say where `what` (e.g. "every case") is k times the solution's, and why."""
    size = f"{1.0 / k:.3g} times too small" if k < 1.0 else f"{k:.3g} times too large"
    lines = [f"A constant factor: {what} is {k:.4g} times the expected value ({size}). The physics is right "
             f"and one constant is wrong."]
    matched = likely_causes(k, causes)
    if matched:
        best = matched[0]
        lines.append(f"The factor is {best.name}: most likely {best.mistake}.")
    else:
        lines.append("It matches none of this scene's constants; the usual causes are T (a step in world units "
                     "instead of units of T), 4 pi, 1/pi, the sample weight 1/N and ESun.")
    return Diagnosis("\n".join(lines), bool(matched))


def probe_diagnosis(actual: np.ndarray, expected: np.ndarray, tolerance: float, scene: Scene,
                    samples: tuple[int, ...] = (), floor: float = 0.0) -> Diagnosis | None:
    """The constant factor of a probe's answers, or None if there is no common factor."""
    k = constant_factor(actual, expected, tolerance, floor)
    return None if k is None else factor_message(k, scene_causes(scene, samples), "every case")


def image_diagnosis(actual: np.ndarray, expected: np.ndarray, informative: np.ndarray, tolerance: float,
                    scene: Scene, samples: tuple[int, ...] = (), floor: float = 0.0) -> Diagnosis | None:
    """The constant factor of a picture uniformly scaled over its informative pixels (an
    (H, W) mask), or None."""
    if not informative.any():
        return None
    k = constant_factor(np.asarray(actual)[informative], np.asarray(expected)[informative], tolerance, floor,
                        MIN_AGREEING_PIXELS)
    return None if k is None else factor_message(k, scene_causes(scene, samples), "the picture")


def swapped_roots(got: np.ndarray, expected: np.ndarray, unit) -> bool:
    """Whether some of these (wrong) pairs of distances come far one first and are right
    the other way round: not a pair in order that merely misses (a tangent ray's roots are
    nearly equal, so either order is close to the expected pair)."""
    close = np.isclose(got[:, ::-1], expected, rtol=1e-3, atol=1e-3 * np.asarray(unit)).all(axis=1)
    return bool((close & (got[:, 0] > got[:, 1])).any())
