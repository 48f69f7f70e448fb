"""Actuator selection: motor and gearbox catalogues, the objective, each joint's chosen drive
with its margin, the ranked candidates of the selected joint, and the torque–speed plot of its
chosen drive (envelope, continuous rating, the operating points of every trajectory).

The figures come from projects.drive_store.select_for (engine.drive_selection) on the edited
robot and all its trajectories; "Store in project" writes them to the saved project file as
`mbmap size` does. The panel follows the Document (`changed`, `pathChanged`) itself."""
from __future__ import annotations

import math
import os

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QAbstractItemView, QComboBox, QFileDialog, QGridLayout,
                               QHBoxLayout, QLabel, QLineEdit, QPushButton, QSplitter,
                               QTableWidget, QTableWidgetItem, QVBoxLayout, QWidget)

from mbmap.engine.drive_selection import OBJECTIVES
from mbmap.engine.drives import envelope_torque
from mbmap.engine.errors import MBMAPError
from mbmap.projects import drive_store
from mbmap.projects.cli_size import failure_text, worst_check
from mbmap.projects.drive_catalog import EXAMPLE_GEARBOXES, EXAMPLE_MOTORS
from mbmap.projects.h5file import load_project

from .analysis_panel import _busy
from .plot_style import pen, style_plot

RPM = 60.0 / (2.0 * math.pi)       # rad/s -> rpm, the unit of motor datasheets
CHOICE_COLUMNS = ("Joint", "Motor + gearbox", "Mass [kg]", "Margin", "Limited by")
CANDIDATE_COLUMNS = ("Motor + gearbox", "Mass [kg]", "Price", "Margin", "Fits")
_ERROR_STYLE = "color: #c00000;"


def _item(text, align_right=False):
    it = QTableWidgetItem(text)
    it.setToolTip(text)
    it.setFlags(it.flags() & ~Qt.ItemFlag.ItemIsEditable)
    if align_right:
        it.setTextAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
    return it


def _table(columns):
    t = QTableWidget(0, len(columns))
    t.setHorizontalHeaderLabels(columns)
    t.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
    t.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
    t.verticalHeader().hide()
    t.verticalHeader().setDefaultSectionSize(22)
    t.setWordWrap(False)
    t.horizontalHeader().setStretchLastSection(True)
    return t


class DrivePanel(QWidget):
    """DrivePanel(document): "Select drives" chooses every joint's drive for the document's
    robot on all its trajectories; `selection` and `checks` hold the last result."""

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.doc = document
        self.selection, self.checks, self._for = None, None, None
        self.motors = QLineEdit(EXAMPLE_MOTORS)
        self.gearboxes = QLineEdit(EXAMPLE_GEARBOXES)
        self.objective = QComboBox()
        self.objective.addItems(OBJECTIVES)
        self.objective.setToolTip("mass: lightest drive; price: cheapest; margin: the largest "
                                  "margin over every rating")
        self.select_button = QPushButton("Select drives")
        self.store_button = QPushButton("Store in project")
        self.store_button.setToolTip("Write the selection to the saved project file "
                                     "(as mbmap size does)")
        self.status = QLabel()
        self.status.setWordWrap(True)
        self.choice = _table(CHOICE_COLUMNS)
        self.candidates = _table(CANDIDATE_COLUMNS)
        self.plot_widget = pg.PlotWidget()
        self.plot = style_plot(self.plot_widget.getPlotItem(), "|motor torque| [N m]",
                               "|motor speed| [rpm]")
        self.plot.addLegend(offset=(-10, 10))
        self._layout()
        self.select_button.clicked.connect(self.run_selection)
        self.store_button.clicked.connect(self.store)
        self.choice.itemSelectionChanged.connect(self._show_joint)
        document.changed.connect(lambda _snapshot: self._inputs_changed())
        document.pathChanged.connect(lambda _path: self._inputs_changed())
        self._inputs_changed()

    def _layout(self):
        files = QGridLayout()
        for row, (label, edit, kind) in enumerate((("Motors", self.motors, "motors"),
                                                   ("Gearboxes", self.gearboxes, "gearboxes"))):
            browse = QPushButton("…")
            browse.setFixedWidth(28)
            browse.setToolTip(f"Choose a {kind} catalogue (CSV or JSON)")
            browse.clicked.connect(lambda _=False, e=edit, k=kind: self._browse(e, k))
            files.addWidget(QLabel(label), row, 0)
            files.addWidget(edit, row, 1)
            files.addWidget(browse, row, 2)
        buttons = QHBoxLayout()
        buttons.addWidget(QLabel("Objective"))
        buttons.addWidget(self.objective)
        buttons.addWidget(self.select_button)
        buttons.addWidget(self.store_button)
        buttons.addStretch(1)
        tables = QSplitter(Qt.Orientation.Vertical)
        for w in (self.choice, self.candidates, self.plot_widget):
            tables.addWidget(w)
        tables.setSizes([170, 130, 260])
        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addLayout(files)
        layout.addLayout(buttons)
        layout.addWidget(self.status)
        layout.addWidget(tables, 1)

    def _browse(self, edit, kind):
        path, _ = QFileDialog.getOpenFileName(self, f"Open a {kind} catalogue",
                                              os.path.dirname(edit.text()),
                                              "Catalogues (*.csv *.json)")
        if path:
            edit.setText(path)

    # inputs
    def _inputs_changed(self):
        """The robot or trajectories changed: an earlier selection no longer describes them."""
        snap = self.doc.snapshot
        current = self.selection is not None and self._for == (snap.robot, snap.trajectories)
        self.store_button.setEnabled(current and bool(self.doc.path))
        if self.selection is not None and not current:
            self._say("The robot or its trajectories changed since this selection: select again.")
        elif self.selection is None:
            self._say(self._stored_note())

    def _stored_note(self) -> str:
        if not self.doc.path or not os.path.exists(self.doc.path):
            return "Choose catalogues and an objective, then Select drives."
        try:
            stored = drive_store.read_selection(self.doc.path)
        except MBMAPError as exc:
            return f"The stored selection cannot be read: {exc}"
        if stored is None:
            return "The project stores no selection yet: Select drives."
        a = stored["attrs"]
        state = "current" if not stored["stale"] else "stale (" + "; ".join(stored["stale"]) + ")"
        return (f"The project stores a selection by {a['objective']}: "
                + ", ".join(f"{m} + {g}" for m, g in zip(a["motors"], a["gearboxes"]))
                + f"; {state}.")

    def _say(self, text, error=False):
        self.status.setText(text)
        self.status.setStyleSheet(_ERROR_STYLE if error else "")

    # actions
    def run_selection(self) -> bool:
        snap = self.doc.snapshot
        try:
            sel, checks = _busy(lambda: drive_store.select_for(
                snap.robot, dict(snap.trajectories), self.motors.text(), self.gearboxes.text(),
                self.objective.currentText()))
        except MBMAPError as exc:
            self._say(str(exc), error=True)
            return False
        self.selection, self.checks, self._for = sel, checks, (snap.robot, snap.trajectories)
        self._fill_choice()
        mass = sum(d.mass for d in sel.drives)
        text = (f"Objective {sel.objective}: fixed point after {sel.passes} passes over "
                f"{len(checks)} trajectories; drives' mass {mass:.4g} kg.")
        if EXAMPLE_MOTORS == self.motors.text() or EXAMPLE_GEARBOXES == self.gearboxes.text():
            text += " The bundled catalogues are illustrative, not makers' data."
        short = sel.shortfalls()
        if short:
            j, closest = short[0]
            text = (f"No drive fits joint {j + 1} ({sel.model.active_names[j]}): the closest, "
                    f"{closest.drive.name}, misses the {failure_text(closest.failures[0])}. " + text)
        self._say(text, error=bool(short))
        self.store_button.setEnabled(bool(self.doc.path) and not short)
        self.choice.selectRow(0)
        return not short

    def store(self) -> bool:
        """Write the selection into the project file (it must be saved: the file's robot and
        trajectories are the ones the selection was made for)."""
        if self.selection is None or not self.doc.path:
            return False
        if self.doc.dirty:
            self._say("Save the project first: the selection is stored for the saved robot and "
                      "trajectories.", error=True)
            return False
        try:
            drive_store.store_selection(self.doc.path, load_project(self.doc.path), self.selection,
                                        self.checks, drive_store.catalogue_sources(
                                            self.motors.text(), self.gearboxes.text()))
        except (MBMAPError, OSError) as exc:
            self._say(f"Not stored: {exc}", error=True)
            return False
        self._say(f"Stored in {self.doc.path} as analysis 'drive_selection'.")
        return True

    # tables and plot
    def _fill_choice(self):
        sel = self.selection
        self.choice.setRowCount(len(sel.drives))
        for j, (drive, ranked) in enumerate(zip(sel.drives, sel.candidates)):
            best = ranked[0]
            limited = worst_check(best) if best.feasible else "DOES NOT FIT: " + failure_text(best.failures[0])
            for col, (text, right) in enumerate(((sel.model.active_names[j], False),
                                                 (drive.name, False), (f"{drive.mass:.3g}", True),
                                                 (f"{100 * best.margin:.3g} %", True),
                                                 (limited, False))):
                it = _item(text, right)
                if not best.feasible:
                    it.setForeground(Qt.GlobalColor.red)
                self.choice.setItem(j, col, it)
        self.choice.resizeColumnsToContents()

    def selected_joint(self) -> int:
        rows = self.choice.selectionModel().selectedRows()
        return rows[0].row() if rows else 0

    def _show_joint(self):
        if self.selection is None:
            return
        j = self.selected_joint()
        ranked = self.selection.candidates[j]
        self.candidates.setRowCount(len(ranked))
        for r, c in enumerate(ranked):
            price = "–" if c.drive.price is None else f"{c.drive.price:.6g}"
            fits = "yes" if c.feasible else failure_text(c.failures[0])
            for col, (text, right) in enumerate(((c.drive.name, False), (f"{c.drive.mass:.3g}", True),
                                                 (price, True), (f"{100 * c.margin:.3g} %", True),
                                                 (fits, False))):
                self.candidates.setItem(r, col, _item(text, right))
        self.candidates.resizeColumnsToContents()
        self._plot_joint(j)

    def _plot_joint(self, j):
        """The chosen drive of joint j: envelope and continuous rating against |speed|, and
        the operating points (|w_m|, |tau_m|) of every trajectory."""
        self.plot.clear()
        drive = self.selection.drives[j]
        m = drive.motor
        w = np.linspace(0.0, m.max_speed, 200)
        limit = envelope_torque([m], w[:, None])[:, 0]
        self.plot.plot(np.append(w, m.max_speed) * RPM, np.append(limit, 0.0), pen=pen(0, 2.2),
                       name=f"{m.name} envelope")             # ends at the maximum speed
        self.plot.plot([0, m.max_speed * RPM], [m.rated_torque] * 2,
                       pen=pen(0, 1.4, style=Qt.PenStyle.DashLine), name="continuous")
        for k, (name, res) in enumerate(self.checks.items()):
            self.plot.plot(np.abs(res["motor_speed"][:, j]) * RPM, np.abs(res["motor_torque"][:, j]),
                           pen=None, symbol="o", symbolSize=4, symbolPen=None,
                           symbolBrush=pg.mkBrush(pen(k + 1).color()), name=f"'{name}'")
        self.plot.setTitle(f"{self.selection.model.active_names[j]}: {drive.name}", size="9pt")
