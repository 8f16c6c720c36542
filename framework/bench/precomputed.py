"""Measure the precomputed methods (Bruneton's table, Hillaire's sky-view table) against the
float64 reference and against the slow integral at N = 8, M = 4, and print Markdown tables.

    python -m framework.bench.precomputed [--size W H] [--frames K] [--quick] [--errors-only]
                                          [--scenes PRESET ...]

Errors: every preset at --size (the float64 reference is rendered once per preset). Table
size against error and build time: a few sizes of the precomputed table. Frame times: 512x512
and 1280x720 on four presets, the methods drawn round robin in one process, each frame timed
from glFinish to glFinish; the precomputed table is built before the timed frames, the
sky-view table and the precomputed table's slice at the camera are part of every frame (they
are drawn per frame). The floor is the same program with no in-scattering and no view
transmittance (shaders/no_scattering.glsl): what no method can save. The frame's parts are
measured by `atmos bench --profile` (framework/bench/profile.py).
"""
from __future__ import annotations

import argparse
import statistics
import time

import moderngl

from .. import reference
from ..gl_context import create_context, make_current, renderer_name
from ..markdown_table import table
from ..methods import method_info
from ..metrics import compare
from ..programs import scene_defines
from ..precomputed import BUILD_SAMPLES, DEFAULT_TABLE, TableSize
from ..renderer import TABLE_UNIT, Renderer
from ..scene import Method, preset, preset_names
from ..skyview import TABLE_PATH, path as skyview_path
from ..uniforms import scene_uniforms, set_uniforms
from .timing import repeat_frame_passes

BASELINE = Method("slow", view_samples=8, light_samples=4)
# The sky-view method in its bonus form (bonus C's mapping and its 192-column table, as the
# grader draws it) beside the framework's own mapping, for their errors in one run.
METHODS = (Method("precomputed"), Method("skyview"), Method("skyview", bonus_form=True), Method("lut"), BASELINE)
TIMED_PRESETS = ("noon_horizon", "sunset", "twilight", "from_space")
TIMED_SIZES = ((512, 512), (1280, 720))
TABLE_SIZES = (TableSize(16, 32, 32, 8), TableSize(32, 64, 32, 8), TableSize(32, 128, 32, 8),
               DEFAULT_TABLE, TableSize(32, 64, 64, 16), TableSize(32, 64, 128, 8))
SPEED_TARGET = 5.0     # precomputed and sky-view at least this much faster than BASELINE at 512x512


def error_table(renderer: Renderer, references: dict, names, methods) -> list[str]:
    rows = []
    for name in names:
        scene = preset(name)
        for method in methods:
            if method.bonus_form and skyview_path(scene) != TABLE_PATH:
                continue                     # from space and near the top the two forms are one
            frame = renderer.render(scene, method, *references[name].shape[1::-1])
            e = compare(frame.hdr, references[name], scene.exposure)
            label = {"precomputed": f"precomputed {renderer.pre_passes['precomputed'].size}",
                     "skyview": f"skyview N={method.view_samples}, {skyview_path(scene)}"
                                + (" (bonus C's mapping)" if method.bonus_form else "")}.get(
                         method.name, method.label)
            rows.append([name, label, f"{e.mean_relative:.2%}", f"{e.mean_all_pixels:.2%}", f"{e.p99_relative:.2%}",
                         e.max_display_levels, e.non_finite, int((frame.hdr < 0).sum())])
    return table(["preset", "method", "mean (displayed pixels)", "mean (all pixels)", "p99", "max levels", "NaN/Inf",
                  "negative"], rows)


def table_size_table(renderer: Renderer, references: dict, names) -> list[str]:
    tables = renderer.pre_passes["precomputed"]
    rows = []
    method = Method("precomputed")
    for size in TABLE_SIZES:
        tables.size = size
        errors = []
        for name in names:
            scene = preset(name)
            frame = renderer.render(scene, method, *references[name].shape[1::-1])
            errors.append(compare(frame.hdr, references[name], scene.exposure).mean_relative)
        rows.append([size, size.texels, f"{tables.last_build_s:.2f}", f"{max(errors):.2%}",
                     f"{statistics.mean(errors):.2%}", *(f"{e:.2%}" for e in errors)])
    tables.size = DEFAULT_TABLE
    return table(["table r x mu x mu_s x nu", "texels", "build s", "worst preset mean", "mean over presets", *names],
                 rows)


class RoundRobin:
    """Frames of several (scene, method) jobs at one size, timed glFinish to glFinish."""

    def __init__(self, renderer: Renderer, width: int, height: int):
        self.renderer = renderer
        self.ctx = renderer.ctx
        self.size = (width, height)
        self.framebuffer = self.ctx.framebuffer(color_attachments=[self.ctx.texture(self.size, 4, dtype="f4")])

    def floor_program(self, scene) -> moderngl.Program:
        """render.frag without in-scattering (shaders/no_scattering.glsl), specialised as the
        scene's programs are."""
        defines = scene_defines(scene, BASELINE, self.size[0] / self.size[1])
        defines.pop(method_info(BASELINE.name).define)
        programs = self.renderer.programs
        return programs.get("render.frag", defines, {"SCATTERING": "no_scattering.glsl"})

    def frame_ms(self, scene, method) -> float:
        """One frame: the scene pass and, for the sky-view method, its table's pass. The
        programs' sources are assembled, and static tables bound, before the clock starts.
        method None: the floor (no in-scattering)."""
        r, ctx = self.renderer, self.ctx
        make_current(ctx)
        if method is None:
            program = self.floor_program(scene)
            set_uniforms(program, scene_uniforms(scene, BASELINE, *self.size))
            set_uniforms(program, {"u_viewport_origin": (0.0, 0.0), "u_optical_depth_table": TABLE_UNIT})
            r.tables.get(scene, BASELINE.table_size).use(TABLE_UNIT)     # the sunlight at the surface
            return self.timed_draw(program)
        program = r.programs.scene_program(scene, method, self.size[0] / self.size[1])
        set_uniforms(program, scene_uniforms(scene, method, *self.size))
        set_uniforms(program, {"u_viewport_origin": (0.0, 0.0)})
        r.bind_table(program, scene, method)
        # The passes a method makes every frame (the sky-view table, the precomputed table's
        # slice at the camera) are part of the frame.
        return self.timed_draw(program, lambda: repeat_frame_passes(r, method))

    def timed_draw(self, program, every_frame=None) -> float:
        """Milliseconds from glFinish to glFinish of one full-screen draw of `program`, with
        `every_frame()` (a per-frame pre-pass) inside the timed frame."""
        ctx = self.ctx
        vao = ctx.vertex_array(program, [])
        ctx.finish()
        started = time.perf_counter()
        if every_frame is not None:
            every_frame()
        self.framebuffer.use()
        vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.finish()
        elapsed = (time.perf_counter() - started) * 1e3
        vao.release()
        return elapsed

    def median_ms(self, jobs, frames: int) -> list[float]:
        for scene, method in jobs:               # warm-up: JIT compile, tables built
            self.frame_ms(scene, method)
        times = [[] for _ in jobs]
        for _ in range(frames):
            for i, (scene, method) in enumerate(jobs):
                times[i].append(self.frame_ms(scene, method))
        return [statistics.median(t) for t in times]


def timing_table(renderer: Renderer, frames: int) -> list[str]:
    timed = (Method("precomputed"), Method("skyview"), BASELINE, None)
    rows = []
    for width, height in TIMED_SIZES:
        robin = RoundRobin(renderer, width, height)
        jobs = [(preset(name), m) for name in TIMED_PRESETS for m in timed]
        medians = robin.median_ms(jobs, frames)
        for k, name in enumerate(TIMED_PRESETS):
            pre, sky, slow, floor = medians[4 * k:4 * k + 4]
            rows.append([name, f"{width}x{height}", f"{pre:.1f}", f"{sky:.1f}", f"{slow:.1f}", f"{floor:.1f}",
                         f"{slow / pre:.1f}x", f"{slow / sky:.1f}x", f"{slow / floor:.1f}x",
                         skyview_path(preset(name))])
    return table(["preset", "size", "precomputed ms", "skyview ms", "slow N=8 M=4 ms", "floor ms", "slow / precomputed",
                  "slow / skyview", "slow / floor", "skyview path"], rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, nargs=2, default=(128, 96), metavar=("W", "H"))
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="errors only, at 64x48")
    parser.add_argument("--timing-only", action="store_true", help="frame times only")
    parser.add_argument("--errors-only", action="store_true", help="errors only, at --size")
    parser.add_argument("--scenes", nargs="+", metavar="PRESET", help="the presets of the errors (default: all)")
    args = parser.parse_args(argv)
    width, height = (64, 48) if args.quick else args.size
    names = tuple(args.scenes) if args.scenes else preset_names()
    unknown = [n for n in names if n not in preset_names()]
    if unknown:
        parser.error(f"unknown preset {unknown[0]!r}; presets: {', '.join(preset_names())}")
    ctx = create_context()
    renderer = Renderer(ctx)
    print(f"# Precomputed methods\n\n- machine: {renderer_name(ctx)}\n- default table {DEFAULT_TABLE} "
          f"(r x mu x mu_s x nu), {BUILD_SAMPLES} samples per table ray; errors at {width}x{height}\n")
    if args.timing_only:
        print("\n".join(timing_table(renderer, args.frames)) + "\n", flush=True)
        return 0
    started = time.perf_counter()
    references = {name: reference.render(preset(name), width, height) for name in names}
    print(f"(references rendered in {time.perf_counter() - started:.0f} s)\n", flush=True)
    print("## Error against the float64 reference\n")
    print("\n".join(error_table(renderer, references, names, METHODS)) + "\n", flush=True)
    if args.quick or args.errors_only:
        return 0
    print("## Table size against error and build time\n")
    print("\n".join(table_size_table(renderer, references, names)) + "\n", flush=True)
    print(f"## Frame time against the slow integral at N = 8, M = 4 (target: {SPEED_TARGET:g}x at 512x512)\n")
    print("\n".join(timing_table(renderer, args.frames)) + "\n", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
