"""The OpenGL context: a standalone EGL context on Linux, the platform's own elsewhere."""
from __future__ import annotations

import sys

import moderngl

MIN_GL_VERSION = 330
DEBIAN_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"


class ContextUnavailable(RuntimeError):
    """No OpenGL 3.3 context could be made; the message says what to install."""


def create_context() -> moderngl.Context:
    """A headless OpenGL >= 3.3 core context (EGL on Linux, e.g. Mesa's llvmpipe)."""
    backend = {"backend": "egl"} if sys.platform.startswith("linux") else {}
    try:
        return moderngl.create_standalone_context(require=MIN_GL_VERSION, **backend)
    except Exception as exc:  # moderngl raises plain Exceptions from its loaders
        if sys.platform.startswith("linux"):
            hint = f"install EGL and Mesa: sudo apt-get install {DEBIAN_PACKAGES}"
        else:
            hint = "update the graphics driver (OpenGL 3.3 core is required)"
        raise ContextUnavailable(f"no OpenGL {MIN_GL_VERSION // 100}.{MIN_GL_VERSION % 100 // 10} "
                                 f"context ({str(exc).strip().splitlines()[0]}); {hint}") from None


def renderer_name(ctx: moderngl.Context) -> str:
    info = ctx.info
    return f"{info['GL_RENDERER']} (OpenGL {info['GL_VERSION']})"


def make_current(ctx: moderngl.Context) -> None:
    """Make `ctx` this thread's current context and leave it so. Each standalone context is
    current once made, so in a process with several (the tests, a grader) the others' GL
    objects would otherwise be drawn with the wrong one. moderngl's `with ctx:` restores the
    previous context on exit, which may be none; entering alone keeps `ctx` current."""
    ctx.__enter__()
