"""`atmos render`'s automatic choices, kept so that a view asked for again is not timed again.

Choosing a view's method and samples (accuracy.Chooser) renders the float64 reference and
times every candidate, 3-5 s a view on a CPU driver. The choice depends on the view (the
scene, the image's size), the target error, the methods allowed, the table size, the machine
(its renderer string and its number of cores) and the sources (the framework's Python and
scene files, every GLSL file the renderer's programs are read from); a choice stored under a
hash of all of them is used again, said so, and `atmos render --retime` times it afresh. One
JSON file a key in the course's cache folder (Course.cache_dir), written to a temporary name
and renamed; a file that cannot be read, or holds another key, is chosen again.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from pathlib import Path

from .accuracy import Choice, Chooser
from .cache_file import write_atomically
from .measurement import ReferenceCache
from .gl_context import renderer_name
from .renderer import Renderer
from .scene import Method, Scene, SceneError, scene_to_toml
from .source_digest import GLSL_SUFFIXES, files_digest, framework_digest

FOLDER = "choices"
REFERENCES = "float64-renders"          # the chooser's float64 references, beside the choices


def choice_key(renderer: Renderer, scene: Scene, max_error: float, width: int, height: int,
               methods: list[str], table_size: tuple[int, int]) -> str:
    roots = [files_digest(root.path, GLSL_SUFFIXES) for root in renderer.programs.loader.roots]
    parts = [scene_to_toml(scene), repr(max_error), f"{width}x{height}", repr(list(methods)), repr(tuple(table_size)),
             renderer_name(renderer.ctx), f"cores {os.cpu_count()}", framework_digest(), *roots]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:32]


def read_choice(path: Path, key: str) -> Choice | None:
    """The choice stored at `path` under `key`; None where there is none, or it is damaged or
    another's."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.pop("key") != key:
            return None
        method = data.pop("method")
        return Choice(Method(**{**method, "table_size": tuple(method["table_size"])}),
                      **{**data, "error_size": tuple(data["error_size"]), "timing_size": tuple(data["timing_size"]),
                         "cached": True})
    except (OSError, ValueError, KeyError, TypeError, AttributeError, SceneError):
        return None


def write_choice(path: Path, key: str, choice: Choice) -> None:
    """Store `choice` at `path` under `key`, atomically."""
    data = {"key": key, **dataclasses.asdict(choice)}
    del data["cached"]
    write_atomically(path, lambda file: file.write(json.dumps(data, indent=1).encode("utf-8")))


def cached_choice(cache_dir: Path, renderer: Renderer, scene: Scene, max_error: float, width: int, height: int,
                  methods: list[str], table_size: tuple[int, int], retime: bool = False) -> Choice:
    """Chooser.choose's choice for this view, read from the cache folder `cache_dir` where an
    earlier run stored it for the same key (choice_key), unless `retime`; else chosen now and
    stored there."""
    key = choice_key(renderer, scene, max_error, width, height, methods, table_size)
    path = cache_dir / FOLDER / f"{key}.json"
    choice = None if retime else read_choice(path, key)
    if choice is None:
        chooser = Chooser(renderer, references=ReferenceCache(cache_dir / REFERENCES))
        choice = chooser.choose(scene, max_error, width, height, methods, table_size)
        try:
            write_choice(path, key, choice)
        except OSError:
            pass        # a cache that cannot be written only costs the next run the time
    return choice
