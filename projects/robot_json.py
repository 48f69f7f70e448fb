"""The robot description as JSON: `{"format": "mbmap-robot", "version": 1, ...}`.

Human-readable and diff-friendly: keys sorted, indent 2, short numeric lists on one line. SI
units everywhere (m, rad, kg, kg m^2, s, N, N m). A module lists the parameters set on it
(`ModuleSpec.params`: those that differ from the type's defaults); the others take the
defaults, so `loads(dumps(robot)) == robot` exactly. Fingerprints use `to_dict(full=True)`,
every parameter explicit, so a later change of a default marks results stale.
docs/file-format.md describes every key. Reading checks structure and types
(ProjectFileError naming the file and the key, e.g. `robot.json: modules[1].params.l4:
expected a finite number, got nan`); value bounds and physical checks (negative mass, non-PSD
inertia, ...) are the model's, at `RobotSpec.build()`.
"""
from __future__ import annotations

import json
import math
import os

from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.errors import MBMAPError, ModelError, ProjectFileError
from mbmap.engine.model import Actuator, Payload, Placement
from mbmap.module_library.registry import lookup
from mbmap.module_library.robot import ModuleSpec, RobotSpec

from . import json_text

FORMAT = "mbmap-robot"
VERSION = 1
UNITS = "SI"
# version k -> function(dict at version k) -> dict at version k + 1 (none yet: 1 is the first)
MIGRATIONS: dict = {}

_TOP = {"format", "version", "units", "name", "modules", "connections", "base", "tool",
        "base_motion", "gravity", "payload", "actuators",
        "$schema"}                  # where editors find the JSON Schema (docs/robot.schema.json)
_PLACEMENT = ("position", "euler")
BASE_MOTION_KEYS = ("omega", "omega_dot", "accel", "velocity", "orientation")
_PAYLOAD = ("mass", "com", "inertia", "force", "moment")
_ACTUATOR = ("gear_ratio", "rotor_inertia", "viscous", "coulomb", "coulomb_negative")
_NULLABLE = {"coulomb_negative"}          # null: the same as "coulomb"


# ---------------------------------------------------------------- writing
def _finite(x, where) -> float:
    x = float(x)
    if not math.isfinite(x):
        raise ProjectFileError(f"robot description: {where} is not a finite number ({x})")
    return x + 0.0                      # -0.0 -> 0.0: one spelling per value


def _vec(v, where) -> list:
    return [_finite(x, f"{where}[{k}]") for k, x in enumerate(v)]


def to_dict(robot: RobotSpec, *, name=True, full=False) -> dict:
    """The JSON-able description of `robot`: each module with the parameters set on it, or
    with all its parameters (defaults filled in) when `full`. name=False leaves out the robot's
    name. Fingerprints use full=True, name=False."""
    modules = []
    for k, m in enumerate(robot.modules):
        cls = lookup(m.type)
        for p in m.params:
            cls.parameter(p)                    # ModelError for a name the type does not have
        params = m.full_params() if full else m.params
        modules.append({"type": cls.name,
                        "params": {p: _finite(v, f"modules[{k}].params.{p}") for p, v in params.items()}})
    p = robot.payload
    d = {
        "format": FORMAT, "version": VERSION, "units": UNITS,
        "modules": modules,
        "connections": [_vec(c, f"connections[{k}]") for k, c in enumerate(robot.connections)],
        "base": {key: _vec(getattr(robot.base, key), f"base.{key}") for key in _PLACEMENT},
        "tool": {key: _vec(getattr(robot.tool, key), f"tool.{key}") for key in _PLACEMENT},
        "base_motion": {key: _vec(getattr(robot.base_motion, key), f"base_motion.{key}")
                        for key in BASE_MOTION_KEYS},
        "gravity": _vec(robot.gravity, "gravity"),
        "payload": {"mass": _finite(p.mass, "payload.mass"), "com": _vec(p.com, "payload.com"),
                    "inertia": [_vec(row, f"payload.inertia[{i}]") for i, row in enumerate(p.inertia)],
                    "force": _vec(p.force, "payload.force"), "moment": _vec(p.moment, "payload.moment")},
        "actuators": (None if robot.actuators is None else
                      [{key: _actuator_value(a, key, k) for key in _ACTUATOR}
                       for k, a in enumerate(robot.actuators)]),
    }
    if name:
        d["name"] = robot.name
    return d


def _actuator_value(a, key, k):
    v = getattr(a, key)
    return None if v is None and key in _NULLABLE else _finite(v, f"actuators[{k}].{key}")


def _flat(x) -> bool:
    return isinstance(x, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                       for v in x)


def _dump(x, pad: str) -> str:
    """JSON text: keys sorted, indent 2, numeric lists inline (so a changed number is one line)."""
    if isinstance(x, dict) and x:
        inner = pad + "  "
        items = [f"{inner}{json.dumps(k)}: {_dump(x[k], inner)}" for k in sorted(x)]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(x, list) and x and not _flat(x):
        inner = pad + "  "
        return "[\n" + ",\n".join(inner + _dump(v, inner) for v in x) + "\n" + pad + "]"
    if _flat(x):
        return "[" + ", ".join(json.dumps(v, allow_nan=False) for v in x) + "]"
    return json.dumps(x, allow_nan=False, ensure_ascii=False)


def dumps(robot: RobotSpec) -> str:
    """The robot description as JSON text (ends with a newline)."""
    return _dump(to_dict(robot), "") + "\n"


def canonical(obj) -> str:
    """Canonical JSON of a JSON-able object: sorted keys, no spaces, shortest float repr."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=True)


def save(robot: RobotSpec, path) -> None:
    """Write the robot description to `path` atomically (ProjectFileError on failure)."""
    from .atomic import atomic_path
    text = dumps(robot)
    with atomic_path(path, "robot description") as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)


# ---------------------------------------------------------------- reading
class _Reader:
    """Type checks with the key path in every message: `<source>: <key>: <problem>`."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key, msg):
        raise ProjectFileError(f"{self.source}: {key}: {msg}" if key else f"{self.source}: {msg}")

    def obj(self, x, key, allowed) -> dict:
        if not isinstance(x, dict):
            self.fail(key, f"expected an object {{...}}, got {_kind(x)}")
        unknown = sorted(set(x) - set(allowed))
        if unknown:
            where = f"{key}.{unknown[0]}" if key else unknown[0]
            self.fail(where, f"unknown key (allowed{' in ' + key if key else ''}: "
                             f"{', '.join(sorted(allowed))})")
        return x

    def number(self, x, key) -> float:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            self.fail(key, f"expected a number, got {_kind(x)}")
        try:
            v = float(x)
        except OverflowError:
            v = math.inf
        if not math.isfinite(v):
            self.fail(key, f"expected a finite number, got {x if isinstance(x, float) else 'an integer too large'}")
        return v

    def vec(self, x, key, n=3) -> tuple:
        if not isinstance(x, list) or len(x) != n:
            self.fail(key, f"expected a list of {n} numbers, got {_kind(x)}")
        return tuple(self.number(v, f"{key}[{k}]") for k, v in enumerate(x))

    def text(self, x, key) -> str:
        if not isinstance(x, str):
            self.fail(key, f"expected a string, got {_kind(x)}")
        return x


def _kind(x) -> str:
    if isinstance(x, list):
        return f"a list of {len(x)}"
    if isinstance(x, dict):
        return "an object"
    if x is None:
        return "null"
    try:
        text = json.dumps(x) if isinstance(x, str) else str(x)
    except ValueError:                     # an integer of more digits than str() converts
        text = "(too many digits)"
    return f"{type(x).__name__} {text if len(text) <= 40 else text[:30] + '...'}"


def _migrate(d: dict, r: _Reader) -> dict:
    v = d.get("version")
    if isinstance(v, bool) or not isinstance(v, int):
        r.fail("version", f"expected an integer format version, got {_kind(v)}")
    if v > VERSION:
        r.fail("version", f"robot description version {v} is newer than this MBMAP reads "
                          f"(up to {VERSION}); upgrade MBMAP")
    while v < VERSION:
        if v not in MIGRATIONS:
            r.fail("version", f"robot description version {v} is not supported "
                              f"(this MBMAP reads version {min(MIGRATIONS, default=VERSION)} to {VERSION})")
        d = MIGRATIONS[v](dict(d))
        v = d["version"]
    return d


def from_dict(d, source: str = "robot description") -> RobotSpec:
    """RobotSpec from the JSON-able description; ProjectFileError naming `source` and the key."""
    r = _Reader(source)
    if not isinstance(d, dict):
        r.fail("", f"expected a JSON object at the top level, got {_kind(d)}")
    if d.get("format") != FORMAT:
        got = _kind(d["format"]) if "format" in d else "nothing"
        r.fail("format", f"expected \"{FORMAT}\", got {got}"
                         " (not an MBMAP robot description)")
    d = r.obj(_migrate(d, r), "", _TOP)
    if "units" in d and d["units"] != UNITS:
        r.fail("units", f"must be \"{UNITS}\" (m, rad, kg, s), got {_kind(d['units'])}")
    mods = d.get("modules")
    if not isinstance(mods, list) or not mods:
        r.fail("modules", f"expected a non-empty list of modules, got {_kind(mods)}")
    modules = [_module(r, m, f"modules[{k}]") for k, m in enumerate(mods)]
    n_conn = len(modules) - 1
    conns = d.get("connections", [[0.0, 0.0, 0.0]] * n_conn)
    if not isinstance(conns, list) or len(conns) != n_conn:
        r.fail("connections", f"{len(modules)} modules need a list of {n_conn} Euler triples, "
                              f"got {_kind(conns)}")
    connections = tuple(r.vec(c, f"connections[{k}]") for k, c in enumerate(conns))
    base, tool = (Placement(**{k: r.vec(v, f"{key}.{k}") for k, v in
                               r.obj(d.get(key, {}), key, _PLACEMENT).items()}) for key in ("base", "tool"))
    motion = BaseMotion(**{k: r.vec(v, f"base_motion.{k}") for k, v in
                           r.obj(d.get("base_motion", {}), "base_motion", BASE_MOTION_KEYS).items()})
    gravity = r.vec(d.get("gravity", [0.0, 0.0, -9.81]), "gravity")
    return RobotSpec(modules=tuple(modules), connections=connections,
                     name=r.text(d.get("name", "robot"), "name"), base=base, tool=tool,
                     payload=_payload(r, d.get("payload", {})), gravity=gravity,
                     actuators=_actuators(r, d.get("actuators")), base_motion=motion)


def _module(r: _Reader, m, key) -> ModuleSpec:
    m = r.obj(m, key, ("type", "params"))
    if "type" not in m:
        r.fail(f"{key}.type", "missing (the module type name, e.g. \"five_bar\")")
    typ = m["type"]
    if isinstance(typ, bool) or not isinstance(typ, (str, int)):
        r.fail(f"{key}.type", f"expected a module type name, got {_kind(typ)}")
    try:
        cls = lookup(typ)
    except ModelError as exc:
        r.fail(f"{key}.type", str(exc))
    params = m.get("params", {})
    if not isinstance(params, dict):
        r.fail(f"{key}.params", f"expected an object of parameter values, got {_kind(params)}")
    out = {}
    for name, value in params.items():
        try:
            cls.parameter(name)
        except ModelError as exc:
            r.fail(f"{key}.params.{name}", str(exc))
        out[name] = r.number(value, f"{key}.params.{name}")
    return ModuleSpec(cls.name, out)


def _payload(r: _Reader, p) -> Payload:
    p = r.obj(p, "payload", _PAYLOAD)
    kw = {k: r.vec(p[k], f"payload.{k}") for k in ("com", "force", "moment") if k in p}
    if "mass" in p:
        kw["mass"] = r.number(p["mass"], "payload.mass")
    if "inertia" in p:
        rows = p["inertia"]
        if not isinstance(rows, list) or len(rows) != 3:
            r.fail("payload.inertia", f"expected a 3 x 3 list of lists, got {_kind(rows)}")
        kw["inertia"] = tuple(r.vec(row, f"payload.inertia[{i}]") for i, row in enumerate(rows))
    return Payload(**kw)


def _actuators(r: _Reader, acts):
    if acts is None:
        return None
    if not isinstance(acts, list):
        r.fail("actuators", f"expected null or a list (one per active joint), got {_kind(acts)}")
    out = []
    for k, a in enumerate(acts):
        a = r.obj(a, f"actuators[{k}]", _ACTUATOR)
        kw = {name: None if v is None and name in _NULLABLE else r.number(v, f"actuators[{k}].{name}")
              for name, v in a.items()}
        try:
            out.append(Actuator(**kw))
        except MBMAPError as exc:
            r.fail(f"actuators[{k}]", str(exc))
    return tuple(out)


def loads(text: str, source: str = "robot description") -> RobotSpec:
    """RobotSpec from JSON text; a syntax error names the line and column."""
    return from_dict(json_text.loads(text, source, parse_constant=float), source)


def load(path) -> RobotSpec:
    """RobotSpec from a robot description file (ProjectFileError naming the file)."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise ProjectFileError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ProjectFileError(f"{path}: not UTF-8 text (byte {exc.start}): "
                               "not a robot description") from None
    return loads(text, path)
