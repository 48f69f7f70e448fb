"""Number fields in designer units: a spin box that shows SI values converted (degrees, mm),
checks each new value with a caller-supplied check (the engine's own, so the message is the
engine's), marks a refused value next to the field and only reports accepted ones."""
from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (QAbstractSpinBox, QDoubleSpinBox, QHBoxLayout, QLabel, QToolButton,
                               QWidget)

from .. import units

ERROR_STYLE = "color: #b00020;"
BAD_FIELD = "QDoubleSpinBox, QComboBox { background: #fde7ea; }"


class NumberField(QWidget):
    """A spin box for one SI quantity. `check(value_si)` raises to refuse a value (its message
    is shown); `edited(value_si)` is emitted for accepted values. `error_label` (optional) is
    where messages go (else a tooltip and a red background)."""

    edited = Signal(float)

    def __init__(self, unit: str, *, check=None, tooltip: str = "", step: float | None = None,
                 decimals: int | None = None, error_label: QLabel | None = None, parent=None):
        super().__init__(parent)
        self.unit = unit
        self.shown_unit, self.factor = units.display(unit)
        self.check = check
        self.error_label = error_label
        self.spin = QDoubleSpinBox()
        self.spin.setRange(-1e9, 1e9)
        self.spin.setDecimals(decimals if decimals is not None else units.decimals_for(self.shown_unit))
        self.spin.setSingleStep(step if step is not None else
                                {"°": 1.0, "mm": 5.0, "kg": 0.1, "kg m²": 0.001}.get(self.shown_unit, 0.05))
        self.spin.setKeyboardTracking(False)
        self.spin.setCorrectionMode(QAbstractSpinBox.CorrectionMode.CorrectToPreviousValue)
        self.spin.setAccelerated(True)
        if self.shown_unit:
            self.spin.setSuffix(f" {self.shown_unit}")
        self.spin.setToolTip(tooltip)
        self.spin.setMinimumWidth(80)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.spin)
        self.spin.valueChanged.connect(self._changed)
        self._tooltip = tooltip

    def value(self) -> float:
        """The shown value in SI."""
        return self.spin.value() / self.factor

    def set_value(self, value_si: float) -> None:
        self.spin.blockSignals(True)
        self.spin.setValue(float(value_si) * self.factor)
        self.spin.blockSignals(False)

    def set_error(self, message: str | None) -> None:
        self.spin.setStyleSheet(BAD_FIELD if message else "")
        self.spin.setToolTip(f"{self._tooltip}\n\n⚠ {message}" if message else self._tooltip)
        if self.error_label is not None:
            self.error_label.setText(message or "")
            self.error_label.setVisible(bool(message))

    def _changed(self, shown: float):
        value = shown / self.factor
        if self.check is not None:
            try:
                value = float(self.check(value))
            except Exception as exc:  # the engine's message, shown next to the field
                self.set_error(str(exc))
                return
        self.set_error(None)
        self.edited.emit(value)

    def type_value(self, shown: float) -> None:
        """Set a value as if typed by the designer (tests, scripted edits)."""
        self.spin.setValue(shown)


def error_label() -> QLabel:
    label = QLabel()
    label.setStyleSheet(ERROR_STYLE)
    label.setWordWrap(True)
    label.setVisible(False)
    label.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
    return label


class VectorField(QWidget):
    """Three NumberFields (x, y, z) of one unit; `edited(tuple_si)` when one of them changes."""

    edited = Signal(tuple)

    def __init__(self, unit: str, *, tooltip: str = "", check=None, labels=("x", "y", "z"),
                 parent=None):
        super().__init__(parent)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(2)
        self.fields = []
        for axis in labels:
            f = NumberField(unit, tooltip=f"{tooltip} — {axis}", check=check)
            f.spin.setMinimumWidth(70)
            f.spin.setPrefix(f"{axis} ")
            f.edited.connect(lambda _v: self.edited.emit(self.value()))
            layout.addWidget(f)
            self.fields.append(f)

    def value(self) -> tuple:
        return tuple(f.value() for f in self.fields)

    def set_value(self, values) -> None:
        for f, v in zip(self.fields, values):
            f.set_value(v)


def reset_button(tooltip: str) -> QToolButton:
    b = QToolButton(text="↺")
    b.setToolTip(tooltip)
    b.setAutoRaise(True)
    return b
