"""The main window: dockable panels (layout remembered in QSettings), menus, toolbar,
shortcuts, and the wiring between the document, the panels and the analysis service."""
from __future__ import annotations

from dataclasses import replace

from PySide6.QtCore import QSettings, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QDockWidget, QLabel, QMainWindow, QStackedWidget, QWidget

from mbmap.engine.errors import MBMAPError
from mbmap.module_library import lookup

from . import bridge, edits
from .analysis import AnalysisService, stored_outcome
from .file_actions import FileActions
from .status import StatusBar
from .widgets.actuator_form import ActuatorForm
from .widgets.analysis_panel import AnalysisPanel
from .widgets.drive_panel import DrivePanel
from .widgets.assembly import BOUNDARY, MODULE, AssemblyPanel
from .widgets.connection_form import ConnectionForm
from .widgets.palette import ModulePalette
from .widgets.param_form import ParameterForm
from .widgets.plots import PlotPanel
from .widgets.problems import ProblemsPanel
from .widgets.robot_form import RobotForm
from .widgets.summary import SummaryPanel
from .widgets.sweep_panel import SweepPanel
from .widgets.trajectory_editor import TrajectoryEditor, adapt_trajectory
from .widgets.trajectory_list import Row, TrajectoryList
from .widgets.view3d import RobotView

LAYOUT_VERSION = 3      # bumped when docks are added: an older saved layout is not restored


class MainWindow(QMainWindow):
    """`outcomeShown(Outcome)` after the panels show an analysis (preview or full run)."""

    outcomeShown = Signal(object)

    def __init__(self, document, settings: QSettings | None = None, restore_layout=True):
        super().__init__()
        self.doc = document
        self.settings = settings or QSettings("MBMAP", "mbmap")
        self.service = AnalysisService(self)
        self.model = None           # the last model that built
        self.outcome = None         # the last outcome shown
        self.selection = (MODULE, 0)
        self._joints = (None, None)  # (module types, active joint names) of the last build
        self._make_panels()
        self._make_docks()
        self.files = FileActions(self)
        self._make_actions()
        self._wire()
        self.resize(1280, 800)
        self._restore = restore_layout
        self._default_state = None
        self._document_changed(self.doc.snapshot)
        self.sweep_panel.set_path(self.doc.path)
        self.sweep_panel.set_modified(self.doc.dirty)
        self._title()

    # construction
    def _make_panels(self):
        self.palette = ModulePalette()
        self.assembly = AssemblyPanel()
        self.param_form = ParameterForm()
        self.connection_form = ConnectionForm()
        self.editor = QStackedWidget()
        hint = QLabel("Select a module or a connection in the assembly.")
        hint.setAlignment(Qt.AlignmentFlag.AlignCenter)
        for w in (hint, self.param_form, self.connection_form):
            self.editor.addWidget(w)
        self.robot_form = RobotForm()
        self.actuator_form = ActuatorForm()
        self.traj_editor = TrajectoryEditor()
        self.traj_list = TrajectoryList()
        self.plots = PlotPanel()
        self.view3d = RobotView()
        self.summary = SummaryPanel()
        self.problems = ProblemsPanel()
        self.analysis_panel = AnalysisPanel()
        self.sweep_panel = SweepPanel()
        self.status = StatusBar()
        self.setStatusBar(self.status)
        central = QWidget()
        self.setCentralWidget(central)
        central.hide()              # every panel is a dock; the docks share the whole window
        self.setDockNestingEnabled(True)

    def _dock(self, title, widget, name, area):
        dock = QDockWidget(title, self)
        dock.setObjectName(name)
        dock.setWidget(widget)
        self.addDockWidget(area, dock)
        return dock

    def _make_docks(self):
        L, R, B = (Qt.DockWidgetArea.LeftDockWidgetArea, Qt.DockWidgetArea.RightDockWidgetArea,
                   Qt.DockWidgetArea.BottomDockWidgetArea)
        d = self.docks = {}
        d["palette"] = self._dock("Module palette", self.palette, "palette", L)
        d["assembly"] = self._dock("Assembly", self.assembly, "assembly", L)
        d["view3d"] = self._dock("3D view", self.view3d, "view3d", L)
        d["plots"] = self._dock("Plots", self.plots, "plots", R)
        d["parameters"] = self._dock("Parameters", self.editor, "parameters", R)
        d["robot"] = self._dock("Base/tool", self.robot_form, "robot", R)
        d["actuators"] = self._dock("Actuators", self.actuator_form, "actuators", R)
        d["trajectory"] = self._dock("Trajectory", self.traj_editor, "trajectory", R)
        d["summary"] = self._dock("Results summary", self.summary, "summary", B)
        d["trajectories"] = self._dock("Trajectories", self.traj_list, "trajectories", B)
        d["problems"] = self._dock("Problems", self.problems, "problems", B)
        self.splitDockWidget(d["palette"], d["view3d"], Qt.Orientation.Horizontal)
        self.splitDockWidget(d["palette"], d["assembly"], Qt.Orientation.Vertical)
        self.splitDockWidget(d["plots"], d["parameters"], Qt.Orientation.Horizontal)
        self.tabifyDockWidget(d["parameters"], d["robot"])
        self.tabifyDockWidget(d["robot"], d["actuators"])
        self.tabifyDockWidget(d["actuators"], d["trajectory"])
        d["parameters"].raise_()
        self.splitDockWidget(d["summary"], d["problems"], Qt.Orientation.Horizontal)
        self.splitDockWidget(d["summary"], d["trajectories"], Qt.Orientation.Horizontal)
        d["analysis"] = self._dock("Design analysis", self.analysis_panel, "analysis", R)
        d["sweeps"] = self._dock("Sweeps", self.sweep_panel, "sweeps", R)
        self.drive_panel = DrivePanel(self.doc)
        d["drives"] = self._dock("Actuator selection", self.drive_panel, "drives", R)
        for k in ("analysis", "sweeps", "drives"):     # shown once tabified (showEvent): stacked, they
            d[k].hide()                      # would make the window taller than the screen

    def _default_sizes(self):
        d = self.docks
        self.resizeDocks([d["palette"], d["view3d"], d["plots"], d["parameters"]],
                         [190, 265, 455, 355], Qt.Orientation.Horizontal)
        self.resizeDocks([d["palette"], d["assembly"]], [300, 240], Qt.Orientation.Vertical)
        self.resizeDocks([d["plots"], d["summary"]], [560, 175], Qt.Orientation.Vertical)
        self.resizeDocks([d["summary"], d["trajectories"], d["problems"]], [600, 380, 300],
                         Qt.Orientation.Horizontal)

    def _action(self, text, slot, shortcut=None, tip="", menu=None):
        a = QAction(text, self)
        if shortcut is not None:
            a.setShortcut(QKeySequence(shortcut))
        a.setToolTip(f"{tip or text} ({a.shortcut().toString()})" if shortcut else tip or text)
        a.setStatusTip(tip or text)
        a.triggered.connect(slot)
        if menu is not None:
            menu.addAction(a)
        return a

    def _make_actions(self):
        K, f = QKeySequence.StandardKey, self.files
        mb = self.menuBar()
        m = mb.addMenu("&File")
        self.act = {}
        self.act["new"] = self._action("&New…", f.new, K.New, "New project from an example or a module sequence", m)
        self.act["open"] = self._action("&Open…", f.open, K.Open, "Open a project file (.h5)", m)
        self.recent_menu = m.addMenu("Open &Recent")
        self.act["save"] = self._action("&Save", f.save, K.Save, "Save the project", m)
        self.act["save_as"] = self._action("Save &As…", f.save_as, K.SaveAs, "Save the project under a new name", m)
        m.addSeparator()
        ex = m.addMenu("&Export")
        self.act["export_csv"] = self._action("Results as CSV…", lambda: f.export_results("csv"), None, "Write the shown results to CSV", ex)
        self.act["export_h5"] = self._action("Results as HDF5…", lambda: f.export_results("hdf5"), None, "Write the shown results to HDF5", ex)
        self.act["export_png"] = self._action("Plots as PNG…", f.export_plots, "Ctrl+E", "Save the plots as a PNG image", ex)
        self.act["export_window"] = self._action("Window as PNG…", f.export_window, None, "Save a screenshot of the window", ex)
        m.addSeparator()
        self._action("&Quit", self.close, K.Quit, "Quit MBMAP", m)
        m = mb.addMenu("&Edit")
        self.act["undo"] = self.doc.undo_stack.createUndoAction(self, "&Undo")
        self.act["undo"].setShortcut(K.Undo)
        self.act["redo"] = self.doc.undo_stack.createRedoAction(self, "&Redo")
        self.act["redo"].setShortcuts([QKeySequence(K.Redo), QKeySequence("Ctrl+Y")])
        m.addAction(self.act["undo"])
        m.addAction(self.act["redo"])
        m.addSeparator()
        self.act["duplicate"] = self._action("&Duplicate module", self.assembly._duplicate, "Ctrl+D", "Duplicate the selected module", m)
        self.act["remove"] = self._action("&Remove module", self.assembly._remove, None, "Remove the selected module", m)
        m = mb.addMenu("&Run")
        self.act["run"] = self._action("&Run full trajectory", self.run_full, "F5", "Evaluate the whole selected trajectory in the background", m)
        self.act["cancel"] = self._action("&Cancel run", self.service.cancel, "Esc", "Stop the running evaluation", m)
        self.act["play"] = self._action("&Play / pause", self.view3d.play.toggle, "Ctrl+P", "Animate the robot along the trajectory", m)
        m = mb.addMenu("&View")
        for dock in self.docks.values():
            m.addAction(dock.toggleViewAction())
        m.addSeparator()
        self._action("Reset &layout", self.reset_layout, None, "Put every panel back where it started", m)
        m = mb.addMenu("&Help")
        self._action("&About MBMAP", self.files.about, None, "About MBMAP", m)
        tb = self.addToolBar("Main")
        tb.setObjectName("toolbar")
        for k in ("new", "open", "save", "undo", "redo", "run", "cancel", "play"):
            tb.addAction(self.act[k])
        self.act["cancel"].setEnabled(False)
        self.files.update_recent_menu()

    def _wire(self):
        d, a, s = self.doc, self.assembly, self.service
        d.changed.connect(self._document_changed)
        d.dirtyChanged.connect(lambda _d: self._title())
        d.pathChanged.connect(lambda _p: self._title())
        d.pathChanged.connect(self.sweep_panel.set_path)
        d.dirtyChanged.connect(self.sweep_panel.set_modified)
        self.palette.appendRequested.connect(lambda t: self.insert_module(t, None))
        a.insertRequested.connect(self.insert_module)
        a.moveRequested.connect(self._move)
        a.removeRequested.connect(lambda k: self._robot_edit(edits.remove_module(d.robot, k), "Remove module", select=(MODULE, max(k - 1, 0))))
        a.duplicateRequested.connect(lambda k: self._robot_edit(edits.duplicate_module(d.robot, k), "Duplicate module", select=(MODULE, k + 1)))
        a.selected.connect(self._selected)
        self.param_form.paramEdited.connect(
            lambda i, n, v: d.edit_robot(d.robot.with_param(i, n, v), f"Edit {n} of module {i + 1}", f"param:{i}:{n}"))
        self.param_form.paramReset.connect(
            lambda i, n: d.edit_robot(edits.reset_param(d.robot, i, n), f"Reset {n} of module {i + 1}"))
        self.param_form.paramsReplaced.connect(
            lambda i, p: d.edit_robot(edits.replace_params(d.robot, i, p), f"Preset for module {i + 1}"))
        self.connection_form.connectionEdited.connect(
            lambda k, e: d.edit_robot(d.robot.with_connection(k, e), f"Edit connection {k + 1}", f"conn:{k}"))
        self.robot_form.robotEdited.connect(lambda r, text, key: d.edit_robot(r, text, key or None))
        self.actuator_form.robotEdited.connect(lambda r, text, key: d.edit_robot(r, text, key or None))
        self.traj_editor.specEdited.connect(
            lambda sp, text, key: d.edit_trajectory(sp, f"{text} ({d.snapshot.current})",
                                                    key and f"{d.snapshot.current}:{key}"))
        t = self.traj_list
        t.selected.connect(d.select_trajectory)
        t.addRequested.connect(self.add_trajectory)
        t.duplicateRequested.connect(lambda n: self._list_edit(
            d.duplicate_trajectory, n, d.snapshot.unique_name(f"{n} copy")))
        t.renameRequested.connect(lambda old, new: self._list_edit(d.rename_trajectory, old, new))
        t.removeRequested.connect(lambda n: self._list_edit(d.remove_trajectory, n))
        s.previewReady.connect(self._show_outcome)
        s.runStarted.connect(lambda: self._running(True))
        s.progress.connect(self.status.progress.setValue)
        s.runFinished.connect(self._run_finished)
        self.status.cancelRequested.connect(s.cancel)
        self.plots.timeChanged.connect(self.view3d.set_time)
        self.view3d.timeChanged.connect(self.plots.set_time)
        self.summary.timeRequested.connect(self.set_time)
        self.problems.problemActivated.connect(self._problem_activated)
        self.problems.countChanged.connect(self.status.set_counts)
        self.sweep_panel.openRequested.connect(self._robot_edit)
        self.sweep_panel.message.connect(lambda text: self.status.showMessage(text, 8000))

    # layout
    def showEvent(self, event):
        super().showEvent(event)
        if self._default_state is None:
            # Tabified here, not in _make_docks: a second tab group made before the first
            # show leaves a stray QTabBar painted over the 3D view (Qt 6.12).
            self.tabifyDockWidget(self.docks["plots"], self.docks["analysis"])
            self.tabifyDockWidget(self.docks["analysis"], self.docks["sweeps"])
            self.tabifyDockWidget(self.docks["sweeps"], self.docks["drives"])
            for k in ("analysis", "sweeps", "drives"):
                self.docks[k].show()
            self.docks["plots"].raise_()
            self._default_sizes()
            self._default_state = self.saveState(LAYOUT_VERSION)
            QTimer.singleShot(0, self._after_first_show)

    def _after_first_show(self):
        self._default_sizes()          # again, now that the docks have their real geometry
        self._default_state = self.saveState(LAYOUT_VERSION)
        if self._restore:
            self.restore_layout()

    def restore_layout(self):
        geometry = self.settings.value("window/geometry")
        state = self.settings.value("window/state")
        if geometry is not None:
            self.restoreGeometry(geometry)
        if state is not None:
            self.restoreState(state, LAYOUT_VERSION)

    def save_layout(self):
        self.settings.setValue("window/geometry", self.saveGeometry())
        self.settings.setValue("window/state", self.saveState(LAYOUT_VERSION))
        self.settings.sync()

    def reset_layout(self):
        if self._default_state is not None:
            self.restoreState(self._default_state, LAYOUT_VERSION)

    # document -> panels
    def _document_changed(self, snapshot):
        robot = snapshot.robot
        kind, index = self.selection
        self.assembly.set_robot(robot, (kind, index))
        self.robot_form.set_robot(robot)
        self.actuator_form.set_robot(robot, self._joint_names(robot))
        self.analysis_panel.set_robot(robot)
        self.traj_editor.set_state(snapshot.trajectory, None)
        self._refresh_editor()
        full = self.doc.full_result(snapshot.current)
        if full is not None:               # a full run of exactly these inputs: show it
            self._show_outcome(stored_outcome(snapshot, full))
        else:
            self.service.request_preview(snapshot)
            why = self.doc.unreadable.get(snapshot.current)
            if why:
                self.status.showMessage(f"The stored result cannot be read: {why}", 8000)
        self._refresh_trajectories()

    def _joint_names(self, robot):
        """The active joints' names of `robot` (those of the last build with the same module
        types when this one does not build; None when there is none)."""
        types = tuple(m.type for m in robot.modules)
        if self._joints[0] != types:
            try:
                self._joints = (types, tuple(robot.build().active_names))
            except MBMAPError:
                return None
        return self._joints[1]

    def _refresh_trajectories(self):
        doc = self.doc
        rows = [Row(name, spec.kind, *(bridge.trajectory_facts(spec) or (None, None)),
                    doc.result_status(name)) for name, spec in doc.snapshot.trajectories]
        self.traj_list.set_rows(rows, doc.snapshot.current)

    def _selected(self, kind, index):
        self.selection = (kind, index)
        self._refresh_editor()

    def _refresh_editor(self):
        kind, index = self.selection
        robot = self.doc.robot
        if kind == MODULE and 0 <= index < len(robot.modules):
            self.param_form.show_module(robot, index)
            self._mark_problems()
            self.editor.setCurrentWidget(self.param_form)
        elif kind == BOUNDARY and 0 <= index < len(robot.connections):
            self.connection_form.show_boundary(robot, index)
            self.editor.setCurrentWidget(self.connection_form)
        else:
            self.editor.setCurrentIndex(0)

    def _mark_problems(self):
        if self.outcome is None or self.outcome.snapshot != self.doc.snapshot:
            return
        for p in self.outcome.problems:
            if p.module == self.param_form.index and p.stage == "model":
                self.param_form.mark(p.message, p.parameter)

    # edits
    def _robot_edit(self, robot, text, select=None):
        """An edit of the module list. When it changes the number of active joints, every
        trajectory is remade for the new robot (same kind and sampling) in the same step; the
        actuator models are reset (RobotSpec.with_modules), which is said."""
        if select is not None:
            self.selection = select
        snapshot = self.doc.snapshot.with_robot(robot)
        notes = []
        try:
            model = robot.build()
        except MBMAPError:
            model = None
        if model is not None and model.n_active:
            specs = tuple((n, sp if sp.n_joints == model.n_active else adapt_trajectory(sp, model))
                          for n, sp in snapshot.trajectories)
            if specs != snapshot.trajectories:
                snapshot = replace(snapshot, trajectories=specs)
                notes.append(f"the robot now has {model.n_active} active joints: the "
                             "trajectories were remade for them")
        reset = self.doc.robot.actuators is not None and robot.actuators is None
        if reset:
            notes.append("the actuator models were reset to rigid body (Ctrl+Z brings them back)")
        self.doc.edit(snapshot, text)
        if reset:
            self.actuator_form.show_reset_note()
        if notes:
            message = "; ".join(notes)
            self.status.showMessage(message[0].upper() + message[1:], 6000)

    def add_trajectory(self):
        """Append the robot's default trajectory under a new name and select it."""
        try:
            spec = bridge.default_spec(self.doc.robot.build())
        except MBMAPError as exc:
            self.traj_list.refuse(f"No default trajectory for a robot that does not build "
                                  f"({exc}); duplicate one instead")
            return
        self._list_edit(self.doc.add_trajectory, self.doc.snapshot.unique_name("trajectory"), spec)

    def _list_edit(self, method, *args):
        """A Document trajectory-list edit; a refusal is shown in the list, never raised."""
        try:
            method(*args)
        except MBMAPError as exc:
            self.traj_list.refuse(str(exc))
            self.status.showMessage(str(exc), 6000)

    def insert_module(self, type_name, position=None):
        n = len(self.doc.robot.modules)
        position = n if position is None else position
        self._robot_edit(edits.insert_module(self.doc.robot, type_name, position),
                         f"Add {lookup(type_name).title}", select=(MODULE, position))

    def _move(self, source, position):
        target = position - 1 if position > source else position
        self._robot_edit(edits.move_module(self.doc.robot, source, position), "Move module",
                         select=(MODULE, target))

    # analysis -> panels
    def _show_outcome(self, out):
        self.outcome = out
        if out.model is not None:
            self.model = out.model
            self.analysis_panel.set_model(out.snapshot.robot, out.model)
            if out.snapshot.trajectory == self.doc.snapshot.trajectory:
                self.traj_editor.set_state(out.snapshot.trajectory, out.model)
        self.analysis_panel.failures.set_motion(out.model, out.result)
        self.problems.set_problems(out.problems)
        self._mark_problems()
        if out.ok:
            label = (f"{out.snapshot.current}: "
                     + (f"Preview ({out.result.n_samples} samples)" if out.preview
                        else f"Full run ({out.result.n_samples} samples)"))
            self.plots.set_result(out.result, out.model)
            self.view3d.set_result(out.result, out.model)
            self.summary.set_result(out.result, label)
            self.status.info.setText(f"{label}: evaluated in {out.seconds * 1000:.0f} ms")
        elif out.cancelled:
            self.status.info.setText("Run cancelled; showing the previous results")
        else:
            self.status.info.setText("The robot or its trajectory has errors (see Problems); "
                                     "showing the last valid results")
        self.outcomeShown.emit(out)

    def run_full(self) -> bool:
        """Evaluate the whole selected trajectory in a worker thread."""
        return self.service.run(self.doc.snapshot)

    def _running(self, on):
        self.status.set_running(on)
        self.act["run"].setEnabled(not on)
        self.act["cancel"].setEnabled(on)

    def _run_finished(self, out):
        """Keep the result; show it unless another trajectory has been selected meanwhile."""
        self._running(False)
        s = out.snapshot
        if out.ok:
            self.doc.results[s.current] = (s.robot, s.trajectory, out.result)
        if s.current == self.doc.snapshot.current:
            self._show_outcome(out)
        else:
            done = "finished" if out.ok else "cancelled" if out.cancelled else "failed"
            self.status.showMessage(f"Full run of '{s.current}' {done}; select it to see it", 8000)
        self._refresh_trajectories()

    def set_time(self, t):
        self.plots.set_time(t)
        self.view3d.set_time(t)

    def _problem_activated(self, p):
        if p is not None and p.module is not None and p.module < len(self.doc.robot.modules):
            self.assembly.select(MODULE, p.module)
            self.docks["parameters"].raise_()
            field = self.param_form.fields.get(p.parameter)
            if field is not None:
                self.param_form.ensureWidgetVisible(field)
                field.setFocus()

    # window
    def _title(self):
        name = getattr(self.doc.robot, "name", "robot")
        path = self.doc.path or "untitled"
        self.setWindowTitle(f"{name} — {path} [*] — MBMAP")
        self.setWindowModified(self.doc.dirty)
        self.status.set_modified(self.doc.dirty)

    def closeEvent(self, event):
        if not self.files.maybe_save():
            event.ignore()
            return
        self.service.cancel()
        self.sweep_panel.cancel()
        self.service.wait(5000)
        self.sweep_panel.runner.wait()
        self.save_layout()
        event.accept()
