"""Whether the automatic choice (framework/accuracy.py) is the same from run to run:

    python -m framework.bench.choice_repeat [--size 256x192] [--runs 8] [--scenes far_away ...]

For each preset at --max-error 1%, the candidates the Chooser times (each method's cheapest
configuration modelled within the target) are timed --runs times in one process, and each
time ranked two ways: by the Chooser's cost (Chooser.frame_ms: blocks of round-robin rounds,
each block's fastest frames against the block's load, the median over the blocks) with its
tie margin, and by the median of three frames with none, as the choice was made before. Prints
which candidate each way ranks first in each run, and each candidate's cost relative to the
fastest, lowest and highest over the runs. The check and escalation that follow are left out:
they are deterministic, given the ranking.
"""
from __future__ import annotations

import argparse
import os
from collections import Counter

from ..accuracy import MODEL_PIXELS, TIE_MARGIN, TIMING_SIZE, Chooser, Measured, holding, ranked, thumbnail
from ..cli import parse_size
from ..gl_context import create_context, renderer_name
from ..measurement import Measurement
from ..methods import names
from ..programs import view_may_see_shadow
from ..renderer import Renderer
from ..scene import preset

TARGET = 0.01


def first(candidates: list[tuple], times: list[float], margin: float, shadow_in_view: bool) -> str:
    measured = [Measured(m, e, t) for (m, e), t in zip(candidates, times)]
    return ranked(measured, TARGET, shadow_in_view, margin)[0].method.label


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=parse_size, default=(256, 192), help="the render's size")
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--scenes", nargs="+", default=["far_away", "sunset", "from_space"])
    args = parser.parse_args()
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        chooser, before = Chooser(renderer), Measurement(renderer, warmup=1, frames=3)
        print(f"{renderer_name(ctx)}, load average {os.getloadavg()[0]:.1f}; render "
              f"{args.size[0]}x{args.size[1]}, --max-error 1%, {args.runs} runs; tie margin {TIE_MARGIN:.0%}")
        model_size = thumbnail(*args.size, MODEL_PIXELS)
        timing_size = thumbnail(*args.size, TIMING_SIZE[0] * TIMING_SIZE[1])
        for name in args.scenes:
            scene = preset(name)
            best = chooser.best(scene, TARGET, model_size, holding(scene, list(names())))
            candidates = [(m, e) for m, e in best.values() if e <= TARGET]
            methods = [m for m, _ in candidates]
            shadow = view_may_see_shadow(scene)
            now, then, relative = Counter(), Counter(), {m.label: [] for m in methods}
            for _ in range(args.runs):
                costs = chooser.frame_ms(scene, methods, timing_size)
                medians = [t.median_ms for t in before.time([before.job(scene, m, *timing_size)
                                                             for m in methods])]
                now[first(candidates, costs, TIE_MARGIN, shadow)] += 1
                then[first(candidates, medians, 0.0, shadow)] += 1
                for m, cost in zip(methods, costs):
                    relative[m.label].append(cost / min(costs))
            print(f"\n{name}: the Chooser's first: " + ", ".join(f"{k} x{v}" for k, v in now.items()))
            print(f"{name}: median of 3, no margin: " + ", ".join(f"{k} x{v}" for k, v in then.items()))
            print(f"{name}: cost / fastest over the runs: " + "; ".join(
                f"{label} {min(r):.2f}-{max(r):.2f}" for label, r in relative.items()))
    finally:
        ctx.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
