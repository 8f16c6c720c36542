"""Bonus C: where the sky-view table's rows go, against the sky they sample."""
from __future__ import annotations

import math

import numpy as np

from ... import reference
from ...scene import preset
from ...skyview import SKYVIEW_SIZE, horizon_zenith_angle
from . import SKY, new_figure

DIRECTIONS = 1200


def sky_in_the_sun_plane(scene, zenith):
    """Reference radiance (luminance) of the camera's rays at the given zenith angles, in the
    vertical plane through the sun, on the side away from it (no Mie peak of the sun)."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    up = eye / np.linalg.norm(eye)
    sun = np.asarray(scene.sun.direction, dtype=np.float64)
    towards_sun = sun - np.dot(sun, up) * up
    towards_sun /= np.linalg.norm(towards_sun)
    directions = np.cos(zenith)[:, None] * up - np.sin(zenith)[:, None] * towards_sun
    eyes = np.broadcast_to(eye, directions.shape)
    ground, _ = reference.ray_sphere(eyes, directions, scene.planet.radius)
    _, top = reference.ray_sphere(eyes, directions, scene.atmosphere.radius)
    end = np.where(ground > 0, ground, top)
    radiance, _ = reference.in_scattering(scene, eyes, directions, np.zeros_like(end), end, orders=(32, 32))
    return radiance @ np.array([0.2126, 0.7152, 0.0722])


def skyview_rows():
    scene = preset("sunset")
    horizon = horizon_zenith_angle(scene)
    rows = SKYVIEW_SIZE[1]
    half = rows // 2
    x = (np.arange(half) + 0.5) / half
    split = np.concatenate([horizon * (1 - x ** 2), horizon + (math.pi - horizon) * x ** 2])
    linear = math.pi * (np.arange(rows) + 0.5) / rows
    figure, (sky, spacing) = new_figure(2, 3.2, sharex=True)
    zenith = np.linspace(0.0, math.pi, DIRECTIONS)
    sky.semilogy(np.degrees(zenith), sky_in_the_sun_plane(scene, zenith), color=SKY)
    sky.set_ylabel("Iv, luminance (reference)", fontsize=8)
    sky.set_title("sunset camera, away from the sun:\nthe sky jumps at the horizon", fontsize=9)
    for axes in (sky, spacing):
        axes.axvline(math.degrees(horizon), color="crimson", lw=0.8)
        axes.set_xlabel("zenith angle (degrees)", fontsize=8)
        axes.tick_params(labelsize=7)
    sky.text(math.degrees(horizon) + 2, sky.get_ylim()[0] * 3, f"Z = {math.degrees(horizon):.2f}",
             fontsize=7, color="crimson")
    spacing.vlines(np.degrees(linear), 0.05, 0.45, color="grey", lw=0.6)
    spacing.vlines(np.degrees(split), 0.55, 0.95, color=SKY, lw=0.6)
    spacing.set_yticks([0.25, 0.75], ["linear\nin theta", "split at Z,\nsquare roots"], fontsize=7)
    spacing.set_ylim(0, 1)
    spacing.set_title(f"the {rows} rows' centres: crowded beside Z,\nnever one across it", fontsize=9)
    figure.tight_layout()
    return figure


FIGURES = {"skyview_rows.png": skyview_rows}
