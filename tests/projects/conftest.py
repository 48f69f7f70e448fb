"""Shared fixtures of the projects tests: small project files built once per session and
copied per test, file hashing, and a CLI runner that captures exit code and stderr."""
from __future__ import annotations

import hashlib
import os
import shutil

import pytest

from mbmap.module_library.catalog import t3_776
from mbmap.module_library.robot import RobotSpec
from mbmap.projects import h5file, runner
from mbmap.projects.cli import main
from mbmap.projects.project import Project, TrajectorySpec

RATE = 100.0          # Hz: 201 samples for the 2 s default trajectory; keeps tests fast


def small_project(robot: RobotSpec) -> Project:
    """Project.new with the default trajectory at RATE."""
    p = Project.new(robot)
    d = p.trajectories["default"]
    p.trajectories["default"] = TrajectorySpec(d.kind, d.params, rate=RATE)
    return p


@pytest.fixture(scope="session")
def templates(tmp_path_factory):
    """Session-wide project files: 't3' (T3-776, closed loops, computed), 't3_fresh' (not
    computed), 'serial' ("2 3 5", computed)."""
    d = tmp_path_factory.mktemp("templates")
    out = {}
    for key, robot, run in (("t3", t3_776(), True), ("t3_fresh", t3_776(), False),
                            ("serial", RobotSpec.from_sequence("2 3 5"), True)):
        path = d / f"{key}.h5"
        h5file.save_project(small_project(robot), path)
        if run:
            runner.run_project(path)
        out[key] = path
    return out


@pytest.fixture
def t3_file(templates, tmp_path):
    """A fresh copy of the computed T3-776 project in tmp_path."""
    dst = tmp_path / "t3.h5"
    shutil.copyfile(templates["t3"], dst)
    return dst


@pytest.fixture
def t3_fresh(templates, tmp_path):
    dst = tmp_path / "fresh.h5"
    shutil.copyfile(templates["t3_fresh"], dst)
    return dst


def file_hashes(directory) -> dict:
    """relative path -> sha256 of every file under `directory` (temporary files included)."""
    out = {}
    for root, _, files in os.walk(directory):
        for name in files:
            p = os.path.join(root, name)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, directory)] = hashlib.sha256(fh.read()).hexdigest()
    return out


@pytest.fixture
def cli(capsys):
    """cli(*argv) -> (exit code, stdout, stderr)."""
    def run(*argv):
        code = main([str(a) for a in argv])
        captured = capsys.readouterr()
        return code, captured.out, captured.err
    return run
