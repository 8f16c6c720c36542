"""The optical-depth lookup table: built on the GPU once per atmosphere, then reused."""
from __future__ import annotations

import dataclasses

import moderngl
import numpy as np

from .programs import ProgramCache
from .scene import Scene
from .uniforms import set_uniforms

TABLE_PATH_SAMPLES = 512      # midpoint samples along each table path (the builders)


def table_texture(ctx: moderngl.Context, size: tuple[int, int],
                  depths: np.ndarray | None = None) -> moderngl.Texture:
    """An optical-depth table's texture, `size` texels (altitude x cosine), filtered linearly and
    clamped at its edges as optical_depth_table.glsl reads it; with `depths` ((cosine, altitude)
    float array) as its contents."""
    data = None if depths is None else np.ascontiguousarray(depths, dtype=np.float32).tobytes()
    texture = ctx.texture(size, 1, data, dtype="f4")
    texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
    texture.repeat_x = texture.repeat_y = False
    return texture


def table_grid(size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(h, mu) of each texel of a table of `size` (altitude x cosine), as (1, W) and (H, 1) arrays:
    h = i / (W - 1), mu = 2 j / (H - 1) - 1 (optical_depth_table.glsl)."""
    width, height = size
    return (np.arange(width) / (width - 1))[None, :], (2.0 * np.arange(height) / (height - 1) - 1.0)[:, None]


def scaled_table(ctx: moderngl.Context, table: moderngl.Texture, factors: np.ndarray) -> moderngl.Texture:
    """A new table: `table`'s depths times `factors` ((H, W), at table_grid(table.size))."""
    width, height = table.size
    depths = np.frombuffer(table.read(), np.float32).reshape(height, width)
    return table_texture(ctx, (width, height), depths * factors)


class OpticalDepthTables:
    """D(h, mu) tables as float textures, keyed by the atmosphere, planet and table size."""

    def __init__(self, ctx: moderngl.Context, programs: ProgramCache):
        self.ctx = ctx
        self.programs = programs
        self._tables: dict[tuple, moderngl.Texture] = {}
        self.builds = 0          # how many tables were built (the cache is tested on it)

    def get(self, scene: Scene, size: tuple[int, int], builder: str = "lut_build.frag") -> moderngl.Texture:
        """The table `builder` (a fragment shader in framework/shaders) writes for the scene."""
        program = self.programs.get(builder)
        key = (scene.planet.radius, dataclasses.astuple(scene.atmosphere), tuple(size), program.glo)
        if key not in self._tables:
            self._tables[key] = self._build(program, scene, size)
        return self._tables[key]

    def _build(self, program: moderngl.Program, scene: Scene, size: tuple[int, int]) -> moderngl.Texture:
        a = scene.atmosphere
        texture = table_texture(self.ctx, size)
        framebuffer = self.ctx.framebuffer(color_attachments=[texture])
        set_uniforms(program, {
            "u_resolution": (float(size[0]), float(size[1])),
            "u_planet_radius": scene.planet.radius, "u_atmosphere_radius": a.radius,
            "u_scale_height": a.scale_height, "u_table_samples": TABLE_PATH_SAMPLES,
        })
        framebuffer.use()
        self.ctx.vertex_array(program, []).render(moderngl.TRIANGLES, vertices=3)
        framebuffer.release()
        self.builds += 1
        return texture
