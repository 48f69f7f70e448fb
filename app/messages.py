"""Errors and warnings as the window shows them: in the Units preference, composed from the
facts the engine's exceptions carry (engine.errors.FACTS: module, parameter, joint, quantity,
value, limit, unit, time), never by reading the message text. An exception without the facts
needed is shown with its own message."""
from __future__ import annotations

from . import units

_LIMIT_QUANTITIES = ("position", "velocity", "acceleration")


def display_message(exc) -> str:
    """`exc`'s message in display units (str(exc) when its facts do not say enough)."""
    quantity, value, limit, unit = (getattr(exc, k, None)
                                    for k in ("quantity", "value", "limit", "unit"))
    if quantity == "closure residual" and None not in (value, unit):
        return _closure_message(exc)
    if None in (quantity, value, limit, unit):
        return str(exc)
    above = abs(value) > abs(limit) if quantity in ("velocity", "acceleration") else value > limit
    shown_value, shown_limit = units.show(value, unit), units.show(limit, unit)
    if quantity in _LIMIT_QUANTITIES:
        side = "" if quantity != "position" else ("upper " if above else "lower ")
        joint = f"joint '{exc.joint}': " if getattr(exc, "joint", None) else ""
        when = f" at t = {exc.time:.6g} s" if getattr(exc, "time", None) is not None else ""
        verb = "exceeds" if above else "is below"
        return f"{joint}{quantity} {shown_value} {verb} the {side}limit {shown_limit}{when}"
    if quantity == "parameter" and getattr(exc, "parameter", None):
        where = f"module {exc.module + 1}: " if getattr(exc, "module", None) is not None else ""
        if getattr(exc, "limit_of", None):
            return (f"{where}parameter '{exc.parameter}' = {shown_value} exceeds "
                    f"'{exc.limit_of}' = {shown_limit}")
        side = "above its upper" if above else "below its lower"
        return (f"{where}parameter '{exc.parameter}' = {shown_value} is outside its bounds "
                f"({side} bound {shown_limit})")
    return str(exc)


def _closure_message(exc) -> str:
    """A loop that cannot close, with its residual in display units."""
    where = f"module {exc.module + 1}: " if getattr(exc, "module", None) is not None else ""
    when = f" at t = {exc.time:.6g} s" if getattr(exc, "time", None) is not None else ""
    return (f"{where}the loop cannot close{when} (closure residual "
            f"{units.show(exc.value, exc.unit, 3)}): links too short or the motion leaves the "
            "mechanism's range")
