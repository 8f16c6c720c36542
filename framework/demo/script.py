"""Scripted input for the demo window: replay key presses, drags, wheel turns and resizes, wait
frames, and save screenshots, scenes and status, then exit. Tests and recorded lecture tours
drive the real window this way, through the same input callbacks a person's events reach.

A script is TOML (or JSON with the same structure):

    size = [160, 120]              # optional: the window's size at the start
    [[step]]
    key = "2"                      # a key press and release; "shift+p", "page_up", "[" ...
    repeat = 3                     #   optional: press it several times
    [[step]]
    drag = [40, -10]               # a mouse drag, window pixels (y down), from the centre
    button = "right"               #   optional: "left" (look, the default) or "right" (orbit)
    moves = 4                      #   optional: cursor events along the way (default 4)
    [[step]]
    scroll = 2.5                   # wheel notches; positive climbs
    [[step]]
    resize = [200, 100]            # window size in screen coordinates
    [[step]]
    wait = 2                       # render this many frames
    [[step]]
    screenshot = "shots/a.png"     # what the window shows, as PNG (drawn first if out of date)
    [[step]]
    save_scene = "shots/a.toml"    # the current view as a scene file for `atmos render`
    [[step]]
    status = "shots/a.json"        # title, methods, altitude, sun, GPU times, shader errors

Each step holds exactly one action. Paths are relative to the current folder; missing folders
are made.
"""
from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .keymap import KeyNameError, parse_chord

ACTIONS = ("key", "drag", "scroll", "resize", "wait", "screenshot", "save_scene", "status")
OPTIONS = {"key": {"repeat"}, "drag": {"button", "moves"}}
BUTTONS = ("left", "right")


class ScriptError(ValueError):
    """A malformed script; the message names the file and the step."""


@dataclass(frozen=True)
class Step:
    number: int                     # 1-based, for messages
    action: str
    value: object
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Script:
    steps: tuple[Step, ...]
    size: tuple[int, int] | None = None


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _pair(value, where: str, positive: bool) -> tuple:
    if not (isinstance(value, list) and len(value) == 2 and all(_number(v) for v in value)):
        raise ScriptError(f"{where}: expected two numbers, got {value!r}")
    if positive:
        if not all(isinstance(v, int) and 1 <= v <= 8192 for v in value):
            raise ScriptError(f"{where}: expected two whole numbers of pixels in 1..8192, got {value!r}")
        return int(value[0]), int(value[1])
    return float(value[0]), float(value[1])


def _step(table, number: int, source: str) -> Step:
    where = f"{source}: step {number}"
    if not isinstance(table, dict):
        raise ScriptError(f"{where}: expected a table of one action, got {table!r}")
    actions = [k for k in table if k in ACTIONS]
    if len(actions) != 1:
        raise ScriptError(f"{where}: give exactly one of {', '.join(ACTIONS)} (got {', '.join(table) or 'nothing'})")
    action = actions[0]
    value = table[action]
    options = {k: v for k, v in table.items() if k != action}
    unknown = sorted(set(options) - OPTIONS.get(action, set()))
    if unknown:
        raise ScriptError(f"{where}: {unknown[0]}: not an option of {action}")
    where = f"{where} ({action})"
    if action == "key":
        if not isinstance(value, str):
            raise ScriptError(f"{where}: expected a key name such as \"m\" or \"shift+p\"")
        try:
            parse_chord(value)
        except KeyNameError as exc:
            raise ScriptError(f"{where}: {exc}") from None
        repeat = options.get("repeat", 1)
        if not (isinstance(repeat, int) and not isinstance(repeat, bool) and 1 <= repeat <= 1000):
            raise ScriptError(f"{where}: repeat must be a whole number in 1..1000")
    elif action == "drag":
        value = _pair(value, where, positive=False)
        if options.get("button", "left") not in BUTTONS:
            raise ScriptError(f"{where}: button must be \"left\" or \"right\"")
        moves = options.get("moves", 4)
        if not (isinstance(moves, int) and not isinstance(moves, bool) and 1 <= moves <= 1000):
            raise ScriptError(f"{where}: moves must be a whole number in 1..1000")
    elif action == "scroll":
        if not _number(value):
            raise ScriptError(f"{where}: expected a number of wheel notches")
        value = float(value)
    elif action == "resize":
        value = _pair(value, where, positive=True)
    elif action == "wait":
        if not (isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 100000):
            raise ScriptError(f"{where}: expected a whole number of frames")
    else:
        if not (isinstance(value, str) and value):
            raise ScriptError(f"{where}: expected a file path")
    return Step(number, action, value, options)


def parse_script(data: dict, source: str = "script") -> Script:
    if not isinstance(data, dict):
        raise ScriptError(f"{source}: expected a table with [[step]] entries")
    unknown = sorted(set(data) - {"size", "step"})
    if unknown:
        raise ScriptError(f"{source}: {unknown[0]}: unknown key (known: size, step)")
    steps = data.get("step", [])
    if not isinstance(steps, list):
        raise ScriptError(f"{source}: step: expected a list of [[step]] tables")
    size = _pair(data["size"], f"{source}: size", positive=True) if "size" in data else None
    return Script(tuple(_step(t, i, source) for i, t in enumerate(steps, start=1)), size)


def load_script(path: str | Path) -> Script:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScriptError(f"{path}: cannot read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ScriptError(f"{path}: not UTF-8 text") from None
    try:
        data = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ScriptError(f"{path}: not valid {'JSON' if path.suffix.lower() == '.json' else 'TOML'} ({exc})") from None
    return parse_script(data, str(path))
