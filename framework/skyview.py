"""The sky-view table (Hillaire 2020): the sky's in-scattering by direction for the current
camera position, rendered every frame by a ray march and looked up per pixel.

One table of directions serves every pixel only while all rays start at the camera, so it is
used for a camera inside the atmosphere, below SKYVIEW_MAX_ALTITUDE; above it the method falls
back to the ray march of assignment 5 (in_scattering_lut) per pixel. `path(scene)` says which.
The table's mapping between directions and texels, and the per-pixel lookup, are the handout's
bonus assignment C (solutions/skyview.glsl; the student's own file in a release); this module
renders and binds the table.
"""
from __future__ import annotations

import math

import moderngl
import numpy as np

from .programs import ProgramCache
from .scene import Method, Scene
from .uniforms import scene_uniforms, set_uniforms

SKYVIEW_SIZE = (192, 108)      # texels: longitude x latitude (Hillaire's; latitude even)
SKYVIEW_UNIT = 2               # texture unit of the table (the optical-depth table is unit 0)
# Highest camera altitude h (fraction of T) for the table. Near the top, the sky above the
# camera turns black at the local horizontal (the rays upwards leave the air at once), a step
# the table's latitudes do not resolve: measured at 64x64 on top_of_atmosphere's view, the
# mean error is 0.23% at h = 0.8, 0.42% at 0.95, 0.80% at 0.99, 2.9% at 1.
SKYVIEW_MAX_ALTITUDE = 0.9
TABLE_PATH = "sky-view table"
MARCH_PATH = "ray march (camera above the table's altitude)"


def camera_frame(scene: Scene) -> tuple[float, ...]:
    """The table's frame for the scene's camera, as a column-major mat3: up = eye / |eye|, the
    horizontal direction towards the sun (any horizontal direction when the sun is at the
    zenith or nadir, where every azimuth is the same), and up x that."""
    up = np.asarray(scene.camera.position, dtype=np.float64)
    up /= np.linalg.norm(up)
    sun = np.asarray(scene.sun.direction, dtype=np.float64)
    towards_sun = sun - np.dot(sun, up) * up
    if np.dot(towards_sun, towards_sun) < 1e-12:
        towards_sun = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 0.0, 1.0])
    towards_sun /= np.linalg.norm(towards_sun)
    return tuple(float(x) for x in np.concatenate([up, towards_sun, np.cross(up, towards_sun)]))


def horizon_zenith_angle(scene: Scene) -> float:
    """Z = pi - asin(Ri / |eye|): the zenith angle of the horizon seen from the camera."""
    distance = float(np.linalg.norm(scene.camera.position))
    return math.pi - math.asin(min(scene.planet.radius / distance, 1.0))


def path(scene: Scene) -> str:
    """Which way the sky-view method renders this scene."""
    return TABLE_PATH if scene.camera_altitude <= SKYVIEW_MAX_ALTITUDE else MARCH_PATH


class SkyView:
    """The per-frame pre-pass of the sky-view method. `builds` counts the tables rendered."""

    def __init__(self, ctx: moderngl.Context, programs: ProgramCache, optical_depth_unit: int,
                 size: tuple[int, int] = SKYVIEW_SIZE):
        if size[1] % 2:
            raise ValueError(f"sky-view table: latitude size must be even, got {size[1]}")
        self.ctx = ctx
        self.programs = programs
        self.optical_depth_unit = optical_depth_unit
        self.size = tuple(size)
        self._table: moderngl.Texture | None = None          # made on first use
        self._framebuffer: moderngl.Framebuffer | None = None
        self.builds = 0
        self.last_path = ""
        self._last_bind: tuple | None = None      # what bind_with drew last, for redraw()

    def bind(self, program: moderngl.Program, scene: Scene, method: Method) -> None:
        """Render the table for the scene's camera (with the optical-depth table bound at
        optical_depth_unit) and bind it to `program`; above the table's altitude, select the
        ray march."""
        in_use = path(scene) == TABLE_PATH
        self.bind_with(self.build_program(scene) if in_use else None, program, scene, method)

    def build_program(self, scene: Scene) -> moderngl.Program:
        """The table's build pass for the scene's model (HAS_MIE where it has Mie)."""
        return self.programs.get("skyview_build.frag", {"HAS_MIE": 1} if scene.atmosphere.mie > 0.0 else {})

    def bind_with(self, build: moderngl.Program | None, program: moderngl.Program, scene: Scene,
                  method: Method) -> None:
        """bind() with the build pass already assembled (None: the ray march): only the
        frame's GPU work, as the bench times it."""
        self.last_path = TABLE_PATH if build is not None else MARCH_PATH
        self._last_bind = (build, program, scene, method)
        frame = {"u_skyview_frame": camera_frame(scene), "u_horizon_zenith_angle": horizon_zenith_angle(scene),
                 "u_skyview_size": tuple(float(s) for s in self.size)}
        if build is not None:
            set_uniforms(build, scene_uniforms(scene, method, *self.size))
            set_uniforms(build, {**frame, "u_optical_depth_table": self.optical_depth_unit})
            self.table()
            self._framebuffer.use()
            vao = self.ctx.vertex_array(build, [])
            vao.render(moderngl.TRIANGLES, vertices=3)
            vao.release()
            self.builds += 1
        self.table().use(SKYVIEW_UNIT)
        set_uniforms(program, {**frame, "u_skyview_in_use": int(build is not None),
                               "u_skyview_table": SKYVIEW_UNIT})

    def redraw(self) -> bool:
        """Render the last bound table again (a frame timer binds outside its clock, but the
        table is part of every frame); False when there was none to render."""
        if self._last_bind is None or self._last_bind[0] is None:
            return False
        self.bind_with(*self._last_bind)
        return True

    def table(self) -> moderngl.Texture:
        if self._table is None:
            self._table = self.ctx.texture(self.size, 4, dtype="f4")
            self._table.filter = (moderngl.LINEAR, moderngl.LINEAR)
            self._table.repeat_x = self._table.repeat_y = False
            self._framebuffer = self.ctx.framebuffer(color_attachments=[self._table])
        return self._table
