"""The scene gallery: every preset with every method, beside the float64 reference."""
from __future__ import annotations

import time
from pathlib import Path

from . import reference
from .gl_context import create_context, renderer_name
from .image import save_png
from .metrics import compare
from .renderer import Renderer
from .scene import METHODS, Method, preset, preset_names


def run_gallery(out: Path, size: tuple[int, int], samples: int, scenes: list[str] | None,
                methods: list[str] | None = None) -> int:
    """`methods`: names of framework/methods.py (default: the course's three)."""
    width, height = size
    out.mkdir(parents=True, exist_ok=True)
    ctx = create_context()
    try:
        return _gallery(ctx, out, width, height, samples, scenes, methods or list(METHODS))
    finally:
        ctx.release()


def _gallery(ctx, out: Path, width: int, height: int, samples: int, scenes: list[str] | None,
             methods: list[str]) -> int:
    renderer = Renderer(ctx)
    print(f"renderer: {renderer_name(ctx)}; {width}x{height}, N = M = {samples}; PNGs in {out}/")
    print(f"{'scene':20s} {'method':28s} {'GPU ms':>8s} {'mean err':>9s} {'p99 err':>9s} {'max lvl':>7s}")
    for name in scenes or preset_names():
        scene = preset(name)
        started = time.perf_counter()
        truth = reference.render(scene, width, height)
        save_png(out / f"{scene.name}_reference.png", truth, scene.exposure)
        print(f"{scene.name:20s} {'float64 reference':28s} {'':>8s} "
              f"{'':>9s} {'':>9s} {'':>7s}  ({time.perf_counter() - started:.1f} s on the CPU)")
        for method_name in methods:
            method = Method(method_name, samples, samples)
            renderer.render(scene, method, width, height)        # compile and warm up
            frame = renderer.render(scene, method, width, height)
            save_png(out / f"{scene.name}_{method_name}.png", frame.hdr, scene.exposure)
            error = compare(frame.hdr, truth, scene.exposure)
            print(f"{'':20s} {method.label:28s} {frame.gpu_ms:8.2f} {error.mean_relative:9.2%} "
                  f"{error.p99_relative:9.2%} {error.max_display_levels:7d}")
    return 0
