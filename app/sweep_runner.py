"""Running a stored design sweep off the GUI thread: `projects.sweep_run.run_sweep` in serial
mode (one process, no Dask) in a worker thread, with progress and cancel between batches.

The runner rewrites the project file (atomically, at checkpoints and at the end), so while it
runs the window must not save over that file (`SweepRunner.running`)."""
from __future__ import annotations

import threading
from dataclasses import dataclass

from PySide6.QtCore import QObject, QRunnable, QThreadPool, Signal

from mbmap.engine.errors import MBMAPError
from mbmap.projects.sweep_run import SweepSummary, run_sweep


@dataclass
class SweepRun:
    """How a run ended: `summary` (None when it failed before storing anything), `error`
    (its message, or "") and whether it was `cancelled`."""

    path: str
    name: str
    summary: SweepSummary | None
    error: str
    cancelled: bool


CHECKPOINT_SECONDS = 5.0   # the table in the file (and the dock) follows the run this often, or
                           # less often when rewriting the project takes long


class _Signals(QObject):
    progress = Signal(object)
    stored = Signal()
    done = Signal(object)


class _Job(QRunnable):
    def __init__(self, path, name, cancel_event):
        super().__init__()
        self.path, self.name, self.cancel_event = path, name, cancel_event
        self.signals = _Signals()
        self.setAutoDelete(False)

    def run(self):
        summary, error = None, ""
        try:
            summary = run_sweep(self.path, self.name, serial=True,
                                progress=self.signals.progress.emit, cancel=self.cancel_event.is_set,
                                checkpoint_seconds=CHECKPOINT_SECONDS,
                                on_checkpoint=self.signals.stored.emit)
        except (MBMAPError, OSError) as exc:
            error = str(exc)
        except Exception as exc:  # noqa: BLE001 - an internal failure, reported
            error = f"internal error: {exc!r}"
        self.signals.done.emit(SweepRun(self.path, self.name, summary, error,
                                        self.cancel_event.is_set()))


class SweepRunner(QObject):
    """`start(path, name)` runs the stored sweep `name` of the project file `path`; `cancel()`
    stops it after the batch being evaluated (its records are kept). Signals:
    `progress(SweepProgress)` after every batch, `stored()` when the table so far has been
    written to the file, `finished(SweepRun)`."""

    progress = Signal(object)
    stored = Signal()
    finished = Signal(object)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.pool = QThreadPool(self)
        self.pool.setMaxThreadCount(1)
        self._job = None
        self._cancel = threading.Event()

    @property
    def running(self) -> bool:
        return self._job is not None

    @property
    def name(self) -> str | None:
        """The name of the sweep running, or None."""
        return None if self._job is None else self._job.name

    @property
    def cancelling(self) -> bool:
        """True once cancel() has been asked of the running sweep."""
        return self._job is not None and self._cancel.is_set()

    def start(self, path: str, name: str) -> bool:
        """Start running sweep `name` of `path` (False if a sweep is already running)."""
        if self._job is not None:
            return False
        self._cancel = threading.Event()
        job = _Job(path, name, self._cancel)
        job.signals.progress.connect(self.progress)
        job.signals.stored.connect(self.stored)
        job.signals.done.connect(self._done)
        self._job = job
        self.pool.start(job)
        return True

    def cancel(self) -> None:
        self._cancel.set()

    def _done(self, run):
        self._job = None
        self.finished.emit(run)

    def wait(self, msecs: int = 30000) -> bool:
        """Block until the run has ended (for shutdown and tests)."""
        return self.pool.waitForDone(msecs)
