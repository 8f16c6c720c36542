"""Assignment specs: which tests an assignment has, their points, tolerances and visibility.

One TOML file per assignment in framework/grading/specs/, for course staff to read and edit
(framework/course/STAFF.md).
"""
from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

from ..glsl.reader import decode
from ..glsl_interface import defined_functions
from ..layout import ASSIGNMENTS, SHADER_DIR
from ..methods import GRADED_METHODS, method_info
from ..scene import METHODS, Method, Scene, preset

SPEC_DIR = Path(__file__).parent / "specs"
ASSIGNMENT_FILES = tuple(f"{name}.glsl" for name in ASSIGNMENTS)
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
    # what a failure must show for the hint to be shown: names of diagnosis.PROBE_EVIDENCE or
    # SCENE_EVIDENCE, all required; an item "a|b" is shown by either (feedback.py)
    hint_evidence: tuple[str, ...] = ()
    # probe tests: a probe of framework/grading/probes/, passing where
    # |actual - expected| <= atol + rtol |expected| in every component
    probe: str = ""
    rtol: float = 0.0
    atol: float = 0.0
    # probes with a sample ladder: how much the mean error must fall from its first count to
    # its last (worker.judge_convergence; 2 is "it converges", 16 from N = 2 to 8 is second order)
    convergence_gain: float = 2.0
    # scene tests: a preset rendered with the student's file and with the solution
    scene: str = ""
    method: str = "slow"
    samples: tuple[int, int] = (8, 8)
    size: tuple[int, int] = (64, 48)
    tolerance: float = 0.02             # per pixel, relative (absolute below the radiance floor)
    full_marks_fraction: float = 0.99   # share of informative pixels that earns full marks
    zero_marks_fraction: float = 0.5    # and the share at or below which it earns none

    # A scene test's scene and method, resolved once from the names above.
    @cached_property
    def preset_scene(self) -> Scene:
        return preset(self.scene)

    @cached_property
    def render_method(self) -> Method:
        """The method drawn in its bonus form where it is a bonus assignment's (Method.bonus_form):
        a scene test grades the handout's functions, not the framework's own."""
        return Method(self.method, self.samples[0], self.samples[1],
                      bonus_form=self.method in GRADED_METHODS and bool(method_info(self.method).bonus))


# Tests a student release ships (framework/course/release.py): the others are graded on
# Gradescope only, and neither they nor their expected data leave the staff's repository.
PUBLIC_VISIBILITIES = ("visible",)


@dataclass(frozen=True)
class LeaderboardSpec:
    """How a scattering assignment's shader is measured for Gradescope's leaderboard
    (leaderboard.py): views drawn afresh every run from the presets `scene` and `scenes` as the
    scene tests are under a course seed, the image size near `size`; the median time of `frames` draws of each
    (after `warmup` draws), and the mean relative error of those very frames against the float64
    reference. The frame time is posted only for a shader whose worst frame's error is at most
    `max_error`, so that speed never pays for a wrong answer."""
    scene: str
    method: str
    scenes: tuple[str, ...] = ()        # presets the views are drawn from besides `scene`
    samples: tuple[int, int] = (16, 16)
    size: tuple[int, int] = (128, 96)
    warmup: int = 3
    frames: int = 15
    max_error: float = 0.02


@dataclass(frozen=True)
class Standin:
    """How an assignment's scene tests draw on a record of the reference in place of the
    later assignments (grading/standins.py): `define` says what framework/shaders/standin.frag
    takes from the graded code, `files` which files it includes as GEOMETRY and SURFACE, and
    `marks_wrong_segments` whether its picture shows -1 where the graded code finds another
    view segment than the record's (a failing scene test's message counts those pixels)."""
    define: str
    files: tuple[tuple[str, str], ...]
    marks_wrong_segments: bool = False


# The includes of standin.frag a spec's [standin] names, and the defines it reads.
STANDIN_INCLUDES = ("GEOMETRY", "SURFACE")
STANDIN_DEFINES = ("STANDIN_CAMERA", "STANDIN_RAY_SPHERE", "STANDIN_TERRAIN")


@dataclass(frozen=True)
class AssignmentSpec:
    assignment: str
    title: str
    file: str
    time_limit: float                   # CPU seconds for the whole assignment, in its own process
    tests: tuple[TestSpec, ...]
    leaderboard: LeaderboardSpec | None = None
    # The functions of this file that other assignments' programs may see (None: all). The
    # slow integral's file exports phase() and density() but not its integrators, so the LUT
    # and the closed form, which include it, cannot call them (glsl_interface.py).
    exports: tuple[str, ...] | None = None
    # Framework functions this assignment's programs do not have, by file: bonus A's programs
    # have no sun_blocked(), so that a per-sample shadow test cannot stand in for the split.
    hides: tuple[tuple[str, tuple[str, ...]], ...] = ()      # (file, (function, ...)), ...
    # The method whose defines the probes' programs get (a name of framework/methods.py), so
    # that a probe's program says nothing about the method a scene test's would not.
    probe_method: str = "slow"
    standin: Standin | None = None      # its scene tests draw on a record (None: rendered whole)

    @property
    def max_score(self) -> float:
        return sum(t.points for t in self.tests)

    def public(self) -> "AssignmentSpec":
        """The same assignment with only the tests a student release ships."""
        return dataclasses.replace(self, tests=tuple(t for t in self.tests
                                                     if t.visibility in PUBLIC_VISIBILITIES))


def _from_table(cls, table: dict, where: str, required: tuple[str, ...]):
    """A spec dataclass from its TOML table: unknown or missing keys named, lists as tuples."""
    unknown = sorted(set(table) - {f.name for f in dataclasses.fields(cls)})
    if unknown:
        raise SpecError(f"{where}: unknown key {unknown[0]!r}")
    for key in required:
        if key not in table:
            raise SpecError(f"{where}: missing {key!r}")
    values = dict(table)
    for key in ("samples", "size", "hint_evidence"):
        if key in values:
            values[key] = tuple(values[key])
    return cls(**values)


def _test(table: dict, where: str) -> TestSpec:
    from .probes import PROBES
    from ..scene import preset_names
    evidence = table.get("hint_evidence", [])
    if not (isinstance(evidence, list) and all(isinstance(item, str) for item in evidence)):
        raise SpecError(f"{where} ({table.get('name', '?')}): hint_evidence must be a list of names")
    test = _from_table(TestSpec, table, where, ("name", "kind", "points"))
    where = f"{where} ({test.name})"
    if test.kind not in ("probe", "scene"):
        raise SpecError(f"{where}: kind must be 'probe' or 'scene', got {test.kind!r}")
    if test.visibility not in VISIBILITIES:
        raise SpecError(f"{where}: visibility must be one of {', '.join(VISIBILITIES)}")
    if not (isinstance(test.points, (int, float)) and test.points >= 0):
        raise SpecError(f"{where}: points must be a number >= 0")
    if not (isinstance(test.convergence_gain, (int, float)) and not isinstance(test.convergence_gain, bool)
            and test.convergence_gain >= 1):
        raise SpecError(f"{where}: convergence_gain must be a number >= 1")
    _check_hint_evidence(test, where)
    if test.kind == "probe" and test.probe not in PROBES:
        raise SpecError(f"{where}: unknown probe {test.probe!r}")
    if test.kind == "scene":
        if test.scene not in preset_names():
            raise SpecError(f"{where}: unknown scene {test.scene!r}")
        if test.method not in GRADED_METHODS:
            raise SpecError(f"{where}: unknown method {test.method!r} (a scene test renders one of "
                            f"{', '.join(GRADED_METHODS)})")
        if not 0 <= test.zero_marks_fraction < test.full_marks_fraction <= 1:
            raise SpecError(f"{where}: need 0 <= zero_marks_fraction < full_marks_fraction <= 1")
    return test


def _check_hint_evidence(test: TestSpec, where: str) -> None:
    """A hint names its evidence, each item a name the test's kind can show."""
    from .diagnosis import evidence_names
    if test.hint and not test.hint_evidence:
        raise SpecError(f"{where}: a hint needs hint_evidence, what a failure must show for it to be told")
    known = evidence_names(test.kind)
    for item in test.hint_evidence:
        unknown = [name for name in str(item).split("|") if name not in known]
        if unknown:
            raise SpecError(f"{where}: hint_evidence {unknown[0]!r} is not one of {', '.join(known)}")


def _leaderboard(table: dict, where: str) -> LeaderboardSpec:
    from ..scene import preset_names
    board = _from_table(LeaderboardSpec, table, where, ("scene", "method"))
    board = dataclasses.replace(board, scenes=tuple(board.scenes))
    for scene in (board.scene, *board.scenes):
        if scene not in preset_names():
            raise SpecError(f"{where}: unknown scene {scene!r}")
    if board.method not in METHODS:
        raise SpecError(f"{where}: unknown method {board.method!r}")
    if not (isinstance(board.frames, int) and board.frames >= 1 and isinstance(board.warmup, int)
            and board.warmup >= 1):
        raise SpecError(f"{where}: frames and warmup must be integers >= 1 (the first draw of a "
                        f"program has no time)")
    if not board.max_error > 0:
        raise SpecError(f"{where}: max_error must be > 0")
    return board


def _standin(table: dict, where: str) -> Standin:
    if not isinstance(table, dict):
        raise SpecError(f"{where} must be a table (define, files)")
    standin = _from_table(Standin, table, where, ("define", "files"))
    if standin.define not in STANDIN_DEFINES:
        raise SpecError(f"{where}: define must be one of {', '.join(STANDIN_DEFINES)}, got {standin.define!r}")
    files = standin.files
    if not (isinstance(files, dict) and set(files) == set(STANDIN_INCLUDES)
            and all(isinstance(f, str) and ((SHADER_DIR / f).is_file() or f in ASSIGNMENT_FILES)
                    for f in files.values())):
        raise SpecError(f"{where}: files must name a framework shader or an assignment's file for each of "
                        f"{', '.join(STANDIN_INCLUDES)}")
    if not isinstance(standin.marks_wrong_segments, bool):
        raise SpecError(f"{where}: marks_wrong_segments must be true or false")
    return dataclasses.replace(standin, files=tuple(sorted(files.items())))


def load_spec(assignment: str, spec_dir: Path = SPEC_DIR) -> AssignmentSpec:
    """The spec of `assignment` as its file in `spec_dir` says now; a file read before with the
    same text gives the same (frozen) spec without parsing it again."""
    path = spec_dir / f"{assignment}.toml"
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError(f"{path}: {exc}") from None
    return _spec_of_text(assignment, path, text)


@lru_cache(maxsize=256)
def _spec_of_text(assignment: str, path: Path, text: str) -> AssignmentSpec:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: {exc}") from None
    tests = tuple(_test(t, f"{path.name}: test {i + 1}") for i, t in enumerate(data.get("test", [])))
    names = [t.name for t in tests]
    if len(set(names)) != len(names):
        raise SpecError(f"{path.name}: test names must be unique")
    board = data.get("leaderboard")
    board = _leaderboard(board, f"{path.name}: [leaderboard]") if board is not None else None
    exports = data.get("exports")
    if exports is not None and not (isinstance(exports, list) and all(isinstance(e, str) for e in exports)):
        raise SpecError(f"{path.name}: exports must be a list of function names")
    hides = data.get("hides", {})
    if not (isinstance(hides, dict) and all(isinstance(names, list) and all(isinstance(n, str) for n in names)
                                            and (SHADER_DIR / name).is_file() for name, names in hides.items())):
        raise SpecError(f"{path.name}: hides must map framework shader files to lists of function names")
    probe_method = data.get("probe_method", "slow")
    if probe_method not in METHODS:
        raise SpecError(f"{path.name}: probe_method must be one of {', '.join(METHODS)}, got {probe_method!r}")
    standin = data.get("standin")
    return AssignmentSpec(assignment, data.get("title", assignment), data.get("file", f"{assignment}.glsl"),
                          float(data.get("time_limit", 30.0)), tests, board,
                          None if exports is None else tuple(exports),
                          tuple((name, tuple(names)) for name, names in hides.items()), probe_method,
                          None if standin is None else _standin(standin, f"{path.name}: standin"))


def load_specs(spec_dir: Path = SPEC_DIR) -> dict[str, AssignmentSpec]:
    return {name: load_spec(name, spec_dir) for name in ASSIGNMENTS}


def interface_views(assignment: str, specs: dict[str, AssignmentSpec]) -> dict[str, frozenset[str]]:
    """What a program graded for `assignment` sees of the other assignments' files (the
    exported functions of those that declare exports) and of the framework shaders its spec
    hides functions of (the others): shader_source.ShaderLoader's views, which belong to the
    file each name resolves to, however an include spells it."""
    views = {spec.file: frozenset(spec.exports) for name, spec in specs.items()
             if name != assignment and spec.exports is not None}
    for file, hidden in specs[assignment].hides:
        text = decode((SHADER_DIR / file).read_bytes(), f"framework/shaders/{file}").text
        views[file] = frozenset(defined_functions(text) - set(hidden))
    return views
