"""The framework against the peer: the widely used minimal 16 x 8 ray-marched sky shader, with its
geometry fixed (framework/shaders/peer_16x8.glsl), at the peer's own error on every preset.

    python -m framework.bench.peer [--presets ...] [--size 512x512] [--error-size 128x96] [--frames 5]

Per preset: the peer's mean error over the displayed pixels (framework/metrics.py) against the
float64 reference at --error-size; each framework method's cheapest configuration at or below
that error there (framework/accuracy.py's ladder, cheapest first by loop iterations, as the
chooser walks it); those and the peer timed at --size, round robin in one process, glFinish to
glFinish (framework/frame_timer.py; a table built once per atmosphere is built before, the
sky-view table is in every frame); the fastest and its speed-up over the peer. Asked (issue 19):
at least 5x on every ground scene, 3.5x from space (a camera at or above the top of the
atmosphere). Writes framework/bench/results/peer.md on llvmpipe, peer-<renderer>.md elsewhere.
"""
from __future__ import annotations

import argparse
import os
import re
import time
from dataclasses import dataclass
from pathlib import Path

import moderngl

from ..accuracy import holding, method_configurations
from ..cli import parse_size
from ..gl_context import create_context, renderer_name
from ..markdown_table import table
from ..measurement import Measurement
from ..methods import names
from ..metrics import compare
from ..programs import ProgramCache, scene_defines
from ..renderer import Frame, Renderer, loop_limit_warning
from ..scene import Method, Scene, preset, preset_names

RESULTS = Path(__file__).resolve().parent / "results"
PEER_FILE = "peer_16x8.glsl"
# The peer has no entry in the registry: its frames carry the slow integral's Method, whose
# uniforms and defines (terrain, Mie) are the scene's; its own file replaces the method's.
CARRIER = Method("slow", view_samples=16, light_samples=8)
SPEED_TARGETS = {"ground": 5.0, "space": 3.5}     # issue 19's "at the fixed peer's error"
SIZE = (512, 512)
ERROR_SIZE = (128, 96)
FRAMES = 7


# The two peers: as the shader does it (the view depth to each step's far end) and with the view
# depth to the sample (half the step less), the more accurate march at the same cost.
PEERS = {"peer": {}, "peer, view depth at the sample": {"PEER_VIEW_DEPTH_AT_SAMPLE": 1}}


class PeerPrograms(ProgramCache):
    """The scene's render.frag with the peer's in-scattering file as SCATTERING."""

    def __init__(self, ctx: moderngl.Context, loader, peer_defines: dict[str, int]):
        super().__init__(ctx, loader)
        self.peer_defines = dict(peer_defines)

    def scene_source(self, scene: Scene, method: Method, aspect: float | None = None):
        defines = {name: value for name, value in
                   scene_defines(scene, CARRIER, aspect, self.specialise).items()
                   if not name.startswith("METHOD_")}
        return self._source("render.frag", {**defines, **self.peer_defines}, {"SCATTERING": PEER_FILE})


class PeerRenderer(Renderer):
    """A renderer whose every scene program is the peer's (the method passed is ignored);
    `variant` a key of PEERS."""

    def __init__(self, ctx: moderngl.Context, variant: str = "peer"):
        super().__init__(ctx)
        self.variant = variant
        self.programs = PeerPrograms(ctx, self.programs.loader, PEERS[variant])

    def render_peer(self, scene: Scene, width: int, height: int) -> Frame:
        return self.render(scene, CARRIER, width, height)


def regime(scene: Scene) -> str:
    """"space" for a camera at or above the top of the atmosphere, else "ground"."""
    return "space" if scene.camera_altitude >= 1.0 else "ground"


def cheapest_at(bench: Measurement, scene: Scene, name: str, error: float, size: tuple[int, int],
                known: dict | None = None) -> tuple[Method, float] | None:
    """The method's first configuration (cheapest by loop iterations) whose error at `size` is
    at most `error`, with that error; None if none on the ladder is. `known`: errors measured
    before, by (scene, method, size), kept up to date."""
    known = {} if known is None else known
    for method in method_configurations(name, Method.table_size):
        if loop_limit_warning(bench.ctx, method) is not None:
            continue
        key = (scene, method, tuple(size))
        if key not in known:
            known[key] = bench.error(scene, method, *size).mean_relative
        measured = known[key]
        if measured <= error:
            return method, measured
    return None


@dataclass(frozen=True)
class Row:
    peer: str
    preset: str
    regime: str
    peer_error: float
    peer_ms: float
    fastest: Method | None
    fastest_error: float
    fastest_ms: float
    others: dict[str, float]        # every method within the peer's error: its frame, ms

    @property
    def speed_up(self) -> float:
        return self.peer_ms / self.fastest_ms if self.fastest else float("nan")

    @property
    def holds(self) -> bool:
        return self.fastest is not None and self.speed_up >= SPEED_TARGETS[self.regime]


def measure_preset(bench: Measurement, peers: list[PeerRenderer], name: str, size, error_size,
                   log=print) -> list[Row]:
    """Each peer's error and frame on preset `name`, and the framework's methods at that error:
    every peer and every configuration chosen for any of them timed in one round robin."""
    scene = preset(name)
    truth = bench.references.get(scene, *error_size)
    known: dict = {}
    errors, found = {}, {}
    for peer in peers:
        errors[peer.variant] = compare(peer.render_peer(scene, *error_size).hdr, truth,
                                       scene.exposure).mean_relative
        found[peer.variant] = {}
        for method_name in holding(scene, list(names())):
            chosen = cheapest_at(bench, scene, method_name, errors[peer.variant], error_size, known)
            if chosen is not None:
                found[peer.variant][method_name] = chosen
    methods = list(dict.fromkeys(m for chosen in found.values() for m, _ in chosen.values()))
    jobs = [bench.job(scene, CARRIER, *size, renderer=peer) for peer in peers]
    jobs += [bench.job(scene, method, *size) for method in methods]
    times = [t.median_ms for t in bench.time(jobs)]
    method_ms = dict(zip(methods, times[len(peers):]))
    rows = []
    for peer, peer_ms in zip(peers, times):
        mine = {m: method_ms[method] for m, (method, _) in found[peer.variant].items()}
        fastest = min(mine, key=mine.get) if mine else None
        row = Row(peer.variant, name, regime(scene), errors[peer.variant], peer_ms,
                  found[peer.variant][fastest][0] if fastest else None,
                  found[peer.variant][fastest][1] if fastest else float("nan"),
                  mine[fastest] if fastest else float("nan"), mine)
        log(f"  {name}: {peer.variant} {row.peer_error:.2%}, {peer_ms:.1f} ms; "
            + (f"fastest {row.fastest.label} {row.fastest_ms:.1f} ms, {row.speed_up:.2f}x" if fastest
               else "no method at the peer's error"), flush=True)
        rows.append(row)
    return rows


def _cells(r: Row) -> list[str]:
    """A preset's row of the table: the peer, the fastest method at its error, every such method."""
    fastest = ([r.fastest.label, f"{r.fastest_error:.2%}", f"{r.fastest_ms:.1f}", f"{r.speed_up:.2f}x"]
               if r.fastest else ["none", "", "", ""])
    others = ", ".join(f"{m} {r.peer_ms / t:.2f}x" for m, t in sorted(r.others.items(), key=lambda i: i[1]))
    return [r.preset, r.regime, f"{r.peer_error:.2%}", f"{r.peer_ms:.1f}", *fastest, "yes" if r.holds else "NO",
            others]


def markdown(rows: list[Row], machine: str, size, error_size, frames: int, seconds: float) -> list[str]:
    lines = ["# The framework against the 16 x 8 peer, at the peer's error", "",
             f"- machine: {machine}",
             (f"- frames {size[0]}x{size[1]} RGBA32F, glFinish to glFinish, round robin in one process "
             f"(each peer with the methods at its error), median of {frames}; errors at "
             f"{error_size[0]}x{error_size[1]} against the float64 reference, mean relative error over "
             "the displayed pixels (framework/metrics.py)"),
             ("- every frame as the renderer draws it: a camera at or above the top of the atmosphere "
             "shades only the bands of rows that hold the air's picture, the rest cleared "
             "(renderer.air_region), the peer's frames and the methods' alike"),
             ("- the peer: framework/shaders/peer_16x8.glsl (16 view steps, 8 sun steps, no tables), its "
             "view segment ending at the ground and no sunlight in the planet's shadow; `peer` takes "
             "each sample's view depth to its step's far end as the shader does, the second peer to "
             "the sample (the same cost)"),
             ("- a method's configuration: the cheapest of framework/accuracy.py's ladder at or below "
             "the peer's error"),
             (f"- asked: at least {SPEED_TARGETS['ground']:g}x on the ground scenes, "
             f"{SPEED_TARGETS['space']:g}x from space (camera at or above the top of the atmosphere)"),
             f"- run took {seconds:.0f} s"]
    for variant in dict.fromkeys(r.peer for r in rows):
        mine = [r for r in rows if r.peer == variant]
        lines += ["", f"## {variant}", ""]
        lines += table(["preset", "camera", "peer error", "peer ms", "fastest at that error", "its error", "ms",
                        "speed-up", "holds", "every method at the peer's error (speed-up)"],
                       [_cells(r) for r in mine])
        lines += ["", "; ".join(f"{kind}: {SPEED_TARGETS[kind]:g}x "
                                f"{'holds' if all(r.holds for r in mine if r.regime == kind) else 'does NOT hold'}"
                                for kind in SPEED_TARGETS if any(r.regime == kind for r in mine))]
    return lines


def results_name(gl_renderer: str) -> str:
    """peer.md on llvmpipe, else peer-<renderer>.md: each device keeps its own results."""
    if "llvmpipe" in gl_renderer.lower():
        return "peer.md"
    slug = re.sub(r"[^a-z0-9]+", "-", gl_renderer.lower()).strip("-")[:60]
    return f"peer-{slug or 'unknown'}.md"


def load_average() -> str:
    return " / ".join(f"{v:.2f}" for v in os.getloadavg()) if hasattr(os, "getloadavg") else "unknown"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", nargs="+", default=preset_names(), help="presets (default: every one)")
    parser.add_argument("--size", type=parse_size, default=SIZE, help="the timed frames' size")
    parser.add_argument("--error-size", type=parse_size, default=ERROR_SIZE, help="where errors are measured")
    parser.add_argument("--frames", type=int, default=FRAMES, help="timed frames per configuration")
    parser.add_argument("--out", type=Path, default=None, help="results file (default: results/peer.md)")
    args = parser.parse_args(argv)
    unknown = [p for p in args.presets if p not in preset_names()]
    if unknown:
        parser.error(f"--presets: unknown preset {unknown[0]!r}; choose among {', '.join(preset_names())}")
    started = time.perf_counter()
    ctx = create_context()
    try:
        bench = Measurement(Renderer(ctx), warmup=1, frames=args.frames)
        peers = [PeerRenderer(ctx, variant) for variant in PEERS]
        start_load = load_average()
        print(f"peer bench: {renderer_name(ctx)}, load average {start_load}", flush=True)
        per_preset = [measure_preset(bench, peers, name, args.size, args.error_size)
                      for name in args.presets]
        rows = [row for variant in PEERS for rows in per_preset for row in rows if row.peer == variant]
        machine = (f"{renderer_name(ctx)}; {os.cpu_count()} cores; load average (1/5/15 min) "
                   f"{start_load} at start, {load_average()} at the end")
        out = args.out or RESULTS / results_name(ctx.info["GL_RENDERER"])
    finally:
        ctx.release()
    lines = markdown(rows, machine, args.size, args.error_size, args.frames, time.perf_counter() - started)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines) + f"\n\nwrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
