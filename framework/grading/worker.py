"""Grades one assignment of one submission, in a process of its own (see runner.py).

The student's file for the assignment is copied alone into a private folder that shadows
`solutions/`, so every other assignment uses the reference solution. In a student release,
which has no solutions/, the folder gets the student's own files for the other assignments
(the stub where one is missing) and the tests compare with the release's stored expected data
(expected.py); a test that fails then says which of those other files it ran. Results are
written as JSON ({"tests": [...], "measurement": ...}); nothing a student sees is a traceback.

    python -m framework.grading.worker ASSIGNMENT SUBMISSION_DIR RESULT.json [--images DIR] [--leaderboard]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..gl_context import ContextUnavailable, create_context
from ..probe import Prober, probe_source
from ..glsl.declarations import declarations
from ..glsl_interface import defined_functions
from ..methods import method_info
from ..layout import ASSIGNMENTS
from ..lut import table_texture
from ..programs import scene_defines
from ..renderer import Renderer
from ..scene import Method
from ..shader_program import ShaderCompileError
from ..shader_source import ShaderSourceError
from ..uniforms import scene_uniforms
from .course import Course
from .expected import ExpectedDataError, ExpectedSource, slug
from .feedback import convergence_message, probe_message, scene_message
from .image_compare import compare_images, geometry_edges
from .probes import ProbeSet, table_factor
from .reference_images import ReferenceImages
from .scene_draws import scene_of_test
from .spec import AssignmentSpec, TestSpec, interface_views, load_spec, load_specs
from .standins import STANDIN_FILES, STANDINS, render_standin
from .submission_rules import MAX_BYTES, SubmissionRuleError, check_student_source, shorten

MAX_SHOWN_MESSAGES = 6


class Status:
    """What became of a test: PASSED (full points), FAILED (points lost to this assignment's
    own work) or BLOCKED (it needs another assignment's file, which still fails its own tests:
    its points are neither earned nor lost until that is fixed)."""
    PASSED = "passed"
    FAILED = "failed"
    BLOCKED = "blocked"


@dataclass
class TestResult:
    name: str
    score: float
    max_score: float
    status: str              # a Status value
    output: str
    visibility: str
    images: dict[str, str] | None = None   # expected / actual / difference PNGs, relative paths
    uses: list[str] = field(default_factory=list)   # in a release: the student's other assignments it ran
    blocked_by: str = ""     # with Status.BLOCKED: the assignment to fix first
    number: str = ""         # "5.3": assignment 5 of the handout, its third test


def result(test: TestSpec, score: float, output: str, images=None) -> TestResult:
    score = round(min(max(score, 0.0), 1.0) * test.points, 2)
    status = Status.PASSED if score >= test.points else Status.FAILED
    return TestResult(test.name, score, float(test.points), status, output, test.visibility, images)


def failed_all(spec: AssignmentSpec, message: str) -> list[TestResult]:
    return [result(t, 0.0, message) for t in spec.tests]


class AssignmentGrader:
    def __init__(self, spec: AssignmentSpec, student_dir: Path, stub_dir: Path, images: Path | None,
                 references: ReferenceImages, source: ExpectedSource, course: Course):
        self.spec = spec
        self.course = course
        self.source = source
        # The course seed: the probes' cases, and the scenes' draws where not 0; a release's
        # stored data was made at 0, the only seed it grades with.
        self.seed = 0 if self.source.stored else course.seed
        self.ctx = create_context()
        self.student_dir = student_dir
        self.specs = load_specs()
        # The other assignments' files are seen through their interfaces only (spec exports).
        self.views = interface_views(spec.assignment, self.specs)
        self.student = Renderer(self.ctx, student_dir, self.views)
        self.expected = self.source.open(self.ctx, stub_dir, references, self.views)
        self.prober = Prober(self.ctx, self.student.programs)
        self._grown_tables: dict[tuple, object] = {}      # grown_table's textures
        self.images = images
        self.student_prefix = f"{student_dir.name}/{spec.file}:"
        self.stub_text = (stub_dir / spec.file).read_text()
        # In a release the earlier assignments' files are the student's too: their compiler
        # messages may be shown in full, as no line of a solution can be among them.
        self.shown_prefixes = ((f"{student_dir.name}/",) if self.source.stored else (self.student_prefix,))

    def run(self, only: frozenset[str] | None = None) -> list[TestResult]:
        """The results of the spec's tests, or of those named in `only`."""
        results = []
        self.probes_failed = False      # a scene test's loop-budget note needs probes that pass
        for test in self.spec.tests:
            if only is not None and test.name not in only:
                continue
            try:
                graded = self.probe(test) if test.kind == "probe" else self.scene(test)
            except (ShaderCompileError, ShaderSourceError) as exc:
                graded = result(test, 0.0, compile_message(exc, self.student_prefix, self.stub_text,
                                                           self.shown_prefixes)
                                + self.outside_interface_note(exc))
            except ExpectedDataError as exc:
                graded = result(test, 0.0, f"the grader cannot run this test: {exc}")
            if test.kind == "probe" and graded.status != Status.PASSED:
                self.probes_failed = True
            results.append(self.with_borrowed_note(test, graded))
        return results

    def borrowed_files(self, test: TestSpec) -> list[str]:
        """The student's files for other (earlier) assignments that a test's program includes
        (in a release, where they stand in for the reference solutions)."""
        if not self.source.stored:
            return []
        loader = self.student.programs.loader
        try:
            if test.kind == "probe":
                probe = self.source.probe(test.probe, self.seed)
                files = list(loader.load_text(probe_source(probe.includes, probe.body, len(probe.inputs)),
                                              "probe").files)
            elif self.spec.assignment in STANDINS:
                files = list(loader.load("standin.frag", {STANDINS[self.spec.assignment]: 1},
                                         STANDIN_FILES[self.spec.assignment]).files)
            else:
                scene, method = scene_of_test(test, self.seed), test.render_method
                files = list(self.student.programs.scene_source(scene, method, test.size[0] / test.size[1]).files)
                builder = method_info(method.name).table_builder
                if builder is not None:
                    files += loader.load(builder).files
        except ShaderSourceError:
            return []
        own = self.student_dir.resolve()
        return sorted({p.name for p in files if p.parent == own and p.name != self.spec.file})

    def with_borrowed_note(self, test: TestSpec, graded: TestResult) -> TestResult:
        """Every test records the student's other files it ran (in a release): where one of
        them fails its own tests, the runner marks this test blocked (runner.py), passed or
        not, as a test that passes beside a failing earlier file may pass for the wrong reason
        (a stub terrain is right wherever a stub ray_sphere finds no planet)."""
        assignment_of = {other.file: other.assignment for other in self.specs.values()}
        graded.uses = [assignment_of[name] for name in self.borrowed_files(test)]
        return graded

    def outside_interface_note(self, exc: Exception) -> str:
        """Why a function the compiler cannot find is missing, when it belongs to another
        assignment's file but not to what this assignment may call (its exports)."""
        text = "\n".join(getattr(exc, "messages", [str(exc)]))
        notes = []
        for name in dict.fromkeys(re.findall(r"(?:no function with name|call to) [`'](\w+)", text)):
            for other in self.specs.values():
                if other.file not in self.views or name in self.views[other.file]:
                    continue
                try:
                    defined = defined_functions(self.source.stub_text(other.file))
                except ExpectedDataError:
                    continue
                if name in defined:
                    allowed = ", ".join(sorted(self.views[other.file])) or "none of its functions"
                    notes.append(f"{name}() belongs to {other.file} (assignment '{other.assignment}') and is not "
                                 f"part of what {self.spec.file} may call from it ({allowed}): do this "
                                 f"assignment's own work instead (the handout lists what each assignment may call).")
            for file, hidden in self.spec.hides:
                if name in hidden:
                    notes.append(f"{name}() of framework/shaders/{file} is not available to {self.spec.file}: "
                                 f"this assignment does without it (the handout says how).")
        return "".join("\n" + note for note in notes)

    # -- the leaderboard --------------------------------------------------------------------
    def measure(self) -> dict:
        """Frame time and error of the student's program at the spec's leaderboard view."""
        from .leaderboard import Measurement, board_method, measure
        board = self.spec.leaderboard
        try:
            return measure(self.student, board, release=self.course.release).to_json()
        except (ShaderCompileError, ShaderSourceError):
            note = "not on the leaderboard: the program does not compile (see the tests)"
        return Measurement(board.scene, board_method(board).label, board.size, None, None,
                           board.max_error, note).to_json()

    # -- probe tests -----------------------------------------------------------------------
    def probe(self, test: TestSpec) -> TestResult:
        probe = self.source.probe(test.probe, self.seed)
        # The assignment's own method (its spec's probe_method), so that its defines say
        # nothing a scene test would not.
        method = Method(self.spec.probe_method, light_samples=max(probe.light_samples, 1))
        textures = None
        if probe.needs_table:
            table = self.expected.table(probe.table_scene or probe.scene, Method.table_size)
            textures = {"u_optical_depth_table": self.grown_table(table, probe.table_field)}
        uniforms = scene_uniforms(probe.scene, method, 1, 1)
        if probe.scale_fit is not None:
            uniforms["u_scale_fit"] = probe.scale_fit
        if probe.sample_ladder:
            answers = [self.prober.run(probe.includes, probe.body.format(samples=n), probe.inputs, uniforms,
                                       textures, scene_defines(probe.scene, method))[:, :probe.expected.shape[1]]
                       for n in probe.sample_ladder]
            return judge_convergence(test, probe, [a.astype(np.float64) for a in answers])
        got = self.prober.run(probe.includes, probe.body, probe.inputs, uniforms, textures,
                              scene_defines(probe.scene, method))
        return judge_probe(test, probe, got[:, :probe.expected.shape[1]].astype(np.float64))

    def grown_table(self, table, field: tuple[float, ...]):
        """The optical-depth table with each texel's depth times table_factor(field, h, mu) at
        its altitude h = i / (width - 1) and cosine mu = 2 j / (height - 1) - 1
        (optical_depth_table.glsl); the table itself for an empty field."""
        if not field:
            return table
        key = (table.glo, field)
        if key not in self._grown_tables:
            width, height = table.size
            depths = np.frombuffer(table.read(), np.float32).reshape(height, width)
            h = np.arange(width) / (width - 1)
            mu = 2.0 * np.arange(height) / (height - 1) - 1.0
            self._grown_tables[key] = table_texture(self.ctx, (width, height),
                                                    depths * table_factor(field, h[None, :], mu[:, None]))
        return self._grown_tables[key]

    # -- scene tests -----------------------------------------------------------------------
    def scene(self, test: TestSpec) -> TestResult:
        scene, method = scene_of_test(test, self.seed), test.render_method
        width, height = test.size
        expected, stub, baseline = self.expected.images(self.spec.assignment, test.name, scene, method,
                                                        width, height)
        if self.spec.assignment in STANDINS:
            records = self.expected.records(self.spec.assignment, test.name, scene, method, width, height)
            actual = render_standin(self.student, self.spec.assignment, records, scene, method, width, height)
        else:
            actual = self.student.render(scene, method, width, height).hdr
        edges = geometry_edges(scene, width, height)
        match = compare_images(actual, expected, stub, test.tolerance, baseline, edges)
        if match.informative == 0:
            return result(test, 1.0, "this scene does not depend on the assignment (check the spec)")
        span = test.full_marks_fraction - test.zero_marks_fraction
        score = (match.fraction - test.zero_marks_fraction) / span
        images = None
        if match.fraction < test.full_marks_fraction and self.images is not None:
            images = save_comparison(self.images, f"{self.spec.assignment}__{slug(test.name)}",
                                     actual, expected, scene.exposure)
        message = scene_message(test, self.spec.assignment, scene, method, actual, expected, match,
                                self.loop_budget_may_be_the_cause(method))
        return result(test, score, message, images)

    def loop_budget_may_be_the_cause(self, method: Method) -> bool:
        """Whether a scene test that fails may fail because llvmpipe cut its loops short: the
        scene runs nested sums in this assignment's own file, and its probes, which loop far
        less, all passed."""
        info = method_info(method.name)
        own = self.spec.file in (info.scattering_file, f"{info.bonus}.glsl")
        return ("llvmpipe" in self.ctx.info["GL_RENDERER"] and info.light_samples and own
                and not self.probes_failed)


# A quadrature of the integral improves by at least this factor (a test's convergence_gain,
# by default) from the first sample count of a probe's ladder to the last (the midpoint rule
# by (8 / 2)^2 = 16 on smooth rays), and
# errs by at least this much at the first: a function whose answer does not depend on the
# sample counts it is given fails both.
CONVERGENCE_GAIN = 2.0
COARSE_ERROR = 1e-3


def judge_convergence(test: TestSpec, probe: ProbeSet, answers: list[np.ndarray]) -> TestResult:
    expected = probe.expected
    errors = [float(np.mean(np.abs(a - expected) / (np.abs(expected) + test.atol))) if np.isfinite(a).all()
              else float("inf") for a in answers]
    summary = ", ".join(f"{e:.3%} with {n} samples" for n, e in zip(probe.sample_ladder, errors))
    if errors[-1] <= test.rtol and errors[0] >= COARSE_ERROR and errors[0] >= test.convergence_gain * errors[-1]:
        return result(test, 1.0, f"converges as a quadrature does: mean deviation {summary}")
    return result(test, 0.0, convergence_message(test, probe, answers, errors, COARSE_ERROR, CONVERGENCE_GAIN))


def judge_probe(test: TestSpec, probe: ProbeSet, got: np.ndarray) -> TestResult:
    expected = probe.expected
    unit = 1.0 if probe.scale is None else probe.scale[:, None]
    finite = np.isfinite(got).all(axis=1)
    error = np.abs(got - expected) / unit
    close = (error <= test.atol + test.rtol * np.abs(expected) / unit).all(axis=1) & finite
    wrong = np.flatnonzero(~close)
    count = len(expected)
    if len(wrong) == 0:
        return result(test, 1.0, f"all {count} cases correct")
    # Partial credit: none until half the cases are right, then in proportion.
    return result(test, 2.0 * (1.0 - len(wrong) / count) - 1.0, probe_message(test, probe, got, wrong))


def compile_message(exc: Exception, student_prefix: str, stub: str,
                    shown_prefixes: tuple[str, ...] | None = None) -> str:
    """Compiler messages for a student: the source line is shown for their own file only
    (`shown_prefixes`, by default the assignment's file), so that no line of a reference
    solution can be read back through an error; a function the program cannot find gets the
    signature it should have; an error in the student's file of another assignment (in a
    release, where those stand in for the solutions) says so."""
    shown_prefixes = shown_prefixes or (student_prefix,)
    raw = getattr(exc, "messages", [str(exc)])
    messages = [m if m.startswith(shown_prefixes) else m.split("\n")[0] for m in raw]
    messages = ["\n".join(shorten(line) for line in m.split("\n")) for m in messages]
    shown = messages[:MAX_SHOWN_MESSAGES]
    more = len(messages) - len(shown)
    text = "\n".join(shown) + (f"\n... and {more} more errors" if more > 0 else "")
    others = sorted({m.split(":", 1)[0] for m in raw
                     if m.startswith(shown_prefixes) and not m.startswith(student_prefix)})
    if others:
        text += (f"\nThe error is in {', '.join(others)}, another assignment's file that this one uses: "
                 f"this copy of the course has no reference solutions, so your own is compiled with it "
                 f"(the official grade uses the reference solutions for the other assignments).")
    for name in dict.fromkeys(re.findall(r"(?:no function with name|call to) [`'](\w+)", text)):
        signature = next((d.head for d in declarations(stub) if d.kind == "function" and d.name == name), "")
        if signature:
            text += (f"\n{student_prefix.rstrip(':')} must define {name} with exactly this "
                     f"signature: {signature}")
    return text


def save_comparison(folder: Path, stem: str, actual, expected, exposure: float) -> dict[str, str]:
    from PIL import Image
    from ..image import display_levels
    from .image_compare import heat_map
    folder.mkdir(parents=True, exist_ok=True)
    safe = np.where(np.isfinite(actual), actual, 0.0)
    pictures = {"expected": display_levels(expected, exposure), "actual": display_levels(safe, exposure),
                "difference": heat_map(actual, expected)}
    names = {}
    for kind, pixels in pictures.items():
        name = f"{stem}__{kind}.png"
        Image.fromarray(pixels, "RGB").save(folder / name)
        names[kind] = name
    return names


def student_file(spec: AssignmentSpec, submission: Path, course: Course | None = None) -> tuple[str | None, str]:
    """The student's source text as the submission rules let it be compiled, with their notes
    on what reading it changed (lines of text, "" if none); or None and why not. `course`:
    None for the course of this process's environment."""
    course = course or Course.from_environment()
    path = submission / spec.file
    display = f"{submission.name}/{spec.file}"
    if path.is_symlink():
        return None, f"{display} is a symbolic link; submit the file itself"
    if not path.exists():
        return None, f"{display} is missing from the submission"
    if not path.is_file():
        return None, f"{display} is not a regular file"
    try:
        with path.open("rb") as file:
            data = file.read(MAX_BYTES + 1)         # a larger file is refused unread
        checked = check_student_source(data, display, course.expected_source().stub_text(spec.file))
    except OSError as exc:
        return None, f"{display}: cannot read ({exc.strerror})"
    except (SubmissionRuleError, ExpectedDataError) as exc:
        return None, str(exc)
    except Exception as exc:        # a fault of the checker: a message on this assignment, not a crash
        traceback.print_exc()
        return None, f"{display}:1: the grader could not check this file ({type(exc).__name__}); report it to the staff"
    return checked.text, "\n".join(checked.notes)


def private_copy(spec: AssignmentSpec, text: str, submission: Path, student_dir: Path,
                 source: ExpectedSource, course: Course) -> None:
    """The folder the student's program is assembled from: their file for this assignment,
    and, in a release (no solutions to fall back on), their files for the assignments before
    it in the handout (the pristine stub where theirs is missing or unreadable). The later
    assignments' files are never in it: nothing graded here can run them."""
    student_dir.mkdir(parents=True)
    (student_dir / spec.file).write_text(text, encoding="utf-8")
    if not source.stored:
        return
    specs = load_specs()
    for name in ASSIGNMENTS[:ASSIGNMENTS.index(spec.assignment)]:
        other = specs[name]
        other_text, _ = student_file(other, submission, course)
        if other_text is None:
            other_text = source.stub_text(other.file)
        (student_dir / other.file).write_text(other_text, encoding="utf-8")


def run_assignment(assignment: str, submission: Path, images: Path | None = None,
                   references: ReferenceImages | None = None, source: ExpectedSource | None = None,
                   leaderboard: bool = False, on_tests=None, only: frozenset[str] | None = None,
                   course: Course | None = None) -> tuple[list[TestResult], dict | None]:
    """The test results of one assignment (of its tests named in `only`, if given) and, with
    `leaderboard`, the leaderboard's measurement (None where the spec has none), for `course`
    (None: the course of this process's environment), under its seed. `on_tests(results)`
    is called before the measurement starts, so that a measurement cut short by the time limit
    costs no points."""
    course = course or Course.from_environment()
    spec = load_spec(assignment)
    text, problem = student_file(spec, submission, course)
    if text is None:
        return failed_all(spec, problem), None
    try:
        source = source or course.expected_source()
    except ExpectedDataError as exc:
        return failed_all(spec, f"the grader cannot run: {exc}"), None
    with tempfile.TemporaryDirectory(prefix="atmos-grade-") as private:
        student_dir = Path(private) / "student" / submission.resolve().name
        stub_dir = Path(private) / "stub"
        try:
            private_copy(spec, text, submission, student_dir, source, course)
            stub_dir.mkdir(parents=True)
            (stub_dir / spec.file).write_text(source.stub_text(spec.file), encoding="utf-8")
        except ExpectedDataError as exc:
            return failed_all(spec, f"the grader cannot run: {exc}"), None
        try:
            grader = AssignmentGrader(spec, student_dir, stub_dir, images,
                                      references or ReferenceImages(course.cache_dir), source, course)
        except ContextUnavailable as exc:
            return failed_all(spec, f"the grader could not start: {exc}"), None
        except ExpectedDataError as exc:
            return failed_all(spec, f"the grader cannot run: {exc}"), None
        results = grader.run(only)
        if problem and results:     # the submission rules' notes on reading the file
            results[0].output = f"{problem}\n{results[0].output}"
        if on_tests is not None:
            on_tests(results)
        if not (leaderboard and spec.leaderboard):
            return results, None
        return results, grader.measure()


def write_atomically(path: Path, data: dict) -> None:
    partial = path.with_name(path.name + ".partial")
    partial.write_text(json.dumps(data, indent=1))
    os.replace(partial, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m framework.grading.worker")
    parser.add_argument("assignment")
    parser.add_argument("submission", type=Path)
    parser.add_argument("result", type=Path)
    parser.add_argument("--images", type=Path)
    parser.add_argument("--leaderboard", action="store_true",
                        help="also measure the shader for the leaderboard (scattering assignments)")
    parser.add_argument("--course", help="the course as JSON (grading/course.py), as the runner hands it "
                                         "down; without it, the course of this process's environment")
    args = parser.parse_args(argv)

    def write(results, measurement=None):
        write_atomically(args.result, {"tests": [asdict(r) for r in results], "measurement": measurement})

    try:
        # The course, handed down by the entry point that started this worker.
        course = Course.from_json(args.course) if args.course else Course.from_environment()
        results, measurement = run_assignment(args.assignment, args.submission, args.images,
                                              leaderboard=args.leaderboard, on_tests=write, course=course)
    except Exception:     # a grader bug: staff get the traceback on stderr, students a message
        traceback.print_exc()
        return 3
    write(results, measurement)
    return 0

if __name__ == "__main__":
    sys.exit(main())
