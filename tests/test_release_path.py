"""The student's path through the release: each assignment checkable in the handout's order."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from framework.course import release
from framework.grading.spec import load_spec
from framework.layout import ASSIGNMENTS, SOLUTIONS_DIR
from framework.stubs import expected_stubs


@pytest.fixture(scope="module")
def student_release(tmp_path_factory):
    previous = os.environ.get("ATMOS_CACHE")
    os.environ["ATMOS_CACHE"] = str(tmp_path_factory.mktemp("atmos-cache"))
    yield release.make_release(tmp_path_factory.mktemp("path") / "release").folder
    if previous is None:
        os.environ.pop("ATMOS_CACHE", None)
    else:
        os.environ["ATMOS_CACHE"] = previous


def submission(folder: Path, done: list[str]) -> Path:
    """The solution's file for the assignments in `done`, the pristine stub for the rest."""
    folder.mkdir(parents=True)
    for name, text in expected_stubs().items():
        (folder / name).write_text(text)
    for name in done:
        (folder / f"{name}.glsl").write_text((SOLUTIONS_DIR / f"{name}.glsl").read_text())
    return folder


def grade_in(release_folder: Path, folder: Path, assignment: str, report: Path) -> dict:
    run = subprocess.run([sys.executable, "-m", "framework.cli", "grade", str(folder), "--assignment", assignment,
                          "--json", str(report), "--no-leaderboard"], cwd=release_folder, capture_output=True,
                         text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(release_folder)})
    assert report.is_file(), run.stdout + run.stderr
    return json.loads(report.read_text())["assignments"][0]


@pytest.mark.parametrize("k", range(1, len(ASSIGNMENTS) + 1))
def test_assignment_k_reaches_full_public_marks_with_1_to_k_done(student_release, tmp_path, k):
    assignment = ASSIGNMENTS[k - 1]
    graded = grade_in(student_release, submission(tmp_path / "assignments", list(ASSIGNMENTS[:k])),
                      assignment, tmp_path / "grade.json")
    lost = [t["output"] for t in graded["tests"] if t["status"] != "passed"]
    assert graded["score"] == load_spec(assignment).public().max_score, lost


def test_the_camera_alone_reaches_full_public_marks(student_release, tmp_path):
    graded = grade_in(student_release, submission(tmp_path / "assignments", ["camera"]), "camera",
                      tmp_path / "grade.json")
    assert graded["score"] == load_spec("camera").public().max_score


def test_a_test_that_needs_a_failing_earlier_assignment_is_blocked_not_lost(student_release, tmp_path):
    """ray_sphere done, the camera still the stub: ray_sphere's probes pass, its scene tests
    (which look through the student's camera) are blocked by the camera, their points apart."""
    graded = grade_in(student_release, submission(tmp_path / "assignments", ["ray_sphere"]), "ray_sphere",
                      tmp_path / "grade.json")
    probes = [t for t in graded["tests"] if not t["name"].startswith("scene:")]
    scenes = [t for t in graded["tests"] if t["name"].startswith("scene:")]
    assert probes and all(t["status"] == "passed" for t in probes)
    assert scenes and all(t["status"] == "blocked" and t["blocked_by"] == "camera" for t in scenes)
    assert all(t["output"].startswith("blocked by camera: fix it first") for t in scenes)
    assert graded["blocked_points"] == sum(t["max_score"] for t in scenes)
    assert graded["score"] == sum(t["max_score"] for t in probes)


def test_the_release_stores_its_probes_and_ships_no_closed_form_model(student_release):
    """The closed form's float64 model is assignment 6 in numpy: a release stores the cases and
    expected values of its public probes instead, and grades with those (the tests above)."""
    assert not (student_release / "framework" / "grading" / "closed_form.py").exists()
    manifest = json.loads((student_release / "framework" / "grading" / "expected" / "manifest.json").read_text())
    public = {t.probe for name in ASSIGNMENTS for t in load_spec(name).public().tests if t.kind == "probe"}
    assert public and set(manifest["probes"]) == public
