"""What a failing test says: pure functions from the measured evidence (the image match, the
probe's answers, the diagnosis made of them) to the lines a student reads.

The grader measures (worker.py); this module only words what was measured, so that every line
shown can be traced to a number that shows it.
"""
from __future__ import annotations

import numpy as np

from ..metrics import RADIANCE_FLOOR
from ..renderer import LLVMPIPE_LOOP_LIMIT, llvmpipe_loop_passes
from ..scene import Method, Scene
from .diagnosis import image_diagnosis, probe_diagnosis, swapped_roots
from .image_compare import ImageMatch
from .probes import ProbeSet, fmt
from .spec import TestSpec

MAX_SHOWN_CASES = 3


def factor_tolerance(test: TestSpec) -> float:
    """How closely a probe's answers must share one factor for it to be named."""
    return max(2 * test.rtol, 0.02)


def scene_message(test: TestSpec, assignment: str, scene: Scene, method: Method, actual: np.ndarray,
                  expected: np.ndarray, match: ImageMatch, loop_budget: bool) -> str:
    """A scene test's message: the share of matching pixels and, where it falls short of full
    marks, what the picture's differences show. `loop_budget`: llvmpipe's loop budget may be
    the cause (the assignment's own file runs the nested sums and its probes passed)."""
    height = actual.shape[0]
    lines = [f"{match.fraction:.1%} of the {match.informative} pixels this assignment decides are within "
             f"{test.tolerance:.0%} of the solution's (full marks from {test.full_marks_fraction:.0%}, "
             f"none at {test.zero_marks_fraction:.0%} or less)."]
    if match.fraction < test.full_marks_fraction:
        factor = image_diagnosis(actual, expected, match.decided, test.tolerance, scene,
                                 (method.view_samples, method.light_samples), RADIANCE_FLOOR)
        flipped = match.flipped_fraction >= test.full_marks_fraction
        if factor:
            lines.append(factor.message)
        if match.spread:
            lines.append(f"The differences are spread over most of the picture's {height} rows.")
        else:
            lines.append(f"Most differences are in rows {match.worst_rows[0]}-{match.worst_rows[1]} "
                         f"of {height} (row 0 is the top).")
        if flipped:
            lines.append("Your image matches the solution's upside down: check the y axis.")
        if assignment == "ray_sphere" and (actual < 0).any():
            lines.append(f"{int((actual < 0).any(axis=-1).sum())} pixels show -1: there your ray_sphere "
                         f"finds another view segment (where the ray enters and leaves the air, or "
                         f"meets the ground) than the solution's.")
        if test.hint and not ((factor and factor.explained) or flipped):
            lines.append("Hint: " + test.hint)
        if loop_budget and not factor:
            lines.append(loop_budget_note(method))
    if match.non_finite:
        lines.append(f"{match.non_finite} pixels are NaN or Inf (counted as wrong).")
    return "\n".join(lines)


def loop_budget_note(method: Method) -> str:
    return (f"Note: this grader's renderer (llvmpipe) stops a pixel's loops after "
            f"{LLVMPIPE_LOOP_LIMIT} loop passes in all (each loop's iterations and one more "
            f"for its exit test); this scene asks {method.label}, "
            f"{llvmpipe_loop_passes(method)} for the nested sums. A function that loops far more "
            f"often than its sample counts ask is cut short here, and its picture is wrong "
            f"even where its probes pass.")


def probe_message(test: TestSpec, probe: ProbeSet, got: np.ndarray, wrong: np.ndarray) -> str:
    """A failing probe's message: how many cases are wrong (`wrong`, their indices), what
    they have in common, the first of them, and the hint."""
    expected = probe.expected
    unit = 1.0 if probe.scale is None else probe.scale[:, None]
    finite = np.isfinite(got).all(axis=1)
    unit_text = "" if probe.scale is None else f" {probe.scale_name}"
    lines = [f"{len(wrong)} of {len(expected)} cases wrong (tolerance {test.atol:g}{unit_text} + "
             f"{test.rtol:g} x |expected|)."]
    if (~finite).any():
        lines.append(f"{int((~finite).sum())} results are NaN or Inf.")
    factor = probe_diagnosis(got, expected, factor_tolerance(test), probe.scene, (probe.light_samples,), test.atol)
    if factor:
        lines.append(factor.message)
    swapped = expected.shape[1] == 2 and swapped_roots(got[wrong], expected[wrong],
                                                       1.0 if probe.scale is None else unit[wrong])
    if swapped:
        lines.append("Your two distances come in the wrong order: return the near one first (t0 <= t1).")
    for i in wrong[:MAX_SHOWN_CASES]:
        lines.append(f"  {probe.calls[i]}: expected {fmt(expected[i])}, got {fmt(got[i])}")
    if probe.note:
        lines.append(probe.note)
    if test.hint and not ((factor and factor.explained) or swapped):
        lines.append("Hint: " + test.hint)
    return "\n".join(lines)


def convergence_message(test: TestSpec, probe: ProbeSet, answers: list[np.ndarray], errors: list[float],
                        coarse_error: float, default_gain: float) -> str:
    """A sample-ladder probe that does not converge as a quadrature does: its mean deviation
    at each count (`errors`), which of the conditions it misses, and the hint."""
    expected = probe.expected
    first, last = probe.sample_ladder[0], probe.sample_ladder[-1]
    summary = ", ".join(f"{e:.3%} with {n} samples" for n, e in zip(probe.sample_ladder, errors))
    gain = test.convergence_gain
    lines = [f"Mean deviation from the converged float64 integral: {summary}."]
    if errors[-1] > test.rtol:
        lines.append(f"With {last} samples it should be within {test.rtol:.0%}.")
    elif errors[0] >= coarse_error and gain > default_gain:
        lines.append(f"From {first} to {last} samples the deviation should fall at least {gain:g}-fold "
                     f"(it fell {errors[0] / max(errors[-1], 1e-300):.1f}-fold): a rule whose nodes straddle "
                     f"a jump of the integrand converges more slowly than that.")
    else:
        lines.append(f"The answer hardly changes between {first} and {last} samples: it must come from "
                     f"the sample counts it is given (view_samples, light_samples), not a fixed or exact formula.")
    factor = probe_diagnosis(answers[-1], expected, factor_tolerance(test), probe.scene,
                             probe.sample_ladder, test.atol)
    if factor:
        lines.insert(1, factor.message)
    if test.hint and not (factor and factor.explained):
        lines.append("Hint: " + test.hint)
    return "\n".join(lines)
