"""Number fields in designer units: a spin box that shows SI values converted (degrees, mm),
checks each new value with a caller-supplied check (the engine's own, so the message is the
engine's), marks a refused value next to the field and only reports accepted ones."""
from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QValidator
from PySide6.QtWidgets import (QAbstractSpinBox, QDoubleSpinBox, QHBoxLayout, QLabel, QToolButton,
                               QWidget)

from .. import units
from ..messages import display_message

ERROR_STYLE = "color: #b00020;"
STEPS = {"°": 1.0, "mm": 5.0, "m": 0.005, "rad": 0.01, "kg": 0.1, "kg m²": 0.001}
BAD_FIELD = "QDoubleSpinBox, QComboBox { background: #fde7ea; }"


class UnitSpinBox(QDoubleSpinBox):
    """A spin box for a quantity in `si_unit`, shown in the designer's unit, that reads typed
    text with units.parse: "0.2 m" in a mm field is 200 mm, "2,5" is 2.5. Text that cannot be
    read emits `refusedText(message)` when the designer commits it (the old value stays)."""

    refusedText = Signal(str)

    def __init__(self, si_unit: str, parent=None, **properties):
        """`properties`: Qt properties set in order (minimum=…, maximum=…, value=…)."""
        super().__init__(parent)
        self.si_unit = si_unit
        for name, value in properties.items():
            getattr(self, f"set{name[0].upper()}{name[1:]}")(value)

    def _typed(self, text: str) -> str:
        """The text without the prefix (an axis name) and the suffix (the shown unit, which the
        spin box keeps after typed text: "0.2 m" typed over "12 mm" reads "0.2 m mm")."""
        prefix, suffix = self.prefix(), self.suffix()
        if prefix and text.startswith(prefix):
            text = text[len(prefix):]
        if suffix and text.endswith(suffix):
            text = text[: -len(suffix)]
        return text.strip()

    def _read(self, text: str) -> float:
        """The shown value of typed `text` (units.UnitError when it cannot be read)."""
        return units.parse(self._typed(text), self.si_unit) * units.display(self.si_unit)[1]

    def validate(self, text, pos):
        try:
            shown = self._read(text)
        except units.UnitError:
            return QValidator.State.Intermediate, text, pos
        if not self.minimum() <= shown <= self.maximum():
            return QValidator.State.Intermediate, text, pos
        return QValidator.State.Acceptable, text, pos

    def valueFromText(self, text):
        try:
            return self._read(text)
        except units.UnitError:
            return self.value()

    def fixup(self, text):
        try:
            self._read(text)
        except units.UnitError as exc:
            if self._typed(text):
                self.refusedText.emit(str(exc))
        return text


class NumberField(QWidget):
    """A spin box for one SI quantity. `check(value_si)` raises to refuse a value (its message
    is shown); `edited(value_si)` is emitted for accepted values, `refused(message)` for
    refused ones. `error_label` (optional) is where messages go (else a tooltip and a red
    background). `apply_units()` shows it again in the current Units preference; a `{unit}` in
    `tooltip` is replaced by the unit shown."""

    edited = Signal(float)
    refused = Signal(str)

    def __init__(self, unit: str, *, check=None, tooltip: str = "", step: float | None = None,
                 decimals: int | None = None, error_label: QLabel | None = None, parent=None):
        super().__init__(parent)
        self.unit = unit
        self.check = check
        self.error_label = error_label
        self._decimals, self._step = decimals, step
        self._si = 0.0
        self.spin = UnitSpinBox(unit)
        self.spin.setRange(-1e9, 1e9)
        self.spin.setKeyboardTracking(False)
        self.spin.setCorrectionMode(QAbstractSpinBox.CorrectionMode.CorrectToPreviousValue)
        self.spin.setAccelerated(True)
        self.spin.setMinimumWidth(80)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.spin)
        self._tooltip_template = tooltip
        self.apply_units()
        self.spin.valueChanged.connect(self._changed)
        self.spin.refusedText.connect(self._refuse)

    def apply_units(self) -> None:
        """Suffix, decimals and step of the current Units preference; the value kept."""
        self.shown_unit, self.factor = units.display(self.unit)
        self._tooltip = self._tooltip_template.replace("{unit}", self.shown_unit or "–")
        self.spin.setToolTip(self._tooltip)
        self.spin.blockSignals(True)
        self.spin.setDecimals(self._decimals if self._decimals is not None
                              else units.decimals_for(self.shown_unit))
        self.spin.setSingleStep(self._step if self._step is not None else STEPS.get(self.shown_unit, 0.05))
        self.spin.setSuffix(f" {self.shown_unit}" if self.shown_unit else "")
        self.spin.blockSignals(False)
        self.set_value(self._si)

    def value(self) -> float:
        """The shown value in SI."""
        return self.spin.value() / self.factor

    def set_value(self, value_si: float) -> None:
        self._si = float(value_si)
        self.spin.blockSignals(True)
        self.spin.setValue(self._si * self.factor)
        self.spin.blockSignals(False)

    def set_error(self, message: str | None) -> None:
        self.spin.setStyleSheet(BAD_FIELD if message else "")
        self.spin.setToolTip(f"{self._tooltip}\n\n⚠ {message}" if message else self._tooltip)
        if self.error_label is not None:
            self.error_label.setText(message or "")
            self.error_label.setVisible(bool(message))

    def _refuse(self, message: str) -> None:
        self.set_error(message)
        self.refused.emit(message)

    def _changed(self, shown: float):
        value = shown / self.factor
        if self.check is not None:
            try:
                value = float(self.check(value))
            except Exception as exc:  # the engine's message, shown next to the field
                self._refuse(display_message(exc))
                return
        self.set_error(None)
        self._si = value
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
