"""Export a robot to MJCF (MuJoCo): nested bodies with MBMAP's frames, hinge and slide joints
with MBMAP's coordinates, explicit inertials, capsules along each body's drawn segments (no
contacts), a motor on every active joint and redundantly actuated joint, and each closed loop's cut closed by an
`<equality><connect>` constraint at the cut point (planar and axis cuts alike: for an axis cut,
points one unit along both axes must meet). Gravity as in the robot. Inertials as projects.export_inertia writes them: a massless
moving body (the cross of a universal joint, the inner links of a ball joint) gets a
negligible placeholder mass and inertia, which MuJoCo requires of every moving body."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
from scipy.spatial.transform import Rotation

from mbmap.engine.model import FIXED, REVOLUTE, Model
from mbmap.engine.kinematics import zero_placement

from .atomic import atomic_path
from .export_check import check_loads
from .export_inertia import exported_inertial
from .urdf import link_name



def _f(values) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.atleast_1d(values))


def _quat(R) -> str:
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return _f([w, x, y, z])


def to_mjcf(model: Model, name: str = "robot", *, timestep: float = 1e-3) -> str:
    root = ET.Element("mujoco", model=link_name(name))
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    ET.SubElement(root, "option", gravity=_f(model.gravity), timestep=f"{timestep:g}",
                  integrator="RK4")
    world = ET.SubElement(root, "worldbody")
    base = ET.SubElement(world, "body", name="base", pos=_f(model.base_position),
                         quat=_quat(model.base_rotation))
    elements = {-1: base}
    names = [link_name(b) for b in model.body_names]
    for b in range(model.n_bodies):
        pos, R = zero_placement(model, b)
        body = ET.SubElement(elements[int(model.parent[b])], "body", name=names[b], pos=_f(pos),
                             quat=_quat(R))
        elements[b] = body
        if model.kind[b] != FIXED:
            i = model.coord[b]
            attrs = {"name": f"{names[b]}_joint", "type": "hinge" if model.kind[b] == REVOLUTE else "slide",
                     "axis": _f([0, 0, 1] if model.kind[b] == REVOLUTE else model.axis[b])}
            lo, hi = model.coord_lower[i], model.coord_upper[i]
            if np.isfinite(lo) and np.isfinite(hi):
                attrs["range"] = _f([lo, hi])
            ET.SubElement(body, "joint", **attrs)
        inertial = exported_inertial(model, b)
        if not inertial.empty:
            I = inertial.inertia
            ET.SubElement(body, "inertial", pos=_f(inertial.com), mass=f"{inertial.mass:.17g}",
                          fullinertia=_f([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]))
            if inertial.note:
                body.append(ET.Comment(f" {inertial.note} "))
        pts = model.sketch[b]
        for a, c in zip(pts[:-1], pts[1:]):
            if np.linalg.norm(c - a) > 1e-9:
                ET.SubElement(body, "geom", type="capsule", fromto=_f(np.concatenate([a, c])),
                              size=f"{float(model.radius[b]):.6g}", contype="0", conaffinity="0")
    ET.SubElement(elements[model.tool_body], "site", name="tool", pos=_f(model.tool_position),
                  quat=_quat(model.tool_rotation))
    equality = ET.SubElement(root, "equality")
    for info in model.modules:
        for cut in info.structure.cuts:
            cname = link_name(f"{info.name}/{cut.name}")
            for side, body, point in (("a", cut.body_a, cut.point_a), ("b", cut.body_b, cut.point_b)):
                ET.SubElement(elements[info.bodies[body]], "site", name=f"{cname}_{side}",
                              pos=_f(point))
            ET.SubElement(equality, "connect", name=cname, site1=f"{cname}_a", site2=f"{cname}_b",
                          solref="0.002 1", solimp="0.99 0.999 0.0001")
    actuators = ET.SubElement(root, "actuator")
    for i in range(model.n_active):
        b = model.coord_body[i]
        ET.SubElement(actuators, "motor", name=f"{names[b]}_motor", joint=f"{names[b]}_joint")
    for info in model.modules:                       # redundant actuators (engine.redundant)
        for k in info.structure.redundant:
            b = info.bodies[k]
            ET.SubElement(actuators, "motor", name=f"{names[b]}_motor", joint=f"{names[b]}_joint")
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def export_mjcf(model: Model, path, name: str = "robot", *, check: bool = True) -> None:
    """Write the MJCF atomically; with `check`, MuJoCo (when installed) must compile it first."""
    text = to_mjcf(model, name)
    with atomic_path(path, "MJCF") as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        if check:
            check_loads(tmp, path, "MJCF")
