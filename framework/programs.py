"""Which GLSL files make a program, and how a scene specialises it."""
from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import moderngl
import numpy as np

from .layout import ASSIGNMENTS_DIR, SHADER_DIR, SOLUTIONS_DIR
from .methods import method_info
from .scene import Method, Scene
from .shader_program import compile_program
from .shader_source import ShaderLoader, SourceRoot


def source_roots(source: Path | None = None, release: bool = False) -> list[SourceRoot]:
    """Where includes are looked up, in order: `source` (a submission, `assignments/`), then
    `solutions/`, then the framework's fixed shaders. In a student `release` (the caller's
    course says so: Course.release) there is no solutions/, and without a source the student's
    own assignments/ stand in for the reference."""
    roots = []
    if source is None and release:
        source = ASSIGNMENTS_DIR
    if source is not None:
        roots.append(SourceRoot.of(source))
    if not release and (source is None or Path(source).resolve() != SOLUTIONS_DIR):
        roots.append(SourceRoot.of(SOLUTIONS_DIR))
    roots.append(SourceRoot.of(SHADER_DIR, "framework/shaders"))
    return roots


# Angle (radians) by which the planet's disc is widened before it is tested against the view
# frustum: far more than float32 rounding moves a ray, so a view judged sky-only never has a
# ground pixel.
GROUND_TEST_MARGIN = 1e-3
# Horizontal half-extent, in units of the vertical one, used when the image aspect is unknown:
# the frustum is then treated as unbounded sideways (conservative for any image).
UNKNOWN_ASPECT = 1e6


def _largest_cosine_on_arc(a: np.ndarray, c1: np.ndarray, c2: np.ndarray) -> float:
    """max of d.a over unit d on the great-circle arc from c1 to c2 (the cone of c1, c2)."""
    basis = np.stack([c1, c2], axis=1)                              # 3 x 2
    weights = np.linalg.lstsq(basis, a, rcond=None)[0]              # projection of a on the plane
    candidates = [float(np.dot(a, c1) / np.linalg.norm(c1)), float(np.dot(a, c2) / np.linalg.norm(c2))]
    if weights[0] >= 0.0 and weights[1] >= 0.0:
        projected = basis @ weights
        norm = float(np.linalg.norm(projected))
        if norm > 0.0:
            candidates.append(float(np.dot(a, projected) / norm))
    return max(candidates)


def view_may_see_planet(scene: Scene, aspect: float | None = None) -> bool:
    """Whether any primary ray of the camera can meet the planet.

    From the eye E (|E| = r >= Ri) the planet fills the cone of directions within
    alpha = asin(Ri / r) of -E / r (a half-space at r = Ri). The view frustum is the pyramid
    of f + x tan(fov/2) aspect right + y tan(fov/2) up', |x|, |y| <= 1; the direction of the
    pyramid closest to -E is -E itself when it lies inside, else a point of one of its four
    edges (great-circle arcs). The planet is seen iff that closest angle is below alpha,
    widened by GROUND_TEST_MARGIN; with the aspect unknown, the frustum is unbounded sideways."""
    c = scene.camera
    return _view_may_see_sphere(c.position, c.forward, c.up, c.fov_y, scene.planet.radius,
                                None if aspect is None else float(aspect))


@lru_cache(maxsize=256)
def _view_may_see_sphere(position, forward, up, fov_y, radius, aspect) -> bool:
    eye = np.asarray(position, dtype=np.float64)
    r = float(np.linalg.norm(eye))
    towards_centre = -eye / r
    sin_alpha = min(radius / r, 1.0)
    alpha = math.asin(sin_alpha) if sin_alpha < 1.0 else 0.5 * math.pi
    threshold = math.cos(min(alpha + GROUND_TEST_MARGIN, math.pi))
    forward = np.asarray(forward, dtype=np.float64)
    right = np.cross(forward, np.asarray(up, dtype=np.float64))
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    tan_half = math.tan(math.radians(fov_y) / 2.0)
    half_x = tan_half * (UNKNOWN_ASPECT if aspect is None else float(aspect))
    along = float(np.dot(towards_centre, forward))
    if (along > 0.0 and abs(float(np.dot(towards_centre, right))) <= half_x * along
            and abs(float(np.dot(towards_centre, true_up))) <= tan_half * along):
        return True
    corners = [forward + sx * half_x * right + sy * tan_half * true_up
               for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    closest = max(_largest_cosine_on_arc(towards_centre, corners[i], corners[(i + 1) % 4])
                  for i in range(4))
    return closest > threshold


# Angle (radians) by which the lit region is narrowed before deciding that no point of the view
# is in the planet's shadow: far more than float32 rounding moves a point.
SHADOW_TEST_MARGIN = 1e-3


def view_may_see_shadow(scene: Scene) -> bool:
    """Whether a point of a view segment can lie in the planet's shadow (P.s < 0 and within Ri
    of the sun axis), decided by the sun's angle from the camera's zenith alone.

    A shadowed point P has P.s < 0: it lies more than 90 degrees from the sun's direction.
    Every point of a view segment lies within alpha of the camera's direction E / |E|: from a
    camera in the air (|E| <= Ro) a chord that misses the ground spans at most
    acos(Ri / |E|) + acos(Ri / Ro) of the planet's circumference; from space, the segment
    starts within acos(Ro / |E|) of E's direction and spans at most 2 acos(Ri / Ro). So no
    point is in shadow when angle(E, s) + alpha < 90 degrees (less SHADOW_TEST_MARGIN)."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    r = float(np.linalg.norm(eye))
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    shell = math.acos(min(ri / ro, 1.0))
    if r <= ro:
        alpha = math.acos(min(ri / r, 1.0)) + shell
    else:
        alpha = math.acos(ro / r) + 2.0 * shell
    zenith = math.acos(max(-1.0, min(1.0, float(np.dot(eye / r, scene.sun.direction)))))
    return zenith + alpha >= 0.5 * math.pi - SHADOW_TEST_MARGIN


def view_may_see_sunlit_ground(scene: Scene) -> bool:
    """Whether a ground point the camera can see may be lit: dot(P, s) > 0 for some P on the
    planet within alpha = acos(Ri / |E|) of the camera's direction E / |E| (the cap of the
    planet seen from E). The cap's points lie at least angle(E, s) - alpha from the sun's
    direction, so none is lit when that is 90 degrees or more (less GROUND_TEST_MARGIN).
    Where none is, the ground shows only the air in front of it (it is opaque and dark), and
    the terrain is left out of the program (render.frag shades lit ground only)."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    r = float(np.linalg.norm(eye))
    alpha = math.acos(min(scene.planet.radius / r, 1.0))
    zenith = math.acos(max(-1.0, min(1.0, float(np.dot(eye / r, scene.sun.direction)))))
    return zenith - alpha < 0.5 * math.pi + GROUND_TEST_MARGIN


# The methods that read, for a camera low enough, a table drawn every frame for the camera's
# position (the precomputed table's slice at the camera, the sky-view table), and the highest
# camera altitude (fraction of T) at which they do; above it, their other path. Each path is
# a program of its own (CAMERA_TABLE): on a CPU driver the straight-line code of a branch not
# taken is paid by every pixel. The sky-view table's altitude is explained in framework/skyview.py.
CAMERA_TABLE_ALTITUDE = {"precomputed": 1.0, "skyview": 0.9}


def reads_camera_table(scene: Scene, method: Method) -> bool:
    """Whether this frame of the method reads the table drawn for the camera (CAMERA_TABLE)."""
    highest = CAMERA_TABLE_ALTITUDE.get(method.name)
    return highest is not None and scene.camera_altitude <= highest


# The methods that read, for a camera outside the atmosphere (above its top by this fraction of
# T at least, so that float32 finds every ray entering the air from outside), a table of the
# camera's rays drawn every frame (SPACE_TABLE; framework/skyview.py).
SPACE_TABLE_ABOVE = {"skyview": 1e-3}


def reads_space_table(scene: Scene, method: Method) -> bool:
    """Whether this frame of the method reads the table drawn for a camera in space (SPACE_TABLE)."""
    above = SPACE_TABLE_ABOVE.get(method.name)
    return above is not None and scene.camera_altitude > 1.0 + above


def scene_defines(scene: Scene, method: Method, aspect: float | None = None,
                  specialise: bool = True) -> dict[str, int]:
    """The defines that specialise render.frag: only the model the scene needs is compiled.
    HAS_TERRAIN only where the planet has terrain and the view (image aspect `aspect`, width
    over height; None: any) may meet it where it can be lit (view_may_see_sunlit_ground); HAS_MIE only where Km > 0; HAS_SHADOW, for a method
    that splits the view ray at the planet's shadow, only where a point of the view may be in
    it (view_may_see_shadow); CAMERA_TABLE where the frame reads a table drawn for the camera
    (reads_camera_table: a path, not a feature, so chosen with or without specialising), and
    SPACE_TABLE where it reads one drawn for a camera in space (reads_space_table), likewise;
    BONUS_FORM where the method is to be drawn by its bonus assignment's own functions
    (Method.bonus_form: the sky-view table's mapping of bonus C, as the grader renders it).
    `specialise=False` gives the unspecialised program, every feature compiled in (the
    benchmark's baseline)."""
    info = method_info(method.name)
    defines = {info.define: 1}
    if scene.planet.terrain and (not specialise or (view_may_see_planet(scene, aspect)
                                                    and view_may_see_sunlit_ground(scene))):
        defines["HAS_TERRAIN"] = 1
    if scene.atmosphere.mie > 0.0 or not specialise:
        defines["HAS_MIE"] = 1
    if info.shadow_split and (not specialise or view_may_see_shadow(scene)):
        defines["HAS_SHADOW"] = 1
    if reads_camera_table(scene, method):
        defines["CAMERA_TABLE"] = 1
    if reads_space_table(scene, method):
        defines["SPACE_TABLE"] = 1
    if method.bonus_form and info.bonus:
        defines["BONUS_FORM"] = 1
    return defines


def _stamps(paths) -> tuple:
    """(path, mtime, size) of each path: what an assembled source depends on."""
    stamps = []
    for path in paths:
        try:
            stat = path.stat()
        except OSError:
            stamps.append((path, None, None))
            continue
        stamps.append((path, stat.st_mtime_ns, stat.st_size))
    return tuple(stamps)


class ProgramCache:
    """Compiled programs keyed by their assembled source, so an edited file recompiles; and
    the assembled sources keyed by the request (file, defines, aliases), so that a program
    specialised per frame costs no assembly while no file it reads, and no folder it was
    looked up in, has changed (a file added to a folder may shadow one it read)."""

    def __init__(self, ctx: moderngl.Context, loader: ShaderLoader):
        self.ctx = ctx
        self.loader = loader
        self._programs: dict[tuple[str, str], moderngl.Program] = {}
        self._sources: dict[tuple, tuple[object, tuple]] = {}

    def _source(self, name: str, defines: dict[str, int] | None = None,
                aliases: dict[str, str] | None = None):
        """loader.load(name, defines, aliases), assembled again only where a file it depends
        on changed."""
        key = (name, tuple(sorted((defines or {}).items())), tuple(sorted((aliases or {}).items())))
        cached = self._sources.get(key)
        if cached is not None and _stamps(p for p, _, _ in cached[1]) == cached[1]:
            return cached[0]
        source = self.loader.load(name, defines, aliases)
        folders = dict.fromkeys(root.path for root in self.loader.roots)
        folders.update(dict.fromkeys(path.parent for path in source.files))
        self._sources[key] = (source, _stamps([*source.files, *folders]))
        return source

    def get(self, fragment: str, defines: dict[str, int] | None = None,
            aliases: dict[str, str] | None = None) -> moderngl.Program:
        """The program of fragment shader file `fragment` with the full-screen vertex shader."""
        return self._compiled(self._source(fragment, defines, aliases))

    def get_text(self, fragment_text: str, label: str,
                 defines: dict[str, int] | None = None) -> moderngl.Program:
        """The same for a fragment shader given as text, named `label` in messages."""
        return self._compiled(self.loader.load_text(fragment_text, label, defines))

    def _compiled(self, fragment_source) -> moderngl.Program:
        vertex_source = self._source("fullscreen.vert")
        key = (vertex_source.text, fragment_source.text)
        if key not in self._programs:
            self._programs[key] = compile_program(self.ctx, vertex_source, fragment_source)
        return self._programs[key]

    # False: compile every feature in, whatever the scene (the benchmark's baseline).
    specialise = True

    def scene_source(self, scene: Scene, method: Method, aspect: float | None = None):
        """The assembled render.frag for the scene, the method and the image aspect."""
        return self._source("render.frag", scene_defines(scene, method, aspect, self.specialise),
                            {"SCATTERING": method_info(method.name).scattering_file})

    def scene_program(self, scene: Scene, method: Method, aspect: float | None = None) -> moderngl.Program:
        return self._compiled(self.scene_source(scene, method, aspect))
