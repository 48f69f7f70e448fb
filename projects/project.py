"""The project model: a robot, named trajectories and the metadata of stored results.

A `Project` lives in memory; `projects.h5file` saves and loads it, `projects.runner` computes
results into the file. A result records the `fingerprint` of the robot and trajectory it was
computed from; it is *stale* when the project's current inputs give another fingerprint (or its
trajectory is gone).
"""
from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field

from mbmap.engine.errors import MBMAPError, ProjectFileError
from mbmap.module_library.robot import RobotSpec

from . import robot_json
from .trajectory_spec import TrajectorySpec, default_trajectory_spec

__all__ = ["Project", "ResultInfo", "TrajectorySpec", "default_trajectory_spec", "fingerprint",
           "check_name"]

_NAME = re.compile(r"^[^/\x00-\x1f.][^/\x00-\x1f]{0,99}$")


def check_name(name, what: str = "trajectory") -> str:
    """A trajectory/result name usable as an HDF5 group name: 1-100 characters, no '/', no
    control characters, not starting with '.'."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise ProjectFileError(f"{what} name {name!r} is not allowed: use 1-100 characters, "
                               "no '/', no control characters, not starting with '.'")
    return name


def fingerprint(robot: RobotSpec, trajectory_spec: TrajectorySpec) -> str:
    """sha256 (hex) of the canonical JSON of the robot (all module parameters, defaults filled
    in; the robot's name left out) and of the trajectory spec (sample arrays by their hash)."""
    text = robot_json.canonical({"robot": robot_json.to_dict(robot, name=False, full=True),
                                 "trajectory": trajectory_spec.canonical()})
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class ResultInfo:
    """What the project file records about one stored result (the arrays stay in the file).

    name: the trajectory it was computed from; fingerprint: of its inputs then;
    mbmap_version: of the MBMAP that computed it; n_samples; created: ISO 8601 UTC time;
    fields: the stored arrays (engine.evaluate.RESULT_FIELDS names); seconds: compute time."""

    name: str
    fingerprint: str
    mbmap_version: str
    n_samples: int
    created: str = ""
    fields: tuple = ()
    seconds: float = 0.0

    @property
    def has_jacobian(self) -> bool:
        return "jacobian" in self.fields


@dataclass
class Project:
    """robot: RobotSpec; trajectories: name -> TrajectorySpec; results: name -> ResultInfo of
    the results stored in the file at `path` (None until saved or loaded); stamp: what the
    file at `path` was when it was read or written (projects.h5file.file_stamp), so a save
    can tell that another program changed it since."""

    robot: RobotSpec
    trajectories: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)
    path: str | None = None
    stamp: tuple | None = field(default=None, compare=False, repr=False)

    @classmethod
    def new(cls, robot: RobotSpec) -> "Project":
        """A project with the robot's default trajectory "default". Builds the model, so an
        invalid robot raises ModelError/AssemblyError here."""
        model = robot.build()
        return cls(robot, {"default": default_trajectory_spec(model)})

    def fingerprint(self, name: str) -> str:
        """Fingerprint of the current inputs of trajectory `name`."""
        if name not in self.trajectories:
            raise ProjectFileError(self.missing_message(name))
        return fingerprint(self.robot, self.trajectories[name])

    def status(self, name: str) -> str:
        """'current', 'stale' (inputs changed), 'orphan' (trajectory gone) or 'missing' (no
        result stored)."""
        if name not in self.results:
            return "missing"
        if name not in self.trajectories:
            return "orphan"
        try:
            fp = self.fingerprint(name)
        except MBMAPError:          # e.g. an unknown module type: cannot be current
            return "stale"
        return "current" if fp == self.results[name].fingerprint else "stale"

    def is_stale(self, name: str) -> bool:
        """True when the stored result `name` no longer matches the project's inputs."""
        return self.status(name) in ("stale", "orphan")

    def stale_results(self) -> list:
        return [n for n in self.results if self.is_stale(n)]

    def missing_message(self, name: str) -> str:
        where = f" in {self.path}" if self.path else ""
        known = ", ".join(repr(n) for n in self.trajectories) or "none"
        return f"no trajectory named {name!r}{where} (trajectories: {known})"

    def add_trajectory(self, name: str, spec: TrajectorySpec) -> None:
        check_name(name)
        if not isinstance(spec, TrajectorySpec):
            raise TypeError(f"spec must be a TrajectorySpec, got {type(spec).__name__}")
        self.trajectories[name] = spec
