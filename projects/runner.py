"""The headless runner: compute one or every trajectory of a project file into that file.

For each trajectory it builds the model, generates the trajectory (joint limits checked), and
streams `engine.evaluate.iter_evaluate` chunk by chunk into a new temporary copy of the project
(datasets created at full size, each chunk written as it comes), which atomically replaces the
file at the end. Memory: the trajectory's t, q, qd, qdd (8 (1 + 3 n_active) bytes a sample, about
2.7 times that briefly while engine.trajectory generates it) plus one chunk of results; the
results themselves (about 300 numbers a sample) never sit in memory. Measured: 1,000,000
samples of the T3-776-like arm, 55 s, 0.5 GB peak RSS, 1.45 GB file.
A failed or cancelled run leaves the file exactly as it was.
"""
from __future__ import annotations

import logging
import os
import time

from mbmap.engine.dynamics import DEFAULT_CHUNK
from mbmap.engine.errors import MBMAPError, ProjectFileError
from mbmap.engine.evaluate import iter_evaluate

from .h5file import load_project, rewrite
from .h5results import ResultWriter


log = logging.getLogger(__name__)


class _Cancelled(Exception):
    pass


def run_project(project_path, names=None, progress=None, cancel=None, *, jacobian=False,
                chunk=DEFAULT_CHUNK, notes=None) -> dict | None:
    """Compute the trajectories `names` (default: all) of the project file `project_path`.

    progress(done, total): called after every chunk, in samples summed over all trajectories.
    cancel() -> bool: polled between chunks; True abandons the run (the file is left as it was)
    and the call returns None. Otherwise returns name -> ResultInfo of the new results.
    notes: name -> text stored with that result (its "note" attribute).
    Errors: ProjectFileError (file), ModelError/AssemblyError (robot, loop closure, naming the
    module and sample time), TrajectoryError (limits, naming the joint and time); every error
    is prefixed with the project file's path.
    """
    path = os.fspath(project_path)
    project = load_project(path)
    names = list(project.trajectories) if names is None else list(names)
    if not names:
        raise ProjectFileError(f"{path}: the project has no trajectories to run")
    for n in names:
        if n not in project.trajectories:
            raise ProjectFileError(project.missing_message(n))
    try:
        model = project.robot.build()
        trajs = {}
        for n in names:                       # generate and check every one before writing
            try:
                trajs[n] = project.trajectories[n].generate(model, n)
            except MBMAPError as exc:
                raise type(exc)(f"trajectory {n!r}: {exc}") from None
    except ProjectFileError:
        raise
    except MBMAPError as exc:
        raise type(exc)(f"{path}: {exc}") from None
    total = sum(t.n_samples for t in trajs.values())
    done = 0
    infos = {}
    keep = [n for n in project.results if n not in names]
    try:
        with rewrite(project, path, keep=keep, source=path) as f:
            for n in names:
                traj = trajs.pop(n)           # drop each trajectory once written
                log.info("%s: computing trajectory %r (%d samples)", path, n, traj.n_samples)
                t0 = time.perf_counter()
                w = ResultWriter.for_model(f["results"], n, model, traj.n_samples,
                                           fingerprint=project.fingerprint(n), jacobian=jacobian)
                moving = project.trajectories[n].model_for(model)   # its sampled base motion
                try:
                    for sl, arrays in iter_evaluate(moving, traj.t, traj.q, traj.qd, traj.qdd,
                                                    chunk=chunk, jacobian=jacobian):
                        w.write(sl, arrays)
                        done += sl.stop - sl.start
                        if progress is not None:
                            progress(done, total)
                        if cancel is not None and cancel():
                            raise _Cancelled
                except ProjectFileError:
                    raise
                except MBMAPError as exc:
                    raise type(exc)(f"{path}: trajectory {n!r}: {exc}") from None
                infos[n] = w.finish(time.perf_counter() - t0, (notes or {}).get(n, ""))
                log.info("%s: trajectory %r done in %.2f s", path, n, infos[n].seconds)
                del traj
    except _Cancelled:
        log.info("%s: run cancelled; the file is unchanged", path)
        return None
    return infos


def run_trajectory(project_path, name, progress=None, cancel=None, *, jacobian=False,
                   note: str = ""):
    """Compute trajectory `name` of the project file (see run_project); returns its ResultInfo,
    or None when cancelled."""
    out = run_project(project_path, [name], progress, cancel, jacobian=jacobian,
                      notes={name: note} if note else None)
    return None if out is None else out[name]


def check_assembly(model, spec, n_check: int = 51) -> None:
    """Evaluate `n_check` evenly spaced samples of the trajectory `spec` on `model`: raises
    AssemblyError (naming the module and sample time) if a closed loop cannot close there,
    TrajectoryError if the trajectory leaves the joint limits. Cheap: a quick check for `new`."""
    import numpy as np
    traj = spec.generate(model)
    idx = np.unique(np.linspace(0, traj.n_samples - 1, min(n_check, traj.n_samples)).astype(int))
    for _ in iter_evaluate(model, traj.t[idx], traj.q[idx], traj.qd[idx], traj.qdd[idx]):
        pass
