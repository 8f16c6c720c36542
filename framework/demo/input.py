"""Window input into commands: key presses through the key map, mouse drags into looking or
orbiting, the wheel into altitude. The window's glfw callbacks and the script player both call
these methods, so a script drives exactly the code a person does."""
from __future__ import annotations

import glfw

from .keymap import command_for


class Input:
    def __init__(self):
        self._drag: str | None = None        # "look" or "orbit" while a button is held
        self._cursor: tuple[float, float] | None = None

    def key(self, key: int, action: int, mods: int) -> list[tuple]:
        if action not in (glfw.PRESS, glfw.REPEAT):
            return []
        command = command_for(key, mods, held=action == glfw.REPEAT)
        return [command] if command else []

    def mouse_button(self, button: int, action: int, mods: int, x: float, y: float) -> list[tuple]:
        if action == glfw.PRESS and self._drag is None:
            if button == glfw.MOUSE_BUTTON_RIGHT or (button == glfw.MOUSE_BUTTON_LEFT
                                                     and mods & glfw.MOD_SHIFT):
                self._drag = "orbit"
            elif button == glfw.MOUSE_BUTTON_LEFT:
                self._drag = "look"
            self._cursor = (x, y)
        elif action == glfw.RELEASE:
            self._drag = None
        return []

    def cursor(self, x: float, y: float) -> list[tuple]:
        """Cursor motion in window pixels (y down); a drag becomes ("look"|"orbit", dx, dy)."""
        previous, self._cursor = self._cursor, (x, y)
        if self._drag is None or previous is None:
            return []
        dx, dy = x - previous[0], y - previous[1]
        return [(self._drag, dx, dy)] if (dx or dy) else []

    def scroll(self, dx: float, dy: float) -> list[tuple]:
        return [("climb", float(dy))] if dy else []
