"""GLSL source assembly: `#include "file.glsl"` resolved from an ordered list of roots.

A shader is assembled from a main file, the `#define`s that specialise it for a scene, and the
files it includes. Includes are looked up in each root in turn (the submission or
`assignments/`, then `solutions/`, then `framework/shaders/`), so a student's file shadows the
reference one. A name is a plain relative path: absolute paths, `..`, and symbolic links that
lead out of their root are refused. The result keeps, for every line of the assembled text, the
file and line it came from, so that compiler messages can name the student's file and line
whatever the driver prints (Mesa reports source string 0 whatever `#line` says).

Every file, the framework's and a student's alike, is read by the one reader (framework/glsl):
the program is assembled from the text it decodes, split on newlines only, and its includes
are the directive lines its lexer finds.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path, PurePosixPath

from .glsl.reader import MAX_FILE_BYTES, Token, decode, include_target, lex, lines
from .glsl.reader import ReadError as ShaderSourceError     # a file that cannot be read or assembled
from .glsl_interface import interface_view
from .grading.submission_rules import check_names

MAX_PROGRAM_BYTES = 2_000_000     # an assembled program; the largest the framework makes is under 100 KB
MAX_INCLUDE_NAME = 128            # characters of an include name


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
    """`views`: file name (as the roots resolve it when the loader is made) -> the functions a
    program may see of that file (its interface, glsl_interface.py); a file not named there is
    included whole. A view belongs to the file, whatever an include calls it (`./x.glsl`).

    With more than one root, the files of the first (a submission, `assignments/`) may not
    define a name that another file of the same program defines (the submission rules' check_names)."""

    def __init__(self, roots: list[SourceRoot], views: dict[str, frozenset[str]] | None = None):
        if not roots:
            raise ValueError("at least one source root is needed")
        self.roots = list(roots)
        self.views = dict(views or {})
        self._views_by_file = {}        # the views by the file each name resolves to, as the loader is made
        for file, view in self.views.items():
            try:
                self._views_by_file[self.resolve(file, "view")[0]] = view
            except ShaderSourceError:
                continue                # a file no program of these roots can include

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
        # os.path on strings, not pathlib: a program resolves each of its includes, and
        # pathlib's objects cost more than the file system's calls here.
        for root in self.roots:
            folder = str(root.path)
            candidate = os.path.join(folder, *pure.parts)
            try:
                if not os.path.lexists(candidate):
                    continue
                real = os.path.realpath(candidate)
            except (OSError, ValueError) as exc:      # e.g. a name too long for the file system; no path shown
                raise ShaderSourceError(f"{where}: #include \"{name}\": cannot be read "
                                        f"({getattr(exc, 'strerror', None) or 'invalid name'})") from None
            if not (real == folder or real.startswith(folder.rstrip(os.sep) + os.sep)):
                raise ShaderSourceError(f"{where}: #include \"{name}\": {root.label}/{name} is a "
                                        f"link that leads outside {root.label}/; refused")
            if not os.path.isfile(real):
                raise ShaderSourceError(f"{where}: #include \"{name}\": not a file")
            return Path(real), f"{root.label}/{pure}"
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
        assembly = _Assembly(self, self._views_by_file, aliases or {})
        if path:
            assembly.files.append(path)
        assembly.append_text(text, display, [path] if path else [])
        lines_out = assembly.out
        define_lines = [Origin("<scene defines>", i + 1, f"#define {k} {v}")
                        for i, (k, v) in enumerate((defines or {}).items())]
        at = 1 if lines_out and _VERSION.match(lines_out[0].text) else 0
        lines_out[at:at] = define_lines
        assembled = "\n".join(o.text for o in lines_out) + "\n"
        if len(assembled) > MAX_PROGRAM_BYTES:
            raise ShaderSourceError(f"{display}: the assembled program has {len(assembled)} characters; the "
                                    f"limit is {MAX_PROGRAM_BYTES}")
        if len(self.roots) > 1:
            check_names(assembly.texts, self.roots[0].path)
        return ShaderSource(assembled, tuple(lines_out), tuple(assembly.files))


_VERSION = re.compile(r"^\s*#\s*version\b")


class _Assembly:
    """One program being assembled: its lines, the files read, and each file's text as included."""

    def __init__(self, loader: ShaderLoader, views: dict[Path, frozenset[str]], aliases: dict[str, str]):
        self.loader, self.views, self.aliases = loader, views, aliases
        self.out: list[Origin] = []
        self.files: list[Path] = []
        self.texts: list[tuple[str, Path | None, str]] = []        # (display, path, text)

    def append_file(self, path: Path, display: str, stack: list[Path]) -> None:
        if path in stack:
            chain = " -> ".join(str(p.name) for p in stack + [path])
            raise ShaderSourceError(f"{display}: circular #include ({chain})")
        if path in self.files:
            return      # every file is included once, like `#pragma once`
        self.files.append(path)
        text = read_glsl(path, display)
        if path in self.views:
            text = _viewed(text, self.views[path])
        self.append_text(text, display, stack + [path])

    def append_text(self, text: str, display: str, stack: list[Path]) -> None:
        self.texts.append((display, stack[-1] if stack and stack[-1] else None, text))
        for origins, token in _pieces(text, display):
            self.out.extend(origins)
            if token is None:
                continue
            where = f"{display}:{token.line}"
            kind, name = include_target(token)
            if kind == "alias":
                if name not in self.aliases:
                    raise ShaderSourceError(f"{where}: #include {name}: not a known "
                                            f"file alias; write #include \"file.glsl\"")
                name = self.aliases[name]
            elif kind == "malformed":
                raise ShaderSourceError(f'{where}: malformed #include; write #include "file.glsl"')
            child, child_display = self.loader.resolve(name, where)
            self.append_file(child, child_display, [p for p in stack if p])


@lru_cache(maxsize=512)
def _pieces(text: str, display: str) -> tuple[tuple[tuple[Origin, ...], Token | None], ...]:
    """The lines of a file's text as Origins, cut at its #include directives: (the lines before
    one, its token), ..., (the lines after the last, None). A directive continued over several
    lines takes them all. Pure, so each text of a run (a framework file, a submission) is cut once."""
    directives = {t.line: t for t in lex(text) if t.kind == "directive" and include_target(t)}
    pieces, run, skip_to = [], [], 0
    for number, line in enumerate(lines(text), start=1):
        if number <= skip_to:
            continue
        token = directives.get(number)
        if token is None:
            run.append(Origin(display, number, line))
            continue
        skip_to = token.last
        pieces.append((tuple(run), token))
        run = []
    pieces.append((tuple(run), None))
    return tuple(pieces)


@lru_cache(maxsize=512)
def _viewed(text: str, view: frozenset[str]) -> str:
    """interface_view, pure: a file's view is made once a process for every program that includes it."""
    return interface_view(text, view)


def read_glsl(path: Path, display: str) -> str:
    """The text of a GLSL file as every program compiles it (framework/glsl/reader.py); a file over
    the reader's bound is refused unread."""
    try:
        with path.open("rb") as file:
            return _decoded(file.read(MAX_FILE_BYTES + 1), display)
    except OSError as exc:
        raise ShaderSourceError(f"{display}: cannot read ({exc.strerror})") from None


@lru_cache(maxsize=512)
def _decoded(data: bytes, display: str) -> str:
    """decode's text, pure: each file of a run is decoded once however many programs read it."""
    return decode(data, display).text
