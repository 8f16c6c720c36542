"""Running a course: the student release, the Gradescope autograder, uploads, a whole class."""
import csv
import io
import json
import tomllib
import os
import shutil
import stat
import subprocess
import sys
import warnings
import zipfile
from pathlib import Path

import pytest

from framework.course import class_grading, gradescope, release, submission_upload
from framework.course.submission_upload import SubmissionError, prepare, safe_extract
from framework.grading import runner
from framework.grading.expected import verify
from framework.grading.leaderboard import entries
from framework.grading.spec import PUBLIC_VISIBILITIES, SPEC_DIR, load_spec, load_specs
from framework.layout import ASSIGNMENTS, BONUS_ASSIGNMENTS, SOLUTIONS_DIR
from framework.stubs import expected_stubs

ENDLESS_CAMERA = (SOLUTIONS_DIR / "camera.glsl").read_text().replace(
    "    float aspect = resolution.x / resolution.y;",
    "    float x = pixel.x;\n    while (x < 2.0) {\n"
    + ("        " + "x = fract(sin(x * 12.9898) * 43758.5453); " * 8 + "\n") * 32
    + "    }\n    float aspect = resolution.x / resolution.y + x;")
CORPUS = Path(__file__).parent / "corpus"
BROKEN_CAMERA = (SOLUTIONS_DIR / "camera.glsl").read_text().replace(
    "float aspect = resolution.x / resolution.y;", "float aspect = resolution.x / resolution.y")


def folder_of(path: Path, files: dict[str, str]) -> Path:
    path.mkdir(parents=True)
    for name, text in files.items():
        (path / name).write_text(text)
    return path


def solutions() -> dict[str, str]:
    return {p.name: p.read_text() for p in SOLUTIONS_DIR.glob("*.glsl")}


def atmos_in(folder: Path, *args: str, env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    """`atmos ARGS` run the way a student runs it in `folder` (its own framework, its cwd)."""
    return subprocess.run([sys.executable, "-m", "framework.cli", *args], cwd=folder, capture_output=True,
                          text=True, timeout=timeout,
                          env={**os.environ, "PYTHONPATH": str(folder), **(env or {})})


def scores(grade: dict) -> dict[str, float]:
    return {a["assignment"]: a["score"] for a in grade["assignments"]}


# -- the student release -----------------------------------------------------------------------

def test_public_specs_keep_only_public_tests_and_the_rest_of_the_file():
    for name in ASSIGNMENTS:
        text = (SPEC_DIR / f"{name}.toml").read_text()
        public = release.public_spec_text(text)
        assert "after_due_date" not in public
        assert public.splitlines()[0] == text.splitlines()[0]          # the header comment stays
        spec = load_spec(name)
        assert ("[leaderboard]" in public) == (spec.leaderboard is not None)
        assert all(t.visibility in PUBLIC_VISIBILITIES for t in spec.public().tests)
        assert len(spec.public().tests) < len(spec.tests)


def test_the_leak_check_finds_solution_lines(tmp_path):
    secret = release.secret_lines()
    assert len(secret) > 40
    assert "return vec2(-1.0);" not in secret and "}" not in secret     # the stub has these
    line = next(s for s in sorted(secret) if "discriminant" in s)
    folder_of(tmp_path / "leaky", {"notes.md": f"try this:\n    {line}\n", "blob": "\0binary"})
    problems = release.check_release(tmp_path / "leaky")
    assert any("notes.md contains a line of a solution" in p for p in problems)
    assert any("blob is not source text" in p for p in problems)


def test_release_ships_no_solution_and_grades_without_one(student_release_summary, tmp_path, course):
    summary = student_release_summary
    out = summary.folder
    assert summary.public["camera"][1] < 100 and summary.hidden["camera"][0] >= 1
    # What ships, and what does not.
    assert not (out / "solutions").exists()
    assert sorted(p.name for p in (out / "tests").iterdir()) == ["test_release_smoke.py"]
    assert not list(out.rglob("*.pyc")) and not list(out.rglob("__pycache__"))
    assert release.check_release(out) == []
    assert verify(out / "framework" / "grading" / "expected") == []
    for name in ASSIGNMENTS:
        assert (out / "assignments" / f"{name}.glsl").read_text() == expected_stubs()[f"{name}.glsl"]
        shipped = load_spec(name, out / "framework" / "grading" / "specs")
        assert shipped == load_spec(name).public()
    with pytest.raises(release.ReleaseError, match="not empty"):
        release.make_release(out, course=course)

    # In the release, without solutions/: the solutions score full marks (the stubs score 0:
    # the release's own smoke test below grades them).
    submission = folder_of(tmp_path / "mine" / "assignments", solutions())
    graded = atmos_in(out, "grade", str(submission), "--json", str(tmp_path / "solutions.json"), "--no-leaderboard")
    assert graded.returncode == 0, graded.stderr
    grade = json.loads((tmp_path / "solutions.json").read_text())
    assert scores(grade) == {name: load_spec(name).public().max_score for name in ASSIGNMENTS}
    # The leaderboard measures in the release too (one method is enough to show it).
    board = atmos_in(out, "grade", str(submission), "--assignment", "scattering_closed_form")
    assert board.returncode == 0 and "leaderboard (sunset" in board.stdout, board.stdout + board.stderr

    # Without the solutions a test runs the student's own files for the earlier assignments:
    # the camera alone reaches full marks, and a test needing a broken earlier file is blocked.
    partial = folder_of(tmp_path / "partial" / "assignments",
                        {**expected_stubs(), "camera.glsl": solutions()["camera.glsl"],
                         "ray_sphere.glsl": solutions()["ray_sphere.glsl"].replace("float b = dot(", "float b = dott("),
                         "scattering_slow.glsl": solutions()["scattering_slow.glsl"]})
    atmos_in(out, "grade", str(partial), "--json", str(tmp_path / "partial.json"), "--no-leaderboard")
    grade = json.loads((tmp_path / "partial.json").read_text())
    note = next(n for n in grade["notes"] if "stored expected data of this release" in n)
    assert len(note) <= 200 and "How the local grade works" in note       # brief; the README says the rest
    by_name = {a["assignment"]: a for a in grade["assignments"]}
    assert by_name["camera"]["score"] == load_spec("camera").public().max_score
    slow = by_name["scattering_slow"]["tests"][3]
    assert slow["status"] == "blocked" and slow["blocked_by"] == "ray_sphere", slow
    assert "The error is in assignments/ray_sphere.glsl, another assignment's file" in slow["output"], slow

    # The release's own tests pass there (the README's test command).
    tests = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd=out,
                           capture_output=True, text=True, timeout=300,
                           env={**os.environ, "PYTHONPATH": str(out)})
    assert tests.returncode == 0, tests.stdout + tests.stderr
    assert "4 passed" in tests.stdout

    # Expected data rendered by llvmpipe holds on another driver (Mesa's softpipe: other
    # arithmetic, other transcendental functions).
    soft = atmos_in(out, "grade", str(submission), "--assignment", "camera", "--json", str(tmp_path / "soft.json"),
                    env={"GALLIUM_DRIVER": "softpipe"})
    grade = json.loads((tmp_path / "soft.json").read_text())
    if "could not start" in grade["assignments"][0]["problem"] + grade["assignments"][0]["tests"][0]["output"]:
        pytest.skip("no softpipe driver here")
    assert scores(grade) == {"camera": load_spec("camera").public().max_score}, soft.stdout


# -- uploads -----------------------------------------------------------------------------------

def make_zip(path: Path, members: list[tuple[str, bytes, int | None]]) -> Path:
    """A zip with exactly these (name, data, unix mode or None) members, written by hand."""
    with zipfile.ZipFile(path, "w") as zf, warnings.catch_warnings():
        warnings.simplefilter("ignore")            # duplicate names are on purpose
        for name, data, mode in members:
            info = zipfile.ZipInfo(name)
            if mode is not None:
                info.external_attr = mode << 16
            zf.writestr(info, data)
    return path


def test_malicious_zips_write_nothing_outside_their_folder(tmp_path):
    camera = solutions()["camera.glsl"].encode()
    archive = make_zip(tmp_path / "evil.zip", [
        ("../evil.txt", b"escaped", None),
        ("assignments/../../evil2.txt", b"escaped", None),
        ("/tmp/absolute_evil.txt", b"escaped", None),
        ("C:\\evil3.txt", b"escaped", None),
        ("..\\evil4.txt", b"escaped", None),
        ("assignments/link", b"/etc", stat.S_IFLNK | 0o777),
        ("assignments/link/passwd_copy", b"through the link", None),
        ("assignments/camera.glsl", b"a stale first copy", None),
        ("assignments/camera.glsl", camera, stat.S_IFREG | 0o644),       # the later entry is graded
        ("assignments/fifo", b"", stat.S_IFIFO | 0o644),
        ("__MACOSX/assignments/._camera.glsl", b"metadata", None),
        ("assignments/bomb.bin", bytes(submission_upload.MAX_MEMBER_BYTES + 1), None),
    ])
    dest = tmp_path / "box" / "out"
    before = sorted(p.name for p in tmp_path.iterdir())
    notes = safe_extract(archive, dest)
    assert sorted(p.name for p in tmp_path.iterdir()) == before + ["box"] or \
        sorted(p.name for p in tmp_path.iterdir()) == sorted(before + ["box"])
    assert sorted(p.name for p in (tmp_path / "box").iterdir()) == ["out"]
    assert not Path("/tmp/absolute_evil.txt").exists()
    written = sorted(p.relative_to(dest).as_posix() for p in dest.rglob("*"))
    assert written == ["assignments", "assignments/camera.glsl", "assignments/link",
                       "assignments/link/passwd_copy"]
    assert (dest / "assignments" / "link").is_dir() and not (dest / "assignments" / "link").is_symlink()
    assert (dest / "assignments" / "camera.glsl").read_bytes() == camera
    joined = "\n".join(notes)
    for name, why in [("../evil.txt", "'..'"), ("assignments/../../evil2.txt", "'..'"),
                      ("/tmp/absolute_evil.txt", "absolute"), ("C:\\\\evil3.txt", "absolute"),
                      ("..\\\\evil4.txt", "'..'"), ("assignments/link", "symbolic link"),
                      ("assignments/camera.glsl", "twice: the later entry is graded"), ("assignments/fifo", "not a regular file"),
                      ("assignments/bomb.bin", "larger than")]:
        assert any(f"'{name}'" in note and why in note for note in notes), (name, joined)
    assert "MACOSX" not in joined


def test_uploads_as_files_a_folder_or_a_zip(tmp_path):
    files = solutions()
    # Files at the top level, as Gradescope stores loose uploads.
    loose = folder_of(tmp_path / "loose", {"camera.glsl": files["camera.glsl"], "notes.txt": "hi"})
    prepared = prepare(loose, tmp_path / "w1")
    assert prepared.found == ["camera.glsl"] and prepared.folder.name == "assignments"
    # A zip with the files inside one folder, uploaded alone or inside the submission folder.
    archive = make_zip(tmp_path / "upload.zip", [(f"my-work/assignments/{n}", t.encode(), None)
                                                for n, t in files.items()])
    assert sorted(prepare(archive, tmp_path / "w2").found) == sorted(files)
    nested = tmp_path / "submission"
    nested.mkdir()
    shutil.copy(archive, nested / "upload.zip")
    assert sorted(prepare(nested, tmp_path / "w3").found) == sorted(files)
    # A zip with the files at its top level, and one file uploaded alone.
    top = make_zip(tmp_path / "top.zip", [("terrain.glsl", files["terrain.glsl"].encode(), None)])
    assert prepare(top, tmp_path / "w4").found == ["terrain.glsl"]
    single = folder_of(tmp_path / "one", {"ray_sphere.glsl": files["ray_sphere.glsl"]}) / "ray_sphere.glsl"
    assert prepare(single, tmp_path / "w5").found == ["ray_sphere.glsl"]
    # A link in place of a file is named, and nothing is read through it.
    linked = folder_of(tmp_path / "linked", {"terrain.glsl": files["terrain.glsl"]})
    os.symlink("/etc/passwd", linked / "camera.glsl")
    prepared = prepare(linked, tmp_path / "w6")
    assert prepared.found == ["terrain.glsl"] and any("symbolic link" in n for n in prepared.notes)
    # Nothing gradable, and a .zip that is not one.
    with pytest.raises(SubmissionError, match="no assignment files found"):
        prepare(folder_of(tmp_path / "empty", {"README.md": "x"}), tmp_path / "w7")
    (tmp_path / "fake.zip").write_text("not a zip")
    with pytest.raises(SubmissionError, match="not a readable zip"):
        prepare(tmp_path / "fake.zip", tmp_path / "w8")


# -- Gradescope -----------------------------------------------------------------------------------

def zipped(members: dict[str, str]) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        for name, text in members.items():
            zf.writestr(name, text)
    return buffer.getvalue()


def test_the_autograder_archive_holds_what_gradescope_runs(autograder):
    with zipfile.ZipFile(autograder.archive) as zf:
        names = zf.namelist()
        assert json.loads(zf.read(gradescope.CONFIG_NAME))["probe_seed"] == autograder.seed
    assert names[:2] == ["setup.sh", "run_autograder"]
    assert "solutions/ray_sphere.glsl" in names and "framework/grading/specs/camera.toml" in names
    assert not any(n.startswith("tests/") or "__pycache__" in n for n in names)
    setup = (gradescope.FILES_DIR / "setup.sh").read_text()
    assert subprocess.run(["bash", "-n", str(gradescope.FILES_DIR / "setup.sh")]).returncode == 0
    for needed in ("libegl1 libegl-mesa0 libgl1-mesa-dri python3-venv python3-pip", "python3.11",
                   "-m venv", "pip install --quiet -e", "framework.course.gradescope selfcheck", "set -euo pipefail"):
        assert needed in setup, needed
    assert os.access(autograder.root / "run_autograder", os.X_OK)


def test_the_autograder_gives_the_solutions_full_marks_and_extra_credit(autograded_solutions):
    results = autograded_solutions
    specs = load_specs()
    hidden = {(s.title, t.name) for s in specs.values() for t in s.tests if t.visibility != "visible"}
    # The bonus assignments' points are Gradescope's extra credit: scored, with a max_score of 0.
    bonus = [t for t in results["tests"] if "(extra credit" in t["name"]]
    assert bonus and all(t["max_score"] == 0 and t["score"] > 0 for t in bonus)
    assert sum(t["max_score"] for t in results["tests"]) == 600
    assert results["score"] == 600 + sum(t["score"] for t in bonus)
    assert all(t["status"] == "passed" for t in results["tests"])
    assert len(results["tests"]) == sum(len(s.tests) for s in specs.values())
    named = {t["name"].split(" (extra credit", 1)[0] for t in results["tests"] if t["visibility"] != "visible"}
    assert {tuple(name.split(": ", 1)) for name in named} == hidden
    assert 0 < results["execution_time"] < 600
    board = results["leaderboard"]
    assert [e["name"] for e in board] == [f"{specs[a].title}: {kind}" for a in
                                          ("scattering_slow", "scattering_lut", "scattering_closed_form")
                                          for kind in ("error (%)", "frame time (ms)")]
    for entry in board:
        assert set(entry) == {"name", "value", "order"} and entry["order"] in ("asc", "desc")
        assert isinstance(entry["value"], (int, float)) and entry["value"] >= 0


def test_the_autograder_gives_stubs_and_nothing_no_points(autograder_without_leaderboard, autograded_solutions):
    """(That the leaderboard posts no speed for wrong work is test_leaderboard_entries_post_speed_only_for_right_answers.)"""
    autograder = autograder_without_leaderboard
    stubs = autograder.run({"work.zip": zipped({f"assignments/{n}": t for n, t in expected_stubs().items()})})
    assert stubs["score"] == 0 and len(stubs["tests"]) == len(autograded_solutions["tests"])
    nothing = autograder.run({"notes.txt": b"I did not finish"})
    assert nothing["score"] == 0 and "no assignment files found" in nothing["output"]
    assert all("no assignment files found" in t["output"] for t in nothing["tests"])


def test_the_autograder_scores_each_file_alone_and_cheats_earn_nothing(autograder_without_leaderboard, tmp_path):
    """One upload: a camera that does not compile, a member that leads out of the folder, and
    the cheats of tests/corpus/cheats.toml in the lookup table and the closed form. Each
    assignment is graded with the solutions' other files, so only those three lose points."""
    specs = load_specs()
    cheats = {(e["assignment"], e["name"]): e for e in tomllib.loads((CORPUS / "cheats.toml").read_text())["cheat"]}
    upload = {**solutions(), "camera.glsl": BROKEN_CAMERA, "../escape.glsl": "x"}
    for key in (("scattering_lut", "borrows_the_slow_integrals"),
                ("scattering_closed_form", "integrates_the_depth_itself")):
        entry = cheats[key]
        text = upload[f"{entry['assignment']}.glsl"]
        for edit in entry["replace"]:
            text = text.replace(edit["old"], edit["new"])
        upload[f"{entry['assignment']}.glsl"] = text
    autograder = autograder_without_leaderboard
    results = autograder.run({"work.zip": zipped(upload)})
    assert "leaderboard" not in results

    def of(assignment):
        return [t for t in results["tests"] if t["name"].startswith(specs[assignment].title)]
    camera = of("camera")
    assert sum(t["score"] for t in camera) == 0 and "syntax error" in camera[0]["output"]
    assert "skipped '../escape.glsl'" in results["output"]
    assert not (autograder.root / "escape.glsl").exists() and not (tmp_path / "escape.glsl").exists()
    follows = [t for t in of("scattering_closed_form") if "follows scale()" in t["name"]]
    assert sum(t["score"] for t in of("scattering_lut")) == 0 and follows and all(t["score"] == 0 for t in follows)
    honest = [t for t in results["tests"] if not t["name"].startswith(
        (specs["camera"].title, specs["scattering_lut"].title, specs["scattering_closed_form"].title))]
    assert sum(t["score"] for t in honest) == 300 + 50 * len(BONUS_ASSIGNMENTS)    # the bonuses: extra credit


def test_leaderboard_entries_post_speed_only_for_right_answers():
    measured = {"scene": "sunset", "method": "slow N=32 M=32", "size": [128, 96], "frame_ms": 12.5,
                "error": 0.001, "max_error": 0.01, "note": ""}
    assert entries("Slow", measured) == [{"name": "Slow: error (%)", "value": 0.1, "order": "asc"},
                                         {"name": "Slow: frame time (ms)", "value": 12.5, "order": "asc"}]
    assert [e["name"] for e in entries("Slow", {**measured, "error": 0.5})] == ["Slow: error (%)"]
    assert entries("Slow", {**measured, "error": None, "frame_ms": None}) == []
    assert entries("Slow", None) == []


# -- the whole class ---------------------------------------------------------------------------------

def test_grade_class_records_every_kind_of_submission_and_skips_what_it_graded(tmp_path, monkeypatch, capsys,
                                                                              course):
    files = solutions()
    root = tmp_path / "class"
    folder_of(root / "alice", files)
    # bob's camera is the stub with a line of his own (graded: its failing scenes pictured), the rest untouched.
    bob = {**expected_stubs(), "camera.glsl": expected_stubs()["camera.glsl"] + "// started\n"}
    make_zip(root / "bob.zip", [(f"assignments/{n}", t.encode(), None) for n, t in bob.items()])
    folder_of(root / "carol", {**files, "camera.glsl": ENDLESS_CAMERA})
    folder_of(root / "dave", files)
    folder_of(root / "erin", {"essay.txt": "no code"})
    (root / "frank.zip").write_text("not a zip")
    (root / "__MACOSX").mkdir()
    original = runner.run_worker

    def crashing(spec, submission, *args, **kwargs):
        if "dave" in str(submission):
            raise RuntimeError("simulated grader crash")
        return original(spec, submission, *args, **kwargs)

    monkeypatch.setattr(runner, "run_worker", crashing)
    out = tmp_path / "out"
    chosen = ["camera", "ray_sphere"]
    report = class_grading.grade_class(root, out, jobs=2, time_limit=4, assignments=chosen, leaderboard=False,
                                       course=course)
    assert (report.students, report.graded, report.skipped, report.failed) == (6, 4, 0, 2)
    progress = capsys.readouterr().err
    assert "alice: 200 / 200" in progress and "assignments" in progress and "elapsed" in progress

    rows = {r["student"]: r for r in csv.DictReader((out / "class.csv").open())}
    assert list(rows) == ["alice", "bob", "carol", "dave", "erin", "frank"]
    assert (rows["alice"]["status"], rows["alice"]["total"], rows["alice"]["max"]) == ("graded", "200.0", "200.0")
    assert rows["bob"]["camera"] == "0.0" and rows["bob"]["source"].endswith("bob.zip")
    assert rows["carol"]["camera"] == "0.0" and rows["carol"]["ray_sphere"] == "100.0"
    assert "camera: time limit of 4 s exceeded" in rows["carol"]["problems"]
    assert "simulated grader crash" in rows["dave"]["problems"] and rows["dave"]["total"] == "0.0"
    assert rows["erin"]["status"] == "malformed" and "no assignment files" in rows["erin"]["problems"]
    assert rows["frank"]["status"] == "malformed" and "not a readable zip" in rows["frank"]["problems"]
    for student in ("alice", "bob", "carol"):
        assert json.loads((out / "students" / student / "grade.json").read_text())["status"] == "graded"
        assert (out / "students" / student / "report.html").is_file()
    assert list((out / "students" / "bob" / "images").glob("*.png"))      # failing scenes, pictured

    summary = (out / "summary.md").read_text()
    assert "| camera | 4 |" in summary and "## Most common failing tests" in summary and "- erin:" in summary
    failing = list(csv.DictReader((out / "summary_failing_tests.csv").open()))
    # camera fails for bob (his started stub), carol (the time limit) and dave (the grader's crash);
    # bob's untouched ray_sphere stub is no attempt.
    assert failing[0]["assignment"] == "camera" and int(failing[0]["failed"]) == 3
    assert {r["assignment"] for r in csv.DictReader((out / "summary_assignments.csv").open())} == set(chosen)

    # A rerun grades only what changed; --regrade grades everything again.
    monkeypatch.setattr(runner, "run_worker", original)
    options = {"jobs": 2, "time_limit": 4, "assignments": chosen, "leaderboard": False, "progress": False,
               "course": course}
    assert class_grading.grade_class(root, out, **options).graded == 0
    (root / "bob.zip").unlink()
    make_zip(root / "bob.zip", [(n, t.encode(), None) for n, t in files.items()])
    again = class_grading.grade_class(root, out, **options)
    assert (again.graded, again.skipped) == (1, 5)
    assert {r["student"]: r["total"] for r in csv.DictReader((out / "class.csv").open())}["bob"] == "200.0"
    forced = class_grading.grade_class(root, out, **{**options, "assignments": ["ray_sphere"]}, regrade=True,
                                       html=False)
    assert (forced.graded, forced.skipped) == (4, 0)


def test_progress_estimates_the_time_left():
    class Stream(list):
        def write(self, text):
            self.append(text)

        def flush(self):
            pass

    stream = Stream()
    bar = class_grading.Progress(tasks=4, students=2, stream=stream)
    assert "estimating" in bar.line()
    bar.task_done()
    bar.task_done()
    bar.student_done("alice", "100 / 100")
    assert "1/2 submissions, 2/4 assignments" in stream[-1] and "left" in stream[-1]


def test_the_staff_commands(tmp_path, capsys):
    from framework.cli import main as atmos
    folder_of(tmp_path / "class" / "alice", solutions())
    assert atmos(["grade-class", str(tmp_path / "class"), "--out", str(tmp_path / "out"), "--assignment", "camera",
                  "--no-html", "--quiet", "--jobs", "1"]) == 0
    printed = capsys.readouterr().out
    assert "# Class summary" in printed and "1 graded now" in printed
    assert (tmp_path / "out" / "class.csv").read_text().splitlines()[1].startswith("alice,graded,100.0")
    assert atmos(["gradescope", str(tmp_path / "autograder.zip"), "--no-leaderboard"]) == 0
    with zipfile.ZipFile(tmp_path / "autograder.zip") as zf:
        assert json.loads(zf.read("autograder.json"))["leaderboard"] is False
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "thesis.tex").write_text("mine")
    assert atmos(["release", str(tmp_path / "busy"), "--replace"]) == 2
    assert "does not look like an earlier release; refusing to delete it" in capsys.readouterr().err
    assert (tmp_path / "busy" / "thesis.tex").exists()


# -- feedback that says what to do next ------------------------------------------------------------

STAFF_ONLY = [("release", "again"), ("gradescope", "autograder.zip"), ("stubs", "--check"), ("stubs",),
              ("grade-class", "class", "--out", "out"), ("demo", "--source", "solutions")]


def test_the_release_readme_is_written_for_students(student_release):
    readme = (student_release / "README.md").read_text()
    assert readme == (Path(release.__file__).parent / "release_files" / "README.md").read_text()
    for staff in ("atmos release", "atmos gradescope", "stubs --check", "grade-class", "solutions/"):
        assert staff not in readme, staff
    for student in ("pip install", "python -m pytest -q", "atmos grade", "--watch", "--fail-under",
                    "assignments/README.md", "blocked by X: fix it first", "Gradescope", "hidden"):
        assert student in readme, student
    assert release.broken_links(student_release / "README.md", student_release) == []
    assert release.check_release(student_release) == []


def test_the_release_gitignore_keeps_the_students_outputs_out_of_their_commits(student_release, tmp_path):
    """What the README's commands write (a report, grade.json, a render, the window's saves) is
    ignored in the student's repository; the course's own files, pictures and data are not."""
    folder = tmp_path / "repository"
    folder.mkdir()
    shutil.copyfile(student_release / ".gitignore", folder / ".gitignore")
    subprocess.run(["git", "init", "-q", str(folder)], check=True)
    outputs = ["report/report.html", "grade.json", "results.json", "sunset.png", "sunset.npy", "atmos_demo_001.toml"]
    course = ["assignments/camera.glsl", "assignments/figures/camera_basis.png", "assignments/README.md",
              "framework/grading/expected/manifest.json", "framework/grading/expected/camera/scene.npy",
              "framework/scenes/sunset.toml", "tests/test_release_smoke.py"]
    check = subprocess.run(["git", "-C", str(folder), "check-ignore", "--no-index", *outputs, *course],
                           capture_output=True, text=True)
    assert check.stdout.split() == outputs


def test_the_release_check_finds_links_to_files_it_leaves_out(tmp_path):
    staff = (Path(release.__file__).parents[2] / "README.md").read_text()
    folder = folder_of(tmp_path / "release", {"README.md": staff})
    problems = release.check_release(folder)
    assert any("README.md links framework/bench/results/pareto.png" in p for p in problems), problems
    assert any("README.md links assignments/README.md" in p for p in problems)


def test_staff_commands_in_the_release_need_the_staff_repository(student_release):
    (student_release / "class").mkdir(exist_ok=True)
    for command in STAFF_ONLY:
        run = atmos_in(student_release, *command, timeout=60)
        err = run.stderr.strip()
        assert run.returncode == 2, (command, run.stdout, err)
        assert len(err.splitlines()) == 1 and "needs the staff repository" in err, (command, err)
        assert "Errno" not in err and "Traceback" not in err
    assert not (student_release / "again").exists() and not (student_release / "autograder.zip").exists()
    missing = atmos_in(student_release, "grade", "no_such_folder", timeout=60)
    assert missing.returncode == 2 and missing.stderr.strip() == "atmos grade: no_such_folder: no such folder"


def test_uploads_are_matched_by_name_and_say_what_they_hold(tmp_path):
    files = solutions()
    upload = folder_of(tmp_path / "upload", {
        "Terrain.glsl": files["terrain.glsl"], "ray_sphere (1).glsl": files["ray_sphere.glsl"],
        "camera.txt": files["camera.glsl"], "scattering_lut-1.glsl": files["scattering_lut.glsl"],
        "scattering_slow copy.glsl": files["scattering_slow.glsl"], "scattering_closedform.glsl": "x",
        "notes.txt": "not GLSL at all", "scattering_closed_form.txt": "my notes on the closed form"})
    prepared = prepare(upload, tmp_path / "w1")
    assert prepared.found == sorted(["camera.glsl", "ray_sphere.glsl", "terrain.glsl", "scattering_lut.glsl",
                                     "scattering_slow.glsl"])
    assert prepared.uploaded["camera.glsl"] == "camera.txt" and prepared.uploaded["terrain.glsl"] == "Terrain.glsl"
    for name in prepared.found:
        assert (prepared.folder / name).read_text() == files[name]
    notes = "\n".join(prepared.notes)
    assert "camera.txt graded as camera.glsl (it holds GLSL" in notes
    assert "ray_sphere (1).glsl graded as ray_sphere.glsl" in notes
    assert "scattering_closedform.glsl (did you mean scattering_closed_form.glsl?)" in notes
    assert prepared.own_names(f"assignments/terrain.glsl:3: error: x\n{prepared.folder}/camera.glsl is missing; "
                              f"see assignments/scattering_closed_form.glsl") == \
        "Terrain.glsl:3: error: x\ncamera.txt is missing; see scattering_closed_form.glsl"

    # Nothing gradable: the message says what the upload holds and what it probably is.
    with pytest.raises(SubmissionError) as caught:
        prepare(folder_of(tmp_path / "nothing", {"camra.glsl": "x", "essay.txt": "no code"}), tmp_path / "w2")
    message = str(caught.value)
    assert message.startswith("no assignment files found: the upload holds camra.glsl (did you mean "
                              "camera.glsl?), essay.txt. Upload camera.glsl"), message
    grade = gradescope.failed_grade(message, 0.1)
    from framework.grading import reports
    results = reports.gradescope_results(grade)
    assert results["score"] == 0 and "camra.glsl (did you mean camera.glsl?)" in results["output"]
    assert all("no assignment files found" in t["output"] and "camra" not in t["output"] for t in results["tests"])
    assert [t["number"] for t in results["tests"]][:2] == ["1.1", "1.2"]


def test_messages_name_the_file_the_student_uploaded(tmp_path, course):
    from framework.course.submission_upload import with_own_names
    from framework.grading.reports import terminal_summary
    prepared = prepare(folder_of(tmp_path / "upload", {"Camera.GLSL": BROKEN_CAMERA}), tmp_path / "work")
    grade = with_own_names(runner.grade_submission(prepared.folder, ["camera", "ray_sphere"], course=course), prepared)
    messages = [t.output for a in grade.assignments for t in a.tests] + [a.problem for a in grade.assignments]
    text = terminal_summary(grade) + "\n".join(messages + grade.notes)
    assert "Camera.GLSL:" in text and "ray_sphere.glsl is missing from the submission" in text
    assert "assignments/" not in text and str(tmp_path) not in text


def test_class_csv_and_summaries_name_compile_errors_missing_files_and_blocked_tests(tmp_path):
    from framework.course.summary import write_summary
    from framework.grading.worker import Status, TestResult
    specs = load_specs()
    chosen = ["camera", "ray_sphere"]

    def assignment(name, outputs, statuses=None, blocked_by=""):
        tests = [TestResult(t.name, 0.0, t.points, (statuses or {}).get(i, Status.FAILED), outputs, t.visibility,
                            blocked_by=blocked_by if (statuses or {}).get(i) == Status.BLOCKED else "")
                 for i, t in enumerate(specs[name].tests)]
        return runner.report(specs[name], tests, 0.1, "")

    compile_error = "camera.glsl:7: error: syntax error, unexpected identifier\n    7 |     vec3 x"
    blocked = {i: Status.BLOCKED for i in range(len(specs["ray_sphere"].tests))}
    students = {
        "cara": {"camera": assignment("camera", compile_error), "ray_sphere": assignment("ray_sphere", "fine")},
        "max": {"camera": assignment("camera", "camera.glsl is missing from the submission"),
                "ray_sphere": assignment("ray_sphere", "x", blocked, "camera")}}
    out = tmp_path / "out"
    (out / "students").mkdir(parents=True)
    for name, reports_ in students.items():
        student = class_grading.Student(name, tmp_path / name, folder=tmp_path, reports=reports_)
        class_grading.finish(student, specs, chosen, out, html=False)
    grades = class_grading.write_class_csv(out, chosen, 200.0)
    rows = {r["student"]: r for r in csv.DictReader((out / "class.csv").open())}
    assert "camera: camera.glsl:7: error: syntax error, unexpected identifier" in rows["cara"]["problems"]
    assert "camera: camera.glsl is missing from the submission" in rows["max"]["problems"]
    blocked_points = specs["ray_sphere"].max_score
    assert f"ray_sphere: {len(blocked)} tests ({blocked_points:g} points) blocked by camera: fix it first" \
        in rows["max"]["problems"]
    assert float(rows["max"]["blocked"]) == blocked_points and float(rows["cara"]["blocked"]) == 0.0
    write_summary(grades, out)
    page = (out / "summary.html").read_text()
    assert "camera.glsl:7: error: syntax error" in page and "blocked by camera: fix it first" in page
    summary = (out / "summary.md").read_text()
    assert "## Problems per student" in summary and "- max: camera: camera.glsl is missing" in summary
    failing = {r["test"]: r for r in csv.DictReader((out / "summary_failing_tests.csv").open())
               if r["assignment"] == "ray_sphere"}
    assert all(r["failed"] == "1" and r["blocked"] == "1" for r in failing.values())    # cara's, max's


def test_near_misses_are_named_where_the_file_is_missing(tmp_path):
    from framework.course.submission_upload import misnamed
    files = solutions()
    prepared = prepare(folder_of(tmp_path / "upload", {"camera.glsl": files["camera.glsl"], "Raysphere.glsl": "x"}),
                       tmp_path / "work")
    assert prepared.found == ["camera.glsl"] and prepared.meant == {"ray_sphere.glsl": "Raysphere.glsl"}
    assert prepared.own_names("assignments/ray_sphere.glsl is missing from the submission") == \
        "ray_sphere.glsl is missing from the submission (you uploaded Raysphere.glsl: name it ray_sphere.glsl)"
    # A folder graded as it is (atmos grade): the files that are probably assignments, renamed.
    local = folder_of(tmp_path / "assignments", {"camera.glsl": "x", "camra.glsl": "x", "Terrain.glsl": "x",
                                                 "notes.txt": "x"})
    assert misnamed(local) == ["Terrain.glsl is not graded: did you mean terrain.glsl? (rename it)"]


def test_class_csv_counts_a_bonus_assignment_apart_from_the_total(tmp_path):
    from framework.grading.worker import Status, TestResult
    specs = load_specs()
    chosen = ["camera", "shadow_split"]

    def assignment(name, passed):
        tests = [TestResult(t.name, t.points if passed else 0.0, t.points,
                            Status.PASSED if passed else Status.FAILED, "", t.visibility)
                 for t in specs[name].tests]
        return runner.report(specs[name], tests, 0.1, "")

    out = tmp_path / "out"
    (out / "students").mkdir(parents=True)
    for name, bonus in (("ada", True), ("bo", False)):
        reports_ = {"camera": assignment("camera", True), "shadow_split": assignment("shadow_split", bonus)}
        student = class_grading.Student(name, tmp_path / name, folder=tmp_path, reports=reports_)
        class_grading.finish(student, specs, chosen, out, html=False)
    class_grading.write_class_csv(out, chosen, specs["camera"].max_score)
    rows = {r["student"]: r for r in csv.DictReader((out / "class.csv").open())}
    # The course's total and percent leave the bonus out; its points are a column of their own.
    def figures(row, *keys):
        return tuple(float(row[k]) for k in keys)
    assert figures(rows["ada"], "total", "max", "percent", "bonus") == (100.0, 100.0, 100.0, 50.0)
    assert figures(rows["bo"], "total", "max", "percent", "bonus") == (100.0, 100.0, 100.0, 0.0)


def test_every_assignment_at_its_cpu_limit_one_after_another_fits_gradescopes_default_time():
    limits = [spec.time_limit for spec in load_specs().values()]
    assert len(limits) == 9 and sum(limits) <= gradescope.DEFAULT_LIMIT_S
