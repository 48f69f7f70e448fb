"""A one-line text progress bar for terminals: `[#######.......]  48%  480000/1000000  3.1 s`.

`ProgressBar(stream)` is a progress(done, total) callback; it redraws at most every 0.1 s and
writes nothing at all when disabled (not a terminal, or --quiet).
"""
from __future__ import annotations

import sys
import time


class ProgressBar:
    def __init__(self, stream=None, *, enabled=None, width=30, label=""):
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.width = width
        self.label = label
        self.start = time.perf_counter()
        self._last = 0.0
        self._drawn = False

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        frac = done / total if total else 1.0
        fill = int(round(frac * self.width))
        bar = "#" * fill + "." * (self.width - fill)
        self.stream.write(f"\r{self.label}[{bar}] {100 * frac:3.0f}%  {done}/{total}  "
                          f"{now - self.start:.1f} s")
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        """End the bar's line (if one was drawn)."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False
