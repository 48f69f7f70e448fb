"""Progress of long command-line jobs, drawn by tqdm (a well-kept, dependency-free library
that computes rate and ETA and sizes the bar to the terminal).

`Progress(label, unit)` is a progress(done, total[, postfix]) callback:
- on a terminal, a tqdm bar redrawn in place: `run: 48%|████▊     | 480000/1000000 [00:03<00:03, 1.5e+05 sample/s]`;
- elsewhere (a log file, a CI job), one line at every tenth of the job and at least every
  10 s, in the same format, so a log shows steady progress without carriage returns;
- nothing when disabled (`--quiet`).
"""
from __future__ import annotations

import sys
import time

from tqdm import tqdm

LOG_INTERVAL = 10.0          # [s] the longest silence in a log


class Progress:
    def __init__(self, label: str, unit: str = "sample", stream=None, *, enabled: bool = True):
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())
        self.label, self.unit, self.enabled = label, unit, enabled
        self.start = time.perf_counter()
        self._bar = None
        self._tenth, self._last = -1, self.start

    def __call__(self, done: int, total: int, postfix: str = "") -> None:
        if not self.enabled:
            return
        if self.tty:
            if self._bar is None or self._bar.total != total:
                self.close()
                self._bar = tqdm(total=total, desc=self.label, unit=self.unit, file=self.stream,
                                 unit_scale=total >= 10_000, dynamic_ncols=True, leave=True)
            if postfix:
                self._bar.set_postfix_str(postfix, refresh=False)
            self._bar.update(done - self._bar.n)
            return
        now = time.perf_counter()
        tenth = 10 * done // max(total, 1)
        if tenth == self._tenth and now - self._last < LOG_INTERVAL:
            return
        self._tenth, self._last = tenth, now
        line = tqdm.format_meter(done, total, now - self.start, prefix=self.label, unit=self.unit,
                                 unit_scale=total >= 10_000, ncols=0, postfix=postfix or None)
        self.stream.write(line + "\n")
        self.stream.flush()

    def sweep(self, p) -> None:
        """The callback of a design sweep (a SweepProgress)."""
        self(p.done, p.total, f"{p.failed} failed")

    def close(self) -> None:
        """Finish the bar (its last state stays on the terminal)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
