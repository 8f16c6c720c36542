"""A one-line progress bar on stderr."""
from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, stream=None, width: int = 30, enabled: bool = True):
        self.total = max(total, 1)
        self.done = 0
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.enabled = enabled
        self.started = time.perf_counter()
        self._interactive = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_percent = -1

    def step(self, label: str, count: int = 1) -> None:
        self.done = min(self.done + count, self.total)
        if not self.enabled:
            return
        percent = 100 * self.done // self.total
        if not self._interactive and percent // 10 == self._last_percent // 10 and self.done < self.total:
            return                                     # logs: one line per 10%
        self._last_percent = percent
        filled = self.width * self.done // self.total
        elapsed = time.perf_counter() - self.started
        line = (f"[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} "
                f"{elapsed:5.0f} s  {label[:48]:48s}")
        self.stream.write(("\r" + line) if self._interactive else (line + "\n"))
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self._interactive:
            self.stream.write("\n")
            self.stream.flush()
