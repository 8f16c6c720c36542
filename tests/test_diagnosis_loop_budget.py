"""A probe whose function runs out of llvmpipe's loop budget is told so: its run counts, with a
loop after the call (kinds/probe.COUNT_SPARE_PASSES), the passes the function's loops left, and
a wrong case with none left was cut short. The count is pinned here on loops of known length;
the message names the budget in place of a hint or a constant factor it explains, and keeps a
hint whose own evidence is the budget."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from framework.grading.feedback import probe_message
from framework.grading.kinds import GradingContext, ProbeTest
from framework.grading.kinds.probe import COUNT_SPARE_PASSES, SPARE_PASSES
from framework.grading.probes import ProbeSet
from framework.grading.spec import AssignmentSpec, TestSpec as Spec
from framework.probe import Prober
from framework.programs import ProgramCache, source_roots
from framework.renderer import LLVMPIPE_LOOP_LIMIT
from framework.scene import preset
from framework.shader_source import ShaderLoader

NOON = preset("noon_horizon")
HINT = "a hint about something else than the loop budget, long enough to be one"
NOTE = "and your loops used all of them in"
# A function's loop of in0.x iterations (in0.x + 1 passes as llvmpipe counts them).
COUNTING_LOOP = """
int n = int(in0.x);
float iterations = 0.0;
for (int i = 0; i < n; ++i) {
    iterations += 1.0;
}
result.x = iterations;
"""


@pytest.fixture
def spare_passes(ctx):
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip("the budget is llvmpipe's")
    prober = Prober(ctx, ProgramCache(ctx, ShaderLoader(source_roots())))

    def run(iterations):
        """Each case alone (the cases that llvmpipe shades together share one count)."""
        results = [prober.run([], COUNTING_LOOP + COUNT_SPARE_PASSES, [np.array([[n, 0.0, 0.0, 0.0]])])[0]
                   for n in iterations]
        return [int(r[0]) for r in results], [int(r[3]) for r in results]
    return run


def test_the_count_after_the_call_is_what_the_functions_loops_left(spare_passes):
    # n iterations take n + 1 passes: the rest of the budget, at most SPARE_PASSES, is left
    near = LLVMPIPE_LOOP_LIMIT - 1 - 500
    iterations, spare = spare_passes([0, 100, near])
    assert iterations == [0, 100, near]
    assert spare == [SPARE_PASSES, SPARE_PASSES, 500]


def test_a_function_whose_loops_were_cut_short_leaves_at_most_one_pass(spare_passes):
    iterations, spare = spare_passes([LLVMPIPE_LOOP_LIMIT + 10, 2 * LLVMPIPE_LOOP_LIMIT])
    assert iterations == [LLVMPIPE_LOOP_LIMIT, LLVMPIPE_LOOP_LIMIT]
    assert all(s <= 1 for s in spare)


def scaled_probe(factor):
    """Cases whose answers are `factor` times the expected ones: a constant factor where no
    loop was cut."""
    expected = np.random.default_rng(3).uniform(0.1, 1.0, size=(40, 3))
    return ProbeSet([], "", [], expected, [f"f({i})" for i in range(40)], NOON), expected * factor


def probe_test(evidence):
    return Spec("in_scattering_slow: rays", "probe", 5.0, hint=HINT, hint_evidence=evidence, rtol=1e-2, atol=1e-4)


def test_cases_cut_short_are_told_so_in_place_of_the_hint_and_the_factor():
    probe, got = scaled_probe(1.0 / np.pi)
    wrong = np.arange(40)
    told = probe_message(probe_test(("far_off",)), probe, got, wrong, loops_cut=40)
    assert f"stops a pixel's loops after {LLVMPIPE_LOOP_LIMIT} loop passes" in told
    assert f"{NOTE} 40 of the 40 wrong cases" in told
    assert "Hint: " not in told and "A constant factor" not in told
    # The same answers with their loops finished: the factor and no note.
    finished = probe_message(probe_test(("far_off",)), probe, got, wrong)
    assert "A constant factor" in finished and NOTE not in finished


def test_a_hint_whose_evidence_is_the_budget_is_told_only_with_it():
    probe, got = scaled_probe(0.5)
    wrong = np.arange(40)
    assert "Hint: " + HINT in probe_message(probe_test(("loops_cut",)), probe, got, wrong, loops_cut=30)
    assert "Hint: " not in probe_message(probe_test(("loops_cut",)), probe, got, wrong)


def test_a_few_cases_cut_short_are_named_but_explain_nothing():
    probe, got = scaled_probe(0.5)
    wrong = np.arange(40)
    told = probe_message(probe_test(("far_off",)), probe, got, wrong, loops_cut=3)
    assert f"{NOTE} 3 of the 40 wrong cases" in told and "Hint: " + HINT in told


class CutProber:
    """A prober whose answers are half the expected ones, each case's loops cut short where
    `cut` says (a count of 1 left) and finished elsewhere."""

    def __init__(self, expected, cut):
        self.expected, self.cut = expected, cut

    def run(self, includes, body, inputs, uniforms, textures, defines):
        assert body.endswith(COUNT_SPARE_PASSES)
        answers = np.zeros((len(self.expected), 4))
        answers[:, :3] = 0.5 * self.expected
        answers[:, 3] = np.where(self.cut, 1.0, SPARE_PASSES)
        return answers


@pytest.mark.parametrize("cut, told", [(np.ones(40, bool), True), (np.zeros(40, bool), False)])
def test_a_probe_run_on_llvmpipe_counts_its_cut_cases_and_the_context_keeps_it(cut, told):
    probe, _ = scaled_probe(1.0)
    test = probe_test(("far_off",))
    spec = AssignmentSpec("scattering_slow", "Slow", "scattering_slow.glsl", 5.0, (test,))
    source = SimpleNamespace(probe=lambda name, seed: probe)
    context = GradingContext(spec, 0, 0, SimpleNamespace(info={"GL_RENDERER": "llvmpipe"}), None, None, source,
                             CutProber(probe.expected, cut), None)
    graded = ProbeTest(dataclasses.replace(test, probe="rays")).run(context)
    assert (f"{NOTE} 40 of the 40 wrong cases" in graded.output) == told
    assert ("Hint: " + HINT in graded.output) != told
    assert context.loops_cut == told
