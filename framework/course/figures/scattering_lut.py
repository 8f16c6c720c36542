"""Assignment 5: the table D(h, mu) and the subtraction trick, with its ground case."""
from __future__ import annotations

import numpy as np

from ... import reference
from ...scene import Scene
from . import arrow, new_figure, planet_axes

ALTITUDES = 96
COSINES = 192
EXAGGERATE = 8.0


def depth_table(scene: Scene):
    """D(h, mu) to the top of the atmosphere (float64 reference), shape (ALTITUDES, COSINES),
    NaN for the rays that meet the ground; and the altitudes and cosines."""
    h = np.linspace(0.0, 1.0, ALTITUDES)
    mu = np.linspace(-1.0, 1.0, COSINES)
    r = scene.planet.radius + h * scene.thickness
    cosine, radius = np.meshgrid(mu, r)
    directions = np.stack([np.sqrt(1 - cosine ** 2), cosine, np.zeros_like(cosine)], -1)
    origins = np.stack([np.zeros_like(radius), radius, np.zeros_like(radius)], -1)
    depth = reference.optical_depth_to_top(scene, origins, directions, 96)
    horizon = -np.sqrt(np.maximum(1 - (scene.planet.radius / r) ** 2, 0.0))
    return np.where(mu[None, :] < horizon[:, None], np.nan, depth), h, mu, horizon


def lut_table():
    figure, (table, slices) = new_figure(2, 3.2)
    scene = Scene()
    depth, h, mu, horizon = depth_table(scene)
    image = table.imshow(np.log10(np.maximum(depth, 1e-3)), origin="lower", aspect="auto", extent=(-1, 1, 0, 1), cmap="viridis")
    table.set_facecolor("#c8c8c8")
    table.plot(horizon, h, color="white", lw=1)
    table.text(-0.97, 0.45, "rays into\nthe ground", fontsize=7.5)
    table.set_xlabel("mu: cosine from the vertical", fontsize=8)
    table.set_ylabel("altitude h (units of T)", fontsize=8)
    table.tick_params(labelsize=7)
    colour_bar = figure.colorbar(image, ax=table)
    colour_bar.ax.tick_params(labelsize=7)
    colour_bar.set_label("log10 D(h, mu)", fontsize=8)
    table.set_title("D(h, mu) to the top (reference)", fontsize=9)
    for row, colour in ((0, "black"), (ALTITUDES // 4, "#3050c0"), (ALTITUDES // 2, "#30a030")):
        slices.semilogy(mu, depth[row], color=colour, label=f"h = {h[row]:.2f}")
    slices.axvline(0.0, color="grey", lw=0.6, ls="--")
    slices.set_xlabel("mu", fontsize=8)
    slices.set_ylabel("D (units of T)", fontsize=8)
    slices.tick_params(labelsize=7)
    slices.legend(fontsize=7)
    slices.set_title("rows of the table: steep at the horizon", fontsize=9)
    figure.tight_layout()
    return figure


def _segment_panel(axes, a, b, ground_case: bool):
    scene = Scene()
    top = planet_axes(axes, planet_radius=scene.planet.radius, atmosphere_radius=scene.atmosphere.radius,
                      exaggerate=EXAGGERATE)
    u = (b - a) / np.linalg.norm(b - a)
    along = -u if ground_case else u
    start, end = (b, a) if ground_case else (a, b)
    across = np.array([-along[1], along[0]]) * 0.12       # the two paths drawn side by side
    for point, colour, shift, name in ((start, "#c05000", across, "minuend"), (end, "#3050c0", -across, "subtrahend")):
        _, exit_ = (float(t) for t in reference.ray_sphere(np.append(point, 0), np.append(along, 0), top))
        axes.plot(*zip(point + shift, point + exit_ * along + shift), color=colour, lw=2.2 if name == "minuend" else 1.2)
    if ground_case:
        hit, _ = (float(t) for t in reference.ray_sphere(np.append(a, 0), np.append(u, 0), scene.planet.radius))
        axes.plot(*zip(b, a + hit * u), color="black", ls=":", lw=1)
        axes.text(*(a + hit * u + np.array([0.15, -0.1])), "the line goes on\ninto the planet", fontsize=7)
    axes.plot(*zip(a, b), color="black", lw=2)
    for point, name in ((a, "a"), (b, "b")):
        axes.plot(*point, "ko", ms=4)
        axes.text(point[0] - 0.15, point[1] + 0.2, name, fontsize=9)
    arrow(axes, a, a + 0.9 * u, color="black", text="u", offset=(0.0, -0.4), fontsize=8)
    axes.set_xlim(-4.5, 4.5)
    axes.set_ylim(9.0, 12.3)
    axes.axis("off")


def subtraction_trick():
    figure, (up, down) = new_figure(2, 2.6)
    _segment_panel(up, np.array([-2.5, 10.3]), np.array([0.5, 11.0]), ground_case=False)
    up.set_title("D(a b) = D(a, u) - D(b, u)\norange: from a to the top; blue: from b", fontsize=9)
    _segment_panel(down, np.array([-2.5, 11.2]), np.array([0.5, 10.2]), ground_case=True)
    down.set_title("ground case: D(a b) = D(b, -u) - D(a, -u)\norange: from b back to the top; blue: from a",
                   fontsize=9)
    figure.text(0.5, 0.02, f"air drawn {EXAGGERATE:g}x thicker; both differences read the table only "
                           "along rays that stay in the air", ha="center", fontsize=7.5)
    figure.tight_layout(rect=(0, 0.05, 1, 1))
    return figure


FIGURES = {"lut_table.png": lut_table, "subtraction_trick.png": subtraction_trick}
