"""Import a serial URDF as a chain of MBMAP modules: each revolute or continuous joint becomes
a `revolute` module (10), each prismatic joint a `prismatic` module (1), each fixed joint a
`constant_link` (0), all with general placement; every child link's inertial becomes the
module's body. The root link is fixed to the world (its inertial is not part of the arm).
URDF features MBMAP does not take — mimic, floating and planar joints, a link with more than
one child (a tree, not a chain) — are refused with a message naming the joint or link."""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET

import numpy as np

from mbmap.engine.errors import ProjectFileError
from mbmap.engine.model import Placement
from mbmap.engine.rotations import euler_xyz_from_matrix
from mbmap.module_library.schema import body_values
from mbmap.module_library.robot import ModuleSpec, RobotSpec


def _vec(text, n=3, where=""):
    try:
        v = [float(x) for x in (text or " ".join(["0"] * n)).split()]
    except ValueError:
        raise ProjectFileError(f"{where}: '{text}' is not {n} numbers") from None
    if len(v) != n or not all(math.isfinite(x) for x in v):
        raise ProjectFileError(f"{where}: expected {n} finite numbers, got '{text}'")
    return np.array(v)


def _rot_rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _origin(el, where):
    o = el.find("origin")
    if o is None:
        return np.zeros(3), np.eye(3)
    return _vec(o.get("xyz"), 3, where), _rot_rpy(*_vec(o.get("rpy"), 3, where))


def _align_z(axis):
    """A rotation whose z column is the unit vector `axis`."""
    z = axis / np.linalg.norm(axis)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _inertial(link, R=np.eye(3), p=np.zeros(3), where=""):
    """(mass, com (3,), inertia (3, 3)) of a link, in a frame F where link frame = F·(p, R)."""
    el = link.find("inertial") if link is not None else None
    if el is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    pos, rot = _origin(el, where)
    m_el = el.find("mass")
    mass = float(m_el.get("value", 0.0)) if m_el is not None else 0.0
    i = el.find("inertia")
    g = (lambda k: float(i.get(k, 0.0))) if i is not None else (lambda k: 0.0)
    I = np.array([[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")],
                  [g("ixz"), g("iyz"), g("izz")]])
    I = rot @ I @ rot.T                              # inertia axes -> link frame
    return mass, p + R @ pos, R @ I @ R.T


def _link_inertial(links, attachments, name, R, p, where):
    """The link's inertial with its fixed attachments merged, in the frame F of `_inertial`."""
    parts = [_inertial(links.get(name), R, p, where)]
    for a in attachments.get(name, []):
        pa, Ra = _origin(a, where)
        parts.append(_inertial(links.get(a.find("child").get("link")), R @ Ra, p + R @ pa, where))
    mass = sum(m for m, _, _ in parts)
    if mass <= 0:
        return 0.0, np.zeros(3), sum(I for _, _, I in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, I in parts:
        d = c - com
        inertia += I + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _euler(R):
    return tuple(float(a) if abs(a) > 1e-13 else 0.0 for a in euler_xyz_from_matrix(R))


def robot_from_urdf(path) -> RobotSpec:
    """A RobotSpec from the serial URDF at `path` (ProjectFileError for what it cannot take)."""
    path = os.fspath(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ProjectFileError(f"{path}: cannot read the URDF ({exc})") from None
    if root.tag != "robot":
        raise ProjectFileError(f"{path}: not a URDF (root element <{root.tag}>, expected <robot>)")
    links = {l.get("name"): l for l in root.findall("link")}
    joints = root.findall("joint")
    for j in joints:
        where = f"{path}: joint '{j.get('name')}'"
        if j.find("mimic") is not None:
            raise ProjectFileError(f"{where}: mimic joints are not supported")
        if j.get("type") in ("floating", "planar"):
            raise ProjectFileError(f"{where}: {j.get('type')} joints are not supported")
        if j.find("parent") is None or j.find("child") is None:
            raise ProjectFileError(f"{where}: needs a parent and a child link")
    parents = {j.find("parent").get("link") for j in joints}
    # Fixed joints to links that carry nothing further are attachments (frames, housings):
    # their inertials merge into the link they hang on.
    attachments, children = {}, {}
    for j in joints:
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        if j.get("type") == "fixed" and child not in parents:
            attachments.setdefault(parent, []).append(j)
            continue
        if parent in children:
            raise ProjectFileError(f"{path}: link '{parent}' has more than one child joint "
                                   "(a tree): only serial chains are imported")
        children[parent] = j
    child_links = {j.find("child").get("link") for j in joints}
    roots = [n for n in links if n not in child_links]
    if len(roots) != 1:
        raise ProjectFileError(f"{path}: expected one root link, found {roots}")
    modules, link, carry = [], roots[0], (np.zeros(3), np.eye(3))  # placement still to apply
    while link in children:
        j = children[link]
        name, kind = j.get("name"), j.get("type")
        where = f"{path}: joint '{name}'"
        pos, rot = _origin(j, where)
        pos, rot = carry[0] + carry[1] @ pos, carry[1] @ rot
        child = links.get(j.find("child").get("link"))
        lim = j.find("limit")
        lo = float(lim.get("lower", -math.pi)) if lim is not None else -math.pi
        hi = float(lim.get("upper", math.pi)) if lim is not None else math.pi
        if kind == "fixed":
            m, c, I = _link_inertial(links, attachments, child.get("name"), rot, pos, where)
            modules.append(ModuleSpec("constant_link", {
                "out_x": pos[0], "out_y": pos[1], "out_z": pos[2],
                **dict(zip(("out_a", "out_b", "out_c"), _euler(rot))), **body_values("link", m, c, I)}))
            carry = (np.zeros(3), np.eye(3))
        elif kind in ("revolute", "continuous", "prismatic"):
            axis = _vec(j.find("axis").get("xyz") if j.find("axis") is not None else "1 0 0", 3, where)
            if np.linalg.norm(axis) < 1e-12:
                raise ProjectFileError(f"{where}: zero joint axis")
            if kind == "continuous":
                lo, hi = -math.pi, math.pi
            if kind == "prismatic":
                m, c, I = _link_inertial(links, attachments, child.get("name"), np.eye(3),
                                         np.zeros(3), where)
                d = axis / np.linalg.norm(axis)
                modules.append(ModuleSpec("prismatic", {
                    "joint_x": pos[0], "joint_y": pos[1], "joint_z": pos[2],
                    **dict(zip(("joint_a", "joint_b", "joint_c"), _euler(rot))),
                    "dir_x": d[0], "dir_y": d[1], "dir_z": d[2], "stroke_min": lo,
                    "stroke_max": hi, "out_z": 0.0, **body_values("housing", 0, np.zeros(3), np.zeros((3, 3))),
                    **body_values("slider", m, c, I)}))
                carry = (np.zeros(3), np.eye(3))
            else:
                A = _align_z(axis)                    # joint frame z along the URDF axis
                m, c, I = _link_inertial(links, attachments, child.get("name"), A.T,
                                         np.zeros(3), where)
                modules.append(ModuleSpec("revolute", {
                    "joint_x": pos[0], "joint_y": pos[1], "joint_z": pos[2],
                    **dict(zip(("joint_a", "joint_b", "joint_c"), _euler(rot @ A))),
                    "out_x": 0.0, "out_y": 0.0, "out_z": 0.0,
                    **dict(zip(("out_a", "out_b", "out_c"), _euler(A.T))),
                    "q_min": lo, "q_max": hi, **body_values("rotor", m, c, I)}))
                carry = (np.zeros(3), np.eye(3))
        else:
            raise ProjectFileError(f"{where}: joint type '{kind}' is not supported")
        link = j.find("child").get("link")
    if not modules:
        raise ProjectFileError(f"{path}: the URDF has no joints")
    # The tool: the chain's last link's fixed attachment named 'tool', or its only one.
    ends = attachments.get(link, [])
    named = [a for a in ends if a.find("child").get("link") == "tool"]
    tool = named[0] if named else (ends[0] if len(ends) == 1 else None)
    placement = Placement()
    if tool is not None:
        tp, tr = _origin(tool, f"{path}: joint '{tool.get('name')}'")
        placement = Placement(tuple(float(x) for x in tp), _euler(tr))
    return RobotSpec(tuple(modules), name=root.get("name", "urdf robot"), tool=placement)
