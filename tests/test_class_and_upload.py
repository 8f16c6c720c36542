"""Class grading, uploads and the Gradescope entry point against hostile or unusual input:
the worker's environment on a many-core machine, entries of a class folder that are not
submissions, students' ids, reruns, and odd zip members and file names."""
import csv
import dataclasses
import json
import os
import shutil
import warnings
import zipfile
from pathlib import Path

import pytest

from framework.course import class_grading, gradescope
from framework.course.submission_upload import SubmissionError, prepare
from framework.grading import runner
from framework.grading.course import Course
from framework.layout import SOLUTIONS_DIR

CAMERA = (SOLUTIONS_DIR / "camera.glsl").read_text()


def folder_of(path: Path, files: dict[str, str]) -> Path:
    path.mkdir(parents=True)
    for name, text in files.items():
        (path / name).write_text(text)
    return path


# -- the worker's threads ---------------------------------------------------------------------------

def test_the_workers_keep_two_llvmpipe_threads_on_a_many_core_container(tmp_path, monkeypatch):
    """A container granting 64 cores, with LP_NUM_THREADS set to them by its image: the
    workers of a submission's run and of the self-check still get llvmpipe's 2 threads."""
    seen = []

    def no_worker(command, env, *args):
        seen.append((env["LP_NUM_THREADS"], env["OPENBLAS_NUM_THREADS"]))
        return runner.WorkerExit(1, 0.0, 0, False, "")

    monkeypatch.setattr(gradescope, "available_cores", lambda: 64)
    monkeypatch.setenv("LP_NUM_THREADS", "64")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "64")
    monkeypatch.setattr(runner, "run_limited", no_worker)
    root = tmp_path / "autograder"
    folder_of(root / "submission", {"camera.glsl": CAMERA})
    assert gradescope.run(root) == 0
    assert json.loads((root / "results" / "results.json").read_text())["score"] == 0
    assert seen and set(seen) == {("2", "1")}
    seen.clear()
    assert gradescope.selfcheck() == 1          # no worker ran: the self-check fails, as it must
    assert seen and set(seen) == {("2", "1")}



def test_atmos_grade_keeps_two_llvmpipe_threads_whatever_the_environment_says(tmp_path, monkeypatch):
    """LP_NUM_THREADS=16 set by a user: the worker of `atmos grade` still gets 2, which its
    memory limit assumes."""
    seen = []

    def no_worker(command, env, *args):
        seen.append((env["LP_NUM_THREADS"], env["OPENBLAS_NUM_THREADS"]))
        return runner.WorkerExit(1, 0.0, 0, False, "")

    monkeypatch.setenv("LP_NUM_THREADS", "16")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "16")
    monkeypatch.setattr(runner, "run_limited", no_worker)
    runner.grade_submission(folder_of(tmp_path / "work", {"camera.glsl": CAMERA}), ["camera"],
                            course=Course.from_environment())
    assert seen == [("2", "1")]

# -- grade-class: what the class folder holds --------------------------------------------------------

def quick_worker(spec, submission, *args, **kwargs):
    """A stand-in for the worker process: full marks for the reference camera, 0 otherwise."""
    from framework.grading.worker import Status, TestResult
    path = submission / spec.file
    right = path.is_file() and path.read_text() == (SOLUTIONS_DIR / spec.file).read_text()
    tests = [TestResult(t.name, t.points if right else 0.0, t.points, Status.PASSED if right else Status.FAILED,
                        "", t.visibility) for t in spec.tests]
    return runner.report(spec, tests, 0.0, "")


def grade_camera(root: Path, out: Path):
    return class_grading.grade_class(root, out, assignments=["camera"], leaderboard=False, progress=False,
                                     html=False, course=Course.from_environment())


def class_rows(out: Path) -> dict[str, dict]:
    return {r["student"]: r for r in csv.DictReader((out / "class.csv").open(encoding="utf-8"))}


def test_a_class_graded_before_is_graded_again_under_another_course_seed(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "run_worker", quick_worker)
    root, out = tmp_path / "class", tmp_path / "out"
    folder_of(root / "alice", {"camera.glsl": CAMERA})
    course = Course.from_environment()
    options = {"assignments": ["camera"], "leaderboard": False, "progress": False, "html": False}
    assert class_grading.grade_class(root, out, course=course, **options).graded == 1
    assert class_grading.grade_class(root, out, course=course, **options).skipped == 1
    again = class_grading.grade_class(root, out, course=dataclasses.replace(course, seed=7), **options)
    assert (again.graded, again.skipped) == (1, 0)


def test_every_entry_of_the_class_folder_is_graded_or_listed_with_why(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "run_worker", quick_worker)
    root = tmp_path / "class"
    folder_of(root / "alice", {"camera.glsl": CAMERA})
    folder_of(root / "_dave", {"camera.glsl": CAMERA})              # a student whose name starts with _
    (root / "frank.glsl").write_text(CAMERA)                         # one file uploaded alone
    (root / "erin.tar.gz").write_bytes(b"\x1f\x8b not read")
    (root / "notes.txt").write_text("staff notes")
    (root / ".DS_Store").write_bytes(b"\0")
    (root / "__MACOSX").mkdir()
    (root / "solutions_link").symlink_to(SOLUTIONS_DIR)
    report = grade_camera(root, tmp_path / "out")
    rows = class_rows(tmp_path / "out")
    assert list(rows) == ["_dave", "alice", "frank"]
    assert (rows["_dave"]["status"], float(rows["_dave"]["camera"])) == ("graded", 100.0)
    assert (rows["frank"]["status"], float(rows["frank"]["camera"])) == ("graded", 100.0)
    assert (report.students, report.graded, report.failed) == (3, 3, 0)
    skipped = {line.split(":", 1)[0]: line for line in report.not_submissions}
    assert set(skipped) == {".DS_Store", "__MACOSX/", "erin.tar.gz", "notes.txt", "solutions_link"}
    assert "only folders, .zip and .glsl files are read" in skipped["erin.tar.gz"]
    assert "symbolic link" in skipped["solutions_link"]
    assert "5 other entries of the folder are not submissions" in report.describe()
    summary = (tmp_path / "out" / "summary.md").read_text()
    assert "## Not submissions: 5 entries of the class folder skipped" in summary
    assert all(f"- {line}" in summary for line in report.not_submissions)


def test_a_lone_glsl_file_is_the_assignment_whose_functions_it_defines(tmp_path, monkeypatch):
    """The README: one .glsl file per student, named by the student's id. It is graded as the
    one assignment whose stub's functions it defines; one that defines those of no assignment,
    or of two, is not graded, and the message says how to hand the files in instead."""
    monkeypatch.setattr(runner, "run_worker", quick_worker)
    root = tmp_path / "class"
    root.mkdir()
    (root / "frank.glsl").write_text(CAMERA)
    (root / "gina.glsl").write_text("float camera_rays(vec2 pixel) { return 0.0; }\n")
    (root / "hal.glsl").write_text(CAMERA + "\nvec2 ray_sphere(vec3 o, vec3 d, float r) { return vec2(-1.0); }\n")
    class_grading.grade_class(root, tmp_path / "out", assignments=["camera", "ray_sphere"], leaderboard=False,
                              progress=False, html=False, course=Course.from_environment())
    rows = class_rows(tmp_path / "out")
    assert (rows["frank"]["status"], float(rows["frank"]["camera"])) == ("graded", 100.0)
    assert float(rows["frank"]["ray_sphere"]) == 0.0
    frank = json.loads((tmp_path / "out" / "students" / "frank" / "grade.json").read_text())
    assert "frank.glsl graded as camera.glsl (it defines camera_ray)" in frank["notes"]
    fix = "put the student's files, named as the assignments' (camera.glsl, ...), in a folder"
    assert rows["gina"]["status"] == "malformed"
    assert "gina.glsl: a lone .glsl file is graded as the assignment whose functions it defines, and it " \
           "defines the functions of no assignment's stub" in rows["gina"]["problems"]
    assert f"{fix} gina/ or a .zip" in rows["gina"]["problems"]
    assert rows["hal"]["status"] == "malformed"
    assert "defines the functions of camera.glsl and of ray_sphere.glsl" in rows["hal"]["problems"]
    assert f"{fix} hal/ or a .zip" in rows["hal"]["problems"]


def test_the_most_common_failing_tests_count_only_real_attempts(tmp_path):
    """A stub and a missing file fail every test and tell the staff nothing about the tests:
    the ranking counts the students who tried (and says so)."""
    from framework.course.summary import attempted, summarise
    from framework.grading.runner import NOT_STARTED

    def entry(name, problem="", output=""):
        return {"assignment": name, "title": name, "file": f"{name}.glsl", "score": 0.0, "max_score": 10.0,
                "problem": problem, "tests": [{"name": "t1", "status": "failed", "score": 0.0, "max_score": 10.0,
                                               "output": output}]}
    tried = entry("camera", output="pixel (3, 4): expected 0.5, got 0.7")
    stub = entry("camera", problem=f"{NOT_STARTED}: camera.glsl is still the stub")
    missing = entry("camera", output="assignments/camera.glsl is missing from the submission")
    elsewhere = entry("scattering_lut", output="assignments/ray_sphere.glsl is missing from the submission")
    assert attempted(tried) and attempted(elsewhere)
    assert not attempted(stub) and not attempted(missing)
    grades = [{"student": s, "status": "graded", "assignments": [a]}
              for s, a in (("ann", tried), ("bo", stub), ("cy", missing), ("di", dict(tried)))]
    stats, failing, _ = summarise(grades)
    assert stats[0].scores == [0.0] * 4                      # every student's score counts
    assert [(t.test, t.failed, t.students) for t in failing] == [("t1", 2, 2)]


def test_the_class_summary_page_has_a_bonus_column_and_totals_on_one_line(tmp_path):
    from framework.course.summary import html_summary

    def grade(student, *entries):
        return {"student": student, "status": "graded", "max_score": 600.0,
                "assignments": [{"assignment": n, "score": score, "max_score": most, "bonus": n == "skyview",
                                 "tests": []} for n, score, most in entries]}
    page = html_summary([grade("ann", ("camera", 100.0, 100.0), ("skyview", 21.0, 50.0)),
                         grade("bo", ("camera", 40.0, 100.0))])
    assert "<th>total</th><th>bonus</th><th>blocked</th>" in page
    assert "<td class='n'>100 / 600</td><td class='n'>21 / 50</td>" in page
    assert "<td class='n'>40 / 600</td><td></td>" in page
    assert ".n { white-space: nowrap" in page
    assert "<th>bonus</th>" not in html_summary([grade("bo", ("camera", 40.0, 100.0))])


def test_ids_never_take_another_students_name_whatever_the_order(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "run_worker", quick_worker)
    stub = "vec3 camera_ray(vec2 pixel) { return vec3(0.0); }\n"
    root = tmp_path / "class"
    folder_of(root / "gina smith", {"camera.glsl": CAMERA})          # sorts before gina_smith
    folder_of(root / "gina_smith", {"camera.glsl": stub})
    folder_of(root / "gina_smith-2", {"camera.glsl": stub})
    folder_of(root / "alice", {"camera.glsl": CAMERA})
    (root / "alice.zip").write_bytes(b"")                            # the same student twice
    report = grade_camera(root, tmp_path / "out")
    rows = class_rows(tmp_path / "out")
    # "gina smith" is not a safe id: made safe, with the first 6 hex digits of sha256(b"gina smith").
    assert set(rows) == {"gina_smith", "gina_smith-2", "gina_smith-1e50ce", "alice"}
    assert float(rows["gina_smith-1e50ce"]["camera"]) == 100.0 and rows["gina_smith-1e50ce"]["source"].endswith("gina smith")
    assert float(rows["gina_smith"]["camera"]) == 0.0 and rows["gina_smith"]["source"].endswith("gina_smith")
    assert rows["alice"]["status"] == "conflict" and "alice/, alice.zip" in rows["alice"]["problems"]
    assert report.failed == 1
    # Without the real gina_smith, "gina smith" keeps its id.
    shutil.rmtree(root / "gina_smith")
    grade_camera(root, tmp_path / "out2")
    assert "gina_smith-1e50ce" in class_rows(tmp_path / "out2")


def test_a_rerun_lists_exactly_the_submissions_of_the_folder(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "run_worker", quick_worker)
    root, out = tmp_path / "class", tmp_path / "out"
    folder_of(root / "alice", {"camera.glsl": CAMERA})
    folder_of(root / "bob", {"camera.glsl": CAMERA})
    grade_camera(root, out)
    assert list(class_rows(out)) == ["alice", "bob"]
    shutil.rmtree(root / "bob")
    again = grade_camera(root, out)
    assert list(class_rows(out)) == ["alice"]
    assert (again.students, again.graded, again.skipped) == (1, 0, 1)
    assert not (out / "students" / "bob").exists()
    assert json.loads((out / "removed" / "bob" / "grade.json").read_text())["student"] == "bob"
    assert again.removed == ["bob: no longer in the class folder; its earlier report is now in removed/bob/"]
    summary = (out / "summary.md").read_text()
    assert "- bob: no longer in the class folder" in summary and "1 submissions" in summary


# -- uploads ---------------------------------------------------------------------------------------

def zip_of(path: Path, members: list[tuple[str, bytes]]) -> Path:
    with warnings.catch_warnings(), zipfile.ZipFile(path, "w") as zf:
        warnings.simplefilter("ignore")         # zipfile warns of a duplicate name, as it should
        for name, data in members:
            zf.writestr(name, data)
    return path


def test_a_zip_with_a_name_twice_grades_the_later_entry(tmp_path):
    upload = zip_of(tmp_path / "upload.zip", [("camera.glsl", b"\xff stale first copy"), ("camera.glsl", CAMERA.encode())])
    prepared = prepare(upload, tmp_path / "work")
    assert (prepared.folder / "camera.glsl").read_text() == CAMERA
    assert "upload.zip: 'camera.glsl' is in the archive twice: the later entry is graded, the earlier one skipped" \
        in prepared.notes


def test_what_an_upload_holds_besides_the_assignments_is_named(tmp_path):
    inner = zip_of(tmp_path / "inner.zip", [("scattering_lut.glsl", b"float x;")]).read_bytes()
    upload = zip_of(tmp_path / "upload.zip", [("camera.glsl", CAMERA.encode()), ("inner.zip", inner),
                                               ("shadow_split.glsl/", b""), ("<b>x</b>\u202e.glsl", b"x"),
                                               ("figures/skyview_table.png", b"\x89PNG\r\n\x1a\n\0\0")])
    notes = prepare(upload, tmp_path / "work").notes
    assert "inner.zip: a zip inside the upload is not opened; put its files in the upload itself" in notes
    assert "shadow_split.glsl/ is a folder, not a file: not graded" in notes
    assert "not assignment files, not graded: <b>x</b>\\u202e.glsl" in notes
    assert not any("png" in note for note in notes)              # a picture is not a misnamed assignment


def test_a_folder_too_deep_is_named_not_called_empty(tmp_path):
    folder_of(tmp_path / "upload" / "a" / "b" / "c" / "d" / "e", {"camera.glsl": CAMERA, "terrain.glsl": "x"})
    with pytest.raises(SubmissionError) as error:
        prepare(tmp_path / "upload", tmp_path / "work")
    assert "camera.glsl and 1 more are 5 folders deep (in a/b/c/d/e)" in str(error.value)
    assert "holds no files" not in str(error.value)


def test_odd_file_names_are_shown_escaped_on_one_line(tmp_path, monkeypatch):
    from framework.course.submission_upload import misnamed
    upload = folder_of(tmp_path / "upload", {"camera.glsl": CAMERA, "odd\nname.glsl": "x", "sky.png": "x",
                                             "camera.glsl ": ""})
    (upload / os.fsdecode(b"camra \xff.glsl")).write_text("x")        # a name that is not UTF-8
    notes = prepare(upload, tmp_path / "work").notes
    assert notes == ["not assignment files, not graded: 'camera.glsl ' (did you mean camera.glsl?), camra \\xff.glsl (did you mean camera.glsl?), odd\\nname.glsl"]
    local = folder_of(tmp_path / "local", {"odd\nname.glsl": "x", "camera.png": "x"})
    (local / os.fsdecode(b"camra \xff.glsl")).write_text("x")
    assert misnamed(local) == ["camra \\xff.glsl is not graded: did you mean camera.glsl? (rename it)"]
    # Through the Gradescope entry point, results.json is valid UTF-8 with no lone surrogate.
    monkeypatch.setattr(runner, "run_worker", quick_worker)
    root = tmp_path / "autograder"
    (root / "submission").parent.mkdir()
    os.rename(upload, root / "submission")
    assert gradescope.run(root) == 0
    text = (root / "results" / "results.json").read_bytes().decode("utf-8")
    assert "\\udcff" not in text and "camra \\\\xff.glsl" in text


def test_atmos_grade_grades_every_assignment_named(tmp_path, monkeypatch, capsys):
    from framework import cli
    graded = []

    def worker(spec, *args, **kwargs):
        graded.append(spec.assignment)
        return quick_worker(spec, *args, **kwargs)

    monkeypatch.setattr(runner, "run_worker", worker)
    folder = folder_of(tmp_path / "mine", {"camera.glsl": CAMERA, "ray_sphere.glsl": "x"})
    assert cli.main(["grade", str(folder), "--assignment", "camera", "--assignment", "ray_sphere",
                     "--no-leaderboard"]) == 0
    assert sorted(graded) == ["camera", "ray_sphere"]
