"""The display pass: tone-mapped HDR, split halves or the difference heat map, into an 8-bit
framebuffer that the window shows and screenshots read (framework/shaders/display.frag)."""
from __future__ import annotations

import moderngl
import numpy as np

from ..heat_scale import heat_colors
from ..image import DEFAULT_TONE_MAP, TONE_MAPS
from ..metrics import relative_error
from ..programs import SHADER_DIR
from ..shader_program import compile_program
from ..shader_source import ShaderLoader, SourceRoot

MODES = {"single": 0, "split": 1, "difference": 2}
TONE_MAP_CODES = {name: code for code, name in enumerate(TONE_MAPS)}     # display.frag's u_tone_map
LEFT_UNIT, RIGHT_UNIT, HUD_UNIT = 1, 2, 3     # texture units (the renderer's table uses unit 0)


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
             framebuffer: moderngl.Framebuffer, tone_map: str = DEFAULT_TONE_MAP, scale: int = 1,
             hud: moderngl.Texture | None = None) -> None:
        """`scale`: the images were rendered that many times smaller (progressive rendering);
        `hud`: an RGBA texture the framebuffer's size blended on top, or None."""
        left.use(LEFT_UNIT)
        right.use(RIGHT_UNIT)
        if hud is not None:
            hud.use(HUD_UNIT)
        values = {"u_left": LEFT_UNIT, "u_right": RIGHT_UNIT, "u_hud": HUD_UNIT,
                  "u_mode": MODES[mode], "u_split": split_column(framebuffer.viewport[2]),
                  "u_exposure": float(exposure), "u_tone_map": TONE_MAP_CODES[tone_map],
                  "u_scale": int(scale), "u_hud_on": int(hud is not None)}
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
    return heat_colors(relative_error(left_hdr, right_hdr).max(axis=-1))
