"""The display pass: tone-mapped HDR, split halves or the difference heat map, into an 8-bit
framebuffer that the window shows and screenshots read (framework/shaders/display.frag)."""
from __future__ import annotations

import moderngl
import numpy as np

from ..metrics import relative_error
from ..programs import SHADER_DIR
from ..shader_program import compile_program
from ..shader_source import ShaderLoader, SourceRoot

MODES = {"single": 0, "split": 1, "difference": 2}
HEAT_STOPS = np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 1.0], [0.0, 0.8, 0.2],
                       [1.0, 0.9, 0.0], [1.0, 0.0, 0.0]])
HEAT_LOG10_RANGE = (-4.0, 0.0)
LEFT_UNIT, RIGHT_UNIT = 1, 2       # texture units (the renderer's table uses unit 0)


def split_column(width: int) -> int:
    """The split view's divider column: the left half is [0, split), the right (split, width)."""
    return width // 2


class DisplayPass:
    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        # Only the framework's own folder: a submission cannot shadow the display shader.
        loader = ShaderLoader([SourceRoot.of(SHADER_DIR, "framework/shaders")])
        self.program = compile_program(ctx, loader.load("fullscreen.vert"), loader.load("display.frag"))
        self.vao = ctx.vertex_array(self.program, [])

    def draw(self, left: moderngl.Texture, right: moderngl.Texture, mode: str, exposure: float,
             framebuffer: moderngl.Framebuffer) -> None:
        left.use(LEFT_UNIT)
        right.use(RIGHT_UNIT)
        values = {"u_left": LEFT_UNIT, "u_right": RIGHT_UNIT, "u_mode": MODES[mode],
                  "u_split": split_column(framebuffer.viewport[2]), "u_exposure": float(exposure)}
        for name, value in values.items():
            if name in self.program:
                self.program[name].value = value
        framebuffer.use()
        self.vao.render(moderngl.TRIANGLES, vertices=3)

    def release(self) -> None:
        self.vao.release()
        self.program.release()


def heat_map(left_hdr: np.ndarray, right_hdr: np.ndarray) -> np.ndarray:
    """What the difference view shows, computed on the CPU: 8-bit sRGB levels (H, W, 3)."""
    difference = relative_error(left_hdr, right_hdr).max(axis=-1)
    low, high = HEAT_LOG10_RANGE
    with np.errstate(divide="ignore"):
        t = np.clip((np.log10(np.maximum(difference, 1e-30)) - low) / (high - low), 0.0, 1.0) * 4.0
    i = np.minimum(t.astype(int), 3)
    f = (t - i)[..., None]
    color = HEAT_STOPS[i] * (1.0 - f) + HEAT_STOPS[i + 1] * f
    color[difference >= 1e29] = 1.0
    return np.round(color * 255.0).astype(np.uint8)

