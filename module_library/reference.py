"""The module reference, generated from the registered module types' schemas:
`python -m module_library.reference > docs/modules.md`."""
from __future__ import annotations

import math

from .registry import all_types


def _value(p) -> str:
    if p.unit == "rad":
        return f"{math.degrees(p.default):.4g}°"
    return f"{p.default:.4g} {p.unit}".strip()


def _bounds(p) -> str:
    if p.choices:
        return " or ".join(f"{c:g}" for c in p.choices)
    if p.unit == "rad":
        return f"{math.degrees(p.lower):.4g}° … {math.degrees(p.upper):.4g}°"
    return f"{p.lower:.4g} … {p.upper:.4g} {p.unit}".strip()


def markdown() -> str:
    lines = ["# Module reference", "",
             "Generated from the module schemas (`python -m module_library.reference`). Values "
             "are SI inside; angles are shown here in degrees. Every body also has ten dynamic "
             "parameters (mass, centre of mass x/y/z and inertia Ixx … Iyz about the centre of "
             "mass, in the body frame), listed per module after its kinematic parameters.", ""]
    for cls in all_types().values():
        lines += [f"## {cls.number} {cls.name} — {cls.title} ({cls.dof} DOF)", "", cls.description, ""]
        if cls.presets:
            lines += [f"Presets: {', '.join(cls.presets)}.", ""]
        lines += ["| parameter | default | bounds | description |", "|---|---|---|---|"]
        bodies = []
        for p in cls.parameters:
            if p.group == "kinematic":
                lines.append(f"| `{p.name}` | {_value(p)} | {_bounds(p)} | {p.description} |")
            elif p.name.endswith("_mass"):
                bodies.append(f"`{p.name[:-5]}` ({p.description.split(':')[0]}, default {p.default:.3g} kg)")
        lines += ["", "Bodies: " + ", ".join(bodies) + ".", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown())
