"""What the window's land texture costs a frame (TERRAIN_DETAIL, framework/shaders/terrain_albedo.glsl):

    python -m framework.bench.land_texture [--size 640x480] [--frames 15] [--method NAME --samples N]

The window's programs with the texture and without it (the graded model), timed round robin in
one process, glFinish to glFinish, on noon_horizon, on the same view looking straight down (the
window's L: every octave is drawn) and on from_space (none is). Prints a Markdown table with the
median frame times and their ratio, the renderer and the machine's load.
"""
from __future__ import annotations

import argparse
import os

from ..cli import parse_size
from ..demo import controls
from ..demo.hot_reload import LiveRenderer
from ..gl_context import create_context, renderer_name
from ..markdown_table import table
from ..scene import Method
from .measure import Bench

VIEWS = (("noon_horizon", False), ("noon_horizon", True), ("from_space", False))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m framework.bench.land_texture")
    parser.add_argument("--size", type=parse_size, default=(640, 480))
    parser.add_argument("--frames", type=int, default=15)
    parser.add_argument("--method", default="precomputed")
    parser.add_argument("--samples", type=int, default=8)
    args = parser.parse_args(argv)
    ctx = create_context()
    textured, plain = LiveRenderer(ctx, None, print), LiveRenderer(ctx, None, print)
    plain.programs.terrain_detail = False
    method = Method(args.method, args.samples, args.samples)
    bench = Bench(textured.renderer, warmup=2, frames=args.frames)
    views = []
    for name, down in VIEWS:
        state = controls.initial_state(name, method, source_is_solutions=True)
        views.append((f"{name}{' straight down (L)' if down else ''}",
                      (controls.look_at_planet(state) if down else state).current_scene()))
    jobs = [bench.job(scene, method, *args.size, live.renderer) for _, scene in views for live in (textured, plain)]
    times = bench.time(jobs)
    print(f"renderer: {renderer_name(ctx)}; load average {os.getloadavg()[0]:.1f}; {method.label}, "
          f"{args.size[0]}x{args.size[1]}, median of {args.frames} frames\n")
    print("\n".join(table(["view", "with the land texture", "without (the graded model)", "ratio"],
                         [[label, f"{with_.median_ms:.1f} ms", f"{without.median_ms:.1f} ms",
                           f"{with_.median_ms / without.median_ms:.2f}x"]
                          for (label, _), with_, without in zip(views, times[::2], times[1::2])])))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
