"""Assembly edits as pure functions: RobotSpec in, new RobotSpec out (no Qt, no physics).

Connections belong to boundaries: boundary k joins module k to module k+1. Inserting a module
adds a zero connection at its new boundary; removing one drops a boundary; reordering keeps
each boundary's angles where they are.
"""
from __future__ import annotations

from dataclasses import replace

from mbmap.module_library import ModuleSpec

ZERO = (0.0, 0.0, 0.0)


def insert_module(robot, type_name: str, position: int | None = None, params=None):
    """`type_name` inserted before module `position` (None: appended)."""
    mods, conns = list(robot.modules), list(robot.connections)
    position = len(mods) if position is None else max(0, min(position, len(mods)))
    mods.insert(position, ModuleSpec(type_name, dict(params or {})))
    if len(mods) > 1:
        conns.insert(min(position, len(conns)), ZERO)
    return robot.with_modules(mods, conns)


def remove_module(robot, index: int):
    mods, conns = list(robot.modules), list(robot.connections)
    del mods[index]
    if conns:
        del conns[min(index, len(conns) - 1)]
    return robot.with_modules(mods, conns)


def duplicate_module(robot, index: int):
    """A copy of module `index` (same parameters) inserted right after it."""
    m = robot.modules[index]
    return insert_module(robot, m.type, index + 1, m.params)


def move_module(robot, source: int, position: int):
    """Module `source` moved to sit before module `position` (indices before the move)."""
    mods = list(robot.modules)
    m = mods.pop(source)
    if position > source:
        position -= 1
    mods.insert(max(0, min(position, len(mods))), m)
    return robot.with_modules(mods, robot.connections)


def reset_param(robot, index: int, name: str):
    """Module `index` without an override of `name` (back to the type's default)."""
    m = robot.modules[index]
    params = {k: v for k, v in m.params.items() if k != name}
    mods = list(robot.modules)
    mods[index] = ModuleSpec(m.type, params)
    return replace(robot, modules=tuple(mods))


def replace_params(robot, index: int, params: dict):
    """Module `index` with exactly these parameter overrides (a loaded preset)."""
    mods = list(robot.modules)
    mods[index] = ModuleSpec(mods[index].type, dict(params))
    return replace(robot, modules=tuple(mods))
