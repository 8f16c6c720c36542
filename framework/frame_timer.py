"""Frame times: timer queries, and the wall clock where the GPU is the CPU. The benchmark
(framework/bench) and the method chooser (framework/accuracy.py) share this timer.

A frame is one draw of the scene pass, bound exactly as Renderer.draw binds it (program,
uniforms, LUT texture, framebuffer; tests/test_bench.py checks the images agree) but timed
without the framework's per-call work on the CPU (assembling the program's source). Each draw
is bracketed by a GL timer query and, from submission to glFinish, by the wall clock. On
hardware GPUs the timer query is the frame time. On software rasterisers the wall clock,
which spans the whole rasterisation on the CPU's threads, is the frame time, because the
query cannot be trusted there: measured on Mesa 22.3 llvmpipe, a draw into the framebuffer
the previous draw used gets a query of a small part of the frame (7 ms of 186 ms at 512x512,
the same 7 ms at 256x256), while a draw right after a switch of framebuffer gets the whole
frame (189 ms of 189 ms). The benchmark's CSV keeps both numbers.

Jobs are timed round robin: after the warm-up (the first draw of a program includes the
driver's JIT compile), every job gets one frame per round. A burst of load from elsewhere on
the machine then costs one frame of many jobs, which the median discards, instead of every
frame of one job; and jobs that are compared (methods, specialised or not) meet the same load.
"""
from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass
from typing import Protocol

import moderngl

from .gl_context import make_current
from .renderer import AirRegion, Renderer, air_region, draw_shaded, drawing_within
from .scene import Method, Scene
from .uniforms import scene_uniforms, set_uniforms

SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "lavapipe", "swiftshader")


def is_software_renderer(ctx: moderngl.Context) -> bool:
    return any(name in ctx.info["GL_RENDERER"].lower() for name in SOFTWARE_RENDERERS)


def repeat_frame_passes(renderer: Renderer, method: Method) -> bool:
    """Run again the pass a method makes every frame (the sky-view table, the precomputed
    table's slice at the camera), after Renderer.bind_table, inside a frame's clock; True if
    one drew (into its own framebuffer: the caller binds its framebuffer again)."""
    pre_pass = renderer.pre_passes.get(method.name)
    return pre_pass is not None and pre_pass.redraw()


@dataclass(frozen=True)
class Job:
    """One configuration to time."""
    renderer: Renderer
    scene: Scene
    method: Method
    width: int
    height: int


@dataclass(frozen=True)
class FrameTimes:
    """Per-frame times in ms over the timed frames (after the warm-up)."""
    median_ms: float        # of the frame time (query on GPUs, wall clock on software)
    min_ms: float
    max_ms: float
    query_ms: float         # median of the timer query
    wall_ms: float          # median of the wall clock, submission to glFinish
    frames: int
    clock: str              # "query" or "wall": which one median_ms is


class JobTimer(Protocol):
    """What times jobs: FrameTimer, or a test's simulated clock."""

    def time_jobs(self, jobs: list[Job], progress=None, label: str = "") -> list[FrameTimes]: ...


class FrameTimer:
    def __init__(self, ctx: moderngl.Context, warmup: int = 1, frames: int = 5):
        self.ctx = ctx
        self.warmup = warmup
        self.frames = frames
        self.clock = "wall" if is_software_renderer(ctx) else "query"
        self._query = ctx.query(time=True)
        self._framebuffers: dict[tuple[int, int], moderngl.Framebuffer] = {}
        self._vaos: dict[int, moderngl.VertexArray] = {}

    def framebuffer(self, width: int, height: int) -> moderngl.Framebuffer:
        if (width, height) not in self._framebuffers:
            color = self.ctx.texture((width, height), 4, dtype="f4")
            self._framebuffers[(width, height)] = self.ctx.framebuffer(color_attachments=[color])
        return self._framebuffers[(width, height)]

    def _bind(self, job: Job) -> tuple[moderngl.VertexArray, AirRegion | None]:
        """The state Renderer.draw sets up for the job, the vertex array to draw and the region
        it shades (renderer.air_region)."""
        make_current(self.ctx)
        framebuffer = self.framebuffer(job.width, job.height)
        program = job.renderer.programs.scene_program(job.scene, job.method, job.width / job.height)
        set_uniforms(program, scene_uniforms(job.scene, job.method, job.width, job.height))
        job.renderer.bind_table(program, job.scene, job.method)
        framebuffer.use()
        if program.glo not in self._vaos:
            self._vaos[program.glo] = self.ctx.vertex_array(program, [])
        return self._vaos[program.glo], air_region(job.scene, framebuffer)

    def steps(self, jobs: int) -> int:
        """Progress steps time_jobs takes for this many jobs."""
        return jobs * (self.warmup + self.frames)

    def time_jobs(self, jobs: list[Job], progress=None, label: str = "") -> list[FrameTimes]:
        for job in jobs:
            for _ in range(self.warmup):
                job.renderer.draw(job.scene, job.method, self.framebuffer(job.width, job.height))
            if progress:
                progress.step(f"{label} warm-up {job.method.label}", self.warmup)
        queries = [[] for _ in jobs]
        walls = [[] for _ in jobs]
        for round_ in range(self.frames):
            for i, job in enumerate(jobs):
                vao, region = self._bind(job)
                self.ctx.finish()
                started = time.perf_counter()
                with self._query:
                    # A method's per-frame pass (the sky-view table) belongs to its frame.
                    if repeat_frame_passes(job.renderer, job.method):
                        self.framebuffer(job.width, job.height).use()
                    framebuffer = self.framebuffer(job.width, job.height)
                    with drawing_within(framebuffer, region):
                        draw_shaded(vao, framebuffer, region)
                self.ctx.finish()
                walls[i].append((time.perf_counter() - started) * 1e3)
                elapsed = self._query.elapsed
                # moderngl reads the query's nanoseconds as 32 bits: past 2^31 it is unknown.
                queries[i].append(elapsed / 1e6 if elapsed < 2 ** 31 else math.nan)
            if progress:
                progress.step(f"{label} frame {round_ + 1}/{self.frames}", len(jobs))
        return [self._summary(q, w) for q, w in zip(queries, walls)]

    def _summary(self, queries: list[float], walls: list[float]) -> FrameTimes:
        known = [q for q in queries if math.isfinite(q)]
        query = statistics.median(known) if known else math.nan
        chosen = walls if self.clock == "wall" else (known or [math.nan])
        return FrameTimes(statistics.median(chosen), min(chosen), max(chosen), query,
                          statistics.median(walls), len(chosen), self.clock)

    def release(self) -> None:
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
