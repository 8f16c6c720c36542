"""What a failing test's numbers say about its cause: a constant factor, and the evidence a
hint may rest on.

A function whose every answer is the same multiple k of the expected one has its physics right
and one constant wrong: a length in the wrong unit (a step ds in world units where the optical
depth and the in-scattering sums count in units of T, the atmosphere's thickness), 4 pi or 1/pi
put in or left out, a sum not divided by its sample count, the sun's intensity ESun missing or
applied twice. constant_factor finds k where it is the same over the cases (within a
tolerance, leaving out the cases whose expected value is about 0); likely_causes names the
constants of the test's own scene and sample counts that k matches, nearest first; where two
of them are alike (1/T = 1/H0 = 4 in the course's world) both are named and neither explains.

A spec's hint names the evidence that shows it (spec.TestSpec.hint_evidence): for a probe, what
its wrong answers have in common (PROBE_EVIDENCE); for a scene, where in the picture the wrong
pixels are and which way they err (SCENE_EVIDENCE). probe_evidence and scene_evidence measure
which of them a failing test shows, so that a hint is told only where its evidence is. Some
evidence is the probe's cases asked again another way (ProbeSet.rechecks: the camera moved to
Pa, the sample counts raised, a camera's pixel mirrored or moved by half a pixel), and answers
on another world are read against the expected values with one of the course's constants in
place of the world's (course_numbers), as answers are against a known mistake's
(ProbeSet.mistake_expected: the closed form's depth back to Pa left unclamped). A density's
exponent a constant factor off is told as the factor of the answers' logarithms
(exponent_diagnosis).

A failure may have its cause in an earlier test of the same file: a helper whose own probe
fails, or the function's plain probe failing as much as a probe of one class of its cases.
FailureChain finds that earlier probe, and the message sends the student back to it in place
of a hint the later test's evidence cannot single out.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .. import reference
from ..glsl.declarations import declarations
from ..scene import Scene
from .spec import TestSpec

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


def scene_causes(scene: Scene, samples: tuple[int, ...] = (), density: bool = True,
                 other_counts: tuple[int, ...] = ()) -> list[Cause]:
    """The usual constant factors for functions run on `scene` with these sample counts, and
    a sample too many or too few of `other_counts` (counts whose (N+1)/N is no near-1 factor
    that other mistakes hit by chance: a ladder's, or a probe's small ones; where a factor N
    would be ambiguous, 2 being also a doubled term); the scale height's only where they may
    read the `density` (not in pure geometry)."""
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
    if density:
        h0 = scene.atmosphere.scale_height
        causes.append(Cause(1.0 / h0, f"1/H0 = {1.0 / h0:.4g}", "the scale height H0 (u_scale_height) left out"))
    for n in sorted(set(samples)):
        if n > 1:
            causes += [Cause(float(n), f"N = {n}", f"a sum of {n} samples not multiplied by its step (the sample "
                                                    f"weight 1/N left out)"),
                       Cause(1.0 / n, f"1/N = {1.0 / n:.4g}", f"a sum of {n} samples divided by N once too often")]
    for n in sorted(set(other_counts)):
        if n > 1:
            causes += [Cause((n + 1.0) / n, f"(N+1)/N = {(n + 1.0) / n:.4g} at N = {n}",
                             "one sample too many: a loop to i <= N where i < N belongs (N + 1 samples, each "
                             "weighted 1/N)"),
                       Cause(n / (n + 1.0), f"N/(N+1) = {n / (n + 1.0):.4g} at N = {n}",
                             "the step divided by N + 1 where N samples share the length"),
                       Cause((n - 1.0) / n, f"(N-1)/N = {(n - 1.0) / n:.4g} at N = {n}",
                             "one sample too few: a loop that stops at i < N - 1 or starts at i = 1")]
    return causes


def sample_count_factors(n: int) -> tuple[float, ...]:
    """The factors a sum of n samples is off by when its sample weight or count is wrong."""
    return (float(n), 1.0 / n, (n + 1.0) / n, n / (n + 1.0), (n - 1.0) / n)


def constant_factor(actual: np.ndarray, expected: np.ndarray, tolerance: float,
                    floor: float = 0.0, agreeing_share: float = MIN_AGREEING,
                    negligible: float = NEGLIGIBLE_SHARE) -> float | None:
    """k where actual is k times expected in (nearly) every informative value: the values
    whose |expected| exceeds `floor` and `negligible` of the largest; each agrees when
    |actual - k expected| <= tolerance |k expected|. None where there is no such k, where
    fewer than MIN_VALUES values inform, or where k is within MIN_DEPARTURE of 1; at least
    `agreeing_share` of the informative values must agree."""
    actual = np.asarray(actual, dtype=np.float64).ravel()
    expected = np.asarray(expected, dtype=np.float64).ravel()
    if not np.isfinite(expected).all() or expected.size == 0:
        return None
    largest = float(np.max(np.abs(expected)))
    informative = (np.abs(expected) > max(floor, negligible * largest)) & np.isfinite(actual)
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


def ladder_counts(factors: list[float | None], ladder: tuple[int, ...]) -> tuple[int, ...]:
    """The sample counts a sample ladder's constant factors (one per count) may be named by:
    the ladder where the factor follows the count N the same way at every count (N or 1/N,
    the sample weight left out or applied twice; (N+1)/N, N/(N+1) or (N-1)/N, a sample too
    many or too few); () where it does not (a factor the same at every count is no 1/N)."""
    if not ladder or any(k is None for k in factors):
        return ()
    ways = zip(*(sample_count_factors(n) for n in ladder))
    follows = [all(abs(k / f - 1.0) <= MATCH_TOLERANCE for k, f in zip(factors, way)) for way in ways]
    return tuple(ladder) if any(follows) else ()


def exponent_causes(scene: Scene) -> list[Cause]:
    """The usual constant factors of a density's exponent -h / H0 on `scene`: a length in world
    units where h and H0 count in units of T, H0 applied twice or left out."""
    thickness, h0 = scene.atmosphere.radius - scene.planet.radius, scene.atmosphere.scale_height
    return [Cause(1.0 / thickness, f"1/T = {1.0 / thickness:.4g}",
                  "H0 in world units (H0 T) where h counts in units of T: both are fractions of T"),
            Cause(thickness, f"T = {thickness:g}", "h in world units (h T) where H0 counts in units of T"),
            Cause(1.0 / h0, f"1/H0 = {1.0 / h0:.4g}", "h divided by H0 twice"),
            Cause(h0, f"H0 = {h0:g}", "H0 left out of the exponent (exp(-h))")]


def exponent_factor(actual: np.ndarray, expected: np.ndarray, tolerance: float) -> float | None:
    """k where ln(actual) is k ln(expected) in (nearly) every informative value, as
    constant_factor reads a factor but of either sign (exp(+h / H0) is k = -1): None where some
    answer or expected value is not above 0, or where no such k differs from 1 by MIN_DEPARTURE."""
    actual, expected = np.asarray(actual, dtype=np.float64).ravel(), np.asarray(expected, dtype=np.float64).ravel()
    if not (expected.size and np.isfinite(actual).all() and (actual > 0.0).all() and (expected > 0.0).all()):
        return None
    logs, expected_logs = np.log(actual), np.log(expected)
    informative = np.abs(expected_logs) > NEGLIGIBLE_SHARE * float(np.max(np.abs(expected_logs)))
    if informative.sum() < MIN_VALUES:
        return None
    ratios = logs[informative] / expected_logs[informative]
    k = float(np.median(ratios))
    if abs(k - 1.0) <= MIN_DEPARTURE:
        return None
    return k if (np.abs(ratios - k) <= tolerance * abs(k)).mean() >= MIN_AGREEING else None


def exponent_diagnosis(actual: np.ndarray, expected: np.ndarray, tolerance: float, scene: Scene,
                       exponent: str) -> Diagnosis | None:
    """The constant factor of an exponent (`exponent`, in the handout's words): where every
    answer and expected value is above 0 and ln(answer) is k times ln(expected)."""
    actual, expected = np.asarray(actual, dtype=np.float64), np.asarray(expected, dtype=np.float64)
    if not (np.isfinite(actual).all() and (actual > 0.0).all() and (expected > 0.0).all()):
        return None
    k = constant_factor(np.log(actual), np.log(expected), tolerance)
    return None if k is None else factor_message(k, exponent_causes(scene), "every case", exponent)


def factor_message(k: float, causes: list[Cause], what: str, exponent: str = "") -> Diagnosis:
    """What to say where `what` (e.g. "every case") is k times the solution's, and why; or,
    with `exponent`, where that exponent of the answers is k times the solution's in `what`."""
    size = f"{1.0 / k:.3g} times too small" if k < 1.0 else f"{k:.3g} times too large"
    if exponent:
        lines = [f"A constant factor in the exponent: in {what} the exponent {exponent} is {k:.4g} times the "
                 f"expected one ({size}): ln of each answer is {k:.4g} times the expected value's."]
    else:
        lines = [f"A constant factor: {what} is {k:.4g} times the expected value ({size}). The physics is right "
                 f"and one constant is wrong."]
    matched = likely_causes(k, causes)
    alike = [c for c in matched if math.isclose(c.factor, matched[0].factor, rel_tol=1e-9)] if matched else []
    if alike:
        symbols = [c.name.split(" = ")[0] for c in alike]
        value = alike[0].name[len(symbols[0]):]
        lines.append(f"The factor is {' = '.join(symbols)}{value}: most likely "
                     f"{', or '.join(c.mistake for c in alike)}.")
    elif exponent:
        lines.append("It matches none of this scene's constants; the usual causes are a length in world units "
                     "(a factor T or 1/T) and H0 applied twice or left out.")
    else:
        lines.append("It matches none of this scene's constants; the usual causes are T (a step in world units "
                     "instead of units of T), 4 pi, 1/pi, the sample weight 1/N and ESun.")
    # Two constants alike in this scene (T = H0 = 0.25 in the course's world) leave the cause open.
    return Diagnosis("\n".join(lines), len(alike) == 1)


def negligible_share(floor: float) -> float:
    """The share of the largest expected value below which a probe's values say nothing about
    a ratio: NEGLIGIBLE_SHARE where its tolerance has an absolute part (`floor`, its atol); 0
    where it is relative alone, as float32 holds every value to its own scale (scale() straight
    down is 1e10 and more, and left no other case informative under some seeds)."""
    return NEGLIGIBLE_SHARE if floor > 0.0 else 0.0


def probe_diagnosis(actual: np.ndarray, expected: np.ndarray, tolerance: float, scene: Scene,
                    samples: tuple[int, ...] = (), floor: float = 0.0, density: bool = True,
                    other_counts: tuple[int, ...] = ()) -> Diagnosis | None:
    """The constant factor of a probe's answers, or None if there is no common factor."""
    k = constant_factor(actual, expected, tolerance, floor, negligible=negligible_share(floor))
    return None if k is None else factor_message(k, scene_causes(scene, samples, density, other_counts), "every case")


def image_diagnosis(actual: np.ndarray, expected: np.ndarray, informative: np.ndarray, tolerance: float,
                    scene: Scene, samples: tuple[int, ...] = (), floor: float = 0.0,
                    what: str = "the picture") -> Diagnosis | None:
    """The constant factor of a picture (`what`: the part of it that `informative`, an (H, W)
    mask, holds) uniformly scaled over its informative pixels, or None."""
    if not informative.any():
        return None
    k = constant_factor(np.asarray(actual)[informative], np.asarray(expected)[informative], tolerance, floor,
                        MIN_AGREEING_PIXELS)
    return None if k is None else factor_message(k, scene_causes(scene, samples), what)


def swapped_roots(got: np.ndarray, expected: np.ndarray, unit) -> bool:
    """Whether some of these (wrong) pairs of distances come far one first and are right
    the other way round: not a pair in order that merely misses (a tangent ray's roots are
    nearly equal, so either order is close to the expected pair)."""
    close = np.isclose(got[:, ::-1], expected, rtol=1e-3, atol=1e-3 * np.asarray(unit)).all(axis=1)
    return bool((close & (got[:, 0] > got[:, 1])).any())


# -- the evidence of a failing probe ------------------------------------------------------------
PROBE_EVIDENCE = {
    "wrong": "some case is wrong (the probe's cases are themselves the evidence)",
    "too_large": "most wrong answers are larger than expected",
    "too_small": "most wrong answers are smaller than expected",
    "both_ways": "some wrong answers are too large and some too small, neither most of them (light moved, "
                 "as a halo on the wrong side of the sky, not added or taken away)",
    "order": "a pair of distances comes far one first and is right the other way round",
    "misses": "a ray that meets the sphere answered as a miss (-1, -1), or one that misses answered a hit",
    "rounding": "every wrong answer is within ROUNDING of its expected value: precision lost, not a formula",
    "far_off": "some wrong answer is more than ROUNDING off: a formula, not rounding",
    "not_finite": "some answer is NaN or Inf",
    "inaccurate": "a sample ladder's answer at its last count is outside the tolerance",
    "slow_convergence": "a sample ladder's deviation falls, but less than the test's convergence gain asks",
    "ignores_samples": "a sample ladder's answer hardly changes with the sample counts",
    "missed_hits": "every wrong answer is a miss (-1, -1) for a ray that meets the sphere",
    "hits_off": "some ray that meets the sphere, answered as a hit, has a distance more than ROUNDING off",
    "one_root": "every wrong pair has one distance right and the other wrong",
    "reciprocal_root": "every wrong pair has one distance right and the other the reciprocal of the expected one",
    "eye_at_pa": "most wrong cases come out right with the camera moved to where the ray enters the air (Pa)",
    "follows_counts": "most wrong cases of a probe at unequal sample counts come out right with both counts "
                      "raised (cases.RAISED_COUNTS): the error follows the counts",
    "upside_down": "most wrong rays of a camera come out right for the pixel mirrored in y (resolution.y - y)",
    "mirrored_left_right": "most wrong rays of a camera come out right for the pixel mirrored in x",
    "turned_half_a_turn": "most wrong rays of a camera come out right for the pixel mirrored in x and in y",
    "unclamped_view_depth": "most wrong answers are the closed form's with the depth back to Pa, a difference of "
                            "two fitted depths, left unclamped below 0 (ProbeSet.mistake_expected)",
    "scaled_exponent": "the answers are exponentials (ProbeSet.exponent) whose exponent is one constant k != 1 "
                       "times the expected one in nearly every case, k of either sign: ln(answer) = k ln(expected), "
                       "a unit, the scale height or the sign of the exponent wrong (exponent_factor)",
    "azimuth_from_across": "most wrong coordinates are those of the azimuth measured from frame[2], across the "
                           "sun's vertical plane, in place of frame[1], towards the sun (ProbeSet.mistake_expected)",
    "mirrored_in_the_sun_plane": "most wrong directions are the expected ones mirrored in the sun's vertical "
                                 "plane, sin(phi) < 0 (ProbeSet.mistake_expected)",
    "half_a_pixel_added": "most wrong rays of a camera come out right for the pixel moved half a pixel down and left",
    "half_a_pixel_taken_off": "most wrong rays of a camera come out right for the pixel moved half a pixel up and "
                              "right",
    "loops_cut": "most wrong cases ran out of llvmpipe's loop budget: a loop run after the call had no passes left "
                 "(kinds/probe.COUNT_SPARE_PASSES), so the function's loops stopped short",
}
# Most: the share of wrong answers that must err the same way for a sign to be evidence.
MOST = 2.0 / 3.0
# Relative error (to the case's own scale) below which a wrong answer is a precision loss.
ROUNDING = 1e-3


def relative_errors(got: np.ndarray, expected: np.ndarray, unit) -> np.ndarray:
    """Per case: the largest component error relative to max(|expected|, unit)."""
    scale = np.maximum(np.abs(expected), np.broadcast_to(np.asarray(unit, dtype=np.float64), expected.shape))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(np.isfinite(got), np.abs(got - expected) / np.maximum(scale, 1e-300), np.inf).max(axis=1)


def probe_evidence(got: np.ndarray, expected: np.ndarray, wrong: np.ndarray, unit=1.0, floor=0.0,
                   roots: bool = False) -> set[str]:
    """The PROBE_EVIDENCE names that the wrong cases (indices `wrong`) show; `unit` is the
    length the pairs of distances are compared in (swapped_roots, only where the answers are
    a ray's `roots`), `floor` the smallest scale an error is relative to (a per-case (n, 1)
    array or a number)."""
    if not len(wrong):
        return set()
    shown = {"wrong"}

    def of_wrong(value):
        return value if np.ndim(value) == 0 else np.asarray(value)[wrong]
    bad_got, bad_expected = got[wrong], expected[wrong]
    finite = np.isfinite(bad_got).all(axis=1)
    if not finite.all():
        shown.add("not_finite")
    excess = (bad_got - bad_expected)[finite].sum(axis=1)
    if finite.any():
        if (excess > 0).mean() >= MOST:
            shown.add("too_large")
        if (excess < 0).mean() >= MOST:
            shown.add("too_small")
        if (excess > 0).any() and (excess < 0).any() and not shown & {"too_large", "too_small"}:
            shown.add("both_ways")
    errors = relative_errors(bad_got, bad_expected, of_wrong(floor))
    if not roots:
        shown.add("rounding" if (errors <= ROUNDING).all() else "far_off")
        return shown
    missed, misses = (bad_got == -1.0).all(axis=1), (bad_expected == -1.0).all(axis=1)
    hit_missed = missed & ~misses
    # A hit answered as a miss is a rejected ray, not a distance off: the distances' errors
    # are read on the other wrong cases.
    if hit_missed.all():
        shown.add("missed_hits")
    else:
        shown.add("rounding" if (errors[~hit_missed] <= ROUNDING).all() else "far_off")
    if ((errors > ROUNDING) & ~missed & ~misses).any():
        shown.add("hits_off")
    if swapped_roots(bad_got, bad_expected, of_wrong(unit)):
        shown.add("order")
    if (missed != misses).any():
        shown.add("misses")
    other = other_root(bad_got, bad_expected, of_wrong(unit))
    if other is not None:
        shown.add("one_root")
        with np.errstate(divide="ignore", invalid="ignore"):
            if np.allclose(other[0] * other[1], 1.0, rtol=1e-3, atol=0.0):
                shown.add("reciprocal_root")
    return shown


def course_numbers(got: np.ndarray, expected: np.ndarray, wrong: np.ndarray, course_expected: dict[str, np.ndarray],
                   atol, rtol: float) -> list[str]:
    """The constants of `course_expected` (a probe on another world: the expected values with
    that constant set back to the course's) whose values MOST of the wrong answers match,
    within the probe's tolerance (`atol` a number or a per-case (n, 1) array): the course's
    number written in where the uniform belongs. Values that are all about 0 where the
    expected ones are not are left out: answers 0 for any reason would match them."""
    if not len(wrong):
        return []
    atol = atol if np.ndim(atol) == 0 else np.asarray(atol)[wrong]
    largest = np.abs(expected).max()
    matched = []
    for name, values in course_expected.items():
        if np.abs(values).max() <= NEGLIGIBLE_SHARE * largest:
            continue
        home = values[wrong]
        with np.errstate(invalid="ignore"):
            close = (np.abs(got[wrong] - home) <= atol + rtol * np.abs(home)).all(axis=1)
        if close.mean() >= MOST:
            matched.append(name)
    return matched


def other_root(got: np.ndarray, expected: np.ndarray, unit) -> tuple[np.ndarray, np.ndarray] | None:
    """Where every one of these (wrong) pairs of distances, each finite and a hit, has one
    distance that is one of the expected roots and one that is neither: that wrong distance
    and the expected root it stands for, per pair; None elsewhere."""
    tolerance = 1e-3 * np.broadcast_to(np.asarray(unit, dtype=np.float64).reshape(-1), len(got))[:, None]
    hits = np.isfinite(got).all(axis=1) & ~(expected == -1.0).all(axis=1) & ~(got == -1.0).all(axis=1)
    if not hits.any() or not hits.all():
        return None
    distance = np.abs(got[:, :, None] - expected[:, None, :])
    matches = distance.min(axis=2) <= tolerance
    if not (matches.sum(axis=1) == 1).all():
        return None
    rows = np.arange(len(got))
    right = np.argmax(matches, axis=1)                      # which of got is right
    matched = np.argmin(distance[rows, right], axis=1)      # the expected root it is
    return got[rows, 1 - right], expected[rows, 1 - matched]


# -- the evidence of a failing picture -----------------------------------------------------------
SCENE_EVIDENCE = {
    "decided": "some pixel the assignment decides is wrong (the scene itself is the evidence)",
    "sky": "the air seen against space or the sky (rays that meet the air, not the ground)",
    "ground": "the ground (rays that meet the planet)",
    "ground_alone": ("the ground, with the sky right: under SKY_RIGHT of its pixels wrong "
                     "(a mistake on rays towards the ground alone)"),
    "space": "pixels whose ray misses the atmosphere",
    "horizon": "rays that pass within T of tangent to the planet: the horizon from the air, the limb from space",
    "sun": "the sky within SUN_NEIGHBOURHOOD_DEG degrees of the sun's direction",
    "shadow": "rays whose view segment passes through the planet's shadow",
    "night": "the ground on the planet's night side (the sun below the local horizon)",
    "darker": "most wrong pixels (of the hint's regions) are darker than the solution's",
    "brighter": "most wrong pixels (of the hint's regions) are brighter than the solution's",
}
SUN_NEIGHBOURHOOD_DEG = 10.0
# The share of the sky's informative pixels under which the sky is right for "ground_alone": a
# mistake on rays towards the ground leaves every sky pixel right (0%), while a depth read off the
# table's texel centres errs on 10-22% of noon's sky and on its ground as well (seeds 0-21).
SKY_RIGHT = 0.05
# A region shows its evidence where at least REGION_SHARE of its informative pixels are wrong,
# or where it holds at least REGION_HOLDS of all the wrong pixels (a few wrong pixels, all of
# them there); in either case at least MIN_REGION_PIXELS of its pixels are informative.
REGION_SHARE = 0.2
REGION_HOLDS = 0.5
MIN_REGION_PIXELS = 4


def picture_regions(scene: Scene, width: int, height: int) -> dict[str, np.ndarray]:
    """The picture's regions (the SCENE_EVIDENCE names sky to night), (H, W) masks from the
    scene's geometry in float64."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    dirs = reference.camera_rays(scene.camera, width, height)
    sun = np.asarray(scene.sun.direction, dtype=np.float64)
    inner, outer = scene.planet.radius, scene.atmosphere.radius
    t0, t1 = reference.ray_sphere(eye, dirs, outer)
    air = t1 > 0.0
    along = dirs @ eye
    ground_near, ground_far = reference.ray_sphere(eye, dirs, inner)
    ground = air & (along < 0.0) & (ground_far > 0.0)
    sky = air & ~ground
    closest = np.linalg.norm(eye - along[..., None] * dirs, axis=-1)
    t_a = np.maximum(t0, 0.0)
    t_b = np.where(ground, np.maximum(ground_near, 0.0), t1)
    s_in, s_out = reference.shadow_interval(scene, eye + t_a[..., None] * dirs, dirs, np.maximum(t_b - t_a, 0.0))
    surface = eye + t_b[..., None] * dirs
    return {"sky": sky, "ground": ground, "space": ~air,
            "horizon": air & (np.abs(closest - inner) <= outer - inner),
            "sun": sky & (dirs @ sun >= math.cos(math.radians(SUN_NEIGHBOURHOOD_DEG))),
            "shadow": air & (s_out > s_in),
            "night": ground & (surface @ sun < 0.0)}


def luminance(image: np.ndarray) -> np.ndarray:
    """Rec. 709 luminance of an (H, W, 3) radiance image, NaN and Inf read as 0."""
    return np.where(np.isfinite(image), image, 0.0) @ np.array([0.2126, 0.7152, 0.0722])


def brightness_sign(actual: np.ndarray, expected: np.ndarray, where: np.ndarray) -> str | None:
    """"darker" or "brighter" where MOST of the pixels in `where` err that way, else None."""
    excess = luminance(actual)[where] - luminance(expected)[where]
    if excess.size and (excess < 0).mean() >= MOST:
        return "darker"
    if excess.size and (excess > 0).mean() >= MOST:
        return "brighter"
    return None


@dataclass(frozen=True)
class RegionCount:
    name: str
    informative: int      # pixels the assignment decides in the region
    wrong: int            # of them, the mismatching ones
    all_wrong: int        # the mismatching pixels of the whole picture

    @property
    def share(self) -> float:
        return self.wrong / self.informative if self.informative else 0.0

    @property
    def shows(self) -> bool:
        holds = self.all_wrong > 0 and self.wrong >= REGION_HOLDS * self.all_wrong
        return self.informative >= MIN_REGION_PIXELS and (self.share >= REGION_SHARE or holds)


def region_counts(regions: dict[str, np.ndarray], informative: np.ndarray,
                  mismatch: np.ndarray) -> list[RegionCount]:
    total = int(mismatch.sum())
    return [RegionCount(name, int((mask & informative).sum()), int((mask & mismatch).sum()), total)
            for name, mask in regions.items()]


def scene_evidence(required: tuple[str, ...], regions: dict[str, np.ndarray], informative: np.ndarray,
                   mismatch: np.ndarray, actual: np.ndarray, expected: np.ndarray) -> bool:
    """Whether a failing picture shows every item of `required` (SCENE_EVIDENCE names; an item
    "a|b" is shown by either): a region where RegionCount.shows (ground_alone: the ground's, with
    under SKY_RIGHT of the sky wrong), a sign where MOST of the wrong pixels of the regions
    required (of the whole picture where none is) err that way."""
    counts = {c.name: c for c in region_counts(regions, informative, mismatch)}
    named = [name.removesuffix("_alone") for item in required for name in item.split("|")
             if name.removesuffix("_alone") in regions]
    where = mismatch & np.logical_or.reduce([regions[name] for name in named]) if named else mismatch
    sign = brightness_sign(actual, expected, where)

    def shown(name):
        if name == "ground_alone":
            return counts["ground"].shows and counts["sky"].share < SKY_RIGHT
        if name in counts:
            return counts[name].shows
        return bool(mismatch.any()) if name == "decided" else name == sign
    return all(any(shown(name) for name in item.split("|")) for item in required)


def evidence_names(kind: str) -> dict[str, str]:
    return PROBE_EVIDENCE if kind == "probe" else SCENE_EVIDENCE


# -- a failure that an earlier test of the same file explains -------------------------------------
# A later test fails for its own reason only where its wrong cases are concentrated in its own
# class: more than this many times the share of wrong cases of the earlier test.
CONCENTRATION = 2.0
# A failing picture whose hint was told is its own failure where its share of wrong pixels is
# more than this many times the earlier probe's share of wrong cases.
PICTURE_CONCENTRATION = 4.0


def call_graph(text: str) -> dict[str, frozenset[str]]:
    """The functions a GLSL text defines, each with the names its body mentions."""
    graph: dict[str, set[str]] = {}
    for d in declarations(text):
        if d.kind == "function":
            graph.setdefault(d.name, set()).update(d.calls)
    return {name: frozenset(calls) for name, calls in graph.items()}


def reached(graph: dict[str, frozenset[str]], roots: frozenset[str]) -> frozenset[str]:
    """`roots` and every function of the graph they call, directly or not."""
    seen, pending = set(), [name for name in roots if name in graph]
    while pending:
        name = pending.pop()
        if name not in seen:
            seen.add(name)
            pending += [other for other in graph[name] if other in graph]
    return frozenset(seen)


def least_wrong_share(test: TestSpec, score: float) -> float:
    """The least share of wrong cases that a failing probe's score allows: a probe scores
    2 (1 - wrong / cases) - 1 of its points, and nothing from half its cases wrong
    (kinds/probe.judge_probe); of a scene's, the least share of wrong pixels: it scores in
    proportion from zero_marks_fraction right to full_marks_fraction (kinds/scene.py)."""
    earned = score / test.points if test.points else 0.0
    if test.kind == "scene":
        span = test.full_marks_fraction - test.zero_marks_fraction
        return 1.0 - test.zero_marks_fraction - max(earned, 0.0) * span
    return (1.0 - earned) / 2.0 if earned > 0.0 else 0.5


@dataclass(frozen=True)
class Failure:
    name: str                    # the earlier test
    functions: frozenset[str]    # the functions of the file it calls itself
    share: float                 # least_wrong_share of its result
    plain: bool                  # the file's first probe of these functions (no earlier probe tried them)
    hinted: bool                 # its hint was told (its evidence is there): it names the mistake


class FailureChain:
    """The probes of one file, in the spec's order, and which failing one explains a later
    failure. An earlier failing probe explains it where the later test runs the probe's
    functions (in the student's own file, itself or through the functions it calls) and
    either the probe tried a helper the later test calls (not the function it is about: for a
    scene, the file's functions that no other calls) or it was the plain probe of them, the
    first that tried them; and the later test's wrong cases are not concentrated in its own
    class (more than CONCENTRATION times the earlier probe's share; a scene's pixels are no
    class of the probe's cases, so a scene is concentrated only where its own hint was told
    and its least share of wrong pixels is over PICTURE_CONCENTRATION times the probe's share
    of wrong cases: a sunset's long sun paths magnify a depth error that few of the probe's
    cases show). A probe of one class of
    cases (rays into the sun, from space) thus speaks for its class only where the plain
    probe passes, and a wrong helper sends every later test back to the helper's probe. Where
    the plain probe fails too, a probe of one class whose hint was told explains as well, and
    one whose hint was told is chosen before those whose hints were not: a plain probe with 1
    wrong case in 160 does not stand for the class probe whose hint names the mistake. A
    scene whose own hint was not told (its evidence is not there) and that nothing else
    explains goes back to a failing probe whose hint was told: the picture holds that probe's
    class of rays (the air beyond the terminator in a view from space), and its hint names
    the mistake where the picture cannot."""

    def __init__(self, text: str):
        self.graph = call_graph(text)
        self.entry = frozenset(self.graph) - frozenset().union(*self.graph.values())
        self.failures: list[Failure] = []
        self.probed: set[str] = set()

    def functions(self, body: str | None) -> frozenset[str]:
        """The file's functions a probe's GLSL calls; a scene (no body) runs them all."""
        if body is None:
            return frozenset(self.graph)
        return frozenset(name for name in re.findall(r"\b(\w+)\s*\(", body) if name in self.graph)

    def note(self, test: TestSpec, passed: bool, score: float, body: str | None,
             hinted: bool = False) -> Failure | None:
        """Record a test's result (`body`: its probe's GLSL, None for a scene; `hinted`: its
        hint was told) and return the earlier failure that explains it, if it failed and one
        does: of several, one whose hint was told (it names the mistake; of those, the one
        with the largest share of wrong cases), else the first."""
        functions = self.functions(body)
        if body is None:
            # A scene is about the file's entry functions, its pixels no class of cases; but a
            # picture whose own hint was told, wrong in far more of its pixels than the earlier
            # probe in its cases, is not explained by that probe's few wrong cases.
            about, concentration = self.entry, PICTURE_CONCENTRATION
            share = least_wrong_share(test, score) if hinted and not passed else 0.0
        else:
            about, share, concentration = functions, least_wrong_share(test, score), CONCENTRATION
        runs = reached(self.graph, functions)
        cause = None if passed else self.explaining(runs, about, share, body is None and not hinted, concentration)
        if body is not None:
            if not passed:
                # a hint that an earlier failure replaces is not told
                self.failures.append(Failure(test.name, functions, share, not functions & self.probed,
                                             hinted and cause is None))
            self.probed |= functions
        return cause

    def explaining(self, runs: frozenset[str], about: frozenset[str], share: float,
                   unhinted_scene: bool = False, concentration: float = CONCENTRATION) -> Failure | None:
        """The earlier failure that explains a later one running `runs`, about `about`, with
        this share of wrong cases (see the class's account; concentrated beyond
        `concentration` times an earlier failure's share, it is not that failure's). Where the
        plain probe of a function fails, a probe of one class of its cases whose hint was told
        explains too: the mistake is not confined to its class, and that hint names it; so does
        one for an `unhinted_scene` that nothing else explains."""
        ran = [f for f in self.failures if f.functions and f.functions <= runs]
        sent = [f for f in ran if (f.plain or not f.functions <= about) and not share > concentration * f.share]
        plain_failed = any(f.plain for f in ran)
        named = [f for f in ran if f.hinted and (f in sent or plain_failed)
                 and not share > concentration * f.share]
        if named:
            return max(named, key=lambda f: f.share)
        if sent:
            return sent[0]
        told = [f for f in ran if f.hinted] if unhinted_scene else []
        return max(told, key=lambda f: f.share) if told else None
