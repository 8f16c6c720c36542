"""Every figure of the handout (assignments/README.md), made from the framework's own code and
data, so that they show what the course computes on this very model:

    python -m framework.course.handout_figures [--out assignments/figures] [--only NAME ...]

The diagrams and curves of the assignments are drawn with matplotlib (the optional extra
`plot`: pip install -e '.[plot]'), one module per assignment in framework/course/figures/.
The chapter "After O'Neil" has three renders by the framework's shaders:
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
import importlib.util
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
from .figures import DPI, all_figures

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
    sky_view = renderer.pre_passes["skyview"]
    sky_view.whole_table = True          # every texel, not only those this view reads
    renderer.render(scene, Method("skyview", bonus_form=True), *SIZE)        # bonus C's layout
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


RENDERED = ("methods_at_sunset.png", "skyview_table.png", "precomputed_slice.png")


def rendered_figures(names) -> dict[str, Image.Image]:
    """The renders of the chapter "After O'Neil" among `names`, drawn by the framework's shaders."""
    if not names:
        return {}
    scene = preset("sunset")
    draw = {"methods_at_sunset.png": methods_figure, "skyview_table.png": skyview_figure,
            "precomputed_slice.png": precomputed_figure}
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        return {name: draw[name](renderer, scene) for name in names}
    finally:
        ctx.release()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=FIGURES_DIR, help="folder for the PNGs")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="just these figures (file names)")
    args = parser.parse_args(argv)
    drawn = all_figures()
    known = list(drawn) + list(RENDERED)
    wanted = args.only or known
    unknown = [name for name in wanted if name not in known]
    if unknown:
        print(f"handout_figures: no figure named {', '.join(unknown)} (known: {', '.join(known)})")
        return 2
    if any(name in drawn for name in wanted) and importlib.util.find_spec("matplotlib") is None:
        print("handout_figures: matplotlib is missing: install the extra, .venv/bin/pip install -e '.[plot]'")
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    for name in (n for n in wanted if n in drawn):
        try:
            figure = drawn[name]()
        except ModuleNotFoundError as error:
            print(f"skipped {name}: it needs {error.name}, which only the staff's repository has")
            continue
        figure.savefig(args.out / name, dpi=DPI)
        width, height = figure.canvas.get_width_height()
        print(f"wrote {args.out / name} ({width}x{height})")
    for name, image in rendered_figures([n for n in wanted if n in RENDERED]).items():
        image.save(args.out / name)
        print(f"wrote {args.out / name} ({image.width}x{image.height})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
