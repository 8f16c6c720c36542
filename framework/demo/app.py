"""The demo: a state, the window, and what each command and frame does."""
from __future__ import annotations

import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from PIL import Image

from ..heat_scale import LEGEND
from ..image import DEFAULT_TONE_MAP
from ..methods import names as method_names
from ..programs import view_may_see_shadow
from ..scene import Method, Scene, SceneError, scene_to_toml
from . import controls
from .choice import DEFAULT_MAX_ERROR, TIE_MARGIN, Choice, Measured, candidates, measure, pair, ranked, timed_at
from .controls import DemoState
from .display import split_column
from .frames import FrameRecord, FrameStats, Recording, coarse_scale
from .hot_reload import SourceWatcher
from .hud import HudContent
from .input import Input
from .keymap import help_lines
from .views import Compositor, FrameReport
from .window import Window

IDLE_WAIT = 0.25        # seconds between checks for edited shaders while nothing happens
TIMER_CEILING_MS = 4294.0   # 2^32 ns, less a little: the most a 32-bit timer query can say
RATE_REFRESH_S = 0.25   # the HUD's frame rate is updated four times a second
NO_RATE = "-- fps"      # before the first frame has been timed
COMPACT_HUD_HEIGHT = 200    # pixels: a lower window shows only the frame rate and the method
MOTION_COMMANDS = ("climb", "look", "orbit", "sun", "look_at_planet")   # progressive while these act


@dataclass(frozen=True)
class DemoOptions:
    hud: bool = True                    # the heads-up display starts on
    auto: bool = False                  # choose the method: the fastest within max_error
    max_error: float = DEFAULT_MAX_ERROR
    progressive: bool = True            # reduced resolution while the view moves
    stats: Path | None = None           # --stats: per-frame times as JSON
    record: Path | None = None          # --record: the frames as a video at record_fps
    record_fps: float = 30.0
    tone_map: str = DEFAULT_TONE_MAP
    antialias: bool = True              # a still single view's silhouette supersampled (X)
    methods: tuple[str, ...] = ()       # the automatic choice's candidates (empty: every method)
    release: bool = False               # a student release (Course.release): its own files drawn


def render_command(path: Path, method: Method, size: tuple[int, int], source: Path | None,
                   tone_map: str = DEFAULT_TONE_MAP, antialias: bool = True) -> str:
    """The `atmos render` command line that renders a saved view the way the window shows it
    (the window's single view still, its silhouette anti-aliased where X has it on)."""
    samples = f"{method.view_samples},{method.light_samples}"
    parts = ["atmos", "render", "--scene", str(path), "--method", method.name, "--samples", samples,
             "--size", f"{size[0]}x{size[1]}"]
    if tone_map != DEFAULT_TONE_MAP:
        parts += ["--tone-map", tone_map]
    if not antialias:
        parts += ["--no-antialias"]
    if method.table_size != Method.table_size:
        parts += ["--table-size", f"{method.table_size[0]}x{method.table_size[1]}"]
    if source is not None:
        parts += ["--source", str(source)]
    return " ".join(parts)


def automatic_candidates(methods: tuple[str, ...]) -> list[Method]:
    """What the automatic choice measures: `methods` (every method where empty) at the
    choice's sample counts."""
    return [m for m in candidates() if not methods or m.name in methods]


def shaders_shown(source: Path | None, release: bool = False) -> str:
    """Whose shaders the window draws, for its opening line (in a student `release`, which
    has no solutions)."""
    from ..layout import ASSIGNMENTS_DIR
    if source is None:
        return f"your files in {ASSIGNMENTS_DIR.name}/" if release else "the reference solutions"
    return f"{source}/ over the solutions" if not release else f"{source}/"


def _known(ms: float | None) -> float | None:
    return None if ms is None or ms != ms else ms


class DemoApp:
    def __init__(self, window: Window, state: DemoState, source: Path | None,
                 out_dir: Path = Path("."), log: Callable[[str], None] | None = None,
                 options: DemoOptions = DemoOptions()):
        self.window = window
        self.options = options
        self.state = dataclasses.replace(state, hud=options.hud, max_error=options.max_error,
                                         auto=options.auto, tone_map=options.tone_map,
                                         antialias=options.antialias, methods=method_names(options.release))
        self.source = source
        self.out_dir = out_dir
        self.log = log or (lambda text: print(text, file=sys.stderr, flush=True))
        self.compositor = Compositor(window.ctx, source, self.log, options.release)
        self.watcher = SourceWatcher([p for r in self.compositor.renderers for p in r.roots])
        self.input = Input()
        self.dirty = True
        self.frames = 0
        self.report = FrameReport()
        self.stats = FrameStats()
        self.recording = Recording(options.record, options.record_fps) if options.record else None
        self.moved = False              # a motion command since the last frame
        self.antialiased = False        # the last frame's silhouette was supersampled, all of it
        self.full_render_ms: float | None = None    # the last full-resolution render's time
        self.hud_shown: HudContent | None = None    # what the last frame's HUD said
        self.rate_shown = (-RATE_REFRESH_S, NO_RATE)    # when the HUD's frame rate was updated
        self.choices: tuple[Choice, Choice] | None = None
        self.measured: dict[Scene, list[Measured]] = {}     # the candidates, per view measured
        self.window_times: dict[tuple, float] = {}  # the close race's times at the window's size
        if self.state.auto:
            self.state = self.choose(self.state)
        window.on_key = lambda key, action, mods: self.handle(self.input.key(key, action, mods))
        window.on_button = lambda button, action, mods, x, y: self.handle(
            self.input.mouse_button(button, action, mods, x, y))
        window.on_cursor = lambda x, y: self.handle(self.input.cursor(x, y))
        window.on_scroll = lambda dx, dy: self.handle(self.input.scroll(dx, dy))
        window.on_resize = lambda width, height: self._touch()

    def _touch(self) -> None:
        self.dirty = True

    # --- commands ---------------------------------------------------------------------

    def handle(self, commands: list[tuple]) -> None:
        for command in commands:
            name = command[0]
            if controls.is_state_command(name):
                try:
                    state = controls.apply(self.state, command, self.window.size[1])
                except SceneError as exc:
                    self.log(f"atmos demo: {exc}")
                    continue
                if state.auto and (name in ("auto", "max_error") or state.preset != self.state.preset):
                    state = self.choose(state)
                if state != self.state:
                    self.moved |= name in MOTION_COMMANDS
                    self.state, self.dirty = state, True
                    if name == "view" and state.view == "difference":
                        self.log(f"difference view: |left - right| / max(|right|, 1e-3); {LEGEND}")
            elif name == "save":
                self.save_numbered()
            elif name == "fullscreen":
                self.window.toggle_fullscreen()
                self.dirty = True
            elif name == "quit":
                self.window.close_soon()

    def choose(self, state: DemoState) -> DemoState:
        """The state with the automatic choice of methods for its scene and target error."""
        started = time.perf_counter()
        scene = state.current_scene()
        # Measured on the graded model (the float64 reference has no terrain detail).
        with self.compositor.own.programs.graded_model():
            if scene not in self.measured:
                self.measured[scene] = measure(self.compositor.own.renderer, scene,
                                               automatic_candidates(self.options.methods))
            choices = timed_at(self.compositor.own.renderer, scene,
                               ranked(self.measured[scene], state.max_error,
                                      view_may_see_shadow(scene), TIE_MARGIN),
                               self.window.framebuffer_size, self.window_times)
        self.choices = pair(choices)
        left, right = self.choices
        verdict = (f"the fastest of {len(choices)} within {100 * state.max_error:g}%" if left.met else
                   f"none of {len(choices)} is within {100 * state.max_error:g}%; the most accurate")
        self.log(f"atmos demo: method {left.method.label} (mean error {left.mean_error:.2%}, "
                 f"{left.ms:.1f} ms at {left.timing_size[0]}x{left.timing_size[1]}), {verdict}; "
                 f"the split's right half "
                 f"{right.method.label}; measured in {time.perf_counter() - started:.1f} s")
        # Against the solutions (a student's source), the right half runs the same method.
        return dataclasses.replace(state, left=left.method, auto=True,
                                   right=left.method if state.right_solutions else right.method)

    # --- frames -----------------------------------------------------------------------

    def _scale(self) -> int:
        """The progressive level of the next frame (see framework/demo/frames.py)."""
        if not self.options.progressive or self.recording is not None:
            return 1
        if self.moved:
            last = self.stats.records[-1] if self.stats.records else None
            return coarse_scale(self.full_render_ms, last.ms - last.render_ms if last else 0.0)
        return max(self.compositor.scale // 2, 1)

    def draw(self) -> bool:
        """Render and show the current state; False when the window has no area (minimised)."""
        size = self.window.framebuffer_size
        if size[0] < 1 or size[1] < 1:
            return False
        started = time.perf_counter()
        scale = self._scale()
        moved, self.moved = self.moved, False
        self.report = self.compositor.draw(self.state, size, measure=True, scale=scale)
        self.window.ctx.finish()
        if scale == 1:
            self.full_render_ms = (time.perf_counter() - started) * 1000.0
        # Anti-aliasing waits for a still frame of the single view at full resolution.
        smooth = self.state.antialias and self.state.view == "single" and scale == 1 \
            and self.report.gpu_ms.get("left") is not None
        self.antialiased = smooth and not moved and self.compositor.antialias(self.state)
        self.window.ctx.finish()
        render_ms = (time.perf_counter() - started) * 1000.0
        for side, ms in self.report.gpu_ms.items():
            # A 32-bit nanosecond timer result cannot exceed 2^32 ns; Mesa's llvmpipe answers
            # exactly that for some first draws. Such a time is unknown, not 4.3 seconds.
            if ms is not None and ms >= TIMER_CEILING_MS:
                self.report.gpu_ms[side] = float("nan")
        self.hud_shown = self.hud_content(size)
        self.window.present(lambda screen: self.compositor.show(self.state, screen, self.hud_shown))
        self.window.set_title(self.title())
        self.window.ctx.finish()
        ended = time.perf_counter()
        s = self.state
        self.stats.add(FrameRecord((ended - started) * 1000.0, render_ms, scale, s.left.label,
                                   s.right.label if s.view != "single" else None, s.altitude,
                                   s.sun_angles()[0], self.antialiased), ended)
        if self.recording is not None:
            self.recording.add(self.compositor.screenshot(self.state, self.hud_shown))
        self.frames += 1
        # Keep refining until the full resolution, anti-aliased where it is on, is shown.
        self.dirty = scale > 1 or (smooth and not self.antialiased)
        return True

    def hud_content(self, size: tuple[int, int]) -> HudContent | None:
        """What the HUD says about the frame being drawn (None: HUD and key help off)."""
        s = self.state
        if not (s.hud or s.key_help):
            return None
        keys = tuple(help_lines()) if s.key_help else ()
        if not s.hud:
            return HudContent(help=keys)
        now = time.perf_counter()
        # Updated a few times a second: a readable figure, and the HUD is not redrawn each frame.
        if now - self.rate_shown[0] >= RATE_REFRESH_S or self.rate_shown[1] == NO_RATE:
            fps, last = self.stats.fps(), self.stats.last_ms()
            self.rate_shown = (now, NO_RATE if fps is None else f"{fps:.1f} fps  {last:.1f} ms")
        rate = self.rate_shown[1]
        level = self.compositor.scale
        if level > 1:
            rate += f"  1/{level} res"
        lines = [rate, s.left.label if s.view == "single" else f"{s.view} view"]
        if s.auto and self.choices is not None and self.choices[0].method == s.left:
            choice = self.choices[0]
            lines.append(f"auto: error {choice.mean_error:.2%} {'<=' if choice.met else '>'} "
                         f"{100 * s.max_error:g}%")
        elevation, azimuth = s.sun_angles()
        lines += [f"alt {s.altitude:.4g} ({s.altitude_fraction:.3g} T)",
                  f"sun {elevation:.1f} up, az {azimuth:.0f}",
                  f"exp {s.scene.exposure:.3g} {s.tone_map}  AA {'on' if s.antialias else 'off'}"
                  f"  H: keys"]
        lines = tuple(lines if size[1] >= COMPACT_HUD_HEIGHT else lines[:2])
        label = Method.label.fget
        right = label(s.right) + (" (solutions)" if s.right_solutions else "")
        labels, legend = (), None
        if s.view == "split":
            mark = {"left": "*" if s.active == "left" else "", "right": "*" if s.active == "right" else ""}
            labels = ((0, f"{mark['left']}left: {label(s.left)}"),
                      (split_column(size[0]) + 1, f"{mark['right']}right: {right}"))
        elif s.view == "difference":
            figures = f"{label(s.left)} against {right}"
            if self.report.difference is not None:
                mean, largest = self.report.difference
                figures += f": mean {mean:.2%}, max {largest:.2%}"
            legend = ("|left - right| / max(|right|, 1e-3), largest channel; white: NaN or Inf",
                      figures)
        return HudContent(lines, labels, legend, keys)

    def update(self) -> None:
        """Draw if anything changed: input, window size, or a shader file."""
        if self.watcher.changed():
            self.dirty = True
        if self.dirty or self.compositor.targets is None \
                or self.compositor.targets.size != self.window.framebuffer_size:
            self.draw()

    def title(self) -> str:
        times = []
        for side in ("left", "right"):
            ms = self.report.gpu_ms.get(side, "absent")
            if ms != "absent":
                times.append("not drawn" if ms is None else "? ms" if ms != ms else f"{ms:.2f} ms")
        text = f"atmos demo  {controls.describe(self.state)}  GPU {' + '.join(times)}"
        if self.report.difference is not None:
            mean, largest = self.report.difference
            text += f"  diff mean {mean:.2%} max {largest:.2%}"
        if self.compositor.errors():
            text += "  [SHADER ERROR: see the terminal]"
        return text

    # --- files ------------------------------------------------------------------------

    def _ensure_drawn(self) -> None:
        """Draw until the view is up to date at full resolution."""
        while self.dirty or self.compositor.targets is None or self.compositor.scale > 1:
            self.draw()

    def save_screenshot(self, path: Path) -> None:
        self._ensure_drawn()
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(self.compositor.screenshot(self.state, self.hud_shown), "RGB").save(path)

    def saved_scene_text(self) -> str:
        scene = self.state.current_scene()
        return scene_to_toml(dataclasses.replace(
            scene, description=f"Saved from atmos demo ({self.state.left.label})"))

    def save_scene(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.saved_scene_text(), encoding="utf-8")

    def status(self) -> dict:
        s = self.state
        elevation, azimuth = s.sun_angles()
        sides = {}
        for side in ("left", "right"):
            m = s.method_of(side)
            sides[side] = {"method": m.name, "view_samples": m.view_samples,
                           "light_samples": m.light_samples, "label": m.label,
                           "gpu_ms": _known(self.report.gpu_ms.get(side))}
        sides["right"]["solutions"] = s.right_solutions
        return {"title": self.title(), "preset": s.preset, "scene": s.scene.name, "view": s.view,
                "active": s.active, **sides, "altitude": s.altitude,
                "altitude_fraction": s.altitude_fraction,
                "sun": {"elevation": elevation, "azimuth": azimuth},
                "exposure": s.scene.exposure, "mie": s.scene.atmosphere.mie,
                "terrain": s.scene.planet.terrain, "size": list(self.window.framebuffer_size),
                "difference": list(self.report.difference) if self.report.difference else None,
                "shader_errors": self.compositor.errors(), "frames": self.frames,
                "tone_map": s.tone_map, "max_error": s.max_error, "auto": s.auto,
                "antialias": s.antialias, "antialiased": self.antialiased, "land_texture": s.land_texture,
                "choice": None if self.choices is None else {
                    side: {"label": c.method.label, "mean_error": c.mean_error, "ms": c.ms}
                    for side, c in zip(("left", "right"), self.choices)},
                "fps": self.stats.fps(), "scale": self.compositor.scale,
                "hud": None if self.hud_shown is None else self.hud_shown.as_dict()}

    def save_status(self, path: Path) -> None:
        self._ensure_drawn()
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.status(), indent=2) + "\n", encoding="utf-8")

    def save_numbered(self) -> None:
        """The `save` key: the next free atmos_demo_NNN.png and .toml in the output folder."""
        self.out_dir.mkdir(parents=True, exist_ok=True)
        n = 1
        while (self.out_dir / f"atmos_demo_{n:03d}.png").exists() or \
                (self.out_dir / f"atmos_demo_{n:03d}.toml").exists():
            n += 1
        png, toml = (self.out_dir / f"atmos_demo_{n:03d}{ext}" for ext in (".png", ".toml"))
        self.save_screenshot(png)
        self.save_scene(toml)
        command = render_command(toml, self.state.left, self.window.framebuffer_size, self.source,
                                 self.state.tone_map, self.state.antialias)
        self.log(f"saved {png} and {toml}; render the view with: {command}")

    def finish(self) -> None:
        """Write --stats and --record, when asked for."""
        if self.options.stats is not None:
            self.stats.write(self.options.stats, {
                "renderer": self.window.ctx.info["GL_RENDERER"],
                "size": list(self.window.framebuffer_size), "progressive": self.options.progressive})
            self.log(f"atmos demo: {self.stats.summary()['frames']} frame times in {self.options.stats}")
        if self.recording is not None:
            written = self.recording.write()
            self.log(f"atmos demo: {len(self.recording.frames)} frames at "
                     f"{self.recording.fps:g} fps in {written}")

    def release(self) -> None:
        self.compositor.release()


def run(scene_name: str, source: Path | None, method: Method | None, script,
        size: tuple[int, int], out_dir: Path, options: DemoOptions = DemoOptions()) -> int:
    """Open the window on the scene; play the script and exit, or run until it is closed.
    `method` None: the fastest method within options.max_error (solutions only; a student's
    source starts with the slow integral)."""
    from .player import play
    if method is None and source is not None:
        method = Method()
    options = dataclasses.replace(options, auto=method is None)
    state = controls.initial_state(scene_name, method or Method(), source_is_solutions=source is None)
    window = Window(script.size if script and script.size else size, "atmos demo")
    app = None
    try:
        app = DemoApp(window, state, source, out_dir, options=options)
        if script is not None:
            play(app, script)
            app.finish()
            return 0
        print(f"atmos demo: {state.scene.name}, shaders from {shaders_shown(source, options.release)}; edits to them reload "
              f"live. Controls:\n" + "\n".join(help_lines()), flush=True)
        while not window.should_close():
            window.wait_events(0.0 if app.dirty else IDLE_WAIT)
            app.update()
        app.finish()
        return 0
    finally:
        if app is not None:
            app.release()
        window.close()
