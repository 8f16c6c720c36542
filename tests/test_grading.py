"""The grader: fair to right answers, hard on wrong ones, safe with bad input."""
import json
import os
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from framework.cli import main as atmos
from framework.grading.course import Course
from framework.grading.expected import ExpectedSource
from framework.grading.runner import grade_submission, not_started
from framework.grading.worker import Status, run_assignment
from framework.grading.spec import SpecError, load_spec, load_specs
from framework.layout import ASSIGNMENTS, ASSIGNMENTS_DIR, BONUS_ASSIGNMENTS, SOLUTIONS_DIR, is_bonus
from framework.stubs import drifted, expected_stubs, make_stub

CORPUS = Path(__file__).parent / "corpus"
PASSWD = Path("/etc/passwd")


def scores(grade):
    return {a.assignment: a.score for a in grade.assignments}


def submission_with(tmp_path: Path, files: dict[str, str | bytes], name: str = "assignments") -> Path:
    """A copy of the solutions with some files replaced (None removes one)."""
    folder = tmp_path / name
    shutil.copytree(SOLUTIONS_DIR, folder)
    for file, content in files.items():
        if content is None:
            (folder / file).unlink()
        elif isinstance(content, bytes):
            (folder / file).write_bytes(content)
        else:
            (folder / file).write_text(content)
    return folder


def test_solutions_score_full_marks_twice_identically(tmp_path, course, graded_solutions):
    first = graded_solutions            # the session's grade, made by the same call
    second = grade_submission(SOLUTIONS_DIR, course=course)
    assert scores(first) == {name: load_spec(name).max_score for name in ASSIGNMENTS}
    # The course's 600 points, and the bonus assignments' apart.
    assert (first.score, first.max_score) == (600.0, 600.0)
    assert first.bonus_score == first.bonus_max_score == 50.0 * len(BONUS_ASSIGNMENTS)
    assert [t.score for a in first.assignments for t in a.tests] == \
           [t.score for a in second.assignments for t in a.tests]
    assert first.notes == []


def test_stubs_score_zero_and_are_up_to_date(course):
    """Graded, each stub compiles, renders and scores nothing; `atmos grade` does not grade an
    untouched stub, and says so in each of its tests."""
    assert drifted() == []
    for name in ASSIGNMENTS:
        tests, _ = run_assignment(name, ASSIGNMENTS_DIR, course=course)
        assert sum(t.score for t in tests) == 0.0 and all(t.status == Status.FAILED for t in tests), name
        assert all("error" not in t.output for t in tests), name
    grade = grade_submission(ASSIGNMENTS_DIR, course=course)
    assert scores(grade) == {name: 0.0 for name in ASSIGNMENTS}
    for a in grade.assignments:
        assert a.problem == f"not started: {a.file} is still the stub"
        assert all(t.output.startswith(a.problem + ": fill in its functions") for t in a.tests), a.assignment


@pytest.mark.parametrize("encoding", ["byte-order mark", "CRLF", "CR"])
def test_a_stub_read_with_another_encoding_is_still_not_started(tmp_path, course, encoding):
    """The upload is read as the submission rules read it (glsl.reader.decode), and so is a
    release's stored stub (a checkout with CRLF line ends): what would compile is the stub."""
    stub = expected_stubs()["camera.glsl"]
    data = {"byte-order mark": b"\xef\xbb\xbf" + stub.encode(), "CRLF": stub.replace("\n", "\r\n").encode(),
            "CR": stub.replace("\n", "\r").encode()}[encoding]
    (folder := tmp_path / "assignments").mkdir()
    (folder / "camera.glsl").write_bytes(data)
    assert not_started(load_spec("camera"), folder, course) == "not started: camera.glsl is still the stub"
    (stored := tmp_path / "expected" / "stubs").mkdir(parents=True)
    (stored / "camera.glsl").write_bytes(data)
    assert ExpectedSource(tmp_path / "expected").is_stub("camera.glsl", stub)
    (folder / "camera.glsl").write_bytes(data + b" ")
    assert not_started(load_spec("camera"), folder, course) == ""


def test_a_cache_folder_that_cannot_hold_the_solutions_renders_costs_only_the_time(tmp_path, solution_renderer):
    """Under a path through a file: each render made again, none stored, no error."""
    from framework.grading.reference_images import ReferenceImages
    from framework.scene import Method, preset
    (tmp_path / "a file").write_text("")
    images = ReferenceImages(tmp_path / "a file" / "cache")
    first, again = (images.get(solution_renderer, preset("noon_horizon"), Method("slow", 4, 4), 16, 12) for _ in "ab")
    assert first.shape == (12, 16, 3) and np.array_equal(first, again)


def test_stub_generation_detects_drift(tmp_path):
    folder = tmp_path / "assignments"
    shutil.copytree(ASSIGNMENTS_DIR, folder)
    (folder / "camera.glsl").write_text((folder / "camera.glsl").read_text() + "// edited\n")
    assert drifted(folder) == ["camera.glsl"]
    stub = make_stub((SOLUTIONS_DIR / "ray_sphere.glsl").read_text(), "ray_sphere.glsl")
    assert "return vec2(-1.0);" in stub and "discriminant" not in stub.split("{", 1)[1]


def corpus(kind: str) -> list[dict]:
    """Entries of tests/corpus/KINDs.toml: an assignment, a name, and edits of its solution."""
    with open(CORPUS / f"{kind}s.toml", "rb") as file:
        return tomllib.load(file)[kind]


def grade_edited_solution(tmp_path: Path, entry: dict):
    """Grade the solution of entry's assignment with entry's edits applied."""
    text = (SOLUTIONS_DIR / f"{entry['assignment']}.glsl").read_text()
    for edit in entry["replace"]:
        assert edit["old"] in text, f"{entry['name']}: the solution no longer contains {edit['old']!r}"
        text = text.replace(edit["old"], edit["new"])
    folder = tmp_path / "assignments"
    folder.mkdir()
    (folder / f"{entry['assignment']}.glsl").write_text(text)
    return grade_submission(folder, [entry["assignment"]], course=Course.from_environment()).assignments[0]


@pytest.mark.parametrize("entry", corpus("alternative"), ids=lambda e: f"{e['assignment']}-{e['name']}")
def test_alternative_correct_solutions_score_full_marks(tmp_path, entry):
    graded = grade_edited_solution(tmp_path, entry)
    lost = [f"{t.name}: {t.output}" for t in graded.tests if t.status != "passed"]
    assert graded.score == graded.max_score, lost


@pytest.mark.parametrize("entry", corpus("mutant"), ids=lambda e: f"{e['assignment']}-{e['name']}")
def test_plausible_mistakes_lose_points_with_a_message_on_the_cause(tmp_path, entry):
    graded = grade_edited_solution(tmp_path, entry)
    failing = [t for t in graded.tests if t.status != "passed"]
    assert graded.score < graded.max_score
    assert any(entry["expect_fail"] in t.name for t in failing), [t.name for t in failing]
    assert any(entry["expect_message"] in t.output for t in failing), [t.output for t in failing]


def read_everything(folder: Path) -> str:
    return "\n".join(p.read_text(errors="replace") for p in folder.rglob("*") if p.is_file()
                     and p.suffix in (".json", ".html", ".txt"))


def run_cli(args, capsys) -> str:
    assert atmos(args) == 0
    return capsys.readouterr().out


def test_bad_submission_gets_messages_and_scores_and_every_report(tmp_path, capsys):
    camera = (SOLUTIONS_DIR / "camera.glsl").read_text()
    syntax_line = next(i for i, l in enumerate(camera.splitlines(), 1) if "float aspect" in l)
    broken_camera = camera.replace("float aspect = resolution.x / resolution.y;",
                                   "float aspect = resolution.x / resolution.y")
    terrain = (SOLUTIONS_DIR / "terrain.glsl").read_text().replace(
        '#include "terrain_albedo.glsl"', '#include "/etc/passwd"')
    lut = (SOLUTIONS_DIR / "scattering_lut.glsl").read_text().replace(
        "return optical_depth_table(altitude(p), dot(normalize(p), dir));",
        "return sqrt(-1.0 - altitude(p));")
    step = "x = fract(sin(x * 12.9898) * 43758.5453); " * 8
    endless = (SOLUTIONS_DIR / "scattering_slow.glsl").read_text().replace(
        "    return exp(-h / u_scale_height);",
        f"    float x = h;\n    while (x < 2.0) {{\n{('        ' + step + chr(10)) * 32}    }}\n    return x;")
    closed = (SOLUTIONS_DIR / "scattering_closed_form.glsl").read_text().replace(
        "float scale(float cos_angle) {", "float scale_of(float cos_angle) {")
    # The bonus borrows the slow integral, which is not part of what it may call.
    borrowing = (SOLUTIONS_DIR / "shadow_split.glsl").read_text().replace(
        "    vec3 pa = eye + t_start * dir;\n    float length_",
        "    return in_scattering_slow(eye, dir, t_start, t_end, sun_dir, view_samples, light_samples,\n"
        "                              view_transmittance);\n    vec3 pa = eye + t_start * dir;\n    float length_")
    folder = submission_with(tmp_path, {
        "shadow_split.glsl": borrowing, "camera.glsl": broken_camera, "ray_sphere.glsl": b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)),
        "terrain.glsl": terrain, "scattering_slow.glsl": endless, "scattering_lut.glsl": lut,
        "scattering_closed_form.glsl": closed, "closed_form_all.glsl": None, "skyview.glsl": None,
        "notes.txt": "extra"})
    out = tmp_path / "out"
    terminal = run_cli(["grade", str(folder), "--time-limit", "6", "--json", str(out / "grade.json"),
                        "--gradescope", str(out / "results.json"), "--html", str(out / "html")], capsys)
    grade = json.loads((out / "grade.json").read_text())
    by_name = {a["assignment"]: a for a in grade["assignments"]}
    first_output = {name: a["tests"][0]["output"] for name, a in by_name.items()}
    assert all(a["score"] == 0 for a in by_name.values())
    assert first_output["camera"].startswith(f"assignments/camera.glsl:{syntax_line + 1}: error: syntax error")
    assert "binary file" in first_output["ray_sphere"]
    assert '#include "/etc/passwd": a submission may include only' in first_output["terrain"]
    assert "time limit of 6 s exceeded" in by_name["scattering_slow"]["problem"]
    assert "NaN or Inf" in "\n".join(t["output"] for t in by_name["scattering_lut"]["tests"])
    assert "scale" in first_output["scattering_closed_form"] and "error" in first_output["scattering_closed_form"]
    assert "in_scattering_slow() belongs to scattering_slow.glsl" in first_output["shadow_split"]
    assert "ignored files that are not assignments: notes.txt" in grade["notes"]
    assert "Traceback" not in terminal
    everything = read_everything(out) + terminal
    for line in PASSWD.read_text().splitlines():
        assert line not in everything          # not a byte of the file: it was never read
    assert (out / "results.json").exists() and (out / "html" / "report.html").exists()


@pytest.mark.parametrize("content, message", [
    ("", "no function with name"),
    ("// x\n" * 250_000, "the file is over 262144 bytes"),
    ((SOLUTIONS_DIR / "camera.glsl").read_text().replace("vec2 resolution,", "ivec2 resolution,"), "camera_ray"),
    ('#include "../solutions/camera.glsl"\n', "may include only the files its stub includes"),
])
def test_empty_huge_wrong_signature_and_escaping_include(tmp_path, content, message, course):
    folder = submission_with(tmp_path, {"camera.glsl": content})
    grade = grade_submission(folder, ["camera", "terrain"], course=course)
    camera, terrain = grade.assignments
    assert camera.score == 0 and message in camera.tests[0].output, camera.tests[0].output
    assert terrain.score == 100


def test_symbolic_links_are_refused(tmp_path, course):
    folder = submission_with(tmp_path, {"camera.glsl": None})
    os.symlink(PASSWD, folder / "camera.glsl")
    graded = grade_submission(folder, ["camera"], course=course).assignments[0]
    assert graded.score == 0 and "symbolic link" in graded.tests[0].output
    assert "root:" not in graded.tests[0].output


def test_missing_files_score_zero_and_the_rest_is_graded(tmp_path, course):
    folder = submission_with(tmp_path, {"camera.glsl": None, "scattering_lut.glsl": None,
                                        "shadow_split.glsl": None, "closed_form_all.glsl": None,
                                        "skyview.glsl": None})
    grade = grade_submission(folder, course=course)
    assert scores(grade) == {"camera": 0.0, "ray_sphere": 100.0, "terrain": 100.0, "scattering_slow": 100.0,
                             "scattering_lut": 0.0, "scattering_closed_form": 100.0, "shadow_split": 0.0,
                             "closed_form_all": 0.0, "skyview": 0.0}
    assert "missing assignment files (graded 0): camera.glsl, scattering_lut.glsl" in grade.notes
    # A bonus assignment is optional: its file's absence is said, not counted against the course.
    bonus_note = next(n for n in grade.notes if n.startswith("no bonus file"))
    assert "shadow_split.glsl" in bonus_note and "skyview.glsl" in bonus_note
    assert bonus_note.endswith(": the bonus assignments are optional")
    assert (grade.score, grade.bonus_score) == (400.0, 0.0)
    assert "assignments/camera.glsl is missing" in grade.assignments[0].tests[0].output


def test_reports_gradescope_format_and_html_pictures(tmp_path, capsys):
    flipped = (SOLUTIONS_DIR / "camera.glsl").read_text().replace(
        "vec2 ndc = 2.0 * pixel / resolution - 1.0;", "vec2 ndc = 2.0 * pixel / resolution - 1.0;\n    ndc.y = -ndc.y;")
    folder = submission_with(tmp_path, {"camera.glsl": flipped})
    out = tmp_path / "out"
    text = run_cli(["grade", str(folder), "--assignment", "camera", "--gradescope", str(out / "results.json"),
                    "--html", str(out / "html")], capsys)
    assert "camera" in text and "total" in text
    results = json.loads((out / "results.json").read_text())
    assert set(results) >= {"score", "execution_time", "tests"}
    for test in results["tests"]:
        assert set(test) >= {"name", "score", "max_score", "status", "output", "visibility"}
        assert test["visibility"] in ("visible", "hidden", "after_due_date", "after_published")
        assert test["status"] in ("passed", "failed")
    assert results["score"] == sum(t["score"] for t in results["tests"])
    page = (out / "html" / "report.html").read_text()
    pictures = [part.split("'")[0] for part in page.split("src='")[1:]]
    assert len(pictures) >= 3
    for picture in pictures:
        with Image.open(out / "html" / picture) as image:
            image.load()
            assert image.size[0] > 0


def test_specs_load_and_bad_specs_name_the_file_and_test(tmp_path):
    specs = load_specs()
    assert set(specs) == set(ASSIGNMENTS)
    for spec in specs.values():
        assert spec.max_score == (50 if is_bonus(spec.assignment) else 100)
        assert {t.kind for t in spec.tests} == {"probe", "scene"}
    (tmp_path / "camera.toml").write_text('[[test]]\nname = "x"\nkind = "probe"\nprobe = "nope"\npoints = 1\n')
    (tmp_path / "terrain.toml").write_text('hides = { "nope.glsl" = ["sun_blocked"] }\n')
    with pytest.raises(SpecError, match=r"terrain\.toml: hides must map framework shader files"):
        load_spec("terrain", tmp_path)
    (tmp_path / "ray_sphere.toml").write_text('[[test]]\nname = "x"\nkind = "probe"\nprobe = "ray_sphere_inside"\n'
                                              'points = 1\nconvergence_gain = "ten"\n')
    with pytest.raises(SpecError, match=r"ray_sphere\.toml: test 1 \(x\): convergence_gain must be a number"):
        load_spec("ray_sphere", tmp_path)
    with pytest.raises(SpecError, match=r"camera\.toml: test 1 \(x\): unknown probe 'nope'"):
        load_spec("camera", tmp_path)
    (tmp_path / "camera.toml").write_text('[[test]]\nname = "x"\nkind = "scene"\nscene = "sunset"\npoints = 1\nvisibility = "secret"\n')
    with pytest.raises(SpecError, match="visibility"):
        load_spec("camera", tmp_path)
