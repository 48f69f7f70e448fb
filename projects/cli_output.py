"""Command-line output conventions: `-` as an output file means standard output, and a
closed pipe (`mbmap modules | head -1`) ends the command silently."""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from contextlib import contextmanager

STDOUT = "-"
EXIT_BROKEN_PIPE = 141            # 128 + SIGPIPE, as a program the signal had ended


@contextmanager
def output_path(path, suffix: str = ""):
    """Yield where to write the output file `path`: `path` itself, or for "-" a temporary
    file (ending in `suffix`) whose bytes are copied to standard output when the block ends
    without error. Side files written beside it (e.g. a URDF's loops JSON) are dropped."""
    if os.fspath(path) != STDOUT:
        yield path
        return
    with tempfile.TemporaryDirectory(prefix="mbmap-") as folder:
        tmp = os.path.join(folder, "out" + suffix)
        yield tmp
        sys.stdout.flush()
        with open(tmp, "rb") as fh:
            shutil.copyfileobj(fh, sys.stdout.buffer)
        sys.stdout.buffer.flush()


def writes_to_stdout(*paths) -> bool:
    return any(p is not None and os.fspath(p) == STDOUT for p in paths)


def silence_closed_pipe() -> int:
    """After a BrokenPipeError: point stdout at /dev/null (so the interpreter's final flush
    stays quiet) and return the exit code."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return EXIT_BROKEN_PIPE
