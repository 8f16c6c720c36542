"""The figures of the handout's chapter "After O'Neil" (assignments/README.md), rendered by the
framework itself, so that they show what the methods compute on this very model:

    python -m framework.course.handout_figures [--out assignments/figures]

- methods_at_sunset.png: the sunset preset by the slow integral (N = 8, M = 4), the precomputed
  table and the sky-view table, each above its error against the float64 reference (the grade
  report's heat scale), with the mean error in the caption;
- skyview_table.png: the sky-view table of that view, J by direction (azimuth from the sun
  across, zenith angle down), with the horizon row between its two halves marked;
- precomputed_slice.png: one altitude of the precomputed table (half way up its r axis), J over
  the view-zenith axis (rows, the rays that meet the ground in the lower half) and the
  sun-zenith axis, repeated for every other view-sun slice (columns).
The tables hold J without its phase factor; each half of a table (rays that leave the
atmosphere, rays that meet the ground) is shown on its own brightness scale.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from .. import reference
from ..gl_context import create_context
from ..heat_scale import heat_colors
from ..image import display_levels
from ..layout import ASSIGNMENTS_DIR
from ..metrics import compare, relative_error
from ..renderer import Renderer
from ..scene import Method, preset

FIGURES_DIR = ASSIGNMENTS_DIR / "figures"
SIZE = (192, 144)
METHODS = (("slow N=8 M=4", Method("slow", 8, 4)), ("precomputed", Method("precomputed")),
           ("skyview", Method("skyview")))
CAPTION_LINE = 12            # pixels a line of PIL's default font takes
TABLE_ZOOM = 3


def captioned(picture: np.ndarray, caption: str) -> Image.Image:
    """An RGB picture with lines of text on a white band above it."""
    image = Image.fromarray(picture, "RGB")
    band = 4 + CAPTION_LINE * (caption.count("\n") + 1)
    framed = Image.new("RGB", (image.width, image.height + band), "white")
    framed.paste(image, (0, band))
    ImageDraw.Draw(framed).text((3, 2), caption, fill="black")
    return framed


def grid(panels: list[list[Image.Image]], gap: int = 4) -> Image.Image:
    """Panels in rows and columns on white, `gap` pixels apart."""
    width = max(sum(p.width for p in row) + gap * (len(row) - 1) for row in panels)
    height = sum(max(p.height for p in row) for row in panels) + gap * (len(panels) - 1)
    sheet = Image.new("RGB", (width, height), "white")
    y = 0
    for row in panels:
        x = 0
        for panel in row:
            sheet.paste(panel, (x, y))
            x += panel.width + gap
        y += max(p.height for p in row) + gap
    return sheet


def table_picture(values: np.ndarray, split: int) -> np.ndarray:
    """uint8 RGB of a table of J (H, W, 3, row 0 at the top) whose rows above `split` hold rays
    that leave the atmosphere and the rows below rays that meet the ground: each half on its
    own brightness scale (the 99th percentile of its largest channel maps to 1 - exp(-2), the
    ground's rays are much shorter), a white line between them, enlarged TABLE_ZOOM times."""
    levels = np.empty(values.shape, dtype=np.uint8)
    for half in (slice(0, split), slice(split, None)):
        scale = max(float(np.percentile(values[half].max(axis=-1), 99.0)), 1e-30)
        levels[half] = display_levels(values[half] / scale, 2.0)
    picture = levels.repeat(TABLE_ZOOM, axis=0).repeat(TABLE_ZOOM, axis=1)
    picture[max(split * TABLE_ZOOM - 1, 0), :] = 255
    return picture


def methods_figure(renderer: Renderer, scene) -> Image.Image:
    truth = reference.render(scene, *SIZE)
    renders, errors = [], []
    for label, method in METHODS:
        hdr = renderer.render(scene, method, *SIZE).hdr
        error = compare(hdr, truth, scene.exposure).mean_relative
        renders.append(captioned(display_levels(hdr, scene.exposure), label))
        errors.append(captioned(heat_colors(relative_error(hdr, truth).max(axis=-1)),
                                f"error: mean {error:.2%}"))
    return grid([renders, errors])


def skyview_figure(renderer: Renderer, scene) -> Image.Image:
    renderer.render(scene, Method("skyview"), *SIZE)
    sky_view = renderer.pre_passes["skyview"]
    width, height = sky_view.size
    table = np.frombuffer(sky_view.table().read(), np.float32).reshape(height, width, 4)[..., :3]
    # Texture row 0 is the nadir: flip so that the zenith is at the top, the ground below.
    picture = table_picture(table[::-1], height // 2)
    return captioned(picture, f"sky-view table {width}x{height}: towards the sun (left) to away from it "
                              f"(right);\nzenith (top), horizon (line), nadir (bottom)")


def precomputed_figure(renderer: Renderer, scene) -> Image.Image:
    renderer.render(scene, Method("precomputed"), *SIZE)
    tables = renderer.pre_passes["precomputed"]
    size = tables.size
    texture = tables.get(scene, Method.table_size, size)
    width, height, depth = texture.size
    atlas = np.frombuffer(texture.read(), np.float32).reshape(depth, height, width, 4)[..., :3]
    # Half way up the r axis, every other view-sun slice; the rays towards the zenith on top.
    layer = atlas[depth // 2][::-1].reshape(height, size.nu, size.mu_s, 3)[:, ::2]
    picture = table_picture(layer.reshape(height, -1, 3), height // 2)
    return captioned(picture, f"precomputed {size}, half way up, {size.nu // 2} of {size.nu} view-sun "
                              f"slices:\nsun below the horizon (left) to zenith (right); view "
                              f"horizon (top) to zenith | nadir (line) to ground horizon (bottom)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=FIGURES_DIR, help="folder for the PNGs")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    scene = preset("sunset")
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        figures = {"methods_at_sunset.png": methods_figure(renderer, scene),
                   "skyview_table.png": skyview_figure(renderer, scene),
                   "precomputed_slice.png": precomputed_figure(renderer, scene)}
    finally:
        ctx.release()
    for name, image in figures.items():
        image.save(args.out / name)
        print(f"wrote {args.out / name} ({image.width}x{image.height})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
