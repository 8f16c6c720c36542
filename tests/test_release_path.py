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
from framework.grading.course import Course
from framework.grading.worker import run_assignment
from framework.layout import COURSE_ASSIGNMENTS
base, solutions, stubs, runs = Path(sys.argv[1]), Path(sys.argv[2]), Path("assignments"), []
course = Course.from_environment()
for k, name in enumerate(COURSE_ASSIGNMENTS):
    earlier = COURSE_ASSIGNMENTS[:k]
    for subset in itertools.chain.from_iterable(itertools.combinations(earlier, r) for r in range(k + 1)):
        folder = base / f"{k}-{len(runs)}" / "assignments"
        folder.mkdir(parents=True)
        for other in earlier:
            (folder / (other + ".glsl")).write_text(((stubs if other in subset else solutions) / (other + ".glsl")).read_text())
        (folder / (name + ".glsl")).write_text((stubs / (name + ".glsl")).read_text())
        tests, _ = run_assignment(name, folder, course=course)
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



# The bonus assignments build on course files and on the bonus files before them (worker.
# private_copy copies every file earlier in the handout). Each bonus file is graded, as the
# solution, beside all earlier files solved and beside each earlier file alone broken (a call
# to a function that exists nowhere put in every function body): a test that compiles and
# passes with the broken copy runs none of that file's code, so the file cannot change it.
# Then each bonus file, as the stub and as the solution, is graded beside each earlier file
# alone as its stub, for the files whose break fails a test (the others cannot matter), and
# as the stub beside none. Singletons suffice: a further stub only blocks more tests.
BONUS_WALK = """
import json, re, sys
from dataclasses import asdict
from pathlib import Path
from framework.grading.course import Course
from framework.grading.spec import load_spec
from framework.grading.worker import run_assignment, student_file
from framework.layout import ASSIGNMENTS, BONUS_ASSIGNMENTS
base, solutions, stubs, runs = Path(sys.argv[1]), Path(sys.argv[2]), Path("assignments"), []
course = Course.from_environment()
def broken(text):
    return re.sub(r"\\)\\s*\\{", ") { no_such_function_anywhere();", text)
def grade(name, own, other=None, as_=None):
    folder = base / str(len(runs)) / "assignments"
    folder.mkdir(parents=True)
    for each in ASSIGNMENTS[:ASSIGNMENTS.index(name)]:
        text = (solutions / (each + ".glsl")).read_text()
        if each == other:
            text = (stubs / (each + ".glsl")).read_text() if as_ == "stub" else broken(text)
        (folder / (each + ".glsl")).write_text(text)
    (folder / (name + ".glsl")).write_text(((stubs if own == "stub" else solutions) / (name + ".glsl")).read_text())
    if as_ == "broken":     # graded as written, not replaced by the stub as an unreadable file is
        assert student_file(load_spec(other), folder, course)[0] is not None, other
    tests, _ = run_assignment(name, folder, course=course)
    runs.append({"assignment": name, "own": own, "other": other, "as": as_, "tests": [asdict(t) for t in tests]})
    return tests
for name in BONUS_ASSIGNMENTS:
    grade(name, "solution")
    grade(name, "stub")
    for other in ASSIGNMENTS[:ASSIGNMENTS.index(name)]:
        if any(t.status != "passed" for t in grade(name, "solution", other, "broken")):
            grade(name, "stub", other, "stub")
            grade(name, "solution", other, "stub")
print(json.dumps(runs))
"""


@pytest.fixture(scope="module")
def bonus_walk(student_release, tmp_path_factory) -> list[dict]:
    run = subprocess.run([sys.executable, "-c", BONUS_WALK, str(tmp_path_factory.mktemp("bonus_walk")),
                          str(SOLUTIONS_DIR)], cwd=student_release, capture_output=True, text=True, timeout=600,
                         env={**os.environ, "PYTHONPATH": str(student_release)})
    assert run.returncode == 0, run.stderr[-3000:]
    return json.loads(run.stdout)


def graded_beside(entry: dict):
    """A walk's run graded as the runner grades it: the earlier stub, which fails its own tests
    (the course walk above and the bonus stubs' own runs show every stub does), blocks what ran it."""
    from framework.grading.runner import mark_blocked, report
    from framework.grading.worker import TestResult
    graded = report(load_spec(entry["assignment"]).public(), [TestResult(**t) for t in entry["tests"]], 0.0, "")
    mark_blocked([graded], {entry["other"]} if entry["as"] == "stub" else set())
    return graded


def runs_of(walk: list[dict], own: str, as_: str | None) -> dict[tuple[str, str | None], dict]:
    return {(e["assignment"], e["other"]): e for e in walk if e["own"] == own and e["as"] == as_}


def test_the_bonus_walk_grades_each_bonus_beside_each_earlier_file_its_tests_run(bonus_walk):
    """Which earlier files a bonus's tests run, as the breaks show: ray_sphere and the slow
    integral for the split's and the closed form's probes (the split too for the closed form's),
    the LUT too for the sky view's, the camera for the scenes and the terrain where a scene
    shows ground (the split's one scene, twilight, shows none); a stub beside each of them is
    graded, as stub and solution."""
    from framework.layout import BONUS_ASSIGNMENTS
    broken = runs_of(bonus_walk, "solution", "broken")
    assert set(broken) == {(name, other) for name in BONUS_ASSIGNMENTS for other in ASSIGNMENTS[:ASSIGNMENTS.index(name)]}
    run = {key for key, e in broken.items() if any(t["status"] != "passed" for t in e["tests"])}
    scenes = ("camera", "terrain")
    assert run == ({("shadow_split", o) for o in ("ray_sphere", "scattering_slow", "camera")}
                   | {("closed_form_all", o) for o in ("ray_sphere", "scattering_slow", "shadow_split", *scenes)}
                   | {("skyview", o) for o in ("ray_sphere", "scattering_slow", "scattering_lut", *scenes)})
    assert set(runs_of(bonus_walk, "stub", "stub")) == run == set(runs_of(bonus_walk, "solution", "stub"))
    assert set(runs_of(bonus_walk, "stub", None)) == set(runs_of(bonus_walk, "solution", None)) == {
        (name, None) for name in BONUS_ASSIGNMENTS}


def test_no_bonus_stub_scores_a_point_alone_or_beside_an_earlier_stub(bonus_walk):
    stubs = list(runs_of(bonus_walk, "stub", None).values()) + list(runs_of(bonus_walk, "stub", "stub").values())
    scored = [(e["assignment"], e["other"], graded_beside(e).score) for e in stubs]
    assert len(scored) == 3 + 13 and [s for s in scored if s[2] != 0] == []
    assert all(t["status"] == "failed" for e in runs_of(bonus_walk, "stub", None).values() for t in e["tests"])


def test_the_bonus_solutions_score_in_full_beside_solved_earlier_files(bonus_walk):
    for (name, _), e in runs_of(bonus_walk, "solution", None).items():
        assert graded_beside(e).score == load_spec(name).public().max_score, name


def test_a_bonus_test_scores_beside_an_earlier_stub_only_if_it_does_not_run_that_file(bonus_walk):
    """A bonus solution beside one earlier stub keeps a test's points only where the same test
    passes with that file broken (its program runs none of that file's code); every test that
    records using the file (worker's `uses`, what the runner blocks on) fails with it broken
    but one: twilight's scene includes the terrain's file and draws no ground."""
    broken = runs_of(bonus_walk, "solution", "broken")
    passes_broken = {key: {t["name"] for t in e["tests"] if t["status"] == "passed"} for key, e in broken.items()}
    beside_stub = runs_of(bonus_walk, "solution", "stub")
    kept = [(name, other, t.name) for (name, other), e in beside_stub.items() for t in graded_beside(e).tests
            if t.score > 0 and t.name not in passes_broken[name, other]]
    assert len(beside_stub) == 13 and kept == []
    unused = [(name, other, t["name"]) for (name, other), e in broken.items() for t in e["tests"]
              if other in t["uses"] and t["status"] == "passed"]
    assert sorted(unused) == [("closed_form_all", "terrain", "scene: twilight"), ("shadow_split", "terrain", "scene: twilight")]
