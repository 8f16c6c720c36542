"""The grader's limits on a worker: CPU seconds and address space, the same under any load."""
import shutil
import subprocess
import sys
from pathlib import Path


from framework.grading.runner import grade_submission
from framework.layout import SOLUTIONS_DIR

# Each function calls the one before twice: the compiler inlines 2^20 copies of sin(), which
# needs far more memory than a worker has (2^16 copies already do, measured with llvmpipe).
DOUBLINGS = 20
MEMORY_BOMB = ("float f0(float x) { return sin(x); }\n"
               + "".join(f"float f{i}(float x) {{ return f{i - 1}(x) + f{i - 1}(1.5 * x); }}\n"
                         for i in range(1, DOUBLINGS + 1))
               + (SOLUTIONS_DIR / "ray_sphere.glsl").read_text().replace(
                   "vec2 ray_sphere(vec3 origin, vec3 dir, float radius) {",
                   f"vec2 ray_sphere(vec3 origin, vec3 dir, float radius) {{\n"
                   f"    radius += 1e-30 * f{DOUBLINGS}(radius);"))
HEAVY_STEP = "        " + "x = fract(sin(x * 12.9898) * 43758.5453); " * 8 + "\n"
BUSY_STEPS = 4800           # of HEAVY_STEP a pixel: the tests 2.4-3.3 s of CPU, with the board 21 s (measured)


def endless_loop(condition: str, lines: int = 32) -> str:
    """A loop that llvmpipe cuts after 65535 iterations, each of 8 `lines` sin(): with 32 lines,
    minutes per frame."""
    return f"    while ({condition}) {{\n{HEAVY_STEP * lines}    }}\n"


ENDLESS_CAMERA = (SOLUTIONS_DIR / "camera.glsl").read_text().replace(
    "    float aspect = resolution.x / resolution.y;",
    "    float x = pixel.x;\n" + endless_loop("x < 2.0") + "    float aspect = resolution.x / resolution.y + x;")
# The camera with the aspect ratio left out: some tests pass, some fail.
NO_ASPECT_CAMERA = (SOLUTIONS_DIR / "camera.glsl").read_text().replace(
    "float aspect = resolution.x / resolution.y;", "float aspect = 1.0;")


def submission(tmp_path: Path, files: dict[str, str]) -> Path:
    folder = tmp_path / "assignments"
    shutil.copytree(SOLUTIONS_DIR, folder)
    for name, text in files.items():
        assert text != (SOLUTIONS_DIR / name).read_text()       # the replacement took place
        (folder / name).write_text(text)
    return folder


def test_scores_are_the_same_alone_and_beside_two_cpu_burners(tmp_path, course):
    folder = submission(tmp_path, {"camera.glsl": NO_ASPECT_CAMERA})
    # A CPU limit of 2 s: about 4x what the camera needs, less than its wall time under load.
    alone = grade_submission(folder, ["camera"], time_limit=2, course=course)
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        loaded = grade_submission(folder, ["camera"], time_limit=2, course=course)
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
    tests = lambda grade: [(t.name, t.score, t.status) for a in grade.assignments for t in a.tests]
    assert tests(loaded) == tests(alone)
    assert [a.problem for a in loaded.assignments] == [a.problem for a in alone.assignments] == [""]
    assert 0 < alone.score < 100                     # the mutant is graded, not stopped


def test_memory_bomb_and_endless_loop_get_one_line_each_and_the_rest_is_graded(tmp_path, course):
    folder = submission(tmp_path, {"ray_sphere.glsl": MEMORY_BOMB, "camera.glsl": ENDLESS_CAMERA})
    # CPU limits far above what the graded work needs (0.5 s for terrain, 1.5 s for the memory
    # bomb to run out): CPU time itself grows by up to half when other work fills the caches.
    grade = grade_submission(folder, ["camera", "ray_sphere", "terrain"], time_limit=5, course=course)
    by_name = {a.assignment: a for a in grade.assignments}
    assert by_name["camera"].problem == ("time limit of 5 s exceeded: stopped after 5 CPU seconds "
                                         "(an endless loop, or far too much work per pixel?)")
    assert by_name["ray_sphere"].problem == ("ran out of memory (limit 1.5 GiB): a macro, or functions "
                                             "that call each other, expanding without bound?")
    assert (by_name["camera"].score, by_name["ray_sphere"].score, by_name["terrain"].score) == (0, 0, 100)
    for name in ("camera", "ray_sphere"):
        assert "\n" not in by_name[name].problem and "/tmp" not in by_name[name].problem
        assert {t.output for t in by_name[name].tests} == {by_name[name].problem}


def test_a_leaderboard_measurement_stopped_by_the_limit_keeps_the_test_results(tmp_path, course):
    closed = (SOLUTIONS_DIR / "scattering_closed_form.glsl").read_text()
    entry = "    vec3 pa = eye + t_start * dir;\n"
    assert closed.count(entry) == 1
    # The same busy work for every pixel: the tests draw about 12 000 pixels, the leaderboard
    # many times as many (three views, 18 frames each, up to 160x120), so only the board runs
    # past the limit, each side by over twice (at 2400 steps the board took 7.4 s of CPU, under
    # the 8 s limit on idle cores). (A file may not read u_resolution to be slow on the board alone.)
    busy = f"    float x = dir.x;\n    for (int k = 0; k < {BUSY_STEPS}; ++k) {{\n{HEAVY_STEP}    }}\n"
    slow_on_the_board = closed.replace(entry, busy + "    t_end += 1e-30 * x;\n" + entry)
    folder = submission(tmp_path, {"scattering_closed_form.glsl": slow_on_the_board})
    grade = grade_submission(folder, ["scattering_closed_form"], time_limit=8, leaderboard=True,   # tests: 3 s
                             course=course)
    (closed_form,) = grade.assignments
    assert (closed_form.score, closed_form.problem) == (100, "")
    assert closed_form.measurement["frame_ms"] is None
    assert closed_form.measurement["note"] == ("not measured: time limit of 8 s exceeded: stopped after 8 CPU "
                                               "seconds (an endless loop, or far too much work per pixel?)")
