"""The student's path through the release: each assignment checkable in the handout's order."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from framework.grading.spec import load_spec
from framework.layout import ASSIGNMENTS, SOLUTIONS_DIR
from framework.stubs import expected_stubs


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


# Grades, inside the release, every course assignment k as the stub with each subset of the
# assignments before it as stubs too (the others the solutions): 2^(k-1) runs for k, 63 in
# all. Assignment k's grade depends on its file and the files 1..k-1 alone (worker.private_copy
# copies no later one), so these runs are every case of "some files done, the rest stubs".
WALK = """
import itertools, json, sys
from dataclasses import asdict
from pathlib import Path
from framework.grading.worker import run_assignment
from framework.layout import COURSE_ASSIGNMENTS
base, solutions, stubs, runs = Path(sys.argv[1]), Path(sys.argv[2]), Path("assignments"), []
for k, name in enumerate(COURSE_ASSIGNMENTS):
    earlier = COURSE_ASSIGNMENTS[:k]
    for subset in itertools.chain.from_iterable(itertools.combinations(earlier, r) for r in range(k + 1)):
        folder = base / f"{k}-{len(runs)}" / "assignments"
        folder.mkdir(parents=True)
        for other in earlier:
            (folder / (other + ".glsl")).write_text(((stubs if other in subset else solutions) / (other + ".glsl")).read_text())
        (folder / (name + ".glsl")).write_text((stubs / (name + ".glsl")).read_text())
        tests, _ = run_assignment(name, folder)
        runs.append({"assignment": name, "stubs": list(subset), "tests": [asdict(t) for t in tests]})
print(json.dumps(runs))
"""


def test_no_stub_scores_a_point_whatever_earlier_files_are_done(student_release, tmp_path):
    from framework.grading.runner import mark_blocked, report
    from framework.grading.worker import TestResult
    from framework.layout import COURSE_ASSIGNMENTS
    run = subprocess.run([sys.executable, "-c", WALK, str(tmp_path), str(SOLUTIONS_DIR)], cwd=student_release,
                         capture_output=True, text=True, timeout=600, env={**os.environ, "PYTHONPATH": str(student_release)})
    assert run.returncode == 0, run.stderr[-3000:]
    runs = json.loads(run.stdout)
    assert len(runs) == 2 ** len(COURSE_ASSIGNMENTS) - 1
    # A stub fails its own tests in every case (checked here in the handout's order, so the
    # earlier stubs of a case are known to fail when its later one is graded): the failing
    # files of a case are at least its stubs, and blocking more can only take points away.
    scored = []
    for entry in runs:
        spec = load_spec(entry["assignment"]).public()
        graded = report(spec, [TestResult(**t) for t in entry["tests"]], 0.0, "")
        mark_blocked([graded], set(entry["stubs"]))
        if graded.score != 0 or all(t.status == "passed" for t in graded.tests):
            scored.append((entry["assignment"], entry["stubs"], graded.score))
    assert scored == []


def test_a_test_that_passes_beside_a_failing_earlier_file_is_blocked_too(student_release, tmp_path):
    """The textbook discriminant fails ray_sphere's far-camera test, and draws the terrain's
    scenes right: those pass, yet with a ray_sphere that fails its own tests they are blocked
    (no points), as a stub's would be."""
    folder = submission(tmp_path / "assignments", ["camera", "ray_sphere", "terrain"])
    naive = (folder / "ray_sphere.glsl").read_text().replace(
        "float discriminant = radius * radius - dot(closest, closest);",
        "float discriminant = b * b - (dot(origin, origin) - radius * radius);")
    assert naive != (folder / "ray_sphere.glsl").read_text()
    (folder / "ray_sphere.glsl").write_text(naive)
    graded = grade_in(student_release, folder, "terrain", tmp_path / "grade.json")
    scenes = [t for t in graded["tests"] if t["name"].startswith("scene:")]
    probes = [t for t in graded["tests"] if not t["name"].startswith("scene:")]
    assert scenes and all(t["status"] == "blocked" and t["blocked_by"] == "ray_sphere" for t in scenes)
    assert all("this test passes" in t["output"] and t["score"] == 0 for t in scenes)
    assert probes and all(t["status"] == "passed" for t in probes)
    assert graded["score"] == sum(t["max_score"] for t in probes)


def test_a_step_in_world_units_is_told_in_the_release_too(student_release, tmp_path):
    """The handout's reader who writes ds in world units: the first test that fails says the
    values are a constant factor off, by T, with the unit to fix."""
    folder = submission(tmp_path / "assignments", ["camera", "ray_sphere", "terrain", "scattering_slow"])
    text = (folder / "scattering_slow.glsl").read_text()
    assert text.count("    sum *= step / atmosphere_thickness();") == 1
    (folder / "scattering_slow.glsl").write_text(text.replace("    sum *= step / atmosphere_thickness();",
                                                              "    sum *= step;"))
    graded = grade_in(student_release, folder, "scattering_slow", tmp_path / "grade.json")
    first = next(t for t in sorted(graded["tests"], key=lambda t: int(t["number"].split(".")[1]))
                 if t["status"] != "passed")
    assert "A constant factor: every case is 0.25 times the expected value (4 times too small)" in first["output"]
    assert "The factor is T = 0.25" in first["output"] and "world units" in first["output"]
