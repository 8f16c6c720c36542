"""Which key does what: one table, read by the window, the script player and the help text."""
from __future__ import annotations

from dataclasses import dataclass

import glfw

# Key names as scripts and the help text write them, beside glfw's names for the same keys.
_SYMBOLS = {"[": "LEFT_BRACKET", "]": "RIGHT_BRACKET", "-": "MINUS", "=": "EQUAL",
            ",": "COMMA", ".": "PERIOD", ";": "SEMICOLON", "'": "APOSTROPHE", "/": "SLASH",
            "`": "GRAVE_ACCENT", "\\": "BACKSLASH", " ": "SPACE"}
_ALIASES = {"PAGEUP": "PAGE_UP", "PAGEDOWN": "PAGE_DOWN", "ESC": "ESCAPE", "RETURN": "ENTER",
            "PGUP": "PAGE_UP", "PGDN": "PAGE_DOWN"}
MODIFIERS = {"shift": glfw.MOD_SHIFT, "ctrl": glfw.MOD_CONTROL, "control": glfw.MOD_CONTROL,
             "alt": glfw.MOD_ALT}


class KeyNameError(ValueError):
    pass


def key_code(name: str) -> int:
    """glfw's code for a key name: "a", "1", "[", "page_up", "left", "f12", "tab" ..."""
    glfw_name = _SYMBOLS.get(name)
    if glfw_name is None:
        upper = name.upper().replace("-", "_").replace(" ", "_")
        glfw_name = _ALIASES.get(upper, upper)
    code = getattr(glfw, f"KEY_{glfw_name}", None)
    if not isinstance(code, int) or glfw_name in ("UNKNOWN", "LAST"):
        raise KeyNameError(f"unknown key {name!r}")
    return code


def parse_chord(text: str) -> tuple[int, int]:
    """"shift+p" -> (glfw.KEY_P, glfw.MOD_SHIFT); a lone "+" or "-" is the key itself."""
    parts = text.split("+") if len(text) > 1 else [text]
    if parts[-1] == "" and len(parts) > 1:     # "shift++"
        parts = parts[:-2] + ["+"]
    *mods, key = parts
    bits = 0
    for mod in mods:
        if mod.lower() not in MODIFIERS:
            raise KeyNameError(f"unknown modifier {mod!r} in {text!r} (known: shift, ctrl, alt)")
        bits |= MODIFIERS[mod.lower()]
    return key_code(key), bits


@dataclass(frozen=True)
class Binding:
    keys: tuple[str, ...]       # key names (see key_code)
    command: tuple              # what the window does, e.g. ("climb", 1.0)
    help: str
    shift: bool = False         # only with Shift held (without it, the key means something else)
    repeat: bool = True         # acts again while the key is held (key repeat)


BINDINGS = (
    Binding(("w", "page_up"), ("climb", 1.0), "climb (one wheel notch)"),
    Binding(("s", "page_down"), ("climb", -1.0), "descend, down to sea level"),
    Binding(("up",), ("sun", 2.0, 0.0), "raise the sun 2 degrees"),
    Binding(("down",), ("sun", -2.0, 0.0), "lower the sun 2 degrees (below the horizon too)"),
    Binding(("left",), ("sun", 0.0, -5.0), "turn the sun 5 degrees left (azimuth)"),
    Binding(("right",), ("sun", 0.0, 5.0), "turn the sun 5 degrees right (azimuth)"),
    Binding(("1",), ("method", "slow"), "method: slow integral (nested sums)", repeat=False),
    Binding(("2",), ("method", "lut"), "method: optical-depth lookup table", repeat=False),
    Binding(("3",), ("method", "closed"), "method: O'Neil's closed form", repeat=False),
    Binding(("m",), ("next_method",), "next method (every method of `atmos methods`)", repeat=False),
    Binding(("a",), ("auto",), "method: the fastest within the target error (measured)", repeat=False),
    Binding(("e",), ("max_error", 1), "target error of the automatic method a step up", repeat=False),
    Binding(("e",), ("max_error", -1), "target error a step down", shift=True, repeat=False),
    Binding(("]",), ("samples", 2.0, 1.0), "double N, the view samples"),
    Binding(("[",), ("samples", 0.5, 1.0), "halve N"),
    Binding(("]",), ("samples", 1.0, 2.0), "double M, the light samples (slow integral)", shift=True),
    Binding(("[",), ("samples", 1.0, 0.5), "halve M", shift=True),
    Binding(("=",), ("exposure", 1), "exposure up a quarter stop"),
    Binding(("-",), ("exposure", -1), "exposure down a quarter stop"),
    Binding(("i",), ("mie",), "Mie scattering off / on", repeat=False),
    Binding(("t",), ("terrain",), "terrain off (black ground) / on", repeat=False),
    Binding(("g",), ("land_texture",), "land texture near the ground off (the graded model) / on",
            repeat=False),
    Binding(("p",), ("preset", 1), "next preset", repeat=False),
    Binding(("p",), ("preset", -1), "previous preset", shift=True, repeat=False),
    Binding(("r",), ("reset",), "back to the preset's camera and sun", repeat=False),
    Binding(("v",), ("view",), "view: single, split, difference heat map", repeat=False),
    Binding(("tab",), ("side",), "split: which half the method and sample keys change", repeat=False),
    Binding(("c",), ("compare",), "right half: the solutions / the same source", repeat=False),
    Binding(("o", "f12"), ("save",), "save a screenshot (PNG) and the view (scene TOML)", repeat=False),
    Binding(("l",), ("look_at_planet",), "look at the planet (straight down)", repeat=False),
    Binding(("k",), ("tone_map",), "tone map: oneil, hue, filmic, srgb", repeat=False),
    Binding(("u",), ("hud",), "heads-up display on / off", repeat=False),
    Binding(("x",), ("antialias",), "anti-aliased planet silhouette on / off (still frames)",
            repeat=False),
    Binding(("f11",), ("fullscreen",), "full screen on / off", repeat=False),
    Binding(("h", "f1"), ("help",), "this key help on the screen on / off", repeat=False),
    Binding(("escape", "q"), ("quit",), "quit", repeat=False),
)

MOUSE_HELP = (
    ("left drag", "look around (what is under the cursor follows it)"),
    ("right drag, shift+left drag", "orbit: carry the camera over the planet"),
    ("wheel", "altitude, continuously from sea level to far space"),
)


def command_for(key: int, mods: int, held: bool) -> tuple | None:
    """The command of a key event (press, or repeat when `held`), or None."""
    shift = bool(mods & glfw.MOD_SHIFT)
    fallback = None
    for binding in BINDINGS:
        if key not in (key_code(k) for k in binding.keys):
            continue
        if held and not binding.repeat:
            continue
        if binding.shift == shift:
            return binding.command
        if not binding.shift:
            fallback = binding.command      # Shift+W climbs like W
    return fallback


def _display(name: str) -> str:
    return {"page_up": "PgUp", "page_down": "PgDn", "escape": "Esc", "tab": "Tab", "up": "Up",
            "down": "Down", "left": "Left", "right": "Right"}.get(name, name.upper())


def help_lines() -> list[str]:
    rows = [(keys, text) for keys, text in MOUSE_HELP]
    for b in BINDINGS:
        names = " / ".join(("Shift+" if b.shift else "") + _display(k) for k in b.keys)
        rows.append((names, b.help))
    width = max(len(keys) for keys, _ in rows)
    return [f"  {keys:<{width}}  {text}" for keys, text in rows]
