"""Design analysis: the current robot's reach map (top and side views coloured by
manipulability) and a side-by-side comparison of the current robot with candidate module
sequences. Every figure comes from `engine.measures.workspace_map` and
`projects.compare.compare`; the panel only shows them."""
from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QAbstractItemView, QApplication, QHBoxLayout, QLabel, QLineEdit,
                               QPushButton, QTableWidget, QTableWidgetItem, QTabWidget,
                               QVBoxLayout, QWidget)

from mbmap.engine.errors import MBMAPError
from mbmap.engine.measures import workspace_map
from mbmap.module_library import RobotSpec, lookup
from mbmap.projects.compare import FIGURES, compare

from .failure_tab import FailureTab
from .plot_style import style_plot
from .stale import StaleMark

REACH_SAMPLES = 3000
CURRENT = "current"
_ERROR_STYLE = "color: #c00000;"


def module_sequence(robot) -> str:
    """The robot's module numbers from the base out, e.g. "2 8 5"."""
    return " ".join(str(lookup(m.type).number) for m in robot.modules)


def _busy(fn):
    """Run `fn()` under the wait cursor."""
    QApplication.setOverrideCursor(Qt.CursorShape.WaitCursor)
    try:
        return fn()
    finally:
        QApplication.restoreOverrideCursor()


class AnalysisPanel(QWidget):
    """`set_robot(robot, model=None)` with the edited RobotSpec (and its built model when the
    window has it); "Compute reach map" and "Compare" then work on that robot."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.robot = None
        self.model = None
        self.reach = None           # the last workspace_map dict shown
        self.rows = None            # the last compare rows shown
        self._reach_for = self._compare_for = None     # the robot each was computed for
        self._prefill = ""          # the sequence last put in the line edit for the designer
        self.tabs = QTabWidget()
        self.tabs.addTab(self._make_reach(), "Reach")
        self.tabs.addTab(self._make_compare(), "Compare")
        self.failures = FailureTab()
        self.tabs.addTab(self.failures, "Actuator failures")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.tabs)

    # construction
    def _make_reach(self):
        page = QWidget()
        self.reach_button = QPushButton("Compute reach map")
        self.reach_button.setToolTip(f"Sample {REACH_SAMPLES} poses over the joint ranges and "
                                     "show where the tool can go")
        self.reach_label = QLabel("Reach map not computed yet.")
        self.reach_label.setWordWrap(True)
        self.reach_error = QLabel()
        self.reach_error.setWordWrap(True)
        self.reach_error.setStyleSheet(_ERROR_STYLE)
        self.reach_error.hide()
        self.cmap = pg.colormap.get("viridis")
        self.reach_plots = pg.GraphicsLayoutWidget()
        self.scatters = {}
        for col, (name, vertical) in enumerate((("x–y (top)", "y"), ("x–z (side)", "z"))):
            plot = self.reach_plots.addPlot(row=0, col=col, title=name)
            style_plot(plot, vertical, "x (m)", units="m")
            plot.getAxis("left").setWidth(48)
            plot.setAspectLocked(True)
            scatter = pg.ScatterPlotItem(size=4, pen=None)
            plot.addItem(scatter)
            self.scatters[vertical] = scatter
        self.reach_plots.ci.layout.setColumnStretchFactor(0, 1)
        self.reach_plots.ci.layout.setColumnStretchFactor(1, 1)
        top = QHBoxLayout()
        top.addWidget(self.reach_button)
        top.addWidget(self.reach_label, 1)
        layout = QVBoxLayout(page)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addLayout(top)
        layout.addWidget(self.reach_error)
        layout.addWidget(self.reach_plots, 1)
        self.reach_stale = StaleMark(layout, greyed=(self.reach_plots,))
        self.reach_button.clicked.connect(self.compute_reach)
        return page

    def _make_compare(self):
        page = QWidget()
        self.sequences = QLineEdit()
        self.sequences.setPlaceholderText("candidate module sequences, e.g. 2 3 3 5; 2 8 5")
        self.sequences.setToolTip("Module sequences separated by ';'. The current robot is "
                                  "always compared first.")
        self.compare_button = QPushButton("Compare")
        self.compare_button.setToolTip("Evaluate one task on the current robot and every "
                                       "candidate, figures side by side")
        self.table = QTableWidget(len(FIGURES), 0)
        self.table.setVerticalHeaderLabels([f"{k.replace('_', ' ')} [{u}]" for k, u in FIGURES])
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.setAlternatingRowColors(True)
        self.best_label = QLabel()
        self.best_label.setWordWrap(True)
        self.compare_error = QLabel()
        self.compare_error.setWordWrap(True)
        self.compare_error.setStyleSheet(_ERROR_STYLE)
        self.compare_error.hide()
        top = QHBoxLayout()
        top.addWidget(QLabel("Candidates:"))
        top.addWidget(self.sequences, 1)
        top.addWidget(self.compare_button)
        layout = QVBoxLayout(page)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addLayout(top)
        layout.addWidget(self.compare_error)
        layout.addWidget(self.table, 1)
        layout.addWidget(self.best_label)
        self.compare_stale = StaleMark(layout, greyed=(self.table, self.best_label))
        self.compare_button.clicked.connect(self.compare)
        self.sequences.returnPressed.connect(self.compare)
        return page

    # state
    def set_robot(self, robot, model=None) -> None:
        """The robot being edited; the sequence box follows it unless the designer typed."""
        if robot != self.robot:
            self.model = None
        self.robot = robot
        self._mark_shown()
        if model is not None:
            self.model = model
        try:
            seq = module_sequence(robot)
        except MBMAPError:
            seq = ""
        if self.sequences.text().strip() in ("", self._prefill):
            self.sequences.setText(seq)
        self._prefill = seq

    def set_model(self, robot, model) -> None:
        """The model the window built for `robot` (kept only when it is still the current one)."""
        if robot == self.robot:
            self.model = model

    def _show_error(self, label: QLabel, message: str | None) -> None:
        label.setText(message or "")
        label.setVisible(bool(message))

    # reach
    def compute_reach(self) -> bool:
        if self.robot is None:
            return False
        try:
            data = _busy(self._workspace)
        except MBMAPError as exc:
            self._show_error(self.reach_error, str(exc))
            return False
        self._show_error(self.reach_error, None)
        self.show_reach(data)
        return True

    def _workspace(self):
        if self.model is None:
            self.model = self.robot.build()
        return workspace_map(self.model, REACH_SAMPLES, seed=0)

    def _mark_shown(self) -> None:
        """Grey a reach map or comparison computed for another state of the robot."""
        for mark, shown_for, what in ((self.reach_stale, self._reach_for, "reach map"),
                                      (self.compare_stale, self._compare_for, "comparison")):
            if shown_for is not None:
                mark.set_current(shown_for == self.robot, f"{what} of the robot before the "
                                 "last change; compute it again for this one", at_once=True)

    def show_reach(self, data: dict) -> None:
        self.reach = data
        self._reach_for = self.robot
        self._mark_shown()
        valid = np.asarray(data["valid"], dtype=bool)
        pts = np.asarray(data["points"], dtype=float)[valid]
        m = np.asarray(data["manipulability"], dtype=float)[valid]
        top = float(m.max()) if m.size else 0.0
        scaled = m / top if top > 0 else np.zeros_like(m)
        brushes = [pg.mkBrush(c) for c in self.cmap.map(scaled, mode="qcolor")] if m.size else []
        for vertical, col in (("y", 1), ("z", 2)):
            self.scatters[vertical].setData(x=pts[:, 0], y=pts[:, col], brush=brushes)
            self.scatters[vertical].getViewBox().autoRange()
        self.reach_label.setText(f"{int(valid.sum())} of {valid.size} sampled poses assemble; "
                                 f"manipulability max {top:.4g} (colour: dark low, yellow high)")

    # compare
    def candidates(self) -> list:
        """[(label, RobotSpec)]: the current robot first, then one per typed sequence."""
        out = [(CURRENT, self.robot)]
        for part in self.sequences.text().split(";"):
            part = part.strip()
            if part:
                out.append((part, RobotSpec.from_sequence(part)))
        return out

    def compare(self) -> bool:
        if self.robot is None:
            return False
        try:
            rows = _busy(lambda: compare(self.candidates()))
        except MBMAPError as exc:
            self._show_error(self.compare_error, str(exc))
            return False
        self._show_error(self.compare_error, None)
        self.show_rows(rows)
        return True

    def show_rows(self, rows) -> None:
        self.rows = rows
        self._compare_for = self.robot
        self._mark_shown()
        self.table.setColumnCount(len(rows))
        self.table.setHorizontalHeaderLabels([r["label"] for r in rows])
        best = min(range(len(rows)), key=lambda i: rows[i]["peak_effort"])
        for i, (key, _unit) in enumerate(FIGURES):
            for j, r in enumerate(rows):
                item = QTableWidgetItem(f"{r[key]:.4g}")
                item.setData(Qt.ItemDataRole.UserRole, float(r[key]))
                item.setTextAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
                if j == best:
                    f = item.font()
                    f.setBold(True)
                    item.setFont(f)
                self.table.setItem(i, j, item)
        self.table.resizeColumnsToContents()
        r = rows[best]
        self.best_label.setText(f"Smallest peak effort: <b>{r['label']}</b> "
                                f"({r['peak_effort']:.4g} N m, {r['n_active']} active joints)")
