"""Checks that this copy of the course works on your machine: the OpenGL context, the expected
data the grader compares with, and the grader itself (on the untouched stubs). They do not
check your work; `.venv/bin/atmos grade` does that.

    .venv/bin/python -m pytest -q
"""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_an_opengl_context_can_be_made():
    from framework.gl_context import create_context
    ctx = create_context()          # the message says what to install when this fails
    assert ctx.version_code >= 330
    ctx.release()


def test_the_expected_data_is_complete_and_unchanged():
    from framework.grading.expected import EXPECTED_DIR, verify
    assert verify(EXPECTED_DIR) == []


def test_every_test_has_its_expected_data():
    from framework.grading.expected import EXPECTED_DIR, read_manifest
    from framework.grading.spec import PUBLIC_VISIBILITIES, load_specs
    manifest = read_manifest(EXPECTED_DIR)
    for spec in load_specs().values():
        for test in spec.tests:
            assert test.visibility in PUBLIC_VISIBILITIES
            if test.kind == "scene":
                assert test.name in manifest["scenes"][spec.assignment], (spec.assignment, test.name)


def test_the_grader_runs_and_gives_the_stubs_nothing(tmp_path):
    from framework.grading.expected import EXPECTED_DIR
    stubs = tmp_path / "assignments"
    stubs.mkdir()
    for stub in (EXPECTED_DIR / "stubs").glob("*.glsl"):
        (stubs / stub.name).write_text(stub.read_text())
    report = tmp_path / "grade.json"
    process = subprocess.run([sys.executable, "-m", "framework.cli", "grade", str(stubs), "--json", str(report),
                              "--no-leaderboard"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert process.returncode == 0, process.stderr
    grade = json.loads(report.read_text())
    for assignment in grade["assignments"]:
        assert assignment["problem"] == f"not started: {assignment['file']} is still the stub", \
            assignment["problem"]
        assert assignment["score"] == 0, assignment["assignment"]
