"""The New Project wizard: start from an example robot or a module sequence such as "2 8 5"
(numbers or names), then pick the first trajectory."""
from __future__ import annotations

from PySide6.QtWidgets import (QComboBox, QFormLayout, QLabel, QLineEdit,
                               QRadioButton, QVBoxLayout, QWizard, QWizardPage)

from mbmap.engine.errors import MBMAPError
from mbmap.module_library import RobotSpec
from mbmap.module_library.catalog import EXAMPLES

from .. import bridge
from .fields import UnitSpinBox
from .trajectory_editor import TITLES, convert


class _RobotPage(QWizardPage):
    def __init__(self):
        super().__init__()
        self.setTitle("Robot")
        self.setSubTitle("Start from an example, or type the module sequence from the base out "
                         "(module numbers or names, e.g. 2 8 5).")
        self.example = QRadioButton("Example robot")
        self.sequence = QRadioButton("Module sequence", checked=True)
        self.examples = QComboBox()
        for key, fn in EXAMPLES.items():
            self.examples.addItem((fn.__doc__ or key).split(":")[0].split(".")[0].strip()[:60], key)
        self.text = QLineEdit("2 8 5", placeholderText="e.g. 2 8 5 or base_revolute elbow_revolute wrist")
        self.name = QLineEdit(placeholderText="Robot name (optional)")
        self.status = QLabel()
        self.status.setWordWrap(True)
        layout = QVBoxLayout(self)
        for w in (self.sequence, self.text, self.example, self.examples, self.name, self.status):
            layout.addWidget(w)
        layout.addStretch(1)
        for sig in (self.text.textChanged, self.examples.currentIndexChanged, self.sequence.toggled):
            sig.connect(lambda *_: self._check())
        self._check()

    def robot(self):
        if self.example.isChecked():
            robot = EXAMPLES[self.examples.currentData()]()
        else:
            robot = RobotSpec.from_sequence(self.text.text())
        if self.name.text().strip():
            from dataclasses import replace
            robot = replace(robot, name=self.name.text().strip())
        return robot

    def _check(self):
        try:
            robot = self.robot()
            model = robot.build()
            self.status.setStyleSheet("color: #246b2d;")
            self.status.setText(" → ".join(m.type for m in robot.modules)
                                + f"  ({model.n_active} active joints)")
            self._ok = True
        except MBMAPError as exc:
            self.status.setStyleSheet("color: #b00020;")
            self.status.setText(str(exc))
            self._ok = False
        self.completeChanged.emit()

    def isComplete(self):
        return getattr(self, "_ok", False)


class _TrajectoryPage(QWizardPage):
    def __init__(self):
        super().__init__()
        self.setTitle("Trajectory")
        self.setSubTitle("The first move to analyse; edit it later in the trajectory editor.")
        self.kind = QComboBox()
        for k in ("quintic", "trapezoidal", "spline", "sinusoid"):
            self.kind.addItem(TITLES[k], k)
        self.duration = UnitSpinBox("s", minimum=0.01, maximum=1e4, value=2.0, suffix=" s")
        self.rate = UnitSpinBox("Hz", minimum=1, maximum=1e6, value=500, decimals=0, suffix=" Hz")
        form = QFormLayout(self)
        form.addRow("Kind", self.kind)
        form.addRow("Duration", self.duration)
        form.addRow("Sampling rate", self.rate)


class NewProjectWizard(QWizard):
    """After exec(), `robot()` and `trajectory()` give the new project's contents."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setWindowTitle("New MBMAP project")
        self.robot_page, self.traj_page = _RobotPage(), _TrajectoryPage()
        self.addPage(self.robot_page)
        self.addPage(self.traj_page)

    def robot(self):
        return self.robot_page.robot()

    def trajectory(self, model):
        spec = bridge.default_spec(model)
        p = dict(spec.params)
        if "duration" in p:
            p["duration"] = self.traj_page.duration.value()
        spec = bridge.spec_with(spec, params=p)
        spec = convert(spec, self.traj_page.kind.currentData(), model.n_active)
        return bridge.spec_with(spec, rate=self.traj_page.rate.value(), n_samples=None)
