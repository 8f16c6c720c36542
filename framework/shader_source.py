"""GLSL source assembly: `#include "file.glsl"` resolved from an ordered list of roots.

A shader is assembled from a main file, the `#define`s that specialise it for a scene, and the
files it includes. Includes are looked up in each root in turn (the submission or
`assignments/`, then `solutions/`, then `framework/shaders/`), so a student's file shadows the
reference one. A name is a plain relative path: absolute paths, `..`, and symbolic links that
lead out of their root are refused. The result keeps, for every line of the assembled text, the
file and line it came from, so that compiler messages can name the student's file and line
whatever the driver prints (Mesa reports source string 0 whatever `#line` says).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from .glsl_interface import interface_view

MAX_FILE_BYTES = 1_000_000
MAX_PROGRAM_BYTES = 2_000_000     # an assembled program; the largest the framework makes is under 100 KB
MAX_INCLUDE_NAME = 128            # characters of an include name
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]*)"\s*(//.*)?$')
_INCLUDE_ALIAS = re.compile(r'^\s*#\s*include\s+([A-Za-z_]\w*)\s*(//.*)?$')
_INCLUDE_LIKE = re.compile(r'^\s*#\s*include\b')
_VERSION = re.compile(r'^\s*#\s*version\b')


class ShaderSourceError(Exception):
    """A file that cannot be assembled; the message names the file and line."""


@dataclass(frozen=True)
class SourceRoot:
    path: Path
    label: str          # how files of this root are named in messages, e.g. "assignments"

    @classmethod
    def of(cls, path: str | Path, label: str | None = None) -> "SourceRoot":
        path = Path(path).resolve()
        return cls(path, label if label is not None else path.name)


@dataclass(frozen=True)
class Origin:
    file: str           # display name, e.g. "assignments/camera.glsl"
    line: int           # 1-based line in that file
    text: str           # the line itself


@dataclass(frozen=True)
class ShaderSource:
    text: str
    origins: tuple[Origin, ...]     # origins[i] is where line i + 1 of text came from
    files: tuple[Path, ...]         # every file read, in order (for caching by content)

    def origin(self, line: int) -> Origin | None:
        """Where 1-based line `line` of the assembled text came from."""
        if 1 <= line <= len(self.origins):
            return self.origins[line - 1]
        return None


class ShaderLoader:
    """`views`: include name -> the functions a program may see of that file (its interface,
    glsl_interface.py); a file not named there is included whole."""

    def __init__(self, roots: list[SourceRoot], views: dict[str, frozenset[str]] | None = None):
        if not roots:
            raise ValueError("at least one source root is needed")
        self.roots = list(roots)
        self.views = dict(views or {})

    def resolve(self, name: str, where: str) -> tuple[Path, str]:
        """The file an include names, and its display name; refuses names that leave the roots."""
        if len(name) > MAX_INCLUDE_NAME:
            raise ShaderSourceError(f"{where}: #include \"{name[:40]}...\": an include name has at most "
                                    f"{MAX_INCLUDE_NAME} characters (this one {len(name)})")
        pure = PurePosixPath(name)
        if not name or pure.is_absolute() or name.startswith(("/", "\\")) or re.match(r"^[A-Za-z]:", name):
            raise ShaderSourceError(f"{where}: #include \"{name}\": only relative names inside "
                                    f"the source folders are allowed")
        if ".." in pure.parts or "\\" in name:
            raise ShaderSourceError(f"{where}: #include \"{name}\": '..' and backslashes are not "
                                    f"allowed in include names")
        for root in self.roots:
            candidate = root.path.joinpath(*pure.parts)
            try:
                if not (candidate.exists() or candidate.is_symlink()):
                    continue
                real = candidate.resolve()
            except OSError as exc:      # e.g. a name too long for the file system; no path shown
                raise ShaderSourceError(f"{where}: #include \"{name}\": cannot be read "
                                        f"({exc.strerror or 'invalid name'})") from None
            if not real.is_relative_to(root.path):
                raise ShaderSourceError(f"{where}: #include \"{name}\": {root.label}/{name} is a "
                                        f"link that leads outside {root.label}/; refused")
            if not real.is_file():
                raise ShaderSourceError(f"{where}: #include \"{name}\": not a file")
            return real, f"{root.label}/{pure}"
        searched = ", ".join(f"{r.label}/" for r in self.roots)
        raise ShaderSourceError(f"{where}: #include \"{name}\": no such file in {searched}")

    def load(self, name: str, defines: dict[str, object] | None = None,
             aliases: dict[str, str] | None = None) -> ShaderSource:
        """Assemble `name` (found like an include) with `defines` placed after `#version`.
        `#include NAME` (no quotes) includes the file aliases[NAME], e.g. the scene's method."""
        path, display = self.resolve(name, "shader")
        return self.load_text(read_glsl(path, display), display, defines, aliases, path)

    def load_text(self, text: str, display: str, defines: dict[str, object] | None = None,
                  aliases: dict[str, str] | None = None, path: Path | None = None) -> ShaderSource:
        """Assemble a main shader given as text (named `display` in messages)."""
        lines: list[Origin] = []
        files: list[Path] = [path] if path else []
        self._append_text(text, display, lines, files, [path] if path else [], aliases or {})
        define_lines = [Origin("<scene defines>", i + 1, f"#define {k} {v}")
                        for i, (k, v) in enumerate((defines or {}).items())]
        at = 1 if lines and _VERSION.match(lines[0].text) else 0
        lines[at:at] = define_lines
        assembled = "\n".join(o.text for o in lines) + "\n"
        if len(assembled) > MAX_PROGRAM_BYTES:
            raise ShaderSourceError(f"{display}: the assembled program has {len(assembled)} characters; the "
                                    f"limit is {MAX_PROGRAM_BYTES}")
        return ShaderSource(assembled, tuple(lines), tuple(files))

    def _append(self, path: Path, display: str, out: list[Origin], files: list[Path],
                stack: list[Path], aliases: dict[str, str], view: frozenset[str] | None = None) -> None:
        if path in stack:
            chain = " -> ".join(str(p.name) for p in stack + [path])
            raise ShaderSourceError(f"{display}: circular #include ({chain})")
        if path in files:
            return      # every file is included once, like `#pragma once`
        files.append(path)
        text = read_glsl(path, display)
        if view is not None:
            text = interface_view(text, view)
        self._append_text(text, display, out, files, stack + [path], aliases)

    def _append_text(self, text: str, display: str, out: list[Origin], files: list[Path],
                     stack: list[Path], aliases: dict[str, str]) -> None:
        for number, line in enumerate(text.splitlines(), start=1):
            where = f"{display}:{number}"
            match = _INCLUDE.match(line)
            alias = _INCLUDE_ALIAS.match(line)
            if alias:
                if alias.group(1) not in aliases:
                    raise ShaderSourceError(f"{where}: #include {alias.group(1)}: not a known "
                                            f"file alias; write #include \"file.glsl\"")
                match = _INCLUDE.match(f'#include "{aliases[alias.group(1)]}"')
            if match:
                child, child_display = self.resolve(match.group(1), where)
                self._append(child, child_display, out, files, stack, aliases, self.views.get(match.group(1)))
            elif _INCLUDE_LIKE.match(line):
                raise ShaderSourceError(f'{where}: malformed #include; write #include "file.glsl"')
            else:
                out.append(Origin(display, number, line))


def read_glsl(path: Path, display: str) -> str:
    """The text of a GLSL file; refuses huge, binary and non-UTF-8 files with a clear message."""
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ShaderSourceError(f"{display}: file is {size} bytes; the limit is {MAX_FILE_BYTES}")
        data = path.read_bytes()
    except OSError as exc:
        raise ShaderSourceError(f"{display}: cannot read ({exc.strerror})") from None
    if b"\0" in data:
        raise ShaderSourceError(f"{display}: binary file (contains NUL bytes), not GLSL source")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ShaderSourceError(f"{display}: not UTF-8 text (byte {exc.start})") from None
