"""The problems panel: errors and warnings from building, generating the trajectory and
evaluating, each naming the module and parameter at fault; activating one selects it."""
from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QTreeWidget, QTreeWidgetItem

_PROBLEM = Qt.ItemDataRole.UserRole


class ProblemsPanel(QTreeWidget):
    """`set_problems(problems)`; signal `problemActivated(Problem)`; `countChanged(errors, warnings)`."""

    problemActivated = Signal(object)
    countChanged = Signal(int, int)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setColumnCount(4)
        self.setHeaderLabels(["", "Stage", "Where", "Message"])
        self.setRootIsDecorated(False)
        self.setWordWrap(True)
        self.setToolTip("Double-click a problem to select the module and parameter it names")
        self.itemActivated.connect(lambda it, _c: self.problemActivated.emit(it.data(0, _PROBLEM)))
        self.problems = []

    def set_problems(self, problems) -> None:
        self.problems = list(problems)
        self.clear()
        for p in self.problems:
            where = ""
            if p.module is not None:
                where = f"module {p.module + 1}" + (f", {p.parameter}" if p.parameter else "")
            it = QTreeWidgetItem(["✖" if p.severity == "error" else "⚠", p.stage, where, p.message])
            it.setForeground(0, QColor("#b00020" if p.severity == "error" else "#b36b00"))
            it.setToolTip(3, p.message)
            it.setData(0, _PROBLEM, p)
            self.addTopLevelItem(it)
        for c in range(3):
            self.resizeColumnToContents(c)
        errors = sum(p.severity == "error" for p in self.problems)
        self.countChanged.emit(errors, len(self.problems) - errors)
