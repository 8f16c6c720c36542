"""How much float32 rounding moves the leaderboard's error measure, and how much fewer samples do.

    python -m framework.bench.leaderboard_noise [--draws 4]

For each scattering assignment with a [leaderboard] table, draws views as the board does
(leaderboard.draw_views, `--draws` times, seeded so that runs agree) and prints, for rewrites
of the reference solution that are exact in real arithmetic, how far their mean relative error
against the float64 reference moves from the solution's (largest change relative to the
solution's error, and absolute); then the same for the solution asked for fewer samples than
the board's. leaderboard.FLOAT32_NOISE must lie above the first and well below the second.
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from .. import reference
from ..gl_context import create_context
from ..grading import leaderboard
from ..grading.spec import load_spec
from ..layout import SOLUTIONS_DIR
from ..metrics import compare
from ..renderer import Renderer

SAMPLE = "    vec3 p = eye + (t_start + (float(i) + 0.5) * step) * dir;\n"
SCALE = "    sum *= step / atmosphere_thickness();\n"
ENTRY = "    vec3 pa = eye + t_start * dir;\n"
# Rewrites of the outer sum, shared by the three solutions, that change only the rounding.
EXACT_REWRITES = {
    "sample points from Pa": (SAMPLE, "    vec3 p = pa + ((float(i) + 0.5) * step) * dir;\n"),
    "scale applied twice": (SCALE, "    sum *= step;\n    sum /= atmosphere_thickness();\n"),
    "samples in reverse order": (SAMPLE, SAMPLE.replace("float(i)", "float(view_samples - 1 - i)")),
}


def fewer_samples(assignment: str, view: int, light: int) -> dict[str, tuple[str, str]]:
    """The solution with its sample counts lowered to at most `view` (and `light`)."""
    cap = f"    view_samples = min(view_samples, {view});\n"
    if assignment == "scattering_slow":
        cap += f"    light_samples = min(light_samples, {light});\n"
    return {f"at most {view} samples": (ENTRY, cap + ENTRY)}


def variant(folder: Path, file: str, old: str, new: str) -> Path:
    source = (SOLUTIONS_DIR / file).read_text()
    assert source.count(old) == 1, f"{file}: the rewrite's anchor is not there once"
    folder.mkdir(parents=True)
    (folder / file).write_text(source.replace(old, new))
    return folder


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=4, help="runs of the board's views per assignment")
    args = parser.parse_args(argv)
    ctx = create_context()
    solution = Renderer(ctx)
    with tempfile.TemporaryDirectory() as scratch:
        for assignment in ("scattering_slow", "scattering_lut", "scattering_closed_form"):
            spec = load_spec(assignment)
            board, method = spec.leaderboard, leaderboard.board_method(spec.leaderboard)
            rng = np.random.default_rng(0)
            views = [v for _ in range(args.draws) for v in leaderboard.draw_views(board, rng)]
            truths = [reference.render(v.scene, v.width, v.height, leaderboard.REFERENCE_ORDERS) for v in views]

            def errors(renderer: Renderer) -> np.ndarray:
                return np.array([compare(renderer.render(v.scene, method, v.width, v.height).hdr, truth,
                                         v.scene.exposure).mean_relative for v, truth in zip(views, truths)])

            honest = errors(solution)
            print(f"{assignment}, {method.label}, {len(views)} views: the solution's error "
                  f"{honest.min():.4%} to {honest.max():.4%}")
            n, m = board.samples
            rewrites = {**EXACT_REWRITES, **fewer_samples(assignment, n - 2, m - 2)}
            for name, (old, new) in rewrites.items():
                folder = variant(Path(scratch) / assignment / name.replace(" ", "_"), spec.file, old, new)
                change = errors(Renderer(ctx, folder)) - honest
                print(f"  {name:26s} change of the error: {np.abs(change / honest).max():.3%} of it "
                      f"(smallest {(change / honest).min():+.3%}), {np.abs(change).max():.2e} absolute")


if __name__ == "__main__":
    main()
