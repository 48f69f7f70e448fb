"""Sweeps: the design sweeps stored in the open project file (`projects.sweep_store`), one at
a time: its status, every candidate in a sortable table, and one figure against another with
the Pareto front. A candidate opens as the document's robot (one undo step, made by the
window on `openRequested`). *Define…* stores a sweep definition (JSON) in the saved project
file (`projects.sweep_run.define_sweep`); *Run*/*Resume* evaluates it in a worker thread
(`app.sweep_runner`) with progress and *Cancel*."""
from __future__ import annotations

import os

from PySide6.QtCore import QItemSelectionModel, Qt, Signal
from PySide6.QtWidgets import (QAbstractItemView, QCheckBox, QComboBox, QFileDialog, QHBoxLayout,
                               QLabel, QMessageBox, QProgressBar, QPushButton, QSplitter,
                               QStackedWidget, QTableView, QVBoxLayout, QWidget)

from mbmap.engine.errors import MBMAPError
from mbmap.projects.sweep_run import define_sweep
from mbmap.projects.sweep_targets import SweepConflict
from mbmap.projects.sweep_store import read_sweep, sweep_names

from .. import sweep_data
from ..sweep_runner import SweepRunner
from .sweep_plot import LEGEND, SweepPlot
from .sweep_table import SweepProxy, SweepTableModel

_ERROR_STYLE = "color: #c00000;"
DEFINITION_FILTER = "Sweep definitions (*.json);;All files (*)"


class SweepPanel(QWidget):
    """`set_path(path)` with the project file (None or "" for an unsaved project) and
    `set_modified(dirty)` with its unsaved-changes state; `reload()` reads it again;
    `define(file)`, `run()`, `cancel()`; `running` while a sweep runs (it rewrites the project
    file). Signals: `openRequested(robot, text)` to make a candidate's RobotSpec the
    document's robot; `message(text)` for the status bar."""

    openRequested = Signal(object, str)
    message = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.path = None
        self.modified = False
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
        self.define_button = QPushButton("Define…")
        self.define_button.setToolTip("Store a sweep definition (JSON, format mbmap-sweep) in "
                                      "the saved project file")
        self.run_button = QPushButton("Run")
        self.run_button.setToolTip("Evaluate the candidates of the shown sweep that have no "
                                   "record yet, in this process (mbmap sweep --workers N is "
                                   "faster for big sweeps)")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setToolTip("Stop the sweep after the batch being evaluated; its "
                                      "records are kept and Resume evaluates the rest")
        self.reload_button = QPushButton("Reload")
        self.reload_button.setToolTip("Read the sweeps from the project file again (after "
                                      "running mbmap sweep on it)")
        top = QHBoxLayout()
        top.addWidget(QLabel("Sweep:"))
        top.addWidget(self.sweeps, 1)
        top.addWidget(self.define_button)
        top.addWidget(self.reload_button)
        self.progress_bar = QProgressBar()
        self.progress_bar.setToolTip("Candidates evaluated of the shown sweep")
        self.progress_bar.setFormat("%v/%m")
        controls = QHBoxLayout()
        controls.addWidget(self.run_button)
        controls.addWidget(self.cancel_button)
        controls.addWidget(self.progress_bar, 1)
        self.progress_text = QLabel()
        self.progress_text.setWordWrap(True)
        self.progress_text.hide()
        self.feedback = QLabel()
        self._opened = None          # the candidate's RobotSpec last opened (its message shown)
        self.feedback.setWordWrap(True)
        self.feedback.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.feedback.hide()
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addLayout(top)
        layout.addLayout(controls)
        layout.addWidget(self.progress_text)
        layout.addWidget(self.feedback)
        layout.addWidget(self.pages, 1)
        self.runner = SweepRunner(self)
        self.sweeps.currentTextChanged.connect(self._sweep_chosen)
        self.define_button.clicked.connect(lambda: self.define())
        self.run_button.clicked.connect(self.run)
        self.cancel_button.clicked.connect(self.cancel)
        self.reload_button.clicked.connect(self.reload)
        self.runner.progress.connect(self._progress)
        self.runner.finished.connect(self._finished)
        self.runner.stored.connect(self._checkpoint)
        self.set_path(None)

    def _make_content(self):
        page = QWidget()
        self.status_label = QLabel()
        self.status_label.setWordWrap(True)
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
        layout.addWidget(split, 1)
        self.hide_failed.toggled.connect(self._filter)
        self.open_button.clicked.connect(lambda: self.open_candidate())
        self.view.activated.connect(lambda ix: self.open_candidate(self.proxy.candidate(ix.row())))
        self.view.selectionModel().currentRowChanged.connect(self._row_changed)
        self.view.selectionModel().selectionChanged.connect(self._row_changed)   # first click
        self.x_axis.currentTextChanged.connect(self._axes_changed)
        self.y_axis.currentTextChanged.connect(self._axes_changed)
        self.plot.candidateClicked.connect(self.select_candidate)
        return page

    # reading the file
    def set_path(self, path) -> None:
        """Show the sweeps of the project file `path` (keeping the sweep, axes and candidate
        shown when it is the same file again)."""
        if (path or None) != self.path:
            self._say(None)
        self.path = path or None
        self.reload()

    def set_modified(self, dirty: bool) -> None:
        """Whether the document has changes not saved to the project file."""
        self.modified = bool(dirty)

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
        self._update_buttons()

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
        self._update_buttons()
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

    def robot_changed(self, robot) -> None:
        """The document's robot: the message about an opened candidate goes once it is not."""
        if self._opened is not None and robot != self._opened:
            self._opened = None
            self._say(None)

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
        self._opened = robot
        self._say(f"Opened candidate {index} of sweep {self.table.name!r} as the robot{note} "
                  "(Ctrl+Z brings the previous robot back)", error=status == "failed")
        return True

    # defining and running
    @property
    def running(self) -> bool:
        """True while a sweep runs (it rewrites the project file: do not save over it)."""
        return self.runner.running

    def _update_buttons(self) -> None:
        running = self.runner.running
        table = self.table
        started = table is not None and not table.complete and table.n_evaluated > 0
        self.define_button.setEnabled(not running)
        self.run_button.setText("Resume" if started else "Run")
        self.run_button.setEnabled(not running and table is not None and not table.complete)
        self.cancel_button.setEnabled(running and not self.runner.cancelling)
        if not running:
            self.progress_bar.setRange(0, table.n_candidates if table is not None else 1)
            self.progress_bar.setValue(table.n_evaluated if table is not None else 0)
            self.progress_bar.setTextVisible(table is not None)

    def define(self, file: str | None = None) -> bool:
        """Store the sweep definition in the JSON `file` (default: ask for one) in the project
        file and show it; False, with the reason shown, when the project is not saved, the file
        cannot be read or the definition is refused (and while a sweep runs)."""
        if self.running:
            return False
        if not self.path:
            self._say("Save the project first: a sweep is stored in the project file", error=True)
            return False
        if self.modified:
            self._say("The project has unsaved changes: save it first (a sweep is stored in the "
                      "project file and uses the robot as saved)", error=True)
            return False
        if file is None:
            file, _ = QFileDialog.getOpenFileName(self, "Define a sweep", os.path.dirname(self.path),
                                                  DEFINITION_FILTER)
            if not file:
                return False
        source = os.path.basename(file)
        try:
            with open(file, encoding="utf-8") as f:
                text = f.read()
            defn = self._define(text, source)
        except (MBMAPError, OSError, UnicodeDecodeError) as exc:
            self._say(str(exc), error=True)
            return False
        if defn is None:
            self._say("The stored sweep was kept; give the new definition another name to keep "
                      "both")
            return False
        self.reload()
        self.sweeps.setCurrentText(defn.name)
        if self.table is not None and self.table.name == defn.name:
            left = self.table.n_candidates - self.table.n_evaluated
            then = ("it is complete" if self.table.complete else
                    f"Resume evaluates the {left} left" if self.table.n_evaluated else
                    "Run evaluates them")
            self._say(f"Sweep {defn.name!r} defined from {source}: {defn.n_candidates} "
                      f"candidates; {then}")
        return True

    def _define(self, text: str, source: str):
        """define_sweep; when the definition changed from the stored sweep of its name, ask
        whether to discard that one's records (None when not)."""
        try:
            return define_sweep(self.path, text, source=source)
        except SweepConflict as exc:
            name = exc.name
        answer = QMessageBox.question(
            self, "Sweep definition changed",
            f"The stored sweep {name!r} has evaluated candidates of another definition.\n\n"
            f"Discard them and start over with the definition in {source}?",
            QMessageBox.StandardButton.Yes | QMessageBox.StandardButton.No,
            QMessageBox.StandardButton.No)
        if answer != QMessageBox.StandardButton.Yes:
            return None
        return define_sweep(self.path, text, restart=True, source=source)

    def run(self) -> bool:
        """Run (or resume) the shown sweep in a worker thread; False when there is nothing to
        run or a sweep is already running."""
        table = self.table
        if table is None or table.complete or not self.runner.start(self.path, table.name):
            return False
        self.progress_text.setText(f"Sweep {table.name!r}: {table.n_evaluated}/"
                                   f"{table.n_candidates} candidates, starting")
        self.progress_text.show()
        self._say(None)
        self._update_buttons()
        return True

    def cancel(self) -> None:
        """Stop the running sweep after the batch being evaluated."""
        if self.running:
            self.runner.cancel()
            self.progress_text.setText(self.progress_text.text() + " — cancelling…")
            self._update_buttons()

    def _progress(self, progress) -> None:
        self.progress_bar.setRange(0, progress.total)
        self.progress_bar.setValue(progress.done)
        text = f"Sweep {self.runner.name!r}: {sweep_data.progress_line(progress)}"
        self.progress_text.setText(text + (" — cancelling…" if self.runner.cancelling else ""))

    def _checkpoint(self) -> None:
        """The running sweep's table so far is in the file: show it (view kept)."""
        if self.table is not None and self.table.name == self.runner.name:
            self.show_sweep(self.table.name, keep_view=True)

    def _finished(self, run) -> None:
        """Show the stored table again and say how the run ended."""
        self.progress_text.hide()
        if run.path == self.path:
            self.reload()
            if run.name in [self.sweeps.itemText(i) for i in range(self.sweeps.count())]:
                self.sweeps.setCurrentText(run.name)
        self._update_buttons()
        s = run.summary
        if s is None:
            self._say(f"Sweep {run.name!r} stopped: {run.error}", error=True)
            return
        counts = (f"{s.n_evaluated} of {s.n_candidates} candidates evaluated ({s.n_this_run} "
                  f"in this run, {s.seconds:.1f} s in all); {s.n_failed} failed, "
                  f"{s.n_over_limit} over a limit")
        if s.n_evaluated == s.n_candidates:
            self._say(f"Sweep {run.name!r} complete: {counts}")
        elif run.cancelled:
            self._say(f"Sweep {run.name!r} cancelled: {counts}; the records are kept, Resume "
                      "evaluates the rest")
        else:
            self._say(f"Sweep {run.name!r} incomplete: {counts}; " + "; ".join(s.errors),
                      error=True)
