"""Design analysis, "Actuator failures": every single-actuator failure of the robot along the
trajectory last analysed (engine.redundant.single_failures), one table row per remaining
actuator with its worst peak and RMS effort, or one row saying from when and where the motion
can no longer be carried. The tab only shows what the engine computes."""
from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QAbstractItemView, QComboBox, QHBoxLayout, QLabel, QPushButton,
                               QTableWidget, QTableWidgetItem, QVBoxLayout, QWidget)

from mbmap.engine.errors import MBMAPError
from mbmap.engine.redundant import remaining_figures, single_failures

COLUMNS = ("failed actuator", "remaining actuator", "peak effort", "at t [s]", "RMS effort")


class FailureTab(QWidget):
    """`set_motion(model, result)` with the robot's model and the result shown; "Run failure
    cases" then fills the table (`cases` keeps the engine's ActuatorShare list)."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.model = self.result = None
        self.cases = None
        self.mode = QComboBox()
        self.mode.addItem("free-wheeling", "free")
        self.mode.addItem("locked", "locked")
        self.mode.setToolTip("A failed actuator free-wheels (no effort) or is locked (cannot move)")
        self.run_button = QPushButton("Run failure cases")
        self.run_button.setToolTip("Fail each actuator in turn along the trajectory shown")
        self.summary = QLabel("Failure cases not run yet.")
        self.summary.setWordWrap(True)
        self.table = QTableWidget(0, len(COLUMNS))
        self.table.setHorizontalHeaderLabels(COLUMNS)
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.setAlternatingRowColors(True)
        top = QHBoxLayout()
        top.addWidget(QLabel("Failed actuator:"))
        top.addWidget(self.mode)
        top.addWidget(self.run_button)
        top.addWidget(self.summary, 1)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addLayout(top)
        layout.addWidget(self.table, 1)
        self.run_button.clicked.connect(self.run)

    def set_motion(self, model, result) -> None:
        self.model, self.result = model, result

    def run(self) -> bool:
        if self.model is None or self.result is None:
            self.summary.setText("Run an analysis first: the failure cases follow its trajectory.")
            return False
        a = self.result.arrays
        try:
            self.cases = single_failures(self.model, a["time"], a["q"], a["qd"], a["qdd"],
                                         mode=self.mode.currentData())
        except MBMAPError as exc:
            self.summary.setText(str(exc))
            return False
        self.show_cases(self.cases, a["time"])
        return True

    def show_cases(self, cases, t) -> None:
        rows = []
        for case in cases:
            failed = case.names[case.failed]
            if not case.carried:
                rows.append((failed, "NOT CARRIED", case.problem, None, None))
                continue
            rows += [(failed, name, f"{peak:.4g}", f"{when:.4g}", f"{rms:.4g}")
                     for name, peak, when, rms in remaining_figures(case, t)]
        self.table.setRowCount(len(rows))
        for i, row in enumerate(rows):
            for j, text in enumerate(row):
                if text is None:
                    continue
                item = QTableWidgetItem(text)
                if row[1] == "NOT CARRIED":
                    item.setForeground(Qt.GlobalColor.darkRed)
                    item.setToolTip(row[2])
                self.table.setItem(i, j, item)
            if row[1] == "NOT CARRIED":
                self.table.setSpan(i, 2, 1, len(COLUMNS) - 2)
        self.table.resizeColumnsToContents()
        carried = sum(c.carried for c in cases)
        self.summary.setText(f"{carried} of {len(cases)} single failures carried")
