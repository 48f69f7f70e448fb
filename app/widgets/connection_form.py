"""The connection editor: the X-Y-Z Euler angles (degrees on screen) of one boundary, from
module k's output frame to module k+1's input frame."""
from __future__ import annotations

import math

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QFormLayout, QGridLayout, QLabel, QPushButton, QVBoxLayout, QWidget

from mbmap.module_library import lookup

from .fields import NumberField

_AXES = ("about x (first)", "about y (second)", "about z (third)")


def _finite(value):
    if not math.isfinite(value):
        raise ValueError("connection angles must be finite numbers")
    return value


class ConnectionForm(QWidget):
    """Signal `connectionEdited(boundary, (a, b, c) rad)`."""

    connectionEdited = Signal(int, tuple)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.index = None
        self.title = QLabel()
        self.title.setWordWrap(True)
        form = QFormLayout()
        self.fields = []
        for k, axis in enumerate(_AXES):
            f = NumberField("rad", check=_finite, step=5.0,
                            tooltip=f"X-Y-Z Euler angle {k + 1}, {axis} [{{unit}}]: rotation from the "
                                    "output frame of the module before to the input frame of the "
                                    "module after")
            f.edited.connect(self._edited)
            form.addRow(f"Angle {axis}", f)
            self.fields.append(f)
        buttons = QGridLayout()
        for k, (label, angles) in enumerate((("Zero", (0, 0, 0)), ("+90° x", (90, 0, 0)),
                                             ("−90° x", (-90, 0, 0)), ("+90° y", (0, 90, 0)))):
            b = QPushButton(label, toolTip=f"Set the connection to {angles} degrees")
            b.clicked.connect(lambda _c=False, a=angles: self._set_deg(a))
            buttons.addWidget(b, k // 2, k % 2)
        layout = QVBoxLayout(self)
        layout.addWidget(self.title)
        layout.addLayout(form)
        layout.addLayout(buttons)
        layout.addStretch(1)

    def show_boundary(self, robot, index: int) -> None:
        self.index = index
        a, b = (lookup(robot.modules[k].type).title for k in (index, index + 1))
        self.title.setText(f"<b>Connection {index + 1} → {index + 2}</b><br>from the output frame "
                           f"of {index + 1}. {a} to the input frame of {index + 2}. {b}<br>"
                           "<span style='color:#555'>X-Y-Z Euler angles: rotate about x, then the "
                           "new y, then the new z.</span>")
        for f, v in zip(self.fields, robot.connections[index]):
            f.set_value(v)

    def value(self) -> tuple:
        return tuple(f.value() for f in self.fields)

    def _edited(self, _v):
        if self.index is not None:
            self.connectionEdited.emit(self.index, self.value())

    def _set_deg(self, angles):
        for f, a in zip(self.fields, angles):
            f.set_value(math.radians(a))
        self._edited(0.0)
