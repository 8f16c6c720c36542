"""The scene gallery: every preset with every method, beside the float64 reference; with
`--html`, a contact sheet (index.html) of the pictures with each one's frame time and error.

Frame times come from the benchmark's frame timer (framework/bench/timing.py: the median of a
few frames after a warm-up, the wall clock to glFinish on software renderers, the timer query
on GPUs); errors are against the float64 reference (framework/metrics.py).
"""
from __future__ import annotations

import html
import time
from dataclasses import dataclass
from pathlib import Path

from . import reference
from .bench.timing import FrameTimer, Job
from .gl_context import create_context, renderer_name
from .image import DEFAULT_TONE_MAP, save_png
from .methods import names as method_names
from .metrics import ImageError, compare
from .renderer import Renderer
from .scene import METHODS, Method, preset, preset_names

TIMED_FRAMES = 3
CAPTION_PX = 150                    # the narrowest a picture's column is, for its caption


@dataclass(frozen=True)
class Cell:
    picture: str                    # file name in the gallery folder
    label: str                      # the method's label, or "float64 reference"
    ms: float | None                # median frame time (None: the CPU reference)
    error: ImageError | None        # against the reference (None: the reference itself)


def run_gallery(out: Path, size: tuple[int, int], samples: int, scenes: list[str] | None,
                methods: list[str] | None = None, html_page: bool = False,
                tone_map: str = DEFAULT_TONE_MAP, release: bool = False) -> int:
    """`methods`: names of framework/methods.py (default: the course's three; with
    `html_page`, every method this copy has: a student `release` (Course.release) has no
    staff-only one)."""
    width, height = size
    out.mkdir(parents=True, exist_ok=True)
    methods = methods or gallery_methods(html_page, release)
    ctx = create_context()
    try:
        rows = _gallery(ctx, out, width, height, samples, scenes, methods, tone_map, release)
        name = renderer_name(ctx)
    finally:
        ctx.release()
    if html_page:
        page = out / "index.html"
        page.write_text(contact_sheet(rows, name, size, samples, tone_map), encoding="utf-8")
        print(f"contact sheet: {page}")
    return 0


def gallery_methods(html_page: bool, release: bool) -> list[str]:
    """The gallery's methods when none are asked for: the course's three; with the contact
    sheet, every method this copy has (a student `release` has no staff-only one)."""
    return list(method_names(release) if html_page else METHODS)


def _gallery(ctx, out: Path, width: int, height: int, samples: int, scenes: list[str] | None,
             methods: list[str], tone_map: str, release: bool) -> dict[str, list[Cell]]:
    renderer = Renderer(ctx, release=release)
    timer = FrameTimer(ctx, warmup=1, frames=TIMED_FRAMES)
    print(f"renderer: {renderer_name(ctx)}; {width}x{height}, N = M = {samples}; PNGs in {out}/")
    print(f"{'scene':20s} {'method':28s} {'ms':>8s} {'mean err':>9s} {'all px':>9s} {'p99 err':>9s} "
          f"{'max lvl':>7s}   (errors over the displayed pixels; 'all px': over every pixel)")
    rows = {}
    for name in scenes or preset_names():
        scene = preset(name)
        started = time.perf_counter()
        truth = reference.render(scene, width, height)
        seconds = time.perf_counter() - started
        cells = [Cell(f"{scene.name}_reference.png", "float64 reference", None, None)]
        save_png(out / cells[0].picture, truth, scene.exposure, tone_map)
        print(f"{scene.name:20s} {'float64 reference':28s} {'':>8s} "
              f"{'':>9s} {'':>9s} {'':>9s} {'':>7s}  ({seconds:.1f} s on the CPU)")
        for method_name in methods:
            method = Method(method_name, samples, samples)
            frame = renderer.render(scene, method, width, height)        # compiles, warms up
            ms = timer.time_jobs([Job(renderer, scene, method, width, height)])[0].median_ms
            cell = Cell(f"{scene.name}_{method_name}.png", method.label, ms,
                        compare(frame.hdr, truth, scene.exposure))
            save_png(out / cell.picture, frame.hdr, scene.exposure, tone_map)
            cells.append(cell)
            e = cell.error
            print(f"{'':20s} {method.label:28s} {ms:8.2f} {e.mean_relative:9.2%} "
                  f"{e.mean_all_pixels:9.2%} {e.p99_relative:9.2%} {e.max_display_levels:7d}")
        rows[scene.name] = cells
    return rows


def contact_sheet(rows: dict[str, list[Cell]], renderer: str, size: tuple[int, int],
                  samples: int, tone_map: str) -> str:
    """The HTML page: a row per preset, a column per method, each picture captioned."""
    def caption(cell: Cell) -> str:
        if cell.error is None:
            return "float64 reference (CPU)"
        return (f"{cell.ms:.2f} ms<br>mean {cell.error.mean_relative:.2%}, "
                f"p99 {cell.error.p99_relative:.2%} (displayed pixels)<br>"
                f"{cell.error.mean_all_pixels:.2%} over all, max {cell.error.max_display_levels} levels")

    # A preset's pictures wrap onto further lines where the window is narrower than the row
    # (a row of every method is wider than a screen): no picture is ever cut off.
    body = []
    for scene, cells in rows.items():
        items = "".join(
            f'<figure style="width:{max(size[0], CAPTION_PX)}px"><img src="{html.escape(c.picture)}" '
            f'alt="{html.escape(scene)} {html.escape(c.label)}" width="{size[0]}" height="{size[1]}">'
            f"<figcaption><b>{html.escape(c.label)}</b><br>{caption(c)}</figcaption></figure>" for c in cells)
        body.append(f'<section><h2>{html.escape(scene)}</h2><div class="row">{items}</div></section>')
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>atmos gallery</title>
<style>body{{font-family:sans-serif;background:#222;color:#ddd}} h2{{font-size:14px;margin:12px 0 4px}}
.row{{display:flex;flex-wrap:wrap;gap:6px}} figure{{margin:0;font-size:12px;text-align:center}}
img{{display:block;margin:auto;max-width:100%;height:auto}}</style>
</head><body>
<h1>atmos gallery</h1>
<p>{size[0]}x{size[1]}, N = M = {samples}, tone map {html.escape(tone_map)}, on
{html.escape(renderer)}. Times: median of {TIMED_FRAMES} frames after a warm-up; errors: mean
and 99th percentile of the relative error against the float64 reference.</p>
{''.join(body)}
</body></html>
"""
