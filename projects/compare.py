"""Configuration comparison: one task evaluated on several candidate robots, with the sizing
figures side by side, so the designer sees which structure needs the smallest actuators.

A task is either a joint-space trajectory (the same TrajectorySpec on every candidate, which
then need the same number of active joints) or a set of tool points (and optionally tool
orientations) visited in order over a duration: each candidate reaches them by inverse
kinematics (closed loops respected), and a smooth joint-space spline through its solutions is
evaluated. Without either, the task is the tool path of the first candidate's default
trajectory, sampled at a few waypoints.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from mbmap.engine import trajectory as tr
from mbmap.engine.errors import MBMAPError
from mbmap.engine.evaluate import evaluate
from mbmap.engine.ik import inverse_kinematics
from mbmap.engine.measures import joint_ranges, tool_kinematics
from mbmap.engine.sizing import sizing_figures

from .atomic import atomic_path
from .trajectory_spec import default_trajectory_spec

FIGURES = [("peak_effort", "N m"), ("rms_effort", "N m"), ("peak_power", "W"),
           ("energy_drawn", "J"), ("peak_pin_force", "N"), ("peak_interface_force", "N"),
           ("peak_interface_moment", "N m")]


@dataclass(frozen=True)
class ToolTask:
    """Tool points (K, 3) [m] in W, optional rotations (K, 3, 3), visited over `duration` [s]
    and sampled at `rate` [Hz]."""

    points: np.ndarray
    rotations: np.ndarray | None = None
    duration: float = 2.0
    rate: float = 500.0


def default_task(spec, n_waypoints: int = 6) -> ToolTask:
    """The first candidate's default trajectory's tool path at a few waypoints."""
    model = spec.build()
    traj = default_trajectory_spec(model).generate(model)
    idx = np.linspace(0, traj.n_samples - 1, n_waypoints).astype(int)
    kin = tool_kinematics(model, traj.q[idx])
    return ToolTask(kin["position"], None, float(traj.t[-1]), 500.0)


def follow_tool_task(model, task: ToolTask, label: str) -> tr.Trajectory:
    """Joint waypoints by inverse kinematics (each from the previous one), then a spline."""
    lo, hi = joint_ranges(model)
    q = 0.5 * (lo + hi)
    waypoints = []
    for k, point in enumerate(task.points):
        R = None if task.rotations is None else task.rotations[k:k + 1]
        sol = inverse_kinematics(model, point[None], R, q, max_iter=300)
        if not sol.converged[0]:
            raise MBMAPError(f"candidate {label}: tool point {k + 1} {np.round(point, 4).tolist()} "
                             f"is out of reach (closest {sol.position_error[0]:.4g} m away)")
        q = sol.q[0]
        waypoints.append(q)
    times = np.linspace(0.0, task.duration, len(waypoints))
    return tr.spline(times, np.array(waypoints), rate=task.rate, name="tool task")


def evaluate_candidate(spec, label: str, task=None, *, effort_limits=None) -> dict:
    """Figures of one candidate: a row {label, robot, n_active, figure: max over actuators /
    cuts / modules, per_actuator_peak_effort (list), flags}."""
    model = spec.build()
    if isinstance(task, ToolTask):
        traj = follow_tool_task(model, task, label)
    else:
        if task.n_joints != model.n_active:
            raise MBMAPError(f"candidate {label}: the joint-space task has {task.n_joints} "
                             f"joints but the robot has {model.n_active} active joints")
        traj = task.generate(model, "task")
    res = evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
    figures = sizing_figures(res, effort_limits=effort_limits)
    row = {"label": label, "robot": spec.name, "n_active": model.n_active}
    for key, _ in FIGURES:
        values = figures[key]
        row[key] = float(np.max(values)) if np.size(values) else 0.0
    row["energy_drawn"] = float(np.sum(figures["energy_drawn"]))
    row["per_actuator_peak_effort"] = [float(x) for x in figures["peak_effort"]]
    row["flags"] = figures["flags"]
    return row


def compare(candidates, task=None, *, effort_limits=None, progress=None) -> list[dict]:
    """candidates: [(label, RobotSpec)]; task: a TrajectorySpec, a ToolTask or None (default).
    progress(done, total): called after each candidate."""
    if not candidates:
        raise MBMAPError("compare: give at least one candidate robot")
    if task is None:
        task = default_task(candidates[0][1])
    rows = []
    for label, spec in candidates:
        rows.append(evaluate_candidate(spec, label, task, effort_limits=effort_limits))
        if progress is not None:
            progress(len(rows), len(candidates))
    return rows


def table(rows) -> str:
    """The figures side by side, one column per candidate."""
    head = ["figure"] + [r["label"] for r in rows]
    lines = [["active joints"] + [str(r["n_active"]) for r in rows]]
    for key, unit in FIGURES:
        name = key.replace("_", " ") + (" (sum)" if key == "energy_drawn" else " (max)")
        lines.append([f"{name} [{unit}]"] + [f"{r[key]:.4g}" for r in rows])
    best = min(rows, key=lambda r: r["peak_effort"])
    widths = [max(len(x[i]) for x in [head] + lines) for i in range(len(head))]
    fmt = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths))  # noqa: E731
    out = [fmt(head), fmt(["-" * w for w in widths])] + [fmt(x) for x in lines]
    out.append(f"smallest peak actuator effort: {best['label']}")
    return "\n".join(out)


def write_csv(rows, path) -> None:
    """One row per candidate with every figure (atomic write)."""
    keys = ["label", "robot", "n_active"] + [k for k, _ in FIGURES] + ["per_actuator_peak_effort"]
    with atomic_path(path, "comparison") as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(keys)
            for r in rows:
                w.writerow([r[k] if k != "per_actuator_peak_effort"
                            else " ".join(f"{x:.6g}" for x in r[k]) for k in keys])


def read_tool_points(path) -> ToolTask:
    """Tool points from a CSV with columns x, y, z [m] (a header row is skipped)."""
    rows = []
    with open(path, newline="", encoding="utf-8") as f:
        for k, rec in enumerate(csv.reader(f)):
            if not rec or rec[0].strip().startswith("#"):
                continue
            try:
                rows.append([float(x) for x in rec[:3]])
            except ValueError:
                if k == 0:
                    continue
                raise MBMAPError(f"{path}: line {k + 1}: expected three numbers x, y, z") from None
    if len(rows) < 2:
        raise MBMAPError(f"{path}: a tool task needs at least two points")
    pts = np.array(rows)
    if not np.all(np.isfinite(pts)):
        raise MBMAPError(f"{path}: tool points must be finite numbers")
    return ToolTask(pts)
