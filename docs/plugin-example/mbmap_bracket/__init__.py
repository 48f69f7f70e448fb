"""A right-angle bracket for MBMAP: a rigid aluminium tube of length L along the input z,
whose output frame is turned 90° about the input y axis (the next module points along x)."""
import math

from mbmap.engine.rotations import rot_y
from mbmap.engine.structure import Frame, Joint, ModuleStructure
from mbmap.module_library.module_type import ModuleType
from mbmap.module_library.schema import body_parameters, length, tube


class RightAngleBracket(ModuleType):
    number, name, title, dof = 42, "right_angle_bracket", "Right-angle bracket", 0
    description = "A rigid tube along the input z; the output frame is turned 90° about y."
    parameters = (
        length("bracket_length", 0.15, "Tube length along the input z", 0.01, 2.0),
        *body_parameters("tube", "Tube", *tube((0, 0, 0), (0, 0, 0.15), radius=0.03)),
    )

    @classmethod
    def structure(cls, values, name):
        end = (0.0, 0.0, values["bracket_length"])
        tube_body = cls.body(values, "tube", "tube", sketch=((0, 0, 0), end), radius=0.03)
        return ModuleStructure(name, [tube_body], [Joint("weld", "fixed")],
                               Frame(0, end, rot_y(math.pi / 2)))
