"""The same honest upload gets the same score from `atmos grade` (the staff's repository,
course seed 0, the presets as they are), the student release (its stored cases and renders) and
the Gradescope archive (its own seed: other probe cases, scene tests drawn from the presets):
the reference solutions full marks everywhere, and a known mistake the same points on every test
the three share."""
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

from framework.grading.runner import grade_submission
from framework.grading.spec import load_spec
from framework.layout import PROJECT_DIR, SOLUTIONS_DIR


def mutant(assignment: str, name: str) -> str:
    corpus = tomllib.loads((PROJECT_DIR / "tests" / "corpus" / "mutants.toml").read_text())["mutant"]
    entry = next(m for m in corpus if (m["assignment"], m["name"]) == (assignment, name))
    text = (SOLUTIONS_DIR / f"{assignment}.glsl").read_text()
    for edit in entry["replace"]:
        text = text.replace(edit["old"], edit["new"])
    return text


# Terrain with Lambert's 1/pi left out, beside the solutions of the assignments before it.
UPLOAD = {"camera.glsl": (SOLUTIONS_DIR / "camera.glsl").read_text(),
          "ray_sphere.glsl": (SOLUTIONS_DIR / "ray_sphere.glsl").read_text(),
          "terrain.glsl": mutant("terrain", "no_pi")}


def release_scores(release: Path, folder: Path, report: Path) -> dict[str, float]:
    run = subprocess.run([sys.executable, "-m", "framework.cli", "grade", str(folder), "--assignment", "terrain",
                          "--json", str(report), "--no-leaderboard"], cwd=release, capture_output=True, text=True,
                         timeout=300, env={**os.environ, "PYTHONPATH": str(release)})
    assert report.is_file(), run.stdout + run.stderr
    return {t["name"]: t["score"] for t in json.loads(report.read_text())["assignments"][0]["tests"]}


def test_a_known_mistake_gets_the_same_score_from_atmos_grade_the_release_and_gradescope(
        tmp_path, student_release, autograder, course):
    folder = tmp_path / "assignments"
    folder.mkdir()
    for name, text in UPLOAD.items():
        (folder / name).write_text(text)
    local = {t.name: t.score for t in grade_submission(folder, ["terrain"], course=course).assignments[0].tests}
    spec = load_spec("terrain")
    assert 0 < sum(local.values()) < spec.max_score                 # a mistake that loses some points
    title = f"{spec.title}: "
    results = autograder.run({name: text.encode() for name, text in UPLOAD.items()})
    gradescope = {t["name"][len(title):]: t["score"] for t in results["tests"] if t["name"].startswith(title)}
    assert autograder.seed != 0 and gradescope == local
    public = {t.name for t in spec.public().tests}
    assert release_scores(student_release, folder, tmp_path / "grade.json") == {
        name: score for name, score in local.items() if name in public}


def test_the_solutions_get_full_marks_from_atmos_grade_and_gradescope(graded_solutions, autograded_solutions):
    assert graded_solutions.score == graded_solutions.max_score
    assert graded_solutions.bonus_score == graded_solutions.bonus_max_score
    lost = [t["name"] for t in autograded_solutions["tests"] if t["score"] < (t["max_score"] or 0)]
    assert lost == [] and autograded_solutions["score"] == graded_solutions.score + graded_solutions.bonus_score
