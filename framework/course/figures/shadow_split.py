"""Bonus A: the planet's shadow as a cylinder, and the integrand's jump at its edge."""
from __future__ import annotations


import numpy as np

from ... import reference
from ...scene import Scene, Sun, preset
from . import SKY, SUN, new_figure, planet_axes

EXAGGERATE = 10.0
CUMULATIVE_POINTS = 240
VIEW_SAMPLES = 16


def _shadow_diagram(axes):
    scene = Scene(sun=Sun(direction=(1.0, 0.0, 0.0)))
    ri = scene.planet.radius
    top = planet_axes(axes, planet_radius=ri, atmosphere_radius=scene.atmosphere.radius, exaggerate=EXAGGERATE)
    axes.fill_between([-top - 2, 0.0], -ri, ri, color="#555555", alpha=0.35, zorder=0.5, lw=0)
    axes.text(-9.3, 7.0, "shadow:\nP.s < 0 and\n|P - (P.s) s| < Ri", fontsize=7.5, zorder=3)
    for y in (-ri, ri):
        axes.plot([-top - 2, 0.0], [y, y], color="#333333", lw=0.8, ls="--", zorder=3)
    eye = np.array([-4.0, 9.3, 0.0])               # on the night side, in the shadow
    direction = np.array([-0.3, 1.0, 0.0])
    direction /= np.linalg.norm(direction)
    _, length = (float(t) for t in reference.ray_sphere(eye, direction, top))
    s_in, s_out = (float(s) for s in reference.shadow_interval(scene, eye, direction, length))
    line = eye[:2] + np.outer([0.0, s_in, s_out, length], direction[:2])
    axes.plot(*line[1:3].T, color="black", lw=2, zorder=4)
    axes.plot(*line[2:].T, color=SKY, lw=2, zorder=4)
    for point, name in zip(line[1:3], (f"s_in = {s_in:g}", "s_out")):
        axes.plot(*point, "o", color="crimson", ms=4, zorder=5)
        axes.text(point[0] + 0.3, point[1] - 0.1, name, fontsize=8, color="crimson", zorder=5)
    axes.plot(*eye[:2], "ko", ms=3, zorder=5)
    axes.annotate("", xy=(-0.5, 12.9), xytext=(2.4, 12.9),
                  arrowprops=dict(arrowstyle="-|>", color=SUN, lw=1.5))
    axes.text(-0.3, 13.1, "sunlight s", color=SUN, fontsize=8)
    axes.text(-3.6, 8.6, "Pa", fontsize=8, zorder=5)
    axes.set_xlim(-9.5, 2.5)
    axes.set_ylim(6.5, 13.6)
    axes.axis("off")
    axes.set_title(f"the shadow: a half cylinder of radius Ri\n(close-up, air {EXAGGERATE:g}x thicker)", fontsize=9)


def _gathered_light(axes):
    scene = preset("twilight")
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    direction = np.asarray(scene.camera.forward, dtype=np.float64)
    _, t_end = (float(t) for t in reference.ray_sphere(eye, direction, scene.atmosphere.radius))
    t = np.linspace(0.0, t_end, CUMULATIVE_POINTS)
    radiance, _ = reference.in_scattering(scene, eye, direction, np.zeros_like(t), t)
    s_in, s_out = (float(s) for s in reference.shadow_interval(scene, eye, direction, t_end))
    luminance = radiance @ np.array([0.2126, 0.7152, 0.0722])
    axes.plot(t, luminance / luminance[-1], color=SKY)
    axes.axvspan(s_in, s_out, color="#555555", alpha=0.3, lw=0)
    axes.text(0.5 * (s_in + s_out), 0.5, "in the\nshadow", ha="center", fontsize=7.5)
    midpoints = (np.arange(VIEW_SAMPLES) + 0.5) * t_end / VIEW_SAMPLES
    axes.plot(midpoints, np.zeros_like(midpoints) - 0.04, "|", color="crimson", ms=6)
    axes.text(0.0, -0.15, f"N = {VIEW_SAMPLES} midpoints: the edge lies between two", fontsize=7, color="crimson")
    axes.set_xlabel("distance along the view ray (world units)", fontsize=8)
    axes.set_ylabel("Iv gathered from Pa (of the total)", fontsize=8)
    axes.set_ylim(-0.22, 1.05)
    axes.tick_params(labelsize=7)
    axes.set_title("twilight preset, centre ray (reference):\nno light is gathered in the shadow", fontsize=9)


def shadow_cylinder():
    figure, (diagram, gathered) = new_figure(2, 3.4, gridspec_kw={"width_ratios": [1.3, 1.0]})
    _shadow_diagram(diagram)
    _gathered_light(gathered)
    figure.tight_layout()
    return figure


FIGURES = {"shadow_cylinder.png": shadow_cylinder}
