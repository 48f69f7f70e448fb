"""The registry of module types, filled from the `mbmap.modules` entry-point group.

The built-in types are declared in MBMAP's own pyproject.toml under that group, exactly as a
third-party package declares its own. When MBMAP runs from a source tree that is not installed
the built-ins are registered from the same list directly.

A plugin never takes MBMAP down: an entry point that fails to load, is not a module type, or
whose name or number is already taken is skipped with one PluginWarning naming its
distribution; the built-ins are registered first and always win. Looking up a skipped type
says why it is missing. See docs/plugins.md.
"""
from __future__ import annotations

import warnings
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
_skipped: dict = {}          # entry-point name -> why it was skipped


class PluginWarning(UserWarning):
    """A plugin's module type was skipped (it failed to load or clashes with another)."""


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


def _distribution(ep) -> str:
    dist = getattr(ep, "dist", None)
    name = getattr(dist, "name", None) or (dist.metadata["Name"] if dist is not None else None)
    return f"{name} {dist.version}" if name and dist is not None else ep.value


def _add_plugin(reg: Registry, ep) -> None:
    """Register the module type of entry point `ep`, or skip it with one PluginWarning."""
    from .module_type import ModuleType
    source = f"plugin '{_distribution(ep)}' (entry point {ep.name} = {ep.value})"
    try:
        cls = ep.load()
        if not (isinstance(cls, type) and issubclass(cls, ModuleType)):
            raise ModelError(f"{cls!r} is not a ModuleType subclass")
        if cls.name != ep.name:
            raise ModelError(f"the entry point is named '{ep.name}' but the type's name is '{cls.name}'")
        reg.add(cls)
    except Exception as exc:         # whatever a plugin's import raises, MBMAP keeps working
        reason = f"{source}: {type(exc).__name__}: {' '.join(str(exc).split())}"
        _skipped[ep.name] = reason
        warnings.warn(f"module type skipped: {reason}", PluginWarning, stacklevel=3)


def all_types() -> dict:
    """Every registered module type, name -> class, in module-number order."""
    global _types
    if _types is None:
        reg = Registry()
        for target in BUILTIN.values():
            reg.add(_load(target))
        seen = set(BUILTIN)
        for ep in entry_points(group=GROUP):
            if ep.name in seen and ep.name in BUILTIN and ep.value == BUILTIN[ep.name]:
                continue                       # MBMAP's own declaration of a built-in
            if ep.name in seen and ep.name not in BUILTIN:
                continue                       # the same plugin seen twice on the path
            seen.add(ep.name)
            _add_plugin(reg, ep)
        _types = dict(sorted(reg.items(), key=lambda kv: kv[1].number))
    return _types


def lookup(key) -> type:
    """A module type by name or by number (an int or a numeric string such as "8")."""
    types = all_types()
    text = str(key).strip()
    if text.lstrip("-").isascii() and text.lstrip("-").isdigit():
        number = int(text)
        for cls in types.values():
            if cls.number == number:
                return cls
        raise ModelError(f"no module type has number {number} "
                         f"(known: {', '.join(f'{c.number} {c.name}' for c in types.values())})")
    if text in types:
        return types[text]
    if text in _skipped:
        raise ModelError(f"module type '{text}' is not available: {_skipped[text]}")
    raise ModelError(f"unknown module type '{text}' (known: {', '.join(types)})")
