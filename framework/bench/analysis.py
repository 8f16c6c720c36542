"""Reading the measurements: Pareto fronts, equal-error speed-ups, growth exponents. A row's
error is the mean relative error over the pixels the display shows (framework/metrics.py)."""
from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .measure import Row


def pareto_front(rows: Iterable[Row]) -> list[Row]:
    """The configurations no other beats in both time and mean error, fastest first."""
    front, best_error = [], math.inf
    for row in sorted(rows, key=lambda r: (r.time_ms, r.mean_relative)):
        if row.mean_relative < best_error:
            front.append(row)
            best_error = row.mean_relative
    return front


def cheapest_reaching(rows: Iterable[Row], target: float) -> Row | None:
    """The fastest configuration whose mean relative error over the displayed pixels is at most
    `target`, or None."""
    good = [r for r in rows if r.mean_relative <= target]
    return min(good, key=lambda r: r.time_ms) if good else None


def growth_exponent(work, times) -> float:
    """k in time ~ work^k, by least squares on the logarithms."""
    return float(np.polyfit(np.log(np.asarray(work, float)), np.log(np.asarray(times, float)), 1)[0])


def affine_fit(work, times) -> tuple[float, float]:
    """(a, b) in time = a + b work, by least squares: a is the fixed cost per frame."""
    b, a = np.polyfit(np.asarray(work, float), np.asarray(times, float), 1)
    return float(a), float(b)


def doubling_ratios(times) -> list[float]:
    """t(2 w) / t(w) for consecutive entries of a doubling series."""
    return [b / a for a, b in zip(times, times[1:])]
