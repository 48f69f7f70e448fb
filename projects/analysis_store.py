"""Design analyses stored in the project file, group `/analysis`: a reach map and the static
payload capacity, each with the fingerprint of the robot it was computed for (a changed robot
makes it stale). They are kept across saves and runs of the project."""
from __future__ import annotations

import hashlib
import os
from dataclasses import replace

import numpy as np

from mbmap.engine.errors import MBMAPError
from mbmap.engine.measures import workspace_map
from mbmap.engine.model import Payload
from mbmap.engine.sizing import payload_capacity

from . import robot_json
from .h5file import load_project, open_file, rewrite
from .h5guard import create_checked
from .memory import check_memory

REACH_BYTES = 100               # per pose and body or joint (measured: 665 bytes a pose, T3-776)


def robot_fingerprint(robot) -> str:
    text = robot_json.canonical(robot_json.to_dict(robot, name=False, full=True))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _store(project, path, name, datasets: dict, attrs: dict):
    """Rewrite the project file with analysis `name`; `project` as loaded when the analysis
    began (a change to the file since is not overwritten)."""
    with rewrite(project, path, keep=list(project.results), source=path) as f:
        g = f.require_group("analysis")
        if name in g:
            del g[name]
        a = g.create_group(name)
        for key, (value, unit, text) in datasets.items():
            d = create_checked(a, key, np.asarray(value, dtype=np.float64))
            d.attrs.update({"unit": unit, "description": text})
        a.attrs.update({"fingerprint": robot_fingerprint(project.robot), **attrs})


def store_reach_map(path, n_samples: int = 20000, seed: int = 0) -> dict:
    """Sample the robot's reach over its joint ranges and store it as analysis 'reach_map'."""
    project = load_project(path)
    model = project.robot.build()
    check_memory(float(n_samples) * REACH_BYTES * (model.n_bodies + model.n_active),
                 f"--reach: a reach map of {n_samples:,} poses")
    ws = workspace_map(model, n_samples, seed=seed)
    _store(project, path, "reach_map", {
        "q": (ws["q"], "rad or m", "active joint positions sampled over the joint ranges"),
        "points": (ws["points"], "m", "tool point in the world frame"),
        "manipulability": (ws["manipulability"], "m^3", "translational manipulability"),
        "valid": (ws["valid"], "", "1 where every closed loop assembles")},
        {"n_samples": int(n_samples), "seed": int(seed)})
    return ws


def store_payload_capacity(path, effort_limits, trajectory: str = "default") -> dict:
    """Largest payload mass (at the payload's COM) every actuator holds still at the poses of
    `trajectory`, given joint-side effort limits (n_a,); stored as 'payload_capacity'."""
    project = load_project(path)
    if trajectory not in project.trajectories:
        raise MBMAPError(project.missing_message(trajectory))
    robot = replace(project.robot, payload=replace(project.robot.payload, mass=0.0,
                                                   force=(0, 0, 0), moment=(0, 0, 0)))
    model = robot.build()
    limits = np.asarray(effort_limits, float)
    if limits.shape != (model.n_active,) or not np.all(limits > 0):
        raise MBMAPError(f"effort limits: expected {model.n_active} positive values, got {limits.tolist()}")
    unit = replace(robot, payload=Payload(mass=1.0, com=robot.payload.com)).build()
    traj = project.trajectories[trajectory].generate(model, trajectory)
    cap = payload_capacity(model, unit, traj.q, limits)
    _store(project, path, "payload_capacity", {
        "per_pose": (cap["per_pose"], "kg", "capacity at each pose of the trajectory"),
        "effort_limits": (limits, "N m or N", "joint-side effort limits")},
        {"mass": cap["mass"], "limiting_joint": cap["joint"], "limiting_time": float(traj.t[cap["pose"]]),
         "trajectory": trajectory})
    return {**cap, "time": float(traj.t[cap["pose"]])}


def stale_reasons(project, fingerprint: str, trajectory_fingerprints: dict | None = None) -> list:
    """Why an analysis made for the robot `fingerprint` (and, when given, the trajectories
    name -> fingerprint of robot + trajectory) no longer describes `project`; empty if current."""
    reasons = [] if fingerprint == robot_fingerprint(project.robot) else ["the robot changed"]
    if trajectory_fingerprints is None:
        return reasons
    for name, fp in trajectory_fingerprints.items():
        if name not in project.trajectories:
            reasons.append(f"trajectory '{name}' was removed")
        elif fp != project.fingerprint(name):
            reasons.append(f"trajectory '{name}' changed")
    return reasons + [f"trajectory '{n}' is not checked" for n in project.trajectories
                      if n not in trajectory_fingerprints]


def _text(value):
    return value.decode() if isinstance(value, bytes) else value


def read_analyses(path) -> dict:
    """name -> (attrs dict, current: bool) of the analyses stored in the project file; an
    analysis with a `trajectories/<name>` group per trajectory is current only while each
    trajectory's fingerprint still matches too."""
    project = load_project(path)
    out = {}
    with open_file(os.fspath(path)) as f:
        for name, g in f.get("analysis", {}).items():
            attrs = {k: _text(v) for k, v in g.attrs.items()}
            trajectories = ({t: _text(sub.attrs.get("fingerprint")) for t, sub in g["trajectories"].items()}
                            if "trajectories" in g else None)
            out[name] = (attrs, not stale_reasons(project, attrs.get("fingerprint"), trajectories))
    return out
