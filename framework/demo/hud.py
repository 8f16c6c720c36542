"""The heads-up display: text and the heat map's legend drawn with Pillow (its built-in bitmap
font) into an RGBA image the window's size, which display.frag blends over the picture.

What it shows (HudContent): a panel at the top left (frame rate and time, method and samples,
the automatic choice's error, altitude and sun, progressive level), a label at the bottom of
each half of a split view, the difference view's colour scale with its figures, and the key
help (H). Everything is computed from plain values, so tests draw the same image without a
window.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import moderngl
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ..heat_scale import HEAT_LOG10_RANGE, heat_colors

FONT = ImageFont.load_default_imagefont()      # 6 x 11 pixels a character
LINE = 12                                      # pixels from one text line to the next
PAD = 3                                        # pixels between a panel's edge and its text
PANEL_ALPHA = 170                              # the panels' black backing (of 255)
LEGEND_WIDTH = 200                             # the colour bar, pixels
LEGEND_HEIGHT = 8


@dataclass(frozen=True)
class HudContent:
    lines: tuple[str, ...] = ()                         # the panel at the top left
    labels: tuple[tuple[int, str], ...] = ()            # (left pixel column, text): split halves
    legend: tuple[str, ...] | None = None               # the heat map's figures; None: no legend
    help: tuple[str, ...] = field(default=())           # key help lines; empty: hidden

    def as_dict(self) -> dict:
        return {"lines": list(self.lines), "labels": [list(label) for label in self.labels],
                "legend": None if self.legend is None else list(self.legend),
                "help": list(self.help)}

    @staticmethod
    def from_dict(data: dict) -> "HudContent":
        return HudContent(tuple(data["lines"]), tuple((int(x), text) for x, text in data["labels"]),
                          None if data["legend"] is None else tuple(data["legend"]), tuple(data["help"]))


def _text_size(lines) -> tuple[int, int]:
    width = max((FONT.getbbox(line)[2] for line in lines), default=0)
    return width + 2 * PAD, len(lines) * LINE + 2 * PAD - 1


def _panel(draw: ImageDraw.ImageDraw, x: int, y: int, lines) -> None:
    width, height = _text_size(lines)
    draw.rectangle((x, y, x + width - 1, y + height - 1), fill=(0, 0, 0, PANEL_ALPHA))
    for i, line in enumerate(lines):
        draw.text((x + PAD, y + PAD + i * LINE), line, font=FONT, fill=(255, 255, 255, 255))


def legend_ticks() -> list[tuple[float, str]]:
    """(fraction along the bar, label) at each power of ten of the heat scale."""
    low, high = HEAT_LOG10_RANGE
    return [((p - low) / (high - low), f"{10.0 ** (p + 2):g}%") for p in range(int(low), int(high) + 1)]


def _legend(image: Image.Image, draw: ImageDraw.ImageDraw, lines) -> None:
    width, height = image.size
    low, high = HEAT_LOG10_RANGE
    text_w, text_h = _text_size(lines)
    box_w = max(text_w, LEGEND_WIDTH + 2 * PAD + 24)
    box_h = text_h + LEGEND_HEIGHT + LINE + PAD
    x0, y0 = max((width - box_w) // 2, 0), max(height - box_h - 4, 0)
    _panel(draw, x0, y0, lines)
    draw.rectangle((x0, y0 + text_h, x0 + box_w - 1, y0 + box_h - 1), fill=(0, 0, 0, PANEL_ALPHA))
    bar_x, bar_y = x0 + PAD + 12, y0 + text_h
    colors = heat_colors(10.0 ** np.linspace(low, high, LEGEND_WIDTH))
    bar = np.concatenate([np.repeat(colors[None], LEGEND_HEIGHT, axis=0),
                          np.full((LEGEND_HEIGHT, LEGEND_WIDTH, 1), 255, np.uint8)], axis=-1)
    image.paste(Image.fromarray(bar, "RGBA"), (bar_x, bar_y))
    for fraction, label in legend_ticks():
        x = bar_x + round(fraction * (LEGEND_WIDTH - 1))
        draw.line((x, bar_y + LEGEND_HEIGHT, x, bar_y + LEGEND_HEIGHT + 2), fill=(255, 255, 255, 255))
        label_w = FONT.getbbox(label)[2]
        draw.text((x - label_w // 2, bar_y + LEGEND_HEIGHT + 2), label, font=FONT,
                  fill=(255, 255, 255, 255))


def _help(draw: ImageDraw.ImageDraw, lines, size: tuple[int, int]) -> None:
    """The key help in as many columns side by side as the window's height needs."""
    rows = max((size[1] - 2 * PAD - 8) // LINE, 1)
    columns = [lines[i:i + rows] for i in range(0, len(lines), rows)]
    widths = [_text_size(column)[0] for column in columns]
    x = max((size[0] - sum(widths)) // 2, 0)
    y = max((size[1] - _text_size(columns[0])[1]) // 2, 0)
    for column, width in zip(columns, widths):
        _panel(draw, x, y, column)
        x += width


def draw_hud(content: HudContent, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 4) uint8 RGBA, row 0 at the top; alpha 0 where the picture shows through."""
    image = Image.new("RGBA", size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(image)
    if content.lines:
        _panel(draw, 4, 4, content.lines)
    for x, text in content.labels:
        _panel(draw, x + 4, size[1] - _text_size([text])[1] - 4, [text])
    if content.legend is not None:
        _legend(image, draw, content.legend)
    if content.help:
        _help(draw, content.help, size)
    return np.asarray(image)


def blend(picture: np.ndarray, hud: np.ndarray) -> np.ndarray:
    """What display.frag shows: the picture (H, W, 3 uint8) under the HUD (H, W, 4), as uint8."""
    alpha = hud[..., 3:].astype(np.float64) / 255.0
    mixed = picture.astype(np.float64) * (1.0 - alpha) + hud[..., :3].astype(np.float64) * alpha
    return np.round(mixed).astype(np.uint8)


def drawn_boxes(alpha: np.ndarray) -> tuple[tuple[int, int, int, int], ...]:
    """Rectangles (x, y, width, height, y counted from the bottom row up as a GL scissor box)
    that cover every pixel of `alpha` (H, W, row 0 at the top) that is not 0: one for each run
    of consecutive rows that have any, as wide as those rows' drawn columns."""
    height = alpha.shape[0]
    rows = np.flatnonzero(alpha.any(axis=1))
    if rows.size == 0:
        return ()
    breaks = np.flatnonzero(np.diff(rows) > 1)
    boxes = []
    for first, last in zip(rows[np.r_[0, breaks + 1]], rows[np.r_[breaks, rows.size - 1]]):
        columns = np.flatnonzero(alpha[first:last + 1].any(axis=0))
        boxes.append((int(columns[0]), int(height - 1 - last), int(columns[-1] - columns[0] + 1),
                      int(last - first + 1)))
    return tuple(boxes)


class HudLayer:
    """The HUD's texture and the boxes where it has something, redrawn (and uploaded) only
    when its content or size changes."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.texture: moderngl.Texture | None = None
        self.content: HudContent | None = None
        self.boxes: tuple[tuple[int, int, int, int], ...] = ()
        self.uploads = 0                # how many times the texture was written

    def update(self, content: HudContent, size: tuple[int, int]) -> moderngl.Texture:
        if self.texture is None or self.texture.size != size:
            if self.texture is not None:
                self.texture.release()
            self.texture = self.ctx.texture(size, 4)
            self.content = None
        if content != self.content:
            image = draw_hud(content, size)
            self.texture.write(np.ascontiguousarray(image[::-1]).tobytes())
            self.boxes = drawn_boxes(image[..., 3])
            self.content = content
            self.uploads += 1
        return self.texture

    def release(self) -> None:
        if self.texture is not None:
            self.texture.release()
            self.texture = None
