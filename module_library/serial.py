"""Serial modules 0–5 (docs/modules.md).

Frames: each module's input frame I is fixed on what it is mounted on; its output frame O is
fixed on its last body. With every joint at zero, each module's output frame is parallel to its
input frame (translated), so a chain of modules with zero connections stands straight up along
z: `2 3 3 5` at q = 0 is a vertical "candle" pose. Revolute joints turn about their frame's z.
"""
from __future__ import annotations

import math

import numpy as np

from mbmap.engine.rotations import euler_xyz, rot_x
from mbmap.engine.structure import Frame, Joint, ModuleStructure

from .module_type import ModuleType
from .schema import Parameter, angle, body_parameters, housing_parameters, joint_limits, length, tube

# Elbow-type joint frame: axis along input y, x along input z when the joint angle is -90°.
R_ELBOW = rot_x(-math.pi / 2)
# Output frame on an elbow arm: z along the arm (its x), y along the joint axis (its z).
R_ARM_OUT = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
EMPTY = (0.0, (0.0, 0.0, 0.0), np.zeros((3, 3)))


def _housing(p0=(0, 0, 0), p1=(0, 0, 0.1)):
    return tube(p0, p1, radius=0.06, wall=0.006)


def _revolute(name, parent, position, rotation, v, prefix, offset=0.0, active=True):
    return Joint(name, "revolute", parent, position, rotation, active=active, offset=offset,
                 lower=v[f"{prefix}_min"], upper=v[f"{prefix}_max"])


class ConstantLink(ModuleType):
    number, name, title, dof = 0, "constant_link", "Constant link", 0
    description = "A rigid link from the input frame to the output frame."
    parameters = (
        length("out_x", 0.0, "Output origin, x in the input frame"),
        length("out_y", 0.0, "Output origin, y in the input frame"),
        length("out_z", 0.3, "Output origin, z in the input frame"),
        angle("out_a", 0.0, "Output rotation, X-Y-Z Euler angle about x"),
        angle("out_b", 0.0, "Output rotation, X-Y-Z Euler angle about y"),
        angle("out_c", 0.0, "Output rotation, X-Y-Z Euler angle about z"),
        *body_parameters("link", "Link", *tube((0, 0, 0), (0, 0, 0.3))),
    )

    @classmethod
    def structure(cls, v, name):
        p_out = (v["out_x"], v["out_y"], v["out_z"])
        link = cls.body(v, "link", "link", sketch=((0, 0, 0), p_out))
        return ModuleStructure(name, [link], [Joint("weld", "fixed")],
                               Frame(0, p_out, euler_xyz((v["out_a"], v["out_b"], v["out_c"]))))


class Prismatic(ModuleType):
    number, name, title, dof = 1, "prismatic", "Prismatic joint", 1
    description = "A slider moving along a direction d in the joint frame; housing welded to the input."
    parameters = (
        length("joint_x", 0.0, "Joint frame origin, x in the input frame"),
        length("joint_y", 0.0, "Joint frame origin, y in the input frame"),
        length("joint_z", 0.1, "Joint frame origin, z in the input frame"),
        angle("joint_a", 0.0, "Joint frame rotation, X-Y-Z Euler angle about x"),
        angle("joint_b", 0.0, "Joint frame rotation, X-Y-Z Euler angle about y"),
        angle("joint_c", 0.0, "Joint frame rotation, X-Y-Z Euler angle about z"),
        Parameter("dir_x", "", 0.0, -1.0, 1.0, "Slide direction d, x in the joint frame"),
        Parameter("dir_y", "", 0.0, -1.0, 1.0, "Slide direction d, y in the joint frame"),
        Parameter("dir_z", "", 1.0, -1.0, 1.0, "Slide direction d, z in the joint frame"),
        length("stroke_min", 0.0, "Lower stroke limit"),
        length("stroke_max", 0.5, "Upper stroke limit"),
        length("out_z", 0.1, "Output origin on the slider, along d from the slider frame"),
        *housing_parameters(*_housing((0, 0, 0), (0, 0, 0.6))),
        *body_parameters("slider", "Slider", *tube((0, 0, 0), (0, 0, 0.1), radius=0.03)),
    )

    @classmethod
    def check_consistency(cls, values, where):
        super().check_consistency(values, where)
        d = np.array([values["dir_x"], values["dir_y"], values["dir_z"]])
        if np.linalg.norm(d) < 1e-9:
            from mbmap.engine.errors import ModelError
            raise ModelError(f"{where}: the slide direction (dir_x, dir_y, dir_z) has zero length")

    @classmethod
    def structure(cls, v, name):
        d = np.array([v["dir_x"], v["dir_y"], v["dir_z"]])
        d = d / np.linalg.norm(d)
        p_j = (v["joint_x"], v["joint_y"], v["joint_z"])
        housing = cls.body(v, "housing", "housing", sketch=((0, 0, 0), p_j), radius=0.06)
        slider = cls.body(v, "slider", "slider", sketch=((0, 0, 0), tuple(v["out_z"] * d)))
        joints = [Joint("weld", "fixed"),
                  Joint("slide", "prismatic", -1, p_j, euler_xyz((v["joint_a"], v["joint_b"], v["joint_c"])),
                        axis=d, active=True, lower=v["stroke_min"], upper=v["stroke_max"])]
        return ModuleStructure(name, [housing, slider], joints, Frame(1, v["out_z"] * d))


class BaseRevolute(ModuleType):
    number, name, title, dof = 2, "base_revolute", "Base revolute joint", 1
    description = "A turntable: a revolute joint about the input z axis."
    parameters = (
        length("h_j", 0.2, "Joint height on the input z axis", 0.0),
        length("h_out", 0.15, "Output height above the joint, along the rotor z"),
        *joint_limits("q", "Turntable", -170.0, 170.0),
        *housing_parameters(*_housing((0, 0, 0), (0, 0, 0.2))),
        *body_parameters("rotor", "Rotor", *tube((0, 0, 0), (0, 0, 0.15), radius=0.08, end_mass=4.0)),
    )

    @classmethod
    def structure(cls, v, name):
        housing = cls.body(v, "housing", "housing", sketch=((0, 0, 0), (0, 0, v["h_j"])), radius=0.09)
        rotor = cls.body(v, "rotor", "rotor", sketch=((0, 0, 0), (0, 0, v["h_out"])), radius=0.07)
        joints = [Joint("weld", "fixed"),
                  _revolute("turn", -1, (0, 0, v["h_j"]), np.eye(3), v, "q")]
        return ModuleStructure(name, [housing, rotor], joints, Frame(1, (0, 0, v["h_out"])))


class ElbowRevolute(ModuleType):
    number, name, title, dof = 3, "elbow_revolute", "Elbow revolute joint", 1
    description = ("A pitch joint: axis along the input y, the arm extends along the rotor x; "
                   "at the default offset of -90° the arm points along the input z.")
    parameters = (
        length("h_j", 0.1, "Joint height on the input z axis"),
        length("d_axis", 0.0, "Joint offset along its axis (input y): a shoulder offset"),
        length("L_out", 0.4, "Arm length: output origin along the rotor x", 0.0),
        angle("phi0", -90.0, "Joint offset added to the joint angle; -90° makes q = 0 point the arm along the input z"),
        *joint_limits("q", "Elbow", -150.0, 150.0),
        *housing_parameters(*_housing((0, 0, 0), (0, 0, 0.1))),
        *body_parameters("arm", "Arm", *tube((0, 0, 0), (0.4, 0, 0), end_mass=3.0)),
    )

    @classmethod
    def structure(cls, v, name):
        p_j = (0.0, v["d_axis"], v["h_j"])
        housing = cls.body(v, "housing", "housing", sketch=((0, 0, 0), p_j), radius=0.06)
        arm = cls.body(v, "arm", "arm", sketch=((0, 0, 0), (v["L_out"], 0, 0)))
        joints = [Joint("weld", "fixed"),
                  _revolute("pitch", -1, p_j, R_ELBOW, v, "q", offset=v["phi0"])]
        return ModuleStructure(name, [housing, arm], joints,
                               Frame(1, (v["L_out"], 0, 0), R_ARM_OUT))


class Knuckle(ModuleType):
    number, name, title, dof = 4, "knuckle", "2-DOF knuckle", 2
    description = ("Two revolute joints with perpendicular axes: pitch about the input y, then a "
                   "second axis across the yoke (input x at zero), offset a12 along the yoke.")
    parameters = (
        length("h_j", 0.08, "First joint height on the input z axis"),
        length("a12", 0.0, "Offset between the two axes, along the yoke", 0.0),
        length("L_out", 0.15, "Distal link length: output origin along the distal x", 0.0),
        angle("phi0", -90.0, "First joint offset; -90° makes q = 0 point the yoke along the input z"),
        *joint_limits("q1", "Pitch", -120.0, 120.0),
        *joint_limits("q2", "Yaw", -120.0, 120.0),
        *housing_parameters(*_housing((0, 0, 0), (0, 0, 0.08))),
        *body_parameters("yoke", "Yoke", *tube((0, 0, 0), (0.05, 0, 0), end_mass=1.5)),
        *body_parameters("distal", "Distal link", *tube((0, 0, 0), (0.15, 0, 0), end_mass=1.5)),
    )

    @classmethod
    def structure(cls, v, name):
        housing = cls.body(v, "housing", "housing", sketch=((0, 0, 0), (0, 0, v["h_j"])), radius=0.06)
        yoke = cls.body(v, "yoke", "yoke", sketch=((0, 0, 0), (v["a12"], 0, 0)))
        distal = cls.body(v, "distal", "distal", sketch=((0, 0, 0), (v["L_out"], 0, 0)))
        R2 = rot_x(-math.pi / 2)
        # Output parallel to the input at zero: undo the two joint frames' fixed rotations.
        R_out = (R_ELBOW @ euler_xyz((0, 0, -math.pi / 2)) @ R2).T
        joints = [Joint("weld", "fixed"),
                  _revolute("pitch", -1, (0, 0, v["h_j"]), R_ELBOW, v, "q1", offset=v["phi0"]),
                  _revolute("yaw", 1, (v["a12"], 0, 0), R2, v, "q2")]
        return ModuleStructure(name, [housing, yoke, distal], joints,
                               Frame(2, (v["L_out"], 0, 0), R_out))


class Wrist(ModuleType):
    number, name, title, dof = 5, "wrist", "3-DOF wrist", 3
    description = ("A serial wrist of three revolute axes through one centre: roll about the "
                   "input z, then axes twisted by alpha12 and alpha23 about the common normal "
                   "(90° and -90°: an in-line spherical wrist; other twists: three-roll wrists).")
    parameters = (
        length("h_w", 0.1, "Wrist centre height on the input z axis"),
        angle("alpha12", 90.0, "Twist from axis 1 to axis 2 about the roll body's x"),
        angle("alpha23", -90.0, "Twist from axis 2 to axis 3 about the second body's x"),
        length("L_out", 0.08, "Tool flange distance from the centre along axis 3"),
        *joint_limits("q1", "Axis 1", -180.0, 180.0),
        *joint_limits("q2", "Axis 2", -120.0, 120.0),
        *joint_limits("q3", "Axis 3", -270.0, 270.0),
        *housing_parameters(*_housing((0, 0, 0), (0, 0, 0.05))),
        *body_parameters("body1", "Roll body", *tube((0, 0, -0.05), (0, 0, 0), radius=0.05, end_mass=1.0)),
        *body_parameters("body2", "Pitch body", *tube((0, 0, -0.03), (0, 0, 0.03), radius=0.04, end_mass=0.5)),
        *body_parameters("body3", "Flange", *tube((0, 0, 0), (0, 0, 0.08), radius=0.03)),
    )

    @classmethod
    def structure(cls, v, name):
        housing = cls.body(v, "housing", "housing", sketch=((0, 0, 0), (0, 0, v["h_w"])), radius=0.05)
        b1 = cls.body(v, "body1", "roll", sketch=((0, 0, -0.05), (0, 0, 0)), radius=0.05)
        b2 = cls.body(v, "body2", "pitch", sketch=((0, 0, -0.03), (0, 0, 0.03)), radius=0.04)
        b3 = cls.body(v, "body3", "flange", sketch=((0, 0, 0), (0, 0, v["L_out"])), radius=0.03)
        joints = [Joint("weld", "fixed"),
                  _revolute("axis1", -1, (0, 0, v["h_w"]), np.eye(3), v, "q1"),
                  _revolute("axis2", 1, (0, 0, 0), rot_x(v["alpha12"]), v, "q2"),
                  _revolute("axis3", 2, (0, 0, 0), rot_x(v["alpha23"]), v, "q3")]
        return ModuleStructure(name, [housing, b1, b2, b3], joints, Frame(3, (0, 0, v["L_out"])))
