"""Speed against accuracy for one scene: the fastest method and sample counts within a target error.

The error is the mean relative error of the HDR radiance against the float64 reference
(framework/reference.py) over the pixels the display shows (framework/metrics.py: black space
and the night side left out), as the benchmark measures it; the cost is the benchmark's frame
time. Both depend on the scene (the closed form fails at the limb, the table methods stop at
their table's error, a twilight needs many samples), so they are measured for the scene on
the spot, not taken from a table.

Two users share this module:
- the instructor's window (framework/demo/choice.py) measures a fixed set of candidates once
  per view with `measure` and ranks them again for each target with `ranked`;
- `atmos render --max-error` and `render_within` (a `Chooser`) model every method's error over
  its sample counts on a small thumbnail, time each method's cheapest configuration within the
  target, then check the fastest on a larger thumbnail (the requested size where that is
  smaller) and escalate, to more samples of the same method and then to the next method, until
  a check meets the target.

Both rank a method that tests the planet's shadow once per sample (slow, lut, skyview) after
every other method within the target where the shadow may be in view
(programs.view_may_see_shadow): within the target on average, it still draws bands along the
shadow's edge (framework/banding.py) that a split or a table does not.

The same view gets the same choice from run to run, on a loaded machine too. A Chooser times
its candidates in TIMING_BLOCKS blocks of TIMING_ROUNDS round-robin rounds: load from
elsewhere only adds time, so a candidate's fastest frame in a block is its best evidence
there, and round robin makes the block's load common to every candidate, so that frame is
taken relative to the block's median of them; the cost is the median over the blocks
(Chooser.frame_ms). Candidates whose costs lie within TIE_MARGIN of the fastest remaining one
are a tie that the timer cannot order: a tie goes most accurate first (the errors are
deterministic), then by the registry's order of methods and fewer samples. So the choice is
the fastest within the target wherever that is more than TIE_MARGIN faster than the others,
and among candidates closer than that, the most accurate.
"""
from __future__ import annotations

import math
import statistics
import time
from contextlib import contextmanager
from dataclasses import dataclass

from .frame_timer import JobTimer
from .measurement import Measurement, ReferenceCache
from .methods import method_info, names, scale_height_problem
from .programs import view_may_see_shadow
from .renderer import Frame, Renderer, loop_limit_warning
from .scene import Method, Scene, SceneError

DEFAULT_MAX_ERROR = 0.01            # mean relative error over the displayed pixels (metrics.py)
ERROR_SIZE = (64, 48)               # the reference costs about 0.7 s on the CPU at this size
TIMING_SIZE = (160, 120)            # large enough that a frame's fixed costs do not dominate
MODEL_PIXELS = 32 * 24              # the thumbnail of the error model (reference about 0.2 s)
CHECK_PIXELS = ERROR_SIZE[0] * ERROR_SIZE[1]
SAMPLE_LADDER = (2, 4, 8, 16, 32, 64)   # N, and M for the nested sums (8,516 loop passes a
                                        # block of pixels at most as llvmpipe counts them, renderer.py:
                                        # within its limit of 65,535)
ESCALATION_STEPS = 3                # more-sample configurations checked per method before the next
TIMING_ROUNDS = 5                   # round-robin frames of each timed candidate in a block
TIMING_BLOCKS = 5                   # blocks of rounds; a candidate's cost: Chooser.frame_ms
TIE_MARGIN = 0.2                    # costs within 20% of the fastest are a tie: over 8 runs at load 2.9
                                    # a cost's ratio to the fastest moved by 3-10% (one by 50%),
                                    # where the median of 3 frames picked 4 methods for far_away
                                    # (python -m framework.bench.choice_repeat)


@dataclass(frozen=True)
class Measured:
    method: Method
    mean_error: float               # against the reference at error_size
    ms: float                       # frame time at timing_size (a Chooser's: the fastest of its rounds)
    error_size: tuple[int, int] = ERROR_SIZE
    timing_size: tuple[int, int] = TIMING_SIZE


@dataclass(frozen=True)
class Choice:
    method: Method
    mean_error: float               # against the reference at error_size
    ms: float                       # frame time at timing_size (a Chooser's: the fastest of its rounds)
    max_error: float                # the target
    met: bool                       # mean_error <= max_error
    error_size: tuple[int, int] = ERROR_SIZE
    timing_size: tuple[int, int] = TIMING_SIZE
    configurations: int = 0         # configurations the choice measured (a Chooser's)
    escalations: int = 0            # checks that failed before this one
    seconds: float = 0.0            # how long choosing took
    bands: bool = False             # tests the shadow per sample, and the shadow may be in view
    cached: bool = False            # made by an earlier run and read back (choice_cache.py)

    def describe(self, scene_name: str) -> str:
        """One line: what was chosen, for which target, and the error measured."""
        target = f"{100 * self.max_error:g}%"
        verdict = (f"chose {self.method.label}" if self.met else
                   f"no configuration reaches {target}; the most accurate checked, {self.method.label}")
        return (f"{scene_name}: --max-error {target}: {verdict}, mean error {100 * self.mean_error:.3g}% "
                f"over the displayed pixels at {self.error_size[0]}x{self.error_size[1]} against the "
                f"float64 reference, "
                f"{self.ms:.2f} ms a frame at {self.timing_size[0]}x{self.timing_size[1]} "
                f"({self.configurations} configurations measured, {self.escalations} checks failed, "
                f"{self.seconds:.1f} s" + (" on an earlier run; --retime to measure again)" if self.cached else ")"))


def holding(scene: Scene, methods: list[str]) -> list[str]:
    """Those of `methods` that hold at the scene's scale height (methods.scale_heights); a
    SceneError saying why where none does."""
    problems = [scale_height_problem(name, scene.atmosphere.scale_height) for name in methods]
    if all(problems):
        raise SceneError(problems[0])
    return [name for name, problem in zip(methods, problems) if problem is None]


def candidates(samples: tuple[int, ...]) -> list[Method]:
    """Every method of the registry at each of `samples` (M = N where it has light samples)."""
    return [Method(name, n, n if method_info(name).light_samples else Method.light_samples)
            for name in names() for n in samples]


def measure(renderer: Renderer, scene: Scene, methods: list[Method],
            error_size: tuple[int, int] = ERROR_SIZE, timing_size: tuple[int, int] = TIMING_SIZE,
            bench: Measurement | None = None) -> list[Measured]:
    """Each of `methods` that holds at the scene's scale height (methods.scale_heights): its
    error at error_size and its frame time at timing_size."""
    methods = [m for m in methods if scale_height_problem(m.name, scene.atmosphere.scale_height) is None]
    bench = bench or Measurement(renderer, warmup=1, frames=5)
    errors = [bench.error(scene, m, *error_size).mean_relative for m in methods]
    times = [t.median_ms for t in bench.time([bench.job(scene, m, *timing_size) for m in methods])]
    return [Measured(m, e, t, error_size, timing_size) for m, e, t in zip(methods, errors, times)]


def bands(method: Method, shadow_in_view: bool) -> bool:
    """Whether `method` draws bands in a view: it tests the planet's shadow per sample, and the
    shadow may be in view."""
    return shadow_in_view and method_info(method.name).shadow_per_sample


def tie_groups(times: list[float], margin: float) -> list[int]:
    """Each time's group: the fastest time and those within `margin` (a fraction) of it are
    group 0, the fastest of the rest and those within margin of that group 1, and so on."""
    groups = [0] * len(times)
    order = sorted(range(len(times)), key=lambda i: times[i])
    group, start = -1, -math.inf
    for i in order:
        if times[i] > start * (1.0 + margin):
            group, start = group + 1, times[i]
        groups[i] = group
    return groups


def fixed_order(method: Method) -> tuple:
    """The order of a tie after the error: the registry's order of methods, then fewer samples."""
    return names().index(method.name), method.view_samples, method.light_samples


def ranked(measured: list[Measured], max_error: float, shadow_in_view: bool,
           tie_margin: float = 0.0) -> list[Choice]:
    """Those within max_error fastest first, then the others, most accurate first. Where the
    planet's shadow may be in view, those within max_error that test it per sample (they band
    there) come after the other methods within it. Within max_error, times within tie_margin
    of each other's (tie_groups) are a tie: most accurate first, then fixed_order."""
    choices = [Choice(m.method, m.mean_error, m.ms, max_error, m.mean_error <= max_error,
                      m.error_size, m.timing_size,
                      bands=bands(m.method, shadow_in_view))
               for m in measured]
    group = {}
    for banding in (False, True):
        racing = [c for c in choices if c.met and c.bands == banding]
        group.update(zip(map(id, racing), tie_groups([c.ms for c in racing], tie_margin)))
    return sorted(choices, key=lambda c: (not c.met, c.met and c.bands, group.get(id(c), 0),
                                          c.mean_error, fixed_order(c.method)))


def thumbnail(width: int, height: int, pixels: int) -> tuple[int, int]:
    """The image's aspect at about `pixels` pixels; the image itself where it is no larger."""
    if width * height <= pixels:
        return width, height
    scale = math.sqrt(pixels / (width * height))
    return max(1, round(width * scale)), max(1, round(height * scale))


def method_configurations(name: str, table_size: tuple[int, int]) -> list[Method]:
    """A method's configurations over SAMPLE_LADDER, cheapest first by loop iterations a
    pixel (the registry's cost: N (2M + 1) for nested sums, N otherwise)."""
    info = method_info(name)
    lights = SAMPLE_LADDER if info.light_samples else (Method.light_samples,)
    methods = [Method(name, n, m, table_size) for n in SAMPLE_LADDER for m in lights]
    return sorted(methods, key=lambda m: (info.loop_iterations(m.view_samples, m.light_samples),
                                          m.view_samples))


def cheapest_within(model: list[tuple[Method, float]], max_error: float) -> tuple[Method, float]:
    """The first (cheapest) of a method's modelled configurations within max_error, else its
    most accurate."""
    within = [entry for entry in model if entry[1] <= max_error]
    return within[0] if within else min(model, key=lambda entry: entry[1])


def check_order(ranking: list[Choice], models: dict[str, list[tuple[Method, float]]]) -> list[Method]:
    """The configurations to check, in order: each ranked method's choice followed by up to
    ESCALATION_STEPS of its configurations that cost more and were modelled more accurate
    (each more accurate than the last), then the next method's."""
    order = []
    for choice in ranking:
        model = models[choice.method.name]
        start = next(i for i, (m, _) in enumerate(model) if m == choice.method)
        error = model[start][1]
        order.append(choice.method)
        steps = 0
        for method, modelled in model[start + 1:]:
            if steps == ESCALATION_STEPS:
                break
            if modelled < error:
                order.append(method)
                error, steps = modelled, steps + 1
    return order


class Chooser:
    """Chooses configurations for one renderer, keeping the float64 references it rendered."""

    def __init__(self, renderer: Renderer, frames: int = TIMING_ROUNDS, timer: JobTimer | None = None,
                 blocks: int = TIMING_BLOCKS, references: ReferenceCache | None = None):
        """`references`: where the float64 references come from (measurement.ReferenceCache;
        by default rendered for this chooser alone)."""
        self.renderer = renderer
        self.bench = Measurement(renderer, warmup=1, frames=frames, timer=timer, references=references)
        self.blocks = blocks
        # Each method's model, by scene, method, thumbnail and table size: another target
        # for the same view ranks the same figures again.
        self._models: dict[tuple, list[tuple[Method, float]]] = {}

    def model(self, scene: Scene, name: str, size: tuple[int, int],
              table_size: tuple[int, int]) -> list[tuple[Method, float]]:
        """A method's error at each configuration (cheapest first) on a thumbnail of `size`;
        configurations this driver would cut short are left out."""
        key = (scene, name, size, table_size)
        if key not in self._models:
            self._models[key] = [(m, self.bench.error(scene, m, *size).mean_relative)
                                 for m in method_configurations(name, table_size)
                                 if loop_limit_warning(self.renderer.ctx, m) is None]
        return self._models[key]

    def best(self, scene: Scene, max_error: float, size: tuple[int, int], methods: list[str] | None = None,
             table_size: tuple[int, int] = Method.table_size) -> dict[str, tuple[Method, float]]:
        """Each method's cheapest modelled configuration within max_error on a thumbnail of
        `size` (else its most accurate), with its modelled error: {name: (method, error)}."""
        return {name: cheapest_within(self.model(scene, name, size, table_size), max_error)
                for name in methods or names()}

    def frame_ms(self, scene: Scene, methods: list[Method], size: tuple[int, int]) -> list[float]:
        """Each method's cost at `size` in ms, from `blocks` blocks of round-robin rounds
        (each block starting at another method): in each block a method's fastest frame, over
        the block's median of those (the load the block met, common to its rounds); a method's
        cost is the median over the blocks of that ratio, times the median block's load."""
        jobs = [self.bench.job(scene, m, *size) for m in methods]
        if not jobs:
            return []
        fastest = [[0.0] * self.blocks for _ in jobs]
        for block in range(self.blocks):
            order = [(block + k) % len(jobs) for k in range(len(jobs))]
            for i, times in zip(order, self.bench.time([jobs[i] for i in order])):
                fastest[i][block] = times.min_ms
        loads = [statistics.median(column) for column in zip(*fastest)]
        return [statistics.median(f / load for f, load in zip(row, loads)) * statistics.median(loads)
                for row in fastest]

    def choose(self, scene: Scene, max_error: float, width: int, height: int,
               methods: list[str] | None = None,
               table_size: tuple[int, int] = Method.table_size) -> Choice:
        """The fastest configuration of `methods` (default: the registry's) whose mean error
        is within max_error, checked at the check thumbnail, candidates within TIE_MARGIN of
        each other's cost ordered by the fixed rule of `ranked`; where none is within the
        target, the most accurate checked, with met False."""
        started = time.perf_counter()
        methods = holding(scene, methods or list(names()))
        model_size = thumbnail(width, height, MODEL_PIXELS)
        check_size = thumbnail(width, height, CHECK_PIXELS)
        timing_size = thumbnail(width, height, TIMING_SIZE[0] * TIMING_SIZE[1])
        models = {name: self.model(scene, name, model_size, table_size) for name in methods or names()}
        best = list(self.best(scene, max_error, model_size, list(models), table_size).values())
        # Only those within the target are ranked by time: the others by their error.
        within = [m for m, e in best if e <= max_error]
        times = dict(zip(within, self.frame_ms(scene, within, timing_size)))
        shadow_in_view = view_may_see_shadow(scene)
        ranking = ranked([Measured(m, e, times.get(m, math.nan), model_size, timing_size)
                          for m, e in best], max_error, shadow_in_view, TIE_MARGIN)
        checked = []
        for method in check_order(ranking, models):
            error = self.bench.error(scene, method, *check_size).mean_relative
            checked.append((method, error))
            if error <= max_error:
                break
        method, error = checked[-1] if checked[-1][1] <= max_error else min(checked, key=lambda c: c[1])
        ms = times[method] if method in times else self.frame_ms(scene, [method], timing_size)[0]
        configurations = sum(len(model) for model in models.values()) + len(checked)
        return Choice(method, error, ms, max_error, error <= max_error, check_size, timing_size,
                      configurations, len(checked) - 1 if error <= max_error else len(checked),
                      time.perf_counter() - started, bands(method, shadow_in_view))


@contextmanager
def _renderer_or_own(renderer: Renderer | None):
    """The renderer given, else one on a headless context of its own, released after."""
    if renderer is not None:
        yield renderer
        return
    from .gl_context import create_context
    ctx = create_context()
    try:
        yield Renderer(ctx)
    finally:
        ctx.release()


def choose(scene: Scene, max_error: float, width: int, height: int,
           renderer: Renderer | None = None, methods: list[str] | None = None) -> Choice:
    """The fastest method and sample counts within max_error (mean relative error over the
    displayed pixels, 0.01 for 1%) for the scene rendered at width x height (see Chooser.choose)."""
    with _renderer_or_own(renderer) as own:
        return Chooser(own).choose(scene, max_error, width, height, methods)


def render_within(scene: Scene, max_error: float, width: int, height: int,
                  renderer: Renderer | None = None,
                  methods: list[str] | None = None) -> tuple[Frame, Choice]:
    """The scene at width x height rendered by the fastest configuration within max_error,
    and that choice."""
    with _renderer_or_own(renderer) as own:
        choice = Chooser(own).choose(scene, max_error, width, height, methods)
        return own.render(scene, choice.method, width, height), choice
