"""The handout's figures, one module per assignment, each drawn with matplotlib (the optional
extra `plot`) from the framework's own numbers: the course's world (framework/scene.py), the
float64 reference (framework/reference.py) and its tables. Every module has a FIGURES dict of
file name -> function returning a matplotlib Figure; `python -m framework.course.handout_figures`
writes them all (and the rendered ones) into assignments/figures/.
"""
from __future__ import annotations

DPI = 100
WIDTH = 6.4                   # inches: 640 pixels at DPI
SKY = "#4a7fd0"               # the colours the diagrams share
GROUND = "#8a7650"
AIR = "#dbe8fb"
SUN = "#e0a000"
MODULES = ("camera", "ray_sphere", "terrain", "scattering_slow", "scattering_lut",
           "scattering_closed_form", "shadow_split", "closed_form_all", "skyview")


def new_figure(columns: int = 1, height: float = 3.2, **kwargs):
    """A figure WIDTH wide with `columns` axes side by side."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(1, columns, figsize=(WIDTH, height), dpi=DPI, **kwargs)
    return figure, axes


def planet_axes(axes, centre=(0.0, 0.0), planet_radius: float = 10.0, atmosphere_radius: float = 10.25,
                exaggerate: float = 1.0):
    """The planet (brown disc) and its atmosphere (blue shell) drawn on `axes`, the shell
    `exaggerate` times thicker than it is (said in each caption that does it)."""
    from matplotlib.patches import Circle
    top = planet_radius + exaggerate * (atmosphere_radius - planet_radius)
    axes.add_patch(Circle(centre, top, color=AIR, zorder=0))
    axes.add_patch(Circle(centre, planet_radius, color=GROUND, zorder=1))
    axes.set_aspect("equal")
    return top


def arrow(axes, start, end, color="black", text=None, offset=(0.0, 0.0), width=1.4, **kwargs):
    """An arrow from start to end, labelled at its tip."""
    axes.annotate("", xy=end, xytext=start,
                  arrowprops=dict(arrowstyle="-|>", color=color, lw=width, shrinkA=0, shrinkB=0))
    if text:
        axes.text(end[0] + offset[0], end[1] + offset[1], text, color=color, **kwargs)


def all_figures() -> dict:
    """File name -> function that draws it, over every module in the handout's order."""
    import importlib
    figures = {}
    for name in MODULES:
        figures.update(importlib.import_module(f"{__name__}.{name}").FIGURES)
    return figures
