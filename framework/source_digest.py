"""Hashes of the sources a cached result was made by, for the caches that outlive a process
(the grader's probe sets, grading/probe_cache.py; `atmos render`'s choices, choice_cache.py):
an entry is used only by the same sources."""
from __future__ import annotations

import hashlib
import platform
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

from .layout import PACKAGE_DIR

PYTHON_SUFFIXES = (".py", ".toml")
GLSL_SUFFIXES = (".glsl", ".vert", ".frag")


def source_files(root: Path, suffixes: tuple[str, ...]) -> list[Path]:
    """The files under `root` whose names end in one of `suffixes`, compiled Python's folders
    left out, in a fixed order."""
    return sorted(path for path in root.rglob("*")
                  if path.suffix in suffixes and "__pycache__" not in path.parts and path.is_file())


def files_digest(root: Path, suffixes: tuple[str, ...]) -> str:
    """A hash of source_files(root, suffixes): their names under `root` and their contents."""
    digest = hashlib.sha256()
    for path in source_files(root, suffixes):
        digest.update(f"\n{path.relative_to(root).as_posix()}\n".encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def numpy_cpu_features() -> str:
    """The CPU features numpy dispatches its loops on (exp, log and sin round differently
    with AVX-512 than without), or the machine's name where numpy does not say."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__
    except ImportError:
        return platform.machine()
    return ",".join(sorted(name for name, present in __cpu_features__.items() if present))


@lru_cache(maxsize=4)
def framework_digest(root: Path = PACKAGE_DIR) -> str:
    """A hash of every Python and TOML file of the framework (what computes a result and the
    scenes it is computed for) with the versions of Python and numpy and the CPU features
    numpy computes with; taken once a process."""
    versions = f"python {sys.version}\nnumpy {np.__version__}\ncpu {numpy_cpu_features()}\n"
    return hashlib.sha256((versions + files_digest(root, PYTHON_SUFFIXES)).encode()).hexdigest()
