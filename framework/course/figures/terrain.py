"""Assignment 3: the light of a point on the ground and its way to the camera."""
from __future__ import annotations

import math

import numpy as np

from ... import reference
from ...scene import Scene
from . import AIR, GROUND, SUN, arrow, new_figure

CHANNELS = (("red", "#c03030"), ("green", "#30a030"), ("blue", "#3050c0"))


def sunlight_at_sea_level(scene: Scene, elevations_deg):
    """exp(-4 pi K D) of the sun's path from sea level to the top, per channel, shape (n, 3)."""
    elevation = np.radians(elevations_deg)
    directions = np.stack([np.cos(elevation), np.sin(elevation), np.zeros_like(elevation)], -1)
    ground = np.broadcast_to([0.0, scene.planet.radius, 0.0], directions.shape)
    depth = reference.optical_depth_to_top(scene, ground, directions, 128)
    return np.exp(-depth[:, None] * reference.extinction(scene.atmosphere))


def terrain_light():
    figure, (diagram, curves) = new_figure(2, 3.3, gridspec_kw={"width_ratios": [1.2, 1.0]})
    scene = Scene()
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    # A close-up with heights drawn 6 times their size (the air is 0.25 thick).
    stretch = 6.0
    x = np.linspace(-2.2, 2.8, 200)
    ground = -(x ** 2) / (2 * ri)
    top = ground + (ro - ri) * stretch
    diagram.fill_between(x, top, ground, color=AIR)
    diagram.fill_between(x, ground, ground - 0.3, color=GROUND)
    pb = np.array([0.0, 0.0])
    normal = np.array([0.0, 1.0])
    sun = np.array([math.cos(math.radians(35)), math.sin(math.radians(35))])
    pc = pb + sun * ((ro - ri) * stretch / sun[1])
    pa = np.array([-1.7, 0.95])
    diagram.plot(*zip(pb, pc), color=SUN, lw=1.5)
    diagram.text(pc[0] - 0.2, pc[1] + 0.12, "to the sun", color=SUN, fontsize=8)
    diagram.plot(*pc, "o", color=SUN, ms=4)
    diagram.text(pc[0] + 0.1, pc[1] - 0.15, "Pc", fontsize=8)
    arrow(diagram, pb, pb + 0.8 * normal, text="n", offset=(0.05, -0.1), fontsize=8)
    arrow(diagram, pb, pb + 0.8 * sun, color=SUN, text="sun_dir", offset=(0.05, -0.15), fontsize=8)
    diagram.plot(*zip(pa, pb), color="#3050c0", lw=1.5)
    diagram.plot(*pa, "ko", ms=4)
    diagram.plot(*pb, "ko", ms=4)
    diagram.text(pa[0] - 0.1, pa[1] + 0.1, "Pa (camera)", fontsize=8)
    diagram.text(pb[0] - 0.25, pb[1] - 0.3, "Pb", fontsize=8)
    diagram.text(-2.2, -0.62, "Ie = albedo / pi  ESun  sunlight  max(n . sun_dir, 0)\n"
                              "sunlight = exp(-t(Pb Pc)),   I'v = Iv + Ie exp(-t(Pa Pb))",
                 fontsize=7.5, va="top")
    diagram.set_xlim(-2.2, 2.8)
    diagram.set_ylim(-1.15, 1.85)
    diagram.set_aspect("equal")
    diagram.axis("off")
    diagram.set_title("heights drawn 6x: sunlight to Pb, then to the eye", fontsize=9)
    elevations = np.linspace(0.5, 90.0, 180)
    light = sunlight_at_sea_level(scene, elevations)
    for channel, (name, colour) in enumerate(CHANNELS):
        curves.plot(elevations, light[:, channel], color=colour, label=name)
    curves.set_xlabel("sun elevation (degrees)", fontsize=8)
    curves.set_ylabel("sunlight reaching sea level", fontsize=8)
    curves.set_ylim(0, 1)
    curves.tick_params(labelsize=7)
    curves.legend(fontsize=7, loc="lower right")
    curves.set_title("exp(-t) of the sun's path (reference):\nthe low sun is red", fontsize=9)
    figure.tight_layout()
    return figure


FIGURES = {"terrain_light.png": terrain_light}
