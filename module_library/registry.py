"""The registry of module types, filled from the `mbmap.modules` entry-point group.

The built-in types are declared in MBMAP's own pyproject.toml under that group, exactly as a
third-party package declares its own. When MBMAP runs from a source tree that is not installed
the built-ins are registered from the same list directly.
"""
from __future__ import annotations

from importlib import import_module
from importlib.metadata import entry_points

from mbmap.engine.errors import ModelError

GROUP = "mbmap.modules"

BUILTIN = {
    "constant_link": "mbmap.module_library.serial:ConstantLink",
    "prismatic": "mbmap.module_library.serial:Prismatic",
    "base_revolute": "mbmap.module_library.serial:BaseRevolute",
    "elbow_revolute": "mbmap.module_library.serial:ElbowRevolute",
    "knuckle": "mbmap.module_library.serial:Knuckle",
    "wrist": "mbmap.module_library.serial:Wrist",
    "parallel_elbow": "mbmap.module_library.closed:ParallelElbow",
    "five_bar": "mbmap.module_library.closed:FiveBar",
    "seven_bar": "mbmap.module_library.closed:SevenBar",
    "spherical_parallel": "mbmap.module_library.spherical:SphericalParallel",
    "stewart_platform": "mbmap.module_library.stewart:StewartPlatform",
    "four_leg_shoulder": "mbmap.module_library.spherical4:FourLeggedShoulder",
    "revolute": "mbmap.module_library.general:RevoluteJoint",
}

_types: dict | None = None


def _load(target: str):
    module, _, attr = target.partition(":")
    return getattr(import_module(module), attr)


class Registry(dict):
    """name -> module type; refuses a duplicate name or number."""

    def add(self, cls) -> None:
        if cls.name in self and self[cls.name] is not cls:
            raise ModelError(f"module type name '{cls.name}' is registered twice")
        for other in self.values():
            if other is not cls and other.number == cls.number:
                raise ModelError(f"module number {cls.number} is used by both "
                                 f"'{other.name}' and '{cls.name}'")
        self[cls.name] = cls


def all_types() -> dict:
    """Every registered module type, name -> class, in module-number order."""
    global _types
    if _types is None:
        reg = Registry()
        seen = set()
        for ep in entry_points(group=GROUP):
            if ep.name in seen:
                continue
            seen.add(ep.name)
            reg.add(ep.load())
        for name, target in BUILTIN.items():
            if name not in reg:
                reg.add(_load(target))
        _types = dict(sorted(reg.items(), key=lambda kv: kv[1].number))
    return _types


def lookup(key) -> type:
    """A module type by name or by number (an int or a numeric string such as "8")."""
    types = all_types()
    text = str(key).strip()
    if text.lstrip("-").isdigit():
        number = int(text)
        for cls in types.values():
            if cls.number == number:
                return cls
        raise ModelError(f"no module type has number {number} "
                         f"(known: {', '.join(f'{c.number} {c.name}' for c in types.values())})")
    if text in types:
        return types[text]
    raise ModelError(f"unknown module type '{text}' (known: {', '.join(types)})")
