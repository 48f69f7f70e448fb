"""Export a robot to URDF: links with inertials and simple visual geometry (cylinders along
each body's drawn segments, as in the 3D view), joints with limits, and a `tool` link. URDF
cannot express closed loops: a robot with closed-chain modules is exported as its open tree
(the loops cut as MBMAP cuts them), with a fixed frame on each side of every cut and a sidecar
JSON file (`OUT.loops.json`) — repeated as XML comments — saying which frames must coincide and
how (planar: in the module's plane; axis: their z axes aligned).

Joint coordinates equal MBMAP's: a revolute joint's offset is folded into its origin. Names:
MBMAP body names with '/' -> '__'; the base link is `base`, the world placement is `world` ->
`base` (fixed).

The ROS flavour (`ros=True`) follows ROS-Industrial conventions (REP 199): the root link is
`base_link`, the tool frame `tool0`, names use single underscores only (every run of other
characters becomes one '_'), and visuals carry named materials (moving bodies orange, housings
grey). Joint position limits come from the joint data as in the plain flavour."""
from __future__ import annotations

import json
import math
import os
import re
import xml.etree.ElementTree as ET

import numpy as np

from mbmap.engine.errors import ProjectFileError
from mbmap.engine.model import FIXED, PRISMATIC, REVOLUTE, Model
from mbmap.engine.kinematics import zero_placement

from .atomic import atomic_path
from .export_check import check_loads
from .export_inertia import exported_inertial

JOINT_EFFORT, JOINT_VELOCITY = 1e6, 1e3     # URDF requires them; MBMAP does not limit them


def link_name(text: str) -> str:
    """The URDF link name of an MBMAP body or frame name."""
    return text.replace("/", "__").replace(" ", "_")


def ros_name(text: str) -> str:
    """The ROS-flavour name: letters, digits and single underscores."""
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_") or "robot"


MATERIALS = {"mbmap_moving": "0.93 0.55 0.13 1", "mbmap_fixed": "0.55 0.57 0.6 1"}


def rpy(R) -> tuple:
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation (3, 3)."""
    R = np.asarray(R, float)
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        roll = math.atan2(R[2, 1], R[2, 2])
        yaw = math.atan2(R[1, 0], R[0, 0])
    else:
        roll, yaw = math.atan2(-R[1, 2], R[1, 1]), 0.0
    return roll, pitch, yaw


def _fmt(values) -> str:
    return " ".join(f"{float(v):.17g}" for v in values)


def _origin(parent, position, rotation):
    ET.SubElement(parent, "origin", xyz=_fmt(position), rpy=_fmt(rpy(rotation)))


def _inertial(link, inertial):
    el = ET.SubElement(link, "inertial")
    ET.SubElement(el, "origin", xyz=_fmt(inertial.com), rpy="0 0 0")
    ET.SubElement(el, "mass", value=f"{inertial.mass:.17g}")
    I = inertial.inertia
    ET.SubElement(el, "inertia", ixx=f"{I[0, 0]:.17g}", ixy=f"{I[0, 1]:.17g}", ixz=f"{I[0, 2]:.17g}",
                  iyy=f"{I[1, 1]:.17g}", iyz=f"{I[1, 2]:.17g}", izz=f"{I[2, 2]:.17g}")


def _visuals(link, points, radius, material=None):
    for a, b in zip(points[:-1], points[1:]):
        d = b - a
        length = float(np.linalg.norm(d))
        if length < 1e-9:
            continue
        z = d / length
        x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
        x /= np.linalg.norm(x)
        R = np.column_stack([x, np.cross(z, x), z])
        vis = ET.SubElement(link, "visual")
        _origin(vis, 0.5 * (a + b), R)
        geo = ET.SubElement(vis, "geometry")
        ET.SubElement(geo, "cylinder", radius=f"{radius:.6g}", length=f"{length:.6g}")
        if material is not None:
            ET.SubElement(vis, "material", name=material)


def _fixed(robot, name, parent, position, rotation):
    ET.SubElement(robot, "link", name=name)
    j = ET.SubElement(robot, "joint", name=f"{name}_joint", type="fixed")
    _origin(j, position, rotation)
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=name)


def to_urdf(model: Model, name: str = "robot", *, ros: bool = False,
            limits: tuple | None = None) -> tuple[str, dict]:
    """(URDF text, loops description) of an assembled model; `ros`: the ROS flavour.
    `limits`: (effort, velocity), each (n_active,), the active joints' joint-side limits
    [N m or N; rad/s or m/s] written in their <limit>; without them, and for passive joints,
    placeholders that limit nothing (JOINT_EFFORT, JOINT_VELOCITY)."""
    named = ros_name if ros else link_name
    base, tool = ("base_link", "tool0") if ros else ("base", "tool")
    robot = ET.Element("robot", name=named(name))
    if ros:
        for material, rgba in MATERIALS.items():
            ET.SubElement(ET.SubElement(robot, "material", name=material), "color", rgba=rgba)
    ET.SubElement(robot, "link", name="world")
    ET.SubElement(robot, "link", name=base)
    j = ET.SubElement(robot, "joint", name="base_placement", type="fixed")
    _origin(j, model.base_position, model.base_rotation)
    ET.SubElement(j, "parent", link="world")
    ET.SubElement(j, "child", link=base)
    links = [named(b) for b in model.body_names]
    clash = next((n for n in links if links.count(n) > 1), None)
    if clash is not None:
        raise ProjectFileError(f"URDF export: two bodies would both be named {clash!r}; rename a "
                               "module so that its body names differ in letters or digits")
    for b, lname in enumerate(links):
        link = ET.SubElement(robot, "link", name=lname)
        inertial = exported_inertial(model, b)
        _inertial(link, inertial)
        if inertial.note:
            link.append(ET.Comment(f" {inertial.note} "))
        if len(model.sketch[b]) > 1:
            material = None if not ros else "mbmap_fixed" if model.kind[b] == FIXED else "mbmap_moving"
            _visuals(link, model.sketch[b], float(model.radius[b]), material)
        kind = model.kind[b]
        jt = {FIXED: "fixed", REVOLUTE: "revolute", PRISMATIC: "prismatic"}[kind]
        joint = ET.SubElement(robot, "joint", name=f"{lname}_joint", type=jt)
        _origin(joint, *zero_placement(model, b))
        ET.SubElement(joint, "parent", link=base if model.parent[b] < 0 else links[model.parent[b]])
        ET.SubElement(joint, "child", link=lname)
        if kind != FIXED:
            ET.SubElement(joint, "axis", xyz=_fmt([0, 0, 1] if kind == REVOLUTE else model.axis[b]))
            i = model.coord[b]
            lo, hi = model.coord_lower[i], model.coord_upper[i]
            effort, velocity = ((limits[0][i], limits[1][i]) if limits is not None
                                and i < model.n_active else (JOINT_EFFORT, JOINT_VELOCITY))
            attrs = {"effort": f"{effort:.6g}", "velocity": f"{velocity:.6g}"}
            if kind == REVOLUTE and not (np.isfinite(lo) and np.isfinite(hi)):
                joint.set("type", "continuous")
            else:
                attrs.update(lower=f"{lo:.17g}", upper=f"{hi:.17g}")
            ET.SubElement(joint, "limit", **attrs)
    _fixed(robot, tool, links[model.tool_body], model.tool_position, model.tool_rotation)
    loops = {"format": "mbmap-urdf-loops", "version": 1, "cuts": [],
             "redundant_actuators": [f"{links[info.bodies[k]]}_joint" for info in model.modules
                                     for k in info.structure.redundant]}
    for info in model.modules:
        for cut in info.structure.cuts:
            frames = []
            for side, body, point in (("a", cut.body_a, cut.point_a), ("b", cut.body_b, cut.point_b)):
                frame = named(f"{info.name}/cut_{cut.name}_{side}")
                g = info.bodies[body]
                if cut.through_points:
                    _fixed(robot, frame, links[g], point, np.eye(3))
                else:       # a frame at the body origin (the centre) with z along the axis
                    z = np.asarray(point, float)
                    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
                    x /= np.linalg.norm(x)
                    _fixed(robot, frame, links[g], np.zeros(3), np.column_stack([x, np.cross(z, x), z]))
                frames.append(frame)
            plane = None
            if cut.kind == "planar":
                base_link = base if info.input_body < 0 else links[info.input_body]
                plane = {"frame_link": base_link, "position": info.input_position.tolist(),
                         "rotation": info.input_rotation.tolist(),
                         "normal_in_frame": info.input_rotation[:, 1].tolist()}
            loops["cuts"].append({
                "module": info.name, "cut": cut.name, "kind": cut.kind,
                "frame_a": frames[0], "frame_b": frames[1],
                "meaning": ("the origins of frame_a and frame_b coincide in the module plane "
                            "(the plane through the module input frame normal to its y axis)"
                            if cut.kind == "planar" else
                            "the origins of frame_a and frame_b coincide (a ball joint)"
                            if cut.kind == "point" else
                            "the z axes of frame_a and frame_b coincide (both through the centre)"),
                "module_plane": plane,
                "passive_joints": [f"{links[model.coord_body[i]]}_joint" for i in info.passive]})
    for c in loops["cuts"]:
        robot.append(ET.Comment(f" loop closure: {c['module']} cut {c['cut']} ({c['kind']}): "
                                f"{c['meaning']}: {c['frame_a']} == {c['frame_b']} "))
    ET.indent(robot)
    return ET.tostring(robot, encoding="unicode", xml_declaration=True) + "\n", loops


def export_urdf(model: Model, path, name: str = "robot", *, check: bool = True,
                ros: bool = False, limits: tuple | None = None) -> list[str]:
    """Write the URDF (and, for closed chains, `<path>.loops.json`) atomically; returns paths.
    With `check`, MuJoCo and Pinocchio (those installed) must load it first; `ros`: the ROS
    flavour."""
    text, loops = to_urdf(model, name, ros=ros, limits=limits)
    written = [os.fspath(path)]
    with atomic_path(path, "URDF") as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        if check:
            check_loads(tmp, path, "URDF")
    if loops["cuts"]:
        side = os.fspath(path) + ".loops.json"      # with the joints driven beyond the active ones
        with atomic_path(side, "loop description") as tmp:
            with open(tmp, "w", encoding="utf-8") as f:
                json.dump(loops, f, indent=2)
                f.write("\n")
        written.append(side)
    return written
