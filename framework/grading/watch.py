"""`atmos grade --watch`: grade again whenever a file in the submission folder changes.

The folder is polled (file names, modification times and sizes), which works the same on every
platform and on network folders; a change is graded once it has been still for one poll, so an
editor's save of several files is one regrade. What every grading would repeat (the watching
line, the notes) is said once.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Callable

POLL_S = 0.5


def snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    """name -> (modification time in ns, size) of the regular files directly in `folder`."""
    state = {}
    try:
        entries = list(folder.iterdir())
    except OSError:
        return state
    for path in entries:
        try:
            info = path.stat()
        except OSError:
            continue          # removed while we looked
        if path.is_file():
            state[path.name] = (info.st_mtime_ns, info.st_size)
    return state


class SaidOnce:
    """What has been said: a note of every grading (a release's, an ignored file's) is said
    on the first grading it appears in, and again only after a grading without it."""

    def __init__(self) -> None:
        self.said: set[str] = set()

    def new(self, lines: list[str]) -> list[str]:
        fresh = [line for line in lines if line not in self.said]
        self.said = set(lines)
        return fresh


def watch(folder: Path, grade_once: Callable[[], None], poll_s: float = POLL_S,
          max_rounds: int | None = None, sleep: Callable[[float], None] = time.sleep,
          say: Callable[[str], None] = print) -> int:
    """Call `grade_once()`, then again after every change in `folder`, until Ctrl-C (or
    `max_rounds` gradings, for tests). Returns the number of gradings."""
    rounds = 0
    try:
        while True:
            seen = snapshot(folder)
            grade_once()
            rounds += 1
            if max_rounds is not None and rounds >= max_rounds:
                return rounds
            if rounds == 1:
                say(f"watching {folder} for changes (Ctrl-C to stop)")
            while True:
                sleep(poll_s)
                now = snapshot(folder)
                if now != seen:
                    sleep(poll_s)                  # let a save of several files finish
                    if snapshot(folder) == now:
                        break
    except KeyboardInterrupt:
        say("stopped watching")
        return rounds
