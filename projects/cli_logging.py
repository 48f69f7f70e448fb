"""What the command line shows besides its output: Python `logging` records of the `mbmap`
logger (runs, file I/O, sweeps) on standard error — warnings and errors by default, progress
notes with --verbose, everything with --debug — and warnings aggregated: each distinct warning
is shown once, and when it came again the end of the command says how often."""
from __future__ import annotations

import logging
import sys
import warnings
from collections import Counter
from contextlib import contextmanager

LOGGER = "mbmap"


def one_line(text) -> str:
    return " ".join(str(text).split())


class _Lowercase(logging.Formatter):
    def format(self, record):
        record = logging.makeLogRecord(record.__dict__)
        record.levelname = record.levelname.lower()
        return super().format(record)


class _StderrHandler(logging.StreamHandler):
    def __init__(self):
        super().__init__()
        self.setFormatter(_Lowercase("mbmap: %(levelname)s: %(message)s"))

    @property
    def stream(self):              # the current sys.stderr (captured in tests)
        return sys.stderr

    @stream.setter
    def stream(self, value):
        pass


@contextmanager
def command_output(level: int = logging.WARNING):
    """For one command: the `mbmap` logger's records at `level` and above on stderr, and
    each distinct warning shown once (with a count of repeats at the end)."""
    logger = logging.getLogger(LOGGER)
    handler = _StderrHandler()
    old_level, old_propagate = logger.level, logger.propagate
    logger.addHandler(handler)
    logger.setLevel(level)
    logger.propagate = False
    seen: Counter = Counter()

    def show(message, category, filename, lineno, file=None, line=None):
        text = one_line(message)
        seen[text] += 1
        if seen[text] == 1:
            print(f"mbmap: warning: {text}", file=sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            warnings.showwarning = show
            yield
    finally:
        for text, count in seen.items():
            if count > 1:
                print(f"mbmap: warning: (repeated {count - 1} more time{'s' if count > 2 else ''}) "
                      f"{text[:60]}{'...' if len(text) > 60 else ''}", file=sys.stderr)
        logger.removeHandler(handler)
        logger.setLevel(old_level)
        logger.propagate = old_propagate
