"""False edges of `atmos render` at its default settings, for every preset:

    python -m framework.bench.banding [--size 128x96] [--scenes ...]

For each preset: the configuration the default render chooses (the fastest within 1% mean
error, framework.accuracy), the largest false step it draws (framework/banding.py: an error
step between adjacent pixels larger than the float64 reference's own step, in display levels),
and the same for the slow integral at N = M = 16 (the default before the automatic choice).
A step above 1 level is visible on an 8-bit screen.
"""
from __future__ import annotations

import argparse
import os
import time

from .. import reference
from ..accuracy import DEFAULT_MAX_ERROR, Chooser
from ..banding import VISIBLE_STEP, largest_false_step
from ..cli import parse_size
from ..gl_context import create_context, renderer_name
from ..markdown_table import head, row
from ..renderer import Renderer
from ..scene import Method, preset, preset_names

SLOW = Method("slow", 16, 16)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=parse_size, default=(128, 96))
    parser.add_argument("--scenes", nargs="+", default=preset_names())
    args = parser.parse_args()
    width, height = args.size
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        chooser = Chooser(renderer)
        print(f"{renderer_name(ctx)}, load average {os.getloadavg()[0]:.1f}; {width}x{height}; "
              f"a false step above {VISIBLE_STEP:g} display level is visible")
        print("\n".join(head(["preset", "default (1%)", "false step", "choice took", "slow N=16 M=16 false step"])))
        for name in args.scenes:
            scene = preset(name)
            truth = reference.render(scene, width, height)
            started = time.perf_counter()
            choice = chooser.choose(scene, DEFAULT_MAX_ERROR, width, height)
            took = time.perf_counter() - started
            steps = [largest_false_step(renderer.render(scene, m, width, height).hdr, truth, scene)
                     for m in (choice.method, SLOW)]
            print(row([name, choice.method.label, f"{steps[0]:.2f}", f"{took:.1f} s", f"{steps[1]:.2f}"]), flush=True)
    finally:
        ctx.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
