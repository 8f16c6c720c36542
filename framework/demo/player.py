"""Plays a script (framework/demo/script.py) into a running demo through the window's own
input callbacks, rendering the frames it asks for. While recording (--record), a frame is
drawn after every input event as well: a key's repeats, a drag's cursor moves and each wheel
notch are one frame each, so a script's motions play out smoothly at the recording's rate."""
from __future__ import annotations

import math
from pathlib import Path

import glfw

from .app import DemoApp
from .keymap import parse_chord
from .script import Script, ScriptError, Step

BUTTONS = {"left": glfw.MOUSE_BUTTON_LEFT, "right": glfw.MOUSE_BUTTON_RIGHT}


def _recorded_frame(app: DemoApp) -> None:
    if app.recording is not None:
        app.draw()


def _scroll(app: DemoApp, notches: float) -> None:
    """The wheel; while recording, one notch (or what is left of one) a frame."""
    steps = max(math.ceil(abs(notches)), 1) if app.recording is not None else 1
    for _ in range(steps):
        app.window.on_scroll(0.0, notches / steps)
        _recorded_frame(app)


def _press(app: DemoApp, step: Step) -> None:
    key, mods = parse_chord(step.value)
    for _ in range(step.options.get("repeat", 1)):
        app.window.on_key(key, glfw.PRESS, mods)
        app.window.on_key(key, glfw.RELEASE, mods)
        _recorded_frame(app)


def _drag(app: DemoApp, step: Step) -> None:
    width, height = app.window.size
    x0, y0 = width / 2.0, height / 2.0
    dx, dy = step.value
    button = BUTTONS[step.options.get("button", "left")]
    moves = step.options.get("moves", 4)
    window = app.window
    window.on_cursor(x0, y0)
    window.on_button(button, glfw.PRESS, 0, x0, y0)
    for i in range(1, moves + 1):
        window.on_cursor(x0 + dx * i / moves, y0 + dy * i / moves)
        _recorded_frame(app)
    window.on_button(button, glfw.RELEASE, 0, x0 + dx, y0 + dy)


def play(app: DemoApp, script: Script) -> None:
    """Run every step; raises ScriptError naming the step when one cannot be carried out."""
    for step in script.steps:
        action = step.action
        if action == "key":
            _press(app, step)
        elif action == "drag":
            _drag(app, step)
        elif action == "scroll":
            _scroll(app, step.value)
        elif action == "resize":
            if not app.window.resize(*step.value):
                raise ScriptError(f"step {step.number} (resize): the window did not take the "
                                  f"size {step.value[0]}x{step.value[1]}")
            app.dirty = True
        elif action == "wait":
            for _ in range(step.value):     # every frame is drawn (and reads the sources anew)
                app.window.wait_events(0.0)
                app.draw()
        else:
            path = Path(step.value)
            try:
                {"screenshot": app.save_screenshot, "save_scene": app.save_scene,
                 "status": app.save_status}[action](path)
            except OSError as exc:
                raise ScriptError(f"step {step.number} ({action}): cannot write {path} "
                                  f"({exc.strerror})") from None
        if app.window.should_close():
            break

