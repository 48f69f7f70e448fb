"""The actuator selection of a project: run from catalogue files, stored in the project file as
analysis group `/analysis/drive_selection`, read back with whether it is stale.

    /analysis/drive_selection     attrs: fingerprint (the robot's), objective, passes,
                                  joints, motors, gearboxes (the chosen drives' names per active
                                  joint), motors_file, gearboxes_file and their sha256,
                                  combo_motors, combo_gearboxes (every combination), trajectories,
                                  mbmap_version, created
        ratio, inertia, mass, price  (n_active,) the chosen drives (price NaN when unknown)
        candidate_worst (n_active, K) worst utilisation of every combination on every joint
        candidate_rank  (n_active, K) the combinations' indices in ranked order
        trajectories/<name>        attrs: fingerprint (of robot + trajectory, as results)
            time (N,); motor_torque, motor_speed, current, loss_power, joint_effort (N, n_active);
            loss_energy, electrical_energy (n_active,); <check>_demand, _rating,
            _utilisation, _time (n_active,) for every engine.drives.CHECKS key

Every dataset is float64 with a Fletcher-32 checksum (projects.h5results.COMPRESSION), so damaged
bytes are found on reading. A failed selection (a joint nothing fits) stores nothing.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import os

import h5py
import numpy as np

from mbmap.engine.drive_selection import (OBJECTIVES, Motion, check_drives, given_drives,
                                          select_drives)
from mbmap.engine.drives import Drive
from mbmap.engine.drives import CHECKS
from mbmap.engine.errors import MBMAPError, ProjectFileError

from .analysis_store import robot_fingerprint, stale_reasons
from .drive_catalog import read_catalog
from .h5file import load_project, open_file, rewrite
from .h5results import COMPRESSION
from .version import MBMAP_VERSION

GROUP = "drive_selection"
SERIES = {"motor_torque": ("N m", "motor torque at every sample"),
          "motor_speed": ("rad/s", "motor speed at every sample"),
          "current": ("A", "motor current (torque / torque constant)"),
          "loss_power": ("W", "winding loss i²R"),
          "joint_effort": ("N m", "joint-side effort with the drive's reflected inertia")}
TOTALS = {"loss_energy": ("J", "∫ i²R dt"),
          "electrical_energy": ("J", "∫ max(motor power + i²R, 0) dt (no regeneration)")}


def project_motions(robot, trajectories: dict, names=None):
    """(model, [engine Motion]) of `robot` (a RobotSpec) and the trajectory specs `names`
    (default all) of `trajectories` (name -> TrajectorySpec)."""
    model = robot.build()
    base = None if robot.base_motion.is_still else robot.base_motion
    names = list(trajectories) if names is None else list(names)
    motions = []
    for name in names:
        if name not in trajectories:
            raise MBMAPError(f"no trajectory named {name!r}")
        tr = trajectories[name].generate(model, name)
        motions.append(Motion(name, tr.t, tr.q, tr.qd, tr.qdd, base))
    return model, motions


def _named(items, name, path):
    for item in items:
        if item.name == name:
            return item
    known = ", ".join(i.name for i in items[:8]) + (", ..." if len(items) > 8 else "")
    raise MBMAPError(f"{path}: no item named {name!r} (the catalogue has {known})")


def named_drives(text, motors, gearboxes, motors_path, gearboxes_path, n_active) -> list:
    """Drives from "MOTOR+GEARBOX,MOTOR+GEARBOX,..." (one per active joint, base first)."""
    entries = [e.strip() for e in text.split(",")]
    if len(entries) != n_active:
        raise MBMAPError(f"--check: {len(entries)} drive(s) given, the robot has {n_active} "
                         "active joints (one MOTOR+GEARBOX each, base first)")
    drives = []
    for k, entry in enumerate(entries, start=1):
        parts = [p.strip() for p in entry.split("+")]
        if len(parts) != 2 or not all(parts):
            raise MBMAPError(f"--check: drive {k} {entry!r}: expected MOTOR+GEARBOX")
        drives.append(Drive(_named(motors, parts[0], motors_path),
                            _named(gearboxes, parts[1], gearboxes_path)))
    return drives


def select_for(robot, trajectories: dict, motors_path, gearboxes_path, objective="mass",
               given: str | None = None):
    """Select the drives of `robot` on every trajectory spec of `trajectories` from the
    catalogue files — or, with `given` ("M+G,M+G,..."), check those: (engine Selection,
    check_drives dict of the choice)."""
    motors = read_catalog(motors_path, "motors")
    gearboxes = read_catalog(gearboxes_path, "gearboxes")
    model, motions = project_motions(robot, trajectories)
    if not motions:
        raise MBMAPError("the project has no trajectory to check the drives on")
    if given is None:
        selection = select_drives(model, motions, motors, gearboxes, objective)
    else:
        drives = named_drives(given, motors, gearboxes, motors_path, gearboxes_path, model.n_active)
        selection = given_drives(model, drives, motions)
    return selection, check_drives(model, selection.drives, motions)


def catalogue_sources(motors_path, gearboxes_path) -> dict:
    """The catalogues' identity stored with a selection: absolute paths and sha256."""
    return {"motors_file": os.path.abspath(motors_path), "motors_sha256": _sha256(motors_path),
            "gearboxes_file": os.path.abspath(gearboxes_path),
            "gearboxes_sha256": _sha256(gearboxes_path)}


def _sha256(path) -> str:
    with open(os.fspath(path), "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


def size_project(path, motors_path, gearboxes_path, objective="mass", *, given=None, store=True):
    """Select every joint's drive for the project `path` from the catalogue files on all its
    trajectories (or check the `given` ones, select_for); store the choice if `store` and
    every joint's drive fits (a check of given drives is stored even when some do not: it is
    the designer's record of them). Returns (selection, checks)
    (engine.drive_selection.Selection, check_drives dict)."""
    project = load_project(path)
    selection, checks = select_for(project.robot, project.trajectories, motors_path,
                                   gearboxes_path, objective, given)
    if store and (selection.feasible or given is not None):
        store_selection(path, project, selection, checks,
                        catalogue_sources(motors_path, gearboxes_path))
    return selection, checks


def _dataset(group, name, value, unit, text):
    d = group.create_dataset(name, data=np.asarray(value, dtype=np.float64), **COMPRESSION)
    d.attrs.update({"unit": unit, "description": text})


def store_selection(path, project, selection, checks, sources: dict) -> None:
    """Write the selection and its checks as /analysis/drive_selection of `path` (atomic).
    Given drives (objective "given") have no candidate tables."""
    drives = selection.drives
    selected = selection.objective in OBJECTIVES
    names = sorted((c.drive for c in selection.candidates[0]), key=lambda d: d.name) if selected else []
    order = {d.name: i for i, d in enumerate(names)}
    with rewrite(project, path, keep=list(project.results), source=path) as f:
        a = f.require_group("analysis")
        if GROUP in a:
            del a[GROUP]
        g = a.create_group(GROUP)
        g.attrs.update({
            "fingerprint": robot_fingerprint(project.robot), "objective": selection.objective,
            "passes": selection.passes, "joints": list(selection.model.active_names),
            "motors": [d.motor.name for d in drives], "gearboxes": [d.gearbox.name for d in drives],
            "combo_motors": [d.motor.name for d in names],
            "combo_gearboxes": [d.gearbox.name for d in names],
            "trajectories": list(checks), "mbmap_version": MBMAP_VERSION,
            "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            **sources})
        _dataset(g, "ratio", [d.gearbox.ratio for d in drives], "", "gear ratio")
        _dataset(g, "inertia", [d.inertia for d in drives], "kg m^2", "motor-side inertia")
        _dataset(g, "mass", [d.mass for d in drives], "kg", "drive mass (motor + gearbox)")
        _dataset(g, "price", [np.nan if d.price is None else d.price for d in drives], "",
                 "drive price (NaN: unknown)")
        if selected:
            worst = np.array([[c.worst for c in sorted(cands, key=lambda c: order[c.drive.name])]
                              for cands in selection.candidates])
            rank = np.array([[order[c.drive.name] for c in cands] for cands in selection.candidates])
            _dataset(g, "candidate_worst", worst, "", "worst utilisation of every combination")
            _dataset(g, "candidate_rank", rank, "", "combination indices, best first")
        for name, res in checks.items():
            t = g.create_group(f"trajectories/{name}")
            t.attrs["fingerprint"] = project.fingerprint(name)
            _dataset(t, "time", res["time"], "s", "sample times")
            for key, (unit, text) in {**SERIES, **TOTALS}.items():
                _dataset(t, key, res[key], unit, text)
            for key, (what, unit) in CHECKS.items():
                for part in ("demand", "rating", "utilisation", "time"):
                    u = "s" if part == "time" else "" if part == "utilisation" else unit
                    _dataset(t, f"{key}_{part}", res["checks"][key][part], u, f"{what}: {part}")


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def read_selection(path) -> dict | None:
    """The stored selection of `path`, or None: attrs (texts and lists), the datasets, per
    trajectory its arrays, and `stale`: the reasons it no longer describes the project (a
    changed robot, a changed, removed or added trajectory); empty when current."""
    project = load_project(path)
    with open_file(path) as f:
        if "analysis" not in f or GROUP not in f["analysis"]:
            return None
        g = f["analysis"][GROUP]
        where = f"{os.fspath(path)}:/analysis/{GROUP}"
        attrs = {k: ([_text(x) for x in v] if isinstance(v, np.ndarray) and v.dtype.kind in "OSU"
                     else _text(v) if isinstance(v, (bytes, str)) else v)
                 for k, v in g.attrs.items()}
        out = {"attrs": attrs, "trajectories": {}}
        try:
            for key, d in g.items():
                if isinstance(d, h5py.Dataset):
                    out[key] = d[()]
            for name, t in g.get("trajectories", {}).items():
                out["trajectories"][name] = {"fingerprint": _text(t.attrs["fingerprint"]),
                                             **{k: d[()] for k, d in t.items()}}
        except (OSError, KeyError) as exc:
            raise ProjectFileError(f"{where}: cannot read the stored selection, the file is "
                                   f"damaged ({str(exc).split('(')[0].strip()})") from None
    stale = stale_reasons(project, attrs.get("fingerprint"),
                          {name: t["fingerprint"] for name, t in out["trajectories"].items()})
    out["stale"] = stale
    return out


def joint_limits(path, active_names) -> tuple | None:
    """(effort, velocity), each (n_active,), of the drives stored in `path`'s selection at the
    joint side: effort the smaller of the motor's peak torque times the gear ratio and the
    gearbox's peak output torque [N m or N], velocity the smaller of the motor's and the
    gearbox input's maximum speed over the ratio [rad/s or m/s]. None without a stored
    selection, or when it was made for other joints than `active_names`."""
    stored = read_selection(path)
    if stored is None or list(stored["attrs"].get("joints", [])) != list(active_names):
        return None
    ratings = next(iter(stored["trajectories"].values()), None)
    if ratings is None:
        return None
    ratio = np.abs(stored["ratio"])
    effort = np.minimum(ratings["motor_peak_torque_rating"] * ratio,
                        ratings["gearbox_peak_torque_rating"])
    velocity = np.minimum(ratings["motor_speed_rating"],
                          ratings["gearbox_input_speed_rating"]) / ratio
    return effort, velocity
