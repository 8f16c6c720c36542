"""The glfw window and its OpenGL 3.3 context; input callbacks forwarded to plain functions."""
from __future__ import annotations

import os
import sys
import time
from typing import Callable

import glfw
import moderngl

from . import DemoUnavailable


def _no_window(reason: str) -> DemoUnavailable:
    return DemoUnavailable(f"cannot open a window ({reason}); on a machine without a display "
                           f"use `xvfb-run -a atmos demo ...`, or render images with "
                           f"`atmos render --scene NAME`")


class Window:
    """One glfw window. Callbacks: on_key(key, action, mods), on_button(button, action, mods,
    x, y), on_cursor(x, y), on_scroll(dx, dy), on_resize(width, height), window coordinates."""

    def __init__(self, size: tuple[int, int], title: str):
        self._errors: list[str] = []
        glfw.set_error_callback(lambda code, text: self._errors.append(
            text.decode(errors="replace") if isinstance(text, bytes) else str(text)))
        if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                    or os.environ.get("WAYLAND_DISPLAY")):
            raise _no_window("no display: neither DISPLAY nor WAYLAND_DISPLAY is set")
        if not glfw.init():
            raise _no_window(self._last_error("glfw could not start"))
        for hint, value in ((glfw.CONTEXT_VERSION_MAJOR, 3), (glfw.CONTEXT_VERSION_MINOR, 3),
                            (glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE),
                            (glfw.OPENGL_FORWARD_COMPAT, True), (glfw.SRGB_CAPABLE, False),
                            (glfw.DOUBLEBUFFER, True)):
            glfw.window_hint(hint, value)
        self.handle = glfw.create_window(size[0], size[1], title, None, None)
        self._windowed = (0, 0, size[0], size[1])       # place and size before full screen
        if not self.handle:
            reason = self._last_error("no OpenGL 3.3 core context")
            glfw.terminate()
            raise _no_window(reason)
        glfw.make_context_current(self.handle)
        glfw.swap_interval(1)
        self.ctx = moderngl.create_context(require=330)
        self.on_key: Callable = lambda *a: None
        self.on_button: Callable = lambda *a: None
        self.on_cursor: Callable = lambda *a: None
        self.on_scroll: Callable = lambda *a: None
        self.on_resize: Callable = lambda *a: None
        glfw.set_key_callback(self.handle, lambda w, key, code, action, mods:
                              self.on_key(key, action, mods))
        glfw.set_mouse_button_callback(self.handle, lambda w, button, action, mods:
                                       self.on_button(button, action, mods, *glfw.get_cursor_pos(w)))
        glfw.set_cursor_pos_callback(self.handle, lambda w, x, y: self.on_cursor(x, y))
        glfw.set_scroll_callback(self.handle, lambda w, dx, dy: self.on_scroll(dx, dy))
        # The framebuffer's size as the last resize event gave it: asking the window system
        # every frame is a round trip to the X server, milliseconds on Xvfb.
        self._framebuffer_size = tuple(glfw.get_framebuffer_size(self.handle))
        glfw.set_framebuffer_size_callback(self.handle, self._resized)

    def _last_error(self, fallback: str) -> str:
        return self._errors[-1].splitlines()[0] if self._errors else fallback

    def _resized(self, handle, width: int, height: int) -> None:
        self._framebuffer_size = (width, height)
        self.on_resize(width, height)

    @property
    def framebuffer_size(self) -> tuple[int, int]:
        return self._framebuffer_size

    @property
    def size(self) -> tuple[int, int]:
        """Window size in screen coordinates (mouse positions are in these)."""
        return tuple(glfw.get_window_size(self.handle))

    def set_title(self, title: str) -> None:
        glfw.set_window_title(self.handle, title)

    def should_close(self) -> bool:
        return bool(glfw.window_should_close(self.handle))

    def close_soon(self) -> None:
        glfw.set_window_should_close(self.handle, True)

    def wait_events(self, timeout: float) -> None:
        if timeout <= 0.0:
            glfw.poll_events()
        else:
            glfw.wait_events_timeout(timeout)

    def present(self, draw: Callable[[moderngl.Framebuffer], None]) -> None:
        """Draw into the window's framebuffer at its current size, then swap buffers. The
        screen's viewport and scissor box are set every time: moderngl keeps the sizes it saw
        when the context was made."""
        width, height = self.framebuffer_size
        screen = self.ctx.screen
        screen.viewport = screen.scissor = (0, 0, width, height)
        draw(screen)
        glfw.swap_buffers(self.handle)

    def resize(self, width: int, height: int, timeout: float = 2.0) -> bool:
        """Ask for a new size and wait (pumping events) until the framebuffer has it."""
        glfw.set_window_size(self.handle, width, height)
        scale = glfw.get_window_content_scale(self.handle)
        wanted = (round(width * scale[0]), round(height * scale[1]))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            glfw.poll_events()
            if self.framebuffer_size in (wanted, (width, height)):
                return True
            time.sleep(0.01)
        return False

    def toggle_fullscreen(self) -> None:
        """Full screen on the primary monitor at its current mode, or back to the window's
        former place and size."""
        if glfw.get_window_monitor(self.handle):
            x, y, width, height = self._windowed
            glfw.set_window_monitor(self.handle, None, x, y, width, height, 0)
            return
        monitor = glfw.get_primary_monitor()
        if not monitor:
            return
        self._windowed = (*glfw.get_window_pos(self.handle), *self.size)
        mode = glfw.get_video_mode(monitor)
        glfw.set_window_monitor(self.handle, monitor, 0, 0, mode.size.width, mode.size.height,
                                mode.refresh_rate)

    def close(self) -> None:
        """Destroy the window (and its context) and end glfw."""
        if self.handle:
            self.ctx.release()
            glfw.destroy_window(self.handle)
            self.handle = None
        glfw.terminate()
        glfw.set_error_callback(None)
