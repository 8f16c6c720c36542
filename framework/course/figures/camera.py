"""Assignment 1: the camera's basis and where the pixel centres go."""
from __future__ import annotations

import math

import numpy as np

from ... import reference
from . import SKY, arrow, new_figure

FOV_Y = 50.0                      # degrees
IMAGE = (6, 4)                    # a tiny image: width x height pixels
FORWARD = np.array([1.0, -0.35, 0.0]) / math.hypot(1.0, 0.35)
UP = np.array([0.0, 1.0, 0.0])    # the world's up: not orthogonal to forward


def camera_basis():
    figure, (side, plane) = new_figure(2, 3.3, gridspec_kw={"width_ratios": [1.0, 1.25]})
    tan_half = math.tan(math.radians(FOV_Y) / 2)
    right = np.cross(FORWARD, UP)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, FORWARD)
    # Side view (the plane of forward and up): the rays of the image's middle column.
    x = np.full(IMAGE[1], IMAGE[0] / 2)
    y = np.arange(IMAGE[1]) + 0.5
    rays = reference.primary_ray(np.stack([x, y], -1), IMAGE, FORWARD, UP, FOV_Y)
    centre = FORWARD
    for ray in rays:
        hit = ray / np.dot(ray, FORWARD)           # on the image plane, one unit ahead
        side.plot([0, hit[0]], [0, hit[1]], color=SKY, lw=0.8)
        side.plot(*hit[:2], "o", color=SKY, ms=3)
    for sign in (-1, 1):
        edge = centre + sign * tan_half * true_up
        side.plot([0, edge[0] * 1.15], [0, edge[1] * 1.15], color="grey", lw=0.8, ls="--")
    top, bottom = centre + tan_half * true_up, centre - tan_half * true_up
    side.plot([bottom[0], top[0]], [bottom[1], top[1]], color="black", lw=2)
    arrow(side, (0, 0), FORWARD[:2], text=" forward", offset=(0.02, -0.12), fontsize=9)
    arrow(side, (0, 0), 0.6 * UP[:2], color="#b05000", text="up (world)", offset=(-0.45, 0.03), fontsize=9)
    arrow(side, (0, 0), 0.6 * true_up[:2], color="#008040", text="true_up", offset=(0.03, 0.0), fontsize=9)
    side.annotate("", xy=top[:2], xytext=centre[:2],
                  arrowprops=dict(arrowstyle="<->", color="black", lw=0.8))
    side.text(*(centre + 0.5 * tan_half * true_up + 0.06 * FORWARD)[:2], "tan(fov_y/2)", fontsize=8)
    side.text(1.3, -0.92, "fov_y", fontsize=8, color="grey")
    side.text(-0.05, -0.12, "eye", fontsize=9, ha="right")
    side.set_title("side view: the rays of one column", fontsize=9)
    side.set_aspect("equal")
    side.set_xlim(-0.35, 1.45)
    side.set_ylim(-1.0, 0.75)
    side.axis("off")
    # The image plane seen from the eye: pixel centres, ndc, aspect.
    width, height = IMAGE
    aspect = width / height
    for i in range(width + 1):
        plane.plot([2 * i / width - 1] * 2, [-1, 1], color="lightgrey", lw=0.8)
    for j in range(height + 1):
        plane.plot([-1, 1], [2 * j / height - 1] * 2, color="lightgrey", lw=0.8)
    cx = 2 * (np.arange(width) + 0.5) / width - 1
    cy = 2 * (np.arange(height) + 0.5) / height - 1
    gx, gy = np.meshgrid(cx, cy)
    plane.plot(gx, gy, "o", color=SKY, ms=3)
    plane.plot(cx[0], cy[0], "o", color="crimson", ms=5)
    plane.annotate("pixel (0.5, 0.5)\nndc = 2 pixel / resolution - 1\n= (-5/6, -3/4)", (cx[0], cy[0]),
                   xytext=(-0.35, -1.62), fontsize=7.5, color="crimson",
                   arrowprops=dict(arrowstyle="-", color="crimson", lw=0.6))
    plane.text(-1.0, 1.05, "(0, 4): top-left", fontsize=7)
    plane.text(-1.0, -1.12, "(0, 0): origin", fontsize=7)
    plane.text(1.0, -1.12, "(6, 0)", fontsize=7, ha="right")
    arrow(plane, (0, 0), (0.6, 0), color="#b00060", text=" right (x aspect tan)", offset=(0, -0.16), fontsize=8)
    arrow(plane, (0, 0), (0, 0.6), color="#008040", text=" true_up (x tan)", offset=(0, 0.05), fontsize=8)
    plane.set_title(f"the image plane, {width}x{height} pixels: ndc in [-1, 1], "
                    f"\nx spans {aspect:.2f} tan(fov_y/2) either side", fontsize=9)
    plane.set_xlim(-1.15, 1.15)
    plane.set_ylim(-1.7, 1.25)
    plane.set_aspect(1 / aspect)
    plane.axis("off")
    figure.tight_layout()
    return figure


FIGURES = {"camera_basis.png": camera_basis}
