"""What a failing test says: pure functions from the measured evidence (the image match, the
probe's answers, the diagnosis made of them) to the lines a student reads.

The grader measures (worker.py); this module only words what was measured, so that every line
shown can be traced to a number that shows it.
"""
from __future__ import annotations

import re

import numpy as np

from ..metrics import RADIANCE_FLOOR, relative_error
from ..renderer import LLVMPIPE_LOOP_LIMIT, llvmpipe_loop_passes
from ..scene import Method, Scene
from .diagnosis import (MIN_REGION_PIXELS, MOST, ROUNDING, Diagnosis, Failure, brightness_sign, constant_factor,
                        course_numbers, exponent_diagnosis, exponent_factor, image_diagnosis, ladder_counts, luminance,
                        negligible_share, picture_regions, probe_diagnosis, probe_evidence, region_counts,
                        relative_errors, scene_evidence)
from .image_compare import ImageMatch, where_in_rows
from .probes import ProbeSet, fmt
from .spec import TestSpec

MAX_SHOWN_CASES = 3


# The largest sample count a probe's factor (N+1)/N, N/(N+1) or (N-1)/N is named for: beyond
# it the factor is within 20% of 1, where other mistakes land by chance.
OFF_BY_ONE_MAX_COUNT = 4


def small_sample_counts(probe: ProbeSet) -> tuple[int, ...]:
    """The sample counts up to OFF_BY_ONE_MAX_COUNT that a probe's call passes: the integer
    literals of its GLSL."""
    counts = {int(n) for n in re.findall(r"(?<![\w.])(\d+)(?![\w.])", probe.body)}
    return tuple(sorted(n for n in counts if n <= OFF_BY_ONE_MAX_COUNT))


def factor_tolerance(test: TestSpec) -> float:
    """How closely a probe's answers must share one factor for it to be named."""
    return max(2 * test.rtol, 0.02)


# The regions of a picture in the words of a message (diagnosis.picture_regions).
REGION_WORDS = {"sky": "sky", "ground": "ground", "space": "space", "horizon": "near the horizon or limb",
                "sun": "near the sun", "shadow": "through the planet's shadow", "night": "night-side ground"}
# The parts of a picture a constant factor is looked for in, when the whole is not uniformly
# scaled (an unscaled ground beside a scaled sky).
FACTOR_REGIONS = ("sky", "ground")
# What a picture turned one of image_compare.TURNS ways says about the camera.
TURN_CAUSES = {"upside down": "check the y axis", "mirrored left-right": "check the x axis",
               "turned half a turn": "check the sign of right"}
FACTOR_WORDS = {"sky": "sky, the air with no ground behind it", "ground": "ground, seen through the air"}
# What a probe's wrong answers say where they are a known mistake's (diagnosis.PROBE_EVIDENCE).
MISTAKES = {
    "unclamped_view_depth":
        "Your wrong answers are what the closed form gives with the depth back to Pa left unclamped: D(Pa P) is a "
        "difference of two fitted depths, and where scale() is off it comes out below 0, so that "
        "exp(-(4 pi K) depth) brightens the sample beyond its sunlight. Clamp it at 0, max(view_depth, 0.0), as "
        "optical_depth_between_closed_form does.",
    "azimuth_from_across":
        "Your wrong answers are the coordinates of an azimuth measured from frame[2], the direction across the "
        "sun's vertical plane: phi is measured from frame[1], the horizontal direction towards the sun, so its "
        "cosine is the first component of normalize(vec2(dot(dir, frame[1]), dot(dir, frame[2]))).",
    "mirrored_in_the_sun_plane":
        "Your wrong answers are the expected directions mirrored in the sun's vertical plane: the table holds phi in "
        "[0, pi], on frame[2]'s side of the plane, so sin(phi) = sqrt(1 - cos(phi)^2) is at least 0.",
}
# What a camera's rays say where they come out right for the pixels mirrored or moved by half a
# pixel (the rechecks of probes/camera.py): the mistake and where it comes from, in place of the hint.
CAMERA_MISTAKES = {
    "upside_down": "Your rays come out upside down: asked again with each pixel's row mirrored (pixel.y -> "
                   "resolution.y - pixel.y), most wrong cases come right. gl_FragCoord's origin is the BOTTOM-left, "
                   "so ndc.y = 2 pixel.y / resolution.y - 1 grows upwards, along true_up = cross(right, forward): "
                   "check the sign of ndc.y and of the up vector.",
    "mirrored_left_right": "Your rays come out mirrored left-right: asked again with each pixel's column mirrored "
                           "(pixel.x -> resolution.x - pixel.x), most wrong cases come right. ndc.x grows to the "
                           "right, along right = normalize(cross(forward, up)): check the sign of ndc.x.",
    "turned_half_a_turn": "Your rays come out turned half a turn: asked again with each pixel mirrored in x and in y, "
                          "most wrong cases come right. right = normalize(cross(forward, up)), not cross(up, forward), "
                          "which reverses right and true_up = cross(right, forward) with it.",
    "half_a_pixel_added": "Your rays are half a pixel off: asked again with each pixel half a pixel lower and to the "
                          "left, most wrong cases come right. gl_FragCoord.xy is already the pixel's centre (x + 0.5, "
                          "y + 0.5): map it as it is, ndc = 2 pixel / resolution - 1, without adding 0.5.",
    "half_a_pixel_taken_off": "Your rays are half a pixel off: asked again with each pixel half a pixel higher and to "
                              "the right, most wrong cases come right. gl_FragCoord.xy is already the pixel's centre "
                              "(x + 0.5, y + 0.5): map it as it is, ndc = 2 pixel / resolution - 1, without taking "
                              "0.5 off.",
}


def scene_message(test: TestSpec, marks_wrong_segments: bool, scene: Scene, method: Method, actual: np.ndarray,
                  expected: np.ndarray, match: ImageMatch, loop_budget: bool) -> str:
    """A scene test's message: the share of matching pixels and, where it falls short of full
    marks, what the picture's differences show. `marks_wrong_segments`: the picture shows -1
    where ray_sphere's view segment is not the solution's (its spec's [standin]); `loop_budget`:
    llvmpipe's loop budget may be the cause (the assignment's own file runs the nested sums and
    its probes passed; said only where the picture is not far_too_bright)."""
    height, width = actual.shape[:2]
    lines = [f"{match.fraction:.1%} of the {match.informative} pixels this assignment decides are within "
             f"{test.tolerance:.0%} of the solution's (full marks from {test.full_marks_fraction:.0%}, "
             f"none at {test.zero_marks_fraction:.0%} or less)."]
    if match.fraction < test.full_marks_fraction:
        regions = picture_regions(scene, width, height)
        factor = picture_factor(test, scene, method, actual, expected, match, regions)
        turns = [name for name, share in match.turned_fractions.items() if share >= test.full_marks_fraction]
        flipped = bool(turns)
        if factor:
            lines.append(factor.message)
        lines.append(where_in_rows(match.mismatch, match.decided, regions))
        lines.append(where_wrong(regions, match, actual, expected))
        if flipped:
            lines.append(f"Your image matches the solution's {' and '.join(turns)}: "
                         f"{', or '.join(TURN_CAUSES[name] for name in turns)}.")
        if marks_wrong_segments and (actual < 0).any():
            lines.append(f"{int((actual < 0).any(axis=-1).sum())} pixels show -1: there your ray_sphere "
                         f"finds another view segment (where the ray enters and leaves the air, or "
                         f"meets the ground) than the solution's.")
        if not ((factor and factor.explained) or flipped):
            if test.hint and scene_evidence(test.hint_evidence, regions, match.decided, match.mismatch,
                                            actual, expected):
                lines.append("Hint: " + test.hint)
            else:
                lines.append(worst_pixels(actual, expected, match))
        if loop_budget and not factor and not far_too_bright(actual, expected, match.mismatch):
            lines.append(loop_budget_note(method))
    if match.non_finite:
        lines.append(f"{match.non_finite} pixels are NaN or Inf (counted as wrong).")
    return "\n".join(lines)


def picture_factor(test: TestSpec, scene: Scene, method: Method, actual: np.ndarray, expected: np.ndarray,
                   match: ImageMatch, regions: dict[str, np.ndarray]) -> Diagnosis | None:
    """A constant factor of the whole picture, or else of the first of FACTOR_REGIONS that is
    uniformly scaled (the sky of a view from space where only the air's light is scaled)."""
    samples = (method.view_samples, method.light_samples)
    factor = image_diagnosis(actual, expected, match.decided, test.tolerance, scene, samples, RADIANCE_FLOOR)
    for name in FACTOR_REGIONS:
        if factor:
            break
        part = match.decided & regions[name]
        factor = image_diagnosis(actual, expected, part, test.tolerance, scene, samples, RADIANCE_FLOOR,
                                 f"the {FACTOR_WORDS[name]} ({int(part.sum())} of the {match.informative} "
                                 f"pixels this assignment decides)")
    return factor


# A loop cut short leaves a sum short: the light's (a darker picture) or the optical depth's
# that dims it (brighter by the extinction left out: its worst pixels 1.25 times for busy work
# that cuts the slow integral's loops). A picture whose wrong pixels are mostly more than
# this many times too bright has a sum too large, not one cut short.
CUT_SHORT_MAX_GAIN = 2.0


def far_too_bright(actual: np.ndarray, expected: np.ndarray, mismatch: np.ndarray) -> bool:
    """Whether most of the wrong pixels are over CUT_SHORT_MAX_GAIN times the solution's luminance."""
    got, want = luminance(actual)[mismatch], luminance(expected)[mismatch]
    return bool(got.size) and float(np.mean(got > CUT_SHORT_MAX_GAIN * want)) >= MOST


def where_wrong(regions: dict[str, np.ndarray], match: ImageMatch, actual: np.ndarray,
                expected: np.ndarray) -> str:
    """Where the wrong pixels are, region by region, and which way most of them err."""
    counts = [c for c in region_counts(regions, match.decided, match.mismatch) if c.informative >= MIN_REGION_PIXELS]
    parts = [f"{REGION_WORDS[c.name]} {c.share:.0%} of {c.informative}" for c in counts]
    sign = brightness_sign(actual, expected, match.mismatch)
    said = f"; most are {sign} than the solution's" if sign else ""
    return f"Wrong pixels by region: {', '.join(parts)}{said}."


def worst_pixels(actual: np.ndarray, expected: np.ndarray, match: ImageMatch) -> str:
    """The wrong pixels that differ most (relative), said where no hint fits what was measured."""
    error = np.where(match.mismatch, relative_error(actual, expected).max(axis=-1), -1.0)
    worst = np.argsort(error, axis=None)[::-1][:MAX_SHOWN_CASES]
    shown = [f"(x {x}, row {y}) expected {fmt(expected[y, x])}, got {fmt(actual[y, x])}"
             for y, x in (np.unravel_index(i, error.shape) for i in worst) if error[y, x] >= 0.0]
    return "The largest differences: " + "; ".join(shown) + "."


# What both loop notes say first: the driver's budget, as the student meets it.
LOOP_BUDGET_SENTENCE = (f"Note: this grader's renderer (llvmpipe) stops a pixel's loops after "
                        f"{LLVMPIPE_LOOP_LIMIT} loop passes in all (each loop's iterations and one more "
                        f"for its exit test)")


def loop_budget_note(method: Method) -> str:
    return (f"{LOOP_BUDGET_SENTENCE}; this scene asks {method.label}, "
            f"{llvmpipe_loop_passes(method)} for the nested sums. A function that loops far more "
            f"often than its sample counts ask is cut short here, and its picture is wrong "
            f"even where its probes pass.")


def loops_cut_note(cut: int, wrong: int) -> str:
    """What a probe whose function ran out of llvmpipe's loop budget in `cut` of its `wrong`
    cases says (measured: kinds/probe.COUNT_SPARE_PASSES)."""
    return (f"{LOOP_BUDGET_SENTENCE}, and your loops used all of "
            f"them in {cut} of the {wrong} wrong cases (a loop run after the call had no passes left): their sums "
            f"stopped short. A function that loops far more often than its sample counts ask (a depth computed "
            f"again in a loop of its own, a sum repeated) passes at small counts and is cut short at large ones: "
            f"loop as often as the counts ask, each optical depth once per sample.")


def probe_message(test: TestSpec, probe: ProbeSet, got: np.ndarray, wrong: np.ndarray,
                  rechecked=frozenset(), loops_cut: int = 0) -> str:
    """A failing probe's message: how many cases are wrong (`wrong`, their indices), what
    they have in common, the worst of them, and the hint where its evidence is there
    (`rechecked`: the evidence of the probe's rechecks, kinds/probe.rechecked_evidence;
    `loops_cut`: how many wrong cases ran out of llvmpipe's loop budget, where most did the
    evidence loops_cut, which explains the failure: no constant factor is named, and no hint
    but one that names that evidence)."""
    cut_short = loops_cut > 0 and loops_cut >= MOST * len(wrong)
    expected = probe.expected
    unit = 1.0 if probe.scale is None else probe.scale[:, None]
    finite = np.isfinite(got).all(axis=1)
    unit_text = f" {probe.scale_name}" if probe.scale_name else ""
    lines = [f"{len(wrong)} of {len(expected)} cases wrong (tolerance {test.atol:g}{unit_text} + "
             f"{test.rtol:g} x |expected|)."]
    if (~finite).any():
        lines.append(f"{int((~finite).sum())} results are not finite (NaN or Inf), first in "
                     f"{probe.calls[int(np.flatnonzero(~finite)[0])]}.")
    if zero_answers(got[wrong], expected[wrong]):
        lines.append("Every wrong answer is exactly 0 where the expected value is not: nothing reaches the sum, "
                     "or one of its factors is 0.")
    # A probe measured in a per-case unit of length (probe.scale) is geometry: no density in it.
    factor = None if cut_short else probe_diagnosis(got, expected, factor_tolerance(test), probe.scene,
                                                    (probe.light_samples,), test.atol, density=probe.scale is None,
                                                    other_counts=small_sample_counts(probe))
    if not factor and probe.exponent and not cut_short:
        factor = exponent_diagnosis(got, expected, factor_tolerance(test), probe.scene, probe.exponent)
    if factor:
        lines.append(factor.message)
    floor = test.atol if probe.scale is None else unit
    shown = probe_evidence(got, expected, wrong, unit, floor, probe.roots) | set(rechecked)
    if cut_short:
        shown.add("loops_cut")
    if probe.exponent and exponent_factor(got, expected, factor_tolerance(test)) is not None:
        shown.add("scaled_exponent")
    swapped = "order" in shown
    if swapped:
        lines.append("Your two distances come in the wrong order: return the near one first (t0 <= t1).")
    if probe.roots:
        lines += root_lines(got[wrong], expected[wrong], shown)
    camera = [CAMERA_MISTAKES[name] for name in CAMERA_MISTAKES if name in shown][:1]
    lines += camera
    one_root = "reciprocal_root" in shown and not swapped
    errors = relative_errors(got[wrong], expected[wrong], floor if np.ndim(floor) == 0 else floor[wrong])
    for i in shown_cases(wrong, errors, excess_of(got[wrong], expected[wrong])):
        lines.append(f"  {probe.calls[i]}: expected {fmt(expected[i])}, got {fmt(got[i])}")
    if probe.note:
        lines.append(probe.note)
    if loops_cut:
        lines.append(loops_cut_note(loops_cut, len(wrong)))
    written_in = course_numbers(got, expected, wrong, probe.course_expected, test.atol * unit, test.rtol)
    if written_in:
        lines.append(course_numbers_note(probe.scene, written_in))
    # Answers that are a known mistake's (its model's, ProbeSet.mistake_expected) name it; the
    # hints they explain are left out, all but one whose evidence names the mistake.
    mistakes = course_numbers(got, expected, wrong, probe.mistake_expected, test.atol * unit, test.rtol)
    lines += [MISTAKES[name] for name in mistakes]
    shown |= set(mistakes)
    named = {name for item in test.hint_evidence for name in item.split("|")}
    lines += hint_lines(test, shown, bool((factor and factor.explained) or swapped or one_root or written_in
                                          or set(mistakes) - named or camera or (cut_short and "loops_cut" not in named)),
                        excess_of(got[wrong], expected[wrong]))
    return "\n".join(lines)


def course_numbers_note(world: Scene, written_in: list[str]) -> str:
    """What answers on another world that follow the course's constants `written_in` say."""
    atmosphere = world.atmosphere
    return (f"These cases are on another world than the course's (radii {world.planet.radius:g} and "
            f"{atmosphere.radius:g}, H0 {atmosphere.scale_height:g}, Kr {atmosphere.rayleigh:g}, Km {atmosphere.mie:g}, "
            f"g {atmosphere.mie_g:g}, ESun {atmosphere.sun_intensity:g}), and your wrong answers are what it gives "
            f"with the course's {' and '.join(written_in)} in place of its own: read every constant from its uniform "
            f"(u_sun_intensity, u_scale_height, atmosphere_thickness(), ...), never write the course's numbers in.")


def excess_of(got: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """Per (wrong) case, how much its answer's components exceed the expected ones in all
    (the sign diagnosis.probe_evidence reads), NaN where an answer is not finite."""
    with np.errstate(invalid="ignore"):
        return np.where(np.isfinite(got).all(axis=1), (got - expected).sum(axis=1), np.nan)


def shown_cases(wrong: np.ndarray, errors: np.ndarray, excess: np.ndarray) -> list[int]:
    """The wrong cases a message shows: the largest relative errors, and among them the worst
    too large and the worst too small where the answers err both ways, so that the cases
    shown bear out what the message says of their signs (a too-small answer is at most 100%
    off, a too-large one without bound: the largest errors alone would all be too large)."""
    order = np.argsort(-errors, kind="stable")
    worst_each_way = [next(k for k in order if side(excess[k])) for side in (lambda e: e > 0, lambda e: e < 0)
                      if any(side(e) for e in excess)]
    chosen = set(worst_each_way)
    for k in order:
        if len(chosen) >= MAX_SHOWN_CASES:
            break
        chosen.add(k)
    return [int(wrong[k]) for k in order if k in chosen]


def zero_answers(got: np.ndarray, expected: np.ndarray) -> bool:
    """Whether every one of these (wrong) answers is exactly 0 and none of their expected values is."""
    return bool(len(got)) and bool((got == 0.0).all()) and bool((np.abs(expected).max(axis=1) > 0.0).all())


def root_lines(got: np.ndarray, expected: np.ndarray, shown: set[str]) -> list[str]:
    """What the wrong pairs of a ray's distances show: hits answered as misses and misses as
    hits, one root right."""
    lines = []
    missed, misses = (got == -1.0).all(axis=1), (expected == -1.0).all(axis=1)
    hit_missed = int((missed & ~misses).sum())
    if "missed_hits" in shown:
        lines.append(f"All {hit_missed} wrong cases are rays that meet the sphere, and your function reports a miss "
                     f"(-1, -1): these rays hit. A ray hits where radius^2 - |closest point|^2 >= 0.")
    elif hit_missed:
        lines.append(f"{hit_missed} of the wrong cases are rays that meet the sphere, and your function reports a "
                     f"miss (-1, -1): these rays hit.")
    if (misses & ~missed).any():
        lines.append(f"{int((misses & ~missed).sum())} of the wrong cases are rays that miss the sphere, and your "
                     f"function reports a hit: misses return vec2(-1.0).")
    if "reciprocal_root" in shown and "order" not in shown:
        lines.append("In every wrong case one of your two distances is right and the other is the reciprocal of "
                     "the expected one: the roots' product is c = |origin|^2 - radius^2, so the second root is "
                     "c / q, not q / c.")
    elif "one_root" in shown and "order" not in shown:
        lines.append("In every wrong case one of your two distances is right and the other is not: look at how "
                     "the other one is found.")
    return lines


# What a probe's wrong answers show, in the words of a message, where no hint fits them
# (besides their signs, sign_words).
PATTERN_WORDS = {"hits_off": "some distances of rays answered as hits off",
                 "rounding": f"each within {ROUNDING:.1%} of its expected value (precision lost, not a formula)",
                 "far_off": "some far off (a formula, not rounding)", "misses": "some hits answered as misses or "
                 "misses as hits", "not_finite": "some NaN or Inf"}


def hint_lines(test: TestSpec, shown: set[str], explained: bool, excess: np.ndarray) -> list[str]:
    """The hint where every item of its evidence is among `shown` and no diagnosis explains
    the failure; where it does not fit, what the answers show instead (`excess`: excess_of
    the wrong cases, whose signs are counted)."""
    if explained or not test.hint:
        return []
    if test.hint_evidence and all(any(name in shown for name in item.split("|")) for item in test.hint_evidence):
        return ["Hint: " + test.hint]
    pattern = sign_words(shown, excess) + [PATTERN_WORDS[name] for name in PATTERN_WORDS if name in shown]
    return [f"The wrong answers are {', '.join(pattern)}."] if pattern else []


def sign_words(shown: set[str], excess: np.ndarray) -> list[str]:
    """Which way the wrong answers err (the evidence too_large, too_small or both_ways), with
    how many err each way (`excess`: excess_of the wrong cases)."""
    larger, smaller, count = int((excess > 0).sum()), int((excess < 0).sum()), len(excess)
    if "too_large" in shown:
        return ["all too large" if larger == count else
                f"mostly too large ({larger} of the {count} wrong answers, {smaller} too small)"]
    if "too_small" in shown:
        return ["all too small" if smaller == count else
                f"mostly too small ({smaller} of the {count} wrong answers, {larger} too large)"]
    if "both_ways" in shown:
        return [f"some too large and some too small ({larger} and {smaller})"]
    return []


def convergence_message(test: TestSpec, probe: ProbeSet, answers: list[np.ndarray], errors: list[float],
                        coarse_error: float, default_gain: float) -> str:
    """A sample-ladder probe that does not converge as a quadrature does: its mean deviation
    at each count (`errors`), which of the conditions it misses, and the hint."""
    expected = probe.expected
    first, last = probe.sample_ladder[0], probe.sample_ladder[-1]
    summary = ", ".join(f"{e:.3%} with {n} samples" if np.isfinite(e) else
                        f"not finite (NaN or Inf) in {int((~np.isfinite(a).all(axis=1)).sum())} of {len(a)} cases "
                        f"with {n} samples" for n, e, a in zip(probe.sample_ladder, errors, answers))
    gain = test.convergence_gain
    lines = [f"Mean deviation from the converged float64 integral: {summary}."]
    for n, a in zip(probe.sample_ladder, answers):
        bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
        if len(bad):
            lines.append(f"With {n} samples the answers are not finite in " +
                         "; ".join(probe.calls[i] for i in bad[:MAX_SHOWN_CASES]) + ".")
            break
    if errors[-1] > test.rtol:
        branch = "inaccurate"
        lines.append(f"With {last} samples it should be within {test.rtol:.0%}.")
    elif errors[0] >= coarse_error and gain > default_gain:
        branch = "slow_convergence"
        lines.append(f"From {first} to {last} samples the deviation should fall at least {gain:g}-fold "
                     f"(it fell {errors[0] / max(errors[-1], 1e-300):.1f}-fold): a rule whose nodes straddle "
                     f"a jump of the integrand converges more slowly than that.")
    else:
        branch = "ignores_samples"
        lines.append(f"The answer hardly changes between {first} and {last} samples: it must come from "
                     f"the sample counts it is given (view_samples, light_samples), not a fixed or exact formula.")
    factors = [constant_factor(answer, expected, factor_tolerance(test), test.atol,
                               negligible=negligible_share(test.atol)) for answer in answers]
    counts = ladder_counts(factors, probe.sample_ladder)
    factor = probe_diagnosis(answers[-1], expected, factor_tolerance(test), probe.scene, counts, test.atol,
                             other_counts=counts)
    if factor:
        lines.insert(1, factor.message)
    last_wrong = np.flatnonzero(relative_errors(answers[-1], expected, test.atol) > test.rtol)
    shown = {branch} | probe_evidence(answers[-1], expected, last_wrong, floor=test.atol)
    lines += hint_lines(test, shown, bool(factor and factor.explained), excess_of(answers[-1][last_wrong],
                                                                                 expected[last_wrong]))
    return "\n".join(lines)


def fix_first(test: TestSpec, output: str, cause: Failure, functions: frozenset[str]) -> str:
    """A failing test's message where an earlier failure of the same file explains it
    (diagnosis.FailureChain): its hint left out, as the evidence here does not single out the
    cause it names, and the earlier test named instead. `functions`: those this test calls."""
    output = output.replace("\nHint: " + test.hint, "") if test.hint else output
    names = " and ".join(f"{name}()" for name in sorted(cause.functions))
    if test.kind == "scene":
        why = f"this picture is drawn with {names}, which fails there, and may be wrong only through it"
    elif cause.functions <= functions:
        why = f"{names} fails there as often as here, so the cause need not be this test's own"
    else:
        why = f"this test runs {names}, which fails there, and may fail only through it"
    return f"{output}\nFix '{cause.name}' first: {why}."
