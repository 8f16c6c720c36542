"""What the window draws each frame: one method, two halves side by side, or their difference.

Each side is rendered by framework.renderer.Renderer (the grader's code path) into an HDR float
texture the size of the window, so the camera's aspect ratio is the window's. A split view
renders each half only (a scissor box); the difference view renders both sides whole.

A still frame of the single view gets its planet's silhouette anti-aliased as `atmos render`
does (framework/antialias.py): supersampled a few boxes a frame, within AA_BUDGET_MS, until
it is done, then kept and written over each still frame of the same view.

An unchanged view is not rendered again: a frame asked for with the same scene, methods,
sides, anti-aliasing, size and progressive level as the last one, and no shader file changed since, reuses
the last images (the display pass, the HUD and the swap still run). `renders` counts the
frames that rendered.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import moderngl
import numpy as np

from ..antialias import SilhouetteSampler, patch
from ..metrics import relative_error
from .controls import DemoState
from .display import DisplayPass, split_column
from .hud import HudContent, HudLayer
from .hot_reload import SHADER_ERRORS, LiveRenderer, source_files

AA_BUDGET_MS = 20.0     # supersampling a frame spends at most about this (and one box at least)


@dataclass
class FrameReport:
    gpu_ms: dict[str, float | None] = field(default_factory=dict)   # side -> GPU ms (None: not drawn)
    difference: tuple[float, float] | None = None   # mean and max relative difference, difference view


class Targets:
    """The frame's framebuffers at one size: HDR float for each side, 8-bit for the display."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int]):
        self.size = size
        self.hdr = {side: ctx.framebuffer([ctx.texture(size, 4, dtype="f4")]) for side in ("left", "right")}
        for fbo in self.hdr.values():
            fbo.clear(0.0, 0.0, 0.0, 1.0)
        self.display = ctx.framebuffer([ctx.texture(size, 4)])

    def texture(self, side: str) -> moderngl.Texture:
        return self.hdr[side].color_attachments[0]

    def read_hdr(self, side: str) -> np.ndarray:
        """(H, W, 3) float32 radiance, row 0 at the top, as Renderer.render returns it."""
        w, h = self.size
        data = self.hdr[side].read(components=4, dtype="f4")
        return np.frombuffer(data, np.float32).reshape(h, w, 4)[::-1, :, :3].copy()

    def read_display(self) -> np.ndarray:
        """(H, W, 3) uint8 sRGB levels of what the window shows, row 0 at the top."""
        w, h = self.size
        data = self.display.read(components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(h, w, 3)[::-1].copy()

    def release(self) -> None:
        for fbo in (*self.hdr.values(), self.display):
            for texture in fbo.color_attachments:
                texture.release()
            fbo.release()


class Compositor:
    def __init__(self, ctx: moderngl.Context, source: Path | None, report: Callable[[str], None],
                 release: bool = False):
        """`release`: whether the course is a student release (Renderer's)."""
        self.ctx = ctx
        self.display = DisplayPass(ctx)
        self.own = LiveRenderer(ctx, source, report, release)
        # The solutions, for the right half when the main source is a submission.
        self.solutions = self.own if source is None else None
        self._report = report
        self.targets: Targets | None = None
        self.scale = 1              # the last drawn images' progressive level
        self.hud = HudLayer(ctx)
        # The view the silhouette is supersampled for, its sampler, and the boxes drawn so
        # far as (viewport, texels) to write over each still frame of that view.
        self.smoothing: tuple[tuple, SilhouetteSampler, list] | None = None
        self.renders = 0            # frames that rendered their images (not reused)
        self._drawn: tuple | None = None    # what the last images show, and their report
        self._patched = 0           # supersampled patches written over the last images

    def renderer(self, side: str, state: DemoState) -> LiveRenderer:
        if side == "right" and state.right_solutions:
            if self.solutions is None:
                self.solutions = LiveRenderer(self.ctx, None, self._report, self.own.renderer.release)
            return self.solutions
        return self.own

    @property
    def renderers(self) -> list[LiveRenderer]:
        return [r for r in dict.fromkeys((self.own, self.solutions)) if r is not None]

    def errors(self) -> list[str]:
        return [e for r in self.renderers for e in r.errors]

    def _targets(self, size: tuple[int, int]) -> Targets:
        if self.targets is None or self.targets.size != size:
            if self.targets is not None:
                self.targets.release()
            self.targets = Targets(self.ctx, size)
        return self.targets

    def draw(self, state: DemoState, size: tuple[int, int], measure: bool = False,
             scale: int = 1) -> FrameReport:
        """Render the state's HDR images at `size` (framebuffer pixels), or `scale` times
        smaller into the textures' lower-left corner (progressive rendering). With `measure`,
        the difference view at full resolution also reports the mean and max relative
        difference."""
        scene = state.current_scene()
        # What the images show (with the supersampled silhouette written over them or not).
        view = (scene, state.view, state.left, state.right, state.right_solutions, state.antialias,
                state.land_texture, tuple(size), scale, measure,
                source_files([p for r in self.renderers for p in r.roots]))
        if self._drawn is not None and self._drawn[0] == view and self.targets is not None \
                and self.targets.size == tuple(size):
            return self._drawn[1]
        targets = self._targets(size)
        width, height = (-(-n // scale) for n in size)      # rounded up: every pixel is covered
        split = split_column(size[0]) // scale
        boxes = {"single": {"left": None},
                 "split": {"left": (0, 0, split + 1, height), "right": (split, 0, width - split, height)},
                 "difference": {"left": None, "right": None}}[state.view]
        report = FrameReport()
        for side, box in boxes.items():
            fbo = targets.hdr[side]
            fbo.viewport = (0, 0, width, height)
            fbo.scissor = box
            live = self.renderer(side, state)
            live.programs.terrain_detail = state.land_texture
            report.gpu_ms[side] = live.draw(scene, state.method_of(side), fbo)
            fbo.scissor = None
        self.scale = scale
        if measure and state.view == "difference" and scale == 1:
            error = relative_error(targets.read_hdr("left"), targets.read_hdr("right")).max(axis=-1)
            report.difference = (float(error.mean()), float(error.max()))
        self.renders += 1
        self._drawn = (view, report)
        self._patched = 0
        return report

    def antialias(self, state: DemoState) -> bool:
        """Write the planet's supersampled silhouette over the single view's full-resolution
        image just drawn, supersampling more of it first where it is not done (for at most
        about AA_BUDGET_MS). True when nothing is left to do: the whole silhouette written (or
        a shader that no longer compiles: the frame stays as rendered)."""
        live = self.renderer("left", state)
        scene, method = state.current_scene(), state.left
        # Another view, size or program (an edited shader) supersamples afresh.
        view = (scene, method, self.targets.size, id(live), live.programs.recompiles, state.land_texture)
        live.programs.terrain_detail = state.land_texture
        if self.smoothing is None or self.smoothing[0] != view:
            self.smoothing = (view, SilhouetteSampler(scene, method, *self.targets.size), [])
        _, sampler, patches = self.smoothing
        try:
            with live.programs.one_frame():
                sampler.draw(live.renderer, AA_BUDGET_MS / 1000.0)
        except SHADER_ERRORS:
            return True
        fbo, smooth = self.targets.hdr["left"], sampler.result()
        patches += [patch(fbo, smooth, box) for box in sampler.boxes[len(patches):sampler.drawn]]
        texture = self.targets.texture("left")
        # Written over the images once: an idle frame reuses them with the patches on.
        for viewport, texels in patches[self._patched:]:
            texture.write(texels, viewport=viewport)
        self._patched = len(patches)
        return sampler.finished

    def show(self, state: DemoState, framebuffer: moderngl.Framebuffer,
             hud: HudContent | None = None) -> None:
        """The display pass of the last drawn images into `framebuffer` (the window's size),
        with `hud` drawn over them (None: no HUD)."""
        texture = None if hud is None else self.hud.update(hud, self.targets.size)
        self.display.draw(self.targets.texture("left"), self.targets.texture("right"), state.view,
                          state.scene.exposure, framebuffer, state.tone_map, self.scale, texture,
                          self.hud.boxes)

    def screenshot(self, state: DemoState, hud: HudContent | None = None) -> np.ndarray:
        """What the window shows, as 8-bit levels (H, W, 3), row 0 at the top."""
        self.show(state, self.targets.display, hud)
        return self.targets.read_display()

    def release(self) -> None:
        if self.targets is not None:
            self.targets.release()
            self.targets = None
        self.display.release()
        self.hud.release()
