"""The benchmark's pictures (matplotlib, the optional `plot` extra)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .analysis import pareto_front
from .config import CURVES
from .measure import Row
from .scaling import Series
from .validity import THRESHOLD, ValidityMap

COLOURS = {"slow": "tab:red", "lut": "tab:blue", "closed": "tab:green", "closed-fitted": "tab:olive",
           "slow_split": "tab:pink", "lut_split": "tab:cyan", "lut_horizon": "tab:purple",
           "closed_all": "lime", "closed_chapman": "tab:brown", "precomputed": "black",
           "skyview": "tab:orange"}
# The course's methods solid, the framework's own dashed.
COURSE_CURVES = ("slow", "lut", "closed", "closed-fitted")


def matplotlib_missing() -> str | None:
    """None if matplotlib can be imported, else the one line to print."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return "matplotlib is not installed (pip install -e '.[plot]'): no pictures, CSV and Markdown only"
    return None


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def pareto_picture(rows: list[Row], presets, target: float, path: Path, title: str) -> Path:
    plt = _pyplot()
    columns = min(3, len(presets))
    lines = math.ceil(len(presets) / columns)
    fig, axes = plt.subplots(lines, columns, figsize=(5.5 * columns, 4.5 * lines + 1.2),
                             squeeze=False)
    for ax, name in zip(axes.flat, presets):
        for curve in CURVES:
            mine = [r for r in rows if r.preset == name and r.curve == curve]
            if not mine:
                continue
            floor = 1e-6
            colour = COLOURS.get(curve, "grey")
            ax.scatter([r.time_ms for r in mine], [max(r.mean_relative, floor) for r in mine],
                       s=6, alpha=0.25, color=colour)
            front = pareto_front(mine)
            ax.plot([r.time_ms for r in front], [max(r.mean_relative, floor) for r in front],
                    marker="o", ms=3, color=colour, label=curve, lw=1.2,
                    ls="-" if curve in COURSE_CURVES else "--")
        ax.axhline(target, color="grey", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(name)
        ax.set_xlabel("frame time (ms)")
        ax.set_ylabel("mean relative error")
        ax.grid(True, which="both", alpha=0.2)
    for ax in list(axes.flat)[len(presets):]:
        ax.axis("off")
    # One legend for every panel, below them: the union of the curves drawn.
    legend = {}
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    fig.legend(legend.values(), legend.keys(), loc="lower center", ncol=min(len(legend), 6),
               fontsize=9, frameon=False)
    fig.suptitle(title + "; Pareto front of each method (dashed: the framework's own), "
                 "dots: every configuration", fontsize=10)
    fig.tight_layout(rect=(0, 1.0 / (4.5 * lines + 1.2), 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def scaling_picture(series: list[Series], path: Path, title: str) -> Path:
    plt = _pyplot()
    fig, (by_size, by_samples) = plt.subplots(1, 2, figsize=(11, 4.2))
    for s in series:
        ax = by_size if s.axis == "pixels" else by_samples
        line, = ax.plot(s.work, s.times, marker="o", label=f"{s.label} (k = {s.exponent:.2f})")
        ax.plot(s.work, s.queries, ls=":", color=line.get_color())
    for ax, xlabel in ((by_size, "pixels"), (by_samples, "N, M or N*M")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("frame time (ms); dotted: timer query")
        ax.grid(True, which="both", alpha=0.2)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def validity_picture(validity: ValidityMap, path: Path, title: str) -> Path:
    """One panel per closed form (rows) and sun (columns): log10 error over altitude and elevation."""
    from .validity import CLOSED_FORMS
    plt = _pyplot()
    suns, methods = validity.suns, list(validity.errors)
    fig, axes = plt.subplots(len(methods), len(suns), figsize=(6 * len(suns), 4.8 * len(methods)), squeeze=False)
    rows = np.arange(len(validity.altitudes) + 1) - 0.5
    x = validity.elevations
    edges = np.concatenate([[x[0] - (x[1] - x[0]) / 2], (x[1:] + x[:-1]) / 2, [x[-1] + (x[-1] - x[-2]) / 2]])
    for method, row in zip(methods, axes):
        for ax, sun in zip(row, suns):
            error = np.clip(validity.errors[method][sun], 1e-4, 10.0)
            mesh = ax.pcolormesh(edges, rows, np.log10(error), cmap="viridis", vmin=-4, vmax=1, shading="flat")
            if (error >= THRESHOLD).any() and (error < THRESHOLD).any():
                ax.contour(x, np.arange(len(validity.altitudes)), np.log10(error), levels=[np.log10(THRESHOLD)],
                           colors="white", linewidths=1.0)
            ax.set_yticks(range(len(validity.altitudes)))
            ax.set_yticklabels([f"{h:g}" for h in validity.altitudes], fontsize=7)
            ax.axvline(0.0, color="grey", lw=0.6)
            ax.set_xlabel("view elevation (degrees above the local horizontal)")
            ax.set_ylabel("camera altitude h (fraction of T; > 1 is space)")
            ax.set_title(f"{method} ({CLOSED_FORMS[method]})\n{sun}; white: {THRESHOLD:.0%} contour", fontsize=9)
            fig.colorbar(mesh, ax=ax, label="log10 relative error")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
