"""MBMAP, the Module Based Manipulator Analysis Package.

The installed package is one name, `mbmap`; its layers are subpackages (see docs/):
`mbmap.engine` (batched dynamics, numpy only), `mbmap.module_library` (module types and
robots), `mbmap.projects` (project files, interoperability, the command line) and `mbmap.app`
(the Qt window). This module is the curated public API; its names are imported on first use,
so `import mbmap` stays cheap for the command line.

    >>> import mbmap
    >>> model = mbmap.RobotSpec.from_sequence("2 8 5").build()
    >>> result = mbmap.evaluate(model, t, q, qd, qdd)        # arrays shaped (N, ...)
"""
from __future__ import annotations

import importlib

from mbmap.projects.version import MBMAP_VERSION as __version__

# public name -> module that defines it
_PUBLIC = {
    "RobotSpec": "mbmap.module_library.robot",
    "ModuleSpec": "mbmap.module_library.robot",
    "all_types": "mbmap.module_library.registry",
    "lookup": "mbmap.module_library.registry",
    "Model": "mbmap.engine.model",
    "BaseMotion": "mbmap.engine.base_motion",
    "evaluate": "mbmap.engine.evaluate",
    "Result": "mbmap.engine.evaluate",
    "ModelError": "mbmap.engine.errors",
    "Project": "mbmap.projects.project",
    "TrajectorySpec": "mbmap.projects.trajectory_spec",
    "load_project": "mbmap.projects.h5file",
    "save_project": "mbmap.projects.h5file",
    "read_result": "mbmap.projects.h5file",
    "run_project": "mbmap.projects.runner",
    "Motor": "mbmap.engine.drives",
    "Gearbox": "mbmap.engine.drives",
    "Drive": "mbmap.engine.drives",
    "select_drives": "mbmap.engine.drive_selection",
    "check_drives": "mbmap.engine.drive_selection",
    "read_catalog": "mbmap.projects.drive_catalog",
}

__all__ = ["__version__", *_PUBLIC]


def __getattr__(name: str):
    try:
        module = _PUBLIC[name]
    except KeyError:
        raise AttributeError(f"module 'mbmap' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
