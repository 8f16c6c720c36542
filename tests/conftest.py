"""What many test files share, built once per test session: the OpenGL context, one cache of
solution renders, probe sets and float64 references, the student release, the solutions' grade and the Gradescope autograder
unpacked as Gradescope runs it (each of the last three takes seconds to minutes to make)."""
import json
import os
import shutil
import subprocess
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

# One BLAS thread in the test process and in every process it starts, set before numpy loads
# (as the grader sets it for its workers): on two cores OpenBLAS's threads spin against
# llvmpipe's and the workers' (numpy's Gauss-Legendre nodes of order 256 take 0.25 s of CPU
# with two threads, 0.012 s with one).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest

from framework.gl_context import create_context, make_current
from framework.renderer import Renderer


@pytest.fixture(scope="session")
def ctx():
    context = create_context()
    yield context
    context.release()


@pytest.fixture(scope="session")
def solution_renderer(ctx):
    """Renders with the reference solutions."""
    return Renderer(ctx)


@pytest.fixture(autouse=True)
def session_context_current(request):
    """Tests that use the session's context get it current: commands under test make and
    release contexts of their own."""
    if {"ctx", "solution_renderer"} & set(request.fixturenames):
        make_current(request.getfixturevalue("ctx"))


@pytest.hookimpl(tryfirst=True)
def pytest_fixture_setup(fixturedef, request):
    """A fixture made on the session's context is made with it current: a module's fixture is made
    before the autouse one above, and after a test with a context of its own its GL objects would
    belong to that one."""
    if "ctx" in fixturedef.argnames:
        make_current(request.getfixturevalue("ctx"))


# The session's slow builds (a release, a grade, an archive): under pytest-xdist every test
# that uses one runs in the same process, so that each is made once (xdist starts that group
# first, as its largest unit of work). The course is a value each process makes for itself
# in no time: its tests (the hint mutants among them) run in either process.
SHARED_BUILDS = {"student_release_summary", "student_release", "graded_solutions", "autograder",
                 "autograder_without_leaderboard", "autograded_solutions"}


# Modules whose tests share what a fixture or cache of the module makes once (the window's
# tours under Xvfb, the benchmark's quick run, the chooser's error models, the leaderboard's
# float64 views): each runs in one process too, or both would make it.
SHARED_MODULES = {"test_demo.py", "test_demo_antialias.py", "test_bench.py", "test_accuracy.py",
                  "test_leaderboard.py"}


def pytest_collection_modifyitems(items):
    for item in items:
        if SHARED_BUILDS & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.xdist_group("shared-builds"))
        elif item.path.name in SHARED_MODULES:
            item.add_marker(pytest.mark.xdist_group(item.path.stem))
    # The slow builds' tests first: xdist hands out its units of work largest first and, of
    # those as large, the first collected; the longest unit then starts at once.
    items.sort(key=lambda item: not SHARED_BUILDS & set(getattr(item, "fixturenames", ())))


def run_folder(tmp_path_factory, name: str) -> Path:
    """A folder shared by every process of this test run (each pytest-xdist worker has a
    basetemp of its own inside the run's)."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent
    folder = root / name
    folder.mkdir(exist_ok=True)
    return folder


@pytest.fixture(scope="session", autouse=True)
def reference_cache(tmp_path_factory):
    """One cache of solution renders for the whole run, shared with every process the tests
    start (ATMOS_CACHE, written atomically); and one cache of compiled Python for those
    processes, outside the folders they run in (PYTHONPYCACHEPREFIX, written:
    PYTHONDONTWRITEBYTECODE cleared), so that a release graded by one test is still all text for
    the next while no worker compiles the framework, numpy or moderngl again (the first one
    writes them, about 1 s once; each later worker starts 0.1 s sooner)."""
    names = ("ATMOS_CACHE", "PYTHONPYCACHEPREFIX", "PYTHONDONTWRITEBYTECODE")
    saved = {name: os.environ.get(name) for name in names}
    os.environ["ATMOS_CACHE"] = str(run_folder(tmp_path_factory, "atmos-cache"))
    os.environ["PYTHONPYCACHEPREFIX"] = str(run_folder(tmp_path_factory, "pycache"))
    os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    yield Path(os.environ["ATMOS_CACHE"])
    for name, value in saved.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


@pytest.fixture(scope="session")
def probe_sets(reference_cache):
    """make_probe(name, seed) read through the run's cache of probe sets, which the grades of
    the run fill as they draw them (grading/probe_cache.py: the same arrays to the bit,
    tests/test_probe_cache.py), so that a set is drawn once a run."""
    from framework.grading.probe_cache import cached_probe
    return lambda name, seed=0: cached_probe(reference_cache, name, seed)


@pytest.fixture(scope="session")
def float64_references(reference_cache):
    """The float64 references of the run (measurement.ReferenceCache), kept in its cache folder
    where `atmos render`'s chooser keeps those it renders (choice_cache.REFERENCES), so that a
    view several test files or choosers compare with (the presets at 64x48, 48x36 and 32x24)
    is rendered once a run: the same float64 arrays."""
    from framework.choice_cache import REFERENCES
    from framework.measurement import ReferenceCache
    return ReferenceCache(reference_cache / REFERENCES)


@pytest.fixture(scope="session")
def float64_renders(float64_references):
    """reference.render(scene, width, height) from the run's float64 references."""
    return float64_references.get


@pytest.fixture(scope="session")
def course(reference_cache):
    """The staff repository's course under this run's environment, as `atmos` makes it."""
    from framework.grading.course import Course
    return Course.from_environment()


@pytest.fixture(scope="session")
def student_release_summary(tmp_path_factory, course):
    """The student release (`atmos release`), made once: its ReleaseSummary. Tests may run
    commands in it and add folders of their own; none may change its files."""
    from framework.course import release
    return release.make_release(tmp_path_factory.mktemp("student") / "release", course=course)


@pytest.fixture(scope="session")
def student_release(student_release_summary) -> Path:
    """The student release's folder."""
    return student_release_summary.folder


@pytest.fixture(scope="session")
def graded_solutions(course):
    """The reference solutions graded by `atmos grade`'s library call, every assignment."""
    from framework.grading.runner import grade_submission
    from framework.layout import SOLUTIONS_DIR
    return grade_submission(SOLUTIONS_DIR, course=course)


# The probe seed of the session's autograder archive (not the course's default).
AUTOGRADER_SEED = 12345


@dataclass(frozen=True)
class Autograder:
    """The Gradescope autograder archive (`atmos gradescope`, ROOT/autograder.zip), unpacked as
    Gradescope does: the archive in ROOT/source/ with its files' modes, run_autograder copied
    to ROOT."""
    root: Path
    seed: int                   # the probe seed it was made with

    @property
    def archive(self) -> Path:
        return self.root / "autograder.zip"

    def run(self, submission: dict[str, bytes]) -> dict:
        """Lay out ROOT/submission like Gradescope, run ROOT/run_autograder, read the results."""
        for folder in ("submission", "results"):
            shutil.rmtree(self.root / folder, ignore_errors=True)
            (self.root / folder).mkdir()
        for name, data in submission.items():
            (self.root / "submission" / name).write_bytes(data)
        process = subprocess.run([str(self.root / "run_autograder")], cwd=self.root, capture_output=True,
                                 text=True, timeout=600, env={**os.environ, "AUTOGRADER_ROOT": str(self.root),
                                                              "ATMOS_PYTHON": sys.executable})
        assert process.returncode == 0, process.stdout + process.stderr
        return json.loads((self.root / "results" / "results.json").read_text())


def unpacked_autograder(root: Path, leaderboard: bool) -> Autograder:
    from framework.course import gradescope
    gradescope.make_autograder(root / "autograder.zip", probe_seed=AUTOGRADER_SEED, leaderboard=leaderboard)
    with zipfile.ZipFile(root / "autograder.zip") as zf:
        zf.extractall(root / "source")
        for info in zf.infolist():
            os.chmod(root / "source" / info.filename, (info.external_attr >> 16) & 0o777)
    shutil.copy2(root / "source" / "run_autograder", root / "run_autograder")
    return Autograder(root, AUTOGRADER_SEED)


@pytest.fixture(scope="session")
def autograder(tmp_path_factory, reference_cache) -> Autograder:
    """The autograder archive made once, with probe seed AUTOGRADER_SEED, and unpacked."""
    return unpacked_autograder(tmp_path_factory.mktemp("autograder"), leaderboard=True)


@pytest.fixture(scope="session")
def autograder_without_leaderboard(tmp_path_factory, reference_cache) -> Autograder:
    """The same archive made with `atmos gradescope --no-leaderboard`: the grade alone, for
    tests of scores (the leaderboard's timed frames are most of a correct submission's time)."""
    return unpacked_autograder(tmp_path_factory.mktemp("autograder-no-board"), leaderboard=False)


@pytest.fixture(scope="session")
def autograded_solutions(autograder) -> dict:
    """Gradescope's results.json for the reference solutions uploaded as loose files."""
    from framework.layout import SOLUTIONS_DIR
    return autograder.run({p.name: p.read_bytes() for p in SOLUTIONS_DIR.glob("*.glsl")})
