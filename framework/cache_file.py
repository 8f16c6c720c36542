"""One way to write a cache file that parallel processes share: to a partial file of this
process, then renamed over the old one, so that no reader ever sees half a file; and one way
for them to make it once: the first holds a lock while it makes it, the others wait and read."""
from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Callable


def write_atomically(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """`write(file)` to a partial file beside `path`, then that file renamed to `path`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        with open(partial, "wb") as file:
            write(file)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


@contextmanager
def made_alone(folder: Path, name: str):
    """Hold the lock of the cache file `name` of `folder` while it is looked up and made (an
    exclusive flock on a file in the folder `<folder>-locks` beside it, released by the system
    if its holder dies): a process that wants the same file waits, then reads it, instead of
    making it too. Without a lock where none can be made."""
    locks = folder.with_name(folder.name + "-locks")
    try:
        locks.mkdir(parents=True, exist_ok=True)
        file = open(locks / f"{name}.lock", "a")
    except OSError:
        yield
        return
    with file:
        fcntl.flock(file, fcntl.LOCK_EX)
        yield
