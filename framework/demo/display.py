"""The display pass: tone-mapped HDR, split halves or the difference heat map, into an 8-bit
framebuffer that the window shows and screenshots read (framework/shaders/display.frag)."""
from __future__ import annotations

import moderngl
import numpy as np

from ..heat_scale import heat_colors
from ..image import DEFAULT_TONE_MAP, TONE_MAPS, WHITE_POINT
from ..metrics import relative_error
from ..programs import SHADER_DIR
from ..shader_program import compile_program
from ..shader_source import ShaderLoader, SourceRoot

MODES = {"single": 0, "split": 1, "difference": 2, "hud": 3}     # display.frag's MODE
TONE_MAP_CODES = {name: code for code, name in enumerate(TONE_MAPS)}     # display.frag's TONE_MAP
LEFT_UNIT, RIGHT_UNIT, HUD_UNIT = 1, 2, 3     # texture units (the renderer's table uses unit 0)


def split_column(width: int) -> int:
    """The split view's divider column: the left half is [0, split), the right (split, width)."""
    return width // 2


class DisplayPass:
    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        # Only the framework's own folder: a submission cannot shadow the display shader.
        self.loader = ShaderLoader([SourceRoot.of(SHADER_DIR, "framework/shaders")])
        self.vertex = self.loader.load("fullscreen.vert")
        self.programs: dict[tuple, tuple[moderngl.Program, moderngl.VertexArray]] = {}

    def _program(self, mode: str, tone_map: str):
        """display.frag compiled for one view (or the HUD) and tone map."""
        key = (mode, tone_map)
        if key not in self.programs:
            defines = {"MODE": MODES[mode], "TONE_MAP": TONE_MAP_CODES[tone_map],
                       "WHITE_POINT": repr(float(WHITE_POINT))}      # a GLSL float literal
            program = compile_program(self.ctx, self.vertex, self.loader.load("display.frag", defines))
            self.programs[key] = (program, self.ctx.vertex_array(program, []))
        return self.programs[key]

    def draw(self, left: moderngl.Texture, right: moderngl.Texture, mode: str, exposure: float,
             framebuffer: moderngl.Framebuffer, tone_map: str = DEFAULT_TONE_MAP, scale: int = 1,
             hud: moderngl.Texture | None = None, hud_boxes: tuple[tuple[int, int, int, int], ...] = ()
             ) -> None:
        """`scale`: the images were rendered that many times smaller (progressive rendering);
        `hud`: an RGBA texture the framebuffer's size blended on top, or None, over
        `hud_boxes` (x, y, width, height from the bottom left: where its alpha is not 0)."""
        program, vao = self._program(mode, tone_map)
        left.use(LEFT_UNIT)
        right.use(RIGHT_UNIT)
        values = {"u_left": LEFT_UNIT, "u_right": RIGHT_UNIT,
                  "u_split": split_column(framebuffer.viewport[2]), "u_exposure": float(exposure),
                  "u_texels_per_pixel": 1.0 / scale}
        for name, value in values.items():
            if name in program:
                program[name].value = value
        framebuffer.use()
        vao.render(moderngl.TRIANGLES, vertices=3)
        if hud is not None and hud_boxes:
            self._draw_hud(hud, hud_boxes, framebuffer)

    def _draw_hud(self, hud: moderngl.Texture, boxes, framebuffer: moderngl.Framebuffer) -> None:
        """The HUD blended over the picture, one scissor box at a time: color = hud.rgb a +
        picture (1 - a), as hud.blend computes it."""
        program, vao = self._program("hud", DEFAULT_TONE_MAP)
        hud.use(HUD_UNIT)
        program["u_hud"].value = HUD_UNIT
        whole = framebuffer.scissor
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        try:
            for box in boxes:
                framebuffer.scissor = box
                vao.render(moderngl.TRIANGLES, vertices=3)
        finally:
            self.ctx.disable(moderngl.BLEND)
            framebuffer.scissor = whole

    def release(self) -> None:
        for program, vao in self.programs.values():
            vao.release()
            program.release()
        self.programs.clear()


def heat_map(left_hdr: np.ndarray, right_hdr: np.ndarray) -> np.ndarray:
    """What the difference view shows, computed on the CPU: 8-bit sRGB levels (H, W, 3)."""
    return heat_colors(relative_error(left_hdr, right_hdr).max(axis=-1))
