"""Which GLSL files make a program, and how a scene specialises it."""
from __future__ import annotations

from pathlib import Path

import moderngl

from .scene import Method, Scene
from .shader_program import compile_program
from .shader_source import ShaderLoader, SourceRoot

PACKAGE_DIR = Path(__file__).resolve().parent
SHADER_DIR = PACKAGE_DIR / "shaders"
PROJECT_DIR = PACKAGE_DIR.parent
ASSIGNMENTS_DIR = PROJECT_DIR / "assignments"
SOLUTIONS_DIR = PROJECT_DIR / "solutions"

ASSIGNMENTS = ("camera", "ray_sphere", "terrain", "scattering_slow", "scattering_lut",
               "scattering_closed_form")
SCATTERING_FILES = {"slow": "scattering_slow.glsl", "lut": "scattering_lut.glsl",
                    "closed": "scattering_closed_form.glsl"}
METHOD_DEFINES = {"slow": "METHOD_SLOW", "lut": "METHOD_LUT", "closed": "METHOD_CLOSED_FORM"}


def source_roots(source: Path | None = None) -> list[SourceRoot]:
    """Where includes are looked up, in order: `source` (a submission, `assignments/`), then
    `solutions/` where the project has it, then the framework's fixed shaders."""
    roots = []
    if source is not None:
        roots.append(SourceRoot.of(source))
    if SOLUTIONS_DIR.is_dir() and (source is None or Path(source).resolve() != SOLUTIONS_DIR):
        roots.append(SourceRoot.of(SOLUTIONS_DIR))
    roots.append(SourceRoot.of(SHADER_DIR, "framework/shaders"))
    return roots


def scene_defines(scene: Scene, method: Method) -> dict[str, int]:
    """The defines that specialise render.frag: only the model the scene needs is compiled."""
    defines = {METHOD_DEFINES[method.name]: 1}
    if scene.planet.terrain:
        defines["HAS_TERRAIN"] = 1
    if scene.atmosphere.mie > 0.0:
        defines["HAS_MIE"] = 1
    return defines


class ProgramCache:
    """Compiled programs keyed by their assembled source, so an edited file recompiles."""

    def __init__(self, ctx: moderngl.Context, loader: ShaderLoader):
        self.ctx = ctx
        self.loader = loader
        self._programs: dict[tuple[str, str], moderngl.Program] = {}

    def get(self, fragment: str, defines: dict[str, int] | None = None,
            aliases: dict[str, str] | None = None) -> moderngl.Program:
        """The program of fragment shader file `fragment` with the full-screen vertex shader."""
        return self._compiled(self.loader.load(fragment, defines, aliases))

    def get_text(self, fragment_text: str, label: str) -> moderngl.Program:
        """The same for a fragment shader given as text, named `label` in messages."""
        return self._compiled(self.loader.load_text(fragment_text, label))

    def _compiled(self, fragment_source) -> moderngl.Program:
        vertex_source = self.loader.load("fullscreen.vert")
        key = (vertex_source.text, fragment_source.text)
        if key not in self._programs:
            self._programs[key] = compile_program(self.ctx, vertex_source, fragment_source)
        return self._programs[key]

    def scene_program(self, scene: Scene, method: Method) -> moderngl.Program:
        return self.get("render.frag", scene_defines(scene, method),
                        {"SCATTERING": SCATTERING_FILES[method.name]})
