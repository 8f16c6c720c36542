"""The kinds of test a spec can hold, one class each with run(context) -> TestResult and
program_files(context) (the files its program is assembled from):

    ProbeTest          a function on hand-picked and drawn cases   (probe.py)
    ConvergenceTest    a quadrature at each count of a ladder       (convergence.py)
    SceneTest          a rendered preset against the solution's     (scene.py)
    StandinSceneTest   the same on a record of the reference        (standin.py)
"""
from __future__ import annotations

from ..spec import TestSpec
from .context import GradingContext
from .convergence import ConvergenceTest
from .probe import ProbeTest
from .result import Status, TestResult, failed_all, result
from .scene import SceneTest
from .standin import StandinSceneTest

__all__ = ["ConvergenceTest", "GradingContext", "ProbeTest", "SceneTest", "StandinSceneTest", "Status",
           "TestResult", "failed_all", "kind_of", "result"]


def kind_of(test: TestSpec, context: GradingContext):
    """The kind that runs `test`: a probe whose cases come with a sample ladder is a
    convergence test; a scene test of an assignment whose spec has a [standin], a stand-in one."""
    if test.kind == "probe":
        return ConvergenceTest(test) if context.probe_set(test).sample_ladder else ProbeTest(test)
    return StandinSceneTest(test) if context.spec.standin is not None else SceneTest(test)
