"""The project's trajectories: one row each with its kind, duration, number of samples and
whether its full-run results are current, stale or missing. Selecting a row chooses the
trajectory that is edited, plotted and run; New, Duplicate, Rename (or double-click, F2) and
Remove ask the window, which makes them undoable edits of the document."""
from __future__ import annotations

from typing import NamedTuple

from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (QAbstractItemView, QHBoxLayout, QHeaderView, QPushButton,
                               QTableWidget, QTableWidgetItem, QVBoxLayout, QWidget)

from .fields import error_label

_NAME = Qt.ItemDataRole.UserRole
RIGHT = Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter
STATUS = {   # status -> (colour, tooltip)
    "current": ("#246b2d", "Full-run results of exactly these inputs are shown and saved"),
    "stale": ("#b36b00", "The results were computed for other inputs: run it again (F5)"),
    "missing": ("#777777", "Not run yet: the plots show a preview; F5 runs it in full"),
}


class Row(NamedTuple):
    name: str
    kind: str
    duration: float | None      # s, None when the trajectory does not generate
    n_samples: int | None
    status: str                 # a key of STATUS


class TrajectoryList(QWidget):
    """`set_rows(rows, current)`; `refuse(message)` shows why a request was refused. Signals:
    `selected(name)`, `addRequested()`, `duplicateRequested(name)`,
    `renameRequested(old, new)`, `removeRequested(name)`."""

    selected = Signal(str)
    addRequested = Signal()
    duplicateRequested = Signal(str)
    renameRequested = Signal(str, str)
    removeRequested = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.rows, self.current = [], None
        self.table = QTableWidget(0, 5)
        self.table.setHorizontalHeaderLabels(["Trajectory", "Kind", "Duration", "Samples",
                                              "Results"])
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.DoubleClicked
                                   | QAbstractItemView.EditTrigger.EditKeyPressed)
        self.table.verticalHeader().setVisible(False)
        self.table.verticalHeader().setDefaultSectionSize(20)
        header = self.table.horizontalHeader()
        header.setSectionResizeMode(0, QHeaderView.ResizeMode.Stretch)
        for c in range(1, 5):
            header.setSectionResizeMode(c, QHeaderView.ResizeMode.ResizeToContents)
        self.table.setToolTip("Select a trajectory to edit, plot and run it; double-click (F2) "
                              "its name to rename it")
        self.add = QPushButton("New", toolTip="Add the robot's default trajectory")
        self.duplicate = QPushButton("Duplicate", toolTip="Add a copy of the selected trajectory")
        self.rename = QPushButton("Rename", toolTip="Rename the selected trajectory (F2)")
        self.remove = QPushButton("Remove", toolTip="Remove the selected trajectory (a project "
                                  "keeps at least one)")
        self.message = error_label()
        buttons = QHBoxLayout()
        for b in (self.add, self.duplicate, self.rename, self.remove):
            buttons.addWidget(b)
        buttons.addStretch(1)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.table, 1)
        layout.addLayout(buttons)
        layout.addWidget(self.message)
        self.table.itemSelectionChanged.connect(self._selection_changed)
        self.table.itemChanged.connect(self._item_changed)
        self.add.clicked.connect(self.addRequested)
        self.duplicate.clicked.connect(lambda: self.duplicateRequested.emit(self.current))
        self.rename.clicked.connect(self.start_rename)
        self.remove.clicked.connect(lambda: self.removeRequested.emit(self.current))

    def set_rows(self, rows, current: str) -> None:
        """Show `rows` (a list of Row) with trajectory `current` selected."""
        self.message.setVisible(False)
        self._fill(list(rows), current)

    def _fill(self, rows, current):
        self.rows, self.current = rows, current
        t = self.table
        t.blockSignals(True)
        t.setRowCount(len(rows))
        for r, row in enumerate(rows):
            colour, tip = STATUS[row.status]
            cells = [row.name, row.kind,
                     "—" if row.duration is None else f"{row.duration:.3g} s",
                     "—" if row.n_samples is None else f"{row.n_samples:,}", row.status]
            for c, text in enumerate(cells):
                item = QTableWidgetItem(text)
                item.setData(_NAME, row.name)
                flags = Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable
                item.setFlags(flags | Qt.ItemFlag.ItemIsEditable if c == 0 else flags)
                if c >= 2:
                    item.setTextAlignment(RIGHT)
                t.setItem(r, c, item)
            status = t.item(r, 4)
            status.setForeground(QBrush(QColor(colour)))
            status.setToolTip(tip)
            if row.name == current:
                t.selectRow(r)
        t.blockSignals(False)
        self.remove.setEnabled(len(rows) > 1)

    def _row_of(self, name):
        return next((r for r, row in enumerate(self.rows) if row.name == name), -1)

    def _selection_changed(self):
        items = self.table.selectedItems()
        if not items:                       # clicking beside the rows keeps the selection
            self._fill(self.rows, self.current)
            return
        name = items[0].data(_NAME)
        if name != self.current:
            self.selected.emit(name)

    def _item_changed(self, item):
        old, new = item.data(_NAME), item.text().strip()
        if new != old:         # after the editor is done with the item: a rename rebuilds rows
            QTimer.singleShot(0, lambda: self.renameRequested.emit(old, new))

    def start_rename(self) -> None:
        r = self._row_of(self.current)
        if r >= 0:
            self.table.editItem(self.table.item(r, 0))

    def refuse(self, message: str) -> None:
        """Show why the last request was refused and put the rows back as they were."""
        self._fill(self.rows, self.current)
        self.message.setText(message)
        self.message.setVisible(True)
