"""The problems panel: errors and warnings from building, generating the trajectory, evaluating,
refreshing the panels and values the forms refused, each naming the module and parameter at
fault; activating one selects it. The selected problem's whole text is shown, wrapped, under
the list (and as a wrapped tooltip), so no message is ever cut off."""
from __future__ import annotations

import html

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QLabel, QTreeWidget, QTreeWidgetItem, QVBoxLayout, QWidget

_PROBLEM = Qt.ItemDataRole.UserRole


def wrapped_tooltip(text: str) -> str:
    """Rich text, so that Qt wraps a long message instead of drawing one endless line."""
    return f"<p style='white-space: pre-wrap'>{html.escape(text)}</p>"


class ProblemsPanel(QWidget):
    """`set_problems(problems)`; signal `problemActivated(Problem)`; `countChanged(errors, warnings)`."""

    problemActivated = Signal(object)
    countChanged = Signal(int, int)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.tree = QTreeWidget()
        self.tree.setColumnCount(4)
        self.tree.setHeaderLabels(["", "Stage", "Where", "Message"])
        self.tree.setRootIsDecorated(False)
        self.tree.setWordWrap(True)
        self.tree.setToolTip("Double-click a problem to select the module and parameter it names")
        self.detail = QLabel()
        self.detail.setWordWrap(True)
        self.detail.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.detail.setStyleSheet("color: #333; padding: 2px;")
        self.detail.setVisible(False)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(1)
        layout.addWidget(self.tree, 1)
        layout.addWidget(self.detail)
        self.tree.itemActivated.connect(
            lambda it, _c: self.problemActivated.emit(it.data(0, _PROBLEM)))
        self.tree.currentItemChanged.connect(lambda it, _old: self._show_detail(it))
        self.problems = []

    def set_problems(self, problems) -> None:
        self.problems = list(problems)
        self.tree.clear()
        for p in self.problems:
            where = ""
            if p.module is not None:
                where = f"module {p.module + 1}" + (f", {p.parameter}" if p.parameter else "")
            it = QTreeWidgetItem(["✖" if p.severity == "error" else "⚠", p.stage, where, p.message])
            it.setForeground(0, QColor("#b00020" if p.severity == "error" else "#b36b00"))
            it.setToolTip(3, wrapped_tooltip(p.message))
            it.setData(0, _PROBLEM, p)
            self.tree.addTopLevelItem(it)
        for c in range(3):
            self.tree.resizeColumnToContents(c)
        if self.problems:
            self.tree.setCurrentItem(self.tree.topLevelItem(0))
        else:
            self._show_detail(None)
        errors = sum(p.severity == "error" for p in self.problems)
        self.countChanged.emit(errors, len(self.problems) - errors)

    def _show_detail(self, item) -> None:
        p = item.data(0, _PROBLEM) if item is not None else None
        self.detail.setText("" if p is None else p.message)
        self.detail.setVisible(p is not None)
