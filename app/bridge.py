"""The app's one door to the projects layer and the module library's preset files.

Trajectory specifications, project files (HDF5), stored results, CSV import/export and module
presets are all read and written by `projects` / `module_library.presets`; the app never
touches a file format itself. This module adapts their functions to what the window needs
(previews, in-memory results of this session, results-only exports).
"""
from __future__ import annotations

import dataclasses
import functools
import os
import tempfile

import numpy as np

from mbmap.engine import trajectory as traj_lib
from mbmap.engine.base_motion import FIELDS as BASE_FIELDS
from mbmap.engine.errors import MBMAPError, ProjectFileError
from mbmap.module_library import presets as _presets
from mbmap.projects import csv_io, h5file
from mbmap.projects.project import Project, check_name, default_trajectory_spec, fingerprint
from mbmap.projects.trajectory_spec import KINDS as _KINDS
from mbmap.projects.trajectory_spec import TrajectorySpec

PREVIEW_SAMPLES = 1000
KINDS = tuple(_KINDS)
DEFAULT_NAME = "default"      # the trajectory a new project starts with (Project.new)


def available(feature: str) -> bool:
    """Every feature the window offers is provided by the projects layer."""
    return True


# --- trajectory specifications ------------------------------------------------------------

def make_spec(kind: str, params: dict, *, rate=None, n_samples=None):
    """A TrajectorySpec; "samples" takes no sampling, the others a rate (default 500 Hz) or
    a number of samples."""
    if kind == "samples":
        return TrajectorySpec(kind, dict(params))
    if rate is None and n_samples is None:
        rate = 500.0
    if rate is not None:
        return TrajectorySpec(kind, dict(params), rate=float(rate))
    return TrajectorySpec(kind, dict(params), n_samples=int(n_samples))


def spec_with(spec, **changes):
    """A copy of `spec` with fields replaced (validated again: TrajectoryError if wrong)."""
    if changes.get("kind", spec.kind) == "samples":
        changes.update(rate=None, n_samples=None)
    return dataclasses.replace(spec, **changes)


def default_spec(model):
    return default_trajectory_spec(model)


@functools.lru_cache(maxsize=64)
def trajectory_facts(spec) -> tuple[float, int] | None:
    """(duration [s], number of samples) of a full run of `spec`, or None when it does not
    generate."""
    try:
        t = generate_unchecked(spec).t
    except (MBMAPError, KeyError, TypeError, ValueError):
        return None
    return float(t[-1] - t[0]) if len(t) else 0.0, len(t)


def preview_indices(n_samples: int, n: int = PREVIEW_SAMPLES) -> np.ndarray | None:
    """Indices of at most about `n` of `n_samples` samples (every k-th and the last), or None
    when the trajectory is short enough to preview whole."""
    if n_samples <= int(1.5 * n):
        return None
    return np.unique(np.r_[np.arange(0, n_samples, n_samples // n), n_samples - 1])


def preview(trajectory, n: int = PREVIEW_SAMPLES):
    """At most about `n` samples of `trajectory`."""
    idx = preview_indices(trajectory.n_samples, n)
    if idx is None:
        return trajectory
    return traj_lib.Trajectory(trajectory.t[idx], trajectory.q[idx], trajectory.qd[idx],
                               trajectory.qdd[idx], trajectory.name)


def base_motion_at(base_motion, n_samples: int, idx=None):
    """The robot's base motion for a run (None when the base is still); a sampled one is
    indexed by the preview's `idx`."""
    if base_motion is None or base_motion.is_still:
        return None
    sampled = [np.ndim(getattr(base_motion, k)) > 1 for k in BASE_FIELDS]
    if idx is None or not any(sampled):
        return base_motion      # the robot's own: the model carries it, no override
    parts = {}
    for k in BASE_FIELDS:
        arr = np.asarray(getattr(base_motion, k), dtype=float)
        parts[k] = arr if arr.shape == (3,) else arr[idx]
    return type(base_motion)(**parts)


def import_csv(path: str, joint_names=None):
    """A "samples" TrajectorySpec from a CSV file (projects.csv_io)."""
    return csv_io.import_trajectory_csv(path, joint_names)


# --- projects -----------------------------------------------------------------------------

def new_project(robot):
    return Project.new(robot)


def load_project(path: str):
    return h5file.load_project(path)


def stored_result(project, name: str):
    """The stored engine Result of trajectory `name` when it is current, else None."""
    if project.path and name in project.results and project.status(name) == "current":
        return h5file.read_result(project.path, name)
    return None


def stored_status(project, robot, name: str, spec) -> str:
    """Whether `project`'s stored result `name` was computed for `robot` and `spec`:
    'current', 'stale' or 'missing' (no such result, or no project file)."""
    if project is None or not project.path or name not in project.results:
        return "missing"
    try:
        fp = fingerprint(robot, spec)
    except MBMAPError:
        return "stale"
    return "current" if fp == project.results[name].fingerprint else "stale"


def read_stored(project, name: str):
    """The engine Result stored in `project`'s file under `name`."""
    return h5file.read_result(project.path, name)


def save(robot, trajectories: dict, source, path: str, results: dict) -> object:
    """Save robot + trajectories to `path`. `source`: the Project last loaded or saved (its
    stored results are carried over), or None. `results`: name -> engine Result computed for
    exactly these inputs. Returns the saved Project."""
    project = Project(robot, dict(trajectories),
                      dict(source.results) if source is not None else {},
                      source.path if source is not None else None,
                      source.stamp if source is not None else None)   # the lost-update guard
    project.results = {n: info for n, info in project.results.items() if n in trajectories}
    h5file.save_project(project, path, results=dict(results))
    return project


def export_csv(result, path: str) -> None:
    csv_io.write_result_csv(result, path)


def export_hdf5(robot, trajectory_name: str, spec, result, path: str) -> None:
    """A results-only HDF5 file (format "mbmap-results") of one in-memory result: written as a
    temporary project, then exported by projects.h5file.export_results."""
    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        project_path = os.path.join(tmp, "export.h5")
        h5file.save_project(Project(robot, {trajectory_name: spec}), project_path,
                            results={trajectory_name: result})
        h5file.export_results(project_path, path, [trajectory_name])


# --- module presets -----------------------------------------------------------------------

def save_preset(path: str, type_name: str, params: dict) -> None:
    _presets.save_preset(path, type_name, params)


def load_preset(path: str, type_name: str | None = None) -> tuple[str, dict]:
    return _presets.load_preset(path, type_name)


def describe_error(exc: Exception) -> str:
    """One line for a message box."""
    if isinstance(exc, OSError):
        return f"{getattr(exc, 'filename', '') or ''}: {exc.strerror or exc}".strip(": ")
    return str(exc)


__all__ = ["ProjectFileError", "TrajectorySpec", "KINDS", "make_spec", "spec_with",
           "default_spec", "check_name", "trajectory_facts", "preview", "preview_indices",
           "base_motion_at", "import_csv", "new_project", "load_project", "stored_result",
           "stored_status", "read_stored", "save", "export_csv", "export_hdf5", "save_preset",
           "load_preset", "generate_unchecked"]


def generate_unchecked(spec):
    """The spec's samples without the joint-limit check (for previews that show where a
    trajectory leaves its limits). The spec's params are the engine generator's arguments."""
    if spec.kind == "samples":
        return traj_lib.from_samples(**spec.params)
    sampling = {"rate": spec.rate} if spec.rate is not None else {"n_samples": spec.n_samples}
    return getattr(traj_lib, spec.kind)(**spec.params, **sampling)
