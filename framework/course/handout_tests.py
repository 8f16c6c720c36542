"""The handout's list of each assignment's tests, written from the specs so that its points,
tolerances and numbers are the grader's (framework/grading/specs/*.toml).

assignments/README.md holds one block per assignment between

    <!-- tests: ASSIGNMENT -->
    <!-- end of tests -->

`atmos stubs` writes the blocks, `atmos stubs --check` says whether they are current.
"""
from __future__ import annotations

import re
from pathlib import Path

from .. import markdown_table
from ..grading.kinds.convergence import COARSE_ERROR
from ..grading.probes import LADDERS, UNITS
from ..grading.runner import handout_order
from ..grading.spec import PUBLIC_VISIBILITIES, AssignmentSpec, TestSpec, load_specs
from ..layout import ASSIGNMENTS, ASSIGNMENTS_DIR

BLOCK = re.compile(r"(<!-- tests: (\w+) -->\n)(.*?)(<!-- end of tests -->)", re.S)


def number_format(value: float) -> str:
    """A number as a reader writes it: 0.001 -> 0.001, 1e-05 -> 1e-5."""
    mantissa, _, exponent = f"{value:g}".partition("e")
    return f"{mantissa}e{int(exponent)}" if exponent else mantissa


def percent(share: float) -> str:
    """A relative tolerance or a share: 0.01 -> 1%, 1e-05 -> 0.001%."""
    return f"{share * 100:g}%"


def ladder_allows(test: TestSpec, ladder: tuple[int, ...]) -> str:
    """What a convergence test allows (kinds/convergence.judge_convergence): the mean deviation
    at the ladder's last count within rtol, at its first at least convergence_gain times that
    and at least COARSE_ERROR; full marks or none."""
    offset = f" + {number_format(test.atol)}" if test.atol else ""
    return (f"mean deviation (error over expected{offset}) at most {percent(test.rtol)} with {ladder[-1]} "
            f"samples; with {ladder[0]} at least {test.convergence_gain:g}x that and at least "
            f"{percent(COARSE_ERROR)} (all or nothing)")


def passes_within(test: TestSpec) -> str:
    """What a test's comparison allows, in the words of the handout's "Scores"."""
    if test.kind == "scene":
        return (f"{percent(test.tolerance)} a pixel on {percent(test.full_marks_fraction)} "
                f"of the pixels ({test.scene}, {test.size[0]}x{test.size[1]})")
    if test.probe in LADDERS:
        return ladder_allows(test, LADDERS[test.probe])
    parts = [f"{percent(test.rtol)} relative"] if test.rtol else []
    if test.atol:       # in the unit its probe declares (probes.UNITS)
        parts.append(f"{number_format(test.atol)} {UNITS.get(test.probe, 'absolute')}")
    return " + ".join(parts) or "exact"


def table_of_tests(spec: AssignmentSpec) -> str:
    """The assignment's tests in the order and with the numbers its grade shows them."""
    prefix = f"{ASSIGNMENTS.index(spec.assignment) + 1}."
    order = handout_order([t.visibility for t in spec.tests])
    rows = []
    for rank, index in enumerate(order, start=1):
        test = spec.tests[index]
        when = "now" if test.visibility in PUBLIC_VISIBILITIES else "on Gradescope, after the due date"
        rows.append([f"{prefix}{rank} {test.name}", f"{test.points:g}", passes_within(test), when])
    rows.append(["**total**", f"**{spec.max_score:g}**", "", ""])
    return "\n".join(markdown_table.table(["test", "points", "passes within", "graded"], rows)) + "\n"


def with_current_tables(handout: str, specs: dict[str, AssignmentSpec]) -> str:
    """`handout` with every tests block written from `specs`; an unknown name is left alone
    (the test of the handout names it)."""
    def block(match: re.Match) -> str:
        name = match.group(2)
        table = table_of_tests(specs[name]) if name in specs else match.group(3)
        return match.group(1) + table + match.group(4)
    return BLOCK.sub(block, handout)


def listed_assignments(handout: str) -> list[str]:
    """The assignments whose tests blocks `handout` holds, in its order."""
    return [match.group(2) for match in BLOCK.finditer(handout)]


def handout_with_current_tables(handout: Path = ASSIGNMENTS_DIR / "README.md") -> str:
    return with_current_tables(handout.read_text(encoding="utf-8"), load_specs())


def write_tables(handout: Path = ASSIGNMENTS_DIR / "README.md") -> bool:
    """Write the handout's test tables from the specs; whether it changed."""
    text = handout_with_current_tables(handout)
    if text == handout.read_text(encoding="utf-8"):
        return False
    handout.write_text(text, encoding="utf-8")
    return True
