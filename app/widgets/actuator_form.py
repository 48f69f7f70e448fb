"""Actuator models: gear ratio, rotor inertia, viscous and Coulomb friction of each active
joint's drive (`engine.model.Actuator`, one table row per active joint), or rigid-body efforts
only (`RobotSpec.actuators` None). A value is checked by constructing the engine's Actuator, so
a refused one is marked with the engine's message and the robot keeps the old value."""
from __future__ import annotations

import math
from dataclasses import replace

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (QAbstractItemView, QCheckBox, QHeaderView, QLabel, QTableWidget,
                               QTableWidgetItem, QVBoxLayout, QWidget)

from mbmap.engine.errors import ModelError
from mbmap.engine.model import Actuator

from ..curves import short_label
from .fields import error_label

# Actuator field -> (column header, name in undo texts, tooltip); values SI, shown as SI
FIELDS = {
    "gear_ratio": ("G\n[–]", "gear ratio",
                   "Gear ratio G: motor rate = G · joint rate (not zero; negative reverses)"),
    "rotor_inertia": ("Jm\n[kg m²]", "rotor inertia",
                      "Rotor inertia Jm, motor side [kg m²], >= 0: adds G² Jm qdd"),
    "viscous": ("B\n[N m s/rad]", "viscous friction",
                "Viscous friction B, motor side [N m s/rad], >= 0: adds G² B qd"),
    "coulomb": ("Coul. +\n[N m]", "Coulomb +",
                "Coulomb friction while the joint moves in the positive sense, motor side "
                "[N m], >= 0: adds |G| times it"),
    "coulomb_negative": ("Coul. −\n[N m]", "Coulomb −",
                         "Coulomb friction while the joint moves in the negative sense, motor "
                         "side [N m], >= 0; grey: the same as Coulomb + (symmetric), and "
                         "follows it"),
}
KEYS = tuple(FIELDS)
RESET_NOTE = ("The actuator models were reset to rigid-body efforts because the modules "
              "changed (Ctrl+Z brings them back).")
BAD_CELL = QColor("#fde7ea")


def with_value(actuator: Actuator, key: str, value: float) -> Actuator:
    """`actuator` with field `key` set (the engine's ModelError when refused). A Coulomb − equal
    to Coulomb + is stored as symmetric (None)."""
    if key == "coulomb_negative" and value == actuator.coulomb:
        return replace(actuator, coulomb_negative=None)
    return replace(actuator, **{key: value})


class ActuatorForm(QWidget):
    """`set_robot(robot, names)` with the active joints' names (None when the robot does not
    build); signal `robotEdited(new_robot, text, key)` for each accepted change."""

    robotEdited = Signal(object, str, str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.robot, self.names = None, None
        self.rigid = QCheckBox("Rigid body only")
        self.rigid.setToolTip("Efforts of the rigid bodies alone, without drive models "
                              "(actuators: null in the robot description)")
        self.note = QLabel()
        self.note.setWordWrap(True)
        self.note.setStyleSheet("color: #8a5300;")
        self.note.setVisible(False)
        self.table = QTableWidget(0, len(FIELDS))
        self.table.setHorizontalHeaderLabels([header for header, _name, _tip in FIELDS.values()])
        for c, (_header, _name, tip) in enumerate(FIELDS.values()):
            self.table.horizontalHeaderItem(c).setToolTip(tip)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.table.verticalHeader().setDefaultSectionSize(22)
        self.table.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.table.setToolTip("SI values of each active joint's drive; edit a cell")
        self.message = error_label()
        hint = QLabel("Joint-side effort = rigid-body effort + G² Jm qdd + G² B qd + |G| "
                      "Coulomb; motor-side effort = joint-side effort / G (Plots: Motor-side "
                      "efforts). A prismatic joint's joint-side effort is in N.")
        hint.setWordWrap(True)
        hint.setStyleSheet("color: #555;")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.rigid)
        layout.addWidget(self.note)
        layout.addWidget(self.table, 1)
        layout.addWidget(self.message)
        layout.addWidget(hint)
        self.rigid.toggled.connect(self._rigid_toggled)
        self.table.itemChanged.connect(self._cell_changed)

    # state
    def set_robot(self, robot, names) -> None:
        """Show `robot`'s actuators; the rows follow the active joints (`names`)."""
        if names is not None and tuple(names) != self.names:
            self.note.setVisible(False)
            self.names = tuple(names)
        self.robot = robot
        if robot.actuators is not None:
            self.note.setVisible(False)
        rigid = robot.actuators is None
        self.rigid.blockSignals(True)
        self.rigid.setChecked(rigid)
        self.rigid.blockSignals(False)
        self.rigid.setEnabled(names is not None)
        self.table.setEnabled(not rigid and names is not None)
        self.message.setVisible(False)
        self._fill()

    def _fill(self):
        t = self.table
        t.blockSignals(True)
        names = self.names or ()
        t.setRowCount(len(names))
        t.setVerticalHeaderLabels([short_label(n) for n in names])
        for j, (name, a) in enumerate(zip(names, self._actuators())):
            t.verticalHeaderItem(j).setToolTip(name)
            for c, key in enumerate(KEYS):
                value = getattr(a, key)
                item = QTableWidgetItem(f"{a.coulomb if value is None else value:.6g}")
                item.setTextAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
                item.setToolTip(f"{name}: {FIELDS[key][2]}")
                if value is None:
                    item.setForeground(QBrush(QColor("#888888")))
                t.setItem(j, c, item)
        t.blockSignals(False)

    def show_reset_note(self) -> None:
        self.note.setText(RESET_NOTE)
        self.note.setVisible(True)

    def error_text(self) -> str:
        return self.message.text() if self.message.isVisibleTo(self) else ""

    # edits
    def _actuators(self) -> list:
        """One Actuator per joint: the robot's, or defaults (the same efforts as rigid body)."""
        n = len(self.names or ())
        acts = list(self.robot.actuators or ()) if self.robot is not None else []
        return acts[:n] + [Actuator()] * (n - len(acts))

    def _refuse(self, item, message):
        self.table.blockSignals(True)
        item.setBackground(QBrush(BAD_CELL))
        item.setToolTip(f"⚠ {message}")
        self.table.blockSignals(False)
        self.message.setText(message)
        self.message.setVisible(True)

    def _cell_changed(self, item):
        j, key = item.row(), KEYS[item.column()]
        name = self.names[j]
        try:
            value = float(item.text())
            if not math.isfinite(value):
                raise ValueError
        except ValueError:
            self._refuse(item, f"{name}: {key} '{item.text()}' is not a number")
            return
        acts = self._actuators()
        try:
            acts[j] = with_value(acts[j], key, value)
        except ModelError as exc:
            self._refuse(item, f"{name}: {exc}")
            return
        self.robotEdited.emit(replace(self.robot, actuators=tuple(acts)),
                              f"Edit {FIELDS[key][1]} of {short_label(name)}",
                              f"actuator:{j}:{key}")

    def _rigid_toggled(self, rigid: bool) -> None:
        actuators = None if rigid else tuple(self._actuators())
        self.robotEdited.emit(replace(self.robot, actuators=actuators),
                              "Rigid-body efforts only" if rigid else "Use actuator models", "")
