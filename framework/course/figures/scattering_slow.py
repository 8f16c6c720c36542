"""Assignment 4: the nested sums of the slow integral, the density and the phase function."""
from __future__ import annotations

import math

import numpy as np

from ... import reference
from ...scene import Scene
from . import SKY, SUN, arrow, new_figure, planet_axes

EXAGGERATE = 6.0           # the diagram's air, drawn thicker than it is
VIEW_SAMPLES = 6
LIGHT_SAMPLES = 4


def slow_geometry():
    figure, axes = new_figure(1, 3.4)
    scene = Scene()
    ri = scene.planet.radius
    top = planet_axes(axes, planet_radius=ri, atmosphere_radius=scene.atmosphere.radius, exaggerate=EXAGGERATE)
    sun = np.array([math.cos(math.radians(30)), math.sin(math.radians(30))])
    eye = np.array([-4.0, ri + 0.25])                 # Pa: a camera in the (drawn) air
    direction = np.array([1.0, 0.08])
    direction /= np.linalg.norm(direction)
    _, t_end = (float(t) for t in reference.ray_sphere(np.append(eye, 0), np.append(direction, 0), top))
    pb = eye + t_end * direction
    axes.plot(*zip(eye, pb), color=SKY, lw=1.5)
    step = t_end / VIEW_SAMPLES
    for i in range(VIEW_SAMPLES):
        p = eye + (i + 0.5) * step * direction
        blocked = np.dot(p, sun) < 0 and abs(p[0] * sun[1] - p[1] * sun[0]) < ri
        axes.plot(*p, "o", ms=5, color=SKY if not blocked else "white", mec=SKY)
    chosen = eye + 3.5 * step * direction
    _, to_top = (float(t) for t in reference.ray_sphere(np.append(chosen, 0), np.append(sun, 0), top))
    pc = chosen + to_top * sun
    axes.plot(*zip(chosen, pc), color=SUN, lw=1.2)
    for j in range(LIGHT_SAMPLES):
        axes.plot(*(chosen + (j + 0.5) * to_top / LIGHT_SAMPLES * sun), "s", ms=3, color=SUN)
    arrow(axes, pc + 0.9 * sun, pc, color=SUN)
    axes.text(*(pc + 0.9 * sun + np.array([0.1, 0.0])), "sunlight", color=SUN, fontsize=8)
    toward_camera = -direction
    arrow(axes, chosen, chosen + 1.4 * toward_camera, color="black")
    axes.text(*(chosen + np.array([-0.3, 0.45])), "theta", fontsize=8)
    axes.plot(*eye, "ko", ms=4)
    axes.plot(*pb, "ko", ms=4)
    axes.text(eye[0] - 0.2, eye[1] - 0.45, "Pa (eye + t_start dir)", fontsize=8)
    axes.text(pb[0] + 0.15, pb[1] - 0.3, "Pb (t_end)", fontsize=8)
    axes.text(chosen[0] + 0.1, chosen[1] - 0.45, "P", fontsize=9)
    axes.text(pc[0] + 0.2, pc[1] - 0.2, "Pc", fontsize=9)
    axes.text(-5.0, 8.4, f"outer sum: {VIEW_SAMPLES} points P (blue) on Pa Pb, step ds = (t_end - t_start) / N / T\n"
                         f"inner sums: D(P Pc) over {LIGHT_SAMPLES} points (orange), D(Pa P) back to the eye\n"
                         "Iv = ESun (K_R F(theta, 0) + K_M F(theta, g)) sum rho(P) exp(-4 pi K (D(P Pc) + D(Pa P))) ds\n"
                         "cos theta = dot(sun_dir, -dir): theta between the sun and the way back to the camera",
              fontsize=7.5, va="top", color="white")
    axes.set_xlim(-5.5, 5.5)
    axes.set_ylim(7.3, 12.2)
    axes.axis("off")
    axes.set_title(f"the nested sums (air drawn {EXAGGERATE:g}x thicker)", fontsize=9)
    figure.tight_layout()
    return figure


def density_and_phase():
    figure, (profile, phase) = new_figure(2, 3.2)
    scene = Scene()
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    r = np.linspace(ri, ro, 200)
    h = (r - ri) / scene.thickness
    profile.plot(reference.density(scene, r), h, color=SKY)
    profile.set_xlabel("rho = exp(-h / H0), H0 = 0.25", fontsize=8)
    profile.set_ylabel("h = (|P| - Ri) / T", fontsize=8)
    world = profile.secondary_yaxis("right", functions=(lambda v: ri + v * scene.thickness,
                                                         lambda v: (v - ri) / scene.thickness))
    world.set_ylabel("|P|, world units", fontsize=8)
    world.tick_params(labelsize=7)
    profile.tick_params(labelsize=7)
    profile.set_title("density: T = 0.25 world units is one unit of h\nand one unit of ds", fontsize=9)
    theta = np.linspace(0.0, 180.0, 721)
    cosine = np.cos(np.radians(theta))
    phase.semilogy(theta, reference.phase(cosine, 0.0), color=SKY, label="Rayleigh, g = 0")
    phase.semilogy(theta, reference.phase(cosine, scene.atmosphere.mie_g), color="crimson",
                   label=f"Mie, g = {scene.atmosphere.mie_g}")
    phase.axvline(180.0, color=SUN, lw=0.8)
    phase.text(176.0, 2e-3, "into\nthe sun", fontsize=7, ha="right", color=SUN)
    phase.set_xlabel("theta (degrees), cos theta = dot(sun_dir, -dir)", fontsize=8)
    phase.set_ylabel("F(theta, g)", fontsize=8)
    phase.tick_params(labelsize=7)
    phase.legend(fontsize=7, loc="upper left")
    peak = float(reference.phase(-1.0, scene.atmosphere.mie_g))
    phase.set_title(f"phase function: the Mie peak\n(F = {peak:.3g} at theta = 180)", fontsize=9)
    figure.tight_layout()
    return figure


FIGURES = {"slow_geometry.png": slow_geometry, "density_and_phase.png": density_and_phase}
