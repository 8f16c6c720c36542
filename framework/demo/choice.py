"""The window's default method: the fastest that meets a target error (`--max-error`).

Every method of the registry (framework/methods.py) at a few sample counts is rendered small,
compared with the float64 reference (mean relative error, as the benchmark measures it) and
timed with the benchmark's frame timer; the fastest within the target wins. Where none is,
the most accurate is taken, and the HUD says so. The measurement is made for the preset's view
(once per view: a new target only ranks the same figures again); the error changes as the
camera flies, the HUD shows the one measured.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..bench.measure import Bench
from ..methods import method_info, names
from ..renderer import Renderer
from ..scene import Method, Scene

DEFAULT_MAX_ERROR = 0.01            # mean relative error against the float64 reference
SAMPLES = (4, 8)                    # N (and M = N where the method has light samples); each
                                    # is a program to compile (about 0.3 s on llvmpipe)
ERROR_SIZE = (64, 48)               # the reference costs about 0.7 s on the CPU at this size
TIMING_SIZE = (160, 120)            # large enough that a frame's fixed costs do not dominate
MAX_ERROR_STEPS = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1)   # the key's settings


@dataclass(frozen=True)
class Measured:
    method: Method
    mean_error: float               # against the reference at ERROR_SIZE
    ms: float                       # median frame time at TIMING_SIZE


@dataclass(frozen=True)
class Choice:
    method: Method
    mean_error: float
    ms: float
    max_error: float                # the target
    met: bool                       # mean_error <= max_error


def candidates() -> list[Method]:
    return [Method(name, n, n if method_info(name).light_samples else Method.light_samples)
            for name in names() for n in SAMPLES]


def measure(renderer: Renderer, scene: Scene, methods: list[Method] | None = None) -> list[Measured]:
    """Each of `methods` (default: candidates()): its error and its frame time on the scene."""
    bench = Bench(renderer, warmup=1, frames=5)
    methods = methods or candidates()
    errors = [bench.error(scene, m, *ERROR_SIZE).mean_relative for m in methods]
    times = [t.median_ms for t in bench.time([bench.job(scene, m, *TIMING_SIZE) for m in methods])]
    return [Measured(m, e, t) for m, e, t in zip(methods, errors, times)]


def ranked(measured: list[Measured], max_error: float) -> list[Choice]:
    """Those within max_error fastest first, then the others, most accurate first."""
    choices = [Choice(m.method, m.mean_error, m.ms, max_error, m.mean_error <= max_error)
               for m in measured]
    return sorted(choices, key=lambda c: (not c.met, c.ms if c.met else c.mean_error))


def pair(choices: list[Choice]) -> tuple[Choice, Choice]:
    """The main view's choice and the split's right half: the fastest of another method."""
    first = choices[0]
    other = next((c for c in choices if c.method.name != first.method.name), first)
    return first, other


def next_max_error(current: float, step: int) -> float:
    """The next setting of the max-error key, up (step 1) or down (-1) the list."""
    index = min(range(len(MAX_ERROR_STEPS)), key=lambda i: abs(MAX_ERROR_STEPS[i] - current))
    return MAX_ERROR_STEPS[max(0, min(len(MAX_ERROR_STEPS) - 1, index + step))]
