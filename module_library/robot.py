"""A robot description: module instances with their parameters, the connections between them,
base placement, tool, payload, gravity and actuators. Immutable: edits make new descriptions
(`with_...` methods), which is what undo/redo and fingerprints rely on."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.errors import AssemblyError, MBMAPError, ModelError
from mbmap.engine.model import Model, Payload, Placement, assemble

from .registry import lookup


@dataclass(frozen=True)
class ModuleSpec:
    """One module instance: its type name and the parameters that differ from the defaults."""

    type: str
    params: dict = field(default_factory=dict)

    def full_params(self) -> dict:
        return {**lookup(self.type).defaults(), **self.params}


@dataclass(frozen=True)
class RobotSpec:
    """What a designer edits. Angles rad, lengths m. `connections[k]` is the X-Y-Z Euler triple
    from module k's output frame to module k+1's input frame. `actuators` is None (pure rigid
    body) or one `Actuator` per active joint. `base_motion` is the base's constant motion
    (a trajectory may carry a sampled one instead). `build()` hands base motion, payload,
    tool wrench and gravity to the model, so every computation on it uses them."""

    modules: tuple
    connections: tuple = ()
    name: str = "robot"
    base: Placement = Placement()
    tool: Placement = Placement()
    payload: Payload = Payload()
    gravity: tuple = (0.0, 0.0, -9.81)
    actuators: tuple | None = None
    base_motion: BaseMotion = BaseMotion()

    def __post_init__(self):
        mods = tuple(m if isinstance(m, ModuleSpec) else ModuleSpec(*m) for m in self.modules)
        object.__setattr__(self, "modules", mods)
        conns = tuple(tuple(float(x) for x in c) for c in self.connections)
        if not conns and len(mods) > 1:
            conns = ((0.0, 0.0, 0.0),) * (len(mods) - 1)
        object.__setattr__(self, "connections", conns)

    @classmethod
    def from_sequence(cls, sequence, name: str | None = None) -> "RobotSpec":
        """From module numbers or names, e.g. "2 8 5", "2,3,3,5" or ["base_revolute", 3]."""
        if isinstance(sequence, str):
            items = sequence.replace(",", " ").split()
        else:
            items = list(sequence)
        if not items:
            raise ModelError("the module sequence is empty")
        modules = tuple(ModuleSpec(lookup(item).name) for item in items)
        return cls(modules=modules, name=name or " ".join(str(i) for i in items))

    def instance_names(self) -> list[str]:
        return [f"{k + 1}_{m.type}" for k, m in enumerate(self.modules)]

    def structures(self, *, stacklevel: int = 2) -> list:
        """Every module's structure; an MBMAPError carries the index of the module at fault,
        a PhysicsWarning names the module instance and points `stacklevel` frames up (2: the
        caller of structures)."""
        out = []
        for k, (m, label) in enumerate(zip(self.modules, self.instance_names())):
            try:
                out.append(lookup(m.type).build(m.params, label, stacklevel=stacklevel + 1))
            except MBMAPError as exc:
                raise exc.add_facts(module=k)
        return out

    def build(self) -> Model:
        """Validate every module and assemble the engine model (ModelError/AssemblyError)."""
        if len(self.connections) != len(self.modules) - 1:
            raise AssemblyError(f"{len(self.modules)} modules need {len(self.modules) - 1} "
                                f"connections, got {len(self.connections)}")
        for name in ("mass",):
            v = getattr(self.payload, name)
            if not math.isfinite(v) or v < 0:
                raise ModelError(f"payload {name}: must be a finite number >= 0, got {v}")
        return assemble(self.structures(stacklevel=3), self.connections, base=self.base, tool=self.tool,
                        payload=self.payload, gravity=self.gravity, actuators=self.actuators,
                        base_motion=self.base_motion)

    # Edits (each returns a new description)
    def with_param(self, index: int, name: str, value: float) -> "RobotSpec":
        mods = list(self.modules)
        lookup(mods[index].type).parameter(name)  # unknown names fail here
        mods[index] = ModuleSpec(mods[index].type, {**mods[index].params, name: float(value)})
        return replace(self, modules=tuple(mods))

    def with_connection(self, index: int, euler) -> "RobotSpec":
        conns = list(self.connections)
        conns[index] = tuple(float(x) for x in np.asarray(euler, dtype=float))
        return replace(self, connections=tuple(conns))

    def with_modules(self, modules, connections=None) -> "RobotSpec":
        modules = tuple(modules)
        if connections is None:
            connections = ((0.0, 0.0, 0.0),) * max(len(modules) - 1, 0)
        return replace(self, modules=modules, connections=tuple(connections), actuators=None)
