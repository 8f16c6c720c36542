"""`atmos bench`: the speed/accuracy trade of every method of the registry, measured.

Every method at every sample count on the same presets, timed per frame (framework.bench.timing)
and compared with the float64 reference (framework.reference, cached per scene and size);
the cost's growth with image size and sample counts; what specialising the program saves;
where the closed form is valid; and the fitted scale() against O'Neil's. Writes CSV,
Markdown and (with matplotlib) pictures into one folder.
"""
from __future__ import annotations

import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..gl_context import create_context, make_current, renderer_name
from ..renderer import Renderer
from . import plot, report
from .config import BenchPlan
from .measure import Bench, Row
from .own_methods import MethodsReport, methods_steps, run_methods
from .progress import Progress
from .scale_fit_report import ScaleFitReport, run_scale_fit, scale_fit_steps
from .scaling import Series, run_scaling, scaling_markdown, scaling_steps
from .specialisation import Specialisation, run_specialisation, specialisation_steps
from .sweep import Headline, SweepSummary, headline_steps, run_headline, run_sweep, sweep_steps
from .timing import is_software_renderer
from .validity import ValidityMap, run_validity, validity_steps

SECTIONS = ("sweep", "headline", "scaling", "specialisation", "validity", "scale_fit", "methods")
# Each section: the BenchResult field it fills and the function that runs it.
_RUNS = {"sweep": ("rows", run_sweep), "headline": ("headline", run_headline),
         "scaling": ("scaling", run_scaling), "specialisation": ("specialisation", run_specialisation),
         "validity": ("validity", run_validity), "scale_fit": ("scale_fit", run_scale_fit),
         "methods": ("methods", run_methods)}
_STEPS = {"sweep": sweep_steps, "headline": headline_steps, "scaling": scaling_steps,
          "specialisation": specialisation_steps, "validity": validity_steps,
          "scale_fit": scale_fit_steps, "methods": methods_steps}


@dataclass
class BenchResult:
    plan: BenchPlan
    machine: str
    rows: list[Row] = field(default_factory=list)
    headline: Headline | None = None
    scaling: list[Series] | None = None
    specialisation: Specialisation | None = None
    validity: ValidityMap | None = None
    scale_fit: ScaleFitReport | None = None
    methods: MethodsReport | None = None
    files: list[Path] = field(default_factory=list)
    seconds: float = 0.0


def machine_description(ctx) -> str:
    clock = ("wall clock to glFinish (software rasteriser: its timer query is not the frame "
             "time, see framework/bench/timing.py)" if is_software_renderer(ctx) else "GL timer query")
    load = ""
    if hasattr(os, "getloadavg"):
        load = f", load average {os.getloadavg()[0]:.1f} at start"
    return (f"{renderer_name(ctx)}; {platform.processor() or platform.machine()}, "
            f"{os.cpu_count()} cores{load}; Python {platform.python_version()}; frame time: {clock}")


def run_bench(out: Path, plan: BenchPlan, progress: bool = True, log=None, ctx=None) -> BenchResult:
    """Run the plan's sections, write the files into `out`, return what was measured.

    `ctx`: the OpenGL context to use (left open); by default one is made and released."""
    log = log or (lambda line: print(line, flush=True))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    own = ctx is None
    ctx = create_context() if own else ctx
    make_current(ctx)
    try:
        bench = Bench(Renderer(ctx, release=plan.release), plan.warmup, plan.frames)
        result = BenchResult(plan, machine_description(ctx))
        log(f"atmos bench ({plan.name}): {result.machine}")
        bar = Progress(sum(_STEPS[s](plan) for s in plan.sections), enabled=progress)
        for section, (attribute, run) in _RUNS.items():
            if section in plan.sections:
                setattr(result, attribute, run(bench, plan, bar))
        bar.close()
        bench.timer.release()
    finally:
        if own:
            ctx.release()
    result.seconds = time.perf_counter() - started
    _write(out, result, log)
    return result


def _markdown_sections(result: BenchResult) -> list[tuple[str, list[str]]]:
    plan = result.plan
    sections = []
    if result.rows:
        summary = SweepSummary(result.rows, plan)
        sections.append(("Equal error: the cheapest configuration reaching "
                         f"{plan.target_error:.0%}", summary.equal_error_markdown()))
        sections.append((f"Equal error, stricter: {plan.strict_error:.1%}",
                         summary.equal_error_markdown(plan.strict_error)))
    if result.headline:
        sections.append(("Must hold: LUT and closed form at least 3x faster at N = M = 16",
                         result.headline.markdown(plan.presets)))
    if result.rows:
        sections.append(("Must hold: the slow integral at N = M = 64 within 0.5%",
                         summary.converged_markdown()))
    if result.scaling:
        sections.append(("Cost growth", scaling_markdown(result.scaling, plan)))
    if result.specialisation:
        sections.append(("Specialisation", result.specialisation.markdown()))
    if result.validity:
        sections.append(("Where the closed forms are valid", result.validity.markdown()))
    if result.scale_fit:
        sections.append(("Fitted scale() against O'Neil's", result.scale_fit.markdown()))
    if result.methods:
        sections.append(("The framework's own methods", result.methods.markdown()))
    if result.rows:
        sections.append(("Pareto fronts", summary.pareto_markdown()))
    return sections


def _write(out: Path, result: BenchResult, log) -> None:
    plan = result.plan
    files = result.files
    if result.rows:
        files.append(report.write_rows(out / "bench.csv", result.rows))
    if result.scaling:
        files.append(report.write_dicts(out / "scaling.csv", report.scaling_dicts(result.scaling)))
    if result.validity:
        files.append(report.write_dicts(out / "validity.csv", result.validity.csv_rows()))
    header = [f"# atmos bench ({plan.name})", "",
              f"- machine: {result.machine}",
              f"- sweep: {len(result.rows)} configurations, {plan.size[0]}x{plan.size[1]}, "
              f"{plan.warmup} warm-up draw(s) + {plan.frames} timed frames each (median [min, max])",
              "- errors against the float64 reference (framework/reference.py): mean and 99th "
              "percentile relative error of the HDR radiance over the pixels the display shows "
              "(framework/metrics.py), the mean over all pixels beside, largest 8-bit display "
              "difference",
              f"- run time {result.seconds:.0f} s"]
    sections = _markdown_sections(result)
    files.append(report.write_markdown(out / "bench.md", sections, header))
    missing = plot.matplotlib_missing()
    if missing:
        log(missing)
    else:
        title = result.machine.split(";")[0]
        if result.rows:
            files.append(plot.pareto_picture(result.rows, plan.presets, plan.target_error,
                                             out / "pareto.png", f"error against frame time, "
                                             f"{plan.size[0]}x{plan.size[1]}: {title}"))
        if result.scaling:
            files.append(plot.scaling_picture(result.scaling, out / "scaling.png", title))
        if result.validity:
            files.append(plot.validity_picture(result.validity, out / "validity.png",
                                               "the closed forms against the float64 reference"))
    for title, body in sections:
        if title != "Pareto fronts":
            log("")
            log(f"## {title}")
            for line in body:
                log(line)
    log("")
    log(f"wrote {', '.join(str(f) for f in files)} in {result.seconds:.0f} s")


__all__ = ["BenchPlan", "BenchResult", "SECTIONS", "run_bench"]
