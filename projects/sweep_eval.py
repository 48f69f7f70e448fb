"""Evaluating sweep candidates: one candidate's figures, and the batch function Dask workers run.

A worker gets only the definition's canonical JSON text (robot and task inline) and a list of
candidate numbers; it rebuilds every candidate from its number and returns one plain record per
candidate (JSON-able), so nothing but text and numbers travels between processes:

    {"index": i, "status": "ok" | "over_limit" | "failed", "reason": "...",
     "figures": {name: value}, "peak_effort": [per actuator, N m or N], "seconds": s}

A candidate that fails (does not assemble, leaves its joint limits, cannot reach a tool point)
is recorded with the error's message; one whose peaks exceed the definition's effort or speed
limits is "over_limit", with the joints and times named, and keeps its figures.
"""
from __future__ import annotations

import time
import warnings
from functools import lru_cache

import numpy as np

from mbmap.engine.errors import MBMAPError
from mbmap.engine.evaluate import evaluate
from mbmap.engine.measures import reach
from mbmap.engine.rotations import euler_xyz
from mbmap.engine.sizing import trajectory_sizing

from .compare import ToolTask, follow_tool_task
from .sweep_spec import SweepDefinition, parse


def _combine(per_trajectory: list[dict]) -> dict:
    """Sizing figures over several trajectories: peaks are the largest, RMS over all samples,
    energies summed. Each item: (figures, n_samples)."""
    first, _ = per_trajectory[0]
    if len(per_trajectory) == 1:
        return first
    n = np.array([k for _, k in per_trajectory], float)
    out = {}
    for key in first:
        if key.startswith("peak_") and not key.endswith("_time"):
            out[key] = np.max([f[key] for f, _ in per_trajectory], axis=0)
    for key in ("rms_effort", "rms_power"):
        sq = sum(k * f[key] ** 2 for (f, _), k in zip(per_trajectory, n))
        out[key] = np.sqrt(sq / n.sum())
    for key in ("energy_drawn", "energy_net"):
        out[key] = sum(f[key] for f, _ in per_trajectory)
    out["flags"] = [fl for f, _ in per_trajectory for fl in f["flags"]]
    return out


def _task_trajectories(defn: SweepDefinition, model, label) -> dict:
    """name -> engine Trajectory of every part of the task, on this candidate."""
    out = {}
    for task in defn.tasks:
        if task.tool_points is not None:
            R = None if task.tool_euler is None else np.array([euler_xyz(e) for e in task.tool_euler])
            out[task.tool_name] = follow_tool_task(model, ToolTask(task.tool_points, R, task.duration,
                                                          task.rate), f"{label} ({task.tool_name})")
            continue
        for name, spec in task.trajectories.items():
            if spec.n_joints != model.n_active:
                raise MBMAPError(f"trajectory {name!r} has {spec.n_joints} joints but the "
                                 f"candidate has {model.n_active} active joints")
            try:
                out[name] = spec.generate(model, name)
            except MBMAPError as exc:
                raise type(exc)(f"trajectory {name!r}: {exc}") from None
    return out


def _limits_reason(flags) -> str:
    return "; ".join(f"joint {f['joint'] + 1} {f['kind']} {f['peak']:.4g} > limit {f['limit']:.4g} "
                     f"at t = {f['time']:.4g} s" for f in flags)


def evaluate_candidate(defn: SweepDefinition, index: int) -> dict:
    """The record of candidate `index` (see the module docstring); never raises for a
    candidate's own failure."""
    t0 = time.perf_counter()
    record = {"index": int(index), "status": "ok", "reason": "", "figures": {}, "peak_effort": []}
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            record.update(_figures(defn, index))
        notes = sorted({str(w.message) for w in caught})
        if notes and record["status"] == "ok":
            record["reason"] = "warning: " + "; ".join(notes)
    except MBMAPError as exc:
        record.update(status="failed", reason=str(exc), figures={}, peak_effort=[])
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        record.update(status="failed", reason=f"numerical failure ({type(exc).__name__}: {exc})",
                      figures={}, peak_effort=[])
    record["seconds"] = time.perf_counter() - t0
    return record


def _figures(defn: SweepDefinition, index: int) -> dict:
    cand = defn.candidate(index)
    robot = cand.robot
    model = robot.build()
    for key in ("effort_limits", "speed_limits"):
        lim = getattr(defn, key)
        if lim is not None and len(lim) != model.n_active:
            raise MBMAPError(f"{key} has {len(lim)} values but the candidate has "
                             f"{model.n_active} active joints")
    trajs = _task_trajectories(defn, model, f"#{index}")
    per, manip = [], []
    for traj in trajs.values():
        fig = trajectory_sizing(model, traj.t, traj.q, traj.qd, traj.qdd,
                                effort_limits=defn.effort_limits, speed_limits=defn.speed_limits,
                                manipulability="min_manipulability" in defn.figures)
        per.append((fig, traj.n_samples))
        manip.append(fig.get("min_manipulability"))
    fig = _combine(per)
    values = {}
    for name in defn.figures:
        if name == "reach":
            values[name] = reach(model, defn.reach_samples)
        elif name == "mass":
            values[name] = float(np.sum(model.mass))
        elif name == "min_manipulability":
            values[name] = float(min(manip))
        elif name == "energy_drawn":
            values[name] = float(np.sum(fig[name]))
        else:
            v = fig.get(name, np.zeros(0))
            values[name] = float(np.max(v)) if np.size(v) else 0.0
    bad = [k for k, v in values.items() if not np.isfinite(v)]
    if bad or not np.all(np.isfinite(fig["peak_effort"])):
        raise MBMAPError(f"figures {', '.join(bad) or 'peak_effort'} are not finite numbers")
    out = {"figures": values, "peak_effort": [float(x) for x in fig["peak_effort"]]}
    if fig["flags"]:
        out.update(status="over_limit", reason=_limits_reason(fig["flags"]))
    return out


def full_results(defn: SweepDefinition, index: int):
    """(robot, {trajectory name: engine Result}, model) of candidate `index`: every array of
    every task trajectory, for the best candidates a sweep keeps."""
    robot = defn.candidate(index).robot
    model = robot.build()
    trajs = _task_trajectories(defn, model, f"#{index}")
    return robot, {n: evaluate(model, t.t, t.q, t.qd, t.qdd) for n, t in trajs.items()}, model


@lru_cache(maxsize=4)
def _definition(text: str) -> SweepDefinition:
    return parse(text, None, source="sweep definition")


def evaluate_batch(definition_text: str, indices) -> list[dict]:
    """Records of candidates `indices` of the definition (its canonical JSON text). This is
    the function a Dask task runs; the parsed definition is cached per worker process."""
    defn = _definition(definition_text)
    return [evaluate_candidate(defn, int(i)) for i in indices]
