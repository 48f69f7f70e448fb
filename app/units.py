"""Designer units at the edge of the GUI: SI inside, the designer's units on screen.

The Units preference chooses the length unit (mm or m) and the angle unit (deg or rad) of
every form, table, plot, summary and message; `display(si_unit)` gives the on-screen unit and
the factor from SI (shown = SI * factor). Typed text is read by `parse`: a number, optionally
followed by a unit of the same kind ("0.2 m", "200 mm", "15 deg", "0.3 rad", "1.2 kg"),
converted to SI; without a unit it is in the field's shown unit. A decimal comma ("2,5") is read
as a decimal point; text with both a comma and a dot, or several commas, is refused (thousands
separators are not accepted: "1,000" could mean 1 or 1000). No eval: the number is read by
float(), the unit looked up in `UNITS`.
"""
from __future__ import annotations

import math
import re

# symbol -> (SI unit, factor to SI): value_SI = value * factor
UNITS = {
    "m": ("m", 1.0), "mm": ("m", 1e-3), "cm": ("m", 1e-2), "um": ("m", 1e-6), "µm": ("m", 1e-6),
    "rad": ("rad", 1.0), "deg": ("rad", math.pi / 180), "°": ("rad", math.pi / 180),
    "m/s": ("m/s", 1.0), "mm/s": ("m/s", 1e-3),
    "m/s^2": ("m/s^2", 1.0), "m/s²": ("m/s^2", 1.0), "mm/s^2": ("m/s^2", 1e-3),
    "mm/s²": ("m/s^2", 1e-3),
    "rad/s": ("rad/s", 1.0), "deg/s": ("rad/s", math.pi / 180), "°/s": ("rad/s", math.pi / 180),
    "rad/s^2": ("rad/s^2", 1.0), "rad/s²": ("rad/s^2", 1.0),
    "deg/s^2": ("rad/s^2", math.pi / 180), "deg/s²": ("rad/s^2", math.pi / 180),
    "°/s²": ("rad/s^2", math.pi / 180), "°/s^2": ("rad/s^2", math.pi / 180),
    "kg": ("kg", 1.0), "g": ("kg", 1e-3),
    "kg m^2": ("kg m^2", 1.0), "kg m²": ("kg m^2", 1.0), "kg mm^2": ("kg m^2", 1e-6),
    "kg mm²": ("kg m^2", 1e-6), "g mm^2": ("kg m^2", 1e-9), "g mm²": ("kg m^2", 1e-9),
    "s": ("s", 1.0), "ms": ("s", 1e-3), "Hz": ("Hz", 1.0),
    "N": ("N", 1.0), "N m": ("N m", 1.0), "Nm": ("N m", 1.0), "W": ("W", 1.0), "J": ("J", 1.0),
}
# spellings of an SI unit string -> its key in UNITS ("m/s²", gravity and base acceleration,
# is always shown in m/s², whatever the length unit)
_SI_ALIASES = {"rad/s²": "rad/s^2", "kg m²": "kg m^2"}

LENGTHS = ("mm", "m")
ANGLES = ("deg", "rad")
DEFAULT = {"length": "mm", "angle": "deg"}
_preference = dict(DEFAULT)

# shown symbol of each SI unit for each preference
_LENGTH_SHOWN = {"mm": {"m": "mm", "m/s": "mm/s", "m/s^2": "mm/s²"},
                 "m": {"m": "m", "m/s": "m/s", "m/s^2": "m/s²"}}
_ANGLE_SHOWN = {"deg": {"rad": "°", "rad/s": "°/s", "rad/s^2": "°/s²"},
                "rad": {"rad": "rad", "rad/s": "rad/s", "rad/s^2": "rad/s²"}}


class UnitError(ValueError):
    """Typed text that is not a number in a unit of the right kind (the message says why)."""


def set_preference(length: str | None = None, angle: str | None = None) -> None:
    """The Units preference: length 'mm' or 'm', angle 'deg' or 'rad'."""
    if length is not None:
        if length not in LENGTHS:
            raise ValueError(f"length unit {length!r}: one of {', '.join(LENGTHS)}")
        _preference["length"] = length
    if angle is not None:
        if angle not in ANGLES:
            raise ValueError(f"angle unit {angle!r}: one of {', '.join(ANGLES)}")
        _preference["angle"] = angle


def preference() -> dict:
    """{'length': 'mm' | 'm', 'angle': 'deg' | 'rad'}."""
    return dict(_preference)


def _si_key(unit: str) -> str:
    return _SI_ALIASES.get(unit, unit)


def display(unit: str) -> tuple[str, float]:
    """(label shown to the designer, factor from SI) for an SI unit string."""
    key = _si_key(unit)
    shown = (_LENGTH_SHOWN[_preference["length"]].get(key)
             or _ANGLE_SHOWN[_preference["angle"]].get(key))
    if shown is None:
        return ("kg m²" if key == "kg m^2" else unit), 1.0
    if unit == "m/s²":
        return unit, 1.0
    return shown, 1.0 / UNITS[shown][1]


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
    return {"°": 2, "mm": 2, "m": 5, "rad": 5, "kg": 4, "kg m²": 6, "": 4}.get(unit, 4)


def fmt(value: float, unit: str = "", digits: int = 4) -> str:
    """A number with its unit for labels and tooltips."""
    text = f"{value:.{digits}g}"
    return f"{text}{unit}" if unit.startswith("°") else f"{text} {unit}".strip()


def show(value_si: float, si_unit: str, digits: int = 6) -> str:
    """An SI value as the designer reads it: '1.4004 rad' -> '80.24 °' (degrees preferred)."""
    shown, factor = display(si_unit)
    return fmt(float(value_si) * factor, shown, digits)


_NUMBER = re.compile(r"\s*([-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def parse(text: str, si_unit: str) -> float:
    """The SI value of typed `text` for a quantity in `si_unit` (UnitError with the reason)."""
    raw = text.strip()
    if raw.count(",") > 1 or ("," in raw and "." in raw):
        raise UnitError(f"'{text}': use one decimal separator and no thousands separator "
                        "(e.g. 2.5 or 2,5)")
    m = _NUMBER.fullmatch(raw.replace(",", "."))
    if m is None:
        raise UnitError(f"'{text}' is not a number")
    value, unit = float(m.group(1)), m.group(2).strip()
    shown, factor = display(si_unit)
    if not unit or unit == shown:
        return value / factor
    if unit not in UNITS:
        raise UnitError(f"'{text}': unknown unit '{unit}' (this field is in {shown})")
    kind, to_si = UNITS[unit]
    if kind != _si_key(si_unit):
        raise UnitError(f"'{text}': '{unit}' is not a unit of this field's quantity "
                        f"(it is in {shown})")
    return value * to_si


def cut_load(arrays: dict, c: int):
    """(values (N, k), unit, is_axis_cut) of cut c: an axis cut's constraint moment (x, y)
    [N m] (pin_moment, force identically zero), else the cut force [N] (pin_force: (x, z), or
    (x, y, z) in a model with point cuts)."""
    force = arrays["pin_force"][:, c]
    moment = arrays["pin_moment"][:, c] if "pin_moment" in arrays else None
    if moment is not None and moment.any() and not force.any():
        return moment, "N m", True
    return force, "N", False
