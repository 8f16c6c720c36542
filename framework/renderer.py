"""Rendering a scene with one method: the HDR image as float32 and the GPU time it took."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from .gl_context import make_current
from .lut import OpticalDepthTables
from .methods import method_info
from .precomputed import ScatteringTables
from .programs import ProgramCache, source_roots
from .scene import Method, Scene
from .shader_source import ShaderLoader
from .skyview import SkyView
from .uniforms import scene_uniforms, set_uniforms

TABLE_UNIT = 0
READ_BYTES = 16 * 2 ** 20       # framebuffer read-back strip size
# Mesa's llvmpipe stops a shader invocation's loops after 65535 iterations in all, so larger
# sample counts are silently cut short there (measured; a GPU has no such limit).
LLVMPIPE_LOOP_LIMIT = 65535


def loop_iterations(method: Method) -> int:
    """Loop iterations per pixel: N (2M + 1) with nested sums (the slow integrals), else N."""
    return method_info(method.name).loop_iterations(method.view_samples, method.light_samples)


def loop_limit_warning(ctx: moderngl.Context, method: Method) -> str | None:
    """A warning where this driver would cut the method's loops short, else None."""
    if "llvmpipe" in ctx.info["GL_RENDERER"] and loop_iterations(method) > LLVMPIPE_LOOP_LIMIT:
        return (f"warning: {method.label} needs {loop_iterations(method)} loop iterations per pixel; "
                f"llvmpipe stops at {LLVMPIPE_LOOP_LIMIT}, so the result is cut short")
    return None


@dataclass(frozen=True)
class Frame:
    hdr: np.ndarray        # (H, W, 3) float32 radiance, row 0 at the top of the image
    gpu_ms: float          # GPU time of the scene pass, from a timer query


class Renderer:
    """Renders scenes from one set of GLSL sources (a submission, `assignments/`, or None for
    the reference solutions)."""

    def __init__(self, ctx: moderngl.Context, source: Path | None = None,
                 views: dict[str, frozenset[str]] | None = None):
        """`views`: the files whose interface only is included (shader_source.ShaderLoader)."""
        self.ctx = ctx
        self.programs = ProgramCache(ctx, ShaderLoader(source_roots(source), views))
        self.tables = OpticalDepthTables(ctx, self.programs)
        # The passes some methods run before the scene pass (their own tables), by method name.
        self.pre_passes = {"precomputed": ScatteringTables(ctx, self.programs, TABLE_UNIT),
                           "skyview": SkyView(ctx, self.programs, TABLE_UNIT)}
        self._targets: dict[tuple[int, int], moderngl.Framebuffer] = {}
        self._query = ctx.query(time=True)

    def _target(self, width: int, height: int) -> moderngl.Framebuffer:
        if (width, height) not in self._targets:
            color = self.ctx.texture((width, height), 4, dtype="f4")
            self._targets[(width, height)] = self.ctx.framebuffer(color_attachments=[color])
        return self._targets[(width, height)]

    def draw(self, scene: Scene, method: Method, framebuffer: moderngl.Framebuffer) -> float:
        """Draw the scene into `framebuffer`'s viewport (which may start anywhere in it, as the
        demo's split view does); return the GPU time in ms.
        An optical-depth table is built, once per atmosphere, only for a method that reads one."""
        make_current(self.ctx)
        x, y, width, height = framebuffer.viewport
        program = self.programs.scene_program(scene, method, width / height)
        set_uniforms(program, scene_uniforms(scene, method, width, height))
        set_uniforms(program, {"u_viewport_origin": (float(x), float(y))})
        self.bind_table(program, scene, method)
        framebuffer.use()
        vao = self.ctx.vertex_array(program, [])
        with self._query:
            vao.render(moderngl.TRIANGLES, vertices=3)
        vao.release()
        elapsed = self._query.elapsed
        if elapsed >= 2 ** 31:
            # moderngl reads the query as 32 bits; llvmpipe answers a program's very first
            # draw with a wrapped value (2^32 - 1 ns): no time is known for that frame.
            return float("nan")
        return elapsed / 1e6

    def bind_table(self, program: moderngl.Program, scene: Scene, method: Method) -> None:
        """Bind the method's optical-depth table (built on first use), if it reads one, then
        run its pre-pass, if it has one (which may draw into a framebuffer of its own)."""
        builder = method_info(method.name).table_builder
        if builder is not None:
            self.tables.get(scene, method.table_size, builder).use(TABLE_UNIT)
            set_uniforms(program, {"u_optical_depth_table": TABLE_UNIT})
        pre_pass = self.pre_passes.get(method.name)
        if pre_pass is not None:
            pre_pass.bind(program, scene, method)

    def repeat_frame_passes(self, method: Method) -> bool:
        """Run again the pass a method makes every frame (the sky-view table), after
        bind_table, for a frame timer that binds outside its clock; True if one drew (into
        its own framebuffer: the caller binds its framebuffer again)."""
        return method.name == "skyview" and self.pre_passes["skyview"].redraw()

    def render(self, scene: Scene, method: Method, width: int, height: int) -> Frame:
        make_current(self.ctx)
        framebuffer = self._target(width, height)
        gpu_ms = self.draw(scene, method, framebuffer)
        return Frame(read_radiance(framebuffer, width, height), gpu_ms)


def read_radiance(framebuffer: moderngl.Framebuffer, width: int, height: int) -> np.ndarray:
    """The framebuffer's RGB as float32 (height, width, 3), row 0 at the top. Read in strips
    of READ_BYTES straight into the result, so a large image costs its own size and no more."""
    hdr = np.empty((height, width, 3), dtype=np.float32)
    rows = max(1, READ_BYTES // (width * hdr.itemsize * 3))
    for y in range(0, height, rows):          # y: OpenGL's row, counted from the bottom
        n = min(rows, height - y)
        strip = framebuffer.read(viewport=(0, y, width, n), components=3, dtype="f4")
        hdr[height - y - n:height - y] = np.frombuffer(strip, dtype=np.float32).reshape(n, width, 3)[::-1]
    return hdr
