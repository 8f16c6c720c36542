"""`atmos bench --profile`: where a frame of the table methods goes, part by part.

    atmos bench --profile [--size 512x512] [--frames 5] [--scenes ...] [--out FILE]

Each part is the difference between two variants of the program, every variant compiled from
the method's own assembled source with one change and its output kept alive (a read replaced
by a value made from its coordinates, not by a constant, so the compiler cannot drop the
arithmetic that leads to it):

- raster: a program that writes a value of gl_FragCoord alone;
- camera and spheres: the floor (shaders/no_scattering.glsl) without the terrain;
- terrain: the floor with the sunlight at the surface set to 1, less the camera and spheres;
- sunlight read: the floor less that: one optical-depth read at the surface;
- floor: everything but the in-scattering and the view transmittance;
- per-frame pass: the table the method draws every frame (the sky-view table, the
  precomputed table's slice at the camera), timed alone;
- scattering-table reads: the frame with every read of the method's own tables replaced;
- optical-depth reads: the same for the D(h, mu) table, the sunlight's read included;
- arithmetic: the frame with every read replaced, less the floor's terrain step;
- work no pixel takes: what the work for a segment ending in the air (which render.frag never
  draws, WHOLE_SEGMENTS, and the programs leave out) adds compiled in, as the branch the
  shaders write and as a loop of one iteration; beside it what the method's other path (the
  other kind of camera) adds compiled into the same program behind a uniform. llvmpipe runs
  the straight-line code of a branch for every pixel, taken or not;
- the sky-view table's pass (skyview_build.frag, skyview_march.glsl), each part a variant of
  the pass's own program: its optical-depth reads (replaced by the stand-in), the samples after
  the first (the same program at N = 1: what is left is a texel's own work, its direction, its
  segment and one sample), with the texels it draws;
- display pass: the window's display transform (framework/demo/display.py) of the image;
- the lookup: the factor that turns the table's J into radiance (scattered_sunlight.glsl; the
  frame with a value made from the direction in its place), what assignment 4's phase() per
  pixel would cost beside the atmosphere's constants it uses (the textbook formula in the
  factor's place), and for the sky-view table of a camera in the air the table's coordinates of
  the framework's mapping (read at a value made from the direction instead), the table's half
  chosen by ground_distance() instead of by the cosine, and the frame of the method in its bonus form (bonus C's mapping and lookup, the table's pass included) beside it.

For a camera in space every variant but the display pass shades only the bands that
hold the air's picture, the rest cleared, as the renderer draws such a frame
(renderer.air_region). Every variant of a preset is drawn round robin in one process, `frames` rounds, each frame
timed from glFinish to glFinish at the given size into an RGBA32F target; a part is the
difference of the medians, so it can come out slightly negative where it is nothing. With
LP_NUM_THREADS=0 llvmpipe rasterises in the calling thread, and the profile times that
thread's CPU time instead of the wall clock: the work itself, one core's worth, which the load
of other processes does not stretch (two such runs at load 3.4-3.9 agreed within 5% on every
method's frame and floor; the wall clock's fastest frames of two runs at load 4 differed by
up to 58%). The
slow integral at N = 8, M = 4 is timed in the same rounds, for the ratios. Writes
framework/bench/results/profile.md on llvmpipe (profile-one-thread.md with LP_NUM_THREADS=0),
and profile-<renderer>.md on any other driver (a GPU), so each device keeps its own results.
"""
from __future__ import annotations

import dataclasses
import os
import re
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import moderngl

from ..gl_context import create_context, make_current, renderer_name
from ..markdown_table import table
from ..methods import method_info
from ..programs import scene_defines
from ..renderer import TABLE_UNIT, Renderer, air_region, draw_shaded, drawing_within
from ..scene import Method, Scene, preset
from ..skyview import build_defines
from ..uniforms import scene_uniforms, set_uniforms
from .timing import is_software_renderer, repeat_frame_passes

RESULTS = Path(__file__).resolve().parent / "results"
PRESETS = ("noon_horizon", "sunset", "twilight", "from_space", "far_away")
METHODS = (Method("precomputed"), Method("skyview"))
BASELINE = Method("slow", view_samples=8, light_samples=4)
SIZE = (512, 512)
FRAMES = 7                     # rounds of every variant
FLOOR_TARGET = 2.2             # a method's frame within this factor of the floor
SPEED_TARGETS = {"precomputed": 3.5, "skyview": 3.0}    # faster than BASELINE by at least

# The reads each kind of stand-in replaces: the methods' own tables, then the optical depths.
SCATTERING_TABLES = ("u_camera_table", "u_top_table", "u_scattering_table", "u_skyview_table")
OPTICAL_DEPTH_TABLES = ("u_optical_depth_table",)
STAND_IN = """
// The profile's stand-in for a texture read: a value made from the coordinates alone.
vec4 profile_stand_in(vec2 c) { return vec4(c, c.x * c.y, 1.0); }
vec4 profile_stand_in(vec3 c) { return vec4(c, 1.0); }
"""
# render.frag's statement that its segments run to where their rays end: without it, a method
# compiles in the work for a segment ending in the air, which no pixel of render.frag takes.
WHOLE_SEGMENTS = "#define WHOLE_SEGMENTS 1"
PARTIAL_BLOCK = re.compile(r"#ifndef WHOLE_SEGMENTS\n(?P<body>.*?)#endif", re.S)
PARTIAL_BRANCH = re.compile(r"^(?P<indent>\s*)if \((?P<condition>.*)\) \{$", re.M)
# The same work as a loop of one iteration whose bound the compiler cannot know (so that it is
# not turned back into a branch): llvmpipe leaves out a loop no pixel of a group enters.
LOOP = "for (int once_ = 0; once_ < (({condition}) ? int(u_resolution.x) : 0); once_ = int(u_resolution.x)) {{"

# The other path of each method, called where render.frag calls IN_SCATTERING: by whether the
# frame reads the camera's table (CAMERA_TABLE).
OTHER_PATH = {
    ("precomputed", True): "in_scattering_precomputed_top(eye, dir, t0, t1, u_sun_dir, view_t)",
    ("precomputed", False): "in_scattering_precomputed_camera(eye, dir, t0, t1, u_sun_dir, view_t)",
    ("skyview", True): "in_scattering_lut(eye, dir, t0, t1, u_sun_dir, u_view_samples, view_t)",
    ("skyview", False): "in_scattering_skyview_camera(eye, dir, t0, t1, u_sun_dir, view_t)",
}
BOTH_PATHS = """
// The profile's program with both paths: the other one behind a uniform that is never 1.
uniform int u_profile_other_path;
vec3 profile_both_paths(vec3 eye, vec3 dir, float t0, float t1, out vec3 view_t) {{
    if (u_profile_other_path == 1) {{
        return {other};
    }}
    return IN_SCATTERING(eye, dir, t0, t1, view_t);
}}
#undef IN_SCATTERING
#define IN_SCATTERING(eye, dir, t0, t1, view_t) profile_both_paths(eye, dir, t0, t1, view_t)
"""
ENTRY_MARK = "uniform vec2 u_viewport_origin;"     # render.frag's first line after the includes
# The floor's sunlight at the surface (shaders/no_scattering.glsl).
FLOOR_SUNLIGHT = "#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_table(altitude(p), dot(normalize(p), u_sun_dir))"
RASTER = """#version 330 core
layout(location = 0) out vec4 radiance_out;
void main() {
    radiance_out = vec4(gl_FragCoord.xy * 1e-6, 0.0, 1.0);
}
"""
OTHER_UNIT = 4       # texture unit of the other path's table in the both-paths variant
# The lookup's parts: each variant one edit of scattered_sunlight.glsl's factor, or of the sky-view
# lookup, in the assembled program.
PHASE_FACTOR = "    return (1.0 + cos_theta * cos_theta) * (u_sunlight_rayleigh + u_sunlight_mie * (r * r * r));"
LOOKUP_PHASE = (PHASE_FACTOR, "    return vec3(dir.x + 2.0);")
PHASE_PER_PIXEL = (PHASE_FACTOR, "    return u_sun_intensity * (rayleigh_coefficient() * phase(cos_theta, 0.0)\n"
                                 "                              + mie_coefficient() * phase(cos_theta, u_mie_g));")
# The half of the table by the ray's intersection with the ground (ground_distance), as render.frag
# finds it, instead of by the cosine's side of the horizon's (skyview_mapping.glsl).
LOOKUP_HALF = ("bool meets_ground = a < 0.0;", "bool meets_ground = ground_distance(u_eye, dir) >= 0.0;")
LOOKUP_COORDINATES = ("skyview_table_value(skyview_texel(dir))",
                      "skyview_table_value(0.5 + 0.5 * dir.xy)")


class ProfileError(Exception):
    """A variant that could not be made from the source (a shader no longer has the pattern)."""


def _after_version(text: str, insert: str) -> str:
    first, _, rest = text.partition("\n")
    return f"{first}\n{insert}\n{rest}"


def without_reads(text: str, samplers: tuple[str, ...]) -> str:
    """`text` with every texture() read of the samplers replaced by the stand-in."""
    changed = text
    for sampler in samplers:
        changed = changed.replace(f"texture({sampler},", "profile_stand_in(")
    if changed == text:
        raise ProfileError(f"no read of {', '.join(samplers)} in the program")
    return _after_version(changed, STAND_IN) if "profile_stand_in" not in text else changed


def partial_segments(text: str, form: str) -> str:
    """`text` with the work for segments ending in the air compiled in (WHOLE_SEGMENTS left
    out), as the shaders write it ("branch") or in a loop of one iteration ("loop")."""
    if WHOLE_SEGMENTS not in text or not PARTIAL_BLOCK.search(text):
        raise ProfileError("no work for segments ending in the air in the program")
    changed = text.replace(WHOLE_SEGMENTS, "", 1)
    if form == "loop":
        def as_loop(block):
            body, count = PARTIAL_BRANCH.subn(
                lambda m: m.group("indent") + LOOP.format(condition=m.group("condition")), block.group("body"))
            if count == 0:
                raise ProfileError("no branch in an #ifndef WHOLE_SEGMENTS block")
            return f"#ifndef WHOLE_SEGMENTS\n{body}#endif"
        changed = PARTIAL_BLOCK.sub(as_loop, changed)
    return changed


def both_paths(text: str, other: str) -> str:
    """`text` with the method's other path compiled in behind u_profile_other_path."""
    if ENTRY_MARK not in text:
        raise ProfileError(f"render.frag's {ENTRY_MARK!r} not found")
    return text.replace(ENTRY_MARK, BOTH_PATHS.format(other=other) + ENTRY_MARK, 1)


def optional(make: Callable[[], str]) -> str | None:
    """A variant's source, or None where the program has nothing of the kind to change."""
    try:
        return make()
    except ProfileError:
        return None


def replaced(text: str, edit: tuple[str, str]) -> str:
    """`text` with its one occurrence of edit[0] replaced by edit[1]."""
    if text.count(edit[0]) != 1:
        raise ProfileError(f"{edit[0]!r} not once in the program")
    return text.replace(*edit)


def method_sources(text: str, method: Method, camera_table: bool) -> dict[str, str | None]:
    """The variants of a method's program `text` (None: nothing of that kind in it)."""
    reads_out = optional(lambda: without_reads(text, SCATTERING_TABLES))
    sky = method.name == "skyview" and camera_table
    return {
        "frame": text,
        "no scattering-table reads": reads_out,
        "no reads": optional(lambda: without_reads(reads_out or text, OPTICAL_DEPTH_TABLES)),
        "partial segments as a branch": optional(lambda: partial_segments(text, "branch")),
        "partial segments as a loop": optional(lambda: partial_segments(text, "loop")),
        "both paths": both_paths(text, OTHER_PATH[(method.name, camera_table)]),
        "phase per pixel": optional(lambda: replaced(text, PHASE_PER_PIXEL)),
        "no phase factor": optional(lambda: replaced(text, LOOKUP_PHASE)),
        "no table coordinates": optional(lambda: replaced(text, LOOKUP_COORDINATES)) if sky else None,
        "half by the ground's distance": optional(lambda: replaced(text, LOOKUP_HALF)) if sky else None,
    }


@dataclass
class Variant:
    """A program to time: `bind()` sets it up outside the clock, `draw()` is the timed part."""
    name: str
    bind: Callable[[], None]
    draw: Callable[[], None]
    times: list[float] = field(default_factory=list)

    @property
    def ms(self) -> float:
        return statistics.median(self.times)


class Profiler:
    """Builds the variants of a preset's frames and the floor's chain."""

    def __init__(self, renderer: Renderer, size: tuple[int, int]):
        self.renderer = renderer
        self.ctx = renderer.ctx
        self.size = size
        self.target = self.ctx.framebuffer(color_attachments=[self.ctx.texture(size, 4, dtype="f4")])
        self.display_target = self.ctx.framebuffer(color_attachments=[self.ctx.texture(size, 4)])
        self.vertex = renderer.programs.loader.load("fullscreen.vert").text
        self._programs: dict[str, moderngl.Program] = {}
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self._spare = self.ctx.texture((8, 64), 4, dtype="f4")     # the other path's camera slice
        self._display = None

    @property
    def aspect(self) -> float:
        return self.size[0] / self.size[1]

    def program(self, fragment: str) -> moderngl.Program:
        if fragment not in self._programs:
            self._programs[fragment] = self.ctx.program(vertex_shader=self.vertex, fragment_shader=fragment)
        return self._programs[fragment]

    def _draw(self, program: moderngl.Program, scene: Scene) -> Callable[[], None]:
        """The timed draw: within the bands that hold the air's picture for a camera in
        space, the rest cleared, as Renderer.draw draws (renderer.air_region)."""
        if program.glo not in self._vaos:
            self._vaos[program.glo] = self.ctx.vertex_array(program, [])
        vao = self._vaos[program.glo]
        region = air_region(scene, self.target)

        def draw():
            self.target.use()
            with drawing_within(self.target, region):
                draw_shaded(vao, self.target, region)
        return draw

    def _uniforms(self, program, scene: Scene, method: Method) -> None:
        set_uniforms(program, scene_uniforms(scene, method, *self.size))
        set_uniforms(program, {"u_viewport_origin": (0.0, 0.0), "u_optical_depth_table": TABLE_UNIT,
                               "u_profile_other_path": 0})

    def scene_variant(self, name: str, scene: Scene, method: Method, text: str) -> Variant:
        """`text` as the method's program, bound as Renderer.draw binds it (its per-frame pass
        drawn outside the clock), with the other path's table where it has both paths."""
        program = self.program(text)

        def bind():
            make_current(self.ctx)
            self._uniforms(program, scene, method)
            self.renderer.bind_table(program, scene, method)
            self._bind_other_path(program, scene, method)
        return Variant(name, bind, self._draw(program, scene))

    def _bind_other_path(self, program, scene: Scene, method: Method) -> None:
        if "u_profile_other_path" not in program or method.name != "precomputed":
            return         # the sky-view table and the D(h, mu) table are bound already
        if scene_defines(scene, method).get("CAMERA_TABLE"):
            self.renderer.pre_passes["precomputed"].top(scene, method.table_size).use(OTHER_UNIT)
            set_uniforms(program, {"u_top_table": OTHER_UNIT})
        else:
            self._spare.use(OTHER_UNIT)
            set_uniforms(program, {"u_camera_table": OTHER_UNIT})

    def frame_pass(self, name: str, scene: Scene, method: Method, text: str) -> Variant:
        """The method's per-frame pass alone: drawn again after the bind, inside the clock."""
        program = self.program(text)

        def bind():
            make_current(self.ctx)
            self._uniforms(program, scene, method)
            self.renderer.bind_table(program, scene, method)
        return Variant(name, bind, lambda: repeat_frame_passes(self.renderer, method))

    def table_pass_variant(self, name: str, scene: Scene, method: Method, text: str, build_text: str,
                           samples: int | None = None) -> Variant:
        """The sky-view table's pass drawn by the build program `build_text` (a variant of
        skyview_build.frag) with N = `samples` (None: the method's), bound after the method's
        own, for the frame of program `text`."""
        program = self.program(text)
        build = self.program(build_text)
        marched = method if samples is None else dataclasses.replace(method, view_samples=samples)
        sky = self.renderer.pre_passes["skyview"]

        def bind():
            make_current(self.ctx)
            self._uniforms(program, scene, method)
            self.renderer.bind_table(program, scene, method)
            sky.bind_with(build, program, scene, marched)
        return Variant(name, bind, lambda: repeat_frame_passes(self.renderer, method))

    def table_pass_variants(self, scene: Scene, method: Method, text: str) -> dict[str, Variant]:
        """The sky-view table's pass without its optical-depth reads, and at one sample (the
        pass itself is the method's per-frame pass)."""
        build_text = self.renderer.programs.loader.load("skyview_build.frag", build_defines(scene, method)).text
        return {"no-reads table pass": self.table_pass_variant(
                    "skyview: no-reads table pass", scene, method, text,
                    without_reads(build_text, OPTICAL_DEPTH_TABLES)),
                "one-sample table pass": self.table_pass_variant(
                    "skyview: one-sample table pass", scene, method, text, build_text, samples=1)}

    def method_variants(self, scene: Scene, method: Method) -> dict[str, Variant]:
        text = self.renderer.programs.scene_source(scene, method, self.aspect).text
        camera = bool(scene_defines(scene, method, self.aspect).get("CAMERA_TABLE"))
        variants = {name: self.scene_variant(f"{method.name}: {name}", scene, method, source)
                    for name, source in method_sources(text, method, camera).items() if source is not None}
        variants["per-frame pass"] = self.frame_pass(f"{method.name}: per-frame pass", scene, method, text)
        if method.name == "skyview" and (camera or defines_space_table(scene, method)):
            variants.update(self.table_pass_variants(scene, method, text))
        if method.name == "skyview" and camera:
            bonus = dataclasses.replace(method, bonus_form=True)
            bonus_text = self.renderer.programs.scene_source(scene, bonus, self.aspect).text
            variants["bonus form"] = self.scene_variant("skyview: bonus form", scene, bonus, bonus_text)
            variants["bonus form's pass"] = self.frame_pass("skyview: bonus form's pass", scene, bonus, bonus_text)
        return variants

    def floor_sources(self, scene: Scene) -> dict[str, str]:
        """The floor's chain: raster, camera and spheres, terrain (no sunlight read), floor."""
        defines = scene_defines(scene, BASELINE, self.aspect)
        defines.pop(method_info(BASELINE.name).define)
        loader = self.renderer.programs.loader
        floor = loader.load("render.frag", defines, {"SCATTERING": "no_scattering.glsl"}).text
        sky = {k: v for k, v in defines.items() if k != "HAS_TERRAIN"}
        spheres = loader.load("render.frag", sky, {"SCATTERING": "no_scattering.glsl"}).text
        if floor.count(FLOOR_SUNLIGHT) != 1:
            raise ProfileError(f"no_scattering.glsl's {FLOOR_SUNLIGHT!r} not found")
        terrain = floor.replace(FLOOR_SUNLIGHT, "#define OPTICAL_DEPTH_TO_SUN(p) 0.0")
        return {"raster": RASTER, "camera and spheres": spheres, "terrain": terrain, "floor": floor}

    def floor_variants(self, scene: Scene) -> dict[str, Variant]:
        variants = {}
        for name, text in self.floor_sources(scene).items():
            program = self.program(text)

            def bind(program=program):
                make_current(self.ctx)
                self._uniforms(program, scene, BASELINE)
                self.renderer.tables.get(scene, BASELINE.table_size).use(TABLE_UNIT)
            variants[name] = Variant(f"floor: {name}", bind, self._draw(program, scene))
        return variants

    def display_variant(self, scene: Scene) -> Variant:
        from ..demo.display import DisplayPass
        if self._display is None:
            self._display = DisplayPass(self.ctx)
        texture = self.target.color_attachments[0]
        return Variant("display pass", lambda: make_current(self.ctx),
                       lambda: self._display.draw(texture, texture, "single", scene.exposure,
                                                  self.display_target))

    def baseline_variant(self, scene: Scene) -> Variant:
        text = self.renderer.programs.scene_source(scene, BASELINE, self.aspect).text
        return self.scene_variant(BASELINE.label, scene, BASELINE, text)


def defines_space_table(scene: Scene, method: Method) -> bool:
    return bool(scene_defines(scene, method).get("SPACE_TABLE"))


def in_calling_thread(ctx: moderngl.Context) -> bool:
    """Whether llvmpipe rasterises in the calling thread (LP_NUM_THREADS=0): then that
    thread's CPU time is a frame's work."""
    return os.environ.get("LP_NUM_THREADS") == "0" and "llvmpipe" in ctx.info["GL_RENDERER"].lower()


def time_round_robin(ctx: moderngl.Context, variants: list[Variant], frames: int) -> None:
    """Warm up every variant once (JIT compile, tables built), then `frames` rounds of one
    frame each, glFinish to glFinish (the calling thread's CPU time where in_calling_thread)."""
    clock = time.thread_time if in_calling_thread(ctx) else time.perf_counter
    for v in variants:
        v.bind()
        v.draw()
    ctx.finish()
    for _ in range(frames):
        for v in variants:
            v.bind()
            ctx.finish()
            started = clock()
            v.draw()
            ctx.finish()
            v.times.append((clock() - started) * 1e3)


@dataclass(frozen=True)
class MethodProfile:
    """One method's frame on one preset, in ms (None: nothing of that kind in its program)."""
    preset: str
    method: str
    path: str
    frame: float                 # the per-frame pass plus the scene pass
    scene_pass: float
    frame_pass: float
    scattering_reads: float | None
    optical_depth_reads: float | None
    arithmetic: float
    untaken: float | None        # the work for segments ending in the air, as a branch
    untaken_as_loop: float | None    # the same in a loop of one iteration
    other_path: float
    floor: float
    baseline: float
    phase_factor: float | None = None        # the lookup's factor from J to radiance
    phase_per_pixel: float | None = None     # assignment 4's phase() per pixel instead, beside it
    coordinates: float | None = None         # the sky-view table's coordinates (the framework's mapping)
    half_by_ground: float | None = None      # what choosing the table's half by ground_distance() would add
    bonus_form: float | None = None          # what bonus C's mapping and its table would add
    table_pass: "TablePass | None" = None    # the sky-view table's pass, part by part

    @property
    def over_floor(self) -> float:
        return self.frame / self.floor

    @property
    def speed_up(self) -> float:
        return self.baseline / self.frame


@dataclass(frozen=True)
class TablePass:
    """The sky-view table's pass in ms, part by part, and the texels it draws."""
    texels: int
    frame_pass: float            # the pass as the frame draws it
    reads: float                 # its optical-depth reads
    later_samples: float         # the samples after the first
    at_one_sample: float         # the pass at N = 1: a texel's own work and one sample

    @property
    def ns_per_texel(self) -> float:
        return self.frame_pass * 1e6 / max(self.texels, 1)


@dataclass(frozen=True)
class FloorProfile:
    preset: str
    raster: float
    camera_and_spheres: float
    terrain: float
    sunlight_read: float
    floor: float
    display: float


def _difference(variants: dict[str, Variant], a: str, b: str) -> float | None:
    if a not in variants or b not in variants:
        return None
    return variants[a].ms - variants[b].ms


def profile_preset(profiler: Profiler, name: str, methods, frames: int) -> tuple[FloorProfile, list[MethodProfile]]:
    """Every variant of the preset's frames, round robin, and the parts they give."""
    scene = preset(name)
    floor = profiler.floor_variants(scene)
    display = profiler.display_variant(scene)
    baseline = profiler.baseline_variant(scene)
    per_method = {m.name: profiler.method_variants(scene, m) for m in methods}
    every = [*floor.values(), display, baseline] + [v for vs in per_method.values() for v in vs.values()]
    time_round_robin(profiler.ctx, every, frames)
    f = {k: v.ms for k, v in floor.items()}
    floors = FloorProfile(name, f["raster"], f["camera and spheres"] - f["raster"],
                          f["terrain"] - f["camera and spheres"], f["floor"] - f["terrain"], f["floor"],
                          display.ms)
    rows = []
    for method in methods:
        v = per_method[method.name]
        table_pass = None
        if "one-sample table pass" in v:
            whole = v["per-frame pass"].ms
            table_pass = TablePass(table_pass_texels(profiler, scene, method), whole,
                                   whole - v["no-reads table pass"].ms, whole - v["one-sample table pass"].ms,
                                   v["one-sample table pass"].ms)
        defines = scene_defines(scene, method, profiler.aspect)
        camera = bool(defines.get("CAMERA_TABLE"))
        path = {("precomputed", True): "camera's slice", ("precomputed", False): "top slice",
                ("skyview", True): "sky-view table",
                ("skyview", False): "table from space" if defines.get("SPACE_TABLE") else "ray march"}.get(
                    (method.name, camera), "")
        scattering = _difference(v, "frame", "no scattering-table reads")
        depth = _difference(v, "no scattering-table reads", "no reads") if scattering is not None \
            else _difference(v, "frame", "no reads")
        rows.append(MethodProfile(
            name, method.name, path, v["per-frame pass"].ms + v["frame"].ms, v["frame"].ms,
            v["per-frame pass"].ms, scattering, depth, v["no reads"].ms - f["terrain"],
            _difference(v, "partial segments as a branch", "frame"),
            _difference(v, "partial segments as a loop", "frame"),
            v["both paths"].ms - v["frame"].ms, f["floor"], baseline.ms,
            phase_factor=_difference(v, "frame", "no phase factor"),
            phase_per_pixel=_difference(v, "phase per pixel", "frame"),
            coordinates=_difference(v, "frame", "no table coordinates"),
            half_by_ground=_difference(v, "half by the ground's distance", "frame"),
            bonus_form=(v["bonus form"].ms + v["bonus form's pass"].ms - v["frame"].ms - v["per-frame pass"].ms)
            if "bonus form" in v else None, table_pass=table_pass))
    return floors, rows


def table_pass_texels(profiler: Profiler, scene: Scene, method: Method) -> int:
    """The texels the sky-view table's pass draws for the frame (its extent, or the whole table)."""
    sky = profiler.renderer.pre_passes["skyview"]
    program = profiler.program(profiler.renderer.programs.scene_source(scene, method, profiler.aspect).text)
    extent = sky.extent(scene, program, method.bonus_form)
    width, height = extent[2:] if extent is not None else sky.table_size(scene, method)
    return width * height


def _ms(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def markdown(floors: list[FloorProfile], rows: list[MethodProfile], machine: str, size, frames: int,
             seconds: float) -> list[str]:
    w, h = size
    lines = [f"# atmos bench --profile: where a frame goes ({w}x{h})", "",
             f"- machine: {machine}",
             f"- {frames} rounds of every variant of a preset, round robin in one process, each frame "
             f"timed glFinish to glFinish into an RGBA32F target; medians in ms; a part is the difference "
             f"of two variants' medians (framework/bench/profile.py says which), so a part that is nothing "
             f"can come out slightly negative. Absolute times move with the machine's load: compare ratios "
             f"within this run.",
             f"- run time {seconds:.0f} s", "",
             "## The floor: what every method pays", ""]
    lines += table(["preset", "raster and write", "camera and spheres", "terrain", "sunlight read", "floor",
                    "display pass"],
                   [[f.preset, f"{f.raster:.2f}", f"{f.camera_and_spheres:.2f}", f"{f.terrain:.2f}",
                     f"{f.sunlight_read:.2f}", f"{f.floor:.2f}", f"{f.display:.2f}"] for f in floors])
    lines += ["", "## The table methods' frames", "",
              f"Targets: precomputed at least {SPEED_TARGETS['precomputed']:g}x faster than "
              f"{BASELINE.label} and skyview {SPEED_TARGETS['skyview']:g}x (on the ground presets), "
              f"each within {FLOOR_TARGET:g}x of the floor. Untaken: what the work for a segment "
              f"ending in the air, which no pixel of render.frag takes and its programs leave out, "
              f"would add to the frame compiled in, as a branch and as a loop of one iteration. "
              f"Other path: what the method's other path (the other kind of camera) would add "
              f"compiled in behind a uniform, as one program for every camera would hold. Both "
              f"leave the image bit for bit the same (tests/test_profile.py).", ""]
    lines += table(["preset", "method (path)", "frame", "per-frame pass", "scene pass", "scattering-table reads",
                    "optical-depth reads", "arithmetic", "untaken: as a branch", "untaken: as a loop", "other path",
                    "floor", "frame / floor", BASELINE.label, "speed-up"],
                   [[r.preset, f"{r.method} ({r.path})", f"{r.frame:.2f}", f"{r.frame_pass:.2f}", f"{r.scene_pass:.2f}",
                     _ms(r.scattering_reads), _ms(r.optical_depth_reads), f"{r.arithmetic:.2f}", _ms(r.untaken),
                     _ms(r.untaken_as_loop), f"{r.other_path:+.2f}", f"{r.floor:.2f}", f"{r.over_floor:.2f}x",
                     f"{r.baseline:.2f}", f"{r.speed_up:.2f}x"] for r in rows])
    lookups = [r for r in rows if r.phase_factor is not None]
    if lookups:
        lines += ["", "## The lookup", "",
                  "Its parts above the floor beside the table's read: the factor that turns J into "
                  "radiance, from the atmosphere's constants (scattered_sunlight.glsl); what assignment 4's "
                  "phase() per pixel would add to the frame in their place; for the sky-view table of a "
                  "camera in the air, the table's coordinates (the framework's mapping, skyview_mapping.glsl), "
                  "what choosing the table's half by the ray's intersection with the ground (ground_distance) "
                  "instead of by the cosine's side of the horizon's would add, and what bonus C's mapping and "
                  "lookup, with its table of 192 columns, would add to the frame, pass and lookup (the "
                  "method in its bonus form, as the grader draws it).", ""]
        lines += table(["preset", "method (path)", "frame", "phase factor", "phase() per pixel would add",
                        "table coordinates", "half by ground_distance would add", "bonus C's mapping would add",
                        "floor"],
                       [[r.preset, f"{r.method} ({r.path})", f"{r.frame:.2f}", _ms(r.phase_factor),
                         _ms(r.phase_per_pixel), _ms(r.coordinates), _ms(r.half_by_ground), _ms(r.bonus_form),
                         f"{r.floor:.2f}"] for r in lookups])
    passes = [r for r in rows if r.table_pass is not None]
    if passes:
        lines += ["", "## The sky-view table's pass", "",
                  "Each part a variant of the pass's own program (skyview_build.frag, "
                  "skyview_march.glsl): its optical-depth reads (the stand-in in their place), the "
                  "samples after the first (the pass less the same program at N = 1), and the pass at "
                  "N = 1 (a texel's direction, its segment and one sample); texels: those the pass "
                  "draws (the view's extent for a camera in the air, the whole table from space).", ""]
        lines += table(["preset", "path", "texels", "per-frame pass", "optical-depth reads", "samples after the first",
                        "pass at N = 1", "ns a texel"],
                       [[r.preset, r.path, r.table_pass.texels, f"{r.table_pass.frame_pass:.2f}",
                         f"{r.table_pass.reads:.2f}", f"{r.table_pass.later_samples:.2f}",
                         f"{r.table_pass.at_one_sample:.2f}", f"{r.table_pass.ns_per_texel:.0f}"] for r in passes])
    return lines


def results_name(gl_renderer: str, one_thread: bool = False) -> str:
    """profile.md on llvmpipe (the course's driver; profile-one-thread.md timed by one thread's
    CPU time, in_calling_thread), else profile-<renderer>.md, so that the results of each
    device and clock are kept side by side."""
    if "llvmpipe" in gl_renderer.lower():
        return "profile-one-thread.md" if one_thread else "profile.md"
    slug = re.sub(r"[^a-z0-9]+", "-", gl_renderer.lower()).strip("-")[:60]
    return f"profile-{slug or 'unknown'}.md"


def run_profile(presets=PRESETS, size=SIZE, frames: int = FRAMES, folder: Path = RESULTS,
                methods=METHODS, log=print, ctx=None, release: bool = False) -> Path:
    """Profile every preset and write the Markdown into `folder` (its name from the GL
    renderer, results_name); returns the file written. `release`: Renderer's."""
    started = time.perf_counter()
    own = ctx is None
    ctx = create_context() if own else ctx
    make_current(ctx)
    try:
        profiler = Profiler(Renderer(ctx, release=release), tuple(size))
        clock = (" (a GPU: the wall clock includes the driver's submission)" if not is_software_renderer(ctx)
                 else "; LP_NUM_THREADS=0: one thread's CPU time, not the wall clock" if in_calling_thread(ctx)
                 else "")
        load = f", load average {os.getloadavg()[0]:.1f} at start" if hasattr(os, "getloadavg") else ""
        machine = f"{renderer_name(ctx)}; {os.cpu_count()} cores{load}{clock}"
        log(f"atmos bench --profile: {machine}")
        floors, rows = [], []
        for name in presets:
            floor, method_rows = profile_preset(profiler, name, methods, frames)
            floors.append(floor)
            rows += method_rows
            log(f"  {name}: floor {floor.floor:.2f} ms; " + "; ".join(
                f"{r.method} {r.frame:.2f} ms ({r.over_floor:.2f}x floor, {r.speed_up:.2f}x faster than "
                f"{BASELINE.label})" for r in method_rows))
        path = Path(folder) / results_name(ctx.info["GL_RENDERER"], in_calling_thread(ctx))
    finally:
        if own:
            ctx.release()
    lines = markdown(floors, rows, machine, size, frames, time.perf_counter() - started)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    log("")
    for line in lines:
        log(line)
    log(f"\nwrote {path}")
    return path
