"""Which result arrays can be plotted, as named curves in designer units (no Qt, no physics:
columns of the engine's result arrays, scaled to the Units preference, and vector magnitudes)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import units


@dataclass(frozen=True)
class Curve:
    key: str          # unique, stable across edits of the same robot ("effort/1_base_revolute/turn")
    group: str        # the plot it goes in
    label: str        # legend text
    unit: str         # display unit
    values: np.ndarray  # (N,)


# group -> short axis label
AXIS = {"Actuator efforts": "effort", "Motor-side efforts": "motor",
        "Rigid-body efforts": "rigid", "Joint positions": "q", "Joint velocities": "qd",
        "Joint accelerations": "qdd", "Actuator power": "power", "Pin forces": "pin force",
        "Pin moments": "pin moment", "Interface forces": "interface F",
        "Interface moments": "interface M",
        "Closure residual": "residual", "Angular closure residual": "residual",
        "Closure conditioning": "cond.", "Energy": "energy",
        "Tool position": "tool"}
GROUPS = ("Actuator efforts", "Motor-side efforts", "Rigid-body efforts", "Joint positions",
          "Joint velocities", "Joint accelerations", "Actuator power", "Pin forces",
          "Pin moments", "Interface forces", "Interface moments", "Closure residual",
          "Angular closure residual", "Closure conditioning", "Energy", "Tool position")
DEFAULT_GROUPS = ("Actuator efforts", "Joint positions", "Actuator power", "Pin forces",
                  "Pin moments")


def short_label(name: str) -> str:
    """'2_seven_bar/A' -> '2 A' (module number and joint or cut); '3_wrist' -> '3 wrist'."""
    module, _, part = name.partition("/")
    number, _, type_name = module.partition("_")
    return f"{number} {part}" if part else f"{number} {type_name}"


def curves(result) -> list[Curve]:
    """Every plottable curve of an engine Result, in group order."""
    a, lab, ju = result.arrays, result.labels, result.joint_units
    out: list[Curve] = []
    active = lab.get("active", [f"joint {k + 1}" for k in range(a["q"].shape[1])])
    for field, group in (("effort", "Actuator efforts"), ("effort_motor", "Motor-side efforts"),
                         ("effort_rigid", "Rigid-body efforts")):
        if field in a:              # results stored by an older MBMAP may lack the last two
            for j, name in enumerate(active):
                out.append(Curve(f"{field}/{name}", group, short_label(name),
                                 units.effort_unit(ju[j]), a[field][:, j]))
    for d, (field, group) in enumerate((("q", "Joint positions"), ("qd", "Joint velocities"),
                                        ("qdd", "Joint accelerations"))):
        for j, name in enumerate(active):
            u, f = units.joint_display(ju[j], d)
            out.append(Curve(f"{field}/{name}", group, short_label(name), u, a[field][:, j] * f))
    for j, name in enumerate(active):
        out.append(Curve(f"power/{name}", "Actuator power", short_label(name), "W",
                         a["power"][:, j]))
    for c, name in enumerate(lab.get("cuts", [])):
        values, unit, axis_cut = units.cut_load(a, c)     # axis cuts: moment, cut joint frame
        key, group, size = ("pin_moment", "Pin moments", "|M|") if axis_cut else \
            ("pin", "Pin forces", "|F|")
        out.append(Curve(f"{key}/{name}/{size}", group, f"{short_label(name)} {size}", unit,
                         np.linalg.norm(values, axis=1)))
        axes = "xy" if axis_cut else ("xz" if values.shape[1] == 2 else "xyz")   # xyz: ball cuts
        for k, axis in enumerate(axes):
            out.append(Curve(f"{key}/{name}/{axis}", group, f"{short_label(name)} {axis}", unit,
                             values[:, k]))
    for field, group, unit in (("interface_force", "Interface forces", "N"),
                               ("interface_moment", "Interface moments", "N m")):
        for m, name in enumerate(lab.get("modules", [])):
            v = a[field][:, m]
            out.append(Curve(f"{field}/{name}/||", group, f"{short_label(name)} |{unit[0]}|", unit,
                             np.linalg.norm(v, axis=1)))
            for k, axis in enumerate("xyz"):
                out.append(Curve(f"{field}/{name}/{axis}", group, f"{short_label(name)} {axis}",
                                 unit, v[:, k]))
    length, to_length = units.display("m")
    out.append(Curve("closure_residual", "Closure residual", "largest residual", length,
                     a["closure_residual"] * to_length))
    if "closure_residual_angle" in a:
        angle, to_angle = units.display("rad")
        out.append(Curve("closure_residual_angle", "Angular closure residual",
                         "largest angular residual", angle, a["closure_residual_angle"] * to_angle))
    out.append(Curve("closure_condition", "Closure conditioning", "condition number", "",
                     a["closure_condition"]))
    for field, label in (("kinetic_energy", "kinetic"), ("potential_energy", "potential")):
        out.append(Curve(field, "Energy", label, "J", a[field]))
    for k, axis in enumerate("xyz"):
        out.append(Curve(f"tool/{axis}", "Tool position", axis, length,
                         a["tool_position"][:, k] * to_length))
    return out


def default_checked(curve: Curve, has_loops: bool) -> bool:
    """Curves shown before the designer chooses."""
    if curve.group not in DEFAULT_GROUPS:
        return False
    if curve.group in ("Pin forces", "Pin moments"):
        return curve.key.endswith(("|F|", "|M|"))
    return True
