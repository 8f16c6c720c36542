"""Probe sets drawn from the live reference, kept on disk for the other graders of a run.

A probe set is a function of its probe's name, the course seed and the sources that draw and
compute it (the framework's Python and scene files, numpy's generator and arithmetic): every
worker that grades an assignment under the same seed would compute the same float64 cases
again (about 1 s of CPU for each scattering assignment). So the first one stores them under a
key of all three, in the course's cache folder beside the solution's renders
(reference_images.py), and the others read them back.

A file is written whole to a temporary name and renamed, so that two graders racing never
read half of one; a grader that finds a set being drawn by another waits for it (a lock a
probe and seed, cache_file.made_once) instead of drawing it too (the tests' two processes had
drawn the same sets at once, some 20 s of CPU a run); a file that cannot be read, or that holds
another key than its name says,
is ignored and drawn again; a set drawn for other sources is removed when its probe and seed
are stored again. Only the live reference uses this cache: the stored expected data
of a release serves its own probe sets (expected.py).
"""
from __future__ import annotations

import hashlib
import zipfile
from pathlib import Path

import numpy as np

from ..cache_file import made_once, write_atomically
from ..source_digest import framework_digest
from .probes import ProbeSet, make_probe, probe_arrays, probe_from_arrays

FOLDER = "probe-sets"
UNREADABLE = (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile)


def probe_key(name: str, seed: int, sources: str) -> str:
    return hashlib.sha256(f"{name}\n{seed}\n{sources}".encode()).hexdigest()[:32]


def read_probe(path: Path, key: str) -> ProbeSet | None:
    """The probe set stored at `path` under `key`; None where there is none, or it is damaged
    or another's."""
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) != key:
                return None
            return probe_from_arrays(data)
    except UNREADABLE:
        return None


def write_probe(path: Path, key: str, probe_set: ProbeSet) -> None:
    """Store `probe_set` at `path` under `key`, atomically."""
    write_atomically(path, lambda file: np.savez(file, key=np.array(key), **probe_arrays(probe_set)))


def cached_probe(cache_dir: Path, name: str, seed: int, sources: str | None = None) -> ProbeSet:
    """The probe `name`'s set under the course seed `seed`, as make_probe draws it, read from
    the cache folder `cache_dir` (Course.cache_dir) where an earlier grader stored it for the
    same `sources` (by default source_digest.framework_digest()), else drawn and stored there
    in place of the sets of the same probe and seed for other sources (one a probe and seed,
    however often the sources change)."""
    key = probe_key(name, seed, framework_digest() if sources is None else sources)
    folder = cache_dir / FOLDER
    path = folder / f"{name}-{seed}-{key}.npz"

    def store(probe_set: ProbeSet) -> None:
        write_probe(path, key, probe_set)
        for older in folder.glob(f"{name}-{seed}-*.npz"):
            if older != path:
                older.unlink(missing_ok=True)
    return made_once(folder, f"{name}-{seed}", lambda: read_probe(path, key), lambda: make_probe(name, seed),
                     store)
