"""Grades one assignment of one submission, in a process of its own (see runner.py).

The student's file for the assignment is copied alone into a private folder that shadows
`solutions/`, so every other assignment uses the reference solution. Results are written as
JSON; nothing a student sees is a traceback.

    python -m framework.grading.worker ASSIGNMENT SUBMISSION_DIR RESULT.json [--images DIR]
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..gl_context import ContextUnavailable, create_context
from ..probe import Prober
from ..programs import scene_defines
from ..renderer import Renderer
from ..scene import Method, preset
from ..shader_program import ShaderCompileError
from ..shader_source import ShaderSourceError, read_glsl
from ..stubs import expected_stubs
from ..uniforms import scene_uniforms
from .image_compare import compare_images
from .probes import ProbeSet, fmt, make_probe
from .reference_images import ReferenceImages
from .spec import AssignmentSpec, TestSpec, load_spec

MAX_SHOWN_CASES = 3
MAX_SHOWN_MESSAGES = 6


@dataclass
class TestResult:
    name: str
    score: float
    max_score: float
    status: str              # "passed" or "failed"
    output: str
    visibility: str
    images: dict[str, str] | None = None   # expected / actual / difference PNGs, relative paths


def result(test: TestSpec, score: float, output: str, images=None) -> TestResult:
    score = round(min(max(score, 0.0), 1.0) * test.points, 2)
    status = "passed" if score >= test.points else "failed"
    return TestResult(test.name, score, float(test.points), status, output, test.visibility, images)


def failed_all(spec: AssignmentSpec, message: str) -> list[TestResult]:
    return [result(t, 0.0, message) for t in spec.tests]


class AssignmentGrader:
    def __init__(self, spec: AssignmentSpec, student_dir: Path, stub_dir: Path, images: Path | None,
                 references: ReferenceImages):
        self.spec = spec
        self.ctx = create_context()
        self.student = Renderer(self.ctx, student_dir)
        self.solution = Renderer(self.ctx)
        self.stub = Renderer(self.ctx, stub_dir)
        self.prober = Prober(self.ctx, self.student.programs)
        self.images = images
        self.references = references
        self.student_prefix = f"{student_dir.name}/{spec.file}:"
        self.stub_text = (stub_dir / spec.file).read_text()

    def run(self) -> list[TestResult]:
        results = []
        for test in self.spec.tests:
            try:
                results.append(self.probe(test) if test.kind == "probe" else self.scene(test))
            except (ShaderCompileError, ShaderSourceError) as exc:
                results.append(result(test, 0.0, compile_message(exc, self.student_prefix, self.stub_text)))
        return results

    # -- probe tests -----------------------------------------------------------------------
    def probe(self, test: TestSpec) -> TestResult:
        probe = make_probe(test.probe)
        method = Method("slow", light_samples=max(probe.light_samples, 1))
        textures = None
        if probe.needs_table:
            textures = {"u_optical_depth_table": self.solution.tables.get(probe.scene, Method.table_size)}
        got = self.prober.run(probe.includes, probe.body, probe.inputs,
                              scene_uniforms(probe.scene, method, 1, 1), textures,
                              scene_defines(probe.scene, method))
        return judge_probe(test, probe, got[:, :probe.expected.shape[1]].astype(np.float64))

    # -- scene tests -----------------------------------------------------------------------
    def scene(self, test: TestSpec) -> TestResult:
        scene = preset(test.scene)
        method = Method(test.method, test.samples[0], test.samples[1])
        width, height = test.size
        expected = self.references.get(self.solution, scene, method, width, height)
        stub = self.references.get(self.stub, scene, method, width, height)
        actual = self.student.render(scene, method, width, height).hdr
        match = compare_images(actual, expected, stub, test.tolerance)
        if match.informative == 0:
            return result(test, 1.0, "this scene does not depend on the assignment (check the spec)")
        span = test.full_marks_fraction - test.zero_marks_fraction
        score = (match.fraction - test.zero_marks_fraction) / span
        lines = [f"{match.fraction:.1%} of the {match.informative} pixels this assignment decides are within "
                 f"{test.tolerance:.0%} of the solution's (full marks from {test.full_marks_fraction:.0%}, "
                 f"none at {test.zero_marks_fraction:.0%} or less)."]
        images = None
        if match.fraction < test.full_marks_fraction:
            lines.append(f"Most differences are in rows {match.worst_rows[0]}-{match.worst_rows[1]} "
                         f"of {height} (row 0 is the top).")
            if match.flipped_fraction >= test.full_marks_fraction:
                lines.append("Your image matches the solution's upside down: check the y axis.")
            if test.hint:
                lines.append("Hint: " + test.hint)
            if self.images is not None:
                images = save_comparison(self.images, f"{self.spec.assignment}__{slug(test.name)}",
                                         actual, expected, scene.exposure)
        if match.non_finite:
            lines.append(f"{match.non_finite} pixels are NaN or Inf (counted as wrong).")
        return result(test, score, "\n".join(lines), images)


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
    unit_text = "" if probe.scale is None else f" {probe.scale_name}"
    lines = [f"{len(wrong)} of {count} cases wrong (tolerance {test.atol:g}{unit_text} + {test.rtol:g} x |expected|)."]
    if (~finite).any():
        lines.append(f"{int((~finite).sum())} results are NaN or Inf.")
    if expected.shape[1] == 2 and np.allclose(got[wrong][:, ::-1], expected[wrong], rtol=1e-3, atol=1e-3):
        lines.append("Your two distances come in the wrong order: return the near one first (t0 <= t1).")
    for i in wrong[:MAX_SHOWN_CASES]:
        lines.append(f"  {probe.calls[i]}: expected {fmt(expected[i])}, got {fmt(got[i])}")
    if test.hint:
        lines.append("Hint: " + test.hint)
    # Partial credit: none until half the cases are right, then in proportion.
    return result(test, 2.0 * (1.0 - len(wrong) / count) - 1.0, "\n".join(lines))


def compile_message(exc: Exception, student_prefix: str, stub: str) -> str:
    """Compiler messages for a student: the source line is shown for their own file only,
    so that no line of a reference solution can be read back through an error; a function
    the program cannot find gets the signature it should have."""
    messages = [m if m.startswith(student_prefix) else m.split("\n")[0]
                for m in getattr(exc, "messages", [str(exc)])]
    shown = messages[:MAX_SHOWN_MESSAGES]
    more = len(messages) - len(shown)
    text = "\n".join(shown) + (f"\n... and {more} more errors" if more > 0 else "")
    for name in dict.fromkeys(re.findall(r"(?:no function with name|call to) [`'](\w+)", text)):
        signature = re.search(rf"^\w+\s+{name}\s*\([^)]*\)", stub, re.M)
        if signature:
            text += (f"\n{student_prefix.rstrip(':')} must define {name} with exactly this "
                     f"signature: {' '.join(signature.group(0).split())}")
    return text


def slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text).strip("_")[:60]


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


def student_file(spec: AssignmentSpec, submission: Path) -> tuple[str | None, str]:
    """The student's source text, or None and why not."""
    path = submission / spec.file
    display = f"{submission.name}/{spec.file}"
    if path.is_symlink():
        return None, f"{display} is a symbolic link; submit the file itself"
    if not path.exists():
        return None, f"{display} is missing from the submission"
    if not path.is_file():
        return None, f"{display} is not a regular file"
    try:
        return read_glsl(path, display), ""
    except ShaderSourceError as exc:
        return None, str(exc)


def grade_assignment(assignment: str, submission: Path, images: Path | None = None,
                     references: ReferenceImages | None = None) -> list[TestResult]:
    spec = load_spec(assignment)
    text, problem = student_file(spec, submission)
    if text is None:
        return failed_all(spec, problem)
    with tempfile.TemporaryDirectory(prefix="atmos-grade-") as private:
        student_dir = Path(private) / "student" / submission.resolve().name
        stub_dir = Path(private) / "stub"
        for folder, source in ((student_dir, text), (stub_dir, expected_stubs()[spec.file])):
            folder.mkdir(parents=True)
            (folder / spec.file).write_text(source, encoding="utf-8")
        try:
            grader = AssignmentGrader(spec, student_dir, stub_dir, images, references or ReferenceImages())
        except ContextUnavailable as exc:
            return failed_all(spec, f"the grader could not start: {exc}")
        return grader.run()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m framework.grading.worker")
    parser.add_argument("assignment")
    parser.add_argument("submission", type=Path)
    parser.add_argument("result", type=Path)
    parser.add_argument("--images", type=Path)
    args = parser.parse_args(argv)
    try:
        results = grade_assignment(args.assignment, args.submission, args.images)
    except Exception:     # a grader bug: staff get the traceback on stderr, students a message
        traceback.print_exc()
        return 3
    args.result.write_text(json.dumps([asdict(r) for r in results], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
