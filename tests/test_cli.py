"""The atmos command as a user types it: files written, one clear line for every error."""
import hashlib
import html
import json

import numpy as np
import pytest
from PIL import Image

from framework import gl_context
from framework.cli import main as atmos
from framework.scene import preset_names


def test_render_writes_png_and_hdr(tmp_path, capsys):
    png, hdr = tmp_path / "s.png", tmp_path / "s.npy"
    assert atmos(["render", "--scene", "sunset", "--method", "lut", "--samples", "8", "--size", "40x30",
                  "--out", str(png), "--hdr", str(hdr)]) == 0
    assert "sunset: lut N=8" in capsys.readouterr().out
    with Image.open(png) as image:
        assert image.size == (40, 30) and image.mode == "RGB"
    radiance = np.load(hdr)
    assert radiance.shape == (30, 40, 3) and radiance.dtype == np.float32 and np.isfinite(radiance).all()


def test_render_defaults_to_the_fastest_within_one_percent(tmp_path, capsys):
    """No --method, --samples or --max-error: the automatic choice at 1%; --method alone keeps
    the default N = 16; --samples alone is the slow integral, and so is a --source folder (here
    one that shadows nothing) without them."""
    common = ["render", "--scene", "sunset", "--size", "32x24", "--out", str(tmp_path / "s.png")]
    assert atmos(common) == 0
    assert "sunset: --max-error 1%: chose " in capsys.readouterr().out
    assert atmos(common + ["--method", "lut"]) == 0
    out = capsys.readouterr().out
    assert "sunset: lut N=16" in out and "--max-error" not in out
    assert atmos(common + ["--samples", "8"]) == 0
    out = capsys.readouterr().out
    assert "sunset: slow N=8 M=8" in out and "--max-error" not in out
    (tmp_path / "submission").mkdir()
    assert atmos(common + ["--source", str(tmp_path / "submission")]) == 0
    out = capsys.readouterr().out
    assert "sunset: slow N=16 M=16" in out and "--max-error" not in out


def test_scenes_lists_every_preset(capsys):
    assert atmos(["scenes"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == preset_names()


def test_gallery_prints_times_and_errors(tmp_path, capsys):
    assert atmos(["gallery", "--out", str(tmp_path), "--size", "24x18", "--samples", "4",
                  "--scenes", "sunset"]) == 0
    out = capsys.readouterr().out
    assert "llvmpipe" in out or "OpenGL" in out
    for method in ("slow N=4 M=4", "lut N=4", "closed N=4"):
        assert method in out
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "sunset_closed.png", "sunset_lut.png", "sunset_reference.png", "sunset_slow.png"]


@pytest.mark.parametrize("args, message", [
    (["render", "--scene", "nowhere"], "unknown scene 'nowhere'"),
    (["render", "--scene", "sunset", "--samples", "0"], "view samples must be an integer"),
    (["grade", "--assignment", "clouds"], "unknown assignment 'clouds'"),
])
def test_errors_are_one_line(capsys, args, message):
    assert atmos(args) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_bad_scene_file_names_the_field(tmp_path, capsys):
    scene = tmp_path / "bad.toml"
    scene.write_text("[atmosphere]\nradius = 9.0\n")
    assert atmos(["render", "--scene", str(scene), "--size", "8x8"]) == 2
    assert "bad.toml: atmosphere.radius (9.0) must exceed planet.radius" in capsys.readouterr().err


def test_missing_egl_says_which_packages_to_install(monkeypatch, capsys):
    def no_egl(**kwargs):
        raise Exception("libEGL.so: cannot open shared object file: No such file or directory")
    monkeypatch.setattr(gl_context.moderngl, "create_standalone_context", no_egl)
    monkeypatch.setattr(gl_context.sys, "platform", "linux")
    assert atmos(["render", "--scene", "sunset", "--size", "8x8"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" in err and "libEGL.so" in err


# -- feedback that says what to do next ------------------------------------------------------------

def hand_made_grade():
    """A grade built by hand: a compile error in every camera test, a LUT test with five
    wrong cases and a hint, one blocked LUT test, the grader's numbers left empty."""
    from framework.grading.runner import AssignmentReport, GradeReport
    from framework.grading.worker import Status, TestResult
    compile_error = "camera.glsl:12: error: syntax error, unexpected '}'\n    12 |     return dir }"
    camera = AssignmentReport("camera", "Camera rays", "camera.glsl", 0.0, 100.0, 0.5, "", [
        TestResult("camera_ray: pixels", 0.0, 50.0, Status.FAILED, compile_error, "visible"),
        TestResult("camera_ray: random cameras", 0.0, 50.0, Status.FAILED, compile_error, "visible")])
    cases = "\n".join(f"  optical_depth_lut({i}.0): expected 1.0, got 2.0" for i in range(5))
    lut = AssignmentReport("scattering_lut", "Lookup table", "scattering_lut.glsl", 30.0, 100.0, 0.5, "", [
        TestResult("table lookups", 10.0, 40.0, Status.FAILED,
                   f"5 of 72 cases wrong (tolerance 1e-4).\n{cases}\nHint: the table's x is the altitude.",
                   "visible"),
        TestResult("subtraction trick", 20.0, 20.0, Status.PASSED, "all 64 cases correct", "visible"),
        TestResult("scene: sunset", 0.0, 40.0, Status.BLOCKED, "", "visible", blocked_by="ray_sphere")])
    return GradeReport("mine", [camera, lut], ["a note on the folder"], 1.0)


def test_the_terminal_shows_every_hint_and_caps_only_the_cases():
    from framework.grading.reports import terminal_summary
    text = terminal_summary(hand_made_grade())
    assert "Hint: the table's x is the altitude." in text
    assert "optical_depth_lut(2.0)" in text and "optical_depth_lut(3.0)" not in text
    assert "2 more in the JSON and HTML reports" in text
    assert "5.3 scene: sunset: blocked by ray_sphere: fix it first (40 points)" in text
    assert "5.1 table lookups: 10 / 40" in text
    table = {line.split()[0]: line for line in text.splitlines()[1:4]}
    assert table["camera"].split()[:4] == ["camera", "0.0", "/", "100.0"]
    assert "camera.glsl:12: error: syntax error" in table["camera"]
    assert table["scattering_lut"].split()[:5] == ["scattering_lut", "30.0", "/", "100.0", "40.0"]
    assert "1 test (40 points) blocked by ray_sphere: fix it first" in table["scattering_lut"]
    assert table["total"].split()[:5] == ["total", "30.0", "/", "200.0", "40.0"]


def test_json_html_and_gradescope_show_numbers_blocked_tests_and_problems(tmp_path):
    from framework.grading import reports
    from framework.heat_scale import LEGEND
    grade = hand_made_grade()
    grade.assignments[1].tests[1].number = "5.9"          # a number the grader gave is kept
    reports.write_json(grade, tmp_path / "grade.json")
    data = json.loads((tmp_path / "grade.json").read_text())
    assert data["blocked_points"] == 40.0 and data["score"] == 30.0 and data["lost_points"] == 130.0
    assert [a["lost_points"] for a in data["assignments"]] == [100.0, 30.0]
    lut = data["assignments"][1]
    assert [t["number"] for t in lut["tests"]] == ["5.1", "5.9", "5.3"]
    assert lut["tests"][2]["status"] == "blocked" and lut["tests"][2]["blocked_by"] == "ray_sphere"
    assert data["assignments"][0]["problems"] == ["camera.glsl:12: error: syntax error, unexpected '}'"]

    results = reports.gradescope_results(grade)
    assert [t["number"] for t in results["tests"]] == ["1.1", "1.2", "5.1", "5.9", "5.3"]
    assert {t["status"] for t in results["tests"]} == {"passed", "failed"}      # Gradescope's two
    assert results["tests"][4]["output"].startswith("blocked by ray_sphere: fix it first")

    page = reports.write_html(grade, tmp_path / "report", None).read_text()
    assert "camera.glsl:12: error: syntax error" in page.split("</table>")[0]    # in the summary table
    assert "blocked by ray_sphere: fix it first" in page and "class='blocked'" in page
    image_grade = hand_made_grade()
    pictures = tmp_path / "pictures"
    pictures.mkdir()
    names = {kind: f"x__{kind}.png" for kind in ("expected", "actual", "difference")}
    for name in names.values():
        Image.new("RGB", (2, 2)).save(pictures / name)
    image_grade.assignments[1].tests[0].images = names
    page = reports.write_html(image_grade, tmp_path / "with_pictures", pictures).read_text()
    assert html.escape(LEGEND) in page and "0.1% black" not in page


def test_one_heat_scale_for_the_report_and_the_demo():
    from framework.demo.display import heat_map as demo_heat_map
    from framework.grading.image_compare import heat_map as report_heat_map
    reference = np.full((1, 6, 3), 0.5, np.float32)
    image = reference * np.array([1.0, 1.0001, 1.01, 1.1, 3.0, np.nan], np.float32)[None, :, None]
    report = report_heat_map(image, reference)[0]
    assert (report == demo_heat_map(image, reference)[0]).all()
    # The stops of the legend: black at 0.01%, green at 1%, yellow at 10%, red at 100%, white NaN.
    legend = np.array([[0, 0, 0], [0, 0, 0], [0, 204, 51], [255, 229.5, 0], [255, 0, 0], [255, 255, 255]])
    assert np.abs(report - legend).max() <= 1


def test_the_handout_states_the_probe_score_the_grader_gives():
    from framework.grading.probes import ProbeSet
    from framework.grading.spec import TestSpec
    from framework.grading.kinds.probe import judge_probe
    from framework.layout import ASSIGNMENTS_DIR
    handout = " ".join((ASSIGNMENTS_DIR / "README.md").read_text().split())
    assert "in proportion" not in handout
    assert "40 of 72 cases right on a 30-point test gives 30 x (80/72 - 1) = 3.33 points" in handout
    assert "54 of 72 gives 15" in handout
    test = TestSpec("t", "probe", 30.0, atol=1e-9)
    for right, points in ((40, 3.33), (54, 15.0), (36, 0.0), (72, 30.0)):
        expected = np.zeros((72, 1))
        probe = ProbeSet([], "", [], expected, [f"f({i})" for i in range(72)])
        got = expected.copy()
        got[right:] = 1.0
        assert judge_probe(test, probe, got).score == points


def test_grade_a_missing_or_empty_folder_exits_2(tmp_path, capsys):
    assert atmos(["grade", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"atmos grade: {tmp_path / 'missing'}: no such folder"
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "notes.txt").write_text("nothing yet")
    assert atmos(["grade", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "has none of the assignment files" in err


def test_fail_under_sets_the_exit_status_and_the_report_path_is_printed(tmp_path, capsys):
    from framework.stubs import expected_stubs
    stubs = tmp_path / "assignments"
    stubs.mkdir()
    (stubs / "camera.glsl").write_text(expected_stubs()["camera.glsl"])
    common = ["grade", str(stubs), "--assignment", "camera", "--no-leaderboard"]
    assert atmos(common + ["--fail-under", "50", "--html", str(tmp_path / "report")]) == 1
    captured = capsys.readouterr()
    assert "0.0% of the points graded is below --fail-under 50%" in captured.err
    assert f"HTML report: {(tmp_path / 'report' / 'report.html').resolve()}" in captured.out
    assert atmos(common + ["--fail-under", "0"]) == 0
    assert atmos(common + ["--fail-under", "101"]) == 2


def test_fail_under_applies_to_the_assignments_graded():
    """--fail-under compares the percent of what was graded: the course's assignments, or the
    bonus assignments where only those were graded (no course points to compare)."""
    from framework.cli import graded_percent
    from framework.grading.runner import AssignmentReport, GradeReport

    def graded(*scores):
        return GradeReport("work", [AssignmentReport(name, name, f"{name}.glsl", score, most, 0.0, "", [])
                                    for name, score, most in scores])
    assert graded_percent(graded(("camera", 45.0, 90.0))) == 50.0
    assert graded_percent(graded(("camera", 45.0, 90.0), ("shadow_split", 47.0, 47.0))) == 50.0
    assert graded_percent(graded(("shadow_split", 0.0, 47.0))) == 0.0
    assert graded_percent(graded(("shadow_split", 47.0, 47.0), ("skyview", 0.0, 42.0))) == 100.0 * 47 / 89
    assert graded_percent(graded()) == 0.0


def test_a_bonus_graded_alone_below_fail_under_exits_1(tmp_path, capsys):
    from framework.stubs import expected_stubs
    (tmp_path / "shadow_split.glsl").write_text(expected_stubs()["shadow_split.glsl"])
    assert atmos(["grade", str(tmp_path), "--assignment", "shadow_split", "--no-leaderboard",
                  "--fail-under", "80"]) == 1
    captured = capsys.readouterr()
    assert "0.0% of the points graded is below --fail-under 80%" in captured.err
    assert "shadow_split" in captured.out


def test_the_handouts_folders_are_not_named_as_ignored_files(tmp_path, capsys):
    from framework.stubs import expected_stubs
    (tmp_path / "camera.glsl").write_text(expected_stubs()["camera.glsl"])
    (tmp_path / "figures").mkdir()
    (tmp_path / "README.md").write_text("the handout")
    (tmp_path / "notes.txt").write_text("mine")
    assert atmos(["grade", str(tmp_path), "--assignment", "camera", "--no-leaderboard"]) == 0
    out = capsys.readouterr().out
    assert "note: ignored files that are not assignments: notes.txt" in out
    assert "figures" not in out and "README" not in out


def test_said_once_says_a_note_again_only_after_a_grading_without_it():
    from framework.grading.watch import SaidOnce
    said = SaidOnce()
    assert said.new(["release", "ignored: notes.txt"]) == ["release", "ignored: notes.txt"]
    assert said.new(["release", "ignored: notes.txt"]) == []
    assert said.new(["release"]) == []
    assert said.new(["release", "ignored: notes.txt", "missing: camera.glsl"]) == ["ignored: notes.txt",
                                                                                  "missing: camera.glsl"]


def test_grade_watch_says_each_note_once(tmp_path, monkeypatch, capsys):
    """Two gradings under --watch (a save between them): the notes and the watching line are
    said on the first only; the table is printed each time."""
    import functools
    import os
    from framework.grading import watch
    from framework.stubs import expected_stubs
    camera = tmp_path / "camera.glsl"
    camera.write_text(expected_stubs()["camera.glsl"])
    (tmp_path / "notes.txt").write_text("mine")

    saves = []

    def save(seconds):
        if not saves:           # one save, then still
            info = camera.stat()
            os.utime(camera, ns=(info.st_atime_ns, info.st_mtime_ns + 10**9))
        saves.append(seconds)
        assert len(saves) < 20, "the save was never graded"

    monkeypatch.setattr(watch, "watch", functools.partial(watch.watch, max_rounds=2, poll_s=0, sleep=save))
    assert atmos(["grade", str(tmp_path), "--assignment", "camera", "--no-leaderboard", "--watch"]) == 0
    out = capsys.readouterr().out
    assert out.count("not started: camera.glsl is still the stub") == 2
    assert out.count("note: ignored files that are not assignments: notes.txt") == 1
    assert out.count("watching ") == 1


def test_the_demo_in_a_release_chooses_among_the_students_methods():
    """In a student release the window draws the student's files, says so, and its automatic
    choice ranks only the methods whose integrals the student writes (not the framework's
    precomputed table, which would win with correct files)."""
    from framework import layout
    from framework.cli import demo_methods
    from framework.demo.app import automatic_candidates, shaders_shown
    from framework.methods import ALL_METHODS
    assert demo_methods(release=False) == ()
    everything = {m.name for m in automatic_candidates(())}
    assert everything == {i.name for i in ALL_METHODS}
    assert shaders_shown(None, release=False) == "the reference solutions"
    students = {"slow", "lut", "closed", "slow_split", "closed_chapman", "skyview"}
    assert set(demo_methods(release=True)) == students
    assert {m.name for m in automatic_candidates(demo_methods(release=True))} == students
    assert "precomputed" in everything - students
    assert shaders_shown(None, release=True) == "your files in assignments/"
    assert "solutions" not in shaders_shown(layout.ASSIGNMENTS_DIR, release=True)


def test_watch_grades_again_when_a_file_changes(tmp_path):
    import os
    from framework.grading.watch import watch
    (tmp_path / "camera.glsl").write_text("one")
    graded, said, polls = [], [], []

    def edit_then_wait(seconds):
        polls.append(seconds)
        if len(polls) > 50:
            raise KeyboardInterrupt          # the change was never seen: stop, and fail below
        if len(graded) == 1 and (tmp_path / "camera.glsl").read_text() == "one":
            (tmp_path / "camera.glsl").write_text("two")
            stat = (tmp_path / "camera.glsl").stat()
            os.utime(tmp_path / "camera.glsl", ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))

    rounds = watch(tmp_path, lambda: graded.append((tmp_path / "camera.glsl").read_text()), poll_s=0,
                   max_rounds=2, sleep=edit_then_wait, say=said.append)
    assert rounds == 2 and graded == ["one", "two"]

    def interrupt(seconds):
        raise KeyboardInterrupt

    assert watch(tmp_path, lambda: None, sleep=interrupt, say=said.append) == 1
    assert said[-1] == "stopped watching"


def test_stubs_keep_a_file_edited_since_they_were_generated(tmp_path):
    from framework.layout import ASSIGNMENTS
    from framework.stubs import StubError, expected_stubs, write_stubs
    folder, record = tmp_path / "assignments", tmp_path / "record.json"
    assert sorted(write_stubs(folder, record=record)) == sorted(f"{name}.glsl" for name in ASSIGNMENTS)
    (folder / "camera.glsl").write_text("// my work\n")
    with pytest.raises(StubError, match="camera.glsl .* differs from the stub last generated; give --force"):
        write_stubs(folder, record=record)
    assert (folder / "camera.glsl").read_text() == "// my work\n"
    assert write_stubs(folder, force=True, record=record) == ["camera.glsl"]
    assert (folder / "camera.glsl.bak").read_text() == "// my work\n"
    assert (folder / "camera.glsl").read_text() == expected_stubs()["camera.glsl"]
    # A stub that is only out of date (its solution changed since) is replaced without asking.
    (folder / "terrain.glsl").write_text("// an older stub\n")
    record.write_text(json.dumps({**json.loads(record.read_text()),
                                  "terrain.glsl": hashlib.sha256(b"// an older stub\n").hexdigest()}))
    assert write_stubs(folder, record=record) == ["terrain.glsl"]
    assert not (folder / "terrain.glsl.bak").exists()


def test_grade_watch_runs_the_grade_from_the_command_line(tmp_path, monkeypatch, capsys):
    import functools
    from framework.grading import watch
    from framework.stubs import expected_stubs
    monkeypatch.setattr(watch, "watch", functools.partial(watch.watch, max_rounds=1))
    (tmp_path / "camera.glsl").write_text(expected_stubs()["camera.glsl"])
    assert atmos(["grade", str(tmp_path), "--assignment", "camera", "--no-leaderboard", "--watch"]) == 0
    assert "not started: camera.glsl is still the stub" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["render", "demo"])
def test_the_release_help_of_a_command_drawing_students_files_names_no_solutions_folder(command, capsys):
    """A student's release has no solutions/: its --source help speaks of assignments/."""
    from framework.cli import build_parser
    from framework.grading.course import Course
    for release in (True, False):
        with pytest.raises(SystemExit):
            build_parser(Course(release=release)).parse_args([command, "--help"])
        shown = " ".join(capsys.readouterr().out.split())
        source = shown[shown.index("--source SOURCE "):][:160]
        assert ("solutions" in source) is not release and "assignments" in source, source
