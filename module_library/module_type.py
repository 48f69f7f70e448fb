"""The base class of module types. A module type declares its parameter schema and builds a
`ModuleStructure` (engine.structure) from a parameter set. Third-party module types subclass
it and register through the `mbmap.modules` entry-point group, as the built-ins do."""
from __future__ import annotations

import warnings
from typing import ClassVar

import numpy as np

from mbmap.engine.errors import ModelError, PhysicsWarning
from mbmap.engine.structure import Body, ModuleStructure

from .schema import LINK_DATA_ONLY, Parameter, body_mass_properties


class ModuleType:
    """Subclasses set the class attributes and implement `structure`."""

    number: ClassVar[int]            # the seed's 0-based module number (>= 9 beyond the seed)
    name: ClassVar[str]              # registry key, e.g. "elbow_revolute"
    title: ClassVar[str]             # for people, e.g. "Elbow revolute joint"
    dof: ClassVar[int]               # active degrees of freedom
    description: ClassVar[str] = ""
    parameters: ClassVar[tuple]      # tuple[Parameter, ...]
    presets: ClassVar[dict] = {}     # preset name -> {parameter: value} (overrides of defaults)

    @classmethod
    def parameter(cls, name: str) -> Parameter:
        for p in cls.parameters:
            if p.name == name:
                return p
        raise ModelError(f"module type '{cls.name}' has no parameter '{name}'")

    @classmethod
    def defaults(cls) -> dict:
        return {p.name: p.default for p in cls.parameters}

    @classmethod
    def preset(cls, preset: str) -> dict:
        if preset not in cls.presets:
            raise ModelError(f"module type '{cls.name}' has no preset '{preset}' "
                             f"(has: {', '.join(cls.presets) or 'none'})")
        return {**cls.defaults(), **cls.presets[preset]}

    @classmethod
    def validate(cls, values: dict | None, where: str | None = None) -> dict:
        """The complete parameter set (defaults filled in), each value checked against its
        schema; raises ModelError naming the module and the parameter."""
        where = where or f"module '{cls.name}'"
        values = dict(values or {})
        known = {p.name for p in cls.parameters}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ModelError(f"{where}: unknown parameter(s) {', '.join(unknown)}")
        out = {p.name: p.check(values.get(p.name, p.default), where) for p in cls.parameters}
        cls.check_consistency(out, where)
        return out

    @classmethod
    def check_consistency(cls, values: dict, where: str) -> None:
        """Checks that involve several parameters (limits in order, ...)."""
        for p in cls.parameters:
            if p.name.endswith("_min"):
                upper = p.name[:-4] + "_max"
                if upper in values and values[p.name] > values[upper]:
                    raise ModelError(f"{where}: parameter '{p.name}' ({values[p.name]:g}) exceeds "
                                     f"'{upper}' ({values[upper]:g})", parameter=p.name,
                                     quantity="parameter", value=values[p.name],
                                     limit=values[upper], limit_of=upper, unit=p.unit)

    @classmethod
    def build(cls, values: dict | None = None, name: str | None = None, *,
              stacklevel: int = 2) -> ModuleStructure:
        """Validate `values` and build the structure of one module instance called `name`.
        Errors and PhysicsWarnings name the instance and its type; a warning points
        `stacklevel` frames up from this call (2: the caller of build)."""
        name = name or cls.name
        full = cls.validate(values, f"module '{name}' ({cls.name})")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", PhysicsWarning)
            try:
                structure = cls.structure(full, name)
            except ModelError as exc:
                raise ModelError(f"module '{name}' ({cls.name}): {exc}", **exc.facts()) from None
        for w in caught:
            if issubclass(w.category, PhysicsWarning):
                warnings.warn(PhysicsWarning(f"module '{name}' ({cls.name}): {w.message}",
                                             **w.message.facts()), stacklevel=stacklevel)
            else:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        return structure

    @classmethod
    def structure(cls, values: dict, name: str) -> ModuleStructure:
        raise NotImplementedError

    @staticmethod
    def body(values: dict, prefix: str, label: str, sketch=(), radius=0.04) -> Body:
        """The body whose ten parameters start with `prefix`; the housing has no mass when
        the module's link_data_only switch is set."""
        if prefix == "housing" and values.get(LINK_DATA_ONLY) == 1.0:
            return Body(label, 0.0, np.zeros(3), np.zeros((3, 3)), sketch=sketch, radius=radius)
        mass, com, inertia = body_mass_properties(values, prefix)
        return Body(label, mass, com, inertia, sketch=sketch, radius=radius)
