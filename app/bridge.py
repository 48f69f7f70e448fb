"""The app's one door to the projects layer, with stand-ins where it is not there yet.

The projects layer (HDF5 project files, JSON, runner) is written alongside the app. Everything
the app needs from it goes through this module: when a name exists in `projects` it is used,
otherwise a minimal stand-in keeps the app working (projects in memory; saving, opening and
exporting report that they are unavailable). `available(feature)` tells the window which
actions to enable.
"""
from __future__ import annotations

import dataclasses
import importlib
import math
from dataclasses import dataclass, field

import numpy as np

from engine import trajectory as traj_lib
from engine.errors import ProjectFileError, TrajectoryError


def _attr(module: str, name: str):
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        return None


_project_cls = _attr("projects.project", "Project")
_spec_cls = _attr("projects.project", "TrajectorySpec")
_default_spec = _attr("projects.project", "default_trajectory_spec")
_save = _attr("projects.h5file", "save_project")
_load = _attr("projects.h5file", "load_project")
_read_result = _attr("projects.h5file", "read_result")
_export_csv = _attr("projects.export", "export_csv")
_export_h5 = _attr("projects.export", "export_hdf5")

PREVIEW_SAMPLES = 1000


def available(feature: str) -> bool:
    """'save', 'open', 'export_csv', 'export_hdf5', 'project', 'trajectory_spec'."""
    return {"save": _save, "open": _load, "export_csv": _export_csv, "export_hdf5": _export_h5,
            "project": _project_cls, "trajectory_spec": _spec_cls}.get(feature) is not None


# --- trajectory specifications ------------------------------------------------------------

@dataclass(frozen=True)
class _StandInTrajectorySpec:
    """Stand-in for projects.project.TrajectorySpec: a generator kind and its arguments, as
    named by the engine.trajectory functions (angles rad, lengths m, time s)."""

    kind: str
    params: dict = field(default_factory=dict)
    rate: float | None = None
    n_samples: int | None = None

    def generate(self, model=None):
        p = {k: (np.asarray(v, dtype=float) if isinstance(v, (list, tuple)) else v)
             for k, v in self.params.items()}
        when = {"rate": self.rate} if self.rate is not None else {"n_samples": self.n_samples}
        if self.kind == "quintic":
            return traj_lib.quintic(p["q0"], p["q1"], p["duration"], **when)
        if self.kind == "trapezoidal":
            return traj_lib.trapezoidal(p["q0"], p["q1"], p["v_max"], p["a_max"], **when)
        if self.kind == "spline":
            return traj_lib.spline(p["times"], p["waypoints"], **when)
        if self.kind == "sinusoid":
            return traj_lib.sinusoid(p["q0"], p["amplitude"], p["frequency"], p["duration"],
                                     phase=p.get("phase", 0.0), **when)
        if self.kind == "samples":
            return traj_lib.from_samples(p["t"], p["q"])
        raise TrajectoryError(f"unknown trajectory kind '{self.kind}'")


TrajectorySpec = _spec_cls or _StandInTrajectorySpec
KINDS = ("quintic", "trapezoidal", "spline", "sinusoid", "samples")


def make_spec(kind: str, params: dict, *, rate=None, n_samples=None):
    """A trajectory specification of the projects layer (or the stand-in)."""
    if rate is None and n_samples is None:
        rate = 500.0
    if rate is not None:
        return TrajectorySpec(kind, dict(params), rate=float(rate))
    return TrajectorySpec(kind, dict(params), n_samples=int(n_samples))


def spec_with(spec, **changes):
    """A copy of `spec` with fields replaced (specs are immutable dataclasses)."""
    return dataclasses.replace(spec, **changes)


def default_spec(model):
    """The projects layer's default trajectory for `model`, or a quintic move of every active
    joint from 0 (clipped into its limits) a little way towards its upper limit in 2 s."""
    if _default_spec is not None:
        return _default_spec(model)
    n = model.n_active
    lo, up = np.asarray(model.coord_lower[:n]), np.asarray(model.coord_upper[:n])
    q0 = np.clip(np.zeros(n), lo, up)
    q1 = q0 + np.minimum(0.4 * (up - q0), math.radians(45.0))
    q1 = np.where(np.isfinite(q1), q1, q0 + math.radians(30.0))
    return make_spec("quintic", {"q0": q0.tolist(), "q1": q1.tolist(), "duration": 2.0},
                     rate=500.0)


def preview(trajectory, n: int = PREVIEW_SAMPLES):
    """At most about `n` samples of `trajectory` (every k-th, the last one kept)."""
    if trajectory.n_samples <= int(1.5 * n):
        return trajectory
    idx = np.unique(np.r_[np.arange(0, trajectory.n_samples, trajectory.n_samples // n),
                          trajectory.n_samples - 1])
    return traj_lib.Trajectory(trajectory.t[idx], trajectory.q[idx], trajectory.qd[idx],
                               trajectory.qdd[idx], trajectory.name)


# --- projects -----------------------------------------------------------------------------

@dataclass
class _StandInProject:
    """Stand-in for projects.project.Project (in memory only)."""

    robot: object
    trajectories: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)
    path: str | None = None

    @classmethod
    def new(cls, robot):
        return cls(robot=robot, trajectories={"main": default_spec(robot.build())})


Project = _project_cls or _StandInProject


def new_project(robot):
    """A project holding `robot` and its default trajectory."""
    project = Project.new(robot)
    if not project.trajectories:
        project.trajectories["main"] = default_spec(robot.build())
    return project


def save_project(project, path: str) -> None:
    if _save is None:
        raise ProjectFileError(f"{path}: saving needs the projects layer (projects.h5file), "
                               "which is not installed yet")
    _save(project, path)


def load_project(path: str):
    if _load is None:
        raise ProjectFileError(f"{path}: opening needs the projects layer (projects.h5file), "
                               "which is not installed yet")
    return _load(path)


def export_results(result, path: str, kind: str) -> None:
    """Write `result` (engine Result) to CSV or HDF5 through the projects layer."""
    fn = _export_csv if kind == "csv" else _export_h5
    if fn is None:
        raise ProjectFileError(f"{path}: exporting {kind.upper()} needs projects.export, "
                               "which is not installed yet")
    fn(result, path)
