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


def _duration(seconds) -> str:
    if seconds is None:
        return "?"
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


class SweepProgressLine:
    """A sweep progress callback: `sweep 'x': 1200/10000 candidates (6 failed)  35.2/s  ETA
    4 min 10 s`. On a terminal the line is redrawn (at most every 0.2 s); elsewhere (a log) a
    line is written at every tenth of the sweep. Nothing when disabled."""

    def __init__(self, name: str, stream=None, *, enabled=True):
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())
        self.enabled, self.name = enabled, name
        self._last, self._tenth, self._drawn = 0.0, -1, False

    def __call__(self, p) -> None:
        if not self.enabled:
            return
        text = (f"sweep {self.name!r}: {p.done}/{p.total} candidates ({p.failed} failed)  "
                f"{p.rate:.1f}/s  ETA {_duration(p.eta)}")
        now = time.perf_counter()
        if self.tty:
            if p.done < p.total and now - self._last < 0.2:
                return
            self.stream.write("\r" + text.ljust(78))
            self._drawn = True
        else:
            tenth = 10 * p.done // max(p.total, 1)
            if tenth == self._tenth:
                return
            self._tenth = tenth
            self.stream.write(text + "\n")
        self._last = now
        self.stream.flush()

    def close(self) -> None:
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False
