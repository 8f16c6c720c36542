"""Convergence ladder tests: a quadrature probe run at each sample count of its ladder, which
must approach the converged float64 integral as a quadrature does."""
from __future__ import annotations

import numpy as np

from ..feedback import convergence_message
from ..probes import ProbeSet
from ..spec import TestSpec
from .context import GradingContext
from .probe import ProbeTest, run_probe
from .result import TestResult, result

# A quadrature of the integral improves by at least this factor (a test's convergence_gain,
# by default) from the first sample count of a probe's ladder to the last (the midpoint rule
# by (8 / 2)^2 = 16 on smooth rays), and
# errs by at least this much at the first: a function whose answer does not depend on the
# sample counts it is given fails both.
CONVERGENCE_GAIN = 2.0
COARSE_ERROR = 1e-3


def judge_convergence(test: TestSpec, probe: ProbeSet, answers: list[np.ndarray]) -> TestResult:
    """Full marks where the mean deviation at the last count is within rtol, at the first at
    least COARSE_ERROR and convergence_gain times the last's; else none."""
    expected = probe.expected
    errors = [float(np.mean(np.abs(a - expected) / (np.abs(expected) + test.atol))) if np.isfinite(a).all()
              else float("inf") for a in answers]
    summary = ", ".join(f"{e:.3%} with {n} samples" for n, e in zip(probe.sample_ladder, errors))
    if errors[-1] <= test.rtol and errors[0] >= COARSE_ERROR and errors[0] >= test.convergence_gain * errors[-1]:
        return result(test, 1.0, f"converges as a quadrature does: mean deviation {summary}")
    return result(test, 0.0, convergence_message(test, probe, answers, errors, COARSE_ERROR, CONVERGENCE_GAIN))


class ConvergenceTest(ProbeTest):
    def run(self, context: GradingContext) -> TestResult:
        probe = context.probe_set(self.test)
        answers = [run_probe(context, probe, probe.body.format(samples=n)) for n in probe.sample_ladder]
        return judge_convergence(self.test, probe, answers)
