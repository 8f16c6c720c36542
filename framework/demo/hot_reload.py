"""Hot reload: an edited shader recompiles; a broken one is reported once, as
`file.glsl:LINE: error: ...`, and the last program that compiled keeps running."""
from __future__ import annotations

import time
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

import moderngl

from ..methods import method_info
from ..programs import ProgramCache, scene_defines
from ..renderer import Renderer
from ..scene import Method, Scene
from ..shader_program import ShaderCompileError
from ..shader_source import ShaderSourceError

SHADER_ERRORS = (ShaderCompileError, ShaderSourceError)
SHADER_SUFFIXES = (".glsl", ".frag", ".vert")


def error_text(exc: Exception) -> str:
    if isinstance(exc, ShaderCompileError):
        return "\n".join(exc.messages)
    return str(exc)


class ResilientPrograms:
    """Stands in for a Renderer's ProgramCache. When the current sources do not compile, it
    reports why (once per distinct message) and hands out the last program that compiled for
    the same kind of request: the scene's program for the same method, terrain and Mie
    switches, or the same `get` call. A request that failed is not compiled again until a
    file under the source folders changes, so a broken file costs nothing per frame."""

    def __init__(self, cache: ProgramCache, report: Callable[[str], None]):
        self.cache = cache
        self.report = report
        # The window's ground has land texture down to a few pixels (TERRAIN_DETAIL in
        # terrain_albedo.glsl), which the graded model and the float64 reference leave out:
        # `graded_model()` turns it off for what is compared with them.
        self.terrain_detail = True
        self.roots = [root.path for root in cache.loader.roots]
        self._good: dict[tuple, moderngl.Program] = {}
        self._good_files: dict[tuple, dict] = {}
        self._failed: dict[tuple, tuple[dict, Exception]] = {}
        self.errors: dict[tuple, str] = {}       # request -> its current error message
        self.recompiles = 0                      # programs rebuilt because a file changed
        # Assembling render.frag's source costs 10 to 20 ms of CPU per call: while no file
        # changes, a frame reuses the program that compiled for the same method and defines.
        # The same holds for `get` (the tables' build programs, bound every frame).
        self._ready: dict[tuple, moderngl.Program] = {}
        self._ready_files: dict | None = None
        self._frame_files: dict | None = None    # the files as one frame saw them

    @contextmanager
    def one_frame(self):
        """Within: every request sees the shader files as they were on entry (they are
        listed once, not once per program a frame asks for)."""
        if self._frame_files is not None:
            yield
            return
        self._frame_files = source_files(self.roots)
        try:
            yield
        finally:
            self._frame_files = None

    def _files(self) -> dict:
        return self._frame_files if self._frame_files is not None else source_files(self.roots)

    def _reused(self, key: tuple, files: dict) -> moderngl.Program | None:
        """The program that compiled for `key` while the files were as they are now."""
        if files != self._ready_files:
            self._ready, self._ready_files = {}, files
        return self._ready.get(key)

    def _guarded(self, request: tuple, compile_it: Callable[[], moderngl.Program]) -> moderngl.Program:
        files = self._files()
        failed = self._failed.get(request)
        try:
            if failed is not None and failed[0] == files:
                raise failed[1]
            try:
                program = compile_it()
            except SHADER_ERRORS as exc:
                self._failed[request] = (files, exc)
                raise
        except SHADER_ERRORS as exc:
            message = error_text(exc)
            if self.errors.get(request) != message:
                self.errors[request] = message
                kept = "; the last program that compiled keeps running" if request in self._good else ""
                self.report(f"{message}\n(shader not rebuilt{kept})")
            if request in self._good:
                return self._good[request]
            raise
        self._failed.pop(request, None)
        if request in self._good and self._good[request] is not program \
                and self._good_files[request] != files:
            self.recompiles += 1
        if self.errors.pop(request, None) is not None:
            self.report(f"{request[1]}: compiles again")
        self._good[request], self._good_files[request] = program, files
        return program

    @contextmanager
    def graded_model(self):
        """Within: scene programs without the window's terrain detail, as the grader's are."""
        before, self.terrain_detail = self.terrain_detail, False
        try:
            yield
        finally:
            self.terrain_detail = before

    def scene_program(self, scene: Scene, method: Method, aspect: float | None = None) -> moderngl.Program:
        files = self._files()
        defines = scene_defines(scene, method, aspect, self.cache.specialise)
        if self.terrain_detail and "HAS_TERRAIN" in defines:
            defines["TERRAIN_DETAIL"] = 1
        key = (method.name, method.table_size, tuple(sorted(defines.items())))
        program = self._reused(key, files)
        if program is not None:
            return program
        request = ("scene", f"render.frag ({method.name})", method.table_size,
                   scene.planet.terrain, scene.atmosphere.mie > 0.0, "TERRAIN_DETAIL" in defines)
        aliases = {"SCATTERING": method_info(method.name).scattering_file}
        program = self._guarded(request, lambda: self.cache.get("render.frag", defines, aliases))
        if request not in self.errors:
            self._ready[key] = program
        return program

    def get(self, fragment: str, *args, **kwargs) -> moderngl.Program:
        request = ("get", fragment, repr(args), repr(sorted(kwargs.items())))
        program = self._reused(request, self._files())
        if program is not None:
            return program
        program = self._guarded(request, lambda: self.cache.get(fragment, *args, **kwargs))
        if request not in self.errors:
            self._ready[request] = program
        return program

    def __getattr__(self, name):
        # Everything else (settings such as `specialise`, other entry points) is the cache's.
        return getattr(self.cache, name)


def source_files(roots: list[Path]) -> dict[Path, tuple[int, int]]:
    """Modification time and size of every shader file under the folders."""
    files = {}
    for root in roots:
        for path in root.rglob("*"):
            if path.suffix in SHADER_SUFFIXES:
                try:
                    stat = path.stat()
                except OSError:
                    continue
                files[path] = (stat.st_mtime_ns, stat.st_size)
    return files


class LiveRenderer:
    """A Renderer whose programs hot-reload: draw() returns the GPU ms, or None when no program
    for this scene and method has compiled yet (its message has been reported)."""

    def __init__(self, ctx: moderngl.Context, source: Path | None, report: Callable[[str], None],
                 release: bool = False):
        self.renderer = Renderer(ctx, source, release=release)
        self.programs = ResilientPrograms(self.renderer.programs, report)
        self.renderer.programs = self.programs
        self.renderer.tables.programs = self.programs
        for pre_pass in self.renderer.pre_passes.values():     # their tables' build programs
            pre_pass.programs = self.programs

    @property
    def roots(self) -> list[Path]:
        return self.programs.roots

    @property
    def errors(self) -> list[str]:
        return list(self.programs.errors.values())

    def draw(self, scene: Scene, method: Method, framebuffer: moderngl.Framebuffer) -> float | None:
        try:
            with self.programs.one_frame():
                return self.renderer.draw(scene, method, framebuffer)
        except SHADER_ERRORS:
            return None


class SourceWatcher:
    """Notices when a shader file under the given folders is added, removed or edited, polling
    at most every `interval` seconds."""

    def __init__(self, roots: list[Path], interval: float = 0.25):
        self.roots = list(dict.fromkeys(Path(r) for r in roots))
        self.interval = interval
        self._next = 0.0
        self._snapshot = source_files(self.roots)

    def changed(self, now: float | None = None) -> bool:
        now = time.monotonic() if now is None else now
        if now < self._next:
            return False
        self._next = now + self.interval
        snapshot = source_files(self.roots)
        changed, self._snapshot = snapshot != self._snapshot, snapshot
        return changed
