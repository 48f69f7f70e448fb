"""Designer units at the edge of the GUI: SI inside, degrees and millimetres on screen.

`display(unit)` gives the on-screen unit and the factor from SI: shown = SI * factor.
"""
from __future__ import annotations

import math

_DISPLAY = {
    "rad": ("°", 180.0 / math.pi),
    "rad/s": ("°/s", 180.0 / math.pi),
    "rad/s^2": ("°/s²", 180.0 / math.pi),
    "m": ("mm", 1000.0),
    "m/s": ("mm/s", 1000.0),
    "m/s^2": ("mm/s²", 1000.0),
    "kg m^2": ("kg m²", 1.0),
    "m/s²": ("m/s²", 1.0),
}


def display(unit: str) -> tuple[str, float]:
    """(label shown to the designer, factor from SI) for an SI unit string."""
    return _DISPLAY.get(unit, (unit, 1.0))


def to_display(value: float, unit: str) -> float:
    return float(value) * display(unit)[1]


def from_display(value: float, unit: str) -> float:
    return float(value) / display(unit)[1]


def joint_display(joint_unit: str, derivative: int = 0) -> tuple[str, float]:
    """Display unit of a joint quantity: joint_unit 'rad' or 'm', derivative 0 (q), 1 (qd), 2 (qdd)."""
    suffix = ("", "/s", "/s^2")[derivative]
    return display(joint_unit + suffix)


def effort_unit(joint_unit: str) -> str:
    """Effort unit of a joint: N m for a revolute joint, N for a prismatic one."""
    return "N" if joint_unit == "m" else "N m"


def decimals_for(unit: str) -> int:
    """Spin-box decimals suited to a display unit."""
    return {"°": 2, "mm": 2, "kg": 4, "kg m²": 6, "": 4}.get(unit, 4)


def fmt(value: float, unit: str = "", digits: int = 4) -> str:
    """A number with its unit for labels and tooltips."""
    text = f"{value:.{digits}g}"
    return f"{text} {unit}".strip()


def cut_load(arrays: dict, c: int):
    """(values (N, 2), unit, is_axis_cut) of cut c: an axis cut's constraint moment [N m]
    (pin_moment, force identically zero), else the cut force [N] (pin_force)."""
    force = arrays["pin_force"][:, c]
    moment = arrays["pin_moment"][:, c] if "pin_moment" in arrays else None
    if moment is not None and moment.any() and not force.any():
        return moment, "N m", True
    return force, "N", False
