"""The sky-view table (Hillaire 2020): the sky's in-scattering by direction for the current
camera position, rendered every frame by a ray march and looked up per pixel.

For a camera in the air below SKYVIEW_MAX_ALTITUDE the table maps directions by the
framework's own texel mapping (framework/shaders/skyview_mapping.glsl: bonus assignment C's
layout, with coordinates that need no acos per pixel), or by bonus C's zenith angles for a
method in its bonus form (Method.bonus_form, as the grader renders bonus C's scenes); for a
camera outside the atmosphere it maps the
camera's rays by their impact parameter and azimuth (framework/shaders/skyview_space.glsl,
SPACE_TABLE), which resolve the small disc of a planet far away; in between, near the top of
the air, the method falls back to the ray march of assignment 5 (in_scattering_lut) per pixel.
Each path is a program of its own (framework/programs.py); `path(scene)` says which.
Bonus C's mapping between directions and texels, and its per-pixel lookup, are the handout's
(solutions/skyview.glsl; the student's own file in a grade); this module renders and binds the
table.
"""
from __future__ import annotations

import math

import moderngl
import numpy as np

from .programs import CAMERA_TABLE_ALTITUDE, ProgramCache, reads_space_table
from .scene import Method, Scene
from .uniforms import scene_uniforms, set_uniforms

SKYVIEW_SIZE = (192, 108)      # texels: longitude x latitude (Hillaire's; latitude even)
# The framework's own camera table (skyview_mapping.glsl): texels s x latitude. Its
# longitude resolves the sky with fewer columns than bonus C's: measured at 256x256 against the
# float64 reference at N = 16 (skyview_march.glsl), 96 columns give the mean errors over the
# displayed pixels of 128 to 0.001% on noon_horizon, sunset, twilight, into_the_sun and grazing
# (0.165%, 0.067%, 0.754%, 0.162%, 0.103%), and at 64x48, N = 64, 0.011-0.059% on the four clear
# presets and 0.480% on twilight, against bonus C's 192x108 0.016-0.093% and 0.507%; 96 rows
# give sunset 0.070%, 84 rows 0.076%.
MAPPED_SIZE = (96, 108)
# The table from space (skyview_space.glsl): azimuth columns x impact parameter rows. The
# columns' diamond azimuth spaces them within 2x of even over [0, pi], so that the terminator
# on the side away from the sun is resolved as the sun's side is, and the rows can hold more of
# the texels: measured at 256x256 against the float64 reference (N = 16, skyview_march.glsl),
# the mean error over the displayed pixels of from_space, far_away and terminator is 0.127%,
# 0.282% and 0.524% at 128x128, in four fifths of the texels of bonus C's 192x108 with its
# folded azimuth and assignment 5's march (0.150%, 0.336%, 0.53%); 96x144 0.122%, 0.267%,
# 0.579% (terminator's day-night line, at 90 degrees of azimuth, wants the columns);
# 128x144 0.122%, 0.252%, 0.503%; 112x128 0.127%, 0.283%, 0.555%.
SPACE_SIZE = (128, 128)
SKYVIEW_UNIT = 2               # texture unit of the table (the optical-depth table is unit 0)
# Highest camera altitude h (fraction of T) for the table. Near the top, the sky above the
# camera turns black at the local horizontal (the rays upwards leave the air at once), a step
# the table's latitudes do not resolve: measured at 64x64 on top_of_atmosphere's view, the
# mean error is 0.23% at h = 0.8, 0.42% at 0.95, 0.80% at 0.99, 2.9% at 1.
SKYVIEW_MAX_ALTITUDE = CAMERA_TABLE_ALTITUDE["skyview"]
TABLE_PATH = "sky-view table"
SPACE_PATH = "sky-view table from space"
MARCH_PATH = "ray march (camera above the table's altitude)"


def _unit(v) -> tuple[float, float, float]:
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


def _cross(a, b) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def camera_frame(scene: Scene) -> tuple[float, ...]:
    """The table's frame for the scene's camera, as a column-major mat3: up = eye / |eye|, the
    horizontal direction towards the sun (any horizontal direction when the sun is at the
    zenith or nadir, where every azimuth is the same), and up x that. In float64, by plain
    arithmetic: a frame computes it once or twice, where numpy's calls cost ten times more."""
    up = _unit(scene.camera.position)
    sun = scene.sun.direction
    along = sun[0] * up[0] + sun[1] * up[1] + sun[2] * up[2]
    towards_sun = tuple(s - along * u for s, u in zip(sun, up))
    if sum(t * t for t in towards_sun) < 1e-12:
        towards_sun = _cross(up, (1.0, 0.0, 0.0) if abs(up[0]) < 0.9 else (0.0, 0.0, 1.0))
    towards_sun = _unit(towards_sun)
    return (*up, *towards_sun, *_cross(up, towards_sun))


def horizon_zenith_angle(scene: Scene) -> float:
    """Z = pi - asin(Ri / |eye|): the zenith angle of the horizon seen from the camera."""
    distance = float(np.linalg.norm(scene.camera.position))
    return math.pi - math.asin(min(scene.planet.radius / distance, 1.0))


def mapping_uniforms(scene: Scene, size: tuple[int, int] = MAPPED_SIZE) -> dict[str, tuple[float, ...]]:
    """The frame's constants of the framework's mapping (skyview_mapping.glsl), in float64,
    folded so that a pixel computes u = dot(dir, L.xyz) + L.w, a = k c + m, x^2 = a (ratio a
    below the horizon, where a < 0) and v = 0.5 +- (first + scale x): L = frame[1] scaled by
    -(1 - 1/columns) / 2 and the middle column's centre, a = (c - c_h) / (1 - c_h), x^2 =
    (c_h - c) / (1 + c_h) below, and v = 0.5 +- (0.5 / rows + x (1 - 2 / rows) / 2)."""
    columns, rows = size
    frame = camera_frame(scene)
    c_h = math.cos(horizon_zenith_angle(scene))
    span = 1.0 - 1.0 / columns
    half = 0.5 * rows
    first, scale = 0.25 / half, 0.5 * (1.0 - 1.0 / half)
    return {"u_skyview_up": frame[:3],
            "u_skyview_longitude": (*(-0.5 * span * f for f in frame[3:6]), 0.5),
            "u_skyview_rows": (1.0 / (1.0 - c_h), -c_h / (1.0 - c_h), first, scale),
            "u_skyview_ground_ratio": -(1.0 - c_h) / (1.0 + c_h)}


def latitude_unit(theta: np.ndarray, horizon: float, meets_ground: bool, bonus_form: bool = False) -> np.ndarray:
    """x in [0, 1] of zenith angles theta (radians) in their half of the table (0 at the
    horizon's zenith angle, 1 at the zenith or the nadir): bonus C's (skyview.glsl) or, by
    default, the framework's (skyview_mapping.glsl), which rises with the cosine's distance from
    the horizon's."""
    theta = np.asarray(theta, dtype=np.float64)
    if bonus_form:
        ratio = (theta - horizon) / max(math.pi - horizon, 1e-6) if meets_ground else 1.0 - theta / horizon
    else:
        c, c_h = np.cos(theta), math.cos(horizon)
        ratio = (c_h - c) / (1.0 + c_h) if meets_ground else (c - c_h) / (1.0 - c_h)
    return np.sqrt(np.clip(ratio, 0.0, 1.0))


# Texels added on every side of the part of the table a view reads: the bilinear read's
# neighbour, and the directions between the sampled ones of the view's border.
EXTENT_MARGIN = 2
BORDER_SAMPLES = 512           # directions sampled along each edge of the view


def _unit_to_texel(x: np.ndarray, n: float) -> np.ndarray:
    return 0.5 / n + x * (1.0 - 1.0 / n)


def view_extent(scene: Scene, aspect: float, size: tuple[int, int] = SKYVIEW_SIZE,
                bonus_form: bool = False) -> tuple[int, int, int, int]:
    """The rectangle (x, y, width, height) of table texels that the view's pixels can read, as
    the scissor box of the table's pass: only that part of the table is drawn.

    The view's directions fill the frustum of the camera (camera.glsl); in the table's frame
    their zenith angle theta takes its extreme values on the frustum's border, or at the zenith
    or nadir where these lie inside it. So does the longitude's coordinate: bonus C's folded
    azimuth phi in [0, pi] (`bonus_form`), every azimuth where a pole is inside, and the
    framework's s = dot(dir, frame[1]), a linear function whose extremes on the sphere are
    +-frame[1], where these are inside (s = 0 at the poles). Both texture coordinates are
    monotonic in theta (each half of v) and in phi or s (u), so the border's directions,
    sampled BORDER_SAMPLES to an edge, and those points bound the texels read, widened by
    EXTENT_MARGIN texels."""
    columns, rows = size
    c = scene.camera
    forward = np.asarray(c.forward, dtype=np.float64)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(c.up, dtype=np.float64))
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    tan_half = math.tan(math.radians(c.fov_y) / 2.0)
    edge = np.linspace(-1.0, 1.0, BORDER_SAMPLES)
    ones = np.ones_like(edge)
    ndc = np.concatenate([np.c_[edge, -ones], np.c_[edge, ones], np.c_[-ones, edge], np.c_[ones, edge]])
    dirs = forward + ndc[:, :1] * aspect * tan_half * right + ndc[:, 1:] * tan_half * true_up
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    frame = np.asarray(camera_frame(scene)).reshape(3, 3)        # rows: up, towards the sun, side

    def in_view(direction: np.ndarray) -> bool:
        along = (np.dot(direction, forward), np.dot(direction, right), np.dot(direction, true_up))
        return bool(along[0] > 0.0 and abs(along[1]) <= aspect * tan_half * along[0]
                    and abs(along[2]) <= tan_half * along[0])

    theta = np.arccos(np.clip(dirs @ frame[0], -1.0, 1.0))
    theta_range = [theta.min(), theta.max()]
    if bonus_form:
        longitude = np.arctan2(np.abs(dirs @ frame[2]), dirs @ frame[1])
    else:
        longitude = dirs @ frame[1]
    longitude_range = [longitude.min(), longitude.max()]
    for pole, angle in ((frame[0], 0.0), (-frame[0], math.pi)):    # the zenith and the nadir
        if in_view(pole):
            theta_range = [min(theta_range[0], angle), max(theta_range[1], angle)]
            longitude_range = [0.0, math.pi] if bonus_form else [min(longitude_range[0], 0.0),
                                                                 max(longitude_range[1], 0.0)]
    if not bonus_form:
        for sign in (1.0, -1.0):                                     # +-frame[1]: s = +-1
            if in_view(sign * frame[1]):
                longitude_range = [min(longitude_range[0], sign), max(longitude_range[1], sign)]
        u = _unit_to_texel(0.5 - 0.5 * np.asarray(longitude_range), columns) * columns
    else:
        u = _unit_to_texel(np.sin(0.5 * np.asarray(longitude_range)), columns) * columns
    horizon = horizon_zenith_angle(scene)
    half = 0.5 * rows
    v = []
    if theta_range[0] <= horizon:          # rays above the horizon: the upper half
        x = latitude_unit([theta_range[0], min(theta_range[1], horizon)], horizon, False, bonus_form)
        v += list(rows * (0.5 + 0.5 * _unit_to_texel(x, half)))
    if theta_range[1] >= horizon:          # rays that meet the ground: the lower half
        x = latitude_unit([max(theta_range[0], horizon), theta_range[1]], horizon, True, bonus_form)
        v += list(rows * (0.5 - 0.5 * _unit_to_texel(x, half)))
    x0 = max(int(math.floor(min(u))) - EXTENT_MARGIN, 0)
    x1 = min(int(math.ceil(max(u))) + EXTENT_MARGIN, columns)
    y0 = max(int(math.floor(min(v))) - EXTENT_MARGIN, 0)
    y1 = min(int(math.ceil(max(v))) + EXTENT_MARGIN, rows)
    return x0, y0, x1 - x0, y1 - y0


def path(scene: Scene) -> str:
    """Which way the sky-view method renders this scene."""
    if scene.camera_altitude <= SKYVIEW_MAX_ALTITUDE:
        return TABLE_PATH
    return SPACE_PATH if reads_space_table(scene, Method("skyview")) else MARCH_PATH


def build_defines(scene: Scene, method: Method) -> dict[str, int]:
    """The defines of the table's build pass: the scene's model (HAS_MIE where it has Mie),
    the camera's path (SPACE_TABLE from space) and the method's form (BONUS_FORM: bonus C's
    mapping)."""
    defines = {"HAS_MIE": 1} if scene.atmosphere.mie > 0.0 else {}
    if path(scene) == SPACE_PATH:
        defines["SPACE_TABLE"] = 1
    elif method.bonus_form:
        defines["BONUS_FORM"] = 1
    return defines


class SkyView:
    """The per-frame pre-pass of the sky-view method. `builds` counts the tables rendered."""

    def __init__(self, ctx: moderngl.Context, programs: ProgramCache, optical_depth_unit: int,
                 size: tuple[int, int] = SKYVIEW_SIZE, mapped_size: tuple[int, int] = MAPPED_SIZE,
                 space_size: tuple[int, int] = SPACE_SIZE):
        """`size`: the table of bonus C's mapping; `mapped_size`: the table of the framework's
        mapping for a camera in the air; `space_size`: the table from space."""
        for n in (size, mapped_size, space_size):
            if n[1] % 2:
                raise ValueError(f"sky-view table: latitude size must be even, got {n[1]}")
        self.ctx = ctx
        self.programs = programs
        self.optical_depth_unit = optical_depth_unit
        self.size = tuple(size)
        self.mapped_size = tuple(mapped_size)
        self.space_size = tuple(space_size)
        self._tables: dict[tuple[int, int], tuple[moderngl.Texture, moderngl.Framebuffer]] = {}
        self.last_size = self.size                 # the size of the table bound last
        self.builds = 0
        self.last_path = ""
        self._last_bind: tuple | None = None      # what bind_with drew last, for redraw()
        self.whole_table = False                   # True: draw every texel, not the view's only
        # False where bonus C's skyview.glsl is not the solution's: view_extent bounds the texels
        # the solution's mapping reads, another may read any, so its table is drawn whole.
        self.solutions_bonus_mapping = True
        self.last_extent: tuple[int, int, int, int] | None = None   # the texels drawn last
        self._extent: tuple | None = None          # the last view's extent, by what decides it
        self._vertex_arrays: dict[int, moderngl.VertexArray] = {}

    def bind(self, program: moderngl.Program, scene: Scene, method: Method) -> None:
        """Render the table for the scene's camera (with the optical-depth table bound at
        optical_depth_unit) and bind it to `program`; above the table's altitude, select the
        ray march."""
        in_use = path(scene) != MARCH_PATH
        self.bind_with(self.build_program(scene, method) if in_use else None, program, scene, method)

    def build_program(self, scene: Scene, method: Method) -> moderngl.Program:
        """The table's build pass (skyview_build.frag with build_defines)."""
        return self.programs.get("skyview_build.frag", build_defines(scene, method))

    def bind_with(self, build: moderngl.Program | None, program: moderngl.Program, scene: Scene,
                  method: Method) -> None:
        """bind() with the build pass already assembled (None: the ray march): only the
        frame's GPU work, as the bench times it."""
        self.last_path = path(scene)
        self._last_bind = (build, program, scene, method)
        size = self.last_size = self.table_size(scene, method)
        frame = {"u_skyview_frame": camera_frame(scene), "u_horizon_zenith_angle": horizon_zenith_angle(scene),
                 "u_skyview_size": tuple(float(s) for s in size)}
        if self.last_path == TABLE_PATH and not method.bonus_form:
            frame.update(mapping_uniforms(scene, size))
        if build is not None:
            set_uniforms(build, scene_uniforms(scene, method, *size))
            set_uniforms(build, {**frame, "u_optical_depth_table": self.optical_depth_unit})
            framebuffer = self.framebuffer(size)
            framebuffer.use()
            framebuffer.scissor = self.extent(scene, program, method.bonus_form)
            self._vertex_array(build).render(moderngl.TRIANGLES, vertices=3)
            framebuffer.scissor = None
            self.builds += 1
        self.table(size).use(SKYVIEW_UNIT)
        set_uniforms(program, {**frame, "u_skyview_table": SKYVIEW_UNIT})

    def _vertex_array(self, build: moderngl.Program) -> moderngl.VertexArray:
        """The build program's vertex array (no attributes: the full-screen triangle), made once."""
        if build.glo not in self._vertex_arrays:
            self._vertex_arrays[build.glo] = self.ctx.vertex_array(build, [])
        return self._vertex_arrays[build.glo]

    def extent(self, scene: Scene, program: moderngl.Program,
               bonus_form: bool = False) -> tuple[int, int, int, int] | None:
        """The texels the frame reads (view_extent, for the image size the scene's program was
        given and the method's mapping), or None (the whole table) with `whole_table` set, for
        bonus C's mapping where it is not the solution's (`solutions_bonus_mapping`), the size
        unknown or a camera in space (whose table's rays are all in view or nearly)."""
        if (self.whole_table or (bonus_form and not self.solutions_bonus_mapping) or "u_resolution" not in program
                or path(scene) == SPACE_PATH):
            return None
        width, height = program["u_resolution"].value
        size = self.size if bonus_form else self.mapped_size
        key = (scene.camera, scene.sun, scene.planet.radius, scene.atmosphere.radius, width / height, bonus_form, size)
        if self._extent is None or self._extent[0] != key:
            self._extent = (key, view_extent(scene, width / height, size, bonus_form))
        self.last_extent = self._extent[1]
        return self.last_extent

    def redraw(self) -> bool:
        """Render the last bound table again (a frame timer binds outside its clock, but the
        table is part of every frame); False when there was none to render."""
        if self._last_bind is None or self._last_bind[0] is None:
            return False
        self.bind_with(*self._last_bind)
        return True

    def table_size(self, scene: Scene, method: Method) -> tuple[int, int]:
        """The size of the table the frame reads: `space_size` from space, `mapped_size` for
        the framework's mapping (a camera in the air, not in the bonus form), else `size`."""
        if path(scene) == SPACE_PATH:
            return self.space_size
        return self.mapped_size if path(scene) == TABLE_PATH and not method.bonus_form else self.size

    def table(self, size: tuple[int, int] | None = None) -> moderngl.Texture:
        """The table of that size (by default the one bound last), made on first use."""
        return self._table_and_framebuffer(size)[0]

    def framebuffer(self, size: tuple[int, int] | None = None) -> moderngl.Framebuffer:
        """The framebuffer drawing into table(size)."""
        return self._table_and_framebuffer(size)[1]

    def _table_and_framebuffer(self, size: tuple[int, int] | None):
        size = self.last_size if size is None else tuple(size)
        if size not in self._tables:
            table = self.ctx.texture(size, 4, dtype="f4")
            table.filter = (moderngl.LINEAR, moderngl.LINEAR)
            table.repeat_x = table.repeat_y = False
            self._tables[size] = (table, self.ctx.framebuffer(color_attachments=[table]))
        return self._tables[size]
