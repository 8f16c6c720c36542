"""Assignment 6: O'Neil's scale() against the exact optical depth."""
from __future__ import annotations

import numpy as np

from ... import reference
from ...scale_fit import ONEIL_COEFFICIENTS, scale_curve
from ...scene import Scene
from . import new_figure

ANGLES = np.linspace(0.0, 110.0, 441)      # degrees from the vertical
ALTITUDES = ((0.0, "black"), (0.5, "#3050c0"), (0.9, "#30a030"))


def exact_depth(scene: Scene, altitude: float, theta_deg):
    """D from altitude h along rays at theta from the vertical to the top (float64)."""
    theta = np.radians(theta_deg)
    directions = np.stack([np.sin(theta), np.cos(theta), np.zeros_like(theta)], -1)
    origin = np.broadcast_to([0.0, scene.planet.radius + altitude * scene.thickness, 0.0], directions.shape)
    return reference.optical_depth_to_top(scene, origin, directions, 256)


def scale_against_exact():
    figure, (curves, errors) = new_figure(2, 3.2)
    scene = Scene()
    h0 = scene.atmosphere.scale_height
    cosine = np.cos(np.radians(ANGLES))
    fitted = scale_curve(ONEIL_COEFFICIENTS, h0, cosine)
    in_air = ANGLES <= 90.0 + 1e-9
    curves.semilogy(ANGLES[in_air], exact_depth(scene, 0.0, ANGLES[in_air]), color="black", lw=2.5,
                    alpha=0.35, label="exact D(0, mu), reference")
    curves.semilogy(ANGLES, fitted, color="crimson", lw=1.2, label="scale(mu), O'Neil's fit")
    curves.axvline(90.0, color="grey", lw=0.6, ls="--")
    curves.text(91.5, 0.3, "horizon:\nthe fit's end", fontsize=7, color="grey")
    curves.set_xlabel("angle from the vertical at sea level (degrees)", fontsize=8)
    curves.set_ylabel("optical depth to the top (units of T)", fontsize=8)
    curves.tick_params(labelsize=7)
    curves.legend(fontsize=7, loc="upper left")
    curves.set_title("scale(): fitted at sea level, 0-90 degrees,\nand exploding past them", fontsize=9)
    for altitude, colour in ALTITUDES:
        exact = exact_depth(scene, altitude, ANGLES[in_air])
        closed = np.exp(-altitude / h0) * fitted[in_air]
        errors.plot(ANGLES[in_air], 100 * (closed / exact - 1), color=colour, label=f"h = {altitude:g}")
    errors.axhline(0.0, color="grey", lw=0.6)
    errors.set_xlabel("angle from the vertical (degrees)", fontsize=8)
    errors.set_ylabel("rho(h) scale(mu) / D - 1 (%)", fontsize=8)
    errors.tick_params(labelsize=7)
    errors.legend(fontsize=7)
    errors.set_title("rho(h) scale(mu) at other altitudes:\nthe fit assumed sea level", fontsize=9)
    figure.tight_layout()
    return figure


FIGURES = {"scale_against_exact.png": scale_against_exact}
