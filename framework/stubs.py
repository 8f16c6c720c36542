"""Student stubs generated from the solutions.

In `solutions/`, each function body a student writes is marked:

    // BEGIN SOLUTION
    // TODO: what to compute (kept in the stub, with its continuation lines)
    // stub: code that replaces the solution in the stub (one line each)
    ...the reference code...
    // END SOLUTION

`atmos stubs` writes `assignments/` from them (a file edited since it was generated is kept
unless --force); `atmos stubs --check` says which files differ. Each stub says below its title
line that a submission holds no preprocessor lines (HEADER_NOTE).
"""
from __future__ import annotations

import hashlib
import json
import re
import shutil
from pathlib import Path

from .glsl.reader import decode, lines
from .layout import ASSIGNMENTS, ASSIGNMENTS_DIR, PACKAGE_DIR, SOLUTIONS_DIR

BEGIN = re.compile(r"^\s*// BEGIN SOLUTION\s*$")
END = re.compile(r"^\s*// END SOLUTION\s*$")
TODO = re.compile(r"^(\s*)// TODO:")
STUB = re.compile(r"^(\s*)// stub: (.*)$")
CONTINUATION = re.compile(r"^\s*//\s{2,}\S")
# The SHA-256 of each stub `atmos stubs` last wrote, so that it can tell a stub that is only out
# of date (replaced) from a file with someone's work in it (kept unless --force).
STUB_RECORD = PACKAGE_DIR / "stubs_generated.json"
HEADER_NOTE = ["// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write",
               "// consts and functions instead (see 'What a submission may contain' in assignments/README.md)."]


class StubError(ValueError):
    """Malformed solution markers; the message names the file and line."""


def make_stub(solution: str, name: str) -> str:
    """The stub text of a solution file (see the module docstring for the markers)."""
    out: list[str] = []
    inside = False
    in_todo = False
    begin_line = 0
    for number, line in enumerate(lines(decode(solution.encode("utf-8"), name).text), start=1):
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
    at = 1 if out and out[0].startswith("//") else 0      # below the title line
    return "\n".join(out[:at] + HEADER_NOTE + out[at:]) + "\n"


def expected_stubs(solutions: Path = SOLUTIONS_DIR) -> dict[str, str]:
    return {f"{name}.glsl": make_stub((solutions / f"{name}.glsl").read_text(), f"{name}.glsl")
            for name in ASSIGNMENTS}


def text_digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def read_record(record: Path) -> dict[str, str]:
    """file name -> SHA-256 of the stub last written for it."""
    try:
        data = json.loads(record.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def write_stubs(assignments: Path = ASSIGNMENTS_DIR, solutions: Path = SOLUTIONS_DIR, force: bool = False,
                record: Path = STUB_RECORD) -> list[str]:
    """Write every stub; return the names of the files that changed. A file that is neither
    the stub last written for it nor the current stub has someone's work in it: StubError,
    unless `force`, which keeps that file as NAME.bak before replacing it."""
    assignments.mkdir(parents=True, exist_ok=True)
    written = read_record(record)
    stubs = expected_stubs(solutions)
    edited = []
    for name, text in stubs.items():
        path = assignments / name
        if path.exists():
            current = path.read_text(encoding="utf-8")
            if current != text and text_digest(current) != written.get(name):
                edited.append(name)
    if edited and not force:
        raise StubError(f"{', '.join(edited)} in {assignments} {'differs' if len(edited) == 1 else 'differ'} "
                        f"from the stub last generated; give --force to replace "
                        f"{'it' if len(edited) == 1 else 'them'} (the old text is kept as .bak)")
    changed = []
    for name, text in stubs.items():
        path = assignments / name
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            if name in edited:
                shutil.copyfile(path, path.with_name(name + ".bak"))
            path.write_text(text, encoding="utf-8")
            changed.append(name)
    record.write_text(json.dumps({name: text_digest(text) for name, text in stubs.items()}, indent=1) + "\n")
    return changed


def drifted(assignments: Path = ASSIGNMENTS_DIR, solutions: Path = SOLUTIONS_DIR) -> list[str]:
    """The stubs in `assignments` that differ from what the solutions generate."""
    return [name for name, text in expected_stubs(solutions).items()
            if not (assignments / name).exists() or (assignments / name).read_text() != text]
