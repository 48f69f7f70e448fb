"""A text description of a project file for `mbmap info`: robot, joints, trajectories,
results and whether each result is current or stale."""
from __future__ import annotations

import os

import numpy as np

from mbmap.engine.errors import MBMAPError
from mbmap.engine.evaluate import joint_units

from .h5file import load_project
from .project import Project
from .trajectory_spec import TrajectorySpec
from .version import MBMAP_VERSION


def _spec_line(spec: TrajectorySpec) -> str:
    p = spec.params
    if spec.kind == "samples":
        t = p["t"]
        given = "+".join(k for k in ("qd", "qdd") if k in p)
        return (f"samples, {t.shape[0]} samples over {t[-1] - t[0]:g} s"
                + (f" ({given} given)" if given else " (qd, qdd by differentiation)"))
    if spec.kind == "spline":
        dur = f"{p['times'][-1] - p['times'][0]:g} s, {len(p['times'])} waypoints"
    elif "duration" in p:
        dur = f"{p['duration']:g} s"
    else:
        dur = "duration from the limits"
    rate = f"at {spec.rate:g} Hz" if spec.rate is not None else f"{spec.n_samples} samples"
    return f"{spec.kind}, {dur}, {rate}"


def _joint_lines(project: Project):
    model = project.robot.build()
    units = joint_units(model)
    lo, up = model.coord_lower, model.coord_upper
    lines = [f"  active joints ({model.n_active}):"]
    for k, name in enumerate(model.active_names):
        u = units[k]
        f = (lambda x: f"{np.degrees(x):.1f}°") if u == "rad" else (lambda x: f"{x:g} m")
        lim = f"[{f(lo[k])}, {f(up[k])}]" if np.isfinite(lo[k]) and np.isfinite(up[k]) else "[unlimited]"
        lines.append(f"    {k + 1}. {name} {lim}")
    if model.n_passive:
        passive = ", ".join(model.coord_names[model.n_active:])
        lines.append(f"  passive joints ({model.n_passive}): {passive}")
    return lines


def _sizing_lines(path, name) -> list[str]:
    """Peak and RMS effort, peak power and energy per actuator of a stored result."""
    from . import h5sizing
    from .h5file import open_file
    with open_file(path) as f:
        group = f["results"][name]
        fig = h5sizing.read(group)
        joints = [x.decode() if isinstance(x, bytes) else str(x)
                  for x in np.atleast_1d(group.attrs.get("labels_active", []))]
        units = [x.decode() if isinstance(x, bytes) else str(x)
                 for x in np.atleast_1d(group.attrs.get("joint_units", []))]
    if fig is None:
        return []
    out = []
    for j, joint in enumerate(joints):
        u = "N" if j < len(units) and units[j] == "m" else "N m"
        out.append(f"    {joint}: peak {fig['peak_effort'][j]:.4g} {u} at t = "
                   f"{fig['peak_effort_time'][j]:.4g} s, RMS {fig['rms_effort'][j]:.4g} {u}, "
                   f"peak power {fig['peak_power'][j]:.4g} W, energy {fig['energy_drawn'][j]:.4g} J")
    if len(fig.get("peak_pin_force", [])):
        i = int(np.argmax(fig["peak_pin_force"]))
        out.append(f"    largest pin force {fig['peak_pin_force'][i]:.4g} N at t = "
                   f"{fig['peak_pin_force_time'][i]:.4g} s")
    if np.any(fig.get("peak_pin_moment", [])):
        i = int(np.argmax(fig["peak_pin_moment"]))
        out.append(f"    largest axis-cut moment {fig['peak_pin_moment'][i]:.4g} N m at t = "
                   f"{fig['peak_pin_moment_time'][i]:.4g} s")
    return out


def describe(path) -> tuple[str, MBMAPError | None]:
    """(text, problem): problem is the MBMAPError of a robot that does not build, else None."""
    path = os.fspath(path)
    project = load_project(path)
    r = project.robot
    lines = [f"{path}: MBMAP project",
             f"robot '{r.name}': {len(r.modules)} module(s): "
             + ", ".join(f"{k + 1} {m.type}" for k, m in enumerate(r.modules))]
    problem = None
    try:
        lines += _joint_lines(project)
    except MBMAPError as exc:
        problem = type(exc)(f"{path}: the robot does not build: {exc}")
        lines.append(f"  the robot does not build: {exc}")
    lines.append(f"trajectories ({len(project.trajectories)}):")
    for name, spec in project.trajectories.items():
        lines.append(f"  {name}: {_spec_line(spec)}")
    lines.append(f"results ({len(project.results)}):")
    for name, info in project.results.items():
        status = project.status(name)
        why = {"current": "current", "stale": "STALE (robot or trajectory changed since; re-run)",
               "orphan": "STALE (its trajectory was removed)"}[status]
        version = "" if info.mbmap_version == MBMAP_VERSION else f", computed by MBMAP {info.mbmap_version}"
        lines.append(f"  {name}: {info.n_samples} samples, {len(info.fields)} arrays, {why}"
                     f"{version}, {info.created}")
        lines += _sizing_lines(path, name)
    if not project.results:
        lines.append(f"  none (compute them with: mbmap run {path})")
    from .analysis_store import read_analyses
    analyses = read_analyses(path)
    if analyses:
        lines.append(f"analyses ({len(analyses)}):")
        for name, (attrs, current) in analyses.items():
            why = ("robot or trajectory changed since; re-run mbmap size" if name == "drive_selection"
                   else "robot changed since; re-run mbmap analyze")
            state = "current" if current else f"STALE ({why})"
            extra = f", capacity {attrs['mass']:.4g} kg" if "mass" in attrs else ""
            lines.append(f"  {name}: {state}{extra}")
    lines += _sweep_lines(path)
    return "\n".join(lines), problem


def _sweep_lines(path) -> list[str]:
    from .sweep_store import read_sweep, sweep_names
    names = sweep_names(path)
    if not names:
        return []
    lines = [f"sweeps ({len(names)}):"]
    for name in names:
        tab = read_sweep(path, name)
        state = "complete" if tab.complete else "INCOMPLETE (run mbmap sweep again to resume)"
        failed = int(np.sum(tab.status == "failed"))
        over = int(np.sum(tab.status == "over_limit"))
        lines.append(f"  {name}: {tab.n_evaluated}/{tab.n_candidates} candidates, {state}; "
                     f"{failed} failed, {over} over a limit, {tab.elapsed_seconds:.1f} s")
        column = tab.figure(tab.rank_by)
        unit = tab.figure_units[tab.figure_names.index(tab.rank_by)]
        for rank, index, _ in tab.best:
            lines.append(f"    best {rank}: candidate {index}, {tab.rank_by} {column[index]:.4g} {unit}")
    return lines

