"""What a design sweep varies: parameter targets ("2.l1", "seven_bar.r6", "payload.mass",
"actuators.gear_ratio", ...) that check themselves against a robot and apply a value to it,
and the errors of a sweep definition (projects.sweep_spec)."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from mbmap.engine.errors import MBMAPError, ModelError
from mbmap.engine.model import Actuator
from mbmap.module_library.registry import lookup
from mbmap.module_library.robot import RobotSpec

ACTUATOR_UNITS = {"gear_ratio": "", "rotor_inertia": "kg m^2", "viscous": "N m s/rad",
                  "coulomb": "N m"}           # rotary joints (a prismatic joint: kg, N s/m, N)


class SweepError(MBMAPError):
    """A sweep definition that cannot be used; the message names the key at fault."""


class SweepConflict(SweepError):
    """A definition that differs from the stored sweep of its name, which has records; `name`
    is that sweep's name. Storing it needs restart=True (the records are discarded)."""

    def __init__(self, message: str, name: str):
        super().__init__(message)
        self.name = name


def fail(source, key, msg):
    raise SweepError(f"{source}: {key}: {msg}")


MAX_COUNT = 10**7         # candidates of a sweep, values of a range, samples of an estimate


def _short(x) -> str:
    text = repr(x)
    return text if len(text) <= 40 else f"{text[:30]}... ({len(text)} characters)"


def number(x, source, key) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        fail(source, key, f"expected a finite number, got {_short(x)}")
    try:
        v = float(x)
    except OverflowError:
        v = math.inf
    if not math.isfinite(v):
        fail(source, key, f"expected a finite number, got {_short(x)}")
    return v


def count(x, source, key, lowest=1, highest=MAX_COUNT) -> int:
    if isinstance(x, bool) or not isinstance(x, int) or x < lowest:
        fail(source, key, f"expected a whole number >= {lowest}, got {_short(x)}")
    if x > highest:
        fail(source, key, f"{_short(x)} is more than this MBMAP handles ({highest:,})")
    return x


def _digits(text: str) -> bool:
    """ASCII digits only ('²' and other Unicode digits are not module numbers)."""
    return text.isascii() and text.isdigit()


@dataclass(frozen=True)
class Target:
    """One varied parameter. kind: "module" (index, or type for every module of the type),
    "payload" or "actuator" (joint index, or None for every actuator)."""

    text: str
    kind: str
    name: str
    index: int | None = None
    type: str | None = None

    @classmethod
    def parse(cls, text: str, source: str) -> "Target":
        head, dot, name = str(text).partition(".")
        if not dot or not name:
            fail(source, f"parameter {text!r}", "expected '<module>.<parameter>', "
                  "'payload.<field>', 'actuators.<field>' or 'actuator<j>.<field>'")
        if head == "payload":
            if name not in ("mass", "com_x", "com_y", "com_z"):
                fail(source, f"parameter {text!r}", "payload fields are mass, com_x, com_y, com_z")
            return cls(text, "payload", name)
        if head == "actuators" or (head.startswith("actuator") and _digits(head[8:])):
            if name not in tuple(ACTUATOR_UNITS):
                fail(source, f"parameter {text!r}", f"actuator fields are {', '.join(tuple(ACTUATOR_UNITS))}")
            j = None if head == "actuators" else int(head[8:]) - 1
            if j is not None and j < 0:
                fail(source, f"parameter {text!r}", "active joints are counted from 1")
            return cls(text, "actuator", name, index=j)
        if _digits(head):
            if int(head) < 1:
                fail(source, f"parameter {text!r}", "modules are counted from 1")
            return cls(text, "module", name, index=int(head) - 1)
        try:
            mtype = lookup(head)
        except MBMAPError:
            fail(source, f"parameter {text!r}", f"{head!r} is neither a module number nor a "
                  "module type")
        try:
            mtype.parameter(name)
        except ModelError as exc:
            fail(source, f"parameter {text!r}", str(exc))
        return cls(text, "module", name, type=mtype.name)

    def check_robot(self, robot: RobotSpec, source: str) -> bool:
        """Whether the target applies to `robot`; raises if it names a module or an active
        joint it lacks."""
        if self.kind == "actuator" and self.index is not None:
            n_active = sum(lookup(m.type).dof for m in robot.modules)
            if self.index >= n_active:
                fail(source, f"parameter {self.text!r}", f"robot {robot.name!r} has only "
                      f"{n_active} active joints")
        if self.kind != "module":
            return True
        if self.type is not None:
            return any(m.type == self.type for m in robot.modules)
        if self.index >= len(robot.modules):
            fail(source, f"parameter {self.text!r}", f"robot {robot.name!r} has only "
                  f"{len(robot.modules)} modules")
        try:
            lookup(robot.modules[self.index].type).parameter(self.name)
        except ModelError as exc:
            fail(source, f"parameter {self.text!r}", f"in robot {robot.name!r}: {exc}")
        return True

    def bounds(self, robot: RobotSpec):
        """(lower, upper, unit) of the parameter in `robot`, for checking values."""
        if self.kind == "module":
            k = self.index if self.type is None else [m.type for m in robot.modules].index(self.type)
            p = lookup(robot.modules[k].type).parameter(self.name)
            return p.lower, p.upper, p.unit
        if self.kind == "payload":
            return (0.0, math.inf, "kg") if self.name == "mass" else (-math.inf, math.inf, "m")
        lower = -math.inf if self.name == "gear_ratio" else 0.0
        return lower, math.inf, ACTUATOR_UNITS[self.name]

    def apply(self, robot: RobotSpec, value: float) -> RobotSpec:
        if self.kind == "module":
            ks = ([self.index] if self.type is None else
                  [k for k, m in enumerate(robot.modules) if m.type == self.type])
            for k in ks:
                robot = robot.with_param(k, self.name, value)
            return robot
        if self.kind == "payload":
            p = robot.payload
            if self.name == "mass":
                return replace(robot, payload=replace(p, mass=value))
            com = list(p.com)
            com["xyz".index(self.name[-1])] = value
            return replace(robot, payload=replace(p, com=tuple(com)))
        n_active = sum(lookup(m.type).dof for m in robot.modules)
        acts = list(robot.actuators or [Actuator()] * n_active)
        for j in range(n_active) if self.index is None else [self.index]:
            acts[j] = replace(acts[j], **{self.name: value})
        return replace(robot, actuators=tuple(acts))
