"""What the tests compare a student's work with, where it comes from.

Probe tests compare with float64 values computed on the spot (grading/probes/) in the staff's
repository, and with the values stored with the cases in a release (ExpectedSource.probe serves
either); the LUT probes also bind
an optical-depth table built by the reference solution. Scene tests compare
with the solution's render, on the pixels where it differs from the render of the stub
(image_compare.py). Those come from one of two sources:

- the reference solutions (`solutions/`, the staff's repository and Gradescope): rendered on
  the grading machine and cached (reference_images.py); every other assignment of the program
  is the reference solution, so each assignment is graded in isolation;
- the stored expected data of a student release (framework/grading/expected/, written by
  `atmos release`): the solution's and the stub's renders of every public scene test, and the
  solution's optical-depth tables, as float32 arrays. There is no solution to use for the other
  assignments there, so the program is made of the student's own files (see worker.py).

Stored layout: manifest.json (format, the renderer that made the data, a fingerprint and the
file of each scene test, the tables, a SHA-256 of every file), scenes/ASSIGNMENT/TEST.npz
(arrays, H x W x 3: `expected` the solution's render, `stub` the render with the stub of the
assignment and the solutions of the others, `baseline` the render with every file a stub),
tables/KEY.npy (H x W), probes/PROBE.npz (each public probe's cases and expected values, so that
no float64 model of an assignment need ship: the closed form's stays with the staff),
stubs/FILE.glsl (the pristine stubs, for the students' own use and the compiler's signature
hints).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from ..lut import table_texture
from ..renderer import Renderer
from ..scene import Method, Scene, scene_to_toml
from .probe_cache import cached_probe
from .probes import ProbeSet, make_probe, probe_arrays, probe_from_arrays
from .reference_images import ReferenceImages
from .scene_draws import CourseDraw, course_draw
from .spec import Standin, interface_views, load_specs
from .standins import RECORDS, render_record, render_standin

EXPECTED_DIR = Path(__file__).resolve().parent / "expected"
FORMAT = 1
MANIFEST = "manifest.json"


class ExpectedDataError(RuntimeError):
    """Missing, damaged or out-of-date expected data; the message says what to do."""


def scene_fingerprint(scene: Scene, method: Method, width: int, height: int,
                      draw: CourseDraw = CourseDraw()) -> str:
    """What a stored scene image was rendered for: the scene, the method, the size and what it
    was drawn with besides the scene (scene_draws.course_draw: the factor on its table's depths,
    the coefficients of scale())."""
    parts = [scene_to_toml(scene), repr(method), f"{width}x{height}"]
    parts += [repr(draw.table_field)] if draw.table_field else []
    parts += [repr(draw.scale_fit)] if draw.scale_fit else []
    text = "\n".join(parts)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def table_key(scene: Scene, size: tuple[int, int]) -> str:
    """The optical-depth table depends on the planet, the atmosphere and the table size only."""
    text = repr((scene.planet.radius, dataclasses.astuple(scene.atmosphere), tuple(size)))
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text).strip("_")[:60]


@dataclass(frozen=True)
class ExpectedSource:
    """Where expected data comes from: `folder` None means the live reference solutions."""
    folder: Path | None = None
    # The course's cache folder (Course.cache_dir), where the live reference's probe sets are
    # kept for the run's other graders (probe_cache.py); None draws them afresh every time.
    cache_dir: Path | None = None

    @property
    def stored(self) -> bool:
        return self.folder is not None

    def describe(self) -> str:
        return "the reference solutions" if self.folder is None else f"the stored expected data in {self.folder}"

    def stub_text(self, file: str) -> str:
        """The pristine stub of an assignment file (the signatures a student must keep)."""
        if self.folder is None:
            from ..stubs import expected_stubs
            return expected_stubs()[file]
        path = self.folder / "stubs" / file
        try:
            return path.read_text(encoding="utf-8")
        except OSError:
            raise ExpectedDataError(f"{path} is missing: the expected data is incomplete") from None

    def is_stub(self, file: str, text: str) -> bool:
        """Whether `text` (a file as glsl.reader.decode reads it) is the pristine stub of `file`,
        read the same way. The grading process asks it before it starts a worker, so it opens
        only a stored stub that is a regular file."""
        from ..glsl.reader import ReadError, decode
        if self.folder is None:
            return text == self.stub_text(file)
        path = self.folder / "stubs" / file
        try:
            return path.is_file() and decode(path.read_bytes(), file).text == text
        except (OSError, ReadError):
            return False

    def probe(self, name: str, seed: int) -> ProbeSet:
        """The probe set `name` under the course seed `seed`: drawn and computed on the spot from
        the reference, or the one a release stores (drawn at seed 0 when it was made, the only
        seed a release grades with). The live ones are read from the course's cache folder
        where another grader of the run already drew them."""
        if self.folder is None:
            return make_probe(name, seed) if self.cache_dir is None else cached_probe(self.cache_dir, name, seed)
        entry = read_manifest(self.folder).get("probes", {}).get(name)
        if entry is None:
            raise ExpectedDataError(f"no stored cases for the probe {name!r}: the spec and the expected data "
                                    f"are from different releases")
        with np.load(self.folder / entry) as data:
            return probe_from_arrays(data)

    def open(self, ctx: moderngl.Context, stub_dir: Path, references: ReferenceImages,
             views: dict[str, frozenset[str]] | None = None):
        """`views`: what the stub's program sees of the other files (spec.interface_views)."""
        if self.folder is None:
            return LiveExpected(ctx, stub_dir, references, views)
        return StoredExpected(ctx, self.folder)


class LiveExpected:
    """The reference solutions, rendered on this machine (cached by ReferenceImages)."""

    def __init__(self, ctx: moderngl.Context, stub_dir: Path, references: ReferenceImages,
                 views: dict[str, frozenset[str]] | None = None):
        self.solution = Renderer(ctx)
        self.stub = Renderer(ctx, stub_dir, views)
        self.references = references
        self._records: dict[tuple, dict[str, np.ndarray]] = {}

    def table(self, scene: Scene, size: tuple[int, int]) -> moderngl.Texture:
        return self.solution.tables.get(scene, size)

    def records(self, assignment: str, test_name: str, scene: Scene, method: Method,
                width: int, height: int) -> dict[str, np.ndarray]:
        """The reference's records for a stand-in scene test (standins.py)."""
        key = (scene_fingerprint(scene, method, width, height),)
        if key not in self._records:
            self._records[key] = render_record(self.solution, scene, method, width, height)
        return self._records[key]

    def images(self, assignment: str, test_name: str, scene: Scene, method: Method, width: int, height: int,
               standin: Standin | None = None, draw: CourseDraw = CourseDraw()
               ) -> tuple[np.ndarray, np.ndarray, None]:
        """(the solution's render, the stub's render, no baseline), HDR float32; see
        image_compare.compare_images. An assignment with a `standin` (the first three) draws on
        a record of the reference instead of the later assignments (standins.py); `draw`: what
        both draw with besides the scene (scene_draws.course_draw)."""
        if standin is not None:
            records = self.records(assignment, test_name, scene, method, width, height)
            return tuple(render_standin(renderer, standin, records, scene, method, width, height)
                         for renderer in (self.solution, self.stub)) + (None,)
        return (self.references.get(self.solution, scene, method, width, height, draw),
                self.references.get(self.stub, scene, method, width, height, draw), None)


class StoredExpected:
    """The expected data of a release: nothing is rendered with a solution."""

    def __init__(self, ctx: moderngl.Context, folder: Path):
        self.ctx = ctx
        self.folder = folder
        self.manifest = read_manifest(folder)
        self._tables: dict[str, moderngl.Texture] = {}

    def table(self, scene: Scene, size: tuple[int, int]) -> moderngl.Texture:
        key = table_key(scene, size)
        if key not in self._tables:
            if key not in self.manifest["tables"]:
                raise ExpectedDataError(f"no stored optical-depth table for this atmosphere and size "
                                        f"{size[0]}x{size[1]}: make the release again")
            data = np.load(self.folder / self.manifest["tables"][key])
            self._tables[key] = table_texture(self.ctx, (data.shape[1], data.shape[0]), data)
        return self._tables[key]

    def images(self, assignment: str, test_name: str, scene: Scene, method: Method, width: int, height: int,
               standin: Standin | None = None, draw: CourseDraw = CourseDraw()
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(the solution's render, the stub's render, the untouched release's render), stored
        as they were drawn (on a record where the assignment has a `standin`; with `draw`)."""
        entry = self.manifest["scenes"].get(assignment, {}).get(test_name)
        if entry is None:
            raise ExpectedDataError(f"no stored images for {assignment}: {test_name!r}: the spec and "
                                    f"the expected data are from different releases")
        if entry["fingerprint"] != scene_fingerprint(scene, method, width, height, draw):
            raise ExpectedDataError(f"the stored images for {assignment}: {test_name!r} were made for "
                                    f"another scene, method or size than the spec now asks for")
        with np.load(self.folder / entry["file"]) as data:
            return data["expected"], data["stub"], data["baseline"]

    def records(self, assignment: str, test_name: str, scene: Scene, method: Method,
                width: int, height: int) -> dict[str, np.ndarray]:
        """The stored records of the reference for a stand-in scene test (standins.py)."""
        self.images(assignment, test_name, scene, method, width, height)     # checks the entry
        entry = self.manifest["scenes"][assignment][test_name]
        with np.load(self.folder / entry["file"]) as data:
            missing = [name for name in RECORDS if f"record_{name}" not in data]
            if missing:
                raise ExpectedDataError(f"the stored data for {assignment}: {test_name!r} has no record "
                                        f"{missing[0]!r}: make the release again")
            return {name: data[f"record_{name}"] for name in RECORDS}


def sha256_file(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def read_manifest(folder: Path) -> dict:
    path = folder / MANIFEST
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ExpectedDataError(f"cannot read {path} ({exc})") from None
    if manifest.get("format") != FORMAT:
        raise ExpectedDataError(f"{path}: format {manifest.get('format')!r}, this grader reads {FORMAT}")
    return manifest


def verify(folder: Path) -> list[str]:
    """Problems with a stored data set: missing files, checksums that do not match."""
    try:
        manifest = read_manifest(folder)
    except ExpectedDataError as exc:
        return [str(exc)]
    problems = []
    for name, digest in sorted(manifest["files"].items()):
        path = folder / name
        if not path.is_file():
            problems.append(f"{name} is missing")
        elif sha256_file(path) != digest:
            problems.append(f"{name} has been changed (checksum)")
    return problems


def write_expected(folder: Path, specs: dict, ctx: moderngl.Context, references: ReferenceImages,
                   cache_dir: Path | None = None) -> dict:
    """Store what the tests of `specs` (the public tests, for a release) need in place of the
    solutions: the solution's and the stub's render of every scene test, the optical-depth
    tables the probes bind, and the pristine stubs. Returns the manifest. With `cache_dir` (the
    course's cache folder) the probe sets are read through it: drawn once for the release and
    the run's graders alike (the same arrays, probe_cache.py)."""
    import tempfile
    from ..gl_context import renderer_name
    from ..stubs import expected_stubs
    stubs = expected_stubs()
    folder.mkdir(parents=True, exist_ok=True)
    manifest = {"format": FORMAT, "renderer": renderer_name(ctx), "scenes": {}, "tables": {}, "probes": {},
                "files": {}}
    solution = Renderer(ctx)
    for name, text in stubs.items():
        (folder / "stubs").mkdir(exist_ok=True)
        (folder / "stubs" / name).write_text(text, encoding="utf-8")
    specs_all = load_specs()
    with tempfile.TemporaryDirectory(prefix="atmos-stub-") as private:
        for assignment, spec in specs.items():
            stub_dir = Path(private) / assignment / "stub"
            stub_dir.mkdir(parents=True)
            (stub_dir / spec.file).write_text(stubs[spec.file], encoding="utf-8")
            views = interface_views(assignment, specs_all)
            live = LiveExpected(ctx, stub_dir, references, views)
            stub = live.stub
            untouched = Renderer(ctx, folder / "stubs", views)
            for test in spec.tests:
                if test.kind == "probe":
                    probe = ExpectedSource(None, cache_dir).probe(test.probe, 0)      # a release grades at seed 0
                    relative = f"probes/{test.probe}.npz"
                    (folder / "probes").mkdir(exist_ok=True)
                    with open(folder / relative, "wb") as file:
                        np.savez_compressed(file, **probe_arrays(probe))
                    manifest["probes"][test.probe] = relative
                    if probe.needs_table:
                        table_scene = probe.table_scene or probe.scene
                        key = table_key(table_scene, Method.table_size)
                        if key not in manifest["tables"]:
                            texture = solution.tables.get(table_scene, Method.table_size)
                            width, height = texture.size
                            data = np.frombuffer(texture.read(), dtype=np.float32).reshape(height, width)
                            relative = f"tables/{key}.npy"
                            (folder / "tables").mkdir(exist_ok=True)
                            np.save(folder / relative, data)
                            manifest["tables"][key] = relative
                    continue
                scene, method = test.preset_scene, test.render_method
                width, height = test.size
                draw = course_draw(test, spec.file, 0)          # a release grades at seed 0
                arrays = {}
                if spec.standin is not None:
                    records = live.records(assignment, test.name, scene, method, width, height)
                    arrays.update({f"record_{name}": records[name] for name in RECORDS})
                    expected, stub_image, baseline = (
                        render_standin(renderer, spec.standin, records, scene, method, width, height)
                        for renderer in (solution, stub, untouched))
                else:
                    expected, stub_image, baseline = (references.get(renderer, scene, method, width, height, draw)
                                                      for renderer in (solution, stub, untouched))
                relative = f"scenes/{assignment}/{slug(test.name)}.npz"
                (folder / relative).parent.mkdir(parents=True, exist_ok=True)
                with open(folder / relative, "wb") as file:
                    np.savez_compressed(file, expected=expected.astype(np.float32),
                                        stub=stub_image.astype(np.float32),
                                        baseline=baseline.astype(np.float32), **arrays)
                manifest["scenes"].setdefault(assignment, {})[test.name] = {
                    "file": relative, "fingerprint": scene_fingerprint(scene, method, width, height, draw)}
    for path in sorted(folder.rglob("*")):
        if path.is_file() and path.name != MANIFEST:
            manifest["files"][path.relative_to(folder).as_posix()] = sha256_file(path)
    (folder / MANIFEST).write_text(json.dumps(manifest, indent=1, sort_keys=True), encoding="utf-8")
    return manifest
