"""Self-check of exported robot files: when MuJoCo (`mujoco`) or Pinocchio (`pin`) is
installed, a URDF or MJCF is loaded by them before it replaces anything, so a file they would
refuse is never written. Without them the check is skipped."""
from __future__ import annotations

import importlib
import os

from mbmap.engine.errors import ProjectFileError


def _optional(name: str):
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


def check_loads(tmp_path, shown_path, kind: str) -> list[str]:
    """Load the file at `tmp_path` (about to become `shown_path`) with the installed tools:
    MuJoCo for URDF and MJCF, Pinocchio for URDF (`kind` "URDF" or "MJCF"). Returns the
    names of the tools that loaded it; raises ProjectFileError with a tool's message."""
    checked = []
    tools = [("MuJoCo", "mujoco", lambda m, p: m.MjModel.from_xml_path(p))]
    if kind == "URDF":
        tools.append(("Pinocchio", "pinocchio", lambda m, p: m.buildModelFromUrdf(p)))
    for label, module_name, load in tools:
        module = _optional(module_name)
        if module is None:
            continue
        try:
            load(module, os.fspath(tmp_path))
        except Exception as exc:          # each tool raises its own error types
            message = " ".join(str(exc).split())
            raise ProjectFileError(f"{shown_path}: {label} refuses the exported {kind} "
                                   f"({message}); nothing was written") from None
        checked.append(label)
    return checked
