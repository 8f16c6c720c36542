"""Student stubs generated from the solutions.

In `solutions/`, each function body a student writes is marked:

    // BEGIN SOLUTION
    // TODO: what to compute (kept in the stub, with its continuation lines)
    // stub: code that replaces the solution in the stub (one line each)
    ...the reference code...
    // END SOLUTION

`atmos stubs` writes `assignments/` from them; `atmos stubs --check` says which files differ.
"""
from __future__ import annotations

import re
from pathlib import Path

from .programs import ASSIGNMENTS, ASSIGNMENTS_DIR, SOLUTIONS_DIR

BEGIN = re.compile(r"^\s*// BEGIN SOLUTION\s*$")
END = re.compile(r"^\s*// END SOLUTION\s*$")
TODO = re.compile(r"^(\s*)// TODO:")
STUB = re.compile(r"^(\s*)// stub: (.*)$")
CONTINUATION = re.compile(r"^\s*//\s{2,}\S")


class StubError(ValueError):
    """Malformed solution markers; the message names the file and line."""


def make_stub(solution: str, name: str) -> str:
    """The stub text of a solution file (see the module docstring for the markers)."""
    out: list[str] = []
    inside = False
    in_todo = False
    begin_line = 0
    for number, line in enumerate(solution.splitlines(), start=1):
        if BEGIN.match(line):
            if inside:
                raise StubError(f"{name}:{number}: BEGIN SOLUTION inside another solution block")
            inside, in_todo, begin_line = True, False, number
            continue
        if END.match(line):
            if not inside:
                raise StubError(f"{name}:{number}: END SOLUTION without BEGIN SOLUTION")
            inside = False
            continue
        if not inside:
            out.append(line)
            continue
        if TODO.match(line) or (in_todo and CONTINUATION.match(line)):
            out.append(line)
            in_todo = True
            continue
        in_todo = False
        stub = STUB.match(line)
        if stub:
            out.append(stub.group(1) + stub.group(2))
    if inside:
        raise StubError(f"{name}:{begin_line}: BEGIN SOLUTION is never closed")
    return "\n".join(out) + "\n"


def expected_stubs(solutions: Path = SOLUTIONS_DIR) -> dict[str, str]:
    return {f"{name}.glsl": make_stub((solutions / f"{name}.glsl").read_text(), f"{name}.glsl")
            for name in ASSIGNMENTS}


def write_stubs(assignments: Path = ASSIGNMENTS_DIR, solutions: Path = SOLUTIONS_DIR) -> list[str]:
    """Write every stub; return the names of the files that changed."""
    assignments.mkdir(parents=True, exist_ok=True)
    changed = []
    for name, text in expected_stubs(solutions).items():
        path = assignments / name
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
            changed.append(name)
    return changed


def drifted(assignments: Path = ASSIGNMENTS_DIR, solutions: Path = SOLUTIONS_DIR) -> list[str]:
    """The stubs in `assignments` that differ from what the solutions generate."""
    return [name for name, text in expected_stubs(solutions).items()
            if not (assignments / name).exists() or (assignments / name).read_text() != text]
