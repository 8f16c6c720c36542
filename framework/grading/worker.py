"""Grades one assignment of one submission, in a process of its own (see runner.py).

The student's file for the assignment is copied alone into a private folder that shadows
`solutions/`, so every other assignment uses the reference solution. In a student release,
which has no solutions/, the folder gets the student's own files for the other assignments
(the stub where one is missing) and the tests compare with the release's stored expected data
(expected.py); a test that fails then says which of those other files it ran. Results are
written as JSON ({"tests": [...], "measurement": ...}); nothing a student sees is a traceback.
Each test is run by its kind (grading/kinds/); this module orders them, turns a compile error
into that test's message and records the student's other files a test ran.

    python -m framework.grading.worker ASSIGNMENT SUBMISSION_DIR RESULT.json [--images DIR] [--leaderboard]
        [--course JSON]      (the runner's course, grading/course.py; else this environment's)
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import traceback
from dataclasses import asdict
from pathlib import Path

from ..gl_context import ContextUnavailable, create_context
from ..glsl.declarations import declarations
from ..glsl.reader import lex
from ..glsl_interface import defined_functions
from ..layout import ASSIGNMENTS
from ..probe import Prober
from ..programs import source_roots
from ..renderer import Renderer
from ..shader_program import ShaderCompileError
from ..shader_source import ShaderLoader, ShaderSourceError
from .course import Course
from .diagnosis import FailureChain
from .expected import ExpectedDataError, ExpectedSource
from .feedback import fix_first
from .kinds import GradingContext, Status, TestResult, failed_all, kind_of, result
from .reference_images import ReferenceImages
from .spec import AssignmentSpec, interface_views, load_spec, load_specs
from .submission_rules import MAX_BYTES, SubmissionRuleError, check_student_source, shorten

__all__ = ["Status", "TestResult", "compile_message", "failed_all", "run_assignment", "student_file"]

MAX_SHOWN_MESSAGES = 6


class AssignmentGrader:
    """Runs an assignment's tests in the spec's order, each by its kind (grading/kinds/): a
    compile error is that test's message, the student's other files a test ran are recorded."""

    def __init__(self, spec: AssignmentSpec, student_dir: Path, stub_dir: Path, images: Path | None,
                 references: ReferenceImages, source: ExpectedSource, course: Course,
                 submission: Path | None = None):
        """`submission`: the student's folder, whose files of other assignments a compiler
        message may name (outside_interface_note)."""
        self.spec = spec
        self.submission = submission
        self.other_texts: dict[str, str] = {}     # other_file_text's, by file name
        self.course = course
        self.source = source
        ctx = create_context()
        self.student_dir = student_dir
        self.specs = load_specs()
        # The other assignments' files are seen through their interfaces only (spec exports).
        self.views = interface_views(spec.assignment, self.specs)
        student = Renderer(ctx, student_dir, self.views, release=course.release)
        graded_text = self.graded_text = (student_dir / spec.file).read_text()
        # The probes' cases are drawn with the course's seed for this file (on Gradescope one
        # of its own, Course.probe_seed), the scenes' views with the course seed; a release's
        # stored data was made at 0, the only seed it grades with.
        probe_seed, scene_seed = (0, 0) if source.stored else (course.probe_seed(graded_text), course.seed)
        self.context = GradingContext(spec, probe_seed, scene_seed, ctx, student,
                                      source.open(ctx, stub_dir, references, self.views), source,
                                      Prober(ctx, student.programs), images)
        self.student_prefix = f"{student_dir.name}/{spec.file}:"
        self.stub_text = (stub_dir / spec.file).read_text()
        # In a release the earlier assignments' files are the student's too: their compiler
        # messages may be shown in full, as no line of a solution can be among them.
        self.shown_prefixes = ((f"{student_dir.name}/",) if source.stored else (self.student_prefix,))
        # The file's failing probes so far: a later failure they explain says to fix them first.
        self.failures = FailureChain(graded_text)

    def run(self, only: frozenset[str] | None = None) -> list[TestResult]:
        """The results of the spec's tests, or of those named in `only`."""
        results = []
        for test in self.spec.tests:
            if only is not None and test.name not in only:
                continue
            kind = None
            try:
                kind = kind_of(test, self.context)
                graded = kind.run(self.context)
                body = self.context.probe_set(test).body if test.probe else None
                cause = self.failures.note(test, graded.status == Status.PASSED, graded.score, body,
                                           bool(test.hint) and "Hint: " + test.hint in graded.output)
                if cause is not None:
                    graded.output = fix_first(test, graded.output, cause, self.failures.functions(body))
            except (ShaderCompileError, ShaderSourceError) as exc:
                graded = result(test, 0.0, compile_message(exc, self.student_prefix, self.stub_text,
                                                           self.shown_prefixes)
                                + self.outside_interface_note(exc))
            except ExpectedDataError as exc:
                graded = result(test, 0.0, f"the grader cannot run this test: {exc}")
            if test.kind == "probe" and graded.status != Status.PASSED:
                self.context.probes_failed = True
            graded.uses = self.borrowed(kind)
            results.append(graded)
        return results

    def borrowed(self, kind) -> list[str]:
        """The student's files for other (earlier) assignments that a test's program includes
        (in a release, where they stand in for the reference solutions). Every test records
        them: where one of them fails its own tests, the runner marks this test blocked
        (runner.py), passed or not, as a test that passes beside a failing earlier file may
        pass for the wrong reason (a stub terrain is right wherever a stub ray_sphere finds
        no planet)."""
        if not self.source.stored or kind is None:
            return []
        try:
            files = kind.program_files(self.context)
        except (ShaderSourceError, ExpectedDataError):
            return []
        own = self.student_dir.resolve()
        assignment_of = {other.file: other.assignment for other in self.specs.values()}
        return [assignment_of[name]
                for name in sorted({p.name for p in files if p.parent == own and p.name != self.spec.file})]

    def outside_interface_note(self, exc: Exception) -> str:
        """Why a name the compiler cannot find is missing, when it belongs to another
        assignment's file but not to what this assignment may use (its exports): a function
        of its stub, or a function, const or struct of the student's own file."""
        messages = getattr(exc, "messages", [str(exc)])
        text = "\n".join(messages)
        notes = []
        # the compiler's words for a call it cannot resolve, and the linker's for a prototype never defined
        missing = r"(?:no function with name|call to|unresolved reference to function) [`'](\w+)"
        called = list(dict.fromkeys(re.findall(missing, text)))
        for name in called:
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
        told = {name for name in called if any(note.startswith(f"{name}()") for note in notes)}
        notes += self.own_declarations_notes(messages, [name for name in called if name not in told])
        return "".join("\n" + note for note in notes)

    def own_declarations_notes(self, messages: list[str], called: list[str]) -> list[str]:
        """The names this file uses that the compiler cannot find and the student's own file of
        another assignment declares (a helper function, a const, a struct):
        a later file sees of an earlier one only its interface (the spec's exports), and a
        release's views rename the rest, so the name is not there. Looked for among the names
        the compiler calls undeclared or cannot call (`called`), and, for a struct, the names on
        the lines of this file where it meets an unknown type (a syntax error that names none)."""
        named = re.findall(r"`(\w+)' undeclared", "\n".join(messages)) + called
        on_bad_lines = [name for m in messages if m.startswith(self.student_prefix) and "syntax error" in m
                        and " | " in m for name in re.findall(r"[A-Za-z_]\w*", m.split(" | ", 1)[1])]
        own = {d.name for d in declarations(self.graded_text)}
        notes = []
        for name in dict.fromkeys(named + on_bad_lines):
            for other in (o for o in self.specs.values() if o.file in self.views and name not in own):
                kind = own_declaration_kind(self.other_file_text(other), name)
                if kind is None or name in self.views[other.file] or not (name in named or kind == "struct"):
                    continue
                allowed = ", ".join(sorted(self.views[other.file])) or "none of its functions"
                notes.append(f"{name} is a {kind} of your {other.file} (assignment '{other.assignment}'), and not "
                             f"part of what {self.spec.file} may use from it ({allowed}): a later file sees only an "
                             f"earlier one's graded functions. Define your own {kind} in {self.spec.file}, under "
                             f"another name.")
                break
        return notes

    def other_file_text(self, other: AssignmentSpec) -> str:
        """The student's own file for another assignment as the submission rules read it: the
        private copy of a release, else the submission's, read once; "" where there is none."""
        if other.file not in self.other_texts:
            copy = self.student_dir / other.file
            if copy.exists():
                text = copy.read_text(encoding="utf-8")
            elif self.submission is None:
                text = ""
            else:
                text = student_file(other, self.submission, self.course)[0] or ""
            self.other_texts[other.file] = text
        return self.other_texts[other.file]

    # -- the leaderboard --------------------------------------------------------------------
    def measure(self) -> dict:
        """Frame time and error of the student's program at the spec's leaderboard view."""
        from .leaderboard import Measurement, board_method, measure
        board = self.spec.leaderboard
        try:
            return measure(self.context.student, board, release=self.course.release).to_json()
        except (ShaderCompileError, ShaderSourceError):
            note = "not on the leaderboard: the program does not compile (see the tests)"
        return Measurement(board.scene, board_method(board).label, board.size, None, None,
                           board.max_error, note).to_json()


def own_declaration_kind(text: str, name: str) -> str | None:
    """What a GLSL text declares `name` as at its top level, in a message's words (function,
    const, struct), or None: a file with any other global (a variable, a uniform, an input or
    output) is refused by the submission rules, so its text is never the one read here."""
    for d in declarations(text):
        if d.name != name:
            continue
        if d.kind in ("function", "struct"):
            return d.kind
        if d.kind == "variable" and "const" in d.words:
            return "const"
    return None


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


def student_file(spec: AssignmentSpec, submission: Path, course: Course,
                 beside: Path | None = None) -> tuple[str | None, str]:
    """The student's source text as the submission rules let it be compiled, with their notes
    on what reading it changed (lines of text, "" if none); or None and why not. In a release
    its includes are read from `beside` (the folder its program is assembled from, where the
    earlier files are the ones it compiles with; default the submission)."""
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
        checked = check_student_source(data, display, course.expected_source().stub_text(spec.file), ShaderLoader(
            source_roots((beside or submission) if course.release else None, course.release),
            interface_views(spec.assignment, load_specs())))
    except OSError as exc:
        return None, f"{display}: cannot read ({exc.strerror})"
    except (SubmissionRuleError, ExpectedDataError) as exc:
        return None, str(exc)
    except Exception as exc:        # a fault of the checker: a message on this assignment, not a crash
        traceback.print_exc()
        return None, f"{display}:1: the grader could not check this file ({type(exc).__name__}); report it to the staff"
    return checked.text, "\n".join(checked.notes)


def private_copy(spec: AssignmentSpec, submission: Path, student_dir: Path, source: ExpectedSource,
                 course: Course) -> tuple[str | None, str]:
    """The folder the student's program is assembled from: in a release (no solutions to fall
    back on) their files for the assignments before this one in the handout, then their file
    for this one; student_file's answer for it. Each file is checked beside the ones before it
    as they are written here, the pristine stub where the student's is missing or refused: the
    check reads what the program compiles. The later assignments' files are never in it:
    nothing graded here can run them."""
    student_dir.mkdir(parents=True)
    if source.stored:
        specs = load_specs()
        for name in ASSIGNMENTS[:ASSIGNMENTS.index(spec.assignment)]:
            other = specs[name]
            other_text, _ = student_file(other, submission, course, beside=student_dir)
            if other_text is None:
                other_text = source.stub_text(other.file)
            (student_dir / other.file).write_text(other_text, encoding="utf-8")
    text, problem = student_file(spec, submission, course, beside=student_dir)
    if text is not None:
        (student_dir / spec.file).write_text(text, encoding="utf-8")
    return text, problem


def run_assignment(assignment: str, submission: Path, images: Path | None = None,
                   references: ReferenceImages | None = None, source: ExpectedSource | None = None,
                   leaderboard: bool = False, on_tests=None, only: frozenset[str] | None = None,
                   *, course: Course) -> tuple[list[TestResult], dict | None]:
    """The test results of one assignment (of its tests named in `only`, if given) and, with
    `leaderboard`, the leaderboard's measurement (None where the spec has none), for `course`
    (its entry point's), under its seed. `on_tests(results)`
    is called before the measurement starts, so that a measurement cut short by the time limit
    costs no points."""
    spec = load_spec(assignment)
    try:
        source = source or course.expected_source()
    except ExpectedDataError as exc:
        return failed_all(spec, f"the grader cannot run: {exc}"), None
    with tempfile.TemporaryDirectory(prefix="atmos-grade-") as private:
        student_dir = Path(private) / "student" / submission.resolve().name
        stub_dir = Path(private) / "stub"
        try:
            text, problem = private_copy(spec, submission, student_dir, source, course)
            if text is None:
                return failed_all(spec, problem), None
            stub_dir.mkdir(parents=True)
            (stub_dir / spec.file).write_text(source.stub_text(spec.file), encoding="utf-8")
        except ExpectedDataError as exc:
            return failed_all(spec, f"the grader cannot run: {exc}"), None
        try:
            grader = AssignmentGrader(spec, student_dir, stub_dir, images,
                                      references or ReferenceImages(course.cache_dir), source, course, submission)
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


def read_ahead() -> None:
    """Parse what every worker reads the same way, once, in a process that forks workers
    (fork_server.py): the specs, the presets and the framework's and solutions' shaders. The
    caches are keyed by content (spec._spec_of_text, scene._scene_of_bytes, reader.lex), so a
    child still reads each file and parses only a text its server has not seen."""
    from ..layout import SHADER_DIR, SOLUTIONS_DIR
    from ..scene import preset, preset_names
    from ..shader_source import read_glsl
    from .submission_rules import framework_macros
    load_specs()
    for name in preset_names():
        preset(name)
    framework_macros()
    for path in sorted(SHADER_DIR.glob("*.glsl")) + sorted(SOLUTIONS_DIR.glob("*.glsl")):
        lex(read_glsl(path, path.name))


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
