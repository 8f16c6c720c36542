"""Assignment specs: which tests an assignment has, their points, tolerances and visibility.

One TOML file per assignment in framework/grading/specs/, for course staff to read and edit
(README, "For course staff").
"""
from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..programs import ASSIGNMENTS
from ..scene import METHODS

SPEC_DIR = Path(__file__).parent / "specs"
VISIBILITIES = ("visible", "hidden", "after_due_date", "after_published")


class SpecError(ValueError):
    """A malformed spec; the message names the spec file and the test."""


@dataclass(frozen=True)
class TestSpec:
    name: str
    kind: str                           # "probe" or "scene"
    points: float
    visibility: str = "visible"
    hint: str = ""                      # where to look, shown when the test fails
    # probe tests: a probe of framework/grading/probes.py, passing where
    # |actual - expected| <= atol + rtol |expected| in every component
    probe: str = ""
    rtol: float = 0.0
    atol: float = 0.0
    # scene tests: a preset rendered with the student's file and with the solution
    scene: str = ""
    method: str = "slow"
    samples: tuple[int, int] = (8, 8)
    size: tuple[int, int] = (64, 48)
    tolerance: float = 0.02             # per pixel, relative (absolute below the radiance floor)
    full_marks_fraction: float = 0.99   # share of informative pixels that earns full marks
    zero_marks_fraction: float = 0.5    # and the share at or below which it earns none


@dataclass(frozen=True)
class AssignmentSpec:
    assignment: str
    title: str
    file: str
    time_limit: float                   # seconds for the whole assignment, in its own process
    tests: tuple[TestSpec, ...]

    @property
    def max_score(self) -> float:
        return sum(t.points for t in self.tests)


def _test(table: dict, where: str) -> TestSpec:
    from .probes import PROBES
    from ..scene import preset_names
    fields = {f.name: f for f in dataclasses.fields(TestSpec)}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise SpecError(f"{where}: unknown key {unknown[0]!r}")
    for required in ("name", "kind", "points"):
        if required not in table:
            raise SpecError(f"{where}: missing {required!r}")
    values = dict(table)
    for key in ("samples", "size"):
        if key in values:
            values[key] = tuple(values[key])
    test = TestSpec(**values)
    where = f"{where} ({test.name})"
    if test.kind not in ("probe", "scene"):
        raise SpecError(f"{where}: kind must be 'probe' or 'scene', got {test.kind!r}")
    if test.visibility not in VISIBILITIES:
        raise SpecError(f"{where}: visibility must be one of {', '.join(VISIBILITIES)}")
    if not (isinstance(test.points, (int, float)) and test.points >= 0):
        raise SpecError(f"{where}: points must be a number >= 0")
    if test.kind == "probe" and test.probe not in PROBES:
        raise SpecError(f"{where}: unknown probe {test.probe!r}")
    if test.kind == "scene":
        if test.scene not in preset_names():
            raise SpecError(f"{where}: unknown scene {test.scene!r}")
        if test.method not in METHODS:
            raise SpecError(f"{where}: unknown method {test.method!r}")
        if not 0 <= test.zero_marks_fraction < test.full_marks_fraction <= 1:
            raise SpecError(f"{where}: need 0 <= zero_marks_fraction < full_marks_fraction <= 1")
    return test


def load_spec(assignment: str, spec_dir: Path = SPEC_DIR) -> AssignmentSpec:
    path = spec_dir / f"{assignment}.toml"
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise SpecError(f"{path}: {exc}") from None
    tests = tuple(_test(t, f"{path.name}: test {i + 1}") for i, t in enumerate(data.get("test", [])))
    names = [t.name for t in tests]
    if len(set(names)) != len(names):
        raise SpecError(f"{path.name}: test names must be unique")
    return AssignmentSpec(assignment, data.get("title", assignment), data.get("file", f"{assignment}.glsl"),
                          float(data.get("time_limit", 30.0)), tests)


def load_specs(spec_dir: Path = SPEC_DIR) -> dict[str, AssignmentSpec]:
    return {name: load_spec(name, spec_dir) for name in ASSIGNMENTS}
