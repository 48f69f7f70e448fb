"""Module 10, a revolute joint with general placement (beyond the seed's list): the joint
frame anywhere in the input frame (position + X-Y-Z Euler angles), the output frame anywhere on
the rotor. With the prismatic module's general placement, any serial arm (a URDF chain, a DH
table) maps onto modules one joint each."""
from __future__ import annotations

import numpy as np

from mbmap.engine.rotations import euler_xyz
from mbmap.engine.structure import Frame, Joint, ModuleStructure

from .module_type import ModuleType
from .schema import angle, body_parameters, joint_limits, length, tube


def _placement(prefix, label, z=0.0):
    return [length(f"{prefix}_x", 0.0, f"{label} origin, x"),
            length(f"{prefix}_y", 0.0, f"{label} origin, y"),
            length(f"{prefix}_z", z, f"{label} origin, z"),
            angle(f"{prefix}_a", 0.0, f"{label} rotation, X-Y-Z Euler angle about x"),
            angle(f"{prefix}_b", 0.0, f"{label} rotation, X-Y-Z Euler angle about y"),
            angle(f"{prefix}_c", 0.0, f"{label} rotation, X-Y-Z Euler angle about z")]


class RevoluteJoint(ModuleType):
    number, name, title, dof = 10, "revolute", "Revolute joint, general placement", 1
    description = ("A revolute joint about the z axis of a joint frame placed anywhere in the "
                   "input frame; the output frame anywhere on the rotor.")
    parameters = (
        *_placement("joint", "Joint frame, in the input frame:", 0.1),
        *_placement("out", "Output frame, in the rotor frame:", 0.2),
        *joint_limits("q", "Joint", -180.0, 180.0),
        *body_parameters("rotor", "Rotor", *tube((0, 0, 0), (0, 0, 0.2), end_mass=2.0)),
    )

    @classmethod
    def structure(cls, v, name):
        p = lambda pre: np.array([v[f"{pre}_x"], v[f"{pre}_y"], v[f"{pre}_z"]])  # noqa: E731
        r = lambda pre: euler_xyz((v[f"{pre}_a"], v[f"{pre}_b"], v[f"{pre}_c"]))  # noqa: E731
        rotor = cls.body(v, "rotor", "rotor", sketch=((0, 0, 0), tuple(p("out"))))
        joint = Joint("turn", "revolute", -1, p("joint"), r("joint"), active=True,
                      lower=v["q_min"], upper=v["q_max"])
        return ModuleStructure(name, [rotor], [joint], Frame(0, p("out"), r("out")))
