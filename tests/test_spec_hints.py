"""Every test of every spec says, when it fails, where to look: each hint is shown by a
mistake that makes its test fail (tests/hint_mutants.toml), and a constant factor is told
instead of a hint it explains."""
import tomllib
from pathlib import Path

import pytest

from framework.grading.spec import load_specs
from framework.grading.worker import Status, run_assignment
from framework.layout import SOLUTIONS_DIR

SHORTEST_HINT = 30     # characters: a cause and where it is, not a word
# The assignments whose own file runs the nested sums: only their pictures may be cut short by
# llvmpipe's loop budget (worker.AssignmentGrader.loop_budget_may_be_the_cause).
NESTED_SUMS = {"scattering_slow", "shadow_split"}
LOOP_NOTE = "Note: this grader's renderer (llvmpipe) stops a pixel's loops"
MUTANTS = tomllib.loads((Path(__file__).parent / "hint_mutants.toml").read_text())["mutant"]


def test_every_test_of_every_spec_has_a_hint():
    missing = [f"{assignment}: {test.name}" for assignment, spec in load_specs().items()
               for test in spec.tests if len(test.hint.strip()) < SHORTEST_HINT]
    assert missing == []


def test_every_hint_has_a_mutant_that_shows_it():
    shown = {(m["assignment"], name) for m in MUTANTS for name in m["shows"]}
    named = shown | {(m["assignment"], name) for m in MUTANTS for name in m.get("factor", [])}
    every = {(a, t.name) for a, spec in load_specs().items() for t in spec.tests}
    assert named - every == set()           # no test named that the specs no longer have
    assert every - shown == set()


@pytest.mark.parametrize("mutant", MUTANTS, ids=lambda m: f"{m['assignment']}-{m['name']}")
def test_a_mistake_shows_the_hint_of_each_test_it_fails(tmp_path, mutant):
    spec = load_specs()[mutant["assignment"]]
    text = (SOLUTIONS_DIR / spec.file).read_text()
    for edit in mutant["replace"]:
        assert text.count(edit["old"]) == 1, f"{mutant['name']}: {edit['old']!r} is not once in the solution"
        text = text.replace(edit["old"], edit["new"])
    folder = tmp_path / "assignments"
    folder.mkdir()
    (folder / spec.file).write_text(text)
    # Only the tests the mistake is about are graded (a test's message depends on that test alone).
    tests, _ = run_assignment(spec.assignment, folder,
                              only=frozenset(mutant["shows"]) | frozenset(mutant.get("factor", [])))
    by_name = {t.name: t for t in tests}
    hints = {t.name: t.hint for t in spec.tests}
    if spec.assignment not in NESTED_SUMS:        # the loop budget cannot be the cause here
        assert not any(LOOP_NOTE in t.output for t in tests)
    for name in mutant["shows"]:
        graded = by_name[name]
        assert graded.status == Status.FAILED, f"{name} passed"
        assert "Hint: " + hints[name] in graded.output, f"{name}:\n{graded.output}"
    for name in mutant.get("factor", []):
        graded = by_name[name]
        assert graded.status == Status.FAILED, f"{name} passed"
        assert "A constant factor" in graded.output and f"The factor is {mutant['constant']}:" in graded.output, \
            f"{name}:\n{graded.output}"
        assert "Hint: " not in graded.output
