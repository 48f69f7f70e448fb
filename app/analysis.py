"""Evaluating a snapshot off the GUI thread: build the model, generate the trajectory, run the
engine, and collect what went wrong as `Problem`s naming the module and parameter at fault.

`analyse()` is plain Python (no Qt); `AnalysisService` runs it in a thread pool: debounced
previews (about 1,000 samples, re-run after every edit) and full runs with progress and cancel.
"""
from __future__ import annotations

import threading
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np
from PySide6.QtCore import QObject, QRunnable, QThreadPool, QTimer, Signal

from mbmap.engine.errors import MBMAPError
from mbmap.engine.evaluate import Result, iter_evaluate, joint_units, labels, result_shapes
from mbmap.projects.h5results import check_result_chunk, layout

from . import bridge
from .messages import display_message

@dataclass(frozen=True)
class Problem:
    """One message for the problems panel. severity 'error' | 'warning'; stage 'model',
    'trajectory', 'evaluation'; module: 0-based module index or None; parameter or None."""

    severity: str
    stage: str
    message: str
    module: int | None = None
    parameter: str | None = None
    time: float | None = None

    @classmethod
    def from_error(cls, severity, stage, exc, prefix: str = ""):
        """A Problem of an exception or warning: its message in display units, and the module,
        parameter and sample time it carries as attributes (engine.errors.FACTS)."""
        return cls(severity, stage, prefix + display_message(exc), getattr(exc, "module", None),
                   getattr(exc, "parameter", None), getattr(exc, "time", None))


@dataclass
class Outcome:
    """What one analysis produced. `result` is None when it failed or was cancelled."""

    snapshot: object
    preview: bool
    model: object = None
    trajectory: object = None
    result: Result | None = None
    problems: list = field(default_factory=list)
    cancelled: bool = False
    seconds: float = 0.0
    generation: int = 0
    computed: bool = True      # False: a result computed earlier (stored), not timed here

    @property
    def ok(self) -> bool:
        return self.result is not None


def stored_outcome(snapshot, result) -> Outcome:
    """An Outcome for a result computed earlier (a full run, or one stored in the project)."""
    out = Outcome(snapshot, False, result=result, computed=False)
    try:
        out.model = snapshot.robot.build()
    except MBMAPError as exc:
        out.result = None
        out.problems.append(Problem.from_error("error", "model", exc))
    return out


class Cancelled(Exception):
    pass


def analyse(snapshot, *, preview=True, progress=None, cancel=None, chunk=None) -> Outcome:
    """Evaluate `snapshot`'s robot along its current trajectory (subsampled when `preview`).
    progress(fraction) is called after each chunk; cancel() returning True stops the run."""
    t0 = time.perf_counter()
    out = Outcome(snapshot, preview)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            _run(out, snapshot, preview, progress, cancel, chunk)
        except Cancelled:
            out.cancelled, out.result = True, None
    for w in caught:
        out.problems.append(Problem.from_error("warning", "model", w.message))
    out.seconds = time.perf_counter() - t0
    return out


def _run(out, snapshot, preview, progress, cancel, chunk):
    try:
        model = snapshot.robot.build()
    except MBMAPError as exc:
        out.problems.append(Problem.from_error("error", "model", exc))
        return
    out.model = model
    try:
        traj = snapshot.trajectory.generate(model)
    except (MBMAPError, KeyError, TypeError, ValueError) as exc:
        out.problems.append(Problem.from_error("error", "trajectory", exc,
                                               f"trajectory '{snapshot.current}': "))
        return
    if traj.n_joints != model.n_active:
        out.problems.append(Problem("error", "trajectory",
                                    f"trajectory '{snapshot.current}' moves {traj.n_joints} joints "
                                    f"but the robot has {model.n_active} active joints"))
        return
    idx = bridge.preview_indices(traj.n_samples) if preview else None
    # the trajectory's sampled base motion, else the robot's, passed in explicitly
    own = getattr(snapshot.trajectory, "base_motion", lambda: None)()
    base = bridge.base_motion_at(own or getattr(snapshot.robot, "base_motion", None),
                                 traj.n_samples, idx)
    if idx is not None:
        traj = bridge.preview(traj)
    out.trajectory = traj
    chunk = chunk or (2048 if preview else None)     # a preview is one vectorised chunk
    out.result = evaluate_with_progress(replace(model, base_motion=None), traj, base, progress,
                                        cancel, chunk, out.problems)


def evaluate_with_progress(model, traj, base=None, progress=None, cancel=None, chunk=None,
                           problems=None):
    """engine.evaluate.evaluate, chunk by chunk, reporting progress and honouring cancel."""
    n = traj.n_samples
    chunk = chunk or max(256, min(2048, n // 20 or 1))
    shapes = result_shapes(model)
    arrays = {k: np.empty((n, *s)) for k, s in shapes.items()}
    fields = layout(model)
    try:
        for sl, part in iter_evaluate(model, traj.t, traj.q, traj.qd, traj.qdd, base, chunk=chunk):
            check_result_chunk(fields, part, sl)     # never a NaN on screen without a word
            for k, v in part.items():
                arrays[k][sl] = v
            if progress is not None:
                progress(sl.stop / n)
            if cancel is not None and cancel():
                raise Cancelled
    except MBMAPError as exc:
        if problems is not None:
            problems.append(Problem.from_error("error", "evaluation", exc))
        return None
    return Result(arrays, joint_units(model), labels(model))


class _Signals(QObject):
    progress = Signal(float)
    done = Signal(object)


class _Job(QRunnable):
    def __init__(self, snapshot, preview, generation, cancel_event, chunk=None):
        super().__init__()
        self.snapshot, self.preview, self.generation = snapshot, preview, generation
        self.cancel_event, self.chunk = cancel_event, chunk
        self.signals = _Signals()
        self.setAutoDelete(False)

    def run(self):
        try:
            out = analyse(self.snapshot, preview=self.preview, progress=self.signals.progress.emit,
                          cancel=self.cancel_event.is_set, chunk=self.chunk)
        except Exception as exc:  # an internal failure: report it, never kill the thread
            out = Outcome(self.snapshot, self.preview,
                          problems=[Problem("error", "evaluation", f"internal error: {exc!r}")])
        out.generation = self.generation
        self.signals.done.emit(out)


class AnalysisService(QObject):
    """Runs analyses in worker threads.

    `request_preview(snapshot)`: debounced (`debounce_ms`); a newer request supersedes an older
    one, so only the latest snapshot's preview is reported. `run(snapshot)`: a full run with
    `progress(percent)` and `cancel()`. Signals: `previewReady(Outcome)`, `runStarted()`,
    `progress(int)`, `runFinished(Outcome)` (also when cancelled: Outcome.cancelled).
    """

    previewReady = Signal(object)
    runStarted = Signal()
    progress = Signal(int)
    runFinished = Signal(object)

    def __init__(self, parent=None, debounce_ms: int = 15):
        super().__init__(parent)
        self.pool = QThreadPool(self)
        self.pool.setMaxThreadCount(2)
        self._timer = QTimer(self, singleShot=True, interval=debounce_ms)
        self._timer.timeout.connect(self._start_preview)
        self._pending = None
        self._preview_job = None
        self._generation = 0
        self._run_job = None
        self._run_cancel = threading.Event()

    # previews
    def request_preview(self, snapshot) -> None:
        self._pending = snapshot
        self._generation += 1
        self._timer.start()

    def _start_preview(self):
        if self._preview_job is not None or self._pending is None:
            return          # started again when the running one reports
        snapshot, self._pending = self._pending, None
        job = _Job(snapshot, True, self._generation, threading.Event())
        job.signals.done.connect(self._preview_done)
        self._preview_job = job
        self.pool.start(job)

    def _preview_done(self, out):
        self._preview_job = None
        if self._pending is not None:
            self._start_preview()
        elif out.generation == self._generation:
            self.previewReady.emit(out)

    @property
    def busy(self) -> bool:
        return (self._preview_job is not None or self._pending is not None
                or self._run_job is not None)

    # full runs
    @property
    def running(self) -> bool:
        return self._run_job is not None

    def run(self, snapshot, chunk=None) -> bool:
        """Start a full run (False if one is already running)."""
        if self._run_job is not None:
            return False
        self._run_cancel = threading.Event()
        job = _Job(snapshot, False, 0, self._run_cancel, chunk)
        job.signals.progress.connect(lambda f: self.progress.emit(int(round(100 * f))))
        job.signals.done.connect(self._run_done)
        self._run_job = job
        self.runStarted.emit()
        self.pool.start(job)
        return True

    def cancel(self) -> None:
        self._run_cancel.set()

    def _run_done(self, out):
        self._run_job = None
        self.runFinished.emit(out)

    def wait(self, msecs: int = 10000) -> bool:
        """Block until every job is done (for shutdown and tests)."""
        self._timer.stop()
        return self.pool.waitForDone(msecs)
