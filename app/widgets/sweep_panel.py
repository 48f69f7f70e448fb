"""Sweeps: the design sweeps stored in the open project file (`projects.sweep_store`), one at
a time: its status, every candidate in a sortable table, and one figure against another with
the Pareto front. A candidate opens as the document's robot (one undo step, made by the
window on `openRequested`)."""
from __future__ import annotations

from PySide6.QtCore import QItemSelectionModel, Qt, Signal
from PySide6.QtWidgets import (QAbstractItemView, QCheckBox, QComboBox, QHBoxLayout, QLabel,
                               QPushButton, QSplitter, QStackedWidget, QTableView, QVBoxLayout,
                               QWidget)

from engine.errors import MBMAPError
from projects.sweep_store import read_sweep, sweep_names

from .. import sweep_data
from .sweep_plot import LEGEND, SweepPlot
from .sweep_table import SweepProxy, SweepTableModel

_ERROR_STYLE = "color: #c00000;"


class SweepPanel(QWidget):
    """`set_path(path)` with the project file (None or "" for an unsaved project); `reload()`
    reads it again. Signals: `openRequested(robot, text)` to make a candidate's RobotSpec the
    document's robot; `message(text)` for the status bar."""

    openRequested = Signal(object, str)
    message = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.path = None
        self.table = None            # the SweepTable shown
        self.points = None           # sweep_data.plot_points of the shown axes
        self.model = SweepTableModel(self)
        self.proxy = SweepProxy(self)
        self.proxy.setSourceModel(self.model)
        self.pages = QStackedWidget()
        self.hint = QLabel()
        self.hint.setWordWrap(True)
        self.hint.setAlignment(Qt.AlignmentFlag.AlignCenter)
        self.hint.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.pages.addWidget(self.hint)
        self.content = self._make_content()
        self.pages.addWidget(self.content)
        self.sweeps = QComboBox()
        self.sweeps.setToolTip("The sweeps stored in the project file")
        self.sweeps.setSizeAdjustPolicy(QComboBox.SizeAdjustPolicy.AdjustToContents)
        self.reload_button = QPushButton("Reload")
        self.reload_button.setToolTip("Read the sweeps from the project file again (after "
                                      "running mbmap sweep on it)")
        top = QHBoxLayout()
        top.addWidget(QLabel("Sweep:"))
        top.addWidget(self.sweeps, 1)
        top.addWidget(self.reload_button)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addLayout(top)
        layout.addWidget(self.pages, 1)
        self.sweeps.currentTextChanged.connect(self._sweep_chosen)
        self.reload_button.clicked.connect(self.reload)
        self.set_path(None)

    def _make_content(self):
        page = QWidget()
        self.status_label = QLabel()
        self.status_label.setWordWrap(True)
        self.feedback = QLabel()
        self.feedback.setWordWrap(True)
        self.feedback.hide()
        self.hide_failed = QCheckBox("Hide failed")
        self.hide_failed.setToolTip("Hide the candidates that failed to assemble or evaluate")
        self.open_button = QPushButton("Open candidate as robot")
        self.open_button.setToolTip("Replace the edited robot with the selected candidate "
                                    "(Ctrl+Z brings the previous one back); or double-click a row, "
                                    "or press Enter on it")
        self.open_button.setEnabled(False)
        self.view = QTableView()
        self.view.setModel(self.proxy)
        self.view.setSortingEnabled(True)
        self.view.sortByColumn(0, Qt.SortOrder.AscendingOrder)
        self.view.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.view.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.view.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.view.setAlternatingRowColors(True)
        self.view.setWordWrap(False)
        self.view.verticalHeader().hide()
        self.view.verticalHeader().setDefaultSectionSize(self.fontMetrics().height() + 6)
        self.view.horizontalHeader().setHighlightSections(False)
        self.view.horizontalHeader().setResizeContentsPrecision(100)   # widths from 100 rows
        self.x_axis, self.y_axis = QComboBox(), QComboBox()
        self.x_axis.setToolTip("Figure along the horizontal axis")
        self.y_axis.setToolTip("Figure along the vertical axis")
        self.plot = SweepPlot()
        legend = QLabel(LEGEND)
        legend.setWordWrap(True)
        legend.setStyleSheet("color: #333;")
        tools = QHBoxLayout()
        tools.addWidget(self.hide_failed)
        tools.addStretch(1)
        tools.addWidget(self.open_button)
        table_part = QWidget()
        tl = QVBoxLayout(table_part)
        tl.setContentsMargins(0, 0, 0, 0)
        tl.addLayout(tools)
        tl.addWidget(self.view, 1)
        axes = QHBoxLayout()
        axes.addWidget(QLabel("x:"))
        axes.addWidget(self.x_axis, 1)
        axes.addWidget(QLabel("y:"))
        axes.addWidget(self.y_axis, 1)
        plot_part = QWidget()
        pl = QVBoxLayout(plot_part)
        pl.setContentsMargins(0, 0, 0, 0)
        pl.addLayout(axes)
        pl.addWidget(legend)
        pl.addWidget(self.plot, 1)
        split = QSplitter(Qt.Orientation.Vertical)
        split.addWidget(table_part)
        split.addWidget(plot_part)
        split.setSizes([300, 300])
        layout = QVBoxLayout(page)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.status_label)
        layout.addWidget(self.feedback)
        layout.addWidget(split, 1)
        self.hide_failed.toggled.connect(self._filter)
        self.open_button.clicked.connect(lambda: self.open_candidate())
        self.view.activated.connect(lambda ix: self.open_candidate(self.proxy.candidate(ix.row())))
        self.view.selectionModel().currentRowChanged.connect(self._row_changed)
        self.x_axis.currentTextChanged.connect(self._axes_changed)
        self.y_axis.currentTextChanged.connect(self._axes_changed)
        self.plot.candidateClicked.connect(self.select_candidate)
        return page

    # reading the file
    def set_path(self, path) -> None:
        """Show the sweeps of the project file `path` (keeping the sweep, axes and candidate
        shown when it is the same file again)."""
        self.path = path or None
        self.reload()

    def reload(self) -> None:
        """Read the sweep names from the file again and show the chosen sweep (the same one
        as before when it is still there)."""
        keep = self.sweeps.currentText()
        names, note, error = [], None, False
        if not self.path:
            note = sweep_data.define_hint(None)
        else:
            try:
                names = sweep_names(self.path)
            except (MBMAPError, OSError) as exc:
                note, error = str(exc), True
            else:
                note = None if names else sweep_data.define_hint(self.path)
        self.sweeps.blockSignals(True)
        self.sweeps.clear()
        self.sweeps.addItems(names)
        self.sweeps.setCurrentIndex(names.index(keep) if keep in names else 0)
        self.sweeps.setEnabled(bool(names))
        self.sweeps.blockSignals(False)
        if note is not None:
            self._show_note(note, error)
        else:
            self.show_sweep(self.sweeps.currentText(), keep_view=keep == self.sweeps.currentText())

    def _sweep_chosen(self, name):
        if name:
            self.show_sweep(name)

    def _show_note(self, text: str, error: bool = False) -> None:
        """`text` in place of the sweep (no sweep shown)."""
        self.table = self.points = None
        self.model.set_table(None)
        self.hint.setText(text)
        self.hint.setStyleSheet(_ERROR_STYLE if error else "color: #444;")
        self.pages.setCurrentWidget(self.hint)

    def show_sweep(self, name: str, keep_view: bool = False) -> bool:
        """Read and show the stored sweep `name`; False (and the error shown) if it cannot."""
        before = (self.x_axis.currentText(), self.y_axis.currentText(), self.selected())
        try:
            table = read_sweep(self.path, name)
        except (MBMAPError, OSError) as exc:
            self._show_note(str(exc), error=True)
            return False
        self.table = table
        self.model.set_table(table)
        self.view.sortByColumn(self.view.horizontalHeader().sortIndicatorSection(),
                               self.view.horizontalHeader().sortIndicatorOrder())
        self.status_label.setText("\n".join(filter(None, (sweep_data.status_line(table),
                                                           sweep_data.best_line(table)))))
        self._say(None)
        x, y = sweep_data.default_axes(table)
        if keep_view and before[0] in table.figure_names and before[1] in table.figure_names:
            x, y = before[:2]
        for combo, value in ((self.x_axis, x), (self.y_axis, y)):
            combo.blockSignals(True)
            combo.clear()
            combo.addItems(table.figure_names)
            combo.setCurrentText(value)
            combo.blockSignals(False)
        self._axes_changed()
        self.view.resizeColumnsToContents()
        reason = self.model.column_of("reason")
        self.view.setColumnWidth(reason, min(self.view.columnWidth(reason), 320))
        self.pages.setCurrentWidget(self.content)
        if keep_view and before[2] is not None and before[2] < table.n_candidates:
            self.select_candidate(before[2])
        else:
            self.open_button.setEnabled(False)
        return True

    # table and plot
    def _filter(self, hide: bool) -> None:
        self.proxy.set_hide_failed(hide)
        self._row_changed()

    def _axes_changed(self, *_):
        if self.table is None:
            return
        x, y = self.x_axis.currentText(), self.y_axis.currentText()
        self.points = sweep_data.plot_points(self.table, x, y)
        self.plot.set_points(self.points, sweep_data.figure_label(self.table, x),
                             sweep_data.figure_label(self.table, y))
        self.plot.highlight(self.selected())

    def selected(self) -> int | None:
        """The candidate number of the selected row, or None."""
        if self.table is None:
            return None
        rows = self.view.selectionModel().selectedRows()
        return self.proxy.candidate(rows[0].row()) if rows else None

    def select_candidate(self, index: int) -> None:
        """Select candidate `index`'s row (showing the failed ones again if it is hidden)."""
        row = self.proxy.row_of(index)
        if row < 0:
            self.hide_failed.setChecked(False)
            row = self.proxy.row_of(index)
        ix = self.proxy.index(row, 0)
        self.view.selectionModel().setCurrentIndex(
            ix, QItemSelectionModel.SelectionFlag.ClearAndSelect | QItemSelectionModel.SelectionFlag.Rows)
        self.view.scrollTo(ix)

    def _row_changed(self, *_):
        index = self.selected()
        self.open_button.setEnabled(index is not None)
        self.plot.highlight(index)

    # opening a candidate
    def _say(self, text: str | None, error: bool = False) -> None:
        self.feedback.setText(text or "")
        self.feedback.setStyleSheet(_ERROR_STYLE if error else "color: #246b2d;")
        self.feedback.setVisible(bool(text))
        if text:
            self.message.emit(text)

    def open_candidate(self, index: int | None = None) -> bool:
        """Ask for candidate `index` (default: the selected one) as the document's robot;
        False, with the reason shown, when its robot does not build."""
        index = self.selected() if index is None else index
        if self.table is None or index is None:
            return False
        try:
            robot = self.table.robot(index)
            robot.build()
        except MBMAPError as exc:
            self._say(f"Candidate {index} cannot be opened: its robot does not build ({exc})",
                      error=True)
            return False
        status = self.table.status[index]
        note = {"failed": f"; it failed in the sweep: {self.table.reason[index]}",
                "over_limit": f"; it is over a limit: {self.table.reason[index]}"}.get(status, "")
        self.openRequested.emit(robot, f"Open sweep candidate {index}")
        self._say(f"Opened candidate {index} of sweep {self.table.name!r} as the robot{note} "
                  "(Ctrl+Z brings the previous robot back)", error=status == "failed")
        return True
