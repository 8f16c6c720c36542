"""A later file that uses a name of the student's own earlier file beyond its interface (a
helper function, a const, a struct; a global variable refuses the earlier file) gets, beside
the compiler's words, a note naming it, whose file it is, that it is not part of what this file
may use, and what to do: the program holds the earlier file only through its interface (the
spec's exports), so the name is not there."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from framework.grading.worker import run_assignment
from framework.layout import SOLUTIONS_DIR

SLOW_EXTRAS = ("const float HALF_STEP = 0.5;\nstruct Segment { vec3 start; vec3 end; };\n"
               "float twice(float x) { return 2.0 * x; }\n")
LUT_LINE = "return optical_depth_table(altitude(p), dot(normalize(p), dir));"
ALLOWED = "not part of what scattering_lut.glsl may use from it (density, phase)"


def submission(tmp_path: Path, slow_extras: str, lut: str, earlier=()) -> Path:
    """A folder with the solution's scattering_slow.glsl and `slow_extras` after its include, the
    LUT's file `lut`, and the solutions' files of the assignments `earlier`."""
    slow = (SOLUTIONS_DIR / "scattering_slow.glsl").read_text().replace(
        '#include "geometry.glsl"\n', '#include "geometry.glsl"\n' + slow_extras)
    folder = tmp_path / "submission"
    folder.mkdir()
    for name in earlier:
        (folder / f"{name}.glsl").write_text((SOLUTIONS_DIR / f"{name}.glsl").read_text())
    (folder / "scattering_slow.glsl").write_text(slow)
    (folder / "scattering_lut.glsl").write_text(lut)
    return folder


def first_message(tmp_path: Path, course, lut_line: str, slow_extras: str = SLOW_EXTRAS) -> str:
    lut = (SOLUTIONS_DIR / "scattering_lut.glsl").read_text()
    assert lut.count(LUT_LINE) == 1
    folder = submission(tmp_path, slow_extras, lut.replace(LUT_LINE, lut_line))
    first = "optical_depth_lut: paths to the top"
    tests, _ = run_assignment("scattering_lut", folder, only=frozenset({first}), course=course)
    return tests[0].output


@pytest.mark.parametrize("line, name, kind", [
    ("return HALF_STEP * 2.0 * optical_depth_table(altitude(p), dot(normalize(p), dir));", "HALF_STEP", "const"),
    ("Segment s;\n    s.start = p;\n    return optical_depth_table(altitude(s.start), dot(normalize(p), dir));",
     "Segment", "struct"),
    ("return twice(0.5) * optical_depth_table(altitude(p), dot(normalize(p), dir));", "twice", "function"),
])
def test_a_name_of_the_students_earlier_file_is_named_with_its_file_and_what_to_do(tmp_path, course, line, name,
                                                                                  kind):
    message = first_message(tmp_path, course, line)
    assert "error" in message
    assert (f"{name} is a {kind} of your scattering_slow.glsl (assignment 'scattering_slow'), and {ALLOWED}"
            in message), message
    assert f"Define your own {kind} in scattering_lut.glsl, under another name." in message
    assert message.count(f"{name} is a {kind}") == 1


def test_a_name_that_no_earlier_file_declares_gets_the_compilers_words_only(tmp_path, course):
    message = first_message(tmp_path, course, LUT_LINE.replace("return ", "return QUARTER * "))
    assert "`QUARTER' undeclared" in message and "is a const of" not in message


def test_a_struct_the_file_declares_itself_is_not_sent_elsewhere(tmp_path, course):
    """A syntax error on a line that names the file's own struct (here a missing semicolon)."""
    line = "Segment s\n    return optical_depth_table(altitude(p), dot(normalize(p), dir));"
    lut = (SOLUTIONS_DIR / "scattering_lut.glsl").read_text().replace(LUT_LINE, line)
    lut = lut.replace("\nfloat optical_depth_lut(", "\nstruct Segment { vec3 start; vec3 end; };\nfloat optical_depth_lut(", 1)
    folder = submission(tmp_path, SLOW_EXTRAS, lut)
    tests, _ = run_assignment("scattering_lut", folder, only=frozenset({"optical_depth_lut: paths to the top"}),
                              course=course)
    assert "syntax error" in tests[0].output and "is a struct of" not in tests[0].output, tests[0].output


def test_a_function_of_the_earlier_stub_keeps_its_own_note_alone(tmp_path, course):
    message = first_message(tmp_path, course, "return optical_depth_to_sun_slow(p, dir, 64);")
    assert "optical_depth_to_sun_slow() belongs to scattering_slow.glsl" in message
    assert "optical_depth_to_sun_slow is a function of" not in message


def test_in_a_release_the_students_own_earlier_file_is_the_one_named(student_release, tmp_path):
    """A release compiles the student's own scattering_slow.glsl through its interface view."""
    lut = (SOLUTIONS_DIR / "scattering_lut.glsl").read_text().replace(
        LUT_LINE, "return HALF_STEP * 2.0 * optical_depth_table(altitude(p), dot(normalize(p), dir));")
    folder = submission(tmp_path, SLOW_EXTRAS, lut, ("camera", "ray_sphere", "terrain"))
    report = tmp_path / "grade.json"
    run = subprocess.run([sys.executable, "-m", "framework.cli", "grade", str(folder), "--assignment", "scattering_lut",
                          "--json", str(report), "--no-leaderboard"], cwd=student_release, capture_output=True,
                         text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(student_release)})
    assert report.is_file(), run.stdout + run.stderr
    first = json.loads(report.read_text())["assignments"][0]["tests"][0]["output"]
    assert f"HALF_STEP is a const of your scattering_slow.glsl (assignment 'scattering_slow'), and {ALLOWED}" in first



def test_a_global_variable_of_the_earlier_file_refuses_that_file_and_no_note_sends_the_later_one_to_it(
        tmp_path, course):
    """A global that is not const is refused by the submission rules, at its own file's line,
    so the later file's note finds no such name in the earlier file as the rules read it
    (refused: none, in a release the stub in its place): the compiler's words, and no note
    that calls the name the earlier file's."""
    line = "return sun_weight * optical_depth_table(altitude(p), dot(normalize(p), dir));"
    message = first_message(tmp_path, course, line, SLOW_EXTRAS + "float sun_weight = 1.0;\n")
    assert "`sun_weight' undeclared" in message
    assert "sun_weight is a" not in message and "Define your own" not in message
    tests, _ = run_assignment("scattering_slow", tmp_path / "submission",
                              only=frozenset({"phase: Rayleigh and Mie"}), course=course)
    slow_lines = (SOLUTIONS_DIR / "scattering_slow.glsl").read_text().split("\n")
    global_line = slow_lines.index('#include "geometry.glsl"') + 1 + SLOW_EXTRAS.count("\n") + 1
    assert tests[0].output.startswith(f"submission/scattering_slow.glsl:{global_line}: sun_weight is a global "
                                      f"variable: outside functions only functions, const globals and structs")
