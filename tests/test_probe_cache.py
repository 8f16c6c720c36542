"""The run-wide cache of the live reference's probe sets (grading/probe_cache.py): a hit is the
set make_probe draws, to the bit; another seed or other sources miss; a damaged or foreign
file is drawn again; stored expected data never reads it."""
import dataclasses
import json
import re
import shutil
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from framework.grading import probe_cache
from framework.grading.course import Course
from framework.grading.expected import ExpectedSource
from framework.grading.probe_cache import FOLDER, cached_probe, probe_key
from framework.grading.probes import PROBES, ProbeSet, make_probe, probe_arrays
from framework.grading.spec import load_specs
from framework.layout import PACKAGE_DIR
from framework.source_digest import PYTHON_SUFFIXES, framework_digest, source_files
from framework.scene import preset

# Cheap probes drawn from the reference and its models: a table's scene and field, a scale
# fit, per-case scales, roots, a note, another world's scene, in-scattering.
ROUND_TRIP = ("density_profile", "chapman_depth_thick_atmosphere", "ray_sphere_far_camera",
              "optical_depth_closed_form_follows_scale", "optical_depth_lut_paths", "in_scattering_slow_sunlit")
SEED = 5


def assert_equal(a, b, where: str) -> None:
    """a is b to the bit: arrays by dtype, shape and values; containers item by item."""
    assert type(a) is type(b), where
    if isinstance(b, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b), where
    elif isinstance(b, dict):
        assert list(a) == list(b), where
        for key in b:
            assert_equal(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(b, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_equal(x, y, f"{where}[{i}]")
    else:
        assert a == b, where


def assert_same(got: ProbeSet, want: ProbeSet) -> None:
    for field in dataclasses.fields(ProbeSet):
        assert_equal(getattr(got, field.name), getattr(want, field.name), field.name)


def is_set(value, default) -> bool:
    """Whether a field's value is away from its default (a container: not empty)."""
    if default is None:
        return value is not None
    if isinstance(default, (np.ndarray, list, tuple, dict)):
        return len(value) > 0
    return value != default


class Draws:
    """make_probe as the cache calls it, counted."""

    def __init__(self):
        self.names = []

    def __call__(self, name, seed):
        self.names.append(name)
        return make_probe(name, seed)


@pytest.fixture
def draws(monkeypatch) -> Draws:
    counter = Draws()
    monkeypatch.setattr(probe_cache, "make_probe", counter)
    return counter


def test_every_field_of_a_probe_set_survives_the_cache(tmp_path, monkeypatch, probe_sets):
    """A probe set with every field away from its default, made by hand; a field added to
    ProbeSet since is checked on the first probe of the registry that sets it (where none does,
    there is nothing a cache could lose), as the run draws it under seed 7 for the seed tests."""
    made = dataclasses.replace(make_probe("optical_depth_lut_paths", SEED), light_samples=3, sample_ladder=(2, 4, 8),
                               scale=np.array([1.0, 2.5]), scale_name="the radius", note="a note", roots=True,
                               scale_fit=(0.25, -0.00287, 0.459), table_scene=preset("real_earth"),
                               scene=preset("twilight"), table_field=(0.5, 1.0, 2.0, 3.0),
                               course_expected={"ESun 20": np.array([[1.0], [2.0]])})
    defaults = ProbeSet([], "", [], np.zeros((0, 1)), [])
    fields = [f.name for f in dataclasses.fields(ProbeSet)]
    unset = [f for f in fields if not is_set(getattr(made, f), getattr(defaults, f))]
    sets = [made]
    for name in PROBES if unset else ():
        drawn = probe_sets(name, 7)
        if any(is_set(getattr(drawn, f), getattr(defaults, f)) for f in unset):
            sets.append(drawn)
            unset = [f for f in unset if not is_set(getattr(drawn, f), getattr(defaults, f))]
        if not unset:
            break
    for i, probe_set in enumerate(sets):
        monkeypatch.setattr(probe_cache, "make_probe", lambda name, seed: probe_set)
        cached_probe(tmp_path, f"set{i}", SEED)
        monkeypatch.setattr(probe_cache, "make_probe", None)        # the second call must read the file
        assert_same(cached_probe(tmp_path, f"set{i}", SEED), probe_set)


@pytest.mark.parametrize("name", ROUND_TRIP)
def test_a_cache_hit_is_the_probe_set_make_probe_draws(tmp_path, draws, name):
    fresh = make_probe(name, SEED)
    assert_same(cached_probe(tmp_path, name, SEED), fresh)
    assert draws.names == [name]
    assert_same(cached_probe(tmp_path, name, SEED), fresh)
    assert draws.names == [name]            # read back, not drawn again


def test_another_seed_or_other_sources_miss_and_replace_only_their_own(tmp_path, draws):
    name = "ray_sphere_far_camera"
    cached_probe(tmp_path, name, SEED, sources="a")
    cached_probe(tmp_path, name, SEED + 1, sources="a")
    cached_probe(tmp_path, name, SEED, sources="a")
    assert draws.names == [name] * 2
    cached_probe(tmp_path, name, SEED, sources="b")
    assert draws.names == [name] * 3
    kept = sorted(p.name for p in (tmp_path / FOLDER).iterdir())
    assert kept == sorted([f"{name}-{SEED}-{probe_key(name, SEED, 'b')}.npz",
                           f"{name}-{SEED + 1}-{probe_key(name, SEED + 1, 'a')}.npz"])


def test_a_set_being_drawn_is_waited_for_not_drawn_again(tmp_path, monkeypatch):
    """Two graders asking for the same set at once: the second waits for the first's and reads
    it (each open of the lock file is locked apart, as another process's would be)."""
    names = []

    def slow_draw(name, seed):
        names.append(name)
        time.sleep(0.3)                 # long enough that the other asks while this one draws
        return make_probe(name, seed)
    monkeypatch.setattr(probe_cache, "make_probe", slow_draw)
    name = "ray_sphere_far_camera"
    with ThreadPoolExecutor(max_workers=2) as pool:
        first, second = pool.map(lambda _: cached_probe(tmp_path, name, SEED, sources="a"), range(2))
    assert names == [name]
    assert_same(first, second)


def test_a_lock_held_too_long_is_waited_for_a_bounded_time_then_the_set_is_drawn(tmp_path, monkeypatch, draws):
    """A holder stopped or stuck (another grader suspended with Ctrl-Z) costs the others at most
    MAKER_WAIT_S: then each draws the set itself."""
    import fcntl
    from framework import cache_file
    monkeypatch.setattr(cache_file, "MAKER_WAIT_S", 0.2)
    name = "ray_sphere_far_camera"
    locks = tmp_path / f"{FOLDER}-locks"
    locks.mkdir()
    with open(locks / f"{name}-{SEED}.lock", "a") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        started = time.monotonic()
        assert_same(cached_probe(tmp_path, name, SEED, sources="a"), make_probe(name, SEED))
        assert 0.2 <= time.monotonic() - started < 5.0 and draws.names == [name]


def test_a_cache_folder_that_cannot_hold_files_costs_only_the_time(tmp_path, draws):
    """Under a path through a file: no lock, no stored set, the set drawn each time."""
    (tmp_path / "a file").write_text("")
    cache = tmp_path / "a file" / "cache"
    name = "ray_sphere_far_camera"
    for _ in range(2):
        assert_same(cached_probe(cache, name, SEED, sources="a"), make_probe(name, SEED))
    assert draws.names == [name, name]


@pytest.mark.parametrize("damage", ["truncated", "empty", "not a zip", "another key"])
def test_a_damaged_or_foreign_file_is_drawn_again_and_replaced(tmp_path, draws, damage):
    name, other = "ray_sphere_far_camera", "ray_sphere_inside"
    cached_probe(tmp_path, name, SEED)
    cached_probe(tmp_path, other, SEED)
    [path] = (tmp_path / FOLDER).glob(f"{name}-*.npz")
    [other_path] = (tmp_path / FOLDER).glob(f"{other}-*.npz")
    data = path.read_bytes()
    path.write_bytes({"truncated": data[:len(data) // 2], "empty": b"", "not a zip": b"PK\x03\x04" + data[:100],
                      "another key": other_path.read_bytes()}[damage])
    assert_same(cached_probe(tmp_path, name, SEED), make_probe(name, SEED))
    assert draws.names == [name, other, name]
    cached_probe(tmp_path, name, SEED)      # written whole again: read back
    assert draws.names == [name, other, name]


def test_the_sources_are_the_framework_s_python_and_scene_files(tmp_path):
    files = {p.relative_to(PACKAGE_DIR).as_posix() for p in source_files(PACKAGE_DIR, PYTHON_SUFFIXES)}
    assert {"reference.py", "scene.py", "grading/probes/base.py", "grading/probes/cases.py",
            "grading/probes/scattering_slow.py", "grading/closed_form.py", "scenes/noon_horizon.toml"} <= files
    root = tmp_path / "framework"
    shutil.copytree(PACKAGE_DIR / "grading" / "probes", root / "grading" / "probes",
                    ignore=shutil.ignore_patterns("__pycache__"))
    (root / "scenes").mkdir()
    (root / "scenes" / "a.toml").write_text("x = 1\n")
    (root / "__pycache__").mkdir()
    digests = [framework_digest(root)]
    (root / "__pycache__" / "cases.cpython.pyc").write_bytes(b"compiled")
    digests.append(framework_digest.__wrapped__(root))
    (root / "grading" / "probes" / "cases.py").write_text("# edited\n", encoding="utf-8")
    digests.append(framework_digest.__wrapped__(root))
    (root / "scenes" / "a.toml").write_text("x = 2\n")
    digests.append(framework_digest.__wrapped__(root))
    assert digests[0] == digests[1] and len(set(digests)) == 3


def test_stored_expected_data_is_read_never_the_cache(tmp_path):
    """A release's probe sets come from its data even where the cache holds the live ones."""
    name = "ray_sphere_far_camera"
    live = cached_probe(tmp_path / "cache", name, 0)
    stored = dataclasses.replace(live, expected=live.expected + 1.0)
    (tmp_path / "data" / "probes").mkdir(parents=True)
    with open(tmp_path / "data" / "probes" / f"{name}.npz", "wb") as file:
        np.savez(file, **probe_arrays(stored))
    (tmp_path / "data" / "manifest.json").write_text(json.dumps({"format": 1, "probes": {name: f"probes/{name}.npz"}}))
    before = sorted((tmp_path / "cache" / FOLDER).iterdir())
    served = ExpectedSource(tmp_path / "data", tmp_path / "cache").probe(name, 0)
    assert_same(served, stored)
    assert sorted((tmp_path / "cache" / FOLDER).iterdir()) == before


def test_the_course_s_live_source_caches_in_the_course_s_cache_folder(tmp_path):
    assert Course(cache_dir=tmp_path).expected_source().cache_dir == tmp_path
    assert Course(cache_dir=tmp_path, expected_folder=tmp_path / "data").expected_source().cache_dir is None


def test_the_solutions_grade_stored_each_probe_in_the_run_s_cache(course, graded_solutions, reference_cache):
    """Every worker of the session's grade (and of the run's other grades) shares one folder,
    the one the tests point ATMOS_CACHE at, never the user's ~/.cache."""
    assert course.cache_dir == reference_cache and graded_solutions.assignments
    probes = {t.probe for spec in load_specs().values() for t in spec.tests if t.kind == "probe"}
    stored = {p.name.split("-")[0] for p in (reference_cache / FOLDER).glob(f"*-{course.seed}-*.npz")}
    assert probes and probes <= stored


def test_only_the_conftest_points_the_run_s_processes_at_a_cache_folder():
    """A test module that set ATMOS_CACHE for its process's session would split the run's one
    cache in two (monkeypatch.setenv, undone after its test, is the way for a test's own)."""
    tests = Path(__file__).parent
    setting = [path.name for path in tests.glob("*.py") if path.name != "conftest.py"
               and re.search(r"environ\[\s*[\"']ATMOS_CACHE[\"']\s*\]\s*=", path.read_text(encoding="utf-8"))]
    assert setting == []
