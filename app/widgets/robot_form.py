"""Base, gravity, base motion, tool and payload: the parts of a robot that are not modules."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from PySide6.QtCore import Signal
from PySide6.QtWidgets import QFormLayout, QGroupBox, QLabel, QScrollArea, QVBoxLayout, QWidget

from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.model import Payload, Placement

from .. import units
from .fields import NumberField, VectorField, error_label


def _nonneg(v):
    if not (math.isfinite(v) and v >= 0):
        raise ValueError(f"must be a finite number >= 0, got {v:g}")
    return v


class RobotForm(QScrollArea):
    """Signal `robotEdited(new_robot, text, key)` for each accepted change."""

    robotEdited = Signal(object, str, str)
    valueRefused = Signal(str, str)       # (field key, message): a typed value refused

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setWidgetResizable(True)
        self.robot = None
        body = QWidget()
        layout = QVBoxLayout(body)
        self.f = {}

        def group(title, rows):
            box = QGroupBox(title)
            form = QFormLayout(box)
            for key, label, field in rows:
                form.addRow(label, field)
                self.f[key] = field
            layout.addWidget(box)

        V = VectorField
        group("Base placement (world frame)", [
            ("base.position", "Position", V("m", tooltip="Base frame origin in the world [{unit}]")),
            ("base.euler", "X-Y-Z Euler", V("rad", tooltip="Base frame orientation [{unit}]")),
        ])
        group("Gravity and base motion (world frame)", [
            ("gravity", "Gravity", V("m/s²", tooltip="Gravitational acceleration [m/s²]")),
            ("motion.omega", "Angular velocity", V("rad/s", tooltip="Base angular velocity [{unit}]")),
            ("motion.omega_dot", "Angular accel.", V("rad/s^2", tooltip="Base angular acceleration [{unit}]")),
            ("motion.accel", "Linear accel.", V("m/s²", tooltip="Base origin acceleration [m/s²]")),
            ("motion.velocity", "Linear velocity", V("m/s", tooltip="Base origin velocity [{unit}]; enters energies and base power only")),
        ])
        group("Tool (last module's output frame)", [
            ("tool.position", "Offset", V("m", tooltip="Tool point in the last module's output frame [{unit}]")),
            ("tool.euler", "X-Y-Z Euler", V("rad", tooltip="Tool frame orientation [{unit}]")),
        ])
        group("Payload (tool frame)", [
            ("payload.mass", "Mass", NumberField("kg", check=_nonneg, tooltip="Payload mass [kg], >= 0")),
            ("payload.com", "Centre of mass", V("m", tooltip="Payload centre of mass in the tool frame [{unit}]")),
            ("payload.idiag", "Ixx Iyy Izz", V("kg m^2", labels=("xx", "yy", "zz"), tooltip="Payload inertia about its COM, tool frame [kg m²]")),
            ("payload.ioff", "Ixy Ixz Iyz", V("kg m^2", labels=("xy", "xz", "yz"), tooltip="Payload products of inertia, tool frame [kg m²]")),
            ("payload.force", "Applied force", V("N", tooltip="Force the environment applies to the tool, tool frame [N]")),
            ("payload.moment", "Applied moment", V("N m", tooltip="Moment on the tool about the tool point, tool frame [N m]")),
        ])
        self.message = error_label()
        layout.addWidget(self.message)
        layout.addStretch(1)
        self.setWidget(body)
        for key, field in self.f.items():
            field.edited.connect(lambda _v, k=key: self._edited(k))
            for number in getattr(field, "fields", [field]):
                number.refused.connect(lambda m, k=key: self.valueRefused.emit(k, m))
        self.hint = QLabel()
        self.hint.setStyleSheet("color: #555;")
        layout.addWidget(self.hint)
        self.apply_units()

    def apply_units(self) -> None:
        """The hint names the Units preference (the fields follow it themselves)."""
        self.hint.setText(f"Angles in {units.display('rad')[0]}, lengths in "
                          f"{units.display('m')[0]}; SI is stored.")

    def set_robot(self, robot) -> None:
        self.robot = robot
        v = self.f
        v["base.position"].set_value(robot.base.position)
        v["base.euler"].set_value(robot.base.euler)
        v["gravity"].set_value(robot.gravity)
        bm = robot.base_motion
        for k in ("omega", "omega_dot", "accel", "velocity"):
            arr = np.asarray(getattr(bm, k), dtype=float)
            field = v[f"motion.{k}"]
            field.set_value(arr if arr.shape == (3,) else (0.0, 0.0, 0.0))
            field.setEnabled(arr.shape == (3,))   # a sampled base motion is edited elsewhere
        v["tool.position"].set_value(robot.tool.position)
        v["tool.euler"].set_value(robot.tool.euler)
        p = robot.payload
        I = np.asarray(p.inertia, dtype=float)
        v["payload.mass"].set_value(p.mass)
        v["payload.com"].set_value(p.com)
        v["payload.idiag"].set_value(np.diag(I))
        v["payload.ioff"].set_value((I[0, 1], I[0, 2], I[1, 2]))
        v["payload.force"].set_value(p.force)
        v["payload.moment"].set_value(p.moment)

    def _edited(self, key: str) -> None:
        if self.robot is None:
            return
        r, f = self.robot, self.f
        group = key.split(".")[0]
        if group == "base":
            new = replace(r, base=Placement(f["base.position"].value(), f["base.euler"].value()))
        elif key == "gravity":
            new = replace(r, gravity=f["gravity"].value())
        elif group == "motion":
            new = replace(r, base_motion=BaseMotion(
                *(f[f"motion.{k}"].value() for k in ("omega", "omega_dot", "accel", "velocity"))))
        elif group == "tool":
            new = replace(r, tool=Placement(f["tool.position"].value(), f["tool.euler"].value()))
        else:
            (xx, yy, zz), (xy, xz, yz) = f["payload.idiag"].value(), f["payload.ioff"].value()
            inertia = ((xx, xy, xz), (xy, yy, yz), (xz, yz, zz))
            new = replace(r, payload=Payload(f["payload.mass"].value(), f["payload.com"].value(),
                                             inertia, f["payload.force"].value(),
                                             f["payload.moment"].value()))
        self.robotEdited.emit(new, f"Edit {key.replace('.', ' ')}", key)
