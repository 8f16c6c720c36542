"""The precomputed single-scattering table (Bruneton and Neyret 2008, parameterised as in
Bruneton's 2017 reimplementation): built on the GPU once per atmosphere, then reused.

The table is J(r, mu, mu_s, nu), the in-scattering integral without its phase factor, per
colour channel (framework/shaders/precomputed_table.glsl). Each texel is the ray march of
assignment 5 (optical depths from the D(h, mu) table, bound before the build)
for the texel's ray, so the planet's shadow is inside the table. It is rendered
into a 2D atlas (the build pass cannot draw into the layers of a 3D texture here), read back
and uploaded as a 3D texture whose trilinear filtering interpolates r, mu and mu_s.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import moderngl
import numpy as np

from .programs import ProgramCache, reads_camera_table
from .scene import Method, SceneError, Scene
from .uniforms import set_uniforms, sunlight_factors


@dataclass(frozen=True)
class TableSize:
    """Texels along each of the table's four coordinates."""
    # Bruneton's 2017 texel count (32 x 128 x 32 x 8), with texels moved from mu to mu_s,
    # where the planet's shadow makes the table steep (framework/METHODS.md, "After O'Neil: precomputed methods").
    r: int = 32
    mu: int = 64            # even: one half for rays that meet the ground, one for the others
    mu_s: int = 64
    nu: int = 8

    def __post_init__(self):
        for name in ("r", "mu", "mu_s", "nu"):
            value = getattr(self, name)
            if not (isinstance(value, int) and 2 <= value <= 1024):
                raise SceneError(f"precomputed table: {name} size must be an integer in 2..1024, got {value!r}")
        if self.mu % 2 or self.mu < 4:
            raise SceneError(f"precomputed table: mu size must be even and at least 4, got {self.mu!r}")

    @property
    def atlas(self) -> tuple[int, int]:
        """The build pass's 2D atlas: (nu * mu_s, mu * r) texels."""
        return self.nu * self.mu_s, self.mu * self.r

    @property
    def texels(self) -> int:
        return self.r * self.mu * self.mu_s * self.nu

    def __str__(self) -> str:
        return f"{self.r}x{self.mu}x{self.mu_s}x{self.nu}"


DEFAULT_TABLE = TableSize()


BUILD_SAMPLES = 64      # samples of the LUT's march along each table ray


def smallest_sun_cosine(planet_radius: float, atmosphere_radius: float) -> float:
    """The smallest mu_s at which any sample of a ray can still be sunlit.

    A sample at radius r' sees the sun only while its sun zenith angle is below
    90 deg + acos(Ri / r') <= 90 deg + acos(Ri / Ro); along a ray inside the atmosphere the
    local vertical turns by at most 2 acos(Ri / Ro) (a chord of the shell that grazes the
    ground), and the sun's zenith angle by no more than that. So a ray that starts with the
    sun's zenith angle past 90 deg + 3 acos(Ri / Ro) is dark all along."""
    angle = 0.5 * math.pi + 3.0 * math.acos(planet_radius / atmosphere_radius)
    return math.cos(min(angle, math.pi))


def table_uniforms(scene: Scene, size: TableSize) -> dict[str, object]:
    """The uniforms precomputed_table.glsl reads, for the build and for the lookups."""
    return {"u_table_r_size": size.r, "u_table_mu_size": size.mu, "u_table_mu_s_size": size.mu_s,
            "u_table_nu_size": size.nu,
            "u_mu_s_min": smallest_sun_cosine(scene.planet.radius, scene.atmosphere.radius)}


SCATTERING_TABLE_UNIT = 1      # texture unit of the table (the optical-depth table is unit 0)
SLICE_UNIT = 3                 # texture unit of the frame's slice: the camera's or the top one



class ScatteringTables:
    """J tables as 3D float textures, keyed by the atmosphere, the planet, the size and the
    build's sample count and the optical-depth table it reads; with each, its top slice
    (r = Ro, read from space). `size` and `build_samples` are what bind() uses (the bench
    varies them). For a camera in the air, bind() also draws the camera's slice (the frame's
    pass, precomputed_camera.frag); `slices` counts those draws."""

    def __init__(self, ctx: moderngl.Context, programs: ProgramCache, optical_depth_unit: int):
        self.ctx = ctx
        self.programs = programs
        self.optical_depth_unit = optical_depth_unit
        self.size = DEFAULT_TABLE
        self.build_samples = BUILD_SAMPLES
        self._tables: dict[tuple, tuple[moderngl.Texture3D, moderngl.Texture3D, float]] = {}
        self.builds = 0                  # how many tables were built (the cache is tested on it)
        self.slices = 0                  # how many camera slices were drawn
        self.last_build_s = math.nan     # wall-clock seconds (to glFinish) that the table get()
                                         # returned last took to build
        self._slice: tuple[TableSize, moderngl.Texture, moderngl.Framebuffer] | None = None
        self._last_bind: tuple | None = None     # what the last camera slice was drawn for

    def bind(self, program: moderngl.Program, scene: Scene, method: Method) -> None:
        """The precomputed method's pre-pass: the scene's table (built on first use) and its top
        slice bound; for a camera in the air, the camera's slice drawn and bound."""
        table = self.get(scene, method.table_size, self.size, self.build_samples)
        table.use(SCATTERING_TABLE_UNIT)
        uniforms = {"u_scattering_table": SCATTERING_TABLE_UNIT, **table_uniforms(scene, self.size)}
        set_uniforms(program, uniforms)
        if reads_camera_table(scene, method):
            self._last_bind = (scene, table, self.programs.get("precomputed_camera.frag"))
            self._draw_slice(*self._last_bind).use(SLICE_UNIT)
            set_uniforms(program, {"u_camera_table": SLICE_UNIT})
        else:
            self._last_bind = None
            self.top(scene, method.table_size).use(SLICE_UNIT)
            set_uniforms(program, {"u_top_table": SLICE_UNIT})

    def redraw(self) -> bool:
        """Draw the last bound camera slice again (a frame timer binds outside its clock, but
        the slice is part of every frame); False when the last bind drew none."""
        if self._last_bind is None:
            return False
        self._draw_slice(*self._last_bind)
        return True

    def _draw_slice(self, scene: Scene, table: moderngl.Texture3D, program: moderngl.Program) -> moderngl.Texture:
        """The camera's slice (nu x mu texels) of `table`, drawn by `program` for the scene's camera."""
        size = self.size
        if self._slice is None or self._slice[0] != size:
            if self._slice is not None:
                self._slice[2].release()
                self._slice[1].release()
            texture = self.ctx.texture((size.nu, size.mu), 4, dtype="f4")
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
            texture.repeat_x = texture.repeat_y = False
            self._slice = (size, texture, self.ctx.framebuffer(color_attachments=[texture]))
        _, texture, framebuffer = self._slice
        a = scene.atmosphere
        table.use(SCATTERING_TABLE_UNIT)
        set_uniforms(program, {"u_scattering_table": SCATTERING_TABLE_UNIT,
                               "u_eye": scene.camera.position, "u_sun_dir": scene.sun.direction,
                               "u_planet_radius": scene.planet.radius, "u_atmosphere_radius": a.radius,
                               **table_uniforms(scene, size)})
        framebuffer.use()
        vao = self.ctx.vertex_array(program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)
        vao.release()
        self.slices += 1
        return texture

    def get(self, scene: Scene, optical_depth_size: tuple[int, int], size: TableSize = DEFAULT_TABLE,
            build_samples: int = BUILD_SAMPLES) -> moderngl.Texture3D:
        """The table for the scene's atmosphere, built with the optical-depth table of
        `optical_depth_size` bound at optical_depth_unit (Renderer.bind_table binds it first)."""
        return self._entry(scene, optical_depth_size, size, build_samples)[0]

    def top(self, scene: Scene, optical_depth_size: tuple[int, int]) -> moderngl.Texture3D:
        """The top slice (mu_s x nu x mu texels at r = Ro) of the table bind() uses."""
        return self._entry(scene, optical_depth_size, self.size, self.build_samples)[1]

    def _entry(self, scene: Scene, optical_depth_size, size: TableSize, build_samples: int):
        defines = {"HAS_MIE": 1} if scene.atmosphere.mie > 0.0 else {}
        program = self.programs.get("precomputed_build.frag", defines)
        key = (scene.planet.radius, dataclasses.astuple(scene.atmosphere), tuple(optical_depth_size),
               size, build_samples, program.glo)
        if key not in self._tables:
            started = time.perf_counter()
            table, top = self._build(program, scene, size, build_samples)
            self._tables[key] = (table, top, time.perf_counter() - started)
        entry = self._tables[key]
        self.last_build_s = entry[2]
        return entry

    def _build(self, program: moderngl.Program, scene: Scene, size: TableSize,
               build_samples: int) -> tuple[moderngl.Texture3D, moderngl.Texture3D]:
        a = scene.atmosphere
        largest = int(self.ctx.info["GL_MAX_TEXTURE_SIZE"])
        if max(size.atlas) > largest:
            raise SceneError(f"precomputed table: {size} needs a {size.atlas[0]}x{size.atlas[1]} atlas; "
                             f"this driver's textures stop at {largest} texels a side")
        atlas = self.ctx.texture(size.atlas, 4, dtype="f4")
        framebuffer = self.ctx.framebuffer(color_attachments=[atlas])
        set_uniforms(program, {
            "u_optical_depth_table": self.optical_depth_unit,
            "u_planet_radius": scene.planet.radius, "u_atmosphere_radius": a.radius,
            "u_scale_height": a.scale_height, "u_wavelength": a.wavelengths,
            "u_rayleigh": a.rayleigh, "u_mie": a.mie, "u_mie_g": a.mie_g,
            "u_sun_intensity": a.sun_intensity, **sunlight_factors(scene),
            "u_build_samples": build_samples,
            **table_uniforms(scene, size),
        })
        framebuffer.use()
        vao = self.ctx.vertex_array(program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)
        data = np.frombuffer(framebuffer.read(components=4, dtype="f4"), dtype=np.float32)
        vao.release()
        framebuffer.release()
        atlas.release()
        table = self._texture3d((size.nu * size.mu_s, size.mu, size.r), data)
        # The atlas read row by row is (r, mu, nu, mu_s); at r = Ro it is the top slice's
        # (mu, nu, mu_s) layout, x = mu_s fastest.
        top = data.reshape(size.r, size.mu, size.nu, size.mu_s, 4)[-1]
        top_table = self._texture3d((size.mu_s, size.nu, size.mu), top)
        self.ctx.finish()
        self.builds += 1
        return table, top_table

    def _texture3d(self, shape: tuple[int, int, int], data: np.ndarray) -> moderngl.Texture3D:
        texture = self.ctx.texture3d(shape, 4, np.ascontiguousarray(data).tobytes(), dtype="f4")
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = texture.repeat_z = False
        return texture
