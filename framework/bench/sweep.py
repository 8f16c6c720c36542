"""The sweep (every method and sample count on every preset) and the headline checks."""
from __future__ import annotations

from dataclasses import dataclass

from ..markdown_table import table
from ..scene import Method, preset
from .analysis import cheapest_reaching, pareto_front
from .config import CURVES, BenchPlan
from .measure import Bench, Row
from .progress import Progress

SLOW_CONVERGED = (64, 64)            # "the slow integral at N = M = 64 ..."
SLOW_CONVERGED_BOUND = 0.005         # "... is within 0.5% mean relative error"
HEADLINE_SPEEDUP = 3.0               # closed form and LUT at least 3x faster at N = M = 16


def sweep_steps(plan: BenchPlan) -> int:
    return len(plan.presets) * len(plan.sweep.methods(plan.release)) * (1 + plan.warmup + plan.frames)


def run_sweep(bench: Bench, plan: BenchPlan, progress: Progress) -> list[Row]:
    rows = []
    width, height = plan.size
    for name in plan.presets:
        rows += bench.measure(name, preset(name), plan.sweep.methods(plan.release), width, height, progress)
    return rows


def _fmt_ms(ms: float) -> str:
    return f"{ms:.3g} ms" if ms < 100 else f"{ms:.0f} ms"


def _config(row: Row) -> str:
    return row.label.split(" ", 1)[1].replace(" fit=fitted", "")


@dataclass(frozen=True)
class SweepSummary:
    rows: list[Row]
    plan: BenchPlan

    def of(self, name: str, curve: str) -> list[Row]:
        return [r for r in self.rows if r.preset == name and r.curve == curve]

    def cheapest(self, name: str, curve: str, target: float | None = None) -> Row | None:
        return cheapest_reaching(self.of(name, curve), self.plan.target_error if target is None else target)

    def converged_slow(self, name: str) -> Row | None:
        rows = [r for r in self.of(name, "slow")
                if (r.view_samples, r.light_samples) == SLOW_CONVERGED]
        return rows[0] if rows else None

    def equal_error_markdown(self, target_error: float | None = None) -> list[str]:
        """One line per method (curve), one column per preset: its cheapest configuration
        reaching the target and the slow integral's cheapest time over its time."""
        target_error = self.plan.target_error if target_error is None else target_error
        target = f"{target_error:.1%}".replace(".0%", "%")
        curves = [c for c in CURVES if any(r.curve == c for r in self.rows)]
        presets = self.plan.presets
        lines = [f"Cheapest configuration of each method that reaches {target} mean relative error "
                 f"({self.plan.size[0]}x{self.plan.size[1]}, median frame time, the error in "
                 f"brackets); speed-up = time of the slow integral's cheapest / this method's "
                 f"cheapest.", ""]
        slow = {name: self.cheapest(name, "slow", target_error) for name in presets}
        rows = []
        for c in curves:
            cells = [c]
            for name in presets:
                b = self.cheapest(name, c, target_error)
                if b is None:
                    cells.append("never")
                    continue
                up = f", {slow[name].time_ms / b.time_ms:.1f}x" if slow[name] and c != "slow" else ""
                cells.append(f"{_config(b)}: {_fmt_ms(b.time_ms)} ({b.mean_relative:.2%}){up}")
            rows.append(cells)
        return lines + table(["method", *presets], rows)

    def converged_markdown(self) -> list[str]:
        lines = [f"Slow integral at N = M = {SLOW_CONVERGED[0]} against the float64 reference "
                 f"(must be under {SLOW_CONVERGED_BOUND:.1%} mean relative error):", ""]
        converged = ((name, self.converged_slow(name)) for name in self.plan.presets)
        return lines + table(["preset", "mean (displayed)", "mean (all pixels)", "p99", "max levels", "holds"],
                             [[name, f"{row.mean_relative:.3%}", f"{row.mean_all_pixels:.3%}",
                               f"{row.p99_relative:.2%}", row.max_display_levels,
                               "yes" if row.mean_relative < SLOW_CONVERGED_BOUND else "**no**"]
                              for name, row in converged if row is not None])

    def pareto_markdown(self) -> list[str]:
        lines = ["Pareto fronts (no other configuration of the method is both faster and more "
                 "accurate), fastest first:", ""]
        return lines + table(["preset", "method", "configuration", "time", "mean (displayed)", "mean (all pixels)",
                              "p99", "max levels"],
                             [[name, curve, _config(row), _fmt_ms(row.time_ms), f"{row.mean_relative:.3%}",
                               f"{row.mean_all_pixels:.3%}", f"{row.p99_relative:.2%}", row.max_display_levels]
                              for name in self.plan.presets for curve in CURVES
                              for row in pareto_front(self.of(name, curve))])


@dataclass(frozen=True)
class Headline:
    """Frame times at N = M = 16 at the headline size, and the speed-ups over the slow integral."""
    size: tuple[int, int]
    samples: int
    times: dict[tuple[str, str], float]          # (preset, method) -> median ms
    spreads: dict[tuple[str, str], tuple[float, float]]

    def ratio(self, name: str, method: str) -> float:
        return self.times[(name, "slow")] / self.times[(name, method)]

    def holds(self) -> bool:
        names = {n for n, _ in self.times}
        return all(self.ratio(n, m) >= HEADLINE_SPEEDUP for n in names for m in ("lut", "closed"))

    def markdown(self, presets) -> list[str]:
        w, h = self.size
        n = self.samples
        lines = [f"Frame time at N = M = {n}, {w}x{h} (median, [min, max]); must hold: the LUT "
                 f"and the closed form at least {HEADLINE_SPEEDUP:g}x faster than the slow integral.", ""]
        rows = []
        for name in presets:
            cells = [name]
            for m in ("slow", "lut", "closed"):
                lo, hi = self.spreads[(name, m)]
                cells.append(f"{_fmt_ms(self.times[(name, m)])} [{lo:.3g}, {hi:.3g}]")
            ok = all(self.ratio(name, m) >= HEADLINE_SPEEDUP for m in ("lut", "closed"))
            rows.append(cells + [f"{self.ratio(name, 'lut'):.1f}x", f"{self.ratio(name, 'closed'):.1f}x",
                                 "yes" if ok else "**no**"])
        return lines + table(["preset", "slow", "lut", "closed", "slow / lut", "slow / closed", "holds"], rows)


def headline_steps(plan: BenchPlan) -> int:
    return 3 * len(plan.presets) * (plan.warmup + plan.frames)


def run_headline(bench: Bench, plan: BenchPlan, progress: Progress) -> Headline:
    """All presets and methods timed round robin, so that they meet the same machine load."""
    n = plan.headline_samples
    width, height = plan.headline_size
    keys, jobs = [], []
    for name in plan.presets:
        for method in (Method("slow", n, n), Method("lut", n), Method("closed", n)):
            keys.append((name, method.name))
            jobs.append(bench.job(preset(name), method, width, height))
    measured = bench.time(jobs, progress, f"headline {width}x{height}")
    times = {k: t.median_ms for k, t in zip(keys, measured)}
    spreads = {k: (t.min_ms, t.max_ms) for k, t in zip(keys, measured)}
    return Headline((width, height), n, times, spreads)
