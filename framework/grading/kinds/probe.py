"""Probe tests: the student's function evaluated on the probe's cases, compared case by case
with the float64 reference's values (partial credit past half of them right)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ...probe import probe_source
from ...programs import scene_defines
from ...scene import Method
from ...uniforms import scene_uniforms
from ..diagnosis import MOST
from ..feedback import probe_message
from ..probes import ProbeSet
from ..spec import TestSpec
from .context import GradingContext
from .result import TestResult, result

def run_probe(context: GradingContext, probe: ProbeSet, body: str) -> np.ndarray:
    """The answers of the student's program to the probe's cases (`body`: the probe's code,
    with its sample counts filled in), float64, one row per case."""
    return probe_results(context, probe, body)[:, :probe.expected.shape[1]].astype(np.float64)


def probe_results(context: GradingContext, probe: ProbeSet, body: str) -> np.ndarray:
    """The (n, 4) results a probe's program writes, float32."""
    # The assignment's own method (its spec's probe_method), so that its defines say nothing
    # a scene test would not.
    method = Method(context.spec.probe_method, light_samples=max(probe.light_samples, 1))
    textures = None
    if probe.needs_table:
        table = context.expected.table(probe.table_scene or probe.scene, Method.table_size)
        textures = {"u_optical_depth_table": context.grown_table(table, probe.table_field)}
    uniforms = scene_uniforms(probe.scene, method, 1, 1)
    if probe.scale_fit is not None:
        uniforms["u_scale_fit"] = probe.scale_fit
    defines = scene_defines(probe.scene, method)
    return context.prober.run(probe.includes, body, probe.inputs, uniforms, textures, defines)


def wrong_cases(test: TestSpec, probe: ProbeSet, got: np.ndarray) -> np.ndarray:
    """The indices of the cases not within atol + rtol |expected| (in the probe's unit)."""
    expected = probe.expected
    unit = 1.0 if probe.scale is None else probe.scale[:, None]
    finite = np.isfinite(got).all(axis=1)
    error = np.abs(got - expected) / unit
    close = (error <= test.atol + test.rtol * np.abs(expected) / unit).all(axis=1) & finite
    return np.flatnonzero(~close)


def judge_probe(test: TestSpec, probe: ProbeSet, got: np.ndarray, rechecked=frozenset(),
                loops_cut: int = 0) -> TestResult:
    """Every case right for full marks; none until half the cases are right, then in
    proportion. `rechecked`: the evidence the probe's rechecks showed; `loops_cut`: how many
    wrong cases ran out of llvmpipe's loop budget (COUNT_SPARE_PASSES)."""
    wrong = wrong_cases(test, probe, got)
    count = len(probe.expected)
    if len(wrong) == 0:
        return result(test, 1.0, f"all {count} cases correct")
    return result(test, 2.0 * (1.0 - len(wrong) / count) - 1.0,
                  probe_message(test, probe, got, wrong, rechecked, loops_cut))


def rechecked_evidence(context: GradingContext, test: TestSpec, probe: ProbeSet, wrong: np.ndarray) -> set[str]:
    """The names of the probe's rechecks under which most of its wrong cases come out right."""
    shown = set()
    for name, (body, inputs) in probe.rechecks.items():
        asked = dataclasses.replace(probe, inputs=inputs)
        still_wrong = np.intersect1d(wrong_cases(test, asked, run_probe(context, asked, body)), wrong)
        if len(wrong) - len(still_wrong) >= MOST * len(wrong):
            shown.add(name)
    return shown


# A loop after the probe's call, its count in result.w (no probe compares a fourth component):
# llvmpipe keeps one count of loop passes for all the loops of an invocation and stops them all
# at LLVMPIPE_LOOP_LIMIT (tests/test_loop_limit.py), so this loop runs its SPARE_PASSES
# iterations where the function's loops left that many passes, and at most one where they used
# them all and were cut short. The pixels shaded together (a block of up to 4 x 2 cases) share
# the count: a case whose block ran out was cut short where its own loops were still running.
SPARE_PASSES = 1024
COUNT_SPARE_PASSES = f"""
int probe_spare_passes = 0;
for (int probe_pass = 0; probe_pass < {SPARE_PASSES}; ++probe_pass) {{
    probe_spare_passes += 1;
}}
result.w = float(probe_spare_passes);
"""


def counts_spare_passes(context: GradingContext, probe: ProbeSet) -> bool:
    """Whether a probe's run counts the loop passes its function left (COUNT_SPARE_PASSES): on
    llvmpipe, where the probe compares at most 3 components."""
    return probe.expected.shape[1] < 4 and "llvmpipe" in context.ctx.info["GL_RENDERER"]


class ProbeTest:
    def __init__(self, test: TestSpec):
        self.test = test

    def run(self, context: GradingContext) -> TestResult:
        probe = context.probe_set(self.test)
        counted = counts_spare_passes(context, probe)
        results = probe_results(context, probe, probe.body + COUNT_SPARE_PASSES if counted else probe.body)
        got = results[:, :probe.expected.shape[1]].astype(np.float64)
        wrong = wrong_cases(self.test, probe, got)
        rechecked = rechecked_evidence(context, self.test, probe, wrong) if len(wrong) else set()
        # the wrong cases whose loops were cut short
        cut = int((results[wrong, 3] <= 1.0).sum()) if counted else 0
        context.loops_cut = context.loops_cut or cut > 0
        return judge_probe(self.test, probe, got, rechecked, cut)

    def program_files(self, context: GradingContext) -> list[Path]:
        """The files the probe's program is assembled from."""
        probe = context.probe_set(self.test)
        source = probe_source(probe.includes, probe.body, len(probe.inputs))
        return list(context.student.programs.loader.load_text(source, "probe").files)
