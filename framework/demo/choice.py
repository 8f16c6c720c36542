"""The window's default method: the fastest that meets a target error (`--max-error`).

Every method of the registry (framework/methods.py) at a few sample counts is rendered small,
compared with the float64 reference (mean relative error, as the benchmark measures it) and
timed with the benchmark's frame timer; the fastest within the target wins
(framework/accuracy.py, which `atmos render --max-error` shares). Where none is, the most
accurate is taken, and the HUD says so. The measurement is made for the preset's view
(once per view: a new target only ranks the same figures again); the error changes as the
camera flies, the HUD shows the one measured.

At TIMING_SIZE a frame takes about 2 ms, and the fastest few within the target are near ties
that the timer's noise and a frame's fixed costs put in any order; what the window pays is a
frame at its own size. So those within CLOSE_RACE of the fastest are timed again at the
window's size (where it is larger) and take their places by that time, times within the
chooser's TIE_MARGIN of each other a tie (most accurate first), as in `atmos render`.
"""
from __future__ import annotations

import dataclasses

from .. import accuracy
from ..accuracy import (DEFAULT_MAX_ERROR, ERROR_SIZE, TIE_MARGIN, TIMING_SIZE, Choice, Measured, fixed_order,
                        ranked, tie_groups)
from ..bench.measure import Bench
from ..renderer import Renderer
from ..scene import Method, Scene

__all__ = ["DEFAULT_MAX_ERROR", "ERROR_SIZE", "TIE_MARGIN", "TIMING_SIZE", "Choice", "Measured", "candidates",
           "measure", "ranked", "pair", "next_max_error", "timed_at"]

SAMPLES = (4, 8)                    # N (and M = N where the method has light samples); each
                                    # is a program to compile (about 0.3 s on llvmpipe)
MAX_ERROR_STEPS = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1)   # the key's settings
CLOSE_RACE = 1.3                    # within this factor of the fastest at TIMING_SIZE: timed again


def candidates() -> list[Method]:
    return accuracy.candidates(SAMPLES)


def measure(renderer: Renderer, scene: Scene, methods: list[Method] | None = None) -> list[Measured]:
    """Each of `methods` (default: candidates()): its error at ERROR_SIZE and its frame time
    at TIMING_SIZE on the scene."""
    return accuracy.measure(renderer, scene, methods or candidates())


def timed_at(renderer: Renderer, scene: Scene, choices: list[Choice], size: tuple[int, int],
             times: dict[tuple, float]) -> list[Choice]:
    """`choices` (ranked) with those within the target and within CLOSE_RACE of the fastest
    timed again at `size`, the window's, and first, fastest first; unchanged where `size` is
    no larger than TIMING_SIZE or none meets the target. `times` keeps the frame times measured
    (by scene, method and size), so another target times only configurations not yet timed."""
    met = [c for c in choices if c.met]
    if not met or size[0] * size[1] <= TIMING_SIZE[0] * TIMING_SIZE[1]:
        return choices
    # A method that bands in this view races only others that do (ranked puts them last).
    racing = [c for c in met if c.ms <= CLOSE_RACE * met[0].ms and c.bands == met[0].bands]
    missing = [c.method for c in racing if (scene, c.method, size) not in times]
    if missing:
        bench = Bench(renderer, warmup=1, frames=5)
        for method, timed in zip(missing, bench.time([bench.job(scene, m, *size) for m in missing])):
            times[(scene, method, size)] = timed.median_ms
    retimed = [dataclasses.replace(c, ms=times[(scene, c.method, size)], timing_size=size)
               for c in racing]
    # Times within TIE_MARGIN of each other are a tie, decided as `atmos render` decides one
    # (most accurate first, then the registry's order), so the timer's noise does not pick.
    groups = dict(zip(map(id, retimed), tie_groups([c.ms for c in retimed], TIE_MARGIN)))
    return sorted(retimed, key=lambda c: (groups[id(c)], c.mean_error, fixed_order(c.method))) + choices[len(racing):]


def pair(choices: list[Choice]) -> tuple[Choice, Choice]:
    """The main view's choice and the split's right half: the fastest of another method."""
    first = choices[0]
    other = next((c for c in choices if c.method.name != first.method.name), first)
    return first, other


def next_max_error(current: float, step: int) -> float:
    """The next setting of the max-error key, up (step 1) or down (-1) the list."""
    index = min(range(len(MAX_ERROR_STEPS)), key=lambda i: abs(MAX_ERROR_STEPS[i] - current))
    return MAX_ERROR_STEPS[max(0, min(len(MAX_ERROR_STEPS) - 1, index + step))]
