"""The instructor's demo window: fly from the ground to space, move the sun, switch methods and
see their cost and error, with the shaders the grader renders. `atmos demo --help`.

Modules, one job each: rig (camera maths), controls (the state and what each control does),
keymap and input (events into commands), script and player (scripted runs), hot_reload,
views and display (drawing), window (glfw), app (the loop that ties them together).
"""
from __future__ import annotations

from pathlib import Path

from ..gl_context import ContextUnavailable


class DemoUnavailable(ContextUnavailable):
    """No window can be opened here (no display, no glfw, no OpenGL 3.3); one line says why."""


def resolve_source(text: str | None) -> Path | None:
    """--source: "solutions" (None: the reference), "assignments" (the project's stubs, or a
    folder of that name here), or any folder of GLSL files that shadow solutions/."""
    from ..programs import ASSIGNMENTS_DIR, SOLUTIONS_DIR
    if text is None or (text == "solutions" and not Path(text).is_dir()):
        return None
    path = Path(text)
    if not path.is_dir() and text == "assignments":
        path = ASSIGNMENTS_DIR
    if not path.is_dir():
        raise FileNotFoundError(f"--source {text}: no such folder (give solutions, assignments "
                                f"or a folder of GLSL files)")
    return None if path.resolve() == SOLUTIONS_DIR.resolve() else path


def run_demo(scene: str = "noon_horizon", source: Path | None = None, method=None,
             script: Path | None = None, size: tuple[int, int] = (640, 480),
             out_dir: Path = Path("."), options=None) -> int:
    """Open the window (or play `script` in it) and return the exit status. `method` None: the
    fastest within the target error (options.max_error); `options`: app.DemoOptions."""
    import sys

    from .script import ScriptError, load_script
    try:
        script_data = load_script(script) if script is not None else None
    except ScriptError as exc:
        print(f"atmos demo: {exc}", file=sys.stderr)
        return 2
    try:
        from .app import DemoOptions, run
        from .frames import RecordingError
    except ImportError as exc:      # glfw, or the shared library it wraps, is missing
        raise DemoUnavailable(f"cannot open a window ({exc}); render images instead with "
                              f"`atmos render --scene NAME`") from None
    try:
        return run(scene, source, method, script_data, size, out_dir, options or DemoOptions())
    except (ScriptError, RecordingError) as exc:
        print(f"atmos demo: {exc}", file=sys.stderr)
        return 2
