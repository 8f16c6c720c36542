"""What `atmos render --max-error` chooses, how long choosing takes, and whether it holds larger:

    python -m framework.bench.accuracy_choice [--size 640x480] [--verify 128x96] [--scenes ...]

For each preset and target (1% and 0.1%): the configuration framework.accuracy chooses for a
render at --size, its error at the check thumbnail, its frame time, the seconds the choice
took (the first target of a preset compiles the programs and builds the tables; the second
reuses them), and its error against the float64 reference at --verify, rendered here: the mean
over the pixels the display shows (what the target bounds, framework/metrics.py), the mean over
all pixels, the 99th percentile and the largest 8-bit difference.
"""
from __future__ import annotations

import argparse
import os

from .. import reference
from ..accuracy import Chooser
from ..cli import parse_size
from ..gl_context import create_context, renderer_name
from ..markdown_table import head, row
from ..metrics import compare
from ..renderer import Renderer
from ..scene import preset, preset_names

PRESETS = tuple(preset_names())
TARGETS = (0.01, 0.001)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=parse_size, default=(640, 480), help="the render's size")
    parser.add_argument("--verify", type=parse_size, default=(128, 96),
                        help="the size the choice's error is measured at afterwards")
    parser.add_argument("--scenes", nargs="+", default=PRESETS)
    args = parser.parse_args()
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        chooser = Chooser(renderer)
        print(f"{renderer_name(ctx)}, load average {os.getloadavg()[0]:.1f}; render "
              f"{args.size[0]}x{args.size[1]}, verified at {args.verify[0]}x{args.verify[1]}")
        print("\n".join(head(["preset", "target", "chosen", "error (check)", "error (verify)", "all pixels", "p99",
                              "max levels", "ms", "choice took"])))
        for name in args.scenes:
            scene = preset(name)
            truth = reference.render(scene, *args.verify)
            for target in TARGETS:
                choice = chooser.choose(scene, target, *args.size)
                frame = renderer.render(scene, choice.method, *args.verify)
                verified = compare(frame.hdr, truth, scene.exposure)
                print(row([name, f"{100 * target:g}%", choice.method.label + ("" if choice.met else " (not met)"),
                           f"{choice.mean_error:.3%}", f"{verified.mean_relative:.3%}",
                           f"{verified.mean_all_pixels:.3%}", f"{verified.p99_relative:.2%}",
                           verified.max_display_levels, f"{choice.ms:.2f}", f"{choice.seconds:.1f} s"]), flush=True)
    finally:
        ctx.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
