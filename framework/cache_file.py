"""One way to write a cache file that parallel processes share: to a partial file of this
process, then renamed over the old one, so that no reader ever sees half a file; and one way
for them to make it once: the first holds a lock while it makes it, the others wait and read."""
from __future__ import annotations

import os
import time
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Callable, TypeVar

try:
    import fcntl
except ImportError:             # Windows: every process makes its own
    fcntl = None

# How long a process waits for another to make a file (a probe set takes about 0.1 s, a float64
# render a few seconds) before it makes the file itself: a holder stopped (Ctrl-Z) or stuck must
# not hold up every grader of the machine, whose wall-clock limits count the wait.
MAKER_WAIT_S = 20.0

Made = TypeVar("Made")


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
    making it too. Without a lock where none can be had (no fcntl, a folder that cannot hold
    one, a file system without flock) or after MAKER_WAIT_S of waiting. One empty lock file a
    name stays in the folder."""
    locks = folder.with_name(folder.name + "-locks")
    try:
        locks.mkdir(parents=True, exist_ok=True)
        file = open(locks / f"{name}.lock", "a") if fcntl else None
    except OSError:
        file = None
    if file is None:
        yield
        return
    with file:
        deadline = time.monotonic() + MAKER_WAIT_S
        while True:
            try:
                fcntl.flock(file, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    break
                time.sleep(0.02)
            except OSError:
                break
        yield


def made_once(folder: Path, name: str, read: Callable[[], Made | None], make: Callable[[], Made],
              store: Callable[[Made], object]) -> Made:
    """The cache file `name` of `folder` as read() finds it (None: none yet, or damaged); else,
    holding its lock (made_alone), as read() finds it made while this process waited, or make()
    stored by store() (a cache that cannot be written only costs the next process the time)."""
    found = read()
    if found is not None:
        return found
    with made_alone(folder, name):
        found = read()
        if found is not None:
            return found
        made = make()
        try:
            store(made)
        except OSError:
            pass
        return made
