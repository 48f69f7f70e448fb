"""The JSON Schema (draft 2020-12) of robot descriptions (projects/robot_json.py), generated
from the module registry and each type's parameter schema: every module type with its
parameter names, units, bounds, defaults and choices. Plugins' module types are included.

Editors and other tools validate and complete robot files with it (a file may name it in a
"$schema" key, which the reader accepts and ignores). The reader's own checks stay the
reference; the schema states the same structure, types and parameter bounds."""
from __future__ import annotations

import json
import math

from mbmap.module_library.registry import all_types

from .robot_json import FORMAT, UNITS, VERSION

DIALECT = "https://json-schema.org/draft/2020-12/schema"


def _vector(n: int = 3, description: str = "") -> dict:
    out = {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}
    if description:
        out["description"] = description
    return out


def _parameter(p) -> dict:
    unit = f" [{p.unit}]" if p.unit else ""
    out = {"type": "number", "description": f"{p.description}{unit}", "unit": p.unit,
           "default": p.default, "x-group": p.group}
    if p.choices is not None:
        out["enum"] = list(p.choices)
    else:
        if math.isfinite(p.lower):
            out["minimum"] = p.lower
        if math.isfinite(p.upper):
            out["maximum"] = p.upper
    return out


def _module(cls) -> dict:
    return {
        "title": f"{cls.number} {cls.name}: {cls.title}",
        "description": f"{cls.title} ({cls.dof} active DOF). {cls.description}".strip(),
        "type": "object",
        "properties": {
            "type": {"enum": [cls.name, cls.number, str(cls.number)]},
            "params": {"type": "object", "additionalProperties": False,
                       "properties": {p.name: _parameter(p) for p in cls.parameters}},
        },
        "required": ["type"],
        "additionalProperties": False,
    }


def _object(properties: dict, description: str) -> dict:
    return {"type": "object", "description": description, "properties": properties,
            "additionalProperties": False}


def robot_schema() -> dict:
    """The schema as a JSON-able dict."""
    placement = _object({"position": _vector(description="[m]"),
                         "euler": _vector(description="Euler angles [rad]")},
                        "a placement: position and Euler angles")
    nonnegative = {"type": "number", "minimum": 0}
    actuator = _object({
        "gear_ratio": {"type": "number", "not": {"const": 0}, "description": "G (motor rate = G · joint rate)"},
        "rotor_inertia": {**nonnegative, "description": "Jm, motor side [kg m^2]"},
        "viscous": {**nonnegative, "description": "B, motor side [N m s/rad]"},
        "coulomb": {**nonnegative, "description": "Coulomb friction, positive motion [N m]"},
        "coulomb_negative": {"type": ["number", "null"], "minimum": 0,
                             "description": "Coulomb friction, negative motion [N m] (null: as coulomb)"},
    }, "the actuator of one active joint")
    return {
        "$schema": DIALECT,
        "title": "MBMAP robot description",
        "description": f"format {FORMAT!r} version {VERSION}, SI units (m, rad, kg, s, N, N m); "
                       "see docs/file-format.md",
        "type": "object",
        "required": ["format", "version", "modules"],
        "additionalProperties": False,
        "properties": {
            "$schema": {"type": "string"},
            "format": {"const": FORMAT},
            "version": {"const": VERSION},
            "units": {"const": UNITS},
            "name": {"type": "string"},
            "modules": {"type": "array", "minItems": 1,
                        "items": {"oneOf": [_module(cls) for cls in all_types().values()]}},
            "connections": {"type": "array", "items": _vector(description="Euler angles [rad]"),
                            "description": "between consecutive modules (one fewer than modules)"},
            "base": placement,
            "tool": placement,
            "base_motion": _object({k: _vector() for k in ("omega", "omega_dot", "accel", "velocity",
                                                           "orientation")},
                                   "motion of the base: [rad/s], [rad/s^2], [m/s^2], [m/s]; "
                                   "orientation: constant X-Y-Z Euler angles [rad] of the "
                                   "platform the base stands on, in the world"),
            "gravity": _vector(description="[m/s^2]"),
            "payload": _object({"mass": {**nonnegative, "description": "[kg]"},
                                "com": _vector(description="[m]"),
                                "inertia": {"type": "array", "items": _vector(), "minItems": 3,
                                            "maxItems": 3, "description": "[kg m^2]"},
                                "force": _vector(description="[N]"),
                                "moment": _vector(description="[N m]")}, "the payload at the tool"),
            "actuators": {"oneOf": [{"type": "null"}, {"type": "array", "items": actuator}]},
        },
    }


def schema_text() -> str:
    """The schema as JSON text (indent 2, ends with a newline)."""
    return json.dumps(robot_schema(), indent=2, ensure_ascii=False) + "\n"
