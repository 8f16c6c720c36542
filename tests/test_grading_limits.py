"""The grader's limits on a worker: CPU seconds and address space, the same under any load; the
wall-clock backstop; a worker killed by a signal; the fork server that starts the workers, and
the spawned workers that stand in when it cannot."""
import dataclasses
import errno
import functools
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from framework.grading import fork_server, runner
from framework.grading.runner import grade_submission
from framework.grading.spec import load_specs
from framework.layout import SOLUTIONS_DIR

START_WORKER, RUN_LIMITED = runner.start_worker, runner.run_limited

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


# -- how a worker is started: forked by the fork server, or spawned when it cannot be -------------

def recorded_starts(monkeypatch) -> list:
    """The worker handles the runner starts (a ForkedWorker or a SpawnedWorker each), in order."""
    started = []

    def start_worker(*args):
        started.append(START_WORKER(*args))
        return started[-1]

    monkeypatch.setattr(runner, "start_worker", start_worker)
    return started


def waiting_course(course, tmp_path: Path, wall_clock_factor: float = 2.0) -> tuple:
    """A course whose stored stub of camera.glsl is a FIFO nobody writes: its worker waits in
    open() without using CPU, until the wall-clock backstop (the factor times a time limit of 1 s)."""
    stubs = tmp_path / "expected" / "stubs"
    stubs.mkdir(parents=True)
    os.mkfifo(stubs / "camera.glsl")
    waiting = dataclasses.replace(course, expected_folder=tmp_path / "expected", wall_clock_factor=wall_clock_factor)
    return waiting, stubs / "camera.glsl"


def has_reader(fifo: Path) -> bool:
    """Whether a process has `fifo` open for reading (or is opening it)."""
    try:
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
    except OSError as exc:
        assert exc.errno == errno.ENXIO
        return False
    return True


def when_read(fifo: Path, started: list, action) -> threading.Thread:
    """Runs `action()` in a thread once the runner has started a worker and it is opening
    `fifo` (within 30 s)."""
    def wait_and_act():
        deadline = time.monotonic() + 30
        while not (started and has_reader(fifo)) and time.monotonic() < deadline:
            time.sleep(0.02)
        action()

    thread = threading.Thread(target=wait_and_act)
    thread.start()
    return thread


@pytest.mark.parametrize("forked", [True, False])
def test_a_worker_that_waits_is_stopped_by_the_wall_clock(tmp_path, course, monkeypatch, forked):
    waiting, fifo = waiting_course(course, tmp_path, wall_clock_factor=0.5)
    started = recorded_starts(monkeypatch)
    if not forked:
        monkeypatch.setattr(runner, "run_limited", functools.partial(RUN_LIMITED, forked=False))
    graded = runner.run_worker(load_specs()["camera"], SOLUTIONS_DIR, None, 1, course=waiting)
    assert graded.problem == ("time limit of 1 s exceeded: the assignment was stopped after 0.5 s of waiting "
                              "(an endless loop, or far too much work per pixel?)")
    assert graded.score == 0 and 0.5 <= graded.seconds < 20
    assert [type(worker).__name__ for worker in started] == ["ForkedWorker" if forked else "SpawnedWorker"]
    assert not has_reader(fifo)                  # the worker is gone: it was killed, not left waiting


def test_a_worker_killed_by_a_signal_gets_one_line(tmp_path, course, monkeypatch):
    waiting, fifo = waiting_course(course, tmp_path)
    started = recorded_starts(monkeypatch)
    thread = when_read(fifo, started, lambda: os.kill(started[0].pid, signal.SIGTERM))
    graded = runner.run_worker(load_specs()["camera"], SOLUTIONS_DIR, None, 1, course=waiting)
    thread.join()
    assert graded.problem == "the grader stopped with signal SIGTERM on this assignment"
    assert {t.output for t in graded.tests} == {graded.problem} and graded.score == 0
    assert [type(worker).__name__ for worker in started] == ["ForkedWorker"]


@pytest.mark.parametrize("end", [signal.SIGKILL, signal.SIGSTOP], ids=["killed", "stopped"])
def test_a_fork_server_that_dies_or_stops_under_a_worker_costs_the_grade_nothing(tmp_path, course, monkeypatch, end):
    """The server killed, or stopped, while its worker waits: the worker is killed (by the
    grader as the server dies, by the backstop under a stopped one, whose report the grader
    then waits for 0.5 s) and the assignment run again, spawned, until the backstop stops that
    one too."""
    waiting, fifo = waiting_course(course, tmp_path)
    started = recorded_starts(monkeypatch)
    servers = fork_server.ForkServers()
    monkeypatch.setattr(fork_server, "SERVERS", servers)
    monkeypatch.setattr(fork_server, "REPORT_SECONDS", 0.5)
    signalled = []
    try:
        thread = when_read(fifo, started, lambda: [(s.process.send_signal(end), signalled.append(s))
                                                   for s in servers.servers.values()])
        graded = runner.run_worker(load_specs()["camera"], SOLUTIONS_DIR, None, 1, course=waiting)
        thread.join()
    finally:
        servers.close_all()
    assert len(signalled) == 1 and signalled[0].process.returncode == -signal.SIGKILL
    assert [type(worker).__name__ for worker in started] == ["ForkedWorker", "SpawnedWorker"]
    assert graded.problem.startswith("time limit of 1 s exceeded: the assignment was stopped after 2 s")
    assert not has_reader(fifo) and not servers.servers


def test_the_grade_is_the_same_forked_spawned_and_after_the_server_died(tmp_path, course, monkeypatch):
    folder = submission(tmp_path, {"camera.glsl": NO_ASPECT_CAMERA})
    started = recorded_starts(monkeypatch)
    servers = fork_server.ForkServers()
    monkeypatch.setattr(fork_server, "SERVERS", servers)
    tests = lambda: [(t.name, t.score, t.status, t.output)
                     for t in grade_submission(folder, ["camera"], course=course).assignments[0].tests]
    try:
        forked = tests()
        (server,) = servers.servers.values()
        server.process.kill()
        server.process.wait()
        after_its_death = tests()                   # a new server forks this one
        monkeypatch.setattr(fork_server, "MODULE", "framework.grading.no_such_module")
        servers.close_all()
        spawned = tests()                           # no server starts: spawned
    finally:
        servers.close_all()
    assert [type(worker).__name__ for worker in started] == ["ForkedWorker", "ForkedWorker", "SpawnedWorker"]
    assert forked == after_its_death == spawned
    assert 0 < sum(t[1] for t in forked) < 100                 # a grade with points won and lost


# The libraries a process maps once it has made an OpenGL context (EGL, the GL dispatch, Mesa's
# driver and its LLVM): a process must not fork after that.
GL_LIBRARY = re.compile(r"/lib(EGL|GL\w*|LLVM[-\w]*)\.so|/dri/\w+_dri\.so")


def gl_libraries(pid: int | str) -> set[str]:
    return set(GL_LIBRARY.findall(Path(f"/proc/{pid}/maps").read_text()))


def test_the_fork_server_forks_without_a_gl_library_or_a_second_thread(ctx, course, monkeypatch):
    assert "EGL" in gl_libraries("self")                 # this process has made a context: the test sees it
    servers = fork_server.ForkServers()
    monkeypatch.setattr(fork_server, "SERVERS", servers)
    try:
        graded = grade_submission(SOLUTIONS_DIR, ["camera"], course=course).assignments[0]
        (server,) = servers.servers.values()
        assert gl_libraries(server.process.pid) == set()        # after it has preloaded and forked
        assert os.listdir(f"/proc/{server.process.pid}/task") == [str(server.process.pid)]
    finally:
        servers.close_all()
    assert graded.score == graded.max_score


def test_one_server_forks_for_courses_that_differ_only_in_what_no_import_reads(tmp_path, course, monkeypatch):
    """The course's variables and pytest's test name differ between requests of one server (each
    child sets them); a variable read when Python starts may not, and gets a server of its own."""
    servers = fork_server.ForkServers()
    monkeypatch.setattr(fork_server, "SERVERS", servers)
    folder = tmp_path / "assignments"
    folder.mkdir()
    environment = dict(course.environment)
    problems = []
    try:
        for changes in ({"PYTEST_CURRENT_TEST": "one"}, {"PYTEST_CURRENT_TEST": "two", "ATMOS_PROBE_SEED": "3"},
                        {"PYTHONWARNINGS": "ignore"}):
            other = dataclasses.replace(course, environment=tuple({**environment, **changes}.items()))
            graded = runner.run_worker(load_specs()["camera"], folder, None, None, course=other)
            problems.append(graded.tests[0].output)
        assert len(servers.servers) == 2
    finally:
        servers.close_all()
    assert problems == ["assignments/camera.glsl is missing from the submission"] * 3
