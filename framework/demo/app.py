"""The demo: a state, the window, and what each command and frame does."""
from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path
from typing import Callable

from PIL import Image

from ..heat_scale import LEGEND
from ..scene import Method, SceneError, scene_to_toml
from . import controls
from .controls import DemoState
from .hot_reload import SourceWatcher
from .input import Input
from .keymap import help_lines
from .views import Compositor, FrameReport
from .window import Window

IDLE_WAIT = 0.25        # seconds between checks for edited shaders while nothing happens
TIMER_CEILING_MS = 4294.0   # 2^32 ns, less a little: the most a 32-bit timer query can say


def render_command(path: Path, method: Method, size: tuple[int, int], source: Path | None) -> str:
    """The `atmos render` command line that renders a saved view the way the window shows it."""
    samples = f"{method.view_samples},{method.light_samples}"
    parts = ["atmos", "render", "--scene", str(path), "--method", method.name, "--samples", samples,
             "--size", f"{size[0]}x{size[1]}"]
    if method.table_size != Method.table_size:
        parts += ["--table-size", f"{method.table_size[0]}x{method.table_size[1]}"]
    if source is not None:
        parts += ["--source", str(source)]
    return " ".join(parts)


def _known(ms: float | None) -> float | None:
    return None if ms is None or ms != ms else ms


class DemoApp:
    def __init__(self, window: Window, state: DemoState, source: Path | None,
                 out_dir: Path = Path("."), log: Callable[[str], None] | None = None):
        self.window = window
        self.state = state
        self.source = source
        self.out_dir = out_dir
        self.log = log or (lambda text: print(text, file=sys.stderr, flush=True))
        self.compositor = Compositor(window.ctx, source, self.log)
        self.watcher = SourceWatcher([p for r in self.compositor.renderers for p in r.roots])
        self.input = Input()
        self.dirty = True
        self.frames = 0
        self.report = FrameReport()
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
                if state != self.state:
                    self.state, self.dirty = state, True
                    if name == "view" and state.view == "difference":
                        self.log(f"difference view: |left - right| / max(|right|, 1e-3); {LEGEND}")
            elif name == "save":
                self.save_numbered()
            elif name == "help":
                print("\n".join(help_lines()), flush=True)
            elif name == "quit":
                self.window.close_soon()

    # --- frames -----------------------------------------------------------------------

    def draw(self) -> bool:
        """Render and show the current state; False when the window has no area (minimised)."""
        size = self.window.framebuffer_size
        if size[0] < 1 or size[1] < 1:
            return False
        self.report = self.compositor.draw(self.state, size, measure=True)
        for side, ms in self.report.gpu_ms.items():
            # A 32-bit nanosecond timer result cannot exceed 2^32 ns; Mesa's llvmpipe answers
            # exactly that for some first draws. Such a time is unknown, not 4.3 seconds.
            if ms is not None and ms >= TIMER_CEILING_MS:
                self.report.gpu_ms[side] = float("nan")
        self.window.present(lambda screen: self.compositor.show(self.state, screen))
        self.window.set_title(self.title())
        self.frames += 1
        self.dirty = False
        return True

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
            text += f"  diff mean {mean:.2%} max {largest:.3g}"
        if self.compositor.errors():
            text += "  [SHADER ERROR: see the terminal]"
        return text

    # --- files ------------------------------------------------------------------------

    def _ensure_drawn(self) -> None:
        if self.dirty or self.compositor.targets is None:
            self.draw()

    def save_screenshot(self, path: Path) -> None:
        self._ensure_drawn()
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(self.compositor.screenshot(self.state), "RGB").save(path)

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
                "shader_errors": self.compositor.errors(), "frames": self.frames}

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
        self.log(f"saved {png} and {toml}; render the view with: "
                 f"{render_command(toml, self.state.left, self.window.framebuffer_size, self.source)}")

    def release(self) -> None:
        self.compositor.release()


def run(scene_name: str, source: Path | None, method: Method, script, size: tuple[int, int],
        out_dir: Path) -> int:
    """Open the window on the scene; play the script and exit, or run until it is closed."""
    from .player import play
    state = controls.initial_state(scene_name, method, source_is_solutions=source is None)
    window = Window(script.size if script and script.size else size, "atmos demo")
    app = None
    try:
        app = DemoApp(window, state, source, out_dir)
        if script is not None:
            play(app, script)
            return 0
        where = "the reference solutions" if source is None else f"{source}/ over the solutions"
        print(f"atmos demo: {state.scene.name}, shaders from {where}; edits to them reload "
              f"live. Controls:\n" + "\n".join(help_lines()), flush=True)
        while not window.should_close():
            window.wait_events(0.0 if app.dirty else IDLE_WAIT)
            app.update()
        return 0
    finally:
        if app is not None:
            app.release()
        window.close()
