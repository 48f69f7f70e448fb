"""The example projects bundled with MBMAP, installed as package data of `mbmap.examples`:
t3_776.h5, puma560.h5, scara.h5, five_bar_arm.h5 (robot, trajectories and results) and the
design sweep definition t3_776_sweep.json. Rebuilt by make_examples.py (in this folder)."""
from __future__ import annotations

from importlib.resources import files
from pathlib import Path

PROJECTS = ("t3_776", "puma560", "scara", "five_bar_arm")


def example_path(filename: str) -> Path:
    """The installed path of a bundled example file, e.g. example_path("t3_776.h5")."""
    resource = files(__name__) / filename
    if not resource.is_file():
        raise FileNotFoundError(f"no bundled example {filename!r} in {files(__name__)}")
    return Path(str(resource))
