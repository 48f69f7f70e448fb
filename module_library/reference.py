"""The module reference, generated from the registered module types' schemas:
`python -m module_library.reference > docs/modules.md`."""
from __future__ import annotations

import math

import numpy as np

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
             "mass, in the body frame), listed per module after its kinematic parameters; each "
             "module's table of body frames says which frame that is. Each figure is drawn from "
             "the module's own geometry by `docs/make_module_figures.py`.", "",
             "> **Default masses.** Every body of every module, housings and rotors included, "
             "carries a default mass and inertia (listed under *Bodies* per module) so that a "
             "new robot has plausible dynamics. When you enter published link data, set "
             "`link_data_only` = 1 on every module with a housing (prismatic, base_revolute, "
             "elbow_revolute, knuckle, wrist): the housing, welded to the module's input, then "
             "carries no mass, and the moving bodies hold exactly the data you enter for them. "
             "Enter every moving body your data describes, and set any moving body it does not "
             "describe to zero — otherwise its default mass is added to your links. The "
             "spherical shoulder's legs share leg 1's arc angles and link data unless "
             "`own_legs` = 1 gives legs 2 and 3 their own.", ""]
    for cls in all_types().values():
        lines += [f"## {cls.number} {cls.name} — {cls.title} ({cls.dof} DOF)", "", cls.description, ""]
        if cls.presets:
            lines += [f"Presets: {', '.join(cls.presets)}.", ""]
        lines += ["| parameter | default | bounds | description |", "|---|---|---|---|"]
        bodies = []
        for p in cls.parameters:
            if p.group == "kinematic" or p.choices:      # switches of the dynamics too
                lines.append(f"| `{p.name}` | {_value(p)} | {_bounds(p)} | {p.description} |")
            elif p.name.endswith("_mass"):
                bodies.append(f"`{p.name[:-5]}` ({p.description.split(':')[0]}, default {p.default:.3g} kg)")
        lines += ["", "Bodies: " + ", ".join(bodies) + ".", ""]
        lines += [f"![{cls.name}: frames and signs](figures/module_{cls.number}_{cls.name}.png)",
                  "", *_frames_table(cls), ""]
    return "\n".join(lines)


def _moved_by(cls, st) -> list:
    """Per body, the kinematic parameters that move its frame (its joint's placement in the
    parent frame), found by rebuilding the module with each parameter changed."""
    out = [[] for _ in st.bodies]
    base = cls.defaults()
    for p in cls.parameters:
        if p.group != "kinematic" or p.choices or p.name.endswith(("_min", "_max")):
            continue
        step = 0.01 if p.unit in ("m", "rad") else 0.0
        if not step:
            continue
        value = base[p.name] + step if base[p.name] + step <= p.upper else base[p.name] - step
        try:
            other = cls.build({p.name: value})
        except Exception:       # a changed value the module cannot build: not a frame parameter
            continue
        for b, (j0, j1) in enumerate(zip(st.joints, other.joints)):
            if not (np.allclose(j0.position, j1.position, atol=1e-12)
                    and np.allclose(j0.rotation, j1.rotation, atol=1e-12)):
                out[b].append(p.name)
    return out


def _vec(x) -> str:
    return "(" + ", ".join(f"{v:.4g}" for v in np.round(np.asarray(x, float), 12) + 0.0) + ")"


def _frames_table(cls) -> list:
    """Every body's frame: the frame of the joint that carries it, placed in its parent's
    frame at the defaults, and which parameters move it."""
    st = cls.build()
    moved = _moved_by(cls, st)
    rows = ["Body frames (the mass properties of a body are given in its frame, which is the "
            "frame of the joint carrying it; z is that joint's axis; at the defaults, joint "
            "coordinates zero):", "",
            "| body | joint | kind | parent | origin in the parent frame [m] | z axis in the parent frame | moves with |",
            "|---|---|---|---|---|---|---|"]
    for b, (body, j) in enumerate(zip(st.bodies, st.joints)):
        kind = ("active " if b in st.active_joints else "passive " if j.kind != "fixed" else "") + j.kind
        parent = "input frame I" if j.parent < 0 else st.bodies[j.parent].name
        rows.append(f"| {body.name} | {j.name} | {kind} | {parent} | {_vec(j.position)} | "
                    f"{_vec(np.asarray(j.rotation)[:, 2])} | {', '.join(moved[b]) or '—'} |")
    for cut in st.cuts:
        rows.append("")
        rows.append(f"Cut `{cut.name}` ({cut.kind}): side a = {st.bodies[cut.body_a].name}, "
                    f"side b = {st.bodies[cut.body_b].name}; its loads are those on side a "
                    "from side b.")
    return rows


if __name__ == "__main__":
    print(markdown())
