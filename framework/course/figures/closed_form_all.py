"""Bonus B: the Chapman closed form and O'Neil's fit against the exact depth, down past the
horizontal. The Chapman model is the staff's (framework/grading/chapman_model.py, not in a
release): in a release this figure is the committed PNG."""
from __future__ import annotations

import math

import numpy as np

from ...scale_fit import ONEIL_COEFFICIENTS, scale_curve
from ...scene import Scene
from . import new_figure
from .scattering_closed_form import exact_depth

ALTITUDE = 0.5              # h of the rays' origin (units of T)


def chapman_against_exact():
    from ...grading.chapman_model import optical_depth_chapman
    figure, (curves, errors) = new_figure(2, 3.2)
    scene = Scene()
    h0 = scene.atmosphere.scale_height
    r = scene.planet.radius + ALTITUDE * scene.thickness
    horizon = math.degrees(math.acos(-math.sqrt(1 - (scene.planet.radius / r) ** 2)))
    angles = np.linspace(0.0, horizon - 0.05, 400)
    theta = np.radians(angles)
    exact = exact_depth(scene, ALTITUDE, angles)
    chapman = np.array([optical_depth_chapman(scene, np.array([0.0, r, 0.0]), np.array([math.sin(t), math.cos(t), 0.0]))
                        for t in theta])
    oneil = math.exp(-ALTITUDE / h0) * scale_curve(ONEIL_COEFFICIENTS, h0, np.cos(theta))
    curves.semilogy(angles, exact, color="black", lw=2.5, alpha=0.35, label="exact (reference)")
    curves.semilogy(angles, chapman, color="#3050c0", lw=1.0, label="Chapman, bonus B")
    curves.semilogy(angles, oneil, color="crimson", lw=1.0, label="rho(h) scale(mu), O'Neil")
    errors.plot(angles, 100 * (chapman / exact - 1), color="#3050c0", label="Chapman")
    errors.plot(angles, 100 * (oneil / exact - 1), color="crimson", label="O'Neil")
    errors.set_yscale("symlog", linthresh=1.0)
    for axes in (curves, errors):
        axes.axvline(90.0, color="grey", lw=0.6, ls="--")
        axes.set_xlabel(f"angle from the vertical at h = {ALTITUDE:g} (degrees)", fontsize=8)
        axes.tick_params(labelsize=7)
        axes.legend(fontsize=7, loc="upper left")
    curves.set_ylabel("optical depth to the top (units of T)", fontsize=8)
    errors.set_ylabel("relative error (%), symmetric log", fontsize=8)
    curves.set_title(f"upward, horizontal and downward rays\n(the horizon is at {horizon:.1f} degrees)",
                     fontsize=9)
    errors.set_title("error against the exact depth", fontsize=9)
    figure.tight_layout()
    return figure


FIGURES = {"chapman_against_exact.png": chapman_against_exact}
