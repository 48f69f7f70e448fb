"""File menu behaviour: New (wizard), Open, Save, Save As, recent files, Export, and the
unsaved-changes prompt. Files are read and written by the projects layer (through bridge)."""
from __future__ import annotations

import os

from PySide6.QtCore import QObject
from PySide6.QtWidgets import QDialog, QFileDialog, QMessageBox

from mbmap.engine.errors import MBMAPError

from . import bridge
from .document import Snapshot
from .widgets.new_wizard import NewProjectWizard

MAX_RECENT = 8
FILTER = "MBMAP projects (*.h5 *.hdf5);;All files (*)"


def snapshot_from_project(project) -> Snapshot:
    """The editable snapshot of a Project (its first trajectory current)."""
    trajectories = dict(project.trajectories)
    if not trajectories:
        trajectories = {bridge.DEFAULT_NAME: bridge.default_spec(project.robot.build())}
    return Snapshot(project.robot, tuple(trajectories.items()), next(iter(trajectories)))


class FileActions(QObject):
    def __init__(self, window):
        super().__init__(window)
        self.w = window

    @property
    def doc(self):
        return self.w.doc

    # unsaved changes
    def maybe_save(self) -> bool:
        """True when it is fine to drop the document (saved, discarded or clean)."""
        if not self.doc.dirty:
            return True
        answer = QMessageBox.question(
            self.w, "Unsaved changes",
            f"'{self.doc.robot.name}' has unsaved changes. Save them first?",
            QMessageBox.StandardButton.Save | QMessageBox.StandardButton.Discard
            | QMessageBox.StandardButton.Cancel, QMessageBox.StandardButton.Save)
        if answer == QMessageBox.StandardButton.Save:
            return self.save()
        return answer == QMessageBox.StandardButton.Discard

    # new / open
    def new(self) -> bool:
        if not self.maybe_save():
            return False
        wizard = NewProjectWizard(self.w)
        if wizard.exec() != QDialog.DialogCode.Accepted:
            return False
        try:
            robot = wizard.robot()
            spec = wizard.trajectory(robot.build())
        except MBMAPError as exc:
            QMessageBox.warning(self.w, "New project", str(exc))
            return False
        self.doc.reset(Snapshot(robot, ((bridge.DEFAULT_NAME, spec),), bridge.DEFAULT_NAME), None)
        return True

    def open(self, path: str | None = None) -> bool:
        if not self.maybe_save():
            return False
        if not path:
            path, _ = QFileDialog.getOpenFileName(self.w, "Open project", self._folder(), FILTER)
            if not path:
                return False
        try:
            project = bridge.load_project(path)
            snapshot = snapshot_from_project(project)
            stored = bridge.stored_result(project, snapshot.current)
        except (MBMAPError, OSError) as exc:
            QMessageBox.warning(self.w, "Open project", bridge.describe_error(exc))
            self._forget(path)
            return False
        results = {} if stored is None else {
            snapshot.current: (snapshot.robot, snapshot.trajectory, stored)}
        self.doc.reset(snapshot, path, project, results)
        self._remember(path)
        return True

    # save
    def _sweep_running(self) -> bool:
        """True (and said in the status bar) while a sweep rewrites the project file."""
        if self.w.sweep_panel.running:
            self.w.status.showMessage("A sweep is running and rewrites the project file: save "
                                      "when it has finished or is cancelled", 8000)
        return self.w.sweep_panel.running

    def save(self) -> bool:
        if self._sweep_running():
            return False
        if not self.doc.path:
            return self.save_as()
        return self._write(self.doc.path)

    def save_as(self) -> bool:
        if self._sweep_running():
            return False
        start = self.doc.path or os.path.join(self._folder(), f"{self.doc.robot.name}.h5".replace(" ", "_"))
        path, _ = QFileDialog.getSaveFileName(self.w, "Save project as", start, FILTER)
        if not path:
            return False
        if not os.path.splitext(path)[1]:
            path += ".h5"
        return self._write(path)

    def _write(self, path: str) -> bool:
        s = self.doc.snapshot
        try:
            project = bridge.save(s.robot, dict(s.trajectories), self.doc.project, path,
                                  self.doc.current_results())
        except (MBMAPError, OSError) as exc:
            QMessageBox.warning(self.w, "Save project", bridge.describe_error(exc))
            return False
        self.doc.mark_saved(path, project)
        self._remember(path)
        self.w.status.showMessage(f"Saved {path}", 4000)
        return True

    # export
    def export_results(self, kind: str, path: str | None = None) -> bool:
        out = self.w.outcome
        if out is None or not out.ok:
            QMessageBox.information(self.w, "Export", "There are no results to export yet.")
            return False
        ext = "csv" if kind == "csv" else "h5"
        if not path:
            path, _ = QFileDialog.getSaveFileName(self.w, f"Export results ({kind.upper()})",
                                                  os.path.join(self._folder(), f"results.{ext}"),
                                                  f"{kind.upper()} (*.{ext})")
        if not path:
            return False
        try:
            if kind == "csv":
                bridge.export_csv(out.result, path)
            else:
                s = out.snapshot
                bridge.export_hdf5(s.robot, s.current, s.trajectory, out.result, path)
        except (MBMAPError, OSError) as exc:
            QMessageBox.warning(self.w, "Export", bridge.describe_error(exc))
            return False
        self.w.status.showMessage(f"Exported {path}", 4000)
        return True

    def export_plots(self, path: str | None = None) -> bool:
        if not path:
            path, _ = QFileDialog.getSaveFileName(self.w, "Export plots", os.path.join(self._folder(), "plots.png"), "PNG (*.png)")
        return bool(path) and self.w.plots.export_png(path)

    def export_window(self, path: str | None = None) -> bool:
        if not path:
            path, _ = QFileDialog.getSaveFileName(self.w, "Save window image", os.path.join(self._folder(), "mbmap.png"), "PNG (*.png)")
        return bool(path) and self.w.grab().save(path, "PNG")

    def about(self):
        QMessageBox.about(self.w, "About MBMAP",
                          "<b>MBMAP</b> — Module Based Manipulator Analysis Package.<br>"
                          "Assemble manipulators from modules (closed chains included) and see "
                          "what it takes to move them.")

    # recent files
    def recent(self) -> list[str]:
        value = self.w.settings.value("recent", [])
        if isinstance(value, str):
            value = [value]
        return [p for p in (value or []) if p]

    def _remember(self, path: str):
        path = os.path.abspath(path)
        items = [path] + [p for p in self.recent() if p != path]
        self.w.settings.setValue("recent", items[:MAX_RECENT])
        self.update_recent_menu()

    def _forget(self, path: str):
        self.w.settings.setValue("recent", [p for p in self.recent() if p != os.path.abspath(path)])
        self.update_recent_menu()

    def update_recent_menu(self):
        menu = self.w.recent_menu
        menu.clear()
        for k, path in enumerate(self.recent()):
            a = menu.addAction(f"&{k + 1} {os.path.basename(path)}")
            a.setToolTip(path)
            a.triggered.connect(lambda _c=False, p=path: self.open(p))
        menu.setEnabled(bool(self.recent()))

    def _folder(self) -> str:
        return os.path.dirname(self.doc.path) if self.doc.path else os.getcwd()
