"""Rendering a scene with one method: the HDR image as float32 and the GPU time it took."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from .lut import OpticalDepthTables
from .programs import ProgramCache, source_roots
from .scene import Method, Scene
from .shader_source import ShaderLoader
from .uniforms import scene_uniforms, set_uniforms

TABLE_UNIT = 0


@dataclass(frozen=True)
class Frame:
    hdr: np.ndarray        # (H, W, 3) float32 radiance, row 0 at the top of the image
    gpu_ms: float          # GPU time of the scene pass, from a timer query


class Renderer:
    """Renders scenes from one set of GLSL sources (a submission, `assignments/`, or None for
    the reference solutions)."""

    def __init__(self, ctx: moderngl.Context, source: Path | None = None):
        self.ctx = ctx
        self.programs = ProgramCache(ctx, ShaderLoader(source_roots(source)))
        self.tables = OpticalDepthTables(ctx, self.programs)
        self._targets: dict[tuple[int, int], moderngl.Framebuffer] = {}
        self._query = ctx.query(time=True)

    def _target(self, width: int, height: int) -> moderngl.Framebuffer:
        if (width, height) not in self._targets:
            color = self.ctx.texture((width, height), 4, dtype="f4")
            self._targets[(width, height)] = self.ctx.framebuffer(color_attachments=[color])
        return self._targets[(width, height)]

    def draw(self, scene: Scene, method: Method, framebuffer: moderngl.Framebuffer) -> float:
        """Draw the scene into `framebuffer` (its viewport); return the GPU time in ms.
        The LUT is built, once per atmosphere, only for the LUT method."""
        program = self.programs.scene_program(scene, method)
        width, height = framebuffer.viewport[2:]
        set_uniforms(program, scene_uniforms(scene, method, width, height))
        if method.name == "lut":
            self.tables.get(scene, method.table_size).use(TABLE_UNIT)
            set_uniforms(program, {"u_optical_depth_table": TABLE_UNIT})
        framebuffer.use()
        vao = self.ctx.vertex_array(program, [])
        with self._query:
            vao.render(moderngl.TRIANGLES, vertices=3)
        vao.release()
        return self._query.elapsed / 1e6

    def render(self, scene: Scene, method: Method, width: int, height: int) -> Frame:
        framebuffer = self._target(width, height)
        gpu_ms = self.draw(scene, method, framebuffer)
        data = framebuffer.read(components=4, dtype="f4")
        hdr = np.frombuffer(data, dtype=np.float32).reshape(height, width, 4)[::-1, :, :3]
        return Frame(np.ascontiguousarray(hdr), gpu_ms)
