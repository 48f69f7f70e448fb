"""The parameter form of one module, generated from its type's schema: kinematic and dynamic
groups, designer units, bounds enforced with the engine's own check, invalid values marked next
to the field with the engine's message, reset to default, built-in presets, save/load preset."""
from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (QComboBox, QFileDialog, QGridLayout, QGroupBox, QHBoxLayout,
                               QLabel, QMessageBox, QPushButton, QScrollArea, QVBoxLayout, QWidget)

from mbmap.engine.errors import MBMAPError
from mbmap.module_library import lookup
from mbmap.module_library.schema import DYNAMIC, KINEMATIC

from .. import bridge, units
from ..messages import display_message
from .fields import BAD_FIELD, NumberField, error_label, reset_button


def tooltip(p) -> str:
    """A parameter's description, unit, bounds and default for its tooltip."""
    shown, f = units.display(p.unit)
    if p.choices is not None:
        rng = "one of " + ", ".join(f"{c:g}" for c in p.choices)
    else:
        rng = f"{p.lower * f:g} … {p.upper * f:g} {shown}".strip()
    return f"{p.name} [{shown or '–'}]: {p.description}\nAllowed: {rng}\nDefault: {p.default * f:g} {shown}".strip()


class _ChoiceField(QComboBox):
    """A parameter with a fixed set of values (e.g. an assembly branch)."""

    def __init__(self, p):
        super().__init__()
        self.p = p
        for c in p.choices:
            self.addItem(f"{c:+g}", c)
        self.setToolTip(tooltip(p))

    def set_value(self, v):
        self.blockSignals(True)
        i = self.findData(float(v))
        self.setCurrentIndex(max(i, 0))
        self.blockSignals(False)

    def set_error(self, message):
        self.setStyleSheet(BAD_FIELD if message else "")


class ParameterForm(QScrollArea):
    """Signals `paramEdited(module, name, value_si)`, `paramReset(module, name)`,
    `paramsReplaced(module, params)` (a preset), `paramRefused(module, name, message)` (a typed
    value the parameter's bounds or the unit reader refused; the document keeps the old one)."""

    paramEdited = Signal(int, str, float)
    paramRefused = Signal(int, str, str)
    paramReset = Signal(int, str)
    paramsReplaced = Signal(int, dict)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setWidgetResizable(True)
        self.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.index = None
        self.type_name = None
        self.fields, self.errors = {}, {}
        self.setWidget(QLabel("Select a module in the assembly to edit its parameters."))

    # building
    def show_module(self, robot, index: int) -> None:
        """Edit module `index` of `robot` (the form is rebuilt only when the type changes)."""
        module = robot.modules[index]
        if (index, module.type) != (self.index, self.type_name):
            self._build(index, module.type)
        self.refresh(robot)

    def _build(self, index, type_name):
        cls = lookup(type_name)
        self.index, self.type_name = index, type_name
        self.fields, self.errors = {}, {}
        body = QWidget()
        layout = QVBoxLayout(body)
        title = QLabel(f"<b>{index + 1}. {cls.title}</b> ({cls.name}, module {cls.number}, "
                       f"{cls.dof} DOF)")
        title.setWordWrap(True)
        title.setToolTip(cls.description)
        desc = QLabel(cls.description)
        desc.setWordWrap(True)
        desc.setStyleSheet("color: #555;")
        layout.addWidget(title)
        layout.addWidget(desc)
        layout.addLayout(self._preset_row(cls))
        self.banner = error_label()
        layout.addWidget(self.banner)
        kinematic = [p for p in cls.parameters if p.group == KINEMATIC]
        if kinematic:
            layout.addWidget(self._group("Kinematic", kinematic))
        bodies = {}
        for p in cls.parameters:
            if p.group == DYNAMIC:
                bodies.setdefault(p.description.split(":")[0] if ":" in p.description else "", []).append(p)
        for body_label, params in bodies.items():
            layout.addWidget(self._group(f"Dynamic — {body_label}" if body_label else "Dynamic",
                                         params, short=bool(body_label)))
        layout.addStretch(1)
        self.setWidget(body)

    def _preset_row(self, cls):
        row = QHBoxLayout()
        self.presets = QComboBox()
        self.presets.addItem("Presets…")
        self.presets.addItem("Defaults")
        for name in cls.presets:
            self.presets.addItem(name)
        self.presets.setToolTip("Replace every parameter of this module by a built-in preset")
        self.presets.activated.connect(self._builtin_preset)
        save = QPushButton("Save…", toolTip="Save preset: write this module's parameters to a JSON file")
        load = QPushButton("Load…", toolTip="Load preset: read this module's parameters from a JSON file")
        save.clicked.connect(self._save_preset)
        load.clicked.connect(self._load_preset)
        row.addWidget(self.presets, 1)
        row.addWidget(save)
        row.addWidget(load)
        return row

    def _group(self, label, params, short=False):
        """A box of fields; `short`: label fields without their body prefix (mass, com_x)."""
        box = QGroupBox(label)
        grid = QGridLayout(box)
        grid.setColumnStretch(1, 1)
        grid.setVerticalSpacing(2)
        row = 0
        for p in params:
            name = QLabel(p.name.split("_", 1)[1] if short and "_" in p.name else p.name)
            name.setToolTip(tooltip(p))
            err = error_label()
            if p.choices is not None:
                field = _ChoiceField(p)
                field.activated.connect(lambda _i, f=field: self._emit(f.p.name, f.currentData()))
            else:
                where = f"module '{self.index + 1}_{self.type_name}'"
                field = NumberField(p.unit, tooltip=tooltip(p), error_label=err,
                                    check=lambda v, p=p, w=where: p.check(v, w))
                field.edited.connect(lambda v, n=p.name: self._emit(n, v))
                field.refused.connect(lambda m, n=p.name: self.paramRefused.emit(self.index, n, m))
            reset = reset_button(f"Reset {p.name} to its default ({tooltip(p).splitlines()[-1]})")
            reset.clicked.connect(lambda _c=False, n=p.name: self.paramReset.emit(self.index, n))
            grid.addWidget(name, row, 0)
            grid.addWidget(field, row, 1)
            grid.addWidget(reset, row, 2)
            grid.addWidget(err, row + 1, 0, 1, 3)
            self.fields[p.name], self.errors[p.name] = field, err
            row += 2
        return box

    def _emit(self, name, value):
        self.paramEdited.emit(self.index, name, float(value))

    # state
    def refresh(self, robot) -> None:
        """Show the values of the current module; mark what its type's validation refuses."""
        if self.index is None or self.index >= len(robot.modules):
            return
        module = robot.modules[self.index]
        cls = lookup(module.type)
        values = module.full_params()
        for name, field in self.fields.items():
            field.set_value(values[name])
            field.set_error(None)
            if isinstance(field, _ChoiceField):
                self.errors[name].setVisible(False)
        self.banner.setVisible(False)
        try:
            cls.validate(module.params, f"module '{self.index + 1}_{module.type}' ({module.type})")
        except MBMAPError as exc:
            self.mark(display_message(exc), exc.parameter)

    def mark(self, message: str, parameter: str | None = None) -> None:
        """Show `message` next to `parameter` (else at the top of the form)."""
        if parameter in self.fields:
            self.fields[parameter].set_error(message)
            self.errors[parameter].setText(message)
            self.errors[parameter].setVisible(True)
        else:
            self.banner.setText(message)
            self.banner.setVisible(True)

    def error_text(self, name: str) -> str:
        err = self.errors.get(name)
        return err.text() if err is not None and err.isVisibleTo(self) else ""

    # presets
    def _builtin_preset(self, i):
        if self.index is None or i == 0:
            return
        cls = lookup(self.type_name)
        params = {} if i == 1 else dict(cls.presets[self.presets.itemText(i)])
        self.presets.setCurrentIndex(0)
        self.paramsReplaced.emit(self.index, params)

    def _save_preset(self):
        path, _ = QFileDialog.getSaveFileName(self, "Save module preset", f"{self.type_name}.json",
                                              "Module presets (*.json)")
        if path:
            values = {name: f.value() if isinstance(f, NumberField) else f.currentData()
                      for name, f in self.fields.items()}
            try:
                bridge.save_preset(path, self.type_name, values)
            except MBMAPError as exc:
                QMessageBox.warning(self, "Save preset", str(exc))

    def _load_preset(self, path: str | None = None):
        if not path:
            path, _ = QFileDialog.getOpenFileName(self, "Load module preset", "",
                                                  "Module presets (*.json)")
        if not path:
            return
        try:
            _type, params = bridge.load_preset(path, self.type_name)
        except MBMAPError as exc:
            QMessageBox.warning(self, "Load preset", str(exc))
            return
        self.paramsReplaced.emit(self.index, params)
