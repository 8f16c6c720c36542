"""The precomputed method's frame from space: measured redesigns of its top-slice path, each a
variant of the program the renderer draws, against that program in one run.

    python -m framework.bench.space_frame [--presets far_away from_space] [--size 512x512] [--frames 9]

Each variant is the assembled source of `precomputed` for the preset with one change (its
output kept alive: every change computes what it replaces), timed round robin with the
current program and the frame profile's floor (framework/bench/profile.py), within the
rectangle that holds the air's picture as the renderer draws; its error is measured at
--error-size against the float64 reference over the displayed pixels (framework/metrics.py).
The variants:

- entry decides the ground: whether the ray meets the ground is read from the discriminant
  the table's mu coordinate computes at the entry point, instead of a second ray-sphere test
  there (the camera's own test has already found the ground);
- table constants as uniforms: the values the table's coordinates compute from the uniforms
  alone (the horizon length, the mu_s scale) set once per frame from Python; llvmpipe
  computes them again for every pixel;
- K_R as a uniform: the Rayleigh coefficients Kr / lambda^4 likewise (atmosphere.glsl, which
  every method shares);
- the first two together, and all three.

Prints a Markdown table; the figures go into framework/bench/results/profile.md by hand.
"""
from __future__ import annotations

import argparse
import math
import os
import time

from ..cli import parse_size
from ..gl_context import create_context, make_current, renderer_name
from ..markdown_table import head, row
from ..metrics import compare
from ..reference import render as reference_render
from ..renderer import Renderer
from ..scene import Method, Scene, preset
from ..uniforms import set_uniforms
from .profile import Profiler, ProfileError, Variant, time_round_robin

METHOD = Method("precomputed", view_samples=2, table_size=(64, 256))   # the peer bench's choice
PRESETS = ("far_away", "from_space")

ENTRY_GROUND = (
    """    bool meets_ground;
    float to_end = distance_to_end(pa, dir, meets_ground);
    float r = length(pa);
    vec4 whole = top_table(""",
    """    float r = length(pa);
    float mu_entry = dot(pa, dir) / r;
    bool meets_ground = mu_entry < 0.0
        && (r * mu_entry) * (r * mu_entry) - (r - u_planet_radius) * (r + u_planet_radius) >= 0.0;
    float to_end = 0.0;
    vec4 whole = top_table(""")
TABLE_CONSTANTS = {
    "float horizon_length() {\n": "uniform float u_space_horizon_length;\nfloat horizon_length() {\n"
                                  "    return u_space_horizon_length;\n",
    "float mu_s_scale() {\n": "uniform float u_space_mu_s_scale;\nfloat mu_s_scale() {\n"
                              "    return u_space_mu_s_scale;\n",
}
COEFFICIENTS = {
    "vec3 rayleigh_coefficient() {\n": "uniform vec3 u_space_rayleigh;\nvec3 rayleigh_coefficient() {\n"
                                       "    return u_space_rayleigh;\n",
}


def constant_uniforms(scene: Scene, mu_s_min: float) -> dict[str, object]:
    """The constants of CONSTANTS in float64, as precomputed_table.glsl and atmosphere.glsl
    compute them."""
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    horizon = math.sqrt((ro - ri) * (ro + ri))
    discriminant = (ri * mu_s_min) ** 2 - (ri - ro) * (ri + ro)
    to_top = max(-ri * mu_s_min + math.sqrt(max(discriminant, 0.0)), 0.0)
    scale = (to_top - (ro - ri)) / (horizon - (ro - ri))
    rayleigh = tuple(scene.atmosphere.rayleigh / w ** 4 for w in scene.atmosphere.wavelengths)
    return {"u_space_horizon_length": horizon, "u_space_mu_s_scale": scale, "u_space_rayleigh": rayleigh}


def replaced(text: str, changes: dict[str, str] | tuple[str, str]) -> str:
    pairs = [changes] if isinstance(changes, tuple) else list(changes.items())
    for old, new in pairs:
        if text.count(old) != 1:
            raise ProfileError(f"{old.strip()[:60]!r} not found once in the program")
        text = text.replace(old, new, 1)
    return text


def variant_sources(text: str) -> dict[str, str]:
    entry = replaced(text, ENTRY_GROUND)
    return {"current": text, "entry decides the ground": entry,
            "table constants as uniforms": replaced(text, TABLE_CONSTANTS),
            "K_R as a uniform": replaced(text, COEFFICIENTS),
            "entry and table constants": replaced(entry, TABLE_CONSTANTS),
            "all three": replaced(replaced(entry, TABLE_CONSTANTS), COEFFICIENTS)}


def variants_for(profiler: Profiler, scene: Scene) -> dict[str, Variant]:
    text = profiler.renderer.programs.scene_source(scene, METHOD, profiler.aspect).text
    from ..precomputed import smallest_sun_cosine
    extra = constant_uniforms(scene, smallest_sun_cosine(scene.planet.radius, scene.atmosphere.radius))
    out = {}
    for name, source in variant_sources(text).items():
        v = profiler.scene_variant(name, scene, METHOD, source)
        program = profiler.program(source)

        def bind(bind=v.bind, program=program):
            bind()
            set_uniforms(program, extra)
        out[name] = Variant(name, bind, v.draw)
    return out


def image_of(profiler: Profiler, variant: Variant):
    import numpy as np
    variant.bind()
    variant.draw()
    w, h = profiler.size
    data = np.frombuffer(profiler.target.read(components=4, dtype="f4"), np.float32)
    return data.reshape(h, w, 4)[::-1, :, :3]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", nargs="+", default=list(PRESETS))
    parser.add_argument("--size", type=parse_size, default=(512, 512))
    parser.add_argument("--error-size", type=parse_size, default=(128, 96))
    parser.add_argument("--frames", type=int, default=9)
    args = parser.parse_args(argv)
    ctx = create_context()
    make_current(ctx)
    renderer = Renderer(ctx)
    timing, errors = Profiler(renderer, tuple(args.size)), Profiler(renderer, tuple(args.error_size))
    print(f"{renderer_name(ctx)}; load average {os.getloadavg()[0]:.1f} at start")
    print("\n".join(head(["preset", "variant", "frame ms", "/ current", "over the floor", "error (displayed pixels)",
                          "preset's round robin"])))
    for name in args.presets:
        scene = preset(name)
        truth = reference_render(scene, *args.error_size)
        err = {k: compare(image_of(errors, v), truth, scene.exposure).mean_relative
               for k, v in variants_for(errors, scene).items()}
        variants = variants_for(timing, scene)
        floor = timing.floor_variants(scene)["floor"]
        started = time.perf_counter()
        time_round_robin(ctx, [floor, *variants.values()], args.frames)
        current = variants["current"].ms
        for k, v in variants.items():
            print(row([name, k, f"{v.ms:.2f}", f"{v.ms / current:.3f}", f"{v.ms / floor.ms:.2f}x", f"{err[k]:.3%}",
                       ""]))
        print(row([name, "floor", f"{floor.ms:.2f}", f"{floor.ms / current:.3f}", "1.00x", "",
                   f"{time.perf_counter() - started:.0f} s, load {os.getloadavg()[0]:.1f}"]))
    ctx.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
