"""Command-line output conventions: `-` as an output file means standard output, and a
closed pipe (`mbmap modules | head -1`) ends the command silently."""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from contextlib import contextmanager

from .safe_text import printable

STDOUT = "-"
# exit codes of every command (docs/cli.md)
EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT, EXIT_NO_GUI, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_USAGE = 64                    # sysexits.h EX_USAGE: the command line is malformed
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


def progress_bar(args, label: str, unit: str = "sample"):
    """The progress(done, total) callback of a command (projects.progress), silent with -q."""
    from .progress import Progress
    return Progress(label, unit, enabled=not getattr(args, "quiet", False))


def say(args, text: str) -> None:
    """A progress or success message: on stdout, or on stderr when stdout carries a file;
    control characters escaped; nothing with -q."""
    if not getattr(args, "quiet", False):
        stream = sys.stderr if getattr(args, "stdout_taken", False) else sys.stdout
        print(printable(text), file=stream)
