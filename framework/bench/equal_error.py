"""Speed-up at equal error at 512x512: each method's cheapest configuration reaching a target
mean error, timed against the slow integral's cheapest one, on the bench's presets and twilight.

    python -m framework.bench.equal_error [--size 512x512] [--error-size 128x96] [--frames 5]

Each method's configurations (framework/accuracy.py's ladder: N, and M for the nested sums,
2..64) are measured, cheapest first, against the float64 reference at --error-size until one
is within the target; the cheapest of every method are then timed at --size, round robin in
one process, glFinish to glFinish (tables built once per atmosphere are built before; the
sky-view table is in every frame). Prints one Markdown table per target: the slow integral's
cheapest, the fastest method's, their ratio, and each other method's ratio.
"""
from __future__ import annotations

import argparse

from .. import markdown_table
from ..accuracy import Chooser
from ..cli import parse_size
from ..gl_context import create_context, renderer_name
from ..renderer import Renderer
from ..scene import Method, preset
from .config import PRESETS as BENCH_PRESETS

PRESETS = BENCH_PRESETS + ("twilight",)
TARGETS = (0.01, 0.001)
TARGET_SPEEDUPS = {0.01: (3.0, 5.0), 0.001: (10.0,)}     # what issues 11 and 12 ask at 512x512


def cheapest_per_method(chooser: Chooser, scene, target: float, size) -> dict[str, tuple[Method, float]]:
    """Each method's cheapest configuration within `target` at `size` (absent if none is)."""
    return {name: found for name, found in chooser.best(scene, target, size).items() if found[1] <= target}


def table(chooser: Chooser, target: float, error_size, size) -> list[str]:
    wanted = " and ".join(f"{s:g}x" for s in TARGET_SPEEDUPS[target])
    lines = [f"At {target:.1%} mean error (measured at {error_size[0]}x{error_size[1]}), frame times at "
             f"{size[0]}x{size[1]}; asked: the fastest at least {wanted} the slow integral's cheapest.", ""]
    rows = []
    for name in PRESETS:
        scene = preset(name)
        found = cheapest_per_method(chooser, scene, target, error_size)
        methods = [m for m, _ in found.values()]
        times = dict(zip((m.name for m in methods), chooser.frame_ms(scene, methods, size)))
        if not found:
            rows.append([name, "never", "never", "", ""])
            continue
        fastest = min(times, key=times.get)
        slow = f"{found['slow'][0].label}, {times['slow']:.1f} ms" if "slow" in found else "never"
        ratio = f"{times['slow'] / times[fastest]:.1f}x" if "slow" in found else "(slow never)"
        others = ", ".join(f"{m} {times['slow'] / t:.1f}x" if "slow" in found else f"{m} {t:.1f} ms"
                           for m, t in sorted(times.items(), key=lambda item: item[1]) if m != "slow")
        rows.append([name, slow, f"{found[fastest][0].label}, {times[fastest]:.1f} ms ({found[fastest][1]:.2%})",
                     ratio, others])
    return lines + markdown_table.table(["preset", "slow's cheapest", "fastest", "speed-up",
                                         "every method within the target (speed-up)"], rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=parse_size, default=(512, 512), help="the timed frames' size")
    parser.add_argument("--error-size", type=parse_size, default=(128, 96), help="where errors are measured")
    parser.add_argument("--frames", type=int, default=5, help="timed frames per configuration")
    args = parser.parse_args(argv)
    ctx = create_context()
    try:
        chooser = Chooser(Renderer(ctx), frames=args.frames)
        print(f"renderer: {renderer_name(ctx)}\n", flush=True)
        for target in TARGETS:
            print("\n".join(table(chooser, target, args.error_size, args.size)) + "\n", flush=True)
    finally:
        ctx.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
